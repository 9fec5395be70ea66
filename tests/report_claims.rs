//! The report's claims, as numbers from our engine running the presets: Fig. 2 converges to q_f; adding the joint
//! term (Fig. 3 → 4) lowers joint drift and raises task error; Fig. 6's orientation error falls as kθ rises;
//! Fig. 7's operational space control collapses det(Λ⁻¹), blows its torques up and diverges (caught, rows kept)
//! while impedance stays bounded; Fig. 8's per-period drift falls below 1e-3 rad with the joint term and stays
//! above 0.1 rad without.

use impedance_lab::scenario::{Scenario, TermSpec};
use impedance_lab::simulation::{Recorder, Simulation, Summary};
use std::path::Path;

fn run(sim: &mut Simulation) -> (Recorder, Summary) {
    let every = sim.record_every(None);
    sim.run(every, |_| {})
}

fn preset(name: &str) -> (Recorder, Summary) {
    let mut sim = Simulation::preset(name).unwrap_or_else(|| panic!("preset {name}"));
    run(&mut sim)
}

#[test]
fn fig2_converges_to_q_f() {
    let mut sim = Simulation::preset("fig2").expect("fig2");
    let (_, summary) = run(&mut sim);
    assert!(summary.completed);
    let q_f = [
        ("right", [-0.105, 0.033, 0.524, 0.524, 0.131, 0.524, -0.524]),
        ("left", [0.105, 0.033, -0.524, 0.524, -0.131, 0.524, 0.524]),
    ];
    for arm in &sim.arms {
        let target = q_f.iter().find(|(n, _)| *n == arm.name()).expect("arm").1;
        for (k, &adr) in arm.controller.arm.qpos.iter().enumerate() {
            let q = sim.engine.data.qpos[adr];
            // Kq = 50, Bq = 10 on ~0.1–1 kg·m² links: settles within a few tenths of a second after t0 + D = 3 s
            assert!(
                (q - target[k]).abs() < 5e-3,
                "{} joint {k}: q {q} vs q_f {}",
                arm.name(),
                target[k]
            );
        }
        let e = summary.arms[arm.name()].final_joint_error_rad.expect("joint term");
        assert!(e < 1e-2, "{}: final ‖q − q0‖ {e}", arm.name());
    }
}

#[test]
fn adding_the_joint_term_lowers_drift_and_raises_task_error() {
    let (_, fig3) = preset("fig3");
    let (_, fig4) = preset("fig4");
    for arm in ["right", "left"] {
        let (a3, a4) = (&fig3.arms[arm], &fig4.arms[arm]);
        let last = |a: &impedance_lab::simulation::summary::ArmSummary| *a.per_period_drift_rad.last().expect("drift");
        assert!(
            last(a4) < 0.1 * last(a3),
            "{arm}: drift fig4 {} vs fig3 {}",
            last(a4),
            last(a3)
        );
        let (e3, e4) = (a3.task_error.expect("task").rms, a4.task_error.expect("task").rms);
        assert!(e4 > e3, "{arm}: task error fig4 {e4} should exceed fig3 {e3}");
    }
}

#[test]
fn orientation_error_falls_as_k_theta_rises() {
    let mut means = Vec::new();
    for k_theta in [1.0, 5.0, 20.0] {
        let mut scenario = Scenario::preset("fig6").expect("fig6");
        for arm in scenario.arms.values_mut() {
            for term in &mut arm.terms {
                if let TermSpec::Orientation { stiffness, .. } = term {
                    *stiffness = k_theta;
                }
            }
        }
        let mut sim = Simulation::new(scenario, "fig6 (kθ sweep)", Path::new(".")).expect("builds");
        let (_, summary) = run(&mut sim);
        let mean: f64 = summary
            .arms
            .values()
            .map(|a| a.orientation_error.expect("orientation").mean)
            .sum::<f64>()
            / 2.0;
        means.push((k_theta, mean));
    }
    assert!(
        means[0].1 > means[1].1 && means[1].1 > means[2].1,
        "mean orientation error vs kθ: {means:?}"
    );
}

