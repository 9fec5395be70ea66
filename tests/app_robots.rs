//! The app on Menagerie robots (Panda, ALOHA), driven through egui_kittest on a CPU adapter: the side panel and
//! the plots are generated from the scenario and the model (arm and joint names), a term switch sends that term's
//! torque to zero, a gain slider sets the gain, every arm's gizmo moves its p0, the robot picker and `robot=` in
//! the URL fragment load a robot through the shell's provider (at once or later), and the views match their
//! snapshots.

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use impedance_lab::app::gizmo::{Projection, TranslateGizmo};
use impedance_lab::app::robots::{RobotDelivery, RobotProvider, default_scenario, presets_of};
use impedance_lab::app::{ImpedanceLabApp, files};
use impedance_lab::control::TermKind;
use impedance_lab::robots::{RobotId, RobotOptions};
use impedance_lab::simulation::{ArmId, Column, Simulation};
use impedance_lab::trajectory::PointSample;
use nalgebra::{Matrix3, Vector3};
use std::sync::{Arc, Mutex};

#[path = "support/app.rs"]
mod app;

use app::{SharedRobots, loaded};

const ALOHA_SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/scenarios/aloha_kittest.toml");

/// Keeps the requests; the test delivers them when it wants (as a download would, later).
#[derive(Clone, Default)]
struct LaterRobots(Arc<Mutex<Vec<RobotDelivery>>>);

impl RobotProvider for LaterRobots {
    fn request(&self, _robot: RobotId, deliver: RobotDelivery) {
        self.0.lock().unwrap().push(deliver);
    }
}

/// The real app on Baxter's fig3 with `provider`, in a 1280×800 window.
fn harness_with(provider: Box<dyn RobotProvider>) -> Harness<'static, ImpedanceLabApp> {
    app::harness(Simulation::preset("fig3").expect("fig3"), provider)
}

/// The app on Panda's playground (picked like the user does: through the app's picker call).
fn panda() -> Harness<'static, ImpedanceLabApp> {
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(1);
    h.state_mut().pick_robot(RobotId::Panda);
    h.run_steps(2);
    assert_eq!(
        h.state().main_sim().scenario.name,
        "panda_playground",
        "{:?}",
        h.state().message
    );
    h
}

/// The app on the test's two-arm ALOHA scenario (opened as a file, which asks for the robot).
fn aloha() -> Harness<'static, ImpedanceLabApp> {
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(1);
    h.state_mut()
        .open_incoming(files::Incoming::read(std::path::Path::new(ALOHA_SCENARIO)));
    h.run_steps(2);
    assert_eq!(
        h.state().main_sim().scenario.name,
        "aloha_kittest",
        "{:?}",
        h.state().message
    );
    h
}

fn arm_index(app: &ImpedanceLabApp, name: &str) -> usize {
    app.main_sim().arms.iter().position(|a| a.name() == name).expect("arm")
}

