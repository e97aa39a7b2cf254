//! Planning an episode whose objects are all off the road (issue 16: 10,000 recorded vehicles
//! off the road of a CommonRoad file took over 60 s to report), and locating the problems
//! the way `egolab validate` does. Each step doubles the objects: linear cost doubles the
//! time (`reports/perf.md`).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use egolab_scenario::{Draw, ScenarioFile, Source};
use egolab_sim::Episode;
use std::hint::black_box;

/// `n` replayed objects 500 m and more beside a one-lane road.
fn off_road(n: usize) -> String {
    let mut text = String::from(
        "timing = { duration = 2, eval_horizon = 2 }\n\
         [road]\nlanes = [{ id = \"main\", start = { x = 0, y = 0 }, segments = [{ line = 400 }] }]\n\
         [ego]\nvehicle = { type = \"sedan\" }\ndrive = { route = [\"main\"], s = 10.0, speed = 10.0 }\n",
    );
    for i in 0..n {
        let y = 500.0 + 10.0 * i as f64;
        text.push_str(&format!(
            "[[objects]]\nid = \"o{i}\"\nvehicle = {{ type = \"sedan\" }}\nbehaviour.trajectory.samples = [[0, 0, {y}, 0], [4, 40, {y}, 0]]\n"
        ));
    }
    text
}

/// The number of problems planning finds, located in the file.
fn plan(file: &ScenarioFile) -> usize {
    let scenario = file.resolve(Draw::Lower).expect("valid before planning");
    match Episode::new(&scenario, 0, 0) {
        Ok(_) => 0,
        Err(problems) => file.source().problems_at(problems.0).len(),
    }
}

fn adversarial(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_off_road_objects");
    group.sample_size(10);
    for n in [60, 120, 240, 480] {
        let file = ScenarioFile::from_source(Source::new("off-road.toml", off_road(n))).unwrap();
        assert_eq!(plan(&file), n.min(200) + usize::from(n > 200));
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &file, |b, file| {
            b.iter(|| plan(black_box(file)))
        });
    }
    group.finish();
}

criterion_group!(benches, adversarial);
criterion_main!(benches);
