//! The model trained in the repository, compiled into the library so that the
//! `starpoly-learned` shape works wherever egolab runs.

use crate::StarNet;
use std::sync::OnceLock;

/// What reports call the shipped model.
pub const SHIPPED_NAME: &str = "crates/starnet/model/starpoly-learned.safetensors";

static BYTES: &[u8] = include_bytes!("../model/starpoly-learned.safetensors");

/// The shipped model, read once.
pub fn shipped() -> &'static StarNet {
    static NET: OnceLock<StarNet> = OnceLock::new();
    NET.get_or_init(|| {
        StarNet::from_safetensors(BYTES).expect("the shipped model is read by the tests")
    })
}
