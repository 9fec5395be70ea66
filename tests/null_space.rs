//! The joint term through Khatib's null-space projector (issue 13 §4) equals the dense Nᵀ τ = (I − Jᵀ Λ J M⁻¹) τ,
//! causes no task-space acceleration (J M⁻¹ Nᵀ τ = 0) for position, orientation and both task terms, and
//! on fig8_null_space makes the task error insensitive to the posture gains while the null-space drift settles.

use impedance_lab::control::{JointProjection, TermKind};
use impedance_lab::dynamics::jacobian_site;
use impedance_lab::simulation::Simulation;
use nalgebra::{DMatrix, DVector};

/// The dense reference at the simulation's current state: (Nᵀ τ over all DoFs, J M⁻¹ over the task rows) for the
/// arm's unprojected joint torque `tau_arm`.
fn dense_projection(sim: &Simulation, arm: usize, tau_arm: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let nv = model.nv;
    let c = &sim.arms[arm].controller;
    let mut m = vec![0.0; nv * nv];
    data.mass_matrix(&mut m);
    let m_inv = DMatrix::from_row_slice(nv, nv, &m)
        .try_inverse()
        .expect("M is invertible");
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_site(model, data, c.arm.site, &mut jacp, &mut jacr);
    let rows = c.task_rows();
    let mut j_rows = Vec::new();
    if rows.translation {
        j_rows.extend_from_slice(&jacp);
    }
    if rows.rotation {
        j_rows.extend_from_slice(&jacr);
    }
    let k = j_rows.len() / nv;
    let j = DMatrix::from_row_slice(k, nv, &j_rows);
    let lambda = (&j * &m_inv * j.transpose())
        .try_inverse()
        .expect("Λ exists away from singularities");
    let n_t = DMatrix::identity(nv, nv) - j.transpose() * lambda * &j * &m_inv;
    let mut tau = DVector::zeros(nv);
    for (&d, &t) in c.arm.dofs.iter().zip(tau_arm) {
        tau[d] = t;
    }
    (n_t * tau, j * m_inv)
}

#[test]
fn the_projected_joint_term_is_the_dense_projector_and_leaves_the_task_alone() {
    let mut sim = Simulation::preset("fig8_null_space").expect("preset");
    // a state off the start posture, with velocity, so the joint term and the task Jacobian are both generic
    for _ in 0..400 {
        sim.step();
    }
    assert!(sim.divergence.is_none());
    let arm = 0;
    let configurations = [
        ("position", true, false),
        ("position + orientation", true, true),
        ("orientation", false, true),
    ];
    for (label, position, orientation) in configurations {
        let c = &mut sim.arms[arm].controller;
        c.set_enabled(TermKind::Position, position);
        c.set_enabled(TermKind::Orientation, orientation);
        c.gains.orientation.stiffness = 4.0;
        c.gains.orientation.damping = 0.5;
        c.joint_projection = JointProjection::Full;
        sim.control();
        let full = sim.arms[arm].controller.term(TermKind::Joint).to_vec();
        sim.arms[arm].controller.joint_projection = JointProjection::NullSpace;
        sim.control();
        let projected = sim.arms[arm].controller.term(TermKind::Joint).to_vec();
        let (reference, j_minv) = dense_projection(&sim, arm, &full);
        let scale = full.iter().map(|t| t.abs()).fold(0.0, f64::max);
        assert!(scale > 1e-3, "{label}: the joint term is not trivial ({scale} N·m)");
        let dofs = &sim.arms[arm].controller.arm.dofs;
        // Tolerance: the sparse LᵀDL solve against a dense inverse of M, both in f64 on a 7×7 Λ block of
        // condition ~1e3: agreement to 1e-9 of the torque's size is far inside what either loses
        for (k, &d) in dofs.iter().enumerate() {
            assert!(
                (projected[k] - reference[d]).abs() <= 1e-9 * scale,
                "{label}: joint {k}: {} vs dense {}",
                projected[k],
                reference[d]
            );
        }
        // the projection changes the torque (the task does see the unprojected joint term)...
        let mut full_nv = DVector::zeros(sim.engine.model.nv);
        let mut proj_nv = DVector::zeros(sim.engine.model.nv);
        for (k, &d) in dofs.iter().enumerate() {
            full_nv[d] = full[k];
            proj_nv[d] = projected[k];
        }
        let task_accel_full = (&j_minv * &full_nv).norm();
        let task_accel_proj = (&j_minv * &proj_nv).norm();
        assert!(
            task_accel_full > 1e-3,
            "{label}: unprojected task acceleration {task_accel_full}"
        );
        // ...and what is left accelerates the task by nothing (to the same rounding)
        assert!(
            task_accel_proj <= 1e-9 * task_accel_full,
            "{label}: J M⁻¹ Nᵀ τ = {task_accel_proj} against {task_accel_full} unprojected"
        );
    }
}

