//! The real app driven through egui_kittest on a CPU adapter (llvmpipe or lavapipe): a term switched off stops
//! contributing torque, a gain slider sets the simulation's gain, dragging the gizmo moves p0 by what the pointer
//! shows, Space stops simulated time, and the main view matches its committed snapshot.

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::app::gizmo::{Projection, TranslateGizmo};
use impedance_lab::control::TermKind;
use impedance_lab::simulation::Simulation;
use nalgebra::{Matrix3, Vector3};

fn render_state() -> egui_wgpu::RenderState {
    egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    )
}

fn harness(preset: &str) -> Harness<'static, ImpedanceLabApp> {
    let rs = render_state();
    let sim = Simulation::preset(preset).expect("preset");
    let app = ImpedanceLabApp::new(Some(&rs), sim, None);
    // the shipped fonts from the first frame (the shells install them at creation); kittest panics on a glyph
    // they lack, so every test here also checks that they cover the text it shows
    let h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut ImpedanceLabApp| app.show(ui), app);
    impedance_lab::app::setup_context(&h.ctx);
    h
}

fn arm_index(app: &ImpedanceLabApp, name: &str) -> usize {
    app.main_sim().arms.iter().position(|a| a.name() == name).expect("arm")
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn switching_a_term_off_sends_its_torque_trace_to_zero() {
    let mut h = harness("fig3");
    h.run_steps(10);
    let right = arm_index(h.state(), "right");
    let before = max_abs(h.state().main_sim().arms[right].controller.term(TermKind::Position));
    assert!(before > 0.1, "the position term works before: {before} N·m");
    h.get_by_label("right position").click();
    h.run_steps(10);
    let app = h.state();
    assert!(!app.main_sim().arms[right].controller.is_enabled(TermKind::Position));
    assert_eq!(
        max_abs(app.main_sim().arms[right].controller.term(TermKind::Position)),
        0.0
    );
    let history = &app.runs[0].history;
    let last = history.row(history.len() - 1);
    for j in ["s0", "s1", "e0", "e1", "w0", "w1", "w2"] {
        let c = history
            .column_index(&format!("tau_term.right.position.right_{j}"))
            .expect("column");
        assert_eq!(last[c], 0.0, "the plotted trace of right_{j} is zero");
    }
}

#[test]
fn moving_a_gain_slider_changes_the_gain_in_the_simulation() {
    let mut h = harness("fig3");
    h.run_steps(2);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "right position K")
        .set_value_accesskit(800.0);
    h.run_steps(2);
    let app = h.state();
    let k = app.main_sim().arms[arm_index(app, "right")]
        .controller
        .gains
        .position
        .stiffness;
    // the slider sets K = 800 I exactly (no rounding is configured); 1e-9 relative for the float path
    assert!((k - Matrix3::identity() * 800.0).amax() < 800.0 * 1e-9, "{k}");
    let left = app.main_sim().arms[arm_index(app, "left")]
        .controller
        .gains
        .position
        .stiffness;
    assert_eq!(left, Matrix3::identity() * 500.0, "the other arm keeps its gain");
}