fn joint_names(app: &ImpedanceLabApp, arm: usize) -> Vec<String> {
    let sim = app.main_sim();
    sim.arms[arm]
        .controller
        .arm
        .joints
        .iter()
        .map(|&j| sim.engine.model.joints[j].name.clone())
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Clicks `arm`'s position switch and checks that the term's torque and its recorded (plotted) trace are zero
/// on every joint of the arm while the other arms keep theirs.
fn switch_off_position(h: &mut Harness<'static, ImpedanceLabApp>, arm_name: &str) {
    let arm = arm_index(h.state(), arm_name);
    // a target 5 cm above where it is, so the position term pulls
    let run = &mut h.state_mut().runs[0].sim.arms[arm];
    let p = run.p0.p + Vector3::new(0.0, 0.0, 0.05);
    run.point_override = Some(PointSample::at_rest(p));
    h.run_steps(10);
    let others: Vec<(usize, bool)> = (0..h.state().main_sim().arms.len())
        .filter(|&i| i != arm)
        .map(|i| {
            (
                i,
                h.state().main_sim().arms[i].controller.is_enabled(TermKind::Position),
            )
        })
        .collect();
    let before = max_abs(h.state().main_sim().arms[arm].controller.term(TermKind::Position));
    assert!(before > 0.1, "{arm_name}: the position term works before: {before} N·m");
    h.get_by_label(&format!("{arm_name} position")).click_accesskit();
    h.run_steps(10);
    let app = h.state();
    let sim = app.main_sim();
    assert!(!sim.arms[arm].controller.is_enabled(TermKind::Position));
    assert_eq!(max_abs(sim.arms[arm].controller.term(TermKind::Position)), 0.0);
    for &(o, on) in &others {
        assert_eq!(
            sim.arms[o].controller.is_enabled(TermKind::Position),
            on,
            "the other arm keeps its switch"
        );
    }
    let history = &app.runs[0].history;
    let last = history.row(history.len() - 1);
    for k in 0..sim.arms[arm].controller.arm.joints.len() {
        let column = Column::TermTorque {
            arm: ArmId(arm),
            term: TermKind::Position,
            k,
        };
        let c = history.index_of(column).expect("the torque column");
        assert_eq!(last[c], 0.0, "the plotted trace of {} is zero", history.columns()[c]);
    }
}

/// Sets `arm`'s position K slider to 800 N/m: the gain is 800 I, the other arms keep theirs.
fn slide_position_k(h: &mut Harness<'static, ImpedanceLabApp>, arm_name: &str) {
    h.run_steps(2);
    let arm = arm_index(h.state(), arm_name);
    let others: Vec<(usize, Matrix3<f64>)> = h
        .state()
        .main_sim()
        .arms
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != arm)
        .map(|(i, a)| (i, a.controller.gains.position.stiffness))
        .collect();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, &format!("{arm_name} position K"))
        .set_value_accesskit(800.0);
    h.run_steps(2);
    let sim = h.state().main_sim();
    let k = sim.arms[arm].controller.gains.position.stiffness;
    // the slider sets K = 800 I exactly (no rounding is configured); 1e-9 relative for the float path
    assert!((k - Matrix3::identity() * 800.0).amax() < 800.0 * 1e-9, "{k}");
    for (i, k) in others {
        assert_eq!(
            sim.arms[i].controller.gains.position.stiffness, k,
            "arm {i} keeps its gain"
        );
    }
}

