//! The learned StarPoly's inference cost: the shipped network on one detection's crop (what
//! `starpoly-learned` does per object), on a batch of 16, and the crop itself.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use egolab_geom::{Box2, Vec2};
use egolab_starnet::{Crop, shipped};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let net = shipped();
    let bbox = Box2::new(Vec2::new(12.0, -3.0), 4.6, 1.9, 0.2).unwrap();
    // A frame's scan: 60 returns along the box's near sides and 400 elsewhere.
    let mut scan: Vec<Vec2> =
        (0..60).map(|k| Vec2::new(9.8 + 0.07 * k as f64, -3.9 + 0.01 * k as f64)).collect();
    scan.extend((0..400).map(|k| Vec2::from_angle(k as f64 * 0.0157) * 30.0));
    let crop = Crop::new(&bbox, &scan, Vec2::ZERO, net.config().points);
    let mut group = c.benchmark_group("starpoly_learned");
    group.throughput(Throughput::Elements(1));
    group.bench_function("crop", |b| {
        b.iter(|| Crop::new(black_box(&bbox), black_box(&scan), Vec2::ZERO, 128))
    });
    group.bench_function("predict_one", |b| b.iter(|| net.predict(black_box(&[&crop])).unwrap()));
    let batch: Vec<&Crop> = vec![&crop; 16];
    group.throughput(Throughput::Elements(16));
    group
        .bench_function("predict_batch_16", |b| b.iter(|| net.predict(black_box(&batch)).unwrap()));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