#[test]
fn dragging_the_gizmo_moves_p0_by_the_pointer_motion() {
    let mut h = harness("fig3");
    h.run_steps(3);
    h.state_mut().clock.paused = true;
    let right = arm_index(h.state(), "right");
    h.state_mut().selected_arm = right;
    h.run_steps(2);
    let app = h.state();
    let rect = app.last_view_rect.expect("the view was drawn");
    let proj = Projection::new(&app.camera, rect).expect("invertible");
    let p_start = app.main_sim().arms[right].p0.p;
    let len = TranslateGizmo::handle_length_m(&app.camera);
    let grab_world = p_start + 0.6 * len * Vector3::x();
    let grab = proj.to_screen(&grab_world).expect("visible");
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
    let arm = &h.state().main_sim().arms[right];
    let moved = arm.p0.p - p_start;
    // pointer positions are f32 points: ~1 mm of slack at 3.4 m from the eye and 800×600 points of view
    assert!(
        (moved - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-3,
        "p0 moved by {moved:?}, expected 0.1 m along x"
    );
    assert!(
        arm.point_override.is_some(),
        "released without resume: the target holds"
    );
}

#[test]
fn space_pauses_and_resumes() {
    let mut h = harness("fig3");
    h.run_steps(5);
    let t_running = h.state().main_sim().time();
    assert!(t_running > 0.05, "runs in real time: {t_running} s after 5 frames");
    h.key_press(egui::Key::Space);
    h.run_steps(1);
    let t_paused = h.state().main_sim().time();
    h.run_steps(10);
    assert_eq!(h.state().main_sim().time(), t_paused, "paused: time stands still");
    h.key_press(egui::Key::Space);
    h.run_steps(6);
    let t_resumed = h.state().main_sim().time();
    // 6 frames of 1/60 s at 1 kHz: 100 steps (± 1 for the frame the key lands in), 1 ms each
    assert!(
        ((t_resumed - t_paused) - 0.1).abs() < 0.0175,
        "resumed: {} s",
        t_resumed - t_paused
    );
}

#[test]
fn the_main_view_matches_its_snapshot() {
    let mut h = harness("fig3");
    h.state_mut().clock.paused = true;
    h.state_mut().runs[0].advance(500);
    h.run_steps(3);
    // Tolerance: the 3-D view is rasterized by whichever CPU adapter wgpu finds (llvmpipe GL or lavapipe
    // Vulkan), which differ in MSAA edge coverage by a few levels on silhouette pixels; the UI text is the same.
    // A per-pixel threshold of 2 (kittest's default is 0.6) and up to 0.5 % of the 1280×800 pixels may differ;
    // a missing robot, a moved arm or a broken panel changes far more than that.
    let options = SnapshotOptions::new().threshold(2.0).max_failed_pixels(5120);
    h.snapshot_options("app_main_view", &options);
}

#[test]
fn the_ghost_view_matches_its_snapshot() {
    // a ghost made at 0.1 s keeps K = 500 N/m; the main run's right arm softened to 60 N/m lags its circle
    let mut h = harness("fig3");
    h.state_mut().clock.paused = true;
    h.state_mut().runs[0].advance(100);
    h.state_mut().start_ghost();
    let right = arm_index(h.state(), "right");
    h.state_mut().runs[0].sim.arms[right]
        .controller
        .gains
        .position
        .stiffness = Matrix3::identity() * 60.0;
    h.state_mut().selected_arm = right;
    h.state_mut().plot_state.tab = impedance_lab::app::plots::PlotTab::Position;
    for run in &mut h.state_mut().runs {
        run.advance(700);
    }
    h.run_steps(3);
    // the tolerance of the main view's snapshot (above)
    let options = SnapshotOptions::new().threshold(2.0).max_failed_pixels(5120);
    h.snapshot_options("app_ghost_view", &options);
}

#[test]
fn every_preset_loads_and_runs_in_the_app() {
    for (file, _) in impedance_lab::scenario::PRESETS {
        let name = file.trim_end_matches(".toml");
        let mut h = harness(name);
        // (the harness's first frame, at construction, may count as a long one: measure from after it)
        let t0_s = h.state().main_sim().time();
        h.run_steps(4);
        let t_s = h.state().main_sim().time() - t0_s;
        // 4 frames of 1/60 s at ×1: 66 or 67 steps of 1 ms
        assert!((0.065..=0.068).contains(&t_s), "{name}: {t_s} s simulated in 4 frames");
        assert!(h.state().main_sim().divergence.is_none(), "{name} diverged");
    }
}

#[test]
fn every_plot_tab_draws_its_curves_with_the_shipped_fonts() {
    // fig8: joint, position, orientation and operational-space terms, so every tab has curves
    let mut h = harness("fig8");
    h.run_steps(20);
    for tab in impedance_lab::app::plots::PlotTab::ALL {
        h.get_by_label(tab.title()).click();
        h.run_steps(2);
        assert_eq!(h.state().plot_state.tab, tab, "{} selected", tab.title());
    }
}

#[test]
fn a_diverging_run_pauses_with_a_banner_and_reset_restores_the_scenario() {
    let mut h = harness("fig3");
    h.run_steps(2);
    let right = arm_index(h.state(), "right");
    // far beyond what the sliders allow: the explicit 1 kHz step cannot hold a 1e12 N/m spring
    h.state_mut().runs[0].sim.arms[right]
        .controller
        .gains
        .position
        .stiffness = Matrix3::identity() * 1e12;
    h.run_steps(20);
    let app = h.state();
    let d = app.main_sim().divergence.clone().expect("the run diverges");
    assert!(app.clock.paused, "a diverged run pauses");
    let banner = format!("Diverged at t = {:.3} s", d.time_s);
    h.get(egui_kittest::kittest::by().label_contains(&banner));
    h.key_press(egui::Key::Backspace);
    h.run_steps(1);
    let app = h.state();
    assert!(app.main_sim().divergence.is_none());
    assert!(
        app.main_sim().time() < 0.02,
        "back at the start: t = {} s",
        app.main_sim().time()
    );
    let k = app.main_sim().arms[right].controller.gains.position.stiffness;
    assert_eq!(k, Matrix3::identity() * 500.0, "the scenario's gain is back");
}

#[test]
fn ctrl_dragging_a_link_pulls_it_until_released() {
    let mut h = harness("fig3");
    h.state_mut().clock.paused = true;
    h.run_steps(2);
    let app = h.state();
    let model = &app.main_sim().engine.model;
    let body = model
        .bodies
        .iter()
        .position(|b| b.name == "right_lower_forearm")
        .expect("body");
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
    assert_eq!(pert.body, body);
    // 60 points up on screen at ~3 m: the target is well above the anchor (≈ 0.2 m), and the pull acts
    let lift_m = pert.target_world_m.z - pert.anchor_world(&sim.engine.data).z;
    assert!(lift_m > 0.1, "target {lift_m} m above the anchor");
    assert!(sim.engine.data.qfrc_applied.iter().any(|q| q.abs() > 1.0));
    h.drop_at(at + egui::vec2(0.0, -60.0));
    h.run_steps(1);
    assert!(h.state().main_sim().perturbation.is_none(), "released: no pull");
}

#[test]
fn csv_and_screenshot_exports_write_the_window_and_the_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness("fig3");
    h.state_mut().exporter.dir = dir.path().to_path_buf();
    h.run_steps(6);
    h.state_mut().clock.paused = true;
    h.run_steps(1);
    // (the button is at the foot of the side panel: scrolled into view first)
    h.get_by_label("Export CSV").scroll_to_me();
    h.run_steps(3);
    h.get_by_label("Export CSV").click();
    h.run_steps(1);
    let t_s = h.state().main_sim().time();
    let csv_path = dir.path().join(format!("impedance-lab-fig3-t{t_s:.3}.csv"));
    let listing: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let text = std::fs::read_to_string(&csv_path)
        .unwrap_or_else(|e| panic!("the CSV is written: {e}: {listing:?}, {:?}", h.state().message));
    let history = &h.state().runs[0].history;
    let header = impedance_lab::simulation::Recorder::new(h.state().main_sim())
        .columns
        .join(",");
    assert_eq!(text.lines().next(), Some(header.as_str()), "trajectory.csv's header");
    assert_eq!(text.lines().count(), history.len() + 1, "one line per recorded row");
    assert!(history.len() >= 9, "~0.1 s at 100 Hz: {} rows", history.len());

    h.get_by_label("Screenshot PNG").click();
    h.run_steps(3);
    let png = dir.path().join(format!("impedance-lab-fig3-t{t_s:.3}.png"));
    let (w, hgt, rgba) = impedance_lab::render::read_png(&png).expect("the screenshot is written");
    assert_eq!((w, hgt), (1280, 800), "the whole window at 1 pixel per point");
    assert_eq!(rgba.len(), (w * hgt * 4) as usize);
}