/// Drags `arm`'s gizmo 0.1 m along world x (paused): p0 moves by that, the target holds, the arm is selected.
fn drag_gizmo(h: &mut Harness<'static, ImpedanceLabApp>, arm_name: &str) {
    h.run_steps(3);
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    let arm = arm_index(h.state(), arm_name);
    let app = h.state();
    let rect = app.last_view_rect.expect("the view was drawn");
    let proj = Projection::new(&app.camera, rect).expect("invertible");
    let p_start = app.main_sim().arms[arm].p0.p;
    let len = TranslateGizmo::handle_length_m(&app.camera);
    let grab_world = p_start + 0.6 * len * Vector3::x();
    let grab = proj.to_screen(&grab_world).expect("visible");
    assert!(
        rect.contains(grab),
        "{arm_name}'s gizmo is in the view: {grab:?} in {rect:?}"
    );
    let to = proj
        .to_screen(&(grab_world + Vector3::new(0.1, 0.0, 0.0)))
        .expect("visible");
    h.hover_at(grab);
    h.run_steps(1);
    h.drag_at(grab);
    h.run_steps(1);
    for k in 1..=5 {
        h.hover_at(grab + (to - grab) * (k as f32 / 5.0));
        h.run_steps(1);
    }
    h.drop_at(to);
    h.run_steps(2);
    let app = h.state();
    let moved = app.main_sim().arms[arm].p0.p - p_start;
    // pointer positions are f32 points: well under 1 mm at the framed distance
    assert!(
        (moved - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-3,
        "{arm_name}: p0 moved by {moved:?}, expected 0.1 m along x"
    );
    assert!(
        app.main_sim().arms[arm].point_override.is_some(),
        "released without resume: the target holds"
    );
    assert_eq!(app.selected_arm, arm, "dragging an arm's gizmo selects it");
}

/// The plots' joint switches of every arm are the model's joint names (selecting each arm in turn), and the
/// side panel names its arms and per-axis sliders by them.
fn plots_name_the_model_joints(h: &mut Harness<'static, ImpedanceLabApp>) {
    h.run_steps(3);
    let arms: Vec<String> = h.state().main_sim().arms.iter().map(|a| a.name().to_string()).collect();
    for (i, name) in arms.iter().enumerate() {
        h.get_by_role_and_label(egui::accesskit::Role::RadioButton, name)
            .click_accesskit();
        h.run_steps(2);
        assert_eq!(h.state().selected_arm, i);
        h.get_by_label(&format!("{name} arm"));
        let joints = joint_names(h.state(), i);
        assert!(!joints.is_empty());
        for j in &joints {
            // the plot's joint switch (only the selected arm's are shown)
            h.get_by_role_and_label(egui::accesskit::Role::CheckBox, j);
        }
        // the per-axis joint sliders carry the joint names too
        h.get_by_label(&format!("{name} joint per axis")).click_accesskit();
        h.run_steps(2);
        for j in &joints {
            h.get_by_role_and_label(egui::accesskit::Role::Slider, &format!("{name} joint K {j}"));
        }
    }
}

#[test]
fn panda_is_one_arm_named_panda_with_the_models_seven_joints() {
    let h = panda();
    let app = h.state();
    assert_eq!(app.robot(), Some(RobotId::Panda));
    let names: Vec<&str> = app.main_sim().arms.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["panda"]);
    let joints = joint_names(app, 0);
    let expected: Vec<String> = (1..=7).map(|k| format!("joint{k}")).collect();
    assert_eq!(joints, expected);
    assert!(
        app.loaded_robot(RobotId::Panda).is_some_and(|l| l.meshes.is_some()),
        "Panda's meshes are drawn"
    );
}

#[test]
fn panda_term_switch_sends_its_torque_to_zero() {
    let mut h = panda();
    switch_off_position(&mut h, "panda");
}

#[test]
fn panda_gain_slider_sets_the_gain() {
    let mut h = panda();
    slide_position_k(&mut h, "panda");
}

#[test]
fn panda_gizmo_moves_p0() {
    let mut h = panda();
    drag_gizmo(&mut h, "panda");
}

#[test]
fn panda_plots_show_the_models_joint_names() {
    let mut h = panda();
    plots_name_the_model_joints(&mut h);
}

#[test]
fn aloha_is_two_arms_named_by_the_scenario_with_the_models_joints() {
    let h = aloha();
    let app = h.state();
    assert_eq!(app.robot(), Some(RobotId::Aloha));
    let names: Vec<&str> = app.main_sim().arms.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["left_viperx", "right_viperx"]);
    let six = [
        "waist",
        "shoulder",
        "elbow",
        "forearm_roll",
        "wrist_angle",
        "wrist_rotate",
    ];
    for (i, side) in ["left", "right"].iter().enumerate() {
        let expected: Vec<String> = six.iter().map(|j| format!("{side}/{j}")).collect();
        assert_eq!(joint_names(app, i), expected);
    }
}

#[test]
fn aloha_term_switch_sends_its_torque_to_zero_on_each_arm() {
    let mut h = aloha();
    switch_off_position(&mut h, "right_viperx");
    switch_off_position(&mut h, "left_viperx");
}

#[test]
fn aloha_gain_slider_sets_the_gain() {
    let mut h = aloha();
    slide_position_k(&mut h, "right_viperx");
}

#[test]
fn aloha_gizmo_moves_p0_on_both_arms() {
    let mut h = aloha();
    // the right arm is not the selected one: its own gizmo takes the drag
    drag_gizmo(&mut h, "right_viperx");
    drag_gizmo(&mut h, "left_viperx");
}

