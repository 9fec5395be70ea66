//! The impedance probe in the real app (issue 13 §3, egui_kittest): switched on from the side panel it applies
//! exactly s(t)·F at the selected arm's hand (the simulation's external wrench), the readout's predicted
//! stiffness along u is the headless probe's 1-DoF model (k = 1/(uᵀ C_x u)), a settled constant push measures
//! that stiffness to 2 % on a 7-DoF arm with position + joint impedance, a twist turns the hand as the 6-D
//! compliance predicts (2 %), new settings while pushing are read against the unloaded posture, a step's ζ is
//! the 1-DoF model's to 5 %, dragging the arrow's tip aims the force in the plane facing the camera, and Reset
//! or a new scenario ends the probe; the URL fragment starts, retunes and ends it and is written back as given.

#[path = "support/app.rs"]
mod app;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::app::gizmo::{Projection, TranslateGizmo};
use impedance_lab::app::probe::{ProbeIntent, ProbeKind, ProbeProfile, ProbeReadout, ProbeSettings};
use impedance_lab::scenario::Scenario;
use impedance_lab::simulation::{Simulation, WrenchProfile};
use nalgebra::Vector3;
use std::path::Path;

/// Baxter's right arm at fig4's posture with position + joint impedance, both targets held at the start (so
/// the springs rest where the arm settles), gravity off as in the Baxter model: the headless probe's test arm.
const SCENARIO: &str = include_str!("data/scenarios/probe_arm.toml");

/// Click a side-panel widget, scrolled into view first.
fn click(h: &mut Harness<'static, ImpedanceLabApp>, label: &str) {
    h.run_steps(1);
    h.get_by_label(label).scroll_to_me();
    h.run_steps(2);
    h.get_by_label(label).click();
    h.run_steps(1);
}

fn harness() -> Harness<'static, ImpedanceLabApp> {
    // (the headless probes' 1 s is too short for the app's runs of several seconds)
    let text = SCENARIO.replace("duration = 1.0", "duration = 30.0");
    assert_ne!(text, SCENARIO);
    let scenario = Scenario::from_toml(&text, "app_probe_test.toml").expect("parses");
    let sim = Simulation::new(scenario, "app_probe_test.toml", Path::new(".")).expect("builds");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(2);
    h
}

/// Advance the main run by `t_s` simulated seconds (paused: the frames draw, the clock adds nothing).
fn advance(h: &mut Harness<'static, ImpedanceLabApp>, t_s: f64) {
    let dt = h.state().main_sim().engine.model.opt.timestep_s;
    h.state_mut().clock.paused = true;
    h.state_mut().runs[0].advance((t_s / dt).round() as usize);
    h.run_steps(2);
}

/// The probe's readout now.
fn readout(h: &Harness<'static, ImpedanceLabApp>) -> ProbeReadout {
    let app = h.state();
    app.runs[0]
        .probe
        .as_ref()
        .and_then(|p| p.readout(app.main_sim()))
        .expect("a probe with a readout")
}

#[test]
fn a_constant_push_measures_the_predicted_stiffness() {
    let mut h = harness();
    let u = Vector3::new(0.3, -0.2, 0.4).normalize();
    h.state_mut().probe_settings = ProbeSettings {
        profile: ProbeProfile::Constant,
        magnitude_n: 2.0,
        direction_world: u,
        ..ProbeSettings::default()
    };
    click(&mut h, "probe: push the right hand");
    h.run_steps(1);
    let app = h.state();
    let probe = app.runs[0].probe.as_ref().expect("the probe is on");
    let wrench = app.main_sim().external_wrench.as_ref().expect("the wrench is applied");
    assert_eq!(wrench.force_world_n, u * 2.0);
    assert_eq!(wrench.profile, WrenchProfile::Constant);
    assert_eq!(wrench.site, app.main_sim().arms[0].controller.arm.site);
    // the prediction is the headless probe's 1-DoF model along u: k = 1/(uᵀ C_x u) at the start posture
    let c = probe.compliance_m_per_n.expect("C_x is bounded");
    let k = probe.model.k_n_per_m.expect("k");
    assert!((k - 1.0 / u.dot(&(c * u))).abs() < 1e-9 * k, "k = {k}");
    advance(&mut h, 4.0);
    let r = readout(&h);
    assert!(r.settled, "settled after 4 s");
    let measured = r.measured_stiffness_n_per_m.expect("measured");
    // Why 2 %: the arm is redundant, so a force along u also moves the hand across u (C_x is not diagonal in
    // u's frame) and |F| / (u · Δx) is 1/(uᵀ C_x u) only to the static linearisation's accuracy (the probe's
    // ≈ 4 mm moves the joints ≈ 0.01 rad: O(Δq) ≈ 1 % of nonlinearity, one-sided here, where the headless probe's
    // central differences cancel it), plus the settle residual (≤ 0.5 %).
    assert!(
        (measured - k).abs() < 0.02 * k,
        "measured {measured} N/m vs predicted {k} N/m"
    );
    // the displacement is C_x F to the same tolerance, as a vector
    let predicted = r.predicted_displacement_m.expect("C_x F");
    assert!(
        (r.displacement_m - predicted).norm() < 0.02 * predicted.norm(),
        "Δx {} vs C_x F {}",
        r.displacement_m,
        predicted
    );
    // the readout is on screen with both numbers
    assert!(h.query_by_label_contains("N/m measured").is_some());
    eprintln!("app probe: measured {measured:.2} N/m, predicted {k:.2} N/m");
}

