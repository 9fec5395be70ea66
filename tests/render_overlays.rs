//! Overlays show what the controller does, at a constant pixel size: the target sphere appears at p0's projection
//! with the same pixel area at any zoom, hidden parts stay faintly visible, a joint at its limit tints its link,
//! and `render --frames` writes one PNG per 1/fps of simulated time.

mod support;

use impedance_lab::dynamics::forward_kinematics;
use impedance_lab::render::{Frame, Offscreen, OrbitCamera, OverlayState, SceneRenderer, read_png};
use impedance_lab::simulation::Simulation;

const SIZE: (u32, u32) = (480, 270);

fn posture(preset: &str, t: f64) -> (Simulation, OverlayState) {
    let mut sim = Simulation::preset(preset).unwrap();
    let mut view = OverlayState::new(&sim);
    let h = sim.engine.model.opt.timestep_s;
    while sim.time() < t - 0.5 * h {
        sim.step();
        view.observe(&sim);
    }
    forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    (sim, view)
}

fn draw(
    gpu: &Offscreen,
    scene: &mut SceneRenderer,
    sim: &Simulation,
    view: &mut OverlayState,
    cam: &OrbitCamera,
) -> Frame {
    let overlays = view.build(sim, cam, SIZE.1 as f32);
    scene.set_overlays(&gpu.device, &gpu.queue, overlays);
    gpu.render(scene, &sim.engine.model, &sim.engine.data, cam, SIZE)
        .unwrap()
}

/// The target colour after shading: strong red, medium green, almost no blue (the ground, links, background and
/// the other overlays all fail one of these).
fn is_gold(p: [u8; 4]) -> bool {
    p[0] > 200 && (120..=225).contains(&p[1]) && p[2] < 90
}

/// Gold pixels within `r` pixels of (x, y).
fn gold_near(frame: &Frame, (x, y): (f32, f32), r: i32) -> usize {
    let mut n = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let (px, py) = (x.round() as i32 + dx, y.round() as i32 + dy);
            if px >= 0 && py >= 0 && (px as u32) < frame.width && (py as u32) < frame.height {
                n += is_gold(frame.pixel(px as u32, py as u32)) as usize;
            }
        }
    }
    n
}

#[test]
fn the_target_sphere_is_drawn_at_p0_and_keeps_its_pixel_size_at_any_zoom() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let (mut sim, mut view) = posture("fig3", 1.0);
    // In free space ahead of the right arm (at p0 itself the hand would hide it).
    sim.arms[0].p0.p = nalgebra::Vector3::new(1.0, -0.7, 0.6);
    let model = &sim.engine.model;
    let mut scene = gpu.scene(model, None).unwrap();
    let p0 = sim.arms[0].p0.p.cast::<f32>();
    let mut cam = OrbitCamera {
        target: p0,
        ..Default::default()
    };
    // A disc of radius TARGET_RADIUS_PX (7 px) covers ~154 pixels, its shaded core ~100 of them gold.
    let mut areas = Vec::new();
    for distance_m in [1.5, 3.0, 6.0] {
        cam.distance_m = distance_m;
        let at = cam.project(p0, SIZE).unwrap();
        let frame = draw(&gpu, &mut scene, &sim, &mut view, &cam);
        let gold = gold_near(&frame, at, 9);
        if std::env::var_os("IMPEDANCE_LAB_KEEP_IMAGES").is_some() {
            frame
                .save_png(&std::env::temp_dir().join(format!("overlay_zoom_{distance_m}.png")))
                .unwrap();
        }
        eprintln!("distance {distance_m} m: {gold} gold pixels around p0 at {at:?}");
        areas.push(gold as f64);
        view.enabled = false;
        let plain = draw(&gpu, &mut scene, &sim, &mut view, &cam);
        view.enabled = true;
        assert_eq!(gold_near(&plain, at, 9), 0, "without overlays nothing gold is there");
    }
    for &a in &areas {
        assert!(
            (60.0..=180.0).contains(&a),
            "target disc area {a} px, expected ~100-154: {areas:?}"
        );
    }
    let (lo, hi) = areas.iter().fold((f64::MAX, 0.0f64), |(l, h), &a| (l.min(a), h.max(a)));
    // The robot's image shrinks 16× in area from 1.5 m to 6 m; the disc must stay within 25 % (edge pixels
    // against different backgrounds).
    assert!(hi / lo < 1.25, "pixel size changed with zoom: {areas:?}");
}

