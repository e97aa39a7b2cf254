//! `egolab eval --format waymo` end to end on a generated Waymo-validation-sized `Objects`
//! pair: 202 contexts of 199 frames (the v1 validation set's 202 segments at 10 Hz), 28
//! labelled objects a frame (1,124,872 ground truths), each detected with probability 0.85
//! plus 0.1 false positives per labelled object (about 1.07M predictions), timed as a whole
//! process (reading both files, building the frames, scoring, the summary):
//! - `t0`: without `--poses`, t = 0 only, as the Waymo files alone allow;
//! - `poses`: with the `--poses` CSV, SDE@t and collisions at 21 times up to 10 s.
//!
//! Run: `cargo bench --bench waymo`; figures go to reports/perf.md.

use criterion::{Criterion, criterion_group, criterion_main};
use egolab_datasets::waymo::{Label, LabelBox, Object, Objects};
use prost::Message;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/support/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

const CONTEXTS: usize = 202;
const FRAMES: usize = 199;
const OBJECTS: usize = 28;

/// An object moving on a straight line in the context's world frame.
struct Mover {
    id: String,
    label_type: i32,
    x: f64,
    y: f64,
    heading: f64,
    speed: f64,
    length: f64,
    width: f64,
}

fn object(
    context: &str,
    micros: i64,
    id: Option<String>,
    label_type: i32,
    b: [f64; 5],
    score: f32,
    points: i32,
) -> Object {
    Object {
        object: Some(Label {
            r#box: Some(LabelBox {
                center_x: Some(b[0]),
                center_y: Some(b[1]),
                center_z: Some(1.0),
                width: Some(b[3]),
                length: Some(b[2]),
                height: Some(1.8),
                heading: Some(b[4]),
            }),
            r#type: Some(label_type),
            id,
            detection_difficulty_level: Some(0),
            num_lidar_points_in_box: Some(points),
        }),
        score: Some(score),
        context_name: Some(context.to_owned()),
        frame_timestamp_micros: Some(micros),
    }
}

/// Writes `gt.bin`, `pred.bin` and `poses.csv` into `dir`.
fn generate(dir: &Path) {
    let mut rng = SplitMix(22);
    let mut gt = std::io::BufWriter::new(std::fs::File::create(dir.join("gt.bin")).unwrap());
    let mut pred = std::io::BufWriter::new(std::fs::File::create(dir.join("pred.bin")).unwrap());
    let mut poses = String::from("context_name,frame_timestamp_micros,x,y,heading\n");
    for c in 0..CONTEXTS {
        let context = format!("segment-{c:04}");
        let movers: Vec<Mover> = (0..OBJECTS)
            .map(|k| {
                let kind = rng.next();
                let (label_type, length, width, speed) = if kind < 0.7 {
                    (1, rng.range(3.8, 5.5), rng.range(1.7, 2.2), rng.range(0.0, 15.0))
                } else if kind < 0.95 {
                    (2, rng.range(0.5, 1.0), rng.range(0.5, 1.0), rng.range(0.0, 1.8))
                } else {
                    (4, rng.range(1.6, 2.0), rng.range(0.5, 0.8), rng.range(2.0, 7.0))
                };
                Mover {
                    id: format!("{context}-obj-{k}"),
                    label_type,
                    x: rng.range(-60.0, 80.0),
                    y: rng.range(-40.0, 40.0),
                    heading: rng.range(-std::f64::consts::PI, std::f64::consts::PI),
                    speed,
                    length,
                    width,
                }
            })
            .collect();
        let (ego_speed, ego_turn) = (rng.range(0.0, 12.0), rng.range(-0.05, 0.05));
        let (mut gt_chunk, mut pred_chunk) = (Vec::new(), Vec::new());
        for f in 0..FRAMES {
            let t = f as f64 * 0.1;
            let micros = 1_550_000_000_000_000 + c as i64 * 100_000_000 + f as i64 * 100_000;
            let ego_heading = ego_turn * t;
            let (ex, ey) = (
                ego_speed * t * (ego_heading / 2.0).cos(),
                ego_speed * t * (ego_heading / 2.0).sin(),
            );
            let _ = writeln!(poses, "{context},{micros},{ex},{ey},{ego_heading}");
            let (cos, sin) = (ego_heading.cos(), ego_heading.sin());
            for m in &movers {
                let (wx, wy) =
                    (m.x + m.speed * t * m.heading.cos(), m.y + m.speed * t * m.heading.sin());
                let (dx, dy) = (wx - ex, wy - ey);
                let b = [
                    cos * dx + sin * dy,
                    -sin * dx + cos * dy,
                    m.length,
                    m.width,
                    m.heading - ego_heading,
                ];
                let points = rng.range(0.0, 400.0) as i32;
                gt_chunk.push(object(
                    &context,
                    micros,
                    Some(m.id.clone()),
                    m.label_type,
                    b,
                    1.0,
                    points,
                ));
                if rng.next() < 0.85 {
                    let jitter = [
                        rng.range(-0.3, 0.3),
                        rng.range(-0.3, 0.3),
                        rng.range(0.95, 1.1),
                        rng.range(0.95, 1.1),
                    ];
                    let d = [
                        b[0] + jitter[0],
                        b[1] + jitter[1],
                        b[2] * jitter[2],
                        b[3] * jitter[3],
                        b[4] + rng.range(-0.05, 0.05),
                    ];
                    pred_chunk.push(object(
                        &context,
                        micros,
                        None,
                        m.label_type,
                        d,
                        rng.next() as f32,
                        0,
                    ));
                }
                if rng.next() < 0.1 {
                    let d = [rng.range(-60.0, 80.0), rng.range(-40.0, 40.0), 4.5, 1.9, 0.0];
                    pred_chunk.push(object(
                        &context,
                        micros,
                        None,
                        1,
                        d,
                        (rng.next() * 0.4) as f32,
                        0,
                    ));
                }
            }
        }
        // Serialized `Objects` messages concatenate into one (their repeated field appends).
        gt.write_all(&Objects { objects: gt_chunk }.encode_to_vec()).unwrap();
        pred.write_all(&Objects { objects: pred_chunk }.encode_to_vec()).unwrap();
    }
    std::fs::write(dir.join("poses.csv"), poses).unwrap();
}

fn bench_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-waymo-validation");
    if !dir.join("poses.csv").exists() {
        std::fs::create_dir_all(&dir).unwrap();
        generate(&dir);
    }
    dir
}

fn waymo_validation(c: &mut Criterion) {
    let dir = bench_dir();
    for name in ["gt.bin", "pred.bin"] {
        let size_mb = std::fs::metadata(dir.join(name)).unwrap().len() as f64 / 1e6;
        eprintln!("{name}: {size_mb:.0} MB");
    }
    let mut group = c.benchmark_group("eval_waymo_validation_sized");
    group.sample_size(10);
    for (name, with_poses) in [("t0", false), ("poses", true)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut cmd = Command::new(env!("CARGO_BIN_EXE_egolab"));
                cmd.args(["eval", "--format", "waymo", "--gt"])
                    .arg(dir.join("gt.bin"))
                    .arg("--pred")
                    .arg(dir.join("pred.bin"));
                if with_poses {
                    cmd.arg("--poses").arg(dir.join("poses.csv"));
                }
                let out = cmd.output().unwrap();
                assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, waymo_validation);
criterion_main!(benches);
