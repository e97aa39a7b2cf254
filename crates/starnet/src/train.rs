//! Training: Adam on the StarPoly losses over shuffled batches, seeded.

use crate::error::StarNetError;
use crate::loss::{LossWeights, Losses, TermTensors, losses};
use crate::net::{Batch, StarNet};
use crate::sample::Sample;
use candle_core::{DType, Tensor};
use egolab_geom::square_directions;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// How to train (defaults: the paper's Adam, beta1 0.9, beta2 0.99, learning rate 1e-3,
/// batches of 64, and its loss weights; 4 epochs over the data: on the default data the
/// held-out loss stops falling after the second or third, `reports/starpoly-training/`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainOptions {
    /// Passes over the training samples.
    pub epochs: usize,
    /// Samples per step (the paper: 64).
    pub batch: usize,
    /// Adam's learning rate.
    pub learning_rate: f64,
    /// Adam's first-moment decay.
    pub beta1: f64,
    /// Adam's second-moment decay.
    pub beta2: f64,
    /// Adam's epsilon.
    pub epsilon: f64,
    /// The losses' weights.
    pub weights: LossWeights,
    /// Seeds the order of the samples in each epoch (and the mirroring).
    pub seed: u64,
    /// Show each sample mirrored across its box's axis with probability 1/2, drawn afresh
    /// each epoch ([`Sample::mirrored`]): on by default.
    pub mirror: bool,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            epochs: 4,
            batch: 64,
            learning_rate: 1e-3,
            beta1: 0.9,
            beta2: 0.99,
            epsilon: 1e-8,
            weights: LossWeights::default(),
            seed: 0,
            mirror: true,
        }
    }
}

/// Mean losses over samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossValues {
    /// `L`.
    pub total: f64,
    /// `L_c`.
    pub coverage: f64,
    /// `L_a`.
    pub accuracy: f64,
    /// `L_t`.
    pub tightness: f64,
}

impl LossValues {
    fn of(l: &Losses) -> candle_core::Result<LossValues> {
        let v = |t: &Tensor| -> candle_core::Result<f64> { t.to_dtype(DType::F64)?.to_scalar() };
        Ok(LossValues {
            total: v(&l.total)?,
            coverage: v(&l.coverage)?,
            accuracy: v(&l.accuracy)?,
            tightness: v(&l.tightness)?,
        })
    }

    fn add_weighted(&mut self, other: LossValues, w: f64) {
        self.total += w * other.total;
        self.coverage += w * other.coverage;
        self.accuracy += w * other.accuracy;
        self.tightness += w * other.tightness;
    }
}

/// A network being trained and Adam's state.
pub struct Trainer {
    net: StarNet,
    options: TrainOptions,
    first: Vec<Tensor>,
    second: Vec<Tensor>,
    steps: u64,
    rng: ChaCha8Rng,
}

impl Trainer {
    /// Training `net` with `options`.
    pub fn new(net: StarNet, options: TrainOptions) -> Result<Trainer, StarNetError> {
        let zeros = |n: &StarNet| -> candle_core::Result<Vec<Tensor>> {
            n.vars().iter().map(|v| v.as_tensor().zeros_like()).collect()
        };
        Ok(Trainer {
            first: zeros(&net)?,
            second: zeros(&net)?,
            net,
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(options.seed),
            options,
        })
    }

