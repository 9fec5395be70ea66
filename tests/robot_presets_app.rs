//! Every robot preset (`scenario::ROBOT_PRESETS`, on the shared Menagerie copies) loads into the real app (egui_kittest
//! on a CPU adapter) and runs there: simulated time advances at ×1 and its first 0.2 s stay finite.

use egui_kittest::Harness;
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::scenario::{ROBOT_PRESETS, Scenario};
use impedance_lab::simulation::Simulation;
use std::path::Path;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

fn robot_preset_sim(name: &str) -> Simulation {
    let scenario = Scenario::preset(name).expect("preset");
    let robot = impedance_lab::robots::RobotId::from_name(&scenario.model).expect("a built-in robot");
    let scene = Path::new(MENAGERIE)
        .join(robot.menagerie_folder().expect("a Menagerie robot"))
        .join(robot.scene_file());
    let model = load_file(&scene, &LoadOptions::default()).expect("loads").model;
    Simulation::with_model(scenario, name, model).expect("builds")
}

#[test]
fn every_robot_preset_loads_and_runs_in_the_app() {
    for (file, _) in ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        // a fresh render state per harness (kittest refuses a used one)
        let rs = egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            egui_wgpu::RendererOptions::PREDICTABLE,
        );
        let sim = robot_preset_sim(name);
        let h_s = sim.engine.model.opt.timestep_s;
        let app = ImpedanceLabApp::new(Some(&rs), sim, None);
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .with_step_dt(1.0 / 60.0)
            .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
            .build_ui_state(|ui, app: &mut ImpedanceLabApp| app.show(ui), app);
        impedance_lab::app::setup_context(&h.ctx);
        let t0_s = h.state().main_sim().time();
        h.run_steps(12);
        let t_s = h.state().main_sim().time() - t0_s;
        // 12 frames of 1/60 s at ×1: 0.2 s, to within a step either way
        assert!((t_s - 0.2).abs() <= 1.5 * h_s, "{name}: {t_s} s simulated in 12 frames");
        let sim = h.state().main_sim();
        assert!(sim.divergence.is_none(), "{name} diverged");
        assert!(sim.engine.data.qpos.iter().all(|q| q.is_finite()), "{name}");
    }
}
