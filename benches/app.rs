//! One frame of the interactive app as the desktop window runs it, without the presentation: the clock's physics
//! steps for 1/60 s of real time (17 steps of 1 ms), the whole UI (side panel, the plots of the recorded window,
//! the gizmo), the 3-D view drawn into its texture, then waiting for the GPU to finish. At 1280×800 points on
//! fig3, with the collision primitives and, where `../shared/assets/baxter/meshes` (or `IMPEDANCE_LAB_MESHES`)
//! has the report's meshes, with them as the app draws them (simplified). A second figure isolates the
//! simulation's share: the 17 steps alone; a third, the frame with no GPU (physics, UI, plots, tessellation — what
//! the CPU pays per frame, besides encoding the scene's draw calls, when a GPU draws).
//!
//! `cargo bench --bench app` (on lavapipe or llvmpipe where there is no GPU: those rasterise on the CPU, so the
//! frame time is the renderer's CPU cost, far above a GPU's)

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use impedance_lab::app::{ImpedanceLabApp, MeshLoader, setup_context};
use impedance_lab::meshes::resolve_mesh_dir;
use impedance_lab::simulation::Simulation;
use std::path::Path;

const FRAME_DT_S: f32 = 1.0 / 60.0;

/// The app on fig3 at 1280×800 points, stepped at 60 fps, drawing its 3-D view with `render_state` (none: no
/// scene), after a second of frames (history in the plots, trails filled).
fn fig3_harness(
    render_state: Option<&egui_wgpu::RenderState>,
    meshes: Option<MeshLoader>,
) -> Harness<'static, ImpedanceLabApp> {
    let app = ImpedanceLabApp::new(render_state, Simulation::preset("fig3").expect("fig3"), meshes);
    let mut builder = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(FRAME_DT_S);
    if let Some(rs) = render_state {
        builder = builder.renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs.clone()));
    }
    let mut h = builder.build_ui_state(|ui, app: &mut ImpedanceLabApp| app.show(ui), app);
    setup_context(&h.ctx);
    h.run_steps(60);
    h
}

fn assert_advanced(h: &Harness<'static, ImpedanceLabApp>) {
    let t_s = h.state().main_sim().time();
    assert!(t_s > 1.0, "the simulation advanced ({t_s} s)");
}

fn app_frame(c: &mut Criterion) {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/baxter/meshes");
    let dir = resolve_mesh_dir(shared.is_dir().then_some(shared.as_path()));
    let mut sets: Vec<(&str, Option<std::path::PathBuf>)> = vec![("primitives", None)];
    if let Some(d) = dir {
        sets.push(("meshes_simplified", Some(d)));
    }
    let mut g = c.benchmark_group("app_frame_1280x800");
    g.sample_size(20);
    for (name, mesh_dir) in sets {
        let rs = egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            egui_wgpu::RendererOptions::PREDICTABLE,
        );
        eprintln!("adapter: {}", rs.adapter.get_info().name);
        let loader: Option<MeshLoader> = mesh_dir.map(|d| {
            Box::new(impedance_lab::meshes::NativeBaxterMeshes {
                cli_dir: Some(d),
                offline: true,
                progress: None,
            }) as MeshLoader
        });
        let mut h = fig3_harness(Some(&rs), loader);
        g.bench_function(name, |b| {
            b.iter(|| {
                h.step();
                rs.device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .expect("the GPU finishes the frame");
            })
        });
        assert_advanced(&h);
    }
    // The same frame with no GPU at all: the physics, the UI logic and the plots' layout — the CPU's share of a
    // frame on a machine whose GPU draws the scene.
    let mut h = fig3_harness(None, None);
    g.bench_function("cpu_only_no_scene", |b| {
        b.iter(|| {
            h.step();
            // what eframe does next on the CPU: the frame's shapes into triangles (kittest lends the output only
            // by reference, so the shapes are cloned: their galleys are shared, the clone is small beside this)
            let out = h.output();
            let triangles = h.ctx.tessellate(out.shapes.clone(), out.pixels_per_point);
            assert!(!triangles.is_empty(), "the UI painted something");
            triangles
        })
    });
    assert_advanced(&h);
    g.finish();

    let mut sim = Simulation::preset("fig3").expect("fig3");
    c.bench_function("app_frame_physics_only_17_steps", |b| {
        b.iter(|| {
            for _ in 0..17 {
                sim.step();
            }
        })
    });
}

criterion_group!(benches, app_frame);
criterion_main!(benches);
