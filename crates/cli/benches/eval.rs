//! `egolab eval` end to end on generated files of 100,000 known pairs x 21 times (boxes and
//! star polygons mixed; IoU, collisions and SDE-AP@t included; summary output; parsing
//! included), timed as a whole process. Two mixes:
//! - `mixed`: box ground truth; one detection in 10 is a 256-vertex star polygon (353 MB);
//! - `heavy`: half the ground truths have 32-vertex outlines, one detection in 5 is a
//!   256-vertex star polygon (522 MB).
//!
//! Run: `cargo bench --bench eval`; figures go to reports/perf.md.

use criterion::{Criterion, criterion_group, criterion_main};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/support/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

const FRAMES: usize = 5_000;
const OBJECTS: usize = 20;
const TIMES: usize = 21;

/// What a generated file holds besides boxes.
struct Mix {
    name: &'static str,
    /// One detection in this many is a 256-vertex star polygon (with its box).
    star_every: usize,
    /// One ground truth in this many has a 32-vertex outline, if any.
    outline_every: Option<usize>,
}

const MIXES: [Mix; 2] = [
    Mix { name: "mixed", star_every: 10, outline_every: None },
    Mix { name: "heavy", star_every: 5, outline_every: Some(2) },
];

fn poses(s: &mut String, x0: f64, y0: f64, theta0: f64, speed: f64, turn: f64) {
    s.push_str("\"poses\": [");
    for k in 0..TIMES {
        let t = k as f64 * 0.5;
        let theta = theta0 + turn * t;
        let (x, y) = (x0 + speed * t * theta.cos(), y0 + speed * t * theta.sin());
        let _ = write!(
            s,
            "{}{{\"t\": {t}, \"x\": {x}, \"y\": {y}, \"theta\": {theta}}}",
            if k > 0 { ", " } else { "" }
        );
    }
    s.push(']');
}

fn ring(s: &mut String, key: &str, pts: &[(f64, f64)]) {
    let _ = write!(s, "\"boundary\": {{\"{key}\": [");
    for (i, (x, y)) in pts.iter().enumerate() {
        let _ = write!(s, "{}[{x}, {y}]", if i > 0 { ", " } else { "" });
    }
    s.push_str("]}");
}

/// Points around (x, y) at heading theta: `n` radii from `radius(i)` on evenly spread angles.
fn around(
    x: f64,
    y: f64,
    theta: f64,
    n: usize,
    radius: impl Fn(usize, f64) -> f64,
) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let r = radius(i, a);
            (x + r * (a + theta).cos(), y + r * (a + theta).sin())
        })
        .collect()
}

fn generate(path: &Path, mix: &Mix) {
    let mut rng = SplitMix(100_000);
    let mut s = String::with_capacity(400 << 20);
    s.push_str("{\"format\": \"egolab.frames/1\", \"frames\": [\n");
    for f in 0..FRAMES {
        let _ = write!(
            s,
            "{}{{\"id\": \"frame-{f}\", \"ego\": {{\"length\": 4.8, \"width\": 2.0, ",
            if f > 0 { ",\n" } else { "" }
        );
        poses(&mut s, 0.0, 0.0, 0.0, 10.0, rng.range(-0.02, 0.02));
        s.push_str("}, \"ground_truth\": [");
        let mut objects = Vec::new();
        for g in 0..OBJECTS {
            let (x, y, theta) =
                (rng.range(-40.0, 60.0), rng.range(-20.0, 20.0), rng.range(-0.3, 0.3));
            let (l, w) = (rng.range(3.8, 5.2), rng.range(1.7, 2.1));
            objects.push((x, y, theta, l, w));
            let _ = write!(
                s,
                "{}{{\"id\": \"obj-{g}\", \"box\": {{\"x\": {x}, \"y\": {y}, \"length\": {l}, \"width\": {w}, \"theta\": {theta}}}, ",
                if g > 0 { ", " } else { "" }
            );
            if mix.outline_every.is_some_and(|every| g % every == 0) {
                // A rounded-rectangle car outline: the box's support function shrunk at the corners.
                let pts = around(x, y, theta, 32, |_, a| {
                    let (c, sn) = (a.cos().abs().max(1e-9), a.sin().abs().max(1e-9));
                    0.97 * (0.5 * l / c).min(0.5 * w / sn)
                });
                ring(&mut s, "polygon", &pts);
                s.push_str(", ");
            }
            poses(&mut s, x, y, theta, rng.range(0.0, 15.0), rng.range(-0.05, 0.05));
            s.push('}');
        }
        s.push_str("], \"detections\": [");
        for (g, &(x, y, theta, l, w)) in objects.iter().enumerate() {
            let (dx, dy) = (rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
            let (dl, dw) = (l * rng.range(0.95, 1.1), w * rng.range(0.95, 1.1));
            let _ = write!(
                s,
                "{}{{\"score\": {}, \"object_id\": \"obj-{g}\", \"box\": {{\"x\": {}, \"y\": {}, \"length\": {dl}, \"width\": {dw}, \"theta\": {}}}",
                if g > 0 { ", " } else { "" },
                rng.next(),
                x + dx,
                y + dy,
                theta + rng.range(-0.05, 0.05)
            );
            if g % mix.star_every == 0 {
                let noise: Vec<f64> = (0..256).map(|_| rng.range(0.9, 1.1)).collect();
                let pts = around(x + dx, y + dy, theta, 256, |i, a| {
                    let (c, sn) = (a.cos().abs().max(1e-9), a.sin().abs().max(1e-9));
                    noise[i] * (0.5 * dl / c).min(0.5 * dw / sn)
                });
                s.push_str(", ");
                ring(&mut s, "polygon", &pts);
            }
            s.push('}');
        }
        for _ in 0..2 {
            let _ = write!(
                s,
                ", {{\"score\": {}, \"box\": {{\"x\": {}, \"y\": {}, \"length\": 4.5, \"width\": 1.9, \"theta\": 0.0}}}}",
                rng.next() * 0.4,
                rng.range(-40.0, 60.0),
                rng.range(-20.0, 20.0)
            );
        }
        s.push_str("]}");
    }
    s.push_str("\n]}\n");
    std::fs::write(path, s).unwrap();
}

fn bench_file(mix: &Mix) -> PathBuf {
    let name = format!("bench-eval-100k-{}.json", mix.name);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("target").join(name);
    if !path.exists() {
        generate(&path, mix);
    }
    path
}

fn eval_100k(c: &mut Criterion) {
    let mut group = c.benchmark_group("eval_100k_pairs_21_times");
    group.sample_size(10);
    for mix in &MIXES {
        let path = bench_file(mix);
        let size_mb = std::fs::metadata(&path).unwrap().len() as f64 / 1e6;
        eprintln!("{}: {size_mb:.0} MB", path.display());
        group.bench_function(mix.name, |b| {
            b.iter(|| {
                let out = Command::new(env!("CARGO_BIN_EXE_egolab"))
                    .arg("eval")
                    .arg(&path)
                    .output()
                    .unwrap();
                assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, eval_100k);
criterion_main!(benches);