#[test]
fn aloha_plots_show_the_models_joint_names() {
    let mut h = aloha();
    plots_name_the_model_joints(&mut h);
}

#[test]
fn ctrl_dragging_a_panda_link_pulls_it() {
    let mut h = panda();
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    let app = h.state();
    let model = &app.main_sim().engine.model;
    let body = model.bodies.iter().position(|b| b.name == "link4").expect("body");
    let geom = model.geoms.iter().position(|g| g.body == body).expect("a geom");
    let proj = Projection::new(&app.camera, app.last_view_rect.expect("drawn")).expect("invertible");
    let at = proj
        .to_screen(&app.main_sim().engine.data.geom_xpos[geom])
        .expect("visible");
    h.hover_at(at);
    h.run_steps(1);
    h.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::CTRL,
    });
    h.run_steps(1);
    h.hover_at(at + egui::vec2(0.0, -60.0));
    h.run_steps(1);
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(1);
    let sim = h.state().main_sim();
    let pert = sim.perturbation.expect("a pull while held");
    let picked = &sim.engine.model.bodies[pert.body].name;
    assert!(picked.starts_with("link"), "a Panda link is pulled: {picked}");
    let lift_m = pert.target_world_m.z - pert.anchor_world(&sim.engine.data).z;
    assert!(lift_m > 0.05, "60 points up: the target is {lift_m} m above the anchor");
    h.drop_at(at + egui::vec2(0.0, -60.0));
    h.run_steps(1);
    assert!(h.state().main_sim().perturbation.is_none(), "released: no pull");
}

#[test]
fn the_robot_combo_loads_a_robot_and_the_scenario_combo_lists_its_presets() {
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(2);
    assert_eq!(h.state().robot(), Some(RobotId::Baxter));
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "robot")
        .click();
    h.run_steps(2);
    h.get_by_label("Panda").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.robot(), Some(RobotId::Panda), "{:?}", app.message);
    assert_eq!(
        Some(app.main_sim().scenario.name.clone()),
        default_scenario(RobotId::Panda)
    );
    // the scenario list is the robot's presets, generated from the presets' `model`
    let presets = presets_of(RobotId::Panda);
    assert!(presets.iter().any(|p| p == "panda_playground") && !presets.iter().any(|p| p == "fig3"));
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "scenario")
        .click();
    h.run_steps(2);
    for p in &presets {
        h.get_by_label(p);
    }
    assert!(
        h.query_by_label("fig3").is_none(),
        "Baxter's presets are not offered on Panda"
    );
    h.key_press(egui::Key::Escape);
    h.run_steps(1);
    // back to Baxter: its default scenario and its presets' camera
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "robot")
        .click();
    h.run_steps(2);
    h.get_by_label("Baxter").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.robot(), Some(RobotId::Baxter));
    assert_eq!(app.main_sim().scenario.name, "fig3");
    assert_eq!(app.fragment(), "scenario=fig3", "Baxter's fragments name no robot");
}

#[test]
fn a_robot_that_fails_to_load_is_reported_and_the_run_goes_on() {
    let provider = impedance_lab::app::robots::Unavailable("no network here".into());
    let mut h = harness_with(Box::new(provider));
    h.run_steps(2);
    let t0 = h.state().main_sim().time();
    h.state_mut().pick_robot(RobotId::Gen3);
    h.run_steps(3);
    let app = h.state();
    assert!(app.pending_robot.is_none());
    let message = app.message.clone().unwrap_or_default();
    assert!(
        message.contains("Gen3") && message.contains("no network here"),
        "{message}"
    );
    assert_eq!(app.main_sim().scenario.name, "fig3", "the run stays");
    assert!(app.main_sim().time() > t0, "and goes on");
}