#[test]
fn new_settings_while_pushing_keep_the_unloaded_reference() {
    let mut h = harness();
    let mut settings = ProbeSettings {
        profile: ProbeProfile::Constant,
        magnitude_n: 2.0,
        direction_world: Vector3::z(),
        ..ProbeSettings::default()
    };
    h.state_mut().probe_settings = settings;
    click(&mut h, "probe: push the right hand");
    advance(&mut h, 3.0);
    let reference = h.state().runs[0].probe.as_ref().unwrap().reference.hand_world_m;
    let first = readout(&h);
    // twice the force (as a dragged slider does): the same reference, twice the displacement, the same k
    settings.magnitude_n = 4.0;
    h.state_mut().apply_probe(ProbeIntent::Start(settings));
    advance(&mut h, 3.0);
    let probe = h.state().runs[0].probe.as_ref().unwrap();
    assert_eq!(
        probe.reference.hand_world_m, reference,
        "the reference is the unloaded posture"
    );
    let second = readout(&h);
    assert!(second.settled);
    let (k, k_pred) = (
        second.measured_stiffness_n_per_m.unwrap(),
        second.predicted_stiffness_n_per_m.unwrap(),
    );
    // 2 %: as the first test (the linearisation over twice the displacement, ≈ 8 mm)
    assert!((k - k_pred).abs() < 0.02 * k_pred, "{k} vs {k_pred} N/m");
    assert!(
        (second.along_m / first.along_m - 2.0).abs() < 0.04,
        "twice the force, twice the displacement: {} vs {} m",
        second.along_m,
        first.along_m
    );
}

#[test]
fn a_constant_twist_turns_the_hand_as_the_6d_compliance_predicts() {
    let mut h = harness();
    let u = Vector3::new(0.0, 2.0, 1.0).normalize();
    h.state_mut().probe_settings = ProbeSettings {
        kind: ProbeKind::Twist,
        profile: ProbeProfile::Constant,
        torque_n_m: 0.1,
        direction_world: u,
        ..ProbeSettings::default()
    };
    click(&mut h, "probe: twist the right hand");
    h.run_steps(1);
    let app = h.state();
    let wrench = app.main_sim().external_wrench.as_ref().expect("the wrench is applied");
    assert_eq!(wrench.torque_world_n_m, u * 0.1);
    assert_eq!(wrench.force_world_n, Vector3::zeros());
    advance(&mut h, 4.0);
    let r = readout(&h);
    assert!(r.settled, "settled after 4 s");
    let predicted = r.predicted_rotation_rad.expect("the 6-D compliance is bounded");
    // Why 2 %: as the push's (the linearisation at the start posture, one-sided: ≈ 0.005 rad of joint motion here,
    // O(Δq) ≈ 0.5 %; the settle residual ≤ 0.5 %)
    assert!(
        (r.rotation_rad - predicted).norm() < 0.02 * predicted.norm(),
        "θ {} vs predicted {}",
        r.rotation_rad,
        predicted
    );
    let (k, k_pred) = (
        r.measured_rotational_stiffness_n_m_per_rad.expect("measured"),
        r.predicted_rotational_stiffness_n_m_per_rad.expect("predicted"),
    );
    assert!((k - k_pred).abs() < 0.02 * k_pred, "{k} vs {k_pred} N·m/rad");
    assert!(r.predicted_zeta.is_none(), "the 1-DoF model is translational");
    assert!(h.query_by_label_contains("N·m/rad measured").is_some());
    eprintln!("app twist: {k:.3} N·m/rad measured, {k_pred:.3} predicted");
}