/// A file dropped on the window, as egui-winit hands it over (a path the app reads).
#[derive(Debug)]
struct DroppedPath(std::path::PathBuf);

impl egui::DroppedFile for DroppedPath {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn drop_file(h: &mut Harness<'static, ImpedanceLabApp>, path: &std::path::Path) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(DroppedPath(path.to_path_buf())));
    h.run_steps(1);
}

#[test]
fn a_dropped_scenario_file_replaces_the_run_and_a_bad_one_is_reported_without_stopping_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let preset = std::fs::read_to_string("assets/scenarios/fig3.toml").expect("fig3 preset");
    let mine = preset.replacen("name = \"fig3\"", "name = \"my_circle\"", 1).replacen(
        "stiffness = 500.0",
        "stiffness = 640.0",
        1,
    );
    let good = dir.path().join("my_circle.toml");
    std::fs::write(&good, &mine).expect("write");
    let mut h = harness("fig4");
    h.run_steps(3);
    drop_file(&mut h, &good);
    let app = h.state();
    assert_eq!(app.main_sim().scenario.name, "my_circle");
    let right = arm_index(app, "right");
    let k = app.main_sim().arms[right].controller.gains.position.stiffness;
    assert_eq!(k, Matrix3::identity() * 640.0, "the file's right-arm stiffness");
    assert!(
        app.message.as_deref().is_some_and(|m| m.contains("my_circle.toml")),
        "{:?}",
        app.message
    );

