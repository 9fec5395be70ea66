//! Impedance Lab: joint- and task-space impedance control of the Baxter dual-arm robot.
//!
//! Data flows one way: [`model`] (immutable description, from [`mjcf`]) → [`dynamics`] (kinematics, mass matrix,
//! bias forces, constraints, integration over a preallocated [`dynamics::Data`]; [`sim`] is the stepping interface
//! it shares with the optional MuJoCo backend) → [`control`] (the impedance and operational space terms, per arm,
//! fed targets from [`trajectory`]) → [`simulation`] (a [`scenario`] running: engine + controllers, recorded rows,
//! summary) → headless output ([`output`], [`plot`]) and the wgpu renderer ([`render`]), shown live by the
//! interactive [`app`]; [`sweep`] runs a scenario over a grid of gains.

//!
//! The core — [`model`], [`mjcf`], [`dynamics`], [`collision`], [`sim`], [`control`], [`analysis`], [`trajectory`], [`scenario`],
//! [`simulation`], [`throughput`] — is the `impedance-core` crate (optimised for speed in the browser build
//! while the rest is optimised for size), re-exported here under the same paths.

pub use impedance_core::{
    Model, analysis, collision, control, dynamics, files, inspect, mjcf, model, numbers, scenario, sim, simulation,
    throughput, trajectory,
};

pub mod app;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
pub mod meshes;
#[cfg(not(target_arch = "wasm32"))]
pub mod output;
#[cfg(not(target_arch = "wasm32"))]
pub mod plot;
pub mod render;
pub mod robots;
#[cfg(not(target_arch = "wasm32"))]
pub mod sweep;
#[cfg(target_arch = "wasm32")]
pub mod web;

#[cfg(feature = "mujoco")]
pub mod mujoco;
