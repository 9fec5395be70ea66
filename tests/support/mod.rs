//! Helpers shared by several test binaries.

pub mod gpu;
pub mod http;
