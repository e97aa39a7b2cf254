//! The collision correlation study against the plain run of each configuration: the same
//! metrics whichever way the episodes are split and merged, and the same bytes on any number
//! of threads.

use egolab_metrics::Report;
use egolab_scenario::{Detector, ScenarioFile, ShapeKind};
use egolab_study::correlation::{Configuration, StudyInput, StudyOptions, Tables, render, study};
use egolab_study::{RunOptions, run};
use std::path::Path;

/// Three episodes of the cut-in scenario with its detector presets beside it.
fn file() -> ScenarioFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/cut-in.toml");
    ScenarioFile::load(&path).unwrap()
}

fn configurations() -> Vec<Configuration> {
    [
        ("pvrcnn-like", ShapeKind::Box),
        ("pvrcnn-like", ShapeKind::Starpoly),
        ("gt-box", ShapeKind::Cvc),
    ]
    .map(|(preset, shape)| Configuration { preset: preset.into(), shape })
    .to_vec()
}

fn options(configurations: &[Configuration]) -> StudyOptions<'_> {
    StudyOptions {
        episodes: Some(3),
        seed: Some(5),
        configurations,
        records: false,
        progress: None,
        closed_loop: false,
    }
}

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-12 * a.abs().max(1.0),
        (None, None) => true,
        _ => false,
    }
}

#[test]
fn each_configuration_scores_as_a_plain_run_with_that_detector() {
    let file = file();
    let configurations = configurations();
    let s = study(&[StudyInput { file: &file, sha256: Some("hash") }], options(&configurations))
        .unwrap();
    let tables = Tables::of(&s);
    for (idx, c) in configurations.iter().enumerate() {
        let detector = Detector { preset: c.preset.clone(), shape: c.shape, cvc_padding: 0.0 };
        let out = run(
            &file,
            RunOptions {
                episodes: Some(3),
                seed: Some(5),
                detector: Some(&detector),
                ..Default::default()
            },
        )
        .unwrap();
        let (ours, plain): (&Report, &Report) = (&tables.reports[idx], &out.report);
        // Episodes evaluated apart and merged in order give the whole evaluation exactly.
        assert_eq!(ours, plain, "{}", c.name());
        assert_eq!(s.results[idx].counts, out.perception);
        // Table 2's buckets: the mean SDE at t = 0 of the run's pairs by distance.
        let frames: std::collections::BTreeMap<&str, _> =
            out.frames.iter().map(|f| (f.id(), f)).collect();
        let mut sums = [(0.0, 0u64); 4];
        for named in &out.pairs {
            let (frame, pair) = (frames[named.frame.as_str()], &named.result);
            let d = (frame.ground_truth()[pair.gt_idx].bbox.center()
                - frame.ego().poses[0].pose.position)
                .length();
            if let Some(b) =
                egolab_scenario::BUCKETS.iter().position(|[lo, hi]| *lo <= d && d < *hi)
            {
                sums[b].0 += pair.by_t[0].sde.value();
                sums[b].1 += 1;
            }
        }
        for (a, b) in s.results[idx].buckets.iter().zip(sums) {
            assert_eq!(a.1, b.1);
            assert!((a.0 - b.0).abs() < 1e-9, "{} vs {}", a.0, b.0);
        }
    }
    // Fig. 3's curve, from per-episode sums, is the metrics' collision table.
    let by_t = &tables.reports[0].collision_by_t;
    assert_eq!(by_t.len(), tables.curve.len());
    for (point, metric) in tables.curve.iter().zip(by_t) {
        assert_eq!(point.t_s, metric.t_s);
        let (a, b) = (point.sums, metric.summary);
        assert_eq!((a.tp, a.fp, a.fn_), (b.tp, b.fp, b.fn_));
        assert!(
            same(a.cda(), b.cda) && same(a.miou(), b.miou) && same(a.msde(), b.msde),
            "t = {}",
            point.t_s
        );
    }
    // The box-IoU evaluation has the same cases, other IoU values.
    let box_report = tables.box_report.as_ref().unwrap();
    for (a, b) in box_report.collision_by_t.iter().zip(by_t) {
        assert_eq!(
            (a.summary.tp, a.summary.fp, a.summary.fn_),
            (b.summary.tp, b.summary.fp, b.summary.fn_)
        );
        assert!(same(a.summary.msde, b.summary.msde));
    }
    // The sweep at delta = 0.2, beta = 3 is the default SDE-APD at t = 0.
    let swept = tables.sweeps[0].as_ref().unwrap();
    let (delta, beta) = (&swept.delta, &swept.beta);
    assert!(same(delta[1].sde_apd, tables.reports[0].sde_apd));
    assert!(same(beta[3].sde_apd, tables.reports[0].sde_apd));
    assert!(same(beta[0].sde_apd, tables.reports[0].sde_ap), "beta = 0 is SDE-AP");
    assert!(tables.sweeps[1].is_none(), "sweeps are for boxes");
}

#[test]
fn the_report_is_the_same_bytes_on_one_thread_and_two() {
    let file = file();
    let configurations = configurations();
    let files = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let s = pool.install(|| {
            study(&[StudyInput { file: &file, sha256: Some("hash") }], options(&configurations))
                .unwrap()
        });
        render(&s, &Tables::of(&s)).unwrap()
    };
    let (one, two) = (files(1), files(2));
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.name, b.name);
        assert!(a.bytes == b.bytes, "{} differs between 1 and 2 threads", a.name);
    }
    let names: Vec<&str> = one.iter().map(|f| f.name.as_str()).collect();
    for expected in
        ["report.md", "results.json", "table1.csv", "fig3_curves.csv", "fig3.png", "fig3.svg"]
    {
        assert!(names.contains(&expected), "{expected} missing from {names:?}");
    }
    let png = &one.iter().find(|f| f.name == "fig3.png").unwrap().bytes;
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: 3 panels of 480 x 360.
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 1440);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 360);
}
