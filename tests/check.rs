//! `egolab check`: expectations hold or fail with a located line and exit 1, malformed ones
//! are errors naming their line (exit 2), JUnit XML that Jenkins' schema accepts, baselines.

use crate::support::{egolab, python::python, root, scratch, text};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A folder holding `scenarios/fig1.toml` (one episode, a car parked at an angle) without its
/// own expectations but with `expect`, and the shipped presets beside it.
fn scenario_with(name: &str, expect: &str) -> (PathBuf, PathBuf) {
    shipped_with("fig1", name, expect)
}

/// A folder holding the shipped scenario `scenario` without its own expectations but with
/// `expect`, and the shipped presets beside it.
fn shipped_with(scenario: &str, name: &str, expect: &str) -> (PathBuf, PathBuf) {
    let dir = scratch(name);
    let presets = dir.join("detectors");
    std::fs::create_dir_all(&presets).unwrap();
    for entry in std::fs::read_dir(root().join("scenarios/detectors")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, presets.join(path.file_name().unwrap())).unwrap();
    }
    let text = std::fs::read_to_string(root().join(format!("scenarios/{scenario}.toml"))).unwrap();
    let body = &text[..text.find("# Expectations").expect("it has expectations")];
    let file = dir.join(format!("{scenario}.toml"));
    std::fs::write(&file, format!("{body}{expect}")).unwrap();
    (dir, file)
}

/// The 1-based line of `needle` in `file`.
fn line_of(file: &Path, needle: &str) -> usize {
    let text = std::fs::read_to_string(file).unwrap();
    text.lines().position(|l| l.contains(needle)).expect("the needle is in the file") + 1
}

// On fig1, gt-box's mean SDE is about 0.41 m (scenarios/fig1.toml): far from 0, because the
// true outline is no box. `sde_mean_of_gt_boxes` computes it apart, from a study's pairs.
const HOLDS: &str = "[[expect]]\nname = \"boxes miss the outline\"\nmetric = \"sde_mean\"\ndetector = { preset = \"gt-box\" }\nmin = 0.3\n";
const FAILS: &str = "\n[[expect]]   # FAILS\nname = \"boxes match the outline\"\nmetric = \"sde_mean\"\ndetector = { preset = \"gt-box\" }\nmax = 0.1\n";
const TOO_FEW: &str = "\n[[expect]]   # TOO FEW\nname = \"too few\"\nmetric = \"sde_mean\"\ndetector = { preset = \"gt-box\" }\nmin = 0.3\nmin_cases = 1000000\n";

#[test]
fn expectations_that_hold_exit_0() {
    let (dir, file) = scenario_with("check-holds", HOLDS);
    let out = egolab(&dir, &["check", file.to_str().unwrap()]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("boxes miss the outline"), "{stdout}");
    assert!(stdout.contains("Holding: 1 of 1 expectation in 1 scenario."), "{stdout}");
}

#[test]
fn a_failing_expectation_exits_1_with_its_line_and_too_few_cases_is_no_pass() {
    let (dir, file) = scenario_with("check-fails", &format!("{HOLDS}{FAILS}{TOO_FEW}"));
    let junit = dir.join("out.xml");
    let out = egolab(&dir, &["check", file.to_str().unwrap(), "--junit", junit.to_str().unwrap()]);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    let fails = format!(
        "{}:{}: fig1: boxes match the outline fails",
        file.display(),
        line_of(&file, "# FAILS")
    );
    assert!(stdout.contains(&fails), "no `{fails}` in\n{stdout}");
    // The value is there even though the expectation fails on evidence, not on its value.
    let (mean, pairs) = sde_mean_of_gt_boxes(&dir, &file);
    assert!(mean > 0.3, "the expectations above assume it: {mean}");
    let too_few = format!(
        "{}:{}: fig1: too few has insufficient evidence: value {mean:.4}, bound >= 0.3 ({pairs} of at least 1000000 cases)",
        file.display(),
        line_of(&file, "# TOO FEW")
    );
    assert!(stdout.contains(&too_few), "no `{too_few}` in\n{stdout}");
    assert!(stdout.contains("Holding: 1 of 3 expectations in 1 scenario."), "{stdout}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("tests=\"3\" failures=\"2\""), "{xml}");
    assert!(xml.contains("<failure type=\"insufficient evidence\""), "{xml}");
}

