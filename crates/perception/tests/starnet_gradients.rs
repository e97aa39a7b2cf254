//! The learned StarPoly's losses (candle tensors, `egolab-starnet`) against the reference
//! implementation of metrics.md's StarPoly section (`starpoly_loss`, plain f64): the same
//! values, and autograd's gradients equal to central finite differences of the reference.

use candle_core::{DType, Device, Tensor, Var};
use egolab_geom::{Pose2, StarPolygon, Vec2, square_directions};
use egolab_perception::starpoly_loss::{accuracy, coverage, tightness};
use egolab_starnet::{LossWeights, TermTensors, Terms, losses};

const N: usize = 64;

/// A lumpy star: radii 0.6 to 1.4 in a pattern, at (3, -2) turned 0.4, 1.5 m per unit.
fn radii() -> Vec<f64> {
    (0..N).map(|i| 1.0 + 0.4 * ((i as f64) * 0.7).sin() * ((i as f64) * 0.13).cos()).collect()
}

fn star(radii: &[f64]) -> StarPolygon {
    StarPolygon::new(Pose2::new(3.0, -2.0, 0.4), 1.5, radii.to_vec()).unwrap()
}

/// World points around the star: some inside, some outside, at awkward angles.
fn points(count: usize, spread: f64, offset: f64) -> Vec<Vec2> {
    let pose = Pose2::new(3.0, -2.0, 0.4);
    (0..count)
        .map(|k| {
            let a = k as f64 * 2.399 + offset;
            let r = 1.5 * (0.3 + spread * ((k * 7 % 11) as f64 / 10.0));
            pose.to_world(Vec2::from_angle(a) * r)
        })
        .collect()
}

fn terms(world: &[Vec2]) -> Terms {
    let s = star(&radii());
    let local: Vec<Vec2> = world.iter().map(|x| s.center().to_local(*x) * (1.0 / 1.5)).collect();
    Terms::new(&local, &square_directions(N), world.len())
}

/// Each loss's value and gradient in the radii, by candle.
fn candle_losses(aggregated: &[Vec2], boundary: &[Vec2]) -> [(f64, Vec<f64>); 3] {
    let (tc, tb) = (terms(aggregated), terms(boundary));
    let (tc, tb) = (
        TermTensors::of(&[&tc], DType::F64).unwrap(),
        TermTensors::of(&[&tb], DType::F64).unwrap(),
    );
    let var = Var::from_tensor(&Tensor::from_vec(radii(), (1, N), &Device::Cpu).unwrap()).unwrap();
    let l = losses(var.as_tensor(), &tc, &tb, LossWeights::default()).unwrap();
    [l.coverage, l.accuracy, l.tightness].map(|t| {
        let value = t.to_scalar::<f64>().unwrap();
        let grads = t.backward().unwrap();
        let grad = grads.get(var.as_tensor()).unwrap().flatten_all().unwrap().to_vec1().unwrap();
        (value, grad)
    })
}

#[test]
fn the_tensor_losses_match_the_reference_in_value_and_gradient() {
    let aggregated = points(60, 1.2, 0.0);
    let boundary = points(25, 0.9, 0.5);
    let reference: [&dyn Fn(&StarPolygon) -> f64; 3] = [
        &|s| coverage(s, &aggregated),
        &|s| accuracy(s, &boundary),
        // The star's unit is 1.5 m: half the longest side of a 3 m box, as egolab's are.
        &|s| tightness(s, 3.0),
    ];
    let got = candle_losses(&aggregated, &boundary);
    let base = radii();
    for (name, (f, (value, grad))) in
        ["coverage", "accuracy", "tightness"].iter().zip(reference.iter().zip(&got))
    {
        let want = f(&star(&base));
        // The terms' coefficients are stored as f32: agreement to about 1e-7 relative.
        assert!((value - want).abs() < 1e-6 * want.abs().max(1.0), "{name}: {value} vs {want}");
        assert!(want > 0.0, "{name} is 0 here: a vacuous check");
        let h = 1e-6;
        for i in 0..N {
            let mut up = base.clone();
            let mut down = base.clone();
            up[i] += h;
            down[i] -= h;
            let fd = (f(&star(&up)) - f(&star(&down))) / (2.0 * h);
            assert!(
                (grad[i] - fd).abs() < 1e-4 * fd.abs().max(1e-2),
                "{name}, radius {i}: autograd {} vs finite difference {fd}",
                grad[i]
            );
        }
        // Coverage and accuracy move only the radii of wedges that hold points.
        assert!(grad.iter().any(|g| *g != 0.0), "{name}: no gradient");
    }
}
