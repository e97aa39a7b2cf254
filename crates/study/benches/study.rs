//! Study throughput: episodes of `scenarios/paper-study.toml` simulated once and scored by
//! all 20 default configurations (5 presets x box, CVC, learned and oracle StarPoly: SDE@t and collisions at 21
//! times, AP at every time, box IoU and the delta/beta sweeps where they apply), on the
//! default rayon pool. Throughput is in episodes; pair-times per episode are printed once, so
//! that pair-times per second follow.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use egolab_scenario::ScenarioFile;
use egolab_study::correlation::{StudyInput, StudyOptions, default_configurations, study};
use std::hint::black_box;
use std::path::Path;

const EPISODES: u64 = 4;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-study.toml");
    let file = ScenarioFile::load(&path).unwrap();
    let configurations = default_configurations();
    let files = [StudyInput::from(&file)];
    let options = StudyOptions {
        episodes: Some(EPISODES),
        seed: None,
        configurations: &configurations,
        records: false,
        progress: None,
        closed_loop: false,
    };
    let once = study(&files, options).unwrap();
    eprintln!(
        "paper-study: {} pair-times over {} configurations per episode",
        once.pair_times() / EPISODES,
        configurations.len()
    );
    let mut group = c.benchmark_group("study");
    group.sample_size(10);
    group.throughput(Throughput::Elements(EPISODES));
    group.bench_function("paper_study_episodes", |b| {
        b.iter(|| black_box(study(&files, options).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
