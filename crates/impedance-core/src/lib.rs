//! Impedance Lab's core: everything from the model to a running scenario, with no rendering, UI or I/O
//! besides reading model and scenario files. Data flows one way: [`model`] (immutable description, from
//! [`mjcf`]) → [`dynamics`] (kinematics, mass matrix, bias forces, constraints, integration over a preallocated
//! [`dynamics::Data`]; [`sim`] is the stepping interface it shares with the optional MuJoCo backend) →
//! [`control`] (the impedance and operational space terms, per arm, fed targets from [`trajectory`]) →
//! [`simulation`] (a [`scenario`] running: engine + controllers, recorded rows, summary).
//!
//! It is its own crate so that the browser build can optimise it for speed (the physics step) while the UI,
//! renderer and their dependencies are optimised for size (`[profile.web-release.package.*]` in the workspace's
//! `Cargo.toml`): one crate cannot have both, since the generic algebra is compiled where it is used. The
//! `impedance-lab` crate re-exports every module here under the same path (`impedance_lab::dynamics`, …).

pub mod analysis;
pub mod collision;
pub mod control;
pub mod dynamics;
pub mod files;
pub mod geometry;
pub mod inspect;
pub mod mjcf;
pub mod model;
pub mod numbers;
pub mod scenario;
pub mod sim;
pub mod simulation;
pub mod throughput;
pub mod trajectory;

pub use model::Model;
