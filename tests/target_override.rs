//! A held task-space target (`ArmRun::point_override`, what the app's gizmo drags) replaces the sampled p0, at
//! rest, in every step of its arm only, and clearing it resumes the trajectory at the current time.

use impedance_lab::control::TermKind;
use impedance_lab::simulation::Simulation;
use impedance_lab::trajectory::PointSample;
use nalgebra::Vector3;

#[test]
fn an_override_is_the_target_until_cleared() {
    let mut sim = Simulation::preset("fig3").expect("fig3 preset");
    for _ in 0..100 {
        sim.step();
    }
    let held_p_world = Vector3::new(0.70, -0.25, 0.35);
    sim.arms[0].point_override = Some(PointSample::at_rest(held_p_world));
    for _ in 0..50 {
        sim.step();
    }
    sim.control();
    let arm = &sim.arms[0];
    assert_eq!(arm.p0.p, held_p_world, "p0 is the held point");
    assert_eq!(arm.p0.v, Vector3::zeros(), "a held target is at rest");
    assert_eq!(arm.p0.a, Vector3::zeros());
    // the spring pulls towards the held point, so the position term is active
    assert!(arm.controller.term(TermKind::Position).iter().any(|t| t.abs() > 1e-3));
    let t_s = sim.time();
    let circle = sim.arms[1].point_target.sample(t_s);
    assert!(
        (sim.arms[1].p0.p - circle.p).norm() < 1e-12,
        "the other arm keeps its trajectory"
    );
    sim.integrate();

    sim.arms[0].point_override = None;
    sim.control();
    let t_s = sim.time();
    let resumed = sim.arms[0].point_target.sample(t_s);
    assert!(
        (sim.arms[0].p0.p - resumed.p).norm() < 1e-12,
        "cleared: p0 = the trajectory at t = {t_s} s"
    );
    assert!(
        (resumed.p - held_p_world).norm() > 0.01,
        "the test point is away from the circle"
    );
}