#[test]
fn a_step_reports_its_overshoot_against_the_prediction() {
    let mut h = harness();
    h.state_mut().probe_settings = ProbeSettings {
        profile: ProbeProfile::Step,
        magnitude_n: 2.0,
        direction_world: Vector3::z(),
        ..ProbeSettings::default()
    };
    click(&mut h, "probe: push the right hand");
    h.run_steps(1);
    advance(&mut h, 6.0);
    let r = readout(&h);
    let step = r.step.expect("the step's metrics once settled");
    let zeta = r.predicted_zeta.expect("ζ predicted");
    assert!(zeta > 0.0 && zeta < 1.0, "underdamped along z: ζ = {zeta}");
    // the measured ζ (from the overshoot) is the 1-DoF model's to 5 %: the model along u = z leaves out the
    // coupling to the other directions (C_x, B_x and Λ are not diagonal in a common frame) and the null-space
    // motion of the redundant arm — the headless probe's ζ is 0.635 against 0.640, this one ≈ 0.624 vs 0.631
    let predicted = r.predicted_overshoot.expect("predicted overshoot");
    let measured_zeta = step.zeta_overshoot.expect("an overshoot, so a ζ");
    assert!(
        (measured_zeta - zeta).abs() < 0.05 * zeta,
        "ζ {measured_zeta} vs {zeta}; overshoot {} vs {predicted}",
        step.overshoot
    );
    assert!(h.query_by_label_contains("step: overshoot").is_some());
    eprintln!(
        "app step: overshoot {:.4} (predicted {predicted:.4}), ζ {:?} (predicted {zeta:.3})",
        step.overshoot, step.zeta_overshoot
    );
}

#[test]
fn dragging_the_arrow_tip_aims_the_force() {
    let mut h = harness();
    h.state_mut().probe_settings.profile = ProbeProfile::Constant;
    h.state_mut().probe_settings.direction_world = Vector3::x();
    let settings = h.state().probe_settings;
    h.state_mut().apply_probe(ProbeIntent::Start(settings));
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    let app = h.state();
    let rect = app.last_view_rect.expect("drawn");
    let proj = Projection::new(&app.camera, rect).expect("invertible");
    let site = app.main_sim().arms[0].controller.arm.site;
    let hand = app.main_sim().engine.data.site_xpos[site];
    let length = 1.5 * TranslateGizmo::handle_length_m(&app.camera);
    let tip = proj.to_screen(&(hand + Vector3::x() * length)).expect("visible");
    let hand_px = proj.to_screen(&hand).expect("visible");
    assert!(rect.contains(tip), "the tip {tip:?} is in the view {rect:?}");
    let eye_before = app.camera.eye_direction();
    // drag the tip to straight above the hand on the screen
    let to = hand_px + egui::vec2(0.0, -(tip - hand_px).length());
    h.hover_at(tip);
    h.run_steps(1);
    h.drag_at(tip);
    h.run_steps(1);
    for k in 1..=5 {
        h.hover_at(tip + (to - tip) * (k as f32 / 5.0));
        h.run_steps(1);
    }
    h.drop_at(to);
    h.run_steps(2);
    let app = h.state();
    let u = app.probe_settings.direction_world;
    assert!((u.norm() - 1.0).abs() < 1e-12, "a unit vector");
    // in the plane through the hand facing the camera, pointing to the screen's up
    let view = app.camera.eye_direction().cast::<f64>();
    assert!(u.dot(&view).abs() < 1e-6, "u ⊥ the view direction: {u}");
    let (_, up) = app.camera.right_up();
    assert!(u.dot(&up.cast::<f64>()) > 0.99, "u is the screen's up: {u}");
    let wrench = app.main_sim().external_wrench.as_ref().expect("still on");
    assert!((wrench.force_world_n - u * app.probe_settings.magnitude_n).norm() < 1e-12);
    // the camera did not orbit: the drag was the arrow's
    assert_eq!(app.camera.eye_direction(), eye_before);
}

#[test]
fn reset_and_a_new_scenario_end_the_probe() {
    let mut h = harness();
    click(&mut h, "probe: push the right hand");
    h.run_steps(2);
    assert!(h.state().main_sim().external_wrench.is_some());
    h.state_mut().reset();
    h.run_steps(1);
    assert!(h.state().runs[0].probe.is_none() && h.state().main_sim().external_wrench.is_none());
    click(&mut h, "probe: push the right hand");
    h.run_steps(2);
    h.state_mut().open_preset("fig4").expect("fig4");
    h.run_steps(1);
    assert!(h.state().runs[0].probe.is_none() && h.state().main_sim().external_wrench.is_none());
    // the settings stay for the next probe
    assert_eq!(h.state().probe_settings.profile, ProbeProfile::Step);
}

