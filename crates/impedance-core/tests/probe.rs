//! The impedance probe (`simulation::probe`) measures what the analysis predicts: on Baxter's 7-DoF right arm
//! with position + joint impedance (gravity off, as in the Baxter model), the 3×3 stiffness from three small
//! static probes equals K_x = (J K_eff⁻¹ Jᵀ)⁻¹ to 1 %, a torque probe's rotation equals the 6-D compliance's
//! to 1 %, and with the joint term in the null space K_x = K_p and the measurement agrees; the external wrench
//! is exactly qfrc_applied = J_pᵀ s(t) F + J_ωᵀ s(t) τ; an arm that cannot settle, an unknown arm and bad
//! forces are errors.

use impedance_core::dynamics::jacobian_site;
use impedance_core::scenario::Scenario;
use impedance_core::simulation::probe::{ProbeError, ProbeSpec, SettleCriterion, probe};
use impedance_core::simulation::{ExternalWrench, Simulation, WrenchProfile};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// The right arm of fig4's posture with an anisotropic K_p (off-diagonal terms), a joint spring about the
/// initial posture and both targets at the start, so the springs rest where the arm settles.
const SCENARIO: &str = include_str!("../../../tests/data/scenarios/probe_arm.toml");

fn sim(text: &str) -> Simulation {
    let scenario = Scenario::from_toml(text, "probe_test.toml").expect("the scenario parses");
    Simulation::new(scenario, "probe_test.toml", Path::new(".")).expect("the scenario builds")
}

fn spec(force: Vector3<f64>) -> ProbeSpec {
    ProbeSpec {
        arm: "right".into(),
        force_world_n: force,
        torque_world_n_m: None,
        hold_at_s: None,
        settle: SettleCriterion::default(),
    }
}

