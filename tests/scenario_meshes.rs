//! A scenario's robot is drawn with its own meshes on every path — a preset on a built-in robot (`render
//! panda_playground`), a user's scenario file whose `model` is a Menagerie MJCF path (`render FILE`, the app on
//! that file), a user's MJCF opened in the app — and each frame is the `render --robot` frame of the same model,
//! meshes and state (pixel statistics within the renderer's golden tolerance, `tests/support/snapshot.rs`).

mod support;

use impedance_lab::meshes::{DrawSource, ModelFiles, NoBaxterMeshes, draw_meshes_for};
use impedance_lab::render::{CameraPreset, Frame, OrbitCamera, read_png};
use impedance_lab::robots::{ModelResolver, RobotId, RobotOptions, RobotScene};
use impedance_lab::scenario::{ROBOT_PRESETS, Scenario};
use impedance_lab::simulation::Simulation;
use std::path::{Path, PathBuf};
use support::snapshot::{MAX_DIFFERING_FRACTION, MAX_MEAN_ABS_DIFF, PIXEL_THRESHOLD, diff};

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");
const SIZE: (u32, u32) = (480, 360);
const ARMS: [RobotId; 5] = [
    RobotId::Panda,
    RobotId::Iiwa14,
    RobotId::Xarm7,
    RobotId::Gen3,
    RobotId::Aloha,
];

fn scene_path(id: RobotId) -> PathBuf {
    Path::new(MENAGERIE)
        .join(id.menagerie_folder().unwrap())
        .join("scene.xml")
}

/// `<robot>_playground` with its `model` line naming the shared Menagerie MJCF by path, as a user writes it.
fn scenario_file_on_path(dir: &Path, id: RobotId) -> PathBuf {
    let preset = format!("{}_playground.toml", id.name());
    let (_, text) = ROBOT_PRESETS
        .iter()
        .find(|(f, _)| *f == preset)
        .unwrap_or_else(|| panic!("{preset}"));
    let line = format!("model = \"{}\"", id.name());
    assert!(text.contains(&line), "{preset} names its model as `{line}`");
    let text = text.replace(&line, &format!("model = \"{}\"", scene_path(id).display()));
    let path = dir.join(format!("{}_by_path.toml", id.name()));
    std::fs::write(&path, text).unwrap();
    path
}