#[test]
fn hidden_overlay_parts_are_faint_not_gone() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let (mut sim, mut view) = posture("fig3", 1.0);
    // Put the right target 1 m behind the pedestal column, seen from the front.
    sim.arms[0].p0.p = nalgebra::Vector3::new(-1.0, 0.0, -0.4);
    let model = &sim.engine.model;
    let mut scene = gpu.scene(model, None).unwrap();
    let cam = OrbitCamera::preset(impedance_lab::render::CameraPreset::Front);
    let at = cam.project(sim.arms[0].p0.p.cast::<f32>(), SIZE).unwrap();
    let with = draw(&gpu, &mut scene, &sim, &mut view, &cam);
    view.enabled = false;
    let without = draw(&gpu, &mut scene, &sim, &mut view, &cam);
    let (px, py) = (at.0.round() as u32, at.1.round() as u32);
    let (a, b) = (with.pixel(px, py), without.pixel(px, py));
    let delta: i32 = (0..3).map(|c| (a[c] as i32 - b[c] as i32).abs()).sum();
    let clear = without.pixel(0, 0);
    assert!(
        (0..3).any(|c| b[c].abs_diff(clear[c]) > 10),
        "the pedestal is in front of it: {b:?}"
    );
    eprintln!("hidden target pixel: {a:?} over {b:?}");
    assert!(!is_gold(a), "a hidden target is not drawn at full strength: {a:?}");
    assert!(delta >= 20, "but it shows through: {a:?} vs {b:?}");
}

#[test]
fn a_joint_at_its_limit_tints_its_link() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let (mut sim, mut view) = posture("fig3", 0.0);
    view.enabled = false;
    let model = sim.engine.model.clone();
    let j = model.joints.iter().position(|j| j.name == "right_e1").unwrap();
    let (lo, _) = model.joints[j].range.unwrap();
    sim.engine.data.qpos[model.joints[j].qpos_adr] = lo;
    forward_kinematics(&model, &mut sim.engine.data);
    let mut scene = gpu.scene(&model, None).unwrap();
    let cam = OrbitCamera {
        target: sim.engine.data.xpos[model.joints[j].body].cast::<f32>(),
        distance_m: 1.5,
        ..Default::default()
    };
    let tinted = draw(&gpu, &mut scene, &sim, &mut view, &cam);
    scene.tint_limits = false;
    let plain = draw(&gpu, &mut scene, &sim, &mut view, &cam);
    // Violet: blue rises well above green where the tint applies.
    let (mut changed, mut violet) = (0, 0);
    for (a, b) in tinted.rgba.chunks_exact(4).zip(plain.rgba.chunks_exact(4)) {
        if a != b {
            changed += 1;
            violet += (a[2] as i32 > a[1] as i32 + 40) as usize;
        }
    }
    eprintln!("{changed} pixels changed, {violet} violet");
    assert!(changed > 200, "the right forearm is tinted: {changed} pixels changed");
    assert!(
        violet as f64 > 0.5 * changed as f64,
        "towards violet: {violet} of {changed}"
    );
}

#[test]
fn render_frames_writes_one_png_per_frame_interval() {
    if support::gpu::offscreen().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args([
            "render",
            "fig3",
            "--offline",
            "--size",
            "64x36",
            "--fps",
            "10",
            "--until",
            "0.3",
            "--frames",
        ])
        .arg(dir.path())
        .output()
        .expect("run impedance-lab");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "frame_00000.png",
            "frame_00001.png",
            "frame_00002.png",
            "frame_00003.png",
            "manifest.txt"
        ],
        "the frames and the manifest naming them (and the hidden lock file)"
    );
    let first = read_png(&dir.path().join(&names[0])).unwrap();
    let last = read_png(&dir.path().join(&names[3])).unwrap();
    assert_eq!((first.0, first.1), (64, 36));
    assert_ne!(first.2, last.2, "the arms moved between t = 0 and 0.3 s");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("4 frames"), "{stdout}");
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["render", "fig3", "--offline", "--fps", "0", "--frames"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--fps"));
}
