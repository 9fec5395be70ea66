//! Off-screen renders of Baxter are stable — the fig3 start posture and fig7_impedance at T = 5 s match golden
//! PNGs within a measured tolerance — and moving one joint changes pixels only where that joint's links are drawn.
//!
//! With no graphics adapter at all the tests skip (printing why), except under CI or `IMPEDANCE_LAB_REQUIRE_GPU=1`
//! where that fails too (`tests/support/gpu.rs`); any other failure fails.
//! `IMPEDANCE_LAB_UPDATE_SNAPSHOTS=1` rewrites the goldens; a failed comparison writes `NAME.new.png` and
//! `NAME.diff.png` (|difference| × 8) next to `tests/snapshots/NAME.png`.

mod support;

use impedance_lab::Model;
use impedance_lab::dynamics::{Data, forward_kinematics};
use impedance_lab::meshes::TriangleMesh;
use impedance_lab::model::GeomKind;
use impedance_lab::render::scene::DrawList;
use impedance_lab::render::{Frame, Offscreen, OrbitCamera, read_png};
use impedance_lab::simulation::Simulation;
use std::path::PathBuf;
use support::snapshot::{MAX_DIFFERING_FRACTION, MAX_MEAN_ABS_DIFF, PIXEL_THRESHOLD, diff, snapshot};

const SIZE: (u32, u32) = (480, 270);

/// The preset run to time `t` (s), with geom poses at the current state.
fn posture(preset: &str, t: f64) -> Simulation {
    let mut sim = Simulation::preset(preset).unwrap_or_else(|| panic!("no preset {preset}"));
    let h = sim.engine.model.opt.timestep_s;
    while sim.time() < t - 0.5 * h {
        sim.step();
    }
    assert!(sim.divergence.is_none(), "{preset} diverged");
    forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    sim
}

fn render(gpu: &Offscreen, model: &Model, data: &Data, camera: &OrbitCamera, meshes: Option<&[TriangleMesh]>) -> Frame {
    let mut scene = gpu.scene(model, meshes).expect("scene");
    gpu.render(&mut scene, model, data, camera, SIZE).expect("render")
}

#[test]
fn fig3_start_posture_matches_its_golden() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = posture("fig3", 0.0);
    let frame = render(&gpu, &sim.engine.model, &sim.engine.data, &OrbitCamera::default(), None);
    assert!(
        frame.primitive_fallback,
        "Baxter's visual geoms are meshes: without meshes, primitives stand in"
    );
    snapshot(&frame, "fig3_start");
}

#[test]
fn fig7_impedance_at_5_s_matches_its_golden() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = posture("fig7_impedance", 5.0);
    let frame = render(&gpu, &sim.engine.model, &sim.engine.data, &OrbitCamera::default(), None);
    snapshot(&frame, "fig7_impedance_5s");
}

