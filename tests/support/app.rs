//! The real app in an egui_kittest harness on a CPU wgpu adapter, and the built-in robots from the shared
//! Menagerie copies, for the `tests/app_*.rs` binaries that drive the app (`#[path = "support/app.rs"] mod app;`).
#![allow(dead_code)]

use egui_kittest::{Harness, SnapshotOptions};
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::app::robots::{LoadedRobot, RobotDelivery, RobotProvider, load_robot};
use impedance_lab::robots::{RobotId, RobotOptions};
use impedance_lab::simulation::Simulation;
use std::collections::BTreeMap;
use std::sync::{Mutex, OnceLock};

pub const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

/// Each robot loaded once per test binary (models and meshes), from the shared Menagerie copies.
pub fn loaded(robot: RobotId) -> Result<LoadedRobot, String> {
    static CACHE: OnceLock<Mutex<BTreeMap<RobotId, LoadedRobot>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(l) = cache.lock().unwrap().get(&robot) {
        return Ok(l.clone());
    }
    let options = RobotOptions {
        dir: Some(MENAGERIE.into()),
        offline: true,
        ..RobotOptions::default()
    };
    let l = load_robot(robot, &options)?;
    cache.lock().unwrap().insert(robot, l.clone());
    Ok(l)
}

/// Delivers at once, on the calling thread, from [`loaded`].
pub struct SharedRobots;

impl RobotProvider for SharedRobots {
    fn request(&self, robot: RobotId, deliver: RobotDelivery) {
        deliver.deliver(loaded(robot));
    }
}

pub fn render_state() -> egui_wgpu::RenderState {
    egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    )
}

/// The real app on `sim` with `provider`, in a 1280×800 window at 60 frames per second.
pub fn harness(sim: Simulation, provider: Box<dyn RobotProvider>) -> Harness<'static, ImpedanceLabApp> {
    let rs = render_state();
    let app = ImpedanceLabApp::new_with_robots(Some(&rs), sim, None, provider, Vec::new());
    let h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut ImpedanceLabApp| app.show(ui), app);
    impedance_lab::app::setup_context(&h.ctx);
    h
}

/// The app's snapshot `name` (the status line cleared, three frames drawn). Tolerance, as every app snapshot (CPU
/// adapters differ in MSAA edge coverage): a per-pixel threshold of 2 and up to 5120 differing pixels (0.5 % of
/// the 1280×800 window).
pub fn snapshot(h: &mut Harness<'static, ImpedanceLabApp>, name: &str) {
    h.state_mut().message = None;
    h.run_steps(3);
    let options = SnapshotOptions::new().threshold(2.0).max_failed_pixels(5120);
    h.snapshot_options(name, &options);
}
