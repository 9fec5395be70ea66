//! "Load robot…": a user's own MJCF — an `.xml` on disk with its folder, or the folder as a `.zip` — opens in the
//! real app (egui_kittest) under a generated playground on the arms found in its tree, drawn with its meshes, the
//! status line naming what was found (also from files picked together without their folders, found by name);
//! what does not load — a broken zip, an encrypted or bzip2 entry, a zip bomb — says why and the current run goes
//! on.

use egui_kittest::Harness;
use impedance_lab::app::files::{Inbox, IncomingRobot, RobotSource};
use impedance_lab::app::robots::Unavailable;
use impedance_lab::app::{ImpedanceLabApp, files};
use impedance_lab::files::MemoryFiles;
use impedance_lab::simulation::Simulation;
use std::io::Write;
use std::path::Path;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

fn harness() -> Harness<'static, ImpedanceLabApp> {
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let sim = Simulation::preset("fig3").expect("fig3");
    let provider = Box::new(Unavailable("no built-in robots in this test".into()));
    let app = ImpedanceLabApp::new_with_robots(Some(&rs), sim, None, provider, Vec::new());
    let h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_step_dt(1.0 / 60.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut ImpedanceLabApp| app.show(ui), app);
    impedance_lab::app::setup_context(&h.ctx);
    h
}

/// A zip of every file under `dir`, inside one folder named after it (as a file manager zips a folder).
fn zip_of(dir: &Path) -> Vec<u8> {
    let folder = dir.file_name().unwrap().to_string_lossy().to_string();
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/");
                w.start_file(format!("{folder}/{rel}"), opts).unwrap();
                w.write_all(&std::fs::read(&path).unwrap()).unwrap();
            }
        }
    }
    w.finish().unwrap().into_inner()
}

#[test]
fn an_mjcf_on_disk_opens_under_a_playground_with_its_meshes() {
    let mut h = harness();
    let scene = Path::new(MENAGERIE).join("kuka_iiwa_14/scene.xml");
    h.state_mut().open_robot(IncomingRobot::read(&scene));
    h.run_steps(3);
    let app = h.state();
    let sim = app.main_sim();
    assert_eq!(sim.arms.len(), 1);
    assert_eq!(sim.arms[0].controller.arm.joints.len(), 7);
    let message = app.message.clone().unwrap_or_default();
    assert!(
        message.starts_with("opened ") && message.contains("arm (7 joints)"),
        "{message}"
    );
    assert!(!message.contains("primitives"), "the meshes are drawn: {message}");
    // the playground runs: time advances, nothing diverged
    let t0 = sim.time();
    h.state_mut().clock.paused = false;
    h.run_steps(10);
    assert!(h.state().main_sim().time() > t0);
    assert!(h.state().main_sim().divergence.is_none());
}

#[test]
fn a_zipped_folder_opens_from_memory_and_a_dropped_zip_arrives_as_a_robot() {
    let mut h = harness();
    let zip = zip_of(&Path::new(MENAGERIE).join("aloha"));
    let robot = IncomingRobot::from_zip("aloha.zip", &zip);
    match &robot.source {
        Ok(RobotSource::Memory(files)) => assert!(files.contains("scene.xml"), "the wrapping folder is stripped"),
        other => panic!("{other:?}"),
    }
    // through the inbox, as a drop or the browser's chooser delivers it
    let inbox: Inbox = h.state().inbox.clone();
    inbox.push_robot(robot);
    h.run_steps(3);
    let app = h.state();
    let message = app.message.clone().unwrap_or_default();
    assert!(
        message.contains("aloha.zip/scene.xml") && message.contains("left (6 joints), right (6 joints)"),
        "{message}"
    );
    assert!(
        !message.contains("primitives"),
        "the meshes are drawn from the zip: {message}"
    );
    let names: Vec<&str> = app
        .main_sim()
        .arms
        .iter()
        .map(|a| a.controller.arm.name.as_str())
        .collect();
    assert_eq!(names, ["left", "right"]);
    assert!(files::is_robot_file("My_Robot.ZIP") && files::is_robot_file("arm.xml") && !files::is_robot_file("s.toml"));
}

