//! The detection metrics the data sets define, computed on egolab's frames so that one run
//! reports them beside SDE-APD: Waymo's AP and APH by object type, range and difficulty
//! ([`waymo`]), as its official metrics library computes them in bird's-eye view. Like
//! `egolab-metrics`, no IO and accumulators that merge exactly.

mod assignment;
pub mod waymo;

pub use waymo::{WaymoAccumulator, WaymoConfig, WaymoReport};