    /// The network so far.
    pub fn net(&self) -> &StarNet {
        &self.net
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The trained network.
    pub fn into_net(self) -> StarNet {
        self.net
    }

    /// One pass over `samples` in a freshly shuffled order, `on_step` told after each batch;
    /// the mean losses over the pass's batches (as they were before each step).
    pub fn epoch(
        &mut self,
        samples: &[Sample],
        on_step: &mut dyn FnMut(),
    ) -> Result<LossValues, StarNetError> {
        if samples.is_empty() {
            return Err(StarNetError::NoSamples);
        }
        let mut order: Vec<usize> = (0..samples.len()).collect();
        for i in (1..order.len()).rev() {
            let j = (self.rng.next_u64() % (i as u64 + 1)) as usize;
            order.swap(i, j);
        }
        let flips: Vec<bool> =
            order.iter().map(|_| self.options.mirror && self.rng.next_u64() >> 63 == 1).collect();
        let mut sum = LossValues::default();
        for (chunk, flips) in order.chunks(self.options.batch).zip(flips.chunks(self.options.batch))
        {
            let mirrored: Vec<Option<Sample>> =
                chunk.iter().zip(flips).map(|(&i, &f)| f.then(|| samples[i].mirrored())).collect();
            let batch: Vec<&Sample> = chunk
                .iter()
                .zip(&mirrored)
                .map(|(&i, m)| m.as_ref().unwrap_or(&samples[i]))
                .collect();
            let l = self.batch_losses(&batch, true)?;
            sum.add_weighted(LossValues::of(&l)?, batch.len() as f64 / samples.len() as f64);
            self.step(&l.total)?;
            on_step();
        }
        Ok(sum)
    }

    /// Adam's update from the gradients of `loss`.
    fn step(&mut self, loss: &Tensor) -> Result<(), StarNetError> {
        let grads = loss.backward()?;
        self.steps += 1;
        let o = self.options;
        let t = self.steps as i32;
        let (c1, c2) = (1.0 - o.beta1.powi(t), 1.0 - o.beta2.powi(t));
        for (k, var) in self.net.vars().iter().enumerate() {
            let Some(g) = grads.get(var.as_tensor()) else { continue };
            self.first[k] = ((&self.first[k] * o.beta1)? + (g * (1.0 - o.beta1))?)?;
            self.second[k] = ((&self.second[k] * o.beta2)? + (g.sqr()? * (1.0 - o.beta2))?)?;
            let m = (&self.first[k] / c1)?;
            let v = (&self.second[k] / c2)?;
            let update = (m.div(&(v.sqrt()? + o.epsilon)?)? * o.learning_rate)?;
            var.set(&var.as_tensor().sub(&update)?)?;
        }
        Ok(())
    }

    fn batch_losses(&self, batch: &[&Sample], tracked: bool) -> Result<Losses, StarNetError> {
        batch_losses(&self.net, batch, self.options.weights, tracked)
    }
}

/// The mean losses of `net` over `samples` (batches of `batch`); with `net` `None`, those of
/// the detection boxes themselves (the network's starting point).
pub fn evaluate(
    net: Option<&StarNet>,
    samples: &[Sample],
    weights: LossWeights,
    batch: usize,
) -> Result<LossValues, StarNetError> {
    let mut sum = LossValues::default();
    for chunk in samples.chunks(batch.max(1)) {
        let refs: Vec<&Sample> = chunk.iter().collect();
        let l = match net {
            Some(net) => batch_losses(net, &refs, weights, false)?,
            None => box_losses(&refs, weights)?,
        };
        sum.add_weighted(LossValues::of(&l)?, chunk.len() as f64 / samples.len() as f64);
    }
    Ok(sum)
}

fn batch_losses(
    net: &StarNet,
    batch: &[&Sample],
    weights: LossWeights,
    tracked: bool,
) -> Result<Losses, StarNetError> {
    let directions = square_directions(net.config().directions);
    let crops: Vec<_> = batch.iter().map(|s| &s.crop).collect();
    let tensors = Batch::of_crops(&crops, &directions, net.config().points)?;
    let outputs = net.forward(&tensors.points, &tensors.extras, tracked)?;
    let radii = StarNet::radii(&outputs, &tensors.box_radii)?;
    targets_losses(&radii, batch, weights)
}

fn box_losses(batch: &[&Sample], weights: LossWeights) -> Result<Losses, StarNetError> {
    let directions = square_directions(batch.first().map_or(3, |s| s.directions));
    let crops: Vec<_> = batch.iter().map(|s| &s.crop).collect();
    let points = batch.first().map_or(0, |s| s.crop.points.len() / 2);
    let tensors = Batch::of_crops(&crops, &directions, points)?;
    targets_losses(&tensors.box_radii, batch, weights)
}

fn targets_losses(
    radii: &Tensor,
    batch: &[&Sample],
    weights: LossWeights,
) -> Result<Losses, StarNetError> {
    let coverage: Vec<_> = batch.iter().map(|s| &s.coverage).collect();
    let boundary: Vec<_> = batch.iter().map(|s| &s.boundary).collect();
    let coverage = TermTensors::of(&coverage, DType::F32)?;
    let boundary = TermTensors::of(&boundary, DType::F32)?;
    Ok(losses(radii, &coverage, &boundary, weights)?)
}
