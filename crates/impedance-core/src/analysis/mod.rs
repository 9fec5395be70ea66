//! What the controllers and the model make of an arm at its current posture, for showing and for checking:
//!
//! - [`ellipsoids`]: the commanded and effective Cartesian stiffness and damping of an arm's whole controller,
//!   its manipulability (velocity) ellipsoid and its inertia (operational-space mass) ellipsoid, each a pure
//!   function with its source, and [`ellipsoids::ArmEllipsoids`], which computes them all for an
//!   [`crate::control::ArmController`] at the current [`crate::dynamics::Data`] into preallocated buffers.
//!
//! The impedance probe that measures what the arm really does against these numbers is
//! [`crate::simulation::probe`] (it needs a running simulation).

pub mod ellipsoids;

pub use ellipsoids::{
    ArmEllipsoids, ArmMatrices, Ellipsoid, EllipsoidKind, PerEllipsoid, Quantity, Refusal, cartesian_compliance,
    joint_space_gain, manipulability, spd_eigen,
};
