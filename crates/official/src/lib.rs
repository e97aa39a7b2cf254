//! The detection metrics the data sets define, computed on egolab's frames so that one run
//! reports them beside SDE-APD: Waymo's AP and APH by object type, range and difficulty
//! ([`waymo`]), as its official metrics library computes them in bird's-eye view, and
//! nuScenes' mAP, TP errors and NDS ([`nuscenes`]), as its devkit computes them. Like
//! `egolab-metrics`, no IO and accumulators that merge exactly.

mod assignment;
mod interp;
pub mod nuscenes;
pub mod waymo;

pub use nuscenes::{NuscenesAccumulator, NuscenesConfig, NuscenesReport};
pub use waymo::{WaymoAccumulator, WaymoConfig, WaymoReport};