#[test]
fn the_fragment_starts_retunes_and_ends_the_probe() {
    let mut h = app::harness(Simulation::preset("fig3").expect("fig3"), Box::new(app::SharedRobots));
    h.run_steps(1);
    let link = "scenario=fig3&probe=right&probe.profile=constant&probe.force_n=20&probe.direction=1,0,0";
    let problems = h.state_mut().apply_fragment(link);
    assert!(problems.is_empty(), "{problems:?}");
    let app = h.state();
    let probe = app.runs[0].probe.as_ref().expect("the link starts the probe");
    assert_eq!(app.main_sim().arms[probe.arm.0].name(), "right");
    let wrench = app.main_sim().external_wrench.expect("its wrench");
    assert_eq!(wrench.force_world_n, Vector3::new(20.0, 0.0, 0.0));
    assert_eq!(wrench.torque_world_n_m, Vector3::zeros());
    assert_eq!(wrench.profile, WrenchProfile::Constant);
    assert_eq!(
        app.fragment(),
        link,
        "written back as given (only what differs from the defaults)"
    );

    // the same link again (the shell re-reading it) leaves the probe as it is
    advance(&mut h, 0.2);
    let (start_s, reference) = {
        let p = h.state().runs[0].probe.as_ref().unwrap();
        (p.start_s, p.reference.hand_world_m)
    };
    assert!(h.state_mut().apply_fragment(link).is_empty());
    assert_eq!(h.state().runs[0].probe.as_ref().unwrap().start_s, start_s);
    // another force retunes it: the same unloaded reference, the new force from now
    let t_s = h.state().main_sim().time();
    assert!(t_s > start_s + 0.1);
    assert!(
        h.state_mut()
            .apply_fragment(&link.replace("force_n=20", "force_n=40"))
            .is_empty()
    );
    let p = h.state().runs[0].probe.as_ref().unwrap();
    assert_eq!((p.start_s, p.reference.hand_world_m), (t_s, reference));
    assert_eq!(
        h.state().main_sim().external_wrench.unwrap().force_world_n,
        Vector3::new(40.0, 0.0, 0.0)
    );

    // a twist on the other arm: that arm's probe, its torque along the normalised direction
    let twist = "scenario=fig3&probe=left&probe.kind=twist&probe.torque_n_m=2&probe.direction=0,3,4";
    assert!(h.state_mut().apply_fragment(twist).is_empty());
    let app = h.state();
    let p = app.runs[0].probe.as_ref().unwrap();
    assert_eq!(app.main_sim().arms[p.arm.0].name(), "left");
    let wrench = app.main_sim().external_wrench.unwrap();
    assert!(
        (wrench.torque_world_n_m - Vector3::new(0.0, 1.2, 1.6)).norm() < 1e-12,
        "{wrench:?}"
    );
    assert_eq!(wrench.force_world_n, Vector3::zeros());
    assert_eq!(app.probe_settings.kind, ProbeKind::Twist);
    assert_eq!(
        app.fragment(),
        "scenario=fig3&probe=left&probe.kind=twist&probe.torque_n_m=2&probe.direction=0,0.6,0.8"
    );

    // a link without `probe=` ends it (a fragment is the whole state)
    assert!(h.state_mut().apply_fragment("scenario=fig3").is_empty());
    assert!(h.state().runs[0].probe.is_none() && h.state().main_sim().external_wrench.is_none());
    assert_eq!(h.state().fragment(), "scenario=fig3");

    // bad values are named, none starts a probe
    let problems = h.state_mut().apply_fragment(
        "scenario=fig3&probe=elbow&probe.force_n=500&probe.direction=0,0,0&probe.kind=shove&probe.mass=1",
    );
    for expected in [
        "no arm `elbow`",
        "`probe.force_n` = 500 is outside 0 … 200 N",
        "`probe.direction`: `0,0,0` is not a direction",
        "`probe.kind`: `shove` is not push or twist",
        "unknown key `probe.mass`",
    ] {
        assert!(
            problems.iter().any(|p| p.contains(expected)),
            "{expected}: {problems:?}"
        );
    }
    assert!(h.state().runs[0].probe.is_none() && h.state().main_sim().external_wrench.is_none());
}
