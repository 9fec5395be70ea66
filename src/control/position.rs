//! Position task-space impedance (the report's Eq. 3).

use super::{PointTarget, SiteState, jt_times};
use nalgebra::Matrix3;

/// Eq. 3, position task-space impedance: τ = J_pᵀ (K_p (p₀ − p) + B_p (ṗ₀ − ṗ)), with J_p the 3×n columns of
/// the site's position Jacobian at the arm's DoFs and ṗ = J_p q̇ over all DoFs (as [`SiteState`] holds it).
/// With ṗ = ṗ₀ it is −∂/∂q of the spring potential ½ (p₀ − p(q))ᵀ K_p (p₀ − p(q)) (symmetric K_p), since
/// ∂p/∂q = J_p. Writes the arm's torques into `tau` (length n) and returns the task-space force.
pub fn position_impedance(
    stiffness: &Matrix3<f64>,
    damping: &Matrix3<f64>,
    target: &PointTarget,
    site: &SiteState,
    tau: &mut [f64],
) -> nalgebra::Vector3<f64> {
    let f = stiffness * (target.p - site.p) + damping * (target.v - site.v);
    jt_times(site.jacp, site.dofs, &f, tau);
    f
}
