//! The StarPoly losses (metrics.md, section "StarPoly") on a batch of radii, differentiable:
//! coverage of the aggregated points, accuracy on the visible boundary, tightness.

use crate::sample::Terms;
use candle_core::{DType, Device, Tensor};

/// The weights of accuracy and tightness (the paper's beta and gamma; metrics.md's defaults
/// `w_acc = w_tight = 0.1`, which the paper found by grid search).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossWeights {
    /// `w_acc`, default 0.1.
    pub accuracy: f64,
    /// `w_tight`, default 0.1.
    pub tightness: f64,
}

impl Default for LossWeights {
    fn default() -> Self {
        LossWeights { accuracy: 0.1, tightness: 0.1 }
    }
}

/// A batch's [`Terms`] as tensors `[batch, slots]`.
pub struct TermTensors {
    right: Tensor,
    left: Tensor,
    p: Tensor,
    q: Tensor,
    weight: Tensor,
}

impl TermTensors {
    /// The terms of a batch (all with the same number of slots), coefficients as `dtype`.
    pub fn of(terms: &[&Terms], dtype: DType) -> candle_core::Result<TermTensors> {
        let (b, k) = (terms.len(), terms.first().map_or(0, |t| t.len()));
        let cat_u32 = |f: fn(&Terms) -> &Vec<u32>| -> candle_core::Result<Tensor> {
            let v: Vec<u32> = terms.iter().flat_map(|t| f(t).iter().copied()).collect();
            Tensor::from_vec(v, (b, k), &Device::Cpu)
        };
        let cat_f32 = |f: fn(&Terms) -> &Vec<f32>| -> candle_core::Result<Tensor> {
            let v: Vec<f32> = terms.iter().flat_map(|t| f(t).iter().copied()).collect();
            Tensor::from_vec(v, (b, k), &Device::Cpu)?.to_dtype(dtype)
        };
        Ok(TermTensors {
            right: cat_u32(|t| &t.right)?,
            left: cat_u32(|t| &t.left)?,
            p: cat_f32(|t| &t.p)?,
            q: cat_f32(|t| &t.q)?,
            weight: cat_f32(|t| &t.weight)?,
        })
    }

    /// `b(x) = p / c_l + q / c_r` for every slot, `[batch, slots]`.
    pub fn b(&self, radii: &Tensor) -> candle_core::Result<Tensor> {
        let c_l = radii.gather(&self.left, 1)?;
        let c_r = radii.gather(&self.right, 1)?;
        self.p.div(&c_l)? + self.q.div(&c_r)?
    }
}

/// What a radius in a [`BoxFrame`](crate::BoxFrame)'s units (half the box's longest side) is
/// in metrics.md's (the longest side): tightness, the one loss that depends on the unit, is
/// taken in the latter.
pub const PAPER_UNITS: f64 = 0.5;

/// A batch's losses, each the mean over its objects (scalar tensors).
pub struct Losses {
    /// `L_c`.
    pub coverage: Tensor,
    /// `L_a`.
    pub accuracy: Tensor,
    /// `L_t`.
    pub tightness: Tensor,
    /// `L_c + w_acc L_a + w_tight L_t`.
    pub total: Tensor,
}

/// The losses of `radii` (`[batch, directions]`, in the box frames' units) against the aggregated points `coverage` and
/// the visible boundary points `boundary`. An object without aggregated (or boundary) points
/// has coverage (accuracy) 0, as metrics.md's mean over no points is taken to be.
pub fn losses(
    radii: &Tensor,
    coverage: &TermTensors,
    boundary: &TermTensors,
    weights: LossWeights,
) -> candle_core::Result<Losses> {
    let batch = radii.dim(0)? as f64;
    let l_c = ((coverage.b(radii)? - 1.0)?.relu()? * &coverage.weight)?.sum_all()? / batch;
    let l_a = ((boundary.b(radii)? - 1.0)?.abs()? * &boundary.weight)?.sum_all()? / batch;
    let (l_c, l_a) = (l_c?, l_a?);
    let l_t = (radii.abs()?.mean_all()? * PAPER_UNITS)?;
    let total = ((&l_c + (&l_a * weights.accuracy)?)? + (&l_t * weights.tightness)?)?;
    Ok(Losses { coverage: l_c, accuracy: l_a, tightness: l_t, total })
}
