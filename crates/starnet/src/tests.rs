//! The network's own properties: order invariance, weights round trips, training lowering
//! the loss.

use crate::{
    Crop, LossWeights, NetConfig, Sample, StarNet, StarNetError, TrainOptions, Trainer, evaluate,
};
use candle_core::{Device, Tensor};
use egolab_geom::{Box2, Vec2};

fn small() -> NetConfig {
    NetConfig { points: 16, encoder: vec![8, 16], hidden: 16, directions: 32 }
}

#[test]
fn the_output_ignores_the_order_of_the_points() {
    // The same 16 points in two orders (reversed, and rotated by 5): a max-pool over shared
    // per-point layers gives the same numbers, bit for bit.
    let net = StarNet::new(small(), 3).unwrap();
    let xy: Vec<f32> = (0..32).map(|k| ((k * 37 % 23) as f32 - 11.0) / 10.0).collect();
    let pairs: Vec<[f32; 2]> = xy.chunks(2).map(|c| [c[0], c[1]]).collect();
    let reversed: Vec<f32> = pairs.iter().rev().flatten().copied().collect();
    let rotated: Vec<f32> = pairs.iter().cycle().skip(5).take(16).flatten().copied().collect();
    let extras = Tensor::new(&[[1.0f32, 0.4, 0.6, -0.8]], &Device::Cpu).unwrap();
    let run = |v: Vec<f32>| {
        let points = Tensor::from_vec(v, (1, 16, 2), &Device::Cpu).unwrap();
        net.forward(&points, &extras, false).unwrap().to_vec2::<f32>().unwrap()
    };
    let want = run(xy.clone());
    assert_eq!(run(reversed), want);
    assert_eq!(run(rotated), want);
    // And an untrained network's outputs are near zero (the box), not all zero.
    assert!(want[0].iter().all(|o| o.abs() < 0.05) && want[0].iter().any(|o| *o != 0.0));
}

#[test]
fn the_crop_ignores_the_order_of_the_scan() {
    let bbox = Box2::new(Vec2::new(5.0, 1.0), 4.0, 2.0, 0.3).unwrap();
    let scan: Vec<Vec2> =
        (0..40).map(|k| Vec2::new(3.5 + 0.08 * k as f64, 0.2 + 0.04 * k as f64)).collect();
    let mut shuffled = scan.clone();
    shuffled.reverse();
    shuffled.swap(3, 17);
    let a = Crop::new(&bbox, &scan, Vec2::ZERO, 16);
    assert_eq!(a, Crop::new(&bbox, &shuffled, Vec2::ZERO, 16));
}

#[test]
fn weights_round_trip_through_safetensors_and_bad_files_are_refused() {
    let net = StarNet::new(small(), 11).unwrap();
    let bytes = net.to_safetensors().unwrap();
    let back = StarNet::from_safetensors(&bytes).unwrap();
    assert_eq!(back.config(), net.config());
    let bbox = Box2::new(Vec2::new(8.0, 0.0), 4.5, 1.8, 0.0).unwrap();
    let crop = Crop::new(&bbox, &[Vec2::new(5.8, 0.3), Vec2::new(5.8, -0.6)], Vec2::ZERO, 16);
    assert_eq!(net.predict(&[&crop]).unwrap(), back.predict(&[&crop]).unwrap());
    assert!(matches!(StarNet::from_safetensors(b"not weights"), Err(StarNetError::Format(_))));
    // A safetensors file of someone else's (no egolab format in its header).
    let other =
        safetensors::serialize([("w", Tensor::new(&[1.0f32], &Device::Cpu).unwrap())], None)
            .unwrap();
    let err = StarNet::from_safetensors(&other).unwrap_err().to_string();
    assert!(err.contains("egolab.starnet/1"), "{err}");
}

#[test]
fn bad_sizes_are_refused() {
    let bad = NetConfig { encoder: vec![], ..small() };
    assert!(matches!(StarNet::new(bad, 0), Err(StarNetError::Config(_))));
}

/// A 4 x 2 m detection box at the origin around an object that is really 3 x 1.4 m and
/// centred 0.3 m ahead of the box's centre, its near side seen from 10 m to the right.
fn sample(k: usize) -> Sample {
    let bbox = Box2::new(Vec2::ZERO, 4.0, 2.0, 0.0).unwrap();
    let mut aggregated = Vec::new();
    for i in 0..30 {
        let s = i as f64 / 29.0;
        for (x, y) in [(-1.2 + 3.0 * s, 0.7), (-1.2 + 3.0 * s, -0.7)] {
            aggregated.push(Vec2::new(x, y));
        }
        aggregated.push(Vec2::new(-1.2, -0.7 + 1.4 * s));
        aggregated.push(Vec2::new(1.8, -0.7 + 1.4 * s));
    }
    // This frame sees the right side, a little differently each time.
    let visible: Vec<Vec2> =
        (0..20).map(|i| Vec2::new(-1.2 + 0.15 * i as f64 + 0.01 * k as f64, -0.7)).collect();
    Sample::new(&bbox, (&visible, Vec2::new(0.0, -10.0)), (&aggregated, &visible), (16, 32))
}

#[test]
fn training_shrinks_an_oversized_box_onto_the_object_it_holds() {
    // The box's own radii cover every point (coverage 0) but are loose: tightness (and the
    // accuracy on the visible side) pull the radii in until the object's outline binds, so
    // the loss falls well below the box's within a few hundred steps.
    let data: Vec<Sample> = (0..8).map(sample).collect();
    let weights = LossWeights::default();
    let boxes = evaluate(None, &data, weights, 8).unwrap();
    assert_eq!(boxes.coverage, 0.0);
    let options = TrainOptions { batch: 8, learning_rate: 3e-3, ..TrainOptions::default() };
    let mut trainer = Trainer::new(StarNet::new(small(), 5).unwrap(), options).unwrap();
    for _ in 0..150 {
        trainer.epoch(&data, &mut || {}).unwrap();
    }
    let learned = evaluate(Some(trainer.net()), &data, weights, 8).unwrap();
    assert!(learned.total < 0.8 * boxes.total, "{learned:?} vs the boxes' {boxes:?}");
    assert!(learned.coverage < 0.01, "{learned:?}");
    // The same seed and data give the same weights.
    let mut again = Trainer::new(StarNet::new(small(), 5).unwrap(), options).unwrap();
    for _ in 0..150 {
        again.epoch(&data, &mut || {}).unwrap();
    }
    assert_eq!(again.net().to_safetensors().unwrap(), trainer.net().to_safetensors().unwrap());
}

#[test]
fn the_shipped_model_reads_and_predicts_simple_polygons() {
    let net = crate::shipped();
    assert_eq!(net.config().directions, 256);
    let bbox = Box2::new(Vec2::new(12.0, -3.0), 4.6, 1.9, 0.2).unwrap();
    let scan: Vec<Vec2> =
        (0..30).map(|k| Vec2::new(9.8 + 0.15 * k as f64, -3.9 + 0.01 * k as f64)).collect();
    let crop = Crop::new(&bbox, &scan, Vec2::ZERO, net.config().points);
    let star = &net.predict(&[&crop]).unwrap()[0];
    assert!(star.to_polygon().is_ok());
}