/// Per-period RMS task error (m) and drift (rad) of `arm` in `preset`, with the joint gains scaled (K by `scale`,
/// B by √scale, so the posture's damping ratio stays).
fn periods(preset: &str, scale: f64, arm: &str) -> (Vec<f64>, Vec<f64>) {
    let mut sim = Simulation::preset(preset).expect("preset");
    for a in &mut sim.arms {
        a.controller.gains.joint.stiffness *= scale;
        a.controller.gains.joint.damping *= scale.sqrt();
    }
    let (_, s) = sim.run(sim.record_every(None), |_| {});
    assert!(s.completed && s.unstable.is_none(), "{preset} ×{scale} completes");
    let a = &s.arms[arm];
    (
        a.task_error_per_period.iter().map(|e| e.rms).collect(),
        a.per_period_drift_rad.clone(),
    )
}

fn relative_change(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / x).fold(0.0, f64::max)
}

#[test]
fn fig8_null_space_keeps_the_task_error_off_the_posture_gains_and_settles_the_drift() {
    for arm in ["right", "left"] {
        let (plain, plain_drift) = periods("fig8", 1.0, arm);
        let (plain_x4, _) = periods("fig8", 4.0, arm);
        let (projected, drift) = periods("fig8_null_space", 1.0, arm);
        let (projected_x4, _) = periods("fig8_null_space", 4.0, arm);
        let (_, task_only_drift) = periods("fig8_task_only", 1.0, arm);
        eprintln!("{arm}: task RMS per period, fig8 {plain:.4?} (×4 posture {plain_x4:.4?})");
        eprintln!("{arm}:   null space {projected:.4?} (×4 posture {projected_x4:.4?})");
        eprintln!("{arm}: drift per period, fig8 {plain_drift:?}, null space {drift:?}, task only {task_only_drift:?}");
        // after the first period (the move onto the circle): the projected posture term leaves the task error
        // where the task term puts it — four times the posture gains move it by ≤ 3 % (measured 1.5 %), where the
        // plain joint term's own error moves by more (measured 5.4 %: its torque acts on the hand too)
        let moved_projected = relative_change(&projected[1..], &projected_x4[1..]);
        let moved_plain = relative_change(&plain[1..], &plain_x4[1..]);
        eprintln!(
            "{arm}: ×4 posture gains move the task error by {moved_projected:.4} (null space), {moved_plain:.4} (plain)"
        );
        assert!(
            moved_projected <= 0.03,
            "{arm}: null-space task error moved {moved_projected}"
        );
        assert!(
            moved_plain > 2.0 * moved_projected,
            "{arm}: plain {moved_plain} vs null space {moved_projected}"
        );
        // the null space still settles: the drift falls every period, to < 2e-3 rad in the last (measured 1.4e-3,
        // 1.0e-3; the plain joint term's 6e-5, since here the posture spring acts only in the null space), and
        // stays below the task term's alone in every period after the first
        assert_eq!(drift.len(), 5);
        assert!(drift.windows(2).all(|w| w[1] < w[0]), "{arm}: drift {drift:?}");
        assert!(
            *drift.last().expect("drift") < 2e-3,
            "{arm}: last period's drift {drift:?}"
        );
        assert!(
            drift[1..].iter().zip(&task_only_drift[1..]).all(|(a, b)| a < b),
            "{arm}: drift {drift:?} vs task only {task_only_drift:?}"
        );
    }
}