/// The mean SDE at t = 0 of gt-box boxes over the known pairs of `file`, and their number,
/// from the per-pair records of `egolab study --records` (not the numbers `egolab check`
/// reads).
fn sde_mean_of_gt_boxes(dir: &Path, file: &Path) -> (f64, usize) {
    let report = dir.join("study");
    let args = ["study", file.to_str().unwrap(), "--out", report.to_str().unwrap()];
    let out = egolab(
        dir,
        &[&args[..], &["--presets", "gt-box", "--shapes", "box", "--records", "-q"]].concat(),
    );
    assert!(out.status.success(), "{:?}", text(&out));
    let records = std::fs::read_to_string(report.join("records.csv")).unwrap();
    let header: Vec<&str> = records.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, sde) = (column("t"), column("sde"));
    let sdes: Vec<f64> = records
        .lines()
        .skip(1)
        .map(|line| line.split(',').collect::<Vec<_>>())
        .filter(|cells| cells[t] == "0.0")
        .map(|cells| cells[sde].parse().unwrap())
        .collect();
    (sdes.iter().sum::<f64>() / sdes.len() as f64, sdes.len())
}

/// Python xmlschema's verdict on `xml` against the repository's copy of the constraints of
/// Jenkins' junit-10.xsd.
fn junit_schema_verdict(xml: &Path) -> std::process::Output {
    let script = "import sys, xmlschema\nxmlschema.XMLSchema(sys.argv[1]).validate(sys.argv[2])";
    Command::new(python())
        .args(["-c", script])
        .arg(root().join("tests/data/junit-10.xsd"))
        .arg(xml)
        .output()
        .unwrap()
}

#[test]
fn junit_output_is_valid_under_jenkins_schema() {
    // Names with the characters XML escapes, so that escaping is checked too.
    let names = HOLDS.replace("boxes miss the outline", "a <b> & \\\"c\\\"");
    let (dir, file) = scenario_with("check-junit", &format!("{names}{FAILS}"));
    let junit = dir.join("junit.xml");
    let out = egolab(&dir, &["check", file.to_str().unwrap(), "--junit", junit.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{:?}", text(&out));
    let verdict = junit_schema_verdict(&junit);
    assert!(verdict.status.success(), "{}", String::from_utf8_lossy(&verdict.stderr));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("name=\"a &lt;b&gt; &amp; &quot;c&quot;\""), "{xml}");
    // The schema has teeth: a suite without its required `tests` count is refused.
    let broken = dir.join("broken.xml");
    std::fs::write(
        &broken,
        xml.replacen(
            " tests=\"2\" failures=\"1\" errors=\"0\" skipped",
            " failures=\"1\" errors=\"0\" skipped",
            1,
        ),
    )
    .unwrap();
    assert_ne!(std::fs::read_to_string(&broken).unwrap(), xml, "the suite line is as expected");
    let refused = junit_schema_verdict(&broken);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("tests"));
}