/// The scenario file's simulation through the commands' resolver (offline: nothing is downloaded).
fn simulation(path: &Path) -> Simulation {
    let resolver = ModelResolver::new(RobotOptions {
        offline: true,
        ..RobotOptions::default()
    });
    let scenario = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    resolver
        .simulation(scenario, &path.display().to_string(), path.parent().unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `render --robot` model and meshes (`RobotScene::load`), posed at `qpos`, and the camera that frames it.
fn reference(id: RobotId, qpos: &[f64]) -> (RobotScene, OrbitCamera) {
    let loaded = RobotScene::load(&scene_path(id)).unwrap_or_else(|e| panic!("{id}: {e}"));
    assert!(loaded.note.is_none(), "{id}: {:?}", loaded.note);
    let scene = RobotScene {
        meshes: loaded.meshes,
        ..RobotScene::posed(loaded.model, None, Some(qpos.to_vec()))
    };
    let camera = scene.camera(CameraPreset::Default, SIZE.0 as f32 / SIZE.1 as f32);
    (scene, camera)
}

fn draw(gpu: &impedance_lab::render::Offscreen, scene: &RobotScene, camera: &OrbitCamera) -> Frame {
    let mut r = gpu.scene(&scene.model, scene.meshes.as_deref()).expect("scene");
    r.tint_limits = false;
    gpu.render(&mut r, &scene.model, &scene.data, camera, SIZE)
        .expect("render")
}

/// The two frames agree within the golden tolerance; returns the mean |Δ| for the log.
fn assert_same(what: &str, a: &[u8], b: &[u8]) {
    let d = diff(a, b, PIXEL_THRESHOLD);
    eprintln!(
        "{what}: mean |Δ| {:.5}, {:.2e} of the pixels differ",
        d.mean_abs, d.differing_fraction
    );
    assert!(
        d.mean_abs <= MAX_MEAN_ABS_DIFF && d.differing_fraction <= MAX_DIFFERING_FRACTION,
        "{what}: {d:?}"
    );
}

/// The fraction of pixels where `frame` differs from the same model drawn with its collision primitives at the
/// same camera: how much of the picture the meshes make (near 0 when they are missing).
fn mesh_fraction(gpu: &impedance_lab::render::Offscreen, scene: &RobotScene, camera: &OrbitCamera, rgba: &[u8]) -> f64 {
    let mut r = gpu.scene(&scene.model, None).expect("scene");
    r.tint_limits = false;
    let primitives = gpu
        .render(&mut r, &scene.model, &scene.data, camera, SIZE)
        .expect("render");
    diff(rgba, &primitives.rgba, PIXEL_THRESHOLD).differing_fraction
}

#[test]
fn a_scenario_file_on_a_menagerie_path_draws_that_models_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let Some(gpu) = support::gpu::offscreen() else { return };
    for id in ARMS {
        let sim = simulation(&scenario_file_on_path(dir.path(), id));
        let model = &sim.engine.model;
        let drawn = draw_meshes_for(model, ModelFiles::Disk, &NoBaxterMeshes("not Baxter"));
        let expected_dir = Path::new(MENAGERIE).join(id.menagerie_folder().unwrap()).join("assets");
        assert_eq!(
            drawn.source,
            DrawSource::Own(model.mesh_dir.display().to_string()),
            "{id}: its own meshes"
        );
        assert_eq!(
            std::fs::canonicalize(&model.mesh_dir).unwrap(),
            std::fs::canonicalize(&expected_dir).unwrap(),
            "{id}"
        );
        let meshes = drawn.meshes.expect("meshes");
        assert_eq!(meshes.len(), model.meshes.len(), "{id}");
        let qpos = sim.engine.data.qpos.to_vec();
        let (reference, camera) = reference(id, &qpos);
        let ours = RobotScene {
            meshes: Some(meshes),
            ..RobotScene::posed(model.clone(), None, Some(qpos))
        };
        let (a, b) = (draw(&gpu, &ours, &camera), draw(&gpu, &reference, &camera));
        assert!(!a.primitive_fallback, "{id}");
        let meshes_make = mesh_fraction(&gpu, &ours, &camera, &a.rgba);
        assert!(
            meshes_make > 0.01,
            "{id}: the meshes make {meshes_make:.4} of the frame"
        );
        assert_same(&format!("{id} by path vs render --robot"), &a.rgba, &b.rgba);
    }
}

/// `impedance-lab render ARGS` with the shared robots and an empty home (no cache, nothing downloaded).
fn render_cli(args: &[&str], home: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(args)
        .env("IMPEDANCE_LAB_ROBOTS", MENAGERIE)
        .env("HOME", home)
        .env_remove("XDG_CACHE_HOME")
        .env_remove("RUST_BACKTRACE")
        .env("IMPEDANCE_LAB_ROBOTS_URL", "http://127.0.0.1:9/nothing-here")
        .output()
        .expect("runs")
}

#[test]
fn render_draws_a_robot_preset_and_a_scenario_file_with_their_meshes_framed() {
    let dir = tempfile::tempdir().unwrap();
    let Some(gpu) = support::gpu::offscreen() else { return };
    let by_path = scenario_file_on_path(dir.path(), RobotId::Gen3);
    let by_path = by_path.to_str().unwrap();
    for (id, arg) in [(RobotId::Panda, "panda_playground"), (RobotId::Gen3, by_path)] {
        let out = dir.path().join(format!("{}.png", id.name()));
        let o = render_cli(
            &[
                "render",
                arg,
                "--t",
                "0",
                "--no-overlays",
                "--size",
                "480x360",
                "--out",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
        assert!(o.status.success(), "{arg}: {stdout}\n{stderr}");
        assert!(
            !stdout.contains("primitive") && !stderr.contains("no meshes"),
            "{arg}: {stdout}\n{stderr}"
        );
        assert!(!stderr.contains("PEDESTAL"), "never Baxter's meshes for {id}: {stderr}");
        let (w, h, rgba) = read_png(&out).expect("a PNG");
        assert_eq!((w, h), SIZE);
        // the same state, meshes and framing in-process, from the render --robot path
        let sim = if arg == by_path {
            simulation(Path::new(by_path))
        } else {
            let preset = Scenario::preset(arg).unwrap();
            ModelResolver::new(RobotOptions {
                dir: Some(MENAGERIE.into()),
                offline: true,
                ..RobotOptions::default()
            })
            .simulation(preset, arg, Path::new("."))
            .unwrap()
        };
        let (reference, camera) = reference(id, sim.engine.data.qpos.as_slice());
        let expected = draw(&gpu, &reference, &camera);
        let meshes_make = mesh_fraction(&gpu, &reference, &camera, &rgba);
        assert!(
            meshes_make > 0.01,
            "{arg}: the meshes make {meshes_make:.4} of the frame"
        );
        assert_same(&format!("render {arg} vs render --robot {id}"), &rgba, &expected.rgba);
    }
}

/// The app's 3-D view draws the model's meshes, not its primitives.
fn assert_meshes_drawn(app: &impedance_lab::app::ImpedanceLabApp) {
    assert_eq!(
        app.primitives_drawn(),
        Some(false),
        "{:?} / {:?}",
        app.mesh_note,
        app.message
    );
}

#[test]
fn the_app_on_a_scenario_file_and_on_an_mjcf_draws_their_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let by_path = scenario_file_on_path(dir.path(), RobotId::Xarm7);
    let mut h = support_app::harness(
        Simulation::preset("fig3").expect("fig3"),
        Box::new(impedance_lab::app::robots::Unavailable("none".into())),
    );
    h.state_mut()
        .open_incoming(impedance_lab::app::files::Incoming::read(&by_path));
    h.run_steps(2);
    let app = h.state();
    assert_eq!(
        app.main_sim().scenario.model,
        scene_path(RobotId::Xarm7).display().to_string()
    );
    assert_meshes_drawn(app);
    assert!(app.mesh_note.is_none(), "{:?}", app.mesh_note);
    support_app::snapshot(&mut h, "app_scenario_file_xarm7");
    // a user's MJCF opened in the app
    h.state_mut()
        .open_robot(impedance_lab::app::files::IncomingRobot::read(&scene_path(
            RobotId::Gen3,
        )));
    h.run_steps(2);
    let app = h.state();
    assert_meshes_drawn(app);
    let message = app.message.clone().unwrap_or_default();
    assert!(!message.contains("primitives"), "{message}");
}

#[path = "support/app.rs"]
mod support_app;

#[test]
fn every_shared_menagerie_folder_resolves_its_own_meshes_and_a_missing_one_is_named() {
    let mut folders = 0;
    for entry in std::fs::read_dir(MENAGERIE).unwrap() {
        let scene = entry.unwrap().path().join("scene.xml");
        if !scene.is_file() {
            continue;
        }
        folders += 1;
        let model = impedance_lab::mjcf::load_file(&scene, &Default::default())
            .unwrap_or_else(|e| panic!("{}: {e}", scene.display()))
            .model;
        let drawn = draw_meshes_for(&model, ModelFiles::Disk, &NoBaxterMeshes("not Baxter"));
        assert!(
            matches!(drawn.source, DrawSource::Own(_)),
            "{}: {}",
            scene.display(),
            drawn.source
        );
        assert_eq!(
            drawn.meshes.map(|m| m.len()),
            Some(model.meshes.len()),
            "{}",
            scene.display()
        );
    }
    assert_eq!(folders, 6, "the six shared folders");
    // the same robot with its mesh folder gone: primitives, and the note names the file and the folder
    let dir = tempfile::tempdir().unwrap();
    let from = Path::new(MENAGERIE).join("kuka_iiwa_14");
    for f in ["scene.xml", "iiwa14.xml"] {
        std::fs::copy(from.join(f), dir.path().join(f)).unwrap();
    }
    let model = impedance_lab::mjcf::load_file(&dir.path().join("scene.xml"), &Default::default())
        .expect("loads without its meshes (their inertia is given)")
        .model;
    let drawn = draw_meshes_for(&model, ModelFiles::Disk, &NoBaxterMeshes("not Baxter"));
    assert!(drawn.meshes.is_none());
    let note = drawn.note().expect("a note");
    assert!(note.starts_with("no meshes: drawing collision primitives"), "{note}");
    assert!(
        note.contains(".obj") && note.contains(&model.mesh_dir.display().to_string()),
        "{note}"
    );
    assert!(!note.contains("PEDESTAL"), "{note}");
}