#[test]
fn a_robot_fragment_loads_the_robot_then_applies_the_rest_once_delivered() {
    let later = LaterRobots::default();
    let mut h = harness_with(Box::new(later.clone()));
    h.run_steps(2);
    let fragment = "#robot=panda&scenario=panda_playground&panda.position.k=800&panda.joint.on=0";
    let problems = h.state_mut().apply_fragment(fragment);
    assert_eq!(problems, ["loading Panda…"]);
    h.run_steps(3);
    // still loading: Baxter runs, the shell keeps the fragment it was given, the panel says so
    assert_eq!(h.state().main_sim().scenario.name, "fig3");
    assert_eq!(h.state().fragment(), fragment.trim_start_matches('#'));
    h.get(egui_kittest::kittest::by().label_contains("loading Panda"));
    let deliveries = std::mem::take(&mut *later.0.lock().unwrap());
    assert_eq!(deliveries.len(), 1);
    assert_eq!(deliveries[0].robot(), RobotId::Panda);
    // delivered from another thread, as a download would be
    let d = deliveries.into_iter().next().unwrap();
    std::thread::spawn(move || d.deliver(loaded(RobotId::Panda)))
        .join()
        .unwrap();
    h.run_steps(2);
    let app = h.state();
    assert!(app.pending_robot.is_none());
    assert_eq!(app.main_sim().scenario.name, "panda_playground", "{:?}", app.message);
    let arm = &app.main_sim().arms[0];
    assert_eq!(arm.controller.gains.position.stiffness, Matrix3::identity() * 800.0);
    assert!(!arm.controller.is_enabled(TermKind::Joint));
    assert_eq!(
        app.fragment(),
        "robot=panda&scenario=panda_playground&panda.position.k=800&panda.joint.on=0"
    );
    // Panda is at hand now: a Baxter fragment goes back at once, and Panda's applies at once
    let problems = h.state_mut().apply_fragment("#scenario=fig4&right.position.k=654");
    assert!(problems.is_empty(), "{problems:?}");
    assert_eq!(h.state().robot(), Some(RobotId::Baxter));
    assert_eq!(h.state().main_sim().scenario.name, "fig4");
    assert_eq!(h.state().fragment(), "scenario=fig4&right.position.k=654");
    let problems = h.state_mut().apply_fragment("#robot=panda");
    assert!(problems.is_empty(), "{problems:?}");
    assert_eq!(h.state().main_sim().scenario.name, "panda_playground");
    assert_eq!(h.state().fragment(), "robot=panda&scenario=panda_playground");
}

#[test]
fn fragments_name_robots_and_mismatches_are_problems() {
    use impedance_lab::app::share::{Setting, parse_fragment};
    let (s, p) = parse_fragment("robot=aloha&scenario=x&robot=ur5e");
    assert_eq!(s[0], Setting::Robot(RobotId::Aloha));
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("ur5e"), "{p:?}");
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(1);
    let problems = h.state_mut().apply_fragment("robot=panda&scenario=fig3");
    assert!(
        problems.iter().any(|p| p.contains("fig3") && p.contains("baxter")),
        "{problems:?}"
    );
    // the robot still loads, with its default scenario
    assert_eq!(h.state().main_sim().scenario.name, "panda_playground");
}

#[test]
fn the_camera_frames_each_robot() {
    for (robot, mut h) in [(RobotId::Panda, panda()), (RobotId::Aloha, aloha())] {
        h.run_steps(2);
        let app = h.state();
        let rect = app.last_view_rect.expect("drawn");
        let proj = Projection::new(&app.camera, rect).expect("invertible");
        // every arm's end effector is inside the view, and the camera is closer than Baxter's 3.4 m
        for arm in &app.main_sim().arms {
            let p = arm.controller.diagnostics.p;
            let s = proj.to_screen(&p).expect("in front of the camera");
            assert!(rect.contains(s), "{robot}: {} at {s:?} outside {rect:?}", arm.name());
        }
        assert!(
            app.camera.distance_m < 3.4,
            "{robot}: framed at {} m",
            app.camera.distance_m
        );
    }
}

