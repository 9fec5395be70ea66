//! The Ctrl+drag perturbation (`Simulation::perturbation`) applies exactly qfrc_applied = Jᵀ f with
//! f = k (target − anchor) − b v at the anchor point, pulls the link towards the target, and leaves no force
//! behind once cleared.

use impedance_lab::control::j_times;
use impedance_lab::dynamics::jacobian_point;
use impedance_lab::simulation::{Perturbation, Simulation};
use nalgebra::Vector3;

#[test]
fn the_spring_is_j_transpose_f_and_pulls_the_link() {
    let mut sim = Simulation::preset("fig3").expect("fig3");
    sim.step();
    let model = sim.engine.model.clone();
    let body = model
        .bodies
        .iter()
        .position(|b| b.name == "right_lower_forearm")
        .expect("a forearm body");
    let anchor_body_m = Vector3::new(0.0, 0.0, 0.05);
    let start = sim.engine.data.xpos[body] + sim.engine.data.xmat[body] * anchor_body_m;
    let target_world_m = start + Vector3::new(0.0, 0.0, 0.15);
    let pert = Perturbation {
        body,
        anchor_body_m,
        target_world_m,
        stiffness_n_per_m: 300.0,
        damping_n_s_per_m: 20.0,
    };
    sim.perturbation = Some(pert);
    sim.control();
    let data = &sim.engine.data;
    let anchor = pert.anchor_world(data);
    let nv = model.nv;
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_point(&model, data, body, &anchor, &mut jacp, &mut jacr);
    let f = 300.0 * (target_world_m - anchor) - 20.0 * j_times(&jacp, &data.qvel);
    for i in 0..nv {
        let want = jacp[i] * f[0] + jacp[nv + i] * f[1] + jacp[2 * nv + i] * f[2];
        assert!(
            (data.qfrc_applied[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "dof {i}: {} vs {want}",
            data.qfrc_applied[i]
        );
    }
    assert!(
        data.qfrc_applied.iter().any(|q| q.abs() > 1.0),
        "a 45 N pull gives N·m torques"
    );
    sim.integrate();
    let d0 = (target_world_m - anchor).norm();
    for _ in 0..300 {
        sim.step();
    }
    let d1 = (target_world_m - pert.anchor_world(&sim.engine.data)).norm();
    // 0.3 s of a 300 N/m pull against the arm's 500 N/m position impedance: at least 1 cm closer
    assert!(d1 < d0 - 0.01, "distance to the target {d0} m → {d1} m");

    sim.perturbation = None;
    sim.control();
    assert!(
        sim.engine.data.qfrc_applied.iter().all(|&q| q == 0.0),
        "no force left behind"
    );
}
