//! The presets on Menagerie robots (`scenario::ROBOT_PRESETS`) run headless through the CLI on the built-in robot
//! (found through `IMPEDANCE_LAB_ROBOTS`, here the shared copies, offline), track their targets, and through
//! MuJoCo 4.0.1 (the arm's servos made torque motors there too) follow our engine's closed loop to 1e-6 rad.

use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::scenario::{ROBOT_PRESETS, Scenario};
use impedance_lab::simulation::Simulation;
use std::path::{Path, PathBuf};
use std::process::Command;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

/// A robot preset's simulation on the shared copy of its robot.
fn preset_sim(name: &str) -> (Simulation, PathBuf) {
    let scenario = Scenario::preset(name).expect("preset");
    let robot = impedance_lab::robots::RobotId::from_name(&scenario.model).expect("a built-in robot");
    let scene = Path::new(MENAGERIE)
        .join(robot.menagerie_folder().expect("a Menagerie robot"))
        .join(robot.scene_file());
    let model = load_file(&scene, &LoadOptions::default()).expect("loads").model;
    (Simulation::with_model(scenario, name, model).expect("builds"), scene)
}

#[test]
fn robot_presets_run_headless_and_track() {
    assert!(!ROBOT_PRESETS.is_empty());
    for (file, _) in ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        let out = std::env::temp_dir().join(format!("impedance-lab-robot-preset-{name}-{}", std::process::id()));
        let status = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
            .args(["run", name, "--out"])
            .arg(&out)
            .env("IMPEDANCE_LAB_ROBOTS", MENAGERIE)
            .env("IMPEDANCE_LAB_ROBOTS_URL", "http://127.0.0.1:9/")
            .env("RUST_BACKTRACE", "0")
            .output()
            .expect("runs");
        assert!(
            status.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
        let text = summary.to_string();
        assert!(!text.contains("diverged\":true"), "{name}: {text}");
        for png in ["joints_panda.png", "task_panda_time.png", "det_lambda_inv.png"] {
            assert!(out.join(png).is_file(), "{name}: {png}");
        }
        // the in-process run: the hand follows the 25 cm minimum-jerk move to within the posture term's pull
        let (mut sim, _) = preset_sim(name);
        let (rec, _) = sim.run(10, |_| {});
        let err = |c: &str| rec.column(&format!("p.panda_ee.{c}")).unwrap();
        let target = |c: &str| rec.column(&format!("p0.panda_ee.{c}")).unwrap();
        let last = rec.rows() - 1;
        let e: f64 = ["x", "y", "z"]
            .iter()
            .map(|c| (err(c)[last] - target(c)[last]).powi(2))
            .sum::<f64>()
            .sqrt();
        let moved: f64 = ["x", "y", "z"]
            .iter()
            .map(|c| (err(c)[last] - err(c)[0]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            moved > 0.2 && e < 0.03,
            "{name}: moved {moved:.3} m, final error {e:.4} m"
        );
        std::fs::remove_dir_all(&out).ok();
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn robot_presets_through_mujoco_match_our_engine() {
    use impedance_lab::mujoco::MujocoSim;
    use impedance_lab::sim::Simulator;
    for (file, _) in ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        let (mut ours, scene) = preset_sim(name);
        let (mut controls, _) = preset_sim(name);
        let mut mj = MujocoSim::load(&scene, None).expect("MuJoCo loads");
        mj.disable(MujocoSim::DISABLE_CONTACT);
        mj.set_timestep(ours.engine.model.opt.timestep_s);
        for &a in &ours.motorized {
            mj.make_torque_motor(a);
        }
        mj.set_state(0.0, ours.engine.qpos(), ours.engine.qvel());
        let mut worst = 0.0f64;
        for _ in 0..ours.total_steps() {
            ours.control();
            controls.engine.set_state(mj.time(), mj.qpos(), mj.qvel());
            controls.control();
            mj.set_ctrl(&controls.engine.data.ctrl);
            mj.step();
            ours.integrate();
            for (a, b) in ours.engine.qpos().iter().zip(mj.qpos()) {
                worst = worst.max((a - b).abs());
            }
        }
        println!(
            "{name}: max |q ours − q MuJoCo| over {} steps = {worst:.3e} rad",
            ours.total_steps()
        );
        assert!(worst <= 1e-6, "{name}: {worst:e}");
    }
}
