//! The network (supplement A.1): a PointNet (shared per-point layers, max-pooled) reading a
//! detection's crop, a fully-connected layer, and a last layer to one number per square
//! direction, which scales the detection box's own radius along it.

use crate::NetConfig;
use crate::error::StarNetError;
use crate::sample::{BoxFrame, Crop, EXTRAS};
use candle_core::{DType, Device, Tensor, Var};
use egolab_geom::{StarPolygon, square_directions};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use std::collections::{BTreeMap, HashMap};

/// What a weights file's header says it is (safetensors metadata `format`).
pub const FORMAT: &str = "egolab.starnet/1";

/// The name of the tensor that records a file's sizes.
const SIZES: &str = "sizes";

/// A StarPoly network: its sizes and its weights.
///
/// # Choices
/// The last layer's outputs `o_i` give radii `c_i = box_i * exp(o_i)`, `box_i` the detection
/// box's own radius along direction i: a network of zeros reports the box, so training starts
/// from the detector's shape and learns to refine it (the paper's StarPoly refines a
/// detector's results), and radii are positive by construction. Besides the points, the
/// fully-connected layer reads the box's half sides and the direction to the sensor
/// ([`EXTRAS`]): the crop is scaled by the longest side alone, so without them the network
/// could not know where the box's short sides are, nor which sides the sensor sees.
#[derive(Debug)]
pub struct StarNet {
    config: NetConfig,
    /// Weights then biases, layer by layer: the encoder's, the hidden layer's, the output's.
    vars: Vec<Var>,
}

/// The layers' (inputs, outputs).
fn layer_sizes(config: &NetConfig) -> Vec<(usize, usize)> {
    let mut sizes = Vec::new();
    let mut width = 2;
    for &out in &config.encoder {
        sizes.push((width, out));
        width = out;
    }
    sizes.push((width + EXTRAS, config.hidden));
    sizes.push((config.hidden, config.directions));
    sizes
}

/// The name of layer `k`'s weight or bias in a weights file.
fn param_name(config: &NetConfig, k: usize, bias: bool) -> String {
    let layer = if k < config.encoder.len() {
        format!("encoder.{k}")
    } else if k == config.encoder.len() {
        "hidden".to_owned()
    } else {
        "output".to_owned()
    };
    format!("{layer}.{}", if bias { "bias" } else { "weight" })
}

impl StarNet {
    /// A network of `config`'s sizes with weights drawn from `seed`: each ReLU layer uniform
    /// within the He bound `sqrt(6 / fan_in)`, biases zero, and the output layer a hundredth of
    /// its bound (so training starts at the box).
    pub fn new(config: NetConfig, seed: u64) -> Result<StarNet, StarNetError> {
        config.check().map_err(StarNetError::Config)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sizes = layer_sizes(&config);
        let mut vars = Vec::new();
        for (k, &(fan_in, out)) in sizes.iter().enumerate() {
            let last = k + 1 == sizes.len();
            let bound = (6.0 / fan_in as f64).sqrt() * if last { 0.01 } else { 1.0 };
            let weights: Vec<f32> =
                (0..fan_in * out).map(|_| ((2.0 * unit(&mut rng) - 1.0) * bound) as f32).collect();
            vars.push(Var::from_tensor(&Tensor::from_vec(weights, (out, fan_in), &Device::Cpu)?)?);
            vars.push(Var::zeros(out, DType::F32, &Device::Cpu)?);
        }
        Ok(StarNet { config, vars })
    }

    /// The sizes.
    pub fn config(&self) -> &NetConfig {
        &self.config
    }

    /// The trainable tensors, in a fixed order.
    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    /// How many numbers the weights are.
    pub fn parameter_count(&self) -> usize {
        self.vars.iter().map(|v| v.elem_count()).sum()
    }

    /// The output layer's values `o` for a batch: `points` is `[batch, points, 2]`, `extras`
    /// `[batch, EXTRAS]`; `tracked` records the operations for training.
    pub fn forward(
        &self,
        points: &Tensor,
        extras: &Tensor,
        tracked: bool,
    ) -> Result<Tensor, StarNetError> {
        let params: Vec<Tensor> = self
            .vars
            .iter()
            .map(|v| if tracked { v.as_tensor().clone() } else { v.as_detached_tensor() })
            .collect();
        let (batch, n, _) = points.dims3()?;
        let mut x = points.reshape((batch * n, 2))?;
        let encoder = self.config.encoder.len();
        for k in 0..encoder {
            x = linear(&x, &params[2 * k], &params[2 * k + 1])?.relu()?;
        }
        let width = self.config.encoder[encoder - 1];
        let pooled = x.reshape((batch, n, width))?.max(1)?;
        let features = Tensor::cat(&[&pooled, extras], 1)?;
        let hidden = linear(&features, &params[2 * encoder], &params[2 * encoder + 1])?.relu()?;
        Ok(linear(&hidden, &params[2 * encoder + 2], &params[2 * encoder + 3])?)
    }

    /// Radii `[batch, directions]` from the output layer's `o` and the boxes' own radii.
    pub fn radii(outputs: &Tensor, box_radii: &Tensor) -> Result<Tensor, StarNetError> {
        Ok(box_radii.mul(&outputs.exp()?)?)
    }

