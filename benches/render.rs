//! Frame time of the off-screen renderer: a 1280×720 frame of the fig7 impedance posture with overlays, including
//! the readback to CPU memory (what `render --frames` pays), and the same frame drawn without readback (what a
//! window pays: draw, submit, wait for the GPU). With the primitive fallback, and where `../shared/assets/baxter/meshes`
//! (or `IMPEDANCE_LAB_MESHES`) exists with the report's meshes as drawn (simplified, `meshes::load_draw_meshes`)
//! and at full resolution.
//!
//! `cargo bench --bench render` (on lavapipe or llvmpipe where there is no GPU)

use criterion::{Criterion, criterion_group, criterion_main};
use impedance_lab::dynamics::forward_kinematics;
use impedance_lab::meshes::{load_draw_meshes, load_model_meshes, resolve_mesh_dir};
use impedance_lab::render::{Offscreen, OrbitCamera, OverlayState};
use impedance_lab::simulation::Simulation;
use std::path::Path;

fn frames(c: &mut Criterion) {
    let gpu = match Offscreen::new() {
        Ok(gpu) => gpu,
        Err(e) => {
            eprintln!("no adapter, nothing to measure: {e}");
            return;
        }
    };
    eprintln!("adapter: {} ({} samples)", gpu.adapter_name(), gpu.sample_count);
    let mut sim = Simulation::preset("fig7_impedance").expect("preset");
    let mut view = OverlayState::new(&sim);
    while sim.time() < 2.0 {
        sim.step();
        view.observe(&sim);
    }
    forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/baxter/meshes");
    let dir = resolve_mesh_dir(shared.is_dir().then_some(shared.as_path()));
    let full = dir.as_ref().and_then(|d| load_model_meshes(&sim.engine.model, d).ok());
    let drawn = dir.and_then(|d| load_draw_meshes(&sim.engine.model, &d).ok());
    let camera = OrbitCamera::default();
    let size = (1280, 720);
    let mut g = c.benchmark_group("frame_1280x720");
    g.sample_size(20);
    let mut sets = vec![("primitives", None)];
    if let (Some(full), Some(drawn)) = (full.as_deref(), drawn.as_deref()) {
        sets.push(("meshes_simplified", Some(drawn)));
        sets.push(("meshes_full", Some(full)));
    }
    for (name, set) in sets {
        let mut scene = gpu.scene(&sim.engine.model, set).expect("scene");
        let overlays = view.build(&sim, &camera, size.1 as f32).clone();
        scene.set_overlays(&gpu.device, &gpu.queue, &overlays);
        let mut rgba = Vec::new();
        let (model, data) = (&sim.engine.model, &sim.engine.data);
        g.bench_function(format!("{name}_with_readback"), |b| {
            b.iter(|| {
                gpu.render_into(&mut scene, model, data, &camera, size, Some(&mut rgba))
                    .expect("render")
            })
        });
        g.bench_function(format!("{name}_no_readback"), |b| {
            b.iter(|| {
                gpu.render_into(&mut scene, model, data, &camera, size, None)
                    .expect("render")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