#[test]
fn malformed_expectations_are_errors_naming_their_line() {
    // (replace, with, the line the error is on, the error).
    let cases = [
        (
            "\"sde_mean\"",
            "\"sde_meen\"",
            "sde_meen",
            "expect[0].metric: unknown metric \"sde_meen\": use one of sde_ap,",
        ),
        (
            "min = 0.3",
            "min = 0.3\nmax = 0.2",
            "min = 0.3",
            "expect[0].min: min 0.3 exceeds max 0.2",
        ),
        ("min = 0.3", "minimum = 0.3", "minimum", "expect[0]: unknown field `minimum`"),
        (
            "min = 0.3",
            "min = 0.3\nat = 2.0",
            "at = 2.0",
            "expect[0].at: sde_mean has a value at t = 0 only",
        ),
        (
            "min = 0.3",
            "min = 0.3\ntolerance = -1",
            "tolerance",
            "expect[0].tolerance: must not be negative",
        ),
        ("min = 0.3", "min = nan", "min = nan", "expect[0].min: must be a finite number"),
        (
            "\"sde_mean\"",
            "\"msde_bucket\"\nbucket = [0, 6]",
            "bucket = ",
            "expect[0].bucket: must be one of [0, 5], [5, 10], [10, 20], [20, 40]",
        ),
        (
            "\"sde_mean\"",
            "\"msde_bucket\"",
            "msde_bucket",
            "expect[0].metric: msde_bucket needs a `bucket`",
        ),
        (
            "\"gt-box\"",
            "\"no-such\"",
            "no-such",
            "expect[0].detector.preset: cannot read the preset",
        ),
        (
            "min = 0.3",
            "min = \"high\"",
            "high",
            "expect[0]: invalid type: string \"high\", expected",
        ),
        (
            "min = 0.3",
            "min = 0.3\nclass = \"vehicle\"",
            "class",
            "expect[0].class: sde_mean has no per-class values",
        ),
        (
            "min = 0.3",
            "min = 0.3\ndelta = 0.2",
            "delta",
            "expect[0].delta: sde_mean has no delta sweep (sweep_delta has sde_apd)",
        ),
        (
            "\"sde_mean\"",
            "\"sde_apd\"\ndelta = 0.25",
            "delta",
            "expect[0].delta: must be one of 0.1, 0.2, 0.3 (sweep_delta's rows), found 0.25",
        ),
        (
            "\"sde_mean\"",
            "\"iou_apd\"\nbeta = 1\ndelta = 0.1",
            "beta",
            "expect[0].beta: name a `delta` or a `beta`, not both",
        ),
        (
            "{ preset = \"gt-box\" }",
            "{ preset = \"gt-box\", shape = \"cvc\" }\nbeta = 2",
            "detector",
            "expect[0].detector: the beta sweep is of box representations",
        ),
    ];
    for (from, to, needle, message) in cases {
        let (dir, file) = scenario_with("check-malformed", &HOLDS.replacen(from, to, 1));
        let out = egolab(&dir, &["check", file.to_str().unwrap()]);
        let (stdout, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{to}: {stdout}{stderr}");
        let located = format!("{}:{}:", file.display(), line_of(&file, needle));
        assert!(
            stderr.contains(&located) && stderr.contains(message),
            "{to}: no `{located}` and `{message}` in {stderr}"
        );
        assert!(stdout.is_empty(), "nothing is run: {stdout}");
    }
}

#[test]
fn a_baseline_reports_what_moved() {
    let (dir, file) = scenario_with("check-baseline", HOLDS);
    let base = dir.join("base.json");
    let out = egolab(
        &dir,
        &["check", file.to_str().unwrap(), "--out", base.to_str().unwrap(), "--jobs", "1"],
    );
    assert_eq!(out.status.code(), Some(0), "{:?}", text(&out));
    // The same run on two threads: the same values, to the bit.
    let again = dir.join("again.json");
    let out = egolab(
        &dir,
        &[
            "check",
            file.to_str().unwrap(),
            "--out",
            again.to_str().unwrap(),
            "--jobs",
            "2",
            "--baseline",
            base.to_str().unwrap(),
        ],
    );
    let (stdout, _) = text(&out);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("No metric moved by more than 0.000000001"), "{stdout}");
    assert_eq!(std::fs::read(&base).unwrap(), std::fs::read(&again).unwrap());
    // A baseline whose gt-box SDE-AP was 0.5 higher: reported, and the check fails.
    let mut moved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&base).unwrap()).unwrap();
    let sde_ap = &mut moved["scenarios"][0]["metrics"]["gt-box box"]["sde_ap"];
    let now = sde_ap.as_f64().unwrap();
    *sde_ap = (now + 0.5).into();
    std::fs::write(&base, serde_json::to_vec(&moved).unwrap()).unwrap();
    let out =
        egolab(&dir, &["check", file.to_str().unwrap(), "--baseline", base.to_str().unwrap()]);
    let (stdout, _) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let line = format!("fig1: gt-box box sde_ap: {} -> {now} ({:+})", now + 0.5, now - (now + 0.5));
    assert!(stdout.contains(&line), "no `{line}` in {stdout}");
    // Not a check file: bad input.
    std::fs::write(&base, "{\"format\": \"egolab.metrics/1\"}").unwrap();
    let out =
        egolab(&dir, &["check", file.to_str().unwrap(), "--baseline", base.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("format: expected \"egolab.check/1\""), "{:?}", text(&out));
}

#[test]
fn a_class_of_its_own_is_the_whole_when_every_item_is_of_it() {
    // fig1 holds vehicles only: the vehicles' IoU-AP is the IoU-AP over all items.
    let one = |name: &str, class: &str| {
        format!(
            "[[expect]]\nname = \"{name}\"\nmetric = \"iou_ap\"\n{class}detector = {{ preset = \"pvrcnn-like\" }}\nmin = 0\n\n"
        )
    };
    let expect = [
        one("all", ""),
        one("vehicles", "class = \"vehicle\"\n"),
        one("cyclists", "class = \"cyclist\"\n"),
    ]
    .concat();
    let (dir, file) = scenario_with("check-class", &expect);
    let out_file = dir.join("out.json");
    let out = egolab(&dir, &["check", file.to_str().unwrap(), "--out", out_file.to_str().unwrap()]);
    // No cyclist: undefined over zero cases, insufficient evidence.
    assert_eq!(out.status.code(), Some(1), "{:?}", text(&out));
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&out_file).unwrap()).unwrap();
    let e = &results["scenarios"][0]["expectations"];
    assert_eq!(e[0]["value"], e[1]["value"], "{e}");
    assert_eq!(e[0]["cases"], e[1]["cases"], "{e}");
    assert!(e[0]["value"].as_f64().is_some(), "{e}");
    assert_eq!(e[2]["status"], "insufficient evidence", "{e}");
    assert_eq!(e[2]["cases"], 0, "{e}");
}

