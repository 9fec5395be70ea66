//! With the report's meshes (`../shared/assets/baxter/meshes`) the renderer draws the real robot: every mesh of the
//! model loads, the frame is not the primitive fallback, and it differs visibly from the primitive drawing; a mesh
//! directory without the files is an error naming the missing file.

mod support;

use impedance_lab::meshes::{MeshError, TriangleMesh, load_draw_meshes, load_model_meshes};
use impedance_lab::render::{CameraPreset, OrbitCamera};
use impedance_lab::simulation::Simulation;
use std::path::Path;

const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

#[test]
fn the_real_meshes_replace_the_primitives() {
    let mut sim = Simulation::preset("fig3").expect("fig3");
    impedance_lab::dynamics::forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    let model = &sim.engine.model;
    let meshes = load_model_meshes(model, Path::new(MESHES)).expect("all Baxter meshes load");
    assert_eq!(meshes.len(), model.meshes.len());
    assert!(meshes.iter().all(|m| !m.indices.is_empty()));
    let Some(gpu) = support::gpu::offscreen() else { return };
    let camera = OrbitCamera::preset(CameraPreset::Default);
    let size = (320, 180);
    let mut with = gpu.scene(model, Some(&meshes)).expect("scene with meshes");
    let mut without = gpu.scene(model, None).expect("scene without meshes");
    let a = gpu
        .render(&mut with, model, &sim.engine.data, &camera, size)
        .expect("render meshes");
    let b = gpu
        .render(&mut without, model, &sim.engine.data, &camera, size)
        .expect("render primitives");
    assert!(!a.primitive_fallback && b.primitive_fallback);
    // the pedestal's legs, the torso and the arm shells are shaped differently from the primitives: a few
    // percent of the pixels change (a 0.5 rad wrist turn changes ~0.3 %, so this is well above noise)
    let differing = a
        .rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    let fraction = differing as f64 / f64::from(size.0 * size.1);
    assert!(fraction > 0.02, "meshes change only {fraction:.4} of the pixels");
}

#[test]
fn a_missing_mesh_file_is_named() {
    let sim = Simulation::preset("fig3").expect("fig3");
    let dir = std::env::temp_dir().join(format!("impedance-lab-no-meshes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let e = load_model_meshes(&sim.engine.model, &dir).expect_err("no files there");
    assert!(matches!(e, MeshError::Read(_)), "{e}");
    assert!(e.to_string().contains("torso/base_link.STL"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simplified_meshes_draw_the_same_robot_with_a_fraction_of_the_triangles() {
    let mut sim = Simulation::preset("fig3").expect("fig3");
    impedance_lab::dynamics::forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    let model = &sim.engine.model;
    let full = load_model_meshes(model, Path::new(MESHES)).expect("all Baxter meshes load");
    let drawn = load_draw_meshes(model, Path::new(MESHES)).expect("simplified");
    // Triangles as drawn (geoms that use each mesh), before and after.
    let count = |ms: &[TriangleMesh]| -> usize {
        model
            .geoms
            .iter()
            .filter_map(|g| g.mesh)
            .map(|m| ms[m].indices.len() / 3)
            .sum()
    };
    let (n_full, n_drawn) = (count(&full), count(&drawn));
    eprintln!("triangles drawn: {n_full} full, {n_drawn} simplified");
    for (i, (f, d)) in full.iter().zip(&drawn).enumerate() {
        eprintln!(
            "  {:<24} {:>6} → {:>6}",
            model.meshes[i].file.display().to_string(),
            f.indices.len() / 3,
            d.indices.len() / 3
        );
    }
    assert!(n_drawn * 3 < n_full, "at least 3× fewer: {n_full} → {n_drawn}");
    let Some(gpu) = support::gpu::offscreen() else { return };
    // Close up on the right hand (1 m away; the fingers are where most triangles went).
    let camera = OrbitCamera {
        target: sim.engine.data.site_xpos[model.site_id("right_ee").unwrap()].cast::<f32>(),
        distance_m: 1.0,
        ..Default::default()
    };
    let size = (480, 270);
    let mut a = gpu.scene(model, Some(&full)).unwrap();
    let mut b = gpu.scene(model, Some(&drawn)).unwrap();
    let fa = gpu.render(&mut a, model, &sim.engine.data, &camera, size).unwrap();
    let fb = gpu.render(&mut b, model, &sim.engine.data, &camera, size).unwrap();
    let differing = fa
        .rgba
        .chunks(4)
        .zip(fb.rgba.chunks(4))
        .filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    let fraction = differing as f64 / f64::from(size.0 * size.1);
    eprintln!("close-up: {fraction:.4} of pixels differ by > 24/255");
    if std::env::var_os("IMPEDANCE_LAB_KEEP_IMAGES").is_some() {
        fa.save_png(&std::env::temp_dir().join("hand_full.png")).unwrap();
        fb.save_png(&std::env::temp_dir().join("hand_simplified.png")).unwrap();
    }
    // Facet shading along silhouettes and creases changes; a 0.5 rad wrist turn changes ~0.3 % of a whole-robot
    // frame, so a close-up within 1.5 % is "the same robot".
    assert!(fraction < 0.015, "simplification changed {fraction:.4} of the close-up");
}