// Tolerance: as tests/app_kittest.rs's snapshots (CPU adapters differ in MSAA edge coverage): a per-pixel threshold
// of 2 and up to 0.5 % of the 1280×800 pixels.
fn snapshot(h: &mut Harness<'static, ImpedanceLabApp>, name: &str) {
    h.state_mut().clock.paused = true;
    h.state_mut().runs[0].advance(500);
    // (the status line would name the scenario file's path, which depends on the checkout)
    h.state_mut().message = None;
    h.run_steps(3);
    let options = SnapshotOptions::new().threshold(2.0).max_failed_pixels(5120);
    h.snapshot_options(name, &options);
}

#[test]
fn the_panda_view_matches_its_snapshot() {
    let mut h = panda();
    snapshot(&mut h, "app_panda_view");
}

#[test]
fn the_aloha_view_matches_its_snapshot() {
    let mut h = aloha();
    snapshot(&mut h, "app_aloha_view");
}

/// The app on `robot`'s playground, picked as the user does.
fn playground_of(robot: RobotId) -> Harness<'static, ImpedanceLabApp> {
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(1);
    h.state_mut().pick_robot(robot);
    h.run_steps(2);
    assert_eq!(
        Some(h.state().main_sim().scenario.name.clone()),
        default_scenario(robot),
        "{robot}: {:?}",
        h.state().message
    );
    h
}

#[test]
fn the_iiwa14_view_matches_its_snapshot() {
    let mut h = playground_of(RobotId::Iiwa14);
    snapshot(&mut h, "app_iiwa14_view");
}

#[test]
fn the_xarm7_view_matches_its_snapshot() {
    let mut h = playground_of(RobotId::Xarm7);
    snapshot(&mut h, "app_xarm7_view");
}

#[test]
fn the_gen3_view_matches_its_snapshot() {
    let mut h = playground_of(RobotId::Gen3);
    snapshot(&mut h, "app_gen3_view");
}

#[test]
fn every_robot_opens_its_playground_or_says_it_has_none() {
    // (the presets of the other robots come with their own work: whichever exist must open and run)
    let mut h = harness_with(Box::new(SharedRobots));
    h.run_steps(1);
    for robot in RobotId::ALL {
        h.state_mut().pick_robot(robot);
        h.run_steps(3);
        let app = h.state();
        match default_scenario(robot) {
            Some(name) => {
                assert_eq!(app.robot(), Some(robot), "{robot}: {:?}", app.message);
                assert_eq!(app.main_sim().scenario.name, name);
                let t0 = app.main_sim().time();
                h.run_steps(4);
                let sim = h.state().main_sim();
                assert!(sim.time() > t0 && sim.divergence.is_none(), "{robot} runs");
            }
            None => {
                let message = app.message.clone().unwrap_or_default();
                assert!(message.contains("no preset scenario yet"), "{robot}: {message}");
                assert!(app.loaded_robot(robot).is_some(), "{robot} is loaded all the same");
            }
        }
    }
}

#[test]
fn the_desktop_provider_loads_on_a_background_thread() {
    let provider = impedance_lab::app::robots::NativeRobots {
        options: RobotOptions {
            dir: Some(app::MENAGERIE.into()),
            offline: true,
            ..RobotOptions::default()
        },
    };
    let mut h = harness_with(Box::new(provider));
    h.run_steps(1);
    h.state_mut().pick_robot(RobotId::Panda);
    // up to 120 s of wall time for the model and its meshes (a debug build on a loaded machine)
    for _ in 0..1200 {
        if h.state().pending_robot.is_none() {
            break;
        }
        h.run_steps(1);
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let app = h.state();
    assert!(app.pending_robot.is_none(), "delivered");
    assert_eq!(app.main_sim().scenario.name, "panda_playground", "{:?}", app.message);
    assert!(
        app.loaded_robot(RobotId::Panda).is_some_and(|l| l.meshes.is_some()),
        "with its meshes"
    );
}