#[test]
fn a_folder_without_expectations_is_bad_input() {
    let (dir, _) = scenario_with("check-none", "");
    let out = egolab(&dir, &["check", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).1.contains("none of the 1 scenario files has an [[expect]] table"),
        "{:?}",
        text(&out)
    );
}

/// The sweep rows and Fig. 3's correlations an expectation names are the study report's: on
/// cut-in (3 episodes), a check of pvrcnn-like boxes reads the values that `egolab study` with
/// pvrcnn-like boxes as its primary configuration writes into `sweep_delta`, `sweep_beta` and
/// `fig3_correlations` (same seed, same bootstrap streams), and their cases are the ground
/// truths (sweeps) and the times correlated (Fig. 3).
#[test]
fn sweep_rows_and_fig3_correlations_are_the_study_tables() {
    let subject = "detector = { preset = \"pvrcnn-like\" }\nmin = -2.0\n";
    let expect: String = [
        ("sde_apd", ""),
        ("sde_apd", "delta = 0.1\n"),
        ("sde_apd", "delta = 0.3\n"),
        ("sde_apd", "beta = 0.0\n"),
        ("iou_apd", "beta = 2.0\n"),
        ("fig3_msde_pearson", ""),
        ("fig3_msde_spearman_low", ""),
        ("fig3_miou_pearson_high", ""),
        ("fig3_miou_spearman", ""),
    ]
    .iter()
    .map(|(metric, row)| format!("[[expect]]\nmetric = \"{metric}\"\n{row}{subject}\n"))
    .collect();
    let (dir, file) = shipped_with("cut-in", "check-study-tables", &expect);
    let out_file = dir.join("check.json");
    let args = ["check", file.to_str().unwrap(), "--episodes", "3", "--out"];
    let out = egolab(&dir, &[&args[..], &[out_file.to_str().unwrap(), "-q"]].concat());
    assert_eq!(out.status.code(), Some(0), "{:?}", text(&out));
    let check: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    let values = check["scenarios"][0]["expectations"].as_array().unwrap();

    let report = dir.join("study");
    let args = ["study", file.to_str().unwrap(), "--episodes", "3", "--out"];
    let study_args = ["--presets", "pvrcnn-like", "--shapes", "box", "-q"];
    let out = egolab(&dir, &[&args[..], &[report.to_str().unwrap()], &study_args[..]].concat());
    assert!(out.status.success(), "{:?}", text(&out));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("results.json")).unwrap())
            .unwrap();
    let tables = &results["tables"];
    let row = |table: &str, key: &str, at: f64| {
        tables[table].as_array().unwrap().iter().find(|r| r[key] == at).unwrap().clone()
    };
    let fig3 = |metric: &str| {
        let rows = tables["fig3_correlations"].as_array().unwrap();
        rows.iter().find(|r| r["metric"] == metric).unwrap().clone()
    };
    // The plain SDE-APD's cases are the ground truths; so are every sweep row's.
    let ground_truths = values[0]["cases"].as_u64().unwrap();
    assert_eq!(values[0]["value"], results["metrics"]["pvrcnn-like box"]["ap"]["sde_apd"]);
    let values = &values[1..];
    let expected = [
        (row("sweep_delta", "delta", 0.1)["sde_apd"].clone(), ground_truths),
        (row("sweep_delta", "delta", 0.3)["sde_apd"].clone(), ground_truths),
        (row("sweep_beta", "beta", 0.0)["sde_apd"].clone(), ground_truths),
        (row("sweep_beta", "beta", 2.0)["iou_apd"].clone(), ground_truths),
        (fig3("mSDE@t")["pearson"].clone(), 0),
        (fig3("mSDE@t")["spearman_low"].clone(), 0),
        (fig3("mIoU")["pearson_high"].clone(), 0),
        (fig3("mIoU")["spearman"].clone(), 0),
    ];
    // Fig. 3 correlates CDA with the metric at the times both are defined: those of
    // fig3_curves with a CDA and an mSDE (an mIoU).
    let curve = tables["fig3_curves"].as_array().unwrap();
    let defined = |column: &str| {
        curve.iter().filter(|r| r["cda"].is_number() && r[column].is_number()).count() as u64
    };
    for (idx, ((value, cases), got)) in expected.iter().zip(values).enumerate() {
        assert!(value.is_number(), "row {idx} is defined on cut-in: {value}");
        assert_eq!(&got["value"], value, "expectation {idx}");
        let cases = match idx {
            0..=3 => *cases,
            4 | 5 => defined("msde"),
            _ => defined("miou"),
        };
        assert!(cases > 2, "row {idx}: {cases}");
        assert_eq!(got["cases"], cases, "expectation {idx}");
    }
    // The bootstrap drew different episodes: the interval is not the estimate.
    assert_ne!(fig3("mSDE@t")["spearman_low"], fig3("mSDE@t")["spearman"]);
}
