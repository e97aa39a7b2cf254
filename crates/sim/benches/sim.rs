//! Simulation speed: one 20 s episode (400 steps of 0.05 s) of 30 road users on a four-lane
//! road, planned then stepped through rapier, without lidar; and `scenarios/dense-urban.toml`
//! (32 road users) with its lidar. Throughput is in steps per second:
//! simulated seconds per wall second are that times 0.05 (issue 3 asks for 1000x real time,
//! i.e. 20,000 steps/s, on one core).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;
use std::fmt::Write;
use std::hint::black_box;

const KINDS: [&str; 6] = ["sedan", "suv", "van", "pickup", "truck", "bus"];

/// The ego and 29 objects: 7 or 8 per lane, 25 m apart, each with a speed change.
fn scenario() -> String {
    let mut text =
        String::from("timing = { duration = 10, eval_horizon = 10 }\n[road]\nlanes = [\n");
    for lane in 0..4 {
        let _ = writeln!(
            text,
            "  {{ id = \"l{lane}\", start = {{ x = 0, y = {} }}, segments = [{{ line = 300 }}, {{ arc = {{ radius = 500, angle = 0.3 }} }}, {{ line = 400 }}] }},",
            3.5 * lane as f64
        );
    }
    text.push_str("]\n[ego]\nvehicle = { type = \"sedan\" }\ndrive = { route = [\"l0\"], s = 5, speed = 12 }\n");
    for idx in 0..29 {
        let (lane, slot) = (idx % 4, idx / 4);
        let _ = writeln!(
            text,
            "[[objects]]\nid = \"o{idx}\"\nvehicle = {{ type = \"{}\" }}\nbehaviour.follow = {{ route = [\"l{lane}\"], s = {}, speed = {}, speed_changes = [{{ at = {}, speed = {} }}] }}",
            KINDS[idx % KINDS.len()],
            30.0 + 25.0 * slot as f64,
            10.0 + (idx % 5) as f64,
            2.0 + (idx % 7) as f64,
            9.0 + (idx % 4) as f64,
        );
    }
    text
}

fn bench(c: &mut Criterion) {
    let file = ScenarioFile::from_source(Source::new("bench.toml", scenario())).unwrap();
    let scenario = file.resolve(Draw::Episode { seed: 0, episode: 0 }).unwrap();
    let mut episode = Episode::new(&scenario, 0, 0).unwrap();
    assert_eq!(episode.actors.len(), 30);
    episode.lidar = None;
    let mut group = c.benchmark_group("sim");
    group.throughput(Throughput::Elements(episode.steps));
    group.bench_function("run_20s_30_users", |b| b.iter(|| black_box(episode.run())));
    group.bench_function("plan_30_users", |b| {
        b.iter(|| black_box(Episode::new(&scenario, 0, 0).unwrap()))
    });

    // dense-urban with its lidar (1800 rays, 10 scans a second): issue 4 asks for 200x real
    // time, i.e. 4,000 steps/s.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/dense-urban.toml");
    let file = ScenarioFile::load(std::path::Path::new(path)).unwrap();
    let scenario = file.resolve(Draw::Episode { seed: file.seed(), episode: 0 }).unwrap();
    let episode = Episode::new(&scenario, file.seed(), 0).unwrap();
    group.throughput(Throughput::Elements(episode.steps));
    group.bench_function("run_dense_urban_with_lidar", |b| b.iter(|| black_box(episode.run())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
