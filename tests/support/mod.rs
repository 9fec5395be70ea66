//! Helpers shared by several test binaries.

pub mod compare;
pub mod gpu;
pub mod http;
pub mod hulls;
pub mod snapshot;
pub mod states;
// Generated (scripts/mujoco-goldens.py), one table row per line: left as the script writes it.
#[rustfmt::skip]
pub mod mujoco_goldens;