    // a TOML error (line 8 has no value) names the file and the line; the run goes on
    let bad = dir.path().join("broken.toml");
    let lines: Vec<&str> = mine.lines().collect();
    let broken = lines
        .iter()
        .enumerate()
        .map(|(i, l)| if i == 7 { "duration =" } else { l })
        .collect::<Vec<_>>();
    std::fs::write(&bad, broken.join("\n")).expect("write");
    let t_before = h.state().main_sim().time();
    drop_file(&mut h, &bad);
    h.run_steps(2);
    let app = h.state();
    let message = app.message.clone().unwrap_or_default();
    assert!(
        message.contains("broken.toml") && message.contains("line 8"),
        "{message}"
    );
    assert_eq!(app.main_sim().scenario.name, "my_circle", "the loaded run stays");
    assert!(app.main_sim().time() > t_before, "and keeps running");

    // a scenario that names an unknown site is refused with the field
    let unknown = dir.path().join("unknown_site.toml");
    std::fs::write(
        &unknown,
        mine.replacen("site = \"right_ee\"", "site = \"right_nose\"", 1),
    )
    .expect("write");
    drop_file(&mut h, &unknown);
    let message = h.state().message.clone().unwrap_or_default();
    assert!(
        message.contains("unknown_site.toml") && message.contains("right_nose"),
        "{message}"
    );
}

#[test]
fn the_open_file_field_loads_a_scenario_from_its_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("opened.toml");
    let preset = std::fs::read_to_string("assets/scenarios/fig3.toml").expect("fig3 preset");
    std::fs::write(&path, preset.replacen("name = \"fig3\"", "name = \"opened\"", 1)).expect("write");
    let mut h = harness("fig4");
    h.get_by_label("Open file").click();
    h.run_steps(1);
    assert!(
        h.state().message.as_deref().is_some_and(|m| !m.is_empty()),
        "an empty path is reported"
    );
    h.get_by_role(egui::accesskit::Role::TextInput).click();
    h.run_steps(1);
    h.get_by_role(egui::accesskit::Role::TextInput)
        .type_text(&path.display().to_string());
    h.run_steps(1);
    h.get_by_label("Open file").click();
    h.run_steps(1);
    assert_eq!(h.state().main_sim().scenario.name, "opened", "{:?}", h.state().message);
}

#[test]
fn a_ghost_keeps_its_settings_beside_the_changed_run_and_restarts_with_reset() {
    let mut h = harness("fig3");
    h.run_steps(10);
    let right = arm_index(h.state(), "right");
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "right position K")
        .set_value_accesskit(2000.0);
    h.run_steps(1);
    h.get_by_label("Ghost from here").click();
    h.run_steps(1);
    assert!(h.state().ghost_sim().is_some(), "a ghost runs");
    // the main run goes back to the file's gains; the ghost keeps K = 2000
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "right position K")
        .set_value_accesskit(200.0);
    h.run_steps(30);
    let k = |sim: &Simulation| sim.arms[right].controller.gains.position.stiffness[(0, 0)];
    let app = h.state();
    let ghost = app.ghost_sim().expect("ghost");
    assert!((k(app.main_sim()) - 200.0).abs() < 1e-6, "main K {}", k(app.main_sim()));
    assert!((k(ghost) - 2000.0).abs() < 1e-6, "ghost K {}", k(ghost));
    assert_eq!(ghost.time(), app.main_sim().time(), "the two step together");
    let gap_m =
        (app.main_sim().arms[right].controller.diagnostics.p - ghost.arms[right].controller.diagnostics.p).norm();
    assert!(gap_m > 1e-3, "a 10× stiffer hand tracks differently: {gap_m} m apart");
    assert_eq!(
        app.runs[1].history.len(),
        app.runs[0].history.len(),
        "the ghost's window spans the main one's"
    );

    // Reset: both from the scenario's start, the ghost still with its K
    h.key_press(egui::Key::Backspace);
    h.run_steps(1);
    let app = h.state();
    let ghost = app.ghost_sim().expect("the ghost survives a reset");
    assert!(app.main_sim().time() < 0.05 && ghost.time() == app.main_sim().time());
    assert!((k(ghost) - 2000.0).abs() < 1e-6 && (k(app.main_sim()) - 500.0).abs() < 1e-6);

    h.get_by_label("Remove ghost").click();
    h.run_steps(1);
    assert!(h.state().ghost_sim().is_none());
}