#[test]
fn fig7_osc_diverges_near_the_singularity_while_impedance_stays_bounded() {
    let (rec, osc) = preset("fig7_osc");
    let d = osc.unstable.as_ref().expect("operational space control must diverge");
    assert!(
        (1.5..2.0).contains(&d.time_s),
        "diverged at {} s (the report: shortly before 2 s)",
        d.time_s
    );
    assert!(d.term.ends_with(".osc"), "blamed term {}", d.term);
    assert!(!osc.completed);
    // rows up to the divergence are kept: one every 10 ms from t = 0
    let t = rec.column("t").expect("t");
    assert!(
        (t.len() as f64 - (d.time_s / 0.01).floor()).abs() <= 1.0,
        "{} rows for {} s",
        t.len(),
        d.time_s
    );
    assert!(t.iter().all(|x| x.is_finite()));
    for (name, bounded) in [
        ("fig7_impedance", preset("fig7_impedance").1),
        ("fig7_impedance_swapped", preset("fig7_impedance_swapped").1),
    ] {
        assert!(bounded.completed, "{name} must not diverge");
        for (arm, a) in &bounded.arms {
            let o = &osc.arms[arm];
            // det(Λ⁻¹) of OSC collapses by orders of magnitude below where it starts (~7e-2) and below impedance's
            assert!(
                o.min_det_lambda_inv < 1e-3,
                "{arm}: OSC min det {}",
                o.min_det_lambda_inv
            );
            assert!(
                o.min_det_lambda_inv < 1e-2 * a.min_det_lambda_inv,
                "{name} {arm}: det {} vs OSC {}",
                a.min_det_lambda_inv,
                o.min_det_lambda_inv
            );
            // torques: OSC reaches 1e5 N·m and more, impedance stays within a few N·m
            assert!(
                a.max_abs_torque_nm.is_finite() && a.max_abs_torque_nm < 50.0,
                "{name} {arm}: {}",
                a.max_abs_torque_nm
            );
            assert!(
                o.max_abs_torque_nm > 1e5 && o.max_abs_torque_nm > 1e3 * a.max_abs_torque_nm,
                "{arm}: OSC {}",
                o.max_abs_torque_nm
            );
        }
    }
}

#[test]
fn fig8_joint_term_makes_the_motion_repeatable() {
    let (_, with) = preset("fig8");
    let (_, without) = preset("fig8_task_only");
    for arm in ["right", "left"] {
        let w = &with.arms[arm].per_period_drift_rad;
        let wo = &without.arms[arm].per_period_drift_rad;
        assert_eq!((w.len(), wo.len()), (5, 5), "five periods of 2 s in 10 s");
        assert!(
            *w.last().expect("drift") < 1e-3,
            "{arm}: last-period drift with the joint term {w:?}"
        );
        // without it the null space wanders: 0.1–3.3 rad per period, except one period of the right arm that comes
        // back to within 0.098 rad of where it was (the motion is not periodic, so the drift varies)
        assert!(
            wo.iter().all(|&d| d > 0.05),
            "{arm}: drift without the joint term {wo:?}"
        );
        let above = wo.iter().filter(|&&d| d > 0.1).count();
        assert!(
            above >= 4,
            "{arm}: drift above 0.1 rad in only {above} of 5 periods: {wo:?}"
        );
        // after the first period (the move onto the circle) the joint term cuts the drift by orders of magnitude
        assert!(
            wo[1..].iter().zip(&w[1..]).all(|(a, b)| *a > 50.0 * b),
            "{arm}: drift with {w:?} vs without {wo:?}"
        );
    }
}

#[test]
fn scenario_names_are_resolved_against_the_model_with_clear_errors() {
    let mut s = Scenario::preset("fig3").expect("fig3");
    s.arms.get_mut("right").expect("right").end_effector =
        impedance_lab::scenario::EndEffector::Site("right_thumb".into());
    let e = Simulation::new(s, "my.toml", Path::new("."))
        .expect_err("unknown site")
        .to_string();
    assert!(
        e.contains("my.toml") && e.contains("arms.right") && e.contains("right_thumb"),
        "{e}"
    );

    let mut s = Scenario::preset("fig4").expect("fig4");
    let dup = s.arms["left"].terms[0].clone();
    s.arms.get_mut("left").expect("left").terms.push(dup);
    let e = Simulation::new(s, "my.toml", Path::new("."))
        .expect_err("two position terms")
        .to_string();
    assert!(
        e.contains("arms.left.terms[2]") && e.contains("second `position` term"),
        "{e}"
    );

    let mut s = Scenario::preset("fig3").expect("fig3");
    s.model = "no/such/model.xml".into();
    let e = Simulation::new(s, "my.toml", Path::new("."))
        .expect_err("missing model")
        .to_string();
    assert!(e.contains("my.toml") && e.contains("no/such/model.xml"), "{e}");
}