fn m3(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

#[test]
fn measured_stiffness_equals_k_x_to_one_percent() {
    let mut s = sim(SCENARIO);
    let mut spec = spec(Vector3::new(0.3, -0.2, 0.4));
    spec.torque_world_n_m = Some(Vector3::new(0.0, 0.02, 0.01));
    let report = probe(&mut s, &spec).expect("the probe runs");
    let measured = m3(&report.measured_stiffness);
    let predicted = m3(&report.predicted_stiffness.expect("K_x exists"));
    let error = (measured - predicted).norm() / predicted.norm();
    // Why 1 %: the prediction is the controller's exact linearisation at the settled posture (both springs at
    // rest: no geometric stiffness from a stretched spring; no gravity; no limits near). What separates a
    // measurement from it is (a) the arm's nonlinearity over the probe — the central difference of ±0.54 N
    // probes (≈ 2–4 mm, ≈ 0.005 rad at the joints) cancels the even orders, leaving O(Δq²) ≈ 10⁻⁴ relative —
    // and (b) the settle criterion's residual motion, ≈ 10⁻⁶ m against millimetres: 10⁻³ at the very most.
    // 1 % is a margin of ten over both; the measurement is in fact far closer (printed below).
    assert!(
        error < 0.01,
        "‖K − K_x‖/‖K_x‖ = {error}\nmeasured {measured}\npredicted {predicted}"
    );
    eprintln!("stiffness relative error {error:e}");
    if std::env::var("PROBE_DUMP").is_ok() {
        for [t, x] in report.step_samples.iter().step_by(20) {
            eprintln!("{t:.3} {x:.6e}");
        }
        eprintln!("{report:#?}");
    }
    assert_eq!(report.stiffness_relative_error, Some(error));
    // the springs rest where the arm settles (else the geometric term would enter)
    assert!(report.position_spring_force_at_rest_n < 1e-6);
    // the measured K is symmetric like K_x (to the same 1 %)
    assert!((measured - measured.transpose()).norm() < 0.01 * measured.norm());
    // the step response: the arm overshoots (ζ < 1 along u₁) and both ζ are reported
    let zeta = report.damping_ratio;
    assert!(zeta.predicted.is_some_and(|z| z > 0.0 && z.is_finite()));
    assert!(report.natural_frequency_rad_per_s.predicted.is_some_and(|w| w > 0.0));
    assert!(report.step.final_displacement_m > 0.0);
    // the torque probe: the rotation a torque causes equals the 6-D compliance's to 1 % (same reasons)
    let t = report.torque.expect("a torque probe");
    let (got, want) = (
        Vector3::from(t.rotation_rad),
        Vector3::from(t.predicted_rotation_rad.expect("a prediction")),
    );
    assert!((got - want).norm() < 0.01 * want.norm(), "rotation {got} vs {want}");
    eprintln!(
        "ζ measured {:?} predicted {:?}; ω_n measured {:?} predicted {:?}",
        zeta.measured,
        zeta.predicted,
        report.natural_frequency_rad_per_s.measured,
        report.natural_frequency_rad_per_s.predicted
    );
}

#[test]
fn with_the_joint_term_in_the_null_space_the_hand_feels_k_p_alone() {
    // the same arm with the posture spring through Nᵀ (control::null_space): J M⁻¹ Nᵀ = 0, so K_x = K_p
    // (ellipsoids.rs module docs) and the measured 3×3 equals it to 1 % (the reasons above: the linearisation
    // is exact where both springs rest, and the probe's nonlinearity and settle residual are ≲ 10⁻³)
    // (the joint term is the scenario's last table)
    let text = format!("{}\nnull_space = true\n", SCENARIO.trim_end());
    let mut s = sim(&text);
    assert!(s.arms[0].controller.joint_projection.is_null_space());
    let report = probe(&mut s, &spec(Vector3::new(0.3, -0.2, 0.4))).expect("the probe runs");
    let measured = m3(&report.measured_stiffness);
    let predicted = m3(&report.predicted_stiffness.expect("K_x exists"));
    let k_p = m3(&[[400.0, 50.0, 0.0], [50.0, 250.0, 30.0], [0.0, 30.0, 150.0]]);
    // the prediction is K_p to rounding (Nᵀ through Λ and back: 1e-9)
    assert!((predicted - k_p).norm() < 1e-9 * k_p.norm(), "predicted {predicted}");
    let error = (measured - predicted).norm() / predicted.norm();
    assert!(error < 0.01, "‖K − K_p‖/‖K_p‖ = {error}\nmeasured {measured}");
    eprintln!("null space: stiffness relative error {error:e}");
    // without the projection the joint spring stiffens the hand beyond K_p: the plain probe's K_x differs
    let plain = probe(&mut sim(SCENARIO), &spec(Vector3::new(0.3, -0.2, 0.4))).expect("the probe runs");
    let plain_kx = m3(&plain.predicted_stiffness.expect("K_x exists"));
    assert!((plain_kx - k_p).norm() > 0.02 * k_p.norm(), "plain K_x {plain_kx}");
}

#[test]
fn the_external_wrench_is_j_transpose_of_the_scaled_force_and_torque() {
    let mut s = sim(SCENARIO);
    s.step();
    let site = s.arms[0].controller.arm.site;
    let (f, tau) = (Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.1, 0.0, -0.3));
    let profile = WrenchProfile::Sine {
        start_s: 0.0,
        frequency_hz: 0.5,
    };
    s.external_wrench = Some(ExternalWrench {
        site,
        force_world_n: f,
        torque_world_n_m: tau,
        profile,
    });
    for _ in 0..250 {
        s.step();
    }
    s.control();
    let (model, data) = (&s.engine.model, &s.engine.data);
    let scale = (std::f64::consts::TAU * 0.5 * data.time).sin();
    assert!((profile.scale(data.time) - scale).abs() < 1e-15 && scale > 0.5);
    let nv = model.nv;
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_site(model, data, site, &mut jacp, &mut jacr);
    for i in 0..nv {
        let want: f64 = (0..3)
            .map(|r| jacp[r * nv + i] * f[r] * scale + jacr[r * nv + i] * tau[r] * scale)
            .sum();
        // 1e-12: the same products summed in another order
        assert!(
            (data.qfrc_applied[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "dof {i}"
        );
    }
    assert!(WrenchProfile::Step { start_s: 1.0 }.scale(0.999) == 0.0);
    assert!(WrenchProfile::Step { start_s: 1.0 }.scale(1.0) == 1.0);
    s.external_wrench = None;
    s.control();
    assert!(
        s.engine.data.qfrc_applied.iter().all(|&q| q == 0.0),
        "no force left behind"
    );
}

#[test]
fn bad_probes_are_errors_naming_what_is_wrong() {
    let mut s = sim(SCENARIO);
    let e = probe(&mut s, &spec(Vector3::zeros())).unwrap_err();
    assert!(matches!(e, ProbeError::BadVector { flag: "force", .. }), "{e}");
    assert!(e.to_string().contains("must not be zero"), "{e}");
    let e = probe(&mut s, &spec(Vector3::new(f64::NAN, 0.0, 1.0))).unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
    let e = probe(&mut s, &spec(Vector3::new(0.0, 0.0, 1e7))).unwrap_err();
    assert!(e.to_string().contains("more than the limit"), "{e}");
    let mut bad = spec(Vector3::z());
    bad.arm = "left".into();
    let e = probe(&mut s, &bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--arm left: the scenario has no such arm (it has `right`)"
    );
    let mut bad = spec(Vector3::z());
    bad.hold_at_s = Some(5.0);
    assert!(matches!(probe(&mut s, &bad), Err(ProbeError::BadHoldTime { .. })));
}

#[test]
fn an_arm_that_cannot_settle_is_an_error() {
    // no damping at all (B_p = 0, B_q tiny): the arm rings for far longer than a 2 s limit
    let text = SCENARIO
        .replace("damping = 15.0", "damping = 1e-9")
        .replace("damping = 3.0", "damping = 1e-9");
    let mut s = sim(&text);
    let mut spec = spec(Vector3::z());
    spec.settle.time_limit_s = 2.0;
    // the arm starts at rest at its target: it settles at once, then rings under the first probe
    let e = probe(&mut s, &spec).unwrap_err();
    match &e {
        ProbeError::NotSettled { phase, limit_s, .. } => {
            assert!(phase.starts_with("probe 1"), "{phase}");
            assert_eq!(*limit_s, 2.0);
        }
        other => panic!("{other}"),
    }
}
