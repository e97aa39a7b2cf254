//! The progress bar of long runs: on stderr, only when it is a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar over `total` episodes; hidden with `quiet` or when stderr is not a terminal (CI logs
/// stay clean).
pub fn episodes_bar(total: u64, quiet: bool) -> ProgressBar {
    bar(total, "episodes", quiet)
}

/// A bar over `total` things called `unit`, as [`episodes_bar`].
pub fn bar(total: u64, unit: &str, quiet: bool) -> ProgressBar {
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            &format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{per_sec}}  {{elapsed_precise}} elapsed, {{eta}} left {{msg}}"),
        )
        .expect("a valid template"),
    );
    bar
}
