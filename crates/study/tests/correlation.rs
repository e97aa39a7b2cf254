//! The collision correlation study against the plain run of each configuration: the same
//! metrics whichever way the episodes are split and merged, and the same bytes on any number
//! of threads.

use egolab_metrics::Report;
use egolab_scenario::{Detector, ScenarioFile, ShapeKind};
use egolab_study::correlation::{
    Configuration, NEAR_M, StudyInput, StudyOptions, Tables, TimeKey, render, study,
};
use egolab_study::{RunOptions, run};
use std::collections::BTreeMap;
use std::path::Path;

/// Three episodes of the cut-in scenario with its detector presets beside it.
fn file() -> ScenarioFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/cut-in.toml");
    ScenarioFile::load(&path).unwrap()
}

fn configurations() -> Vec<Configuration> {
    [
        ("pvrcnn-like", ShapeKind::Box),
        ("pvrcnn-like", ShapeKind::StarpolyOracle),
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
        // Fig. 4 and the breakdown by distance, from the run's pairs: SDE@t of the objects
        // within 10 m at t = 0, and every pair-time's case by its bucket at t = 0.
        let mut near: BTreeMap<TimeKey, (f64, u64)> = BTreeMap::new();
        let mut by_distance: BTreeMap<(usize, TimeKey), [u64; 4]> = BTreeMap::new();
        for named in &out.pairs {
            let (frame, pair) = (frames[named.frame.as_str()], &named.result);
            let d = (frame.ground_truth()[pair.gt_idx].bbox.center()
                - frame.ego().poses[0].pose.position)
                .length();
            let bucket = egolab_scenario::BUCKETS
                .iter()
                .position(|[lo, hi]| *lo <= d && d < *hi)
                .unwrap_or(egolab_scenario::BUCKETS.len());
            for at in &pair.by_t {
                let t = TimeKey::of(at.t_s);
                if d < NEAR_M {
                    let e = near.entry(t).or_default();
                    e.0 += at.sde.value();
                    e.1 += 1;
                }
                let counts = by_distance.entry((bucket, t)).or_default();
                counts[0] += 1;
                match (at.gt_collision, at.pred_collision) {
                    (true, true) => counts[1] += 1,
                    (false, true) => counts[2] += 1,
                    (true, false) => counts[3] += 1,
                    (false, false) => {}
                }
            }
        }
        let ours = &s.results[idx].near;
        assert_eq!(ours.keys().collect::<Vec<_>>(), near.keys().collect::<Vec<_>>());
        for (t, (sum, n)) in &near {
            assert_eq!(ours[t].1, *n, "{} at {}", c.name(), t.seconds());
            assert!((ours[t].0 - sum).abs() < 1e-9);
        }
        if let Some(breakdown) = &s.results[idx].breakdown {
            let got: BTreeMap<(usize, TimeKey), [u64; 4]> = breakdown
                .by_distance
                .iter()
                .map(|(k, s)| (*k, [s.pairs, s.tp, s.fp, s.fn_]))
                .collect();
            assert_eq!(got, by_distance, "{}", c.name());
            // Every pair-time is of one encounter type: the types add up to the curve.
            for point in &tables.curve {
                let t = TimeKey::of(point.t_s);
                let cases: u64 = breakdown
                    .by_encounter
                    .iter()
                    .filter(|((_, at), _)| *at == t)
                    .map(|(_, s)| s.cases())
                    .sum();
                assert_eq!(cases, point.sums.cases(), "t = {}", point.t_s);
            }
            let total: u64 = tables.curve.iter().map(|p| p.sums.cases()).sum();
            assert_eq!(breakdown.cases(), total, "the road users' cases are every case");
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

/// The report of `file`'s study on `threads` threads.
fn report_on(file: &ScenarioFile, threads: usize) -> Vec<egolab_study::correlation::ReportFile> {
    let configurations = configurations();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let s = pool.install(|| {
        study(&[StudyInput { file, sha256: Some("hash") }], options(&configurations)).unwrap()
    });
    render(&s, &Tables::of(&s)).unwrap()
}

#[test]
fn a_generated_study_is_the_same_bytes_on_one_thread_and_two() {
    // Three episodes of generated scenes: each scene is drawn from the episode's own seed,
    // whichever thread draws it.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/urban-generated.toml");
    let file = ScenarioFile::load(&path).unwrap();
    let (one, two) = (report_on(&file, 1), report_on(&file, 2));
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        assert!(a.bytes == b.bytes, "{} differs between 1 and 2 threads", a.name);
    }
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

#[test]
fn a_finding_on_too_few_cases_says_so_and_states_its_count() {
    // Three episodes of the cut-in: Fig. 3's curve has fewer than 100 collision cases at
    // some time, so its finding and its correlations give no verdict; Table 1's line names
    // its TP and FP/FN counts, which it takes from the metrics' per-time table.
    let file = file();
    let configurations = configurations();
    let s = study(&[StudyInput { file: &file, sha256: None }], options(&configurations)).unwrap();
    let tables = Tables::of(&s);
    let fewest = tables.curve.iter().map(|p| p.sums.cases()).min().unwrap();
    assert!(fewest < 100, "the small study must be thin: {fewest}");
    let files = render(&s, &tables).unwrap();
    let json = &files.iter().find(|f| f.name == "results.json").unwrap().bytes;
    let results: serde_json::Value = serde_json::from_slice(json).unwrap();
    let findings: Vec<&str> =
        results["findings"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    let line = |start: &str| *findings.iter().find(|f| f.starts_with(start)).unwrap();
    let fig3 = line("Fig. 3");
    assert!(fig3.contains(&format!("{fewest} to ")), "{fig3}");
    assert!(fig3.contains("insufficient evidence"), "{fig3}");
    assert!(line("Correlation of mSDE@t").contains("insufficient evidence"));
    let by_t = &tables.reports[0].collision_by_t;
    let tp: u64 = by_t.iter().map(|c| c.summary.tp).sum();
    let fpfn: u64 = by_t.iter().map(|c| c.summary.fp + c.summary.fn_).sum();
    let table1 = line("Table 1");
    assert!(table1.contains(&format!("{tp} TP and {fpfn} FP/FN cases")), "{table1}");
    assert_eq!(table1.contains("insufficient evidence"), tp.min(fpfn) < 100, "{table1}");
}