/// The tolerance's origin, checked: each backend that exists here (llvmpipe GL, lavapipe Vulkan) matches the
/// goldens, whichever of them wrote them.
#[test]
fn goldens_hold_on_every_available_backend() {
    if support::gpu::offscreen().is_none() {
        return;
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let sim = posture("fig3", 0.0);
    let Ok((_, _, golden)) = read_png(&dir.join("fig3_start.png")) else {
        panic!("tests/snapshots/fig3_start.png is missing (IMPEDANCE_LAB_UPDATE_SNAPSHOTS=1 writes it)");
    };
    let mut tried = 0;
    for backends in [wgpu::Backends::GL, wgpu::Backends::VULKAN] {
        let gpu = match Offscreen::with_backends(backends) {
            Ok(gpu) => gpu,
            Err(e) => {
                eprintln!("{backends:?}: not available here ({e})");
                continue;
            }
        };
        tried += 1;
        let frame = render(&gpu, &sim.engine.model, &sim.engine.data, &OrbitCamera::default(), None);
        let d = diff(&golden, &frame.rgba, PIXEL_THRESHOLD);
        eprintln!("{} vs golden: {d:?}", gpu.adapter_name());
        assert!(
            d.mean_abs <= MAX_MEAN_ABS_DIFF && d.differing_fraction <= MAX_DIFFERING_FRACTION,
            "{}: {d:?} exceeds the golden tolerance",
            gpu.adapter_name()
        );
    }
    assert!(tried > 0, "an adapter exists, so some backend must render");
}

/// Bodies in the subtree of `root` (itself included).
fn subtree(model: &Model, root: usize) -> Vec<usize> {
    (0..model.bodies.len())
        .filter(|&b| {
            let mut a = b;
            while a != root && a != 0 {
                a = model.bodies[a].parent;
            }
            a == root
        })
        .collect()
}

/// Pixel box (x0, y0, x1, y1) covering the drawn geoms of `bodies`: each geom's bounding sphere, projected.
fn projected_box(model: &Model, data: &Data, camera: &OrbitCamera, bodies: &[usize]) -> [f32; 4] {
    let list = DrawList::new(model, None);
    let focal_px = 0.5 * SIZE.1 as f32 / (0.5 * camera.fov_y_rad).tan();
    let forward = -camera.eye_direction();
    let mut bb = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
    for &(g, _) in &list.geoms {
        let geom = &model.geoms[g];
        if !bodies.contains(&geom.body) {
            continue;
        }
        let s = geom.size.map(|v| v as f32);
        let radius = match geom.kind {
            GeomKind::Sphere => s[0],
            GeomKind::Capsule => s[0] + s[1],
            GeomKind::Cylinder => s[0].hypot(s[1]),
            _ => (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt(),
        };
        let c = data.geom_xpos[g].map(|v| v as f32);
        let depth = (c - camera.eye()).dot(&forward);
        let (x, y) = camera.project(c, SIZE).expect("in front of the camera");
        let r = radius * focal_px / depth;
        bb = [bb[0].min(x - r), bb[1].min(y - r), bb[2].max(x + r), bb[3].max(y + r)];
    }
    bb
}

#[test]
fn turning_the_right_wrist_changes_pixels_only_around_the_right_wrist_and_hand() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = posture("fig3", 0.0);
    let (model, mut data) = (&sim.engine.model, sim.engine.data.clone());
    let camera = OrbitCamera::default();
    let before = render(&gpu, model, &data, &camera, None);
    let joint = model.joint_id("right_w1").unwrap();
    let moved_bodies = subtree(model, model.joints[joint].body);
    let box_before = projected_box(model, &data, &camera, &moved_bodies);
    data.qpos[model.joints[joint].qpos_adr] += 0.5;
    forward_kinematics(model, &mut data);
    let after = render(&gpu, model, &data, &camera, None);
    let box_after = projected_box(model, &data, &camera, &moved_bodies);

    let (w, h) = SIZE;
    let mut changed = [u32::MAX, u32::MAX, 0, 0];
    let mut count = 0;
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (before.pixel(x, y), after.pixel(x, y));
            if (0..3).any(|c| a[c].abs_diff(b[c]) > 8) {
                count += 1;
                changed = [
                    changed[0].min(x),
                    changed[1].min(y),
                    changed[2].max(x),
                    changed[3].max(y),
                ];
            }
        }
    }
    let expected = [
        box_before[0].min(box_after[0]) - 2.0,
        box_before[1].min(box_after[1]) - 2.0,
        box_before[2].max(box_after[2]) + 2.0,
        box_before[3].max(box_after[3]) + 2.0,
    ];
    eprintln!("{count} pixels changed in {changed:?}; the moved links project into {expected:?}");
    assert!(
        count > 100,
        "turning the wrist by 0.5 rad must show ({count} pixels changed)"
    );
    let d = diff(&before.rgba, &after.rgba, PIXEL_THRESHOLD);
    assert!(
        d.mean_abs > MAX_MEAN_ABS_DIFF || d.differing_fraction > MAX_DIFFERING_FRACTION,
        "the golden tolerance must not hide a turned wrist: {d:?}"
    );
    let area = (expected[2] - expected[0]) * (expected[3] - expected[1]);
    assert!(
        area < 0.1 * (w * h) as f32,
        "the moved links cover a small part of the image: {expected:?}"
    );
    assert!(
        changed[0] as f32 >= expected[0]
            && changed[1] as f32 >= expected[1]
            && changed[2] as f32 <= expected[2]
            && changed[3] as f32 <= expected[3],
        "changed pixels {changed:?} outside the moved links' box {expected:?}"
    );
    // From the default front-left view, Baxter's right arm is on the image's left.
    let shoulder = model.body_id("right_upper_shoulder").unwrap();
    let (sx, _) = camera.project(data.xpos[shoulder].map(|v| v as f32), SIZE).unwrap();
    assert!(sx < 0.5 * w as f32, "right shoulder at x = {sx}");
}

