//! The formula panel (issue 13 §2) in the real app (egui_kittest): its numbers are exactly the recorder's columns
//! at the shown state (q₀ − q, p₀ − p, each term's τ, the motors' τ), each term's τ is its equation evaluated on
//! the panel's own numbers, it follows a gain changed while paused, the shares add up to 1, and the panel on Baxter
//! and on Panda matches its snapshot.

#[path = "support/app.rs"]
mod app;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::app::formula::{ArmFormulas, Quantity, arm_formulas, vector};
use impedance_lab::control::TermKind;
use impedance_lab::robots::RobotId;
use impedance_lab::simulation::{ArmId, Axis, Column, Recorder, Simulation};

/// The app on `preset` with the formula panel switched on through its checkbox, run for `frames` frames, paused.
fn with_panel(preset: &str, frames: usize) -> Harness<'static, ImpedanceLabApp> {
    let sim = Simulation::preset(preset).expect("preset");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(1);
    h.get_by_label("formula panel").click();
    h.run_steps(frames);
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    assert!(h.state().show_formulas);
    h
}

fn vector_of<'a>(f: &'a ArmFormulas, term: TermKind, name: &str) -> &'a [f64] {
    let t = f.terms.iter().find(|t| t.term == term).expect("term shown");
    t.quantities
        .iter()
        .find_map(|q| match q {
            Quantity::Vector { name: n, values, .. } if *n == name => Some(values.as_slice()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{name} in the {term:?} block"))
}

/// The recorder's values at the app's current state, by typed column.
fn recorded(sim: &Simulation) -> impl Fn(Column) -> f64 {
    let recorder = Recorder::new(sim);
    let mut row = Vec::new();
    recorder.row_into(sim, &mut row);
    move |c: Column| row[recorder.index_of(c).expect("the recorder has the column")]
}

#[test]
fn the_panel_shows_the_recorders_numbers_and_each_term_is_its_equation() {
    let h = with_panel("fig8", 30);
    let app = h.state();
    let sim = app.main_sim();
    assert!(sim.time() > 0.2, "the run went on: t = {}", sim.time());
    let arm = ArmId(app.selected_arm);
    let f = arm_formulas(sim, arm);
    let row = recorded(sim);
    let c = &sim.arms[arm.0].controller;
    // exactly the recorder's columns (the same f64, not rounded)
    let e_q = vector_of(&f, TermKind::Joint, "q₀ − q");
    for (k, &j) in c.arm.joints.iter().enumerate() {
        assert_eq!(
            e_q[k],
            row(Column::Q0 { arm, k }) - row(Column::Qpos { joint: j }),
            "q₀ − q, joint {k}"
        );
    }
    let e_p = vector_of(&f, TermKind::Position, "p₀ − p");
    for (i, axis) in Axis::ALL.into_iter().enumerate() {
        assert_eq!(
            e_p[i],
            row(Column::P0 { arm, axis }) - row(Column::P { arm, axis }),
            "p₀ − p {axis:?}"
        );
    }
    for t in &f.terms {
        for (k, &tau) in t.torque.iter().enumerate() {
            assert_eq!(
                tau,
                row(Column::TermTorque { arm, term: t.term, k }),
                "{:?} τ joint {k}",
                t.term
            );
        }
    }
    for (k, &a) in c.arm.actuators.iter().enumerate() {
        assert_eq!(f.applied[k], row(Column::Torque { actuator: a }), "motor {k}");
    }
    // each term's torque is its equation on the panel's numbers (Eq. 2: K e + B ė; Eq. 3: J_pᵀ F, here through
    // the controller's own sum since J is not shown), to rounding (1e-12 of the torque's size)
    let e_qd = vector_of(&f, TermKind::Joint, "dq₀ − dq");
    let k_q = &c.gains.joint.stiffness;
    let b_q = &c.gains.joint.damping;
    let tau_q = &f
        .terms
        .iter()
        .find(|t| t.term == TermKind::Joint)
        .expect("joint")
        .torque;
    let scale = tau_q.iter().map(|t| t.abs()).fold(0.0, f64::max);
    assert!(scale > 1e-4, "the joint term is at work: {tau_q:?}");
    for k in 0..tau_q.len() {
        let want: f64 = (0..tau_q.len())
            .map(|j| k_q[(k, j)] * e_q[j] + b_q[(k, j)] * e_qd[j])
            .sum();
        assert!(
            (tau_q[k] - want).abs() <= 1e-12 * scale,
            "joint {k}: {} vs {want}",
            tau_q[k]
        );
    }
    for k in 0..f.sum.len() {
        let sum: f64 = f.terms.iter().map(|t| t.torque[k]).sum();
        assert!(
            (f.sum[k] - sum).abs() <= 1e-12 * scale.max(sum.abs()),
            "Eq. 5 on joint {k}"
        );
    }
    let shares: f64 = f.terms.iter().map(|t| t.share).sum();
    assert!((shares - 1.0).abs() < 1e-12, "shares add up to {shares}");
    // and the panel shows them (rounded as the panel rounds)
    h.get_by_label_contains(&format!("τ_joint = {}", vector(tau_q)));
    h.get_by_label_contains(&format!("p₀ − p = {}", vector(e_p)));
    h.get_by_label("Joint impedance (Eq. 2)");
    h.get_by_label("Task-space position impedance (Eq. 3)");
}

#[test]
fn the_panel_follows_a_gain_changed_while_paused() {
    let mut h = with_panel("fig8", 20);
    let arm = ArmId(h.state().selected_arm);
    let before = arm_formulas(h.state().main_sim(), arm);
    let t = h.state().main_sim().time();
    h.state_mut().runs[0].sim.arms[arm.0].controller.gains.joint.stiffness *= 4.0;
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.main_sim().time(), t, "still paused");
    let after = arm_formulas(app.main_sim(), arm);
    let tau = |f: &ArmFormulas| {
        f.terms
            .iter()
            .find(|t| t.term == TermKind::Joint)
            .expect("joint")
            .torque
            .clone()
    };
    let e_q = vector_of(&after, TermKind::Joint, "q₀ − q");
    assert_eq!(e_q, vector_of(&before, TermKind::Joint, "q₀ − q"), "same state");
    let e_qd = vector_of(&after, TermKind::Joint, "dq₀ − dq");
    let k_q = app.main_sim().arms[arm.0].controller.gains.joint.stiffness.clone();
    let b_q = &app.main_sim().arms[arm.0].controller.gains.joint.damping;
    let (old, new) = (tau(&before), tau(&after));
    for k in 0..new.len() {
        let want: f64 = (0..new.len())
            .map(|j| k_q[(k, j)] * e_q[j] + b_q[(k, j)] * e_qd[j])
            .sum();
        assert!(
            (new[k] - want).abs() <= 1e-12 * want.abs().max(1e-9),
            "joint {k}: {} vs {want}",
            new[k]
        );
    }
    assert_ne!(old, new, "the torque changed with K");
    h.get_by_label_contains(&format!("K_q = {}·I", impedance_lab::app::formula::number(k_q[(0, 0)])));
}

#[test]
fn the_null_space_switch_shows_the_projected_equation() {
    let mut h = with_panel("fig8", 10);
    h.get_by_label("left joint in the null space").click();
    h.run_steps(2);
    let app = h.state();
    // (the first arm's block, the selected arm's: the panel shows it)
    let left = &app.main_sim().arms[app.selected_arm];
    assert_eq!(left.name(), "left");
    assert!(left.controller.joint_projection.is_null_space());
    h.get_by_label("Joint impedance in the null space (Eq. 2, Khatib 1987)");
    assert!(app.fragment().contains("left.joint.null_space=1"), "{}", app.fragment());
}

#[test]
fn the_formula_panel_on_baxter_matches_its_snapshot() {
    let mut h = with_panel("fig8", 60);
    app::snapshot(&mut h, "app_formula_baxter");
}

#[test]
fn the_formula_panel_on_panda_matches_its_snapshot() {
    let sim = Simulation::preset("fig3").expect("fig3");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(1);
    h.state_mut().pick_robot(RobotId::Panda);
    h.run_steps(2);
    assert_eq!(
        h.state().main_sim().scenario.name,
        "panda_playground",
        "{:?}",
        h.state().message
    );
    h.get_by_label("formula panel").click();
    // past the min-jerk's start (t0 = 1 s), so every term is at work
    h.state_mut().runs[0].advance(1500);
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    let f = arm_formulas(h.state().main_sim(), ArmId(0));
    let kinds: Vec<TermKind> = f.terms.iter().map(|t| t.term).collect();
    assert_eq!(
        kinds,
        [
            TermKind::Gravity,
            TermKind::Position,
            TermKind::Orientation,
            TermKind::Joint
        ],
        "the playground's four terms, in the file's order"
    );
    assert_eq!(f.joints.first().map(String::as_str), Some("joint1"));
    app::snapshot(&mut h, "app_formula_panda");
}
