//! The network's sizes: the paper's (supplement A.1) and a small default that trains on two
//! cores.

/// The sizes of a StarPoly network.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NetConfig {
    /// Points per crop: more are subsampled, fewer repeated (the paper: 2048).
    pub points: usize,
    /// The widths of the PointNet's shared per-point layers; the last is the latent feature
    /// (the paper: 64, 128, 1024).
    pub encoder: Vec<usize>,
    /// The fully-connected layer between the latent feature and the radii (the paper: 512).
    pub hidden: usize,
    /// Radii, one per square direction (the paper: 256).
    pub directions: usize,
}

impl NetConfig {
    /// The paper's sizes.
    pub fn paper() -> NetConfig {
        NetConfig { points: 2048, encoder: vec![64, 128, 1024], hidden: 512, directions: 256 }
    }

    /// Whether every size is usable (each at least 1, at least 3 directions, one encoder
    /// layer), with the first size that is not.
    pub fn check(&self) -> Result<(), &'static str> {
        if self.points == 0 {
            return Err("points must be at least 1");
        }
        if self.encoder.is_empty() || self.encoder.contains(&0) {
            return Err("encoder needs at least one layer, each at least 1 wide");
        }
        if self.hidden == 0 {
            return Err("hidden must be at least 1");
        }
        if self.directions < 3 {
            return Err("directions must be at least 3");
        }
        Ok(())
    }
}

/// The small default: 128 points, a 32-64-128 encoder, 128 hidden, 256 radii (about 60,000
/// parameters): training from scratch on the default data takes minutes on two cores, not
/// the paper's 500,000 steps on accelerators.
impl Default for NetConfig {
    fn default() -> Self {
        NetConfig { points: 128, encoder: vec![32, 64, 128], hidden: 128, directions: 256 }
    }
}