#[test]
fn what_does_not_load_says_why_and_the_run_goes_on() {
    let mut h = harness();
    let before = h.state().main_sim().scenario.name.clone();
    // not a zip
    h.state_mut()
        .open_robot(IncomingRobot::from_zip("broken.zip", b"PK\x03\x04 not really"));
    let message = h.state().message.clone().unwrap_or_default();
    assert!(message.starts_with("broken.zip: "), "{message}");
    // a zip without a model
    let mut empty = MemoryFiles::new();
    empty.insert("README.md", b"no model here".to_vec()).unwrap();
    h.state_mut().open_robot(IncomingRobot {
        name: "docs".into(),
        source: Ok(RobotSource::Memory(empty)),
    });
    let message = h.state().message.clone().unwrap_or_default();
    assert!(message.contains("docs: no MJCF model in it"), "{message}");
    // a model with no arm: a single pendulum
    let mut pendulum = MemoryFiles::new();
    let xml =
        r#"<mujoco><worldbody><body name="p"><joint name="j"/><geom size="0.1" mass="1"/></body></worldbody></mujoco>"#;
    pendulum.insert("pendulum.xml", xml.as_bytes().to_vec()).unwrap();
    h.state_mut().open_robot(IncomingRobot {
        name: "pend".into(),
        source: Ok(RobotSource::Memory(pendulum)),
    });
    let message = h.state().message.clone().unwrap_or_default();
    assert!(message.contains("no arm found"), "{message}");
    // a missing file
    h.state_mut()
        .open_robot(IncomingRobot::read(Path::new("/nonexistent/robot.xml")));
    let message = h.state().message.clone().unwrap_or_default();
    assert!(message.contains("/nonexistent/robot.xml"), "{message}");
    assert_eq!(h.state().main_sim().scenario.name, before, "the current run stays");
}

#[test]
fn files_picked_together_without_folders_open_with_their_meshes() {
    let mut h = harness();
    let dir = Path::new(MENAGERIE).join("kinova_gen3");
    let mut flat = MemoryFiles::new();
    let mut stack = vec![dir.clone()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.file_name().unwrap().to_string_lossy().to_string();
                flat.insert(&name, std::fs::read(&path).unwrap()).unwrap();
            }
        }
    }
    h.state_mut().open_robot(IncomingRobot {
        name: "picked files".into(),
        source: Ok(RobotSource::Memory(flat)),
    });
    h.run_steps(3);
    let message = h.state().message.clone().unwrap_or_default();
    assert!(
        message.starts_with("opened picked files/scene.xml: arms arm (7 joints)"),
        "{message}"
    );
    assert!(
        !message.contains("primitives"),
        "the meshes are found by name: {message}"
    );
}

#[test]
fn zips_the_reader_refuses_say_why_naming_the_entry() {
    let mut h = harness();
    let before = h.state().main_sim().scenario.name.clone();
    // bzip2 (method 12) and an encrypted entry, written by the zip crate's writer with its flags patched
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    w.start_file("r/scene.xml", opts).unwrap();
    w.write_all(b"<mujoco/>").unwrap();
    let zip = w.finish().unwrap().into_inner();
    let cd = u32::from_le_bytes(zip[zip.len() - 6..zip.len() - 2].try_into().unwrap()) as usize;
    let mut bzip2 = zip.clone();
    bzip2[cd + 10..cd + 12].copy_from_slice(&12u16.to_le_bytes());
    h.state_mut().open_robot(IncomingRobot::from_zip("bz.zip", &bzip2));
    let message = h.state().message.clone().unwrap_or_default();
    assert_eq!(
        message,
        "bz.zip: r/scene.xml: compression method 12 (bzip2): not read; only stored (0) and deflate (8) are"
    );
    let mut encrypted = zip.clone();
    encrypted[cd + 8] |= 1;
    h.state_mut()
        .open_robot(IncomingRobot::from_zip("secret.zip", &encrypted));
    let message = h.state().message.clone().unwrap_or_default();
    assert!(
        message.starts_with("secret.zip: r/scene.xml: an encrypted entry"),
        "{message}"
    );
    // a bomb: 64 MiB of zeros, honestly declared, deflated ~1000:1
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let deflated = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    w.start_file("r/bomb.stl", deflated).unwrap();
    w.write_all(&vec![0u8; 64 << 20]).unwrap();
    let bomb = w.finish().unwrap().into_inner();
    h.state_mut().open_robot(IncomingRobot::from_zip("bomb.zip", &bomb));
    let message = h.state().message.clone().unwrap_or_default();
    assert!(
        message.starts_with("bomb.zip: r/bomb.stl: 67108864 bytes from ") && message.contains("zip bomb"),
        "{message}"
    );
    assert_eq!(h.state().main_sim().scenario.name, before, "the current run stays");
}
