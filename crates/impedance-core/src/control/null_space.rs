//! Khatib's dynamically consistent null-space projection of the joint term (the fix the report's Fig. 8 points
//! to): τ = τ_task + Nᵀ τ_joint with Nᵀ = I − Jᵀ J̄ᵀ and J̄ = M⁻¹ Jᵀ Λ, Λ = (J M⁻¹ Jᵀ)⁻¹ — O. Khatib, "A unified
//! approach for motion and force control of robot manipulators: the operational space formulation", IEEE J. Robot.
//! Autom. 3(1), 1987, Eq. (43)–(46); also Siciliano et al., *Robotics: Modelling, Planning and Control*, §8.6.
//!
//! J stacks the rows of the arm's task terms that are on: the site's position Jacobian (3 rows) when the position or
//! the OSC term is on, its rotation Jacobian (3 rows) when the orientation term is on. M is the model's whole mass
//! matrix (through its LᵀDL factor, as the OSC's Λ). The projected torque causes no task-space acceleration,
//! J M⁻¹ Nᵀ τ_joint = 0, so the posture spring no longer pulls the hand off its trajectory; only the motions that
//! leave the task where it is (the null space: 4 DoF of a 7-DoF arm with a 3-D task) keep the posture spring.

use crate::dynamics::{Data, half_solve_ltdl, pivot, solve_ltdl};
use nalgebra::{Matrix6, Vector6};

/// How the joint term reaches the arm's joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JointProjection {
    /// τ_joint as Eq. 2 gives it (the report's superposition, Eq. 5).
    #[default]
    Full,
    /// Nᵀ τ_joint: only the part that leaves the task terms' acceleration alone ([`project_null_space`]). With no
    /// task term on, Nᵀ = I.
    NullSpace,
}

impl JointProjection {
    pub fn is_null_space(self) -> bool {
        self == JointProjection::NullSpace
    }
}

/// Which rows of the site's Jacobian the task has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskRows {
    /// The 3 position rows (position or OSC term on).
    pub translation: bool,
    /// The 3 rotation rows (orientation term on).
    pub rotation: bool,
}

impl TaskRows {
    pub fn is_empty(self) -> bool {
        !self.translation && !self.rotation
    }
}

/// Scratch for [`project_null_space`], sized once for `nv` DoFs (nothing allocates per step).
#[derive(Debug, Clone)]
pub struct NullSpaceScratch {
    /// Y = L⁻ᵀ Jᵀ, one row of nv per task row (6 at most).
    y: Vec<f64>,
    /// M⁻¹ τ over all DoFs.
    minv_tau: Vec<f64>,
}

impl NullSpaceScratch {
    pub fn new(nv: usize) -> Self {
        Self {
            y: vec![0.0; 6 * nv],
            minv_tau: vec![0.0; nv],
        }
    }
}

/// Khatib's dynamically consistent projection (1987, Eq. 43–46): `tau` (the joint term on the arm's `dofs`) becomes
/// Nᵀ τ = τ − Jᵀ Λ J M⁻¹ τ, with J the task rows `rows` of the site's `jacp` / `jacr` (3×nv row-major each), Λ =
/// (J M⁻¹ Jᵀ)⁻¹ and M⁻¹ through `data.qld` (valid after `step1`). At a task singularity Λ does not exist: the
/// torque is then NaN, which the runner's divergence check stops and reports, as for the exact OSC (near one, Λ
/// and the correction grow large).
pub fn project_null_space(
    data: &Data,
    jacp: &[f64],
    jacr: &[f64],
    rows: TaskRows,
    dofs: &[usize],
    scratch: &mut NullSpaceScratch,
    tau: &mut [f64],
) {
    if rows.is_empty() {
        return;
    }
    let nv = scratch.minv_tau.len();
    // the task's rows, in order: translation, then rotation
    let mut jac_rows: [&[f64]; 6] = [&[]; 6];
    let mut k = 0;
    for (on, jac) in [(rows.translation, jacp), (rows.rotation, jacr)] {
        if on {
            for r in 0..3 {
                jac_rows[k] = &jac[r * nv..(r + 1) * nv];
                k += 1;
            }
        }
    }
    // A = J M⁻¹ Jᵀ = Yᵀ D⁻¹ Y with Y = L⁻ᵀ Jᵀ (as control::osc::lambda_inv), padded with I to 6×6
    for (r, row) in jac_rows[..k].iter().enumerate() {
        let y = &mut scratch.y[r * nv..(r + 1) * nv];
        y.copy_from_slice(row);
        half_solve_ltdl(&data.paths, &data.qld, y);
    }
    let mut a = Matrix6::<f64>::identity();
    a.view_mut((0, 0), (k, k)).fill(0.0);
    for i in 0..nv {
        let inv_d = 1.0 / pivot(&data.paths, &data.qld, i);
        for r in 0..k {
            for c in 0..=r {
                a[(r, c)] += scratch.y[r * nv + i] * scratch.y[c * nv + i] * inv_d;
            }
        }
    }
    for r in 0..k {
        for c in r + 1..k {
            a[(r, c)] = a[(c, r)];
        }
    }
    let lambda = a.try_inverse().unwrap_or(Matrix6::repeat(f64::NAN));
    // z = J M⁻¹ τ
    scratch.minv_tau.fill(0.0);
    for (&d, &t) in dofs.iter().zip(tau.iter()) {
        scratch.minv_tau[d] = t;
    }
    solve_ltdl(&data.paths, &data.qld, &mut scratch.minv_tau);
    let mut z = Vector6::zeros();
    for r in 0..k {
        z[r] = jac_rows[r].iter().zip(&scratch.minv_tau).map(|(j, x)| j * x).sum();
    }
    // τ −= Jᵀ Λ z
    let w = lambda * z;
    for (t, &d) in tau.iter_mut().zip(dofs) {
        *t -= (0..k).map(|r| jac_rows[r][d] * w[r]).sum::<f64>();
    }
}