    /// The star polygons of `crops` (one batch, no training).
    pub fn predict(&self, crops: &[&Crop]) -> Result<Vec<StarPolygon>, StarNetError> {
        if crops.is_empty() {
            return Ok(Vec::new());
        }
        let directions = square_directions(self.config.directions);
        let batch = Batch::of_crops(crops, &directions, self.config.points)?;
        let outputs = self.forward(&batch.points, &batch.extras, false)?;
        let radii = StarNet::radii(&outputs, &batch.box_radii)?.to_vec2::<f32>()?;
        crops
            .iter()
            .zip(radii)
            .map(|(crop, radii)| {
                let radii = radii.into_iter().map(f64::from).collect();
                StarPolygon::new(crop.frame.pose, crop.frame.scale_m, radii)
                    .map_err(|e| StarNetError::Format(format!("radii out of range: {e}")))
            })
            .collect()
    }

    /// The weights as a safetensors file's bytes, with a `sizes` tensor recording the
    /// network's sizes (points, encoder layers and widths, hidden, directions).
    pub fn to_safetensors(&self) -> Result<Vec<u8>, StarNetError> {
        let mut tensors: BTreeMap<String, Tensor> = BTreeMap::new();
        for (k, pair) in self.vars.chunks(2).enumerate() {
            tensors.insert(param_name(&self.config, k, false), pair[0].as_detached_tensor());
            tensors.insert(param_name(&self.config, k, true), pair[1].as_detached_tensor());
        }
        let c = &self.config;
        let mut sizes = vec![c.points as u32, c.encoder.len() as u32];
        sizes.extend(c.encoder.iter().map(|&w| w as u32));
        sizes.extend([c.hidden as u32, c.directions as u32]);
        tensors.insert(SIZES.to_owned(), Tensor::new(sizes, &Device::Cpu)?);
        let metadata = HashMap::from([("format".to_owned(), FORMAT.to_owned())]);
        safetensors::serialize(tensors, Some(metadata))
            .map_err(|e| StarNetError::Format(format!("cannot write the weights: {e}")))
    }

    /// A network read from a safetensors file's bytes, its sizes and every tensor's shape
    /// checked.
    pub fn from_safetensors(bytes: &[u8]) -> Result<StarNet, StarNetError> {
        let format = |m: String| StarNetError::Format(m);
        let (_, header) = safetensors::SafeTensors::read_metadata(bytes)
            .map_err(|e| format(format!("not a safetensors file: {e}")))?;
        let marked = header.metadata().as_ref().and_then(|m| m.get("format"));
        if marked.map(String::as_str) != Some(FORMAT) {
            return Err(format(format!("its header does not say format {FORMAT}")));
        }
        let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)?;
        let sizes = tensors
            .get(SIZES)
            .ok_or_else(|| format(format!("no `{SIZES}` tensor")))?
            .to_dtype(DType::U32)?
            .to_vec1::<u32>()?;
        let sizes: Vec<usize> = sizes.into_iter().map(|s| s as usize).collect();
        let layers = *sizes.get(1).ok_or_else(|| format("`sizes` too short".into()))?;
        if sizes.len() != layers + 4 {
            return Err(format(format!("`sizes` has {} values for {layers} layers", sizes.len())));
        }
        let config = NetConfig {
            points: sizes[0],
            encoder: sizes[2..2 + layers].to_vec(),
            hidden: sizes[2 + layers],
            directions: sizes[3 + layers],
        };
        config.check().map_err(StarNetError::Config)?;
        let mut vars = Vec::new();
        for (k, &(fan_in, out)) in layer_sizes(&config).iter().enumerate() {
            for (bias, shape) in [(false, vec![out, fan_in]), (true, vec![out])] {
                let name = param_name(&config, k, bias);
                let t = tensors.get(&name).ok_or_else(|| format(format!("no `{name}`")))?;
                if t.dims() != shape.as_slice() {
                    return Err(format(format!("`{name}` is {:?}, expected {shape:?}", t.dims())));
                }
                vars.push(Var::from_tensor(&t.to_dtype(DType::F32)?)?);
            }
        }
        Ok(StarNet { config, vars })
    }
}

/// `x w^T + b`.
fn linear(x: &Tensor, weight: &Tensor, bias: &Tensor) -> candle_core::Result<Tensor> {
    x.matmul(&weight.t()?)?.broadcast_add(bias)
}

/// A uniform number in [0, 1) from 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Crops as tensors: points `[batch, points, 2]`, extras `[batch, EXTRAS]`, the boxes' own
/// radii `[batch, directions]`.
pub(crate) struct Batch {
    pub points: Tensor,
    pub extras: Tensor,
    pub box_radii: Tensor,
}

impl Batch {
    pub(crate) fn of_crops(
        crops: &[&Crop],
        directions: &[egolab_geom::Vec2],
        points: usize,
    ) -> candle_core::Result<Batch> {
        let b = crops.len();
        let mut xy = Vec::with_capacity(b * 2 * points);
        let mut extras = Vec::with_capacity(b * EXTRAS);
        let mut radii = Vec::with_capacity(b * directions.len());
        for crop in crops {
            xy.extend_from_slice(&crop.points);
            extras.extend_from_slice(&crop.extras);
            radii.extend(box_radii(&crop.frame, directions));
        }
        Ok(Batch {
            points: Tensor::from_vec(xy, (b, points, 2), &Device::Cpu)?,
            extras: Tensor::from_vec(extras, (b, EXTRAS), &Device::Cpu)?,
            box_radii: Tensor::from_vec(radii, (b, directions.len()), &Device::Cpu)?,
        })
    }
}

fn box_radii(frame: &BoxFrame, directions: &[egolab_geom::Vec2]) -> Vec<f32> {
    frame.box_radii(directions).into_iter().map(|r| r as f32).collect()
}
