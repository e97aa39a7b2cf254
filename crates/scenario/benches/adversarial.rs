//! The scenario reader on the worst inputs found (issue 16): many problems in one file. The
//! probe of `36d1b79` measured 17.6 s for 3,000 bad lane references and 570 s for 10,000
//! (every problem re-parsed the file). Each group doubles the input: linear cost doubles the
//! time, and `reports/perf.md` gives the ratios.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use egolab_scenario::{ScenarioFile, Source};
use std::hint::black_box;
use std::path::Path;

const HEADER: &str = "[road]\nlanes = [{ id = \"main\", start = { x = 0, y = 0 }, segments = [{ line = 400 }] }]\n\
                      [ego]\nvehicle = { type = \"sedan\" }\ndrive = { route = [\"main\"], s = 10.0, speed = 10.0 }\n";

/// `n` objects, each following a lane that does not exist: `n` problems, a table each.
fn bad_lane_references(n: usize) -> String {
    let mut text = String::from(HEADER);
    for i in 0..n {
        text.push_str(&format!(
            "[[objects]]\nid = \"o{i}\"\nvehicle = {{ type = \"sedan\" }}\nbehaviour.follow = {{ route = [\"nowhere{i}\"], s = 10.0, speed = 5.0 }}\n"
        ));
    }
    text
}

/// The same problems with every object on one line (the worst case for columns).
fn one_line(n: usize) -> String {
    let objects: Vec<String> = (0..n)
        .map(|i| format!("{{ id = \"o{i}\", vehicle = {{ type = \"sedan\" }}, behaviour = {{ follow = {{ route = [\"nowhere{i}\"], s = 10.0, speed = 5.0 }} }} }}"))
        .collect();
    format!("objects = [{}]\n{HEADER}", objects.join(", "))
}

fn read(text: &str) -> usize {
    let source = Source::new("adversarial.toml", text);
    match ScenarioFile::from_source_with_presets(source, Path::new(".")) {
        Ok(_) => 0,
        Err(err) => err.problems().len(),
    }
}

fn adversarial(c: &mut Criterion) {
    for (name, make) in [
        ("bad_lane_references", bad_lane_references as fn(usize) -> String),
        ("bad_lane_references_on_one_line", one_line),
    ] {
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for n in [2_500, 5_000, 10_000, 20_000] {
            let text = make(n);
            assert_eq!(read(&text), 201, "200 problems listed and a count of the rest");
            group.throughput(Throughput::Bytes(text.len() as u64));
            group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
                b.iter(|| read(black_box(text)))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, adversarial);
criterion_main!(benches);