#[test]
fn odd_sizes_read_back_without_row_padding_and_the_background_is_the_clear_colour() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = posture("fig3", 0.0);
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let mut scene = gpu.scene(model, None).unwrap();
    let frame = gpu
        .render(&mut scene, model, data, &OrbitCamera::default(), (67, 33))
        .unwrap();
    assert_eq!((frame.width, frame.height, frame.rgba.len()), (67, 33, 67 * 33 * 4));
    let srgb = |c: f64| (255.0 * (1.055 * c.powf(1.0 / 2.4) - 0.055)).round() as i32;
    let clear = impedance_lab::render::scene::CLEAR_COLOR;
    let expected = [srgb(clear.r), srgb(clear.g), srgb(clear.b)];
    for (x, y) in [(0, 0), (66, 0)] {
        let p = frame.pixel(x, y);
        for c in 0..3 {
            assert!(
                (p[c] as i32 - expected[c]).abs() <= 2,
                "pixel ({x}, {y}) = {p:?}, clear colour {expected:?}"
            );
        }
        assert_eq!(p[3], 255);
    }
    assert!(
        gpu.render(&mut scene, model, data, &OrbitCamera::default(), (0, 10))
            .is_err()
    );
}

#[test]
fn meshes_replace_the_primitive_fallback() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = posture("fig3", 0.0);
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    // A 10 cm tetrahedron for every mesh of the model.
    let tetra = TriangleMesh {
        positions: vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        normals: vec![
            [-0.577, -0.577, -0.577],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        indices: vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3],
    };
    let meshes = vec![tetra; model.meshes.len()];
    let with = render(&gpu, model, data, &OrbitCamera::default(), Some(&meshes));
    assert!(!with.primitive_fallback);
    let without = render(&gpu, model, data, &OrbitCamera::default(), None);
    assert!(diff(&with.rgba, &without.rgba, 8).differing_fraction > 0.01);
}

/// The two goldens show different postures: fig7's hands have moved forward by T = 5 s, by more than the
/// golden tolerance (else the second golden would guard nothing the first does not).
#[test]
fn the_fig7_golden_shows_the_hands_moved_from_the_fig3_start() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let (Ok((_, _, start)), Ok((_, _, moved))) = (
        read_png(&dir.join("fig3_start.png")),
        read_png(&dir.join("fig7_impedance_5s.png")),
    ) else {
        panic!("goldens missing (IMPEDANCE_LAB_UPDATE_SNAPSHOTS=1 writes them)");
    };
    let d = diff(&start, &moved, PIXEL_THRESHOLD);
    eprintln!("fig3 start vs fig7 at 5 s: {d:?}");
    assert!(
        d.mean_abs > MAX_MEAN_ABS_DIFF || d.differing_fraction > MAX_DIFFERING_FRACTION,
        "{d:?}"
    );
}

#[test]
fn the_render_command_writes_a_png_of_the_asked_size() {
    if support::gpu::offscreen().is_none() {
        return;
    }
    let out = std::env::temp_dir().join(format!("impedance-lab-render-{}.png", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args([
            "render",
            "fig7_impedance",
            "--t",
            "0.5",
            "--size",
            "96x54",
            "--camera",
            "side",
            "--offline",
            "--out",
        ])
        .arg(&out)
        .status()
        .expect("run impedance-lab");
    assert!(status.success());
    let (w, h, rgba) = read_png(&out).unwrap();
    assert_eq!((w, h, rgba.len()), (96, 54, 96 * 54 * 4));
    std::fs::remove_file(&out).ok();
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["render", "fig3", "--camera", "nope", "--out"])
        .arg(&out)
        .output()
        .expect("run impedance-lab");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("default, front, top, side"));
}
