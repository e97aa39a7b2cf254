//! The frames reader on arbitrary bytes: it never panics, and every frame it accepts is
//! evaluated without panicking into values within their ranges (IoU in [0, 1], AP in [0, 1]).
#![no_main]

use egolab_metrics::{Config, Evaluation};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut evaluation = Evaluation::new(Config::default()).expect("the default config is valid");
    let mut frames = Vec::new();
    if egolab_frames::read_frames(data, |frame| frames.push(frame)).is_err() {
        return;
    }
    for frame in &frames {
        for pair in evaluation.add_frame(frame) {
            if let Some(iou) = pair.iou {
                assert!((0.0..=1.0).contains(&iou), "IoU {iou} outside [0, 1]");
            }
        }
    }
    let report = evaluation.finish();
    for ap in [report.sde_ap, report.sde_apd, report.iou_ap, report.iou_apd].into_iter().flatten() {
        assert!((0.0..=1.0).contains(&ap), "AP {ap} outside [0, 1]");
    }
});
