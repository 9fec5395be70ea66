//! The presets on Menagerie robots (`scenario::ROBOT_PRESETS`) run headless through the CLI on the built-in robot
//! (found through `IMPEDANCE_LAB_ROBOTS`, here the shared copies, offline) and do what they say — the playground's
//! hand follows its moved target, the circle is tracked to within its measured error, OSC towards the edge of the
//! workspace collapses det(J M⁻¹ Jᵀ) (or diverges) while impedance stretches the arm smoothly — and through
//! MuJoCo 4.0.1 (the arm's servos made torque motors there too) follow our engine's closed loop to 1e-6 rad, up to
//! the stated time where a run at the edge of the workspace turns chaotic.

mod support;

use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::scenario::{ROBOT_PRESETS, Scenario};
use impedance_lab::simulation::{Simulation, Summary};
use std::path::{Path, PathBuf};
use std::process::Command;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

/// What a preset's run must show.
#[derive(Debug, Clone, Copy)]
enum Behaviour {
    /// The hand follows the minimum-jerk move: it moved at least `moved_min_m` and ends within
    /// `final_error_max_m` of the target; the task error RMS over the run stays below `rms_max_m`.
    Playground {
        moved_min_m: f64,
        final_error_max_m: f64,
        rms_max_m: f64,
    },
    /// Eq. 7's circle: the task error RMS of the last full period below `last_period_rms_max_m`.
    Circle { last_period_rms_max_m: f64 },
    /// OSC towards a target out of reach: det(J M⁻¹ Jᵀ) falls below `det_max` or the run diverges (`diverges`).
    Osc { det_max: f64, diverges: bool },
    /// Impedance towards the same target: completes, det(J M⁻¹ Jᵀ) stays above `det_min`, the hand moves at
    /// least `moved_min_m` towards the target.
    Impedance { det_min: f64, moved_min_m: f64 },
}

/// Per preset: its behaviour and how long MuJoCo must follow our closed loop to 1e-6 rad (s; the preset's
/// duration for the whole run). The bounds are the values measured on the shared Menagerie copies (debug build,
/// x86-64) with a margin:
///
/// | preset | measured | bound |
/// |---|---|---|
/// | playgrounds (moved / final error / RMS, m) | panda 0.233 / 0.019 / 0.017, iiwa14 0.164 / 0.016 / 0.013, xarm7 0.169 / 0.012 / 0.014, gen3 0.153 / 0.028 / 0.023, aloha 0.124 / 0.020 / 0.021 | see the table |
/// | circles, last lap RMS | panda 7.9 mm, iiwa14 4.6, xarm7 8.1, gen3 6.4, aloha 7.7 | 12 mm |
/// | OSC, min det(J M⁻¹ Jᵀ) | panda 2.8e-6, xarm7 3.7e-9, gen3 5.2e-5, aloha 4.7e-9; iiwa14 diverges at 1.777 s | 1e-4 (gen3 1e-3) |
/// | impedance, min det / moved | panda 9.1e-4 / 0.38 m, iiwa14 5.3e-3 / 0.27, xarm7 1.0e-2 / 0.51, gen3 0.61 / 0.43, aloha 7.2e-2 / 0.51 | 1e-4 (gen3, aloha 1e-2) / 0.2 m |
///
/// MuJoCo (max |q ours − q MuJoCo| over all joints): Panda's runs 4.9e-8–6.4e-8 rad (its fingers press their joint
/// limits: the constraint solver's tolerance), ALOHA's playground and impedance runs 4.7e-9 / 7.8e-12 (friction
/// loss, a constraint), the rest ≤ 3e-9 rad (most ≤ 2e-15) over the whole run — except the OSC runs, whose motion
/// at the edge of the workspace is chaotic (saturating torques, joint limits): they first differ by 1e-6 rad at
/// panda 2.48 s, iiwa14 1.777 s (its divergence), xarm7 3.01 s, gen3 3.71 s, aloha 2.94 s, and are compared up to
/// 0.03–0.5 s before that (agreeing to ≤ 6.4e-8 rad there).
struct Expect {
    name: &'static str,
    behaviour: Behaviour,
    mujoco_until_s: f64,
}

#[cfg(feature = "mujoco")]
const MUJOCO_TOL_RAD: f64 = 1e-6;

const EXPECT: &[Expect] = &[
    // measured: moved 0.250 m, final error 0.0198 m, RMS 0.0170 m
    Expect {
        name: "panda_playground",
        behaviour: Behaviour::Playground {
            moved_min_m: 0.2,
            final_error_max_m: 0.03,
            rms_max_m: 0.025,
        },
        mujoco_until_s: 10.0,
    },
    Expect {
        name: "panda_circle",
        behaviour: Behaviour::Circle {
            last_period_rms_max_m: 0.012,
        },
        mujoco_until_s: 6.0,
    },
    Expect {
        name: "panda_singularity",
        behaviour: Behaviour::Osc {
            det_max: 1e-4,
            diverges: false,
        },
        mujoco_until_s: 2.0,
    },
    Expect {
        name: "panda_singularity_impedance",
        behaviour: Behaviour::Impedance {
            det_min: 1e-4,
            moved_min_m: 0.2,
        },
        mujoco_until_s: 5.0,
    },
    Expect {
        name: "iiwa14_playground",
        behaviour: Behaviour::Playground {
            moved_min_m: 0.14,
            final_error_max_m: 0.03,
            rms_max_m: 0.025,
        },
        mujoco_until_s: 8.0,
    },
    Expect {
        name: "iiwa14_circle",
        behaviour: Behaviour::Circle {
            last_period_rms_max_m: 0.012,
        },
        mujoco_until_s: 6.0,
    },
    Expect {
        name: "iiwa14_singularity",
        behaviour: Behaviour::Osc {
            det_max: 1e-4,
            diverges: true,
        },
        mujoco_until_s: 1.75,
    },
    Expect {
        name: "iiwa14_singularity_impedance",
        behaviour: Behaviour::Impedance {
            det_min: 1e-4,
            moved_min_m: 0.2,
        },
        mujoco_until_s: 5.0,
    },
    Expect {
        name: "xarm7_playground",
        behaviour: Behaviour::Playground {
            moved_min_m: 0.15,
            final_error_max_m: 0.03,
            rms_max_m: 0.025,
        },
        mujoco_until_s: 8.0,
    },
    Expect {
        name: "xarm7_circle",
        behaviour: Behaviour::Circle {
            last_period_rms_max_m: 0.012,
        },
        mujoco_until_s: 6.0,
    },
    Expect {
        name: "xarm7_singularity",
        behaviour: Behaviour::Osc {
            det_max: 1e-4,
            diverges: false,
        },
        mujoco_until_s: 2.5,
    },
    Expect {
        name: "xarm7_singularity_impedance",
        behaviour: Behaviour::Impedance {
            det_min: 1e-4,
            moved_min_m: 0.2,
        },
        mujoco_until_s: 5.0,
    },
    Expect {
        name: "gen3_playground",
        behaviour: Behaviour::Playground {
            // 0.147 m with contacts on: at `home` the shoulder link presses into the base (four contacts 1.2 cm
            // deep, in MuJoCo too), whose friction holds joint 1 back a little
            moved_min_m: 0.14,
            final_error_max_m: 0.04,
            rms_max_m: 0.035,
        },
        mujoco_until_s: 8.0,
    },
    Expect {
        name: "gen3_circle",
        behaviour: Behaviour::Circle {
            last_period_rms_max_m: 0.012,
        },
        mujoco_until_s: 6.0,
    },
    Expect {
        name: "gen3_singularity",
        behaviour: Behaviour::Osc {
            det_max: 1e-3,
            diverges: false,
        },
        mujoco_until_s: 3.2,
    },
    Expect {
        name: "gen3_singularity_impedance",
        behaviour: Behaviour::Impedance {
            det_min: 1e-2,
            moved_min_m: 0.2,
        },
        mujoco_until_s: 5.0,
    },
    Expect {
        name: "aloha_playground",
        behaviour: Behaviour::Playground {
            moved_min_m: 0.1,
            final_error_max_m: 0.045,
            rms_max_m: 0.035,
        },
        mujoco_until_s: 8.0,
    },
    Expect {
        name: "aloha_circle",
        behaviour: Behaviour::Circle {
            last_period_rms_max_m: 0.012,
        },
        mujoco_until_s: 6.0,
    },
    Expect {
        name: "aloha_singularity",
        behaviour: Behaviour::Osc {
            det_max: 1e-4,
            diverges: false,
        },
        mujoco_until_s: 2.5,
    },
    Expect {
        name: "aloha_singularity_impedance",
        behaviour: Behaviour::Impedance {
            det_min: 1e-2,
            moved_min_m: 0.2,
        },
        mujoco_until_s: 5.0,
    },
];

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
fn every_robot_preset_has_its_expectations() {
    let presets: Vec<&str> = ROBOT_PRESETS.iter().map(|(f, _)| f.trim_end_matches(".toml")).collect();
    let expected: Vec<&str> = EXPECT.iter().map(|e| e.name).collect();
    assert_eq!(presets, expected);
    for e in EXPECT {
        let s = Scenario::preset(e.name).expect("preset");
        assert!(e.mujoco_until_s <= s.duration + 1e-12, "{}", e.name);
        assert!((5.0..=10.0).contains(&s.duration), "{}: {} s", e.name, s.duration);
    }
}

/// ‖p − p0‖ at the last row and how far p moved from the first row, per arm (m).
fn final_error_and_travel(rec: &impedance_lab::simulation::Recorder, summary: &Summary) -> Vec<(String, f64, f64)> {
    summary
        .arms
        .iter()
        .map(|(arm, a)| {
            let col = |what: &str, c: &str| rec.column(&format!("{what}.{}.{c}", a.site)).expect("column");
            let last = rec.rows() - 1;
            let mut err = 0.0;
            let mut moved = 0.0;
            for c in ["x", "y", "z"] {
                let (p, p0) = (col("p", c), col("p0", c));
                err += (p[last] - p0[last]).powi(2);
                moved += (p[last] - p[0]).powi(2);
            }
            (arm.clone(), err.sqrt(), moved.sqrt())
        })
        .collect()
}

#[test]
fn robot_presets_run_headless_and_do_what_they_say() {
    // min det(J M⁻¹ Jᵀ) over the arms of each preset, for OSC against impedance (Fig. 7's point)
    let mut min_det = std::collections::BTreeMap::new();
    for e in EXPECT {
        let name = e.name;
        let out = std::env::temp_dir().join(format!("impedance-lab-robot-preset-{name}-{}", std::process::id()));
        let o = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
            .args(["run", name, "--out"])
            .arg(&out)
            .env("IMPEDANCE_LAB_ROBOTS", MENAGERIE)
            .env("IMPEDANCE_LAB_ROBOTS_URL", "http://127.0.0.1:9/")
            .env("RUST_BACKTRACE", "0")
            .output()
            .expect("runs");
        let diverges = matches!(e.behaviour, Behaviour::Osc { diverges: true, .. });
        let want = if diverges { impedance_lab::cli::EXIT_DIVERGED } else { 0 };
        assert_eq!(
            o.status.code(),
            Some(i32::from(want)),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
        assert_eq!(summary["unstable"].is_null(), !diverges, "{name}: {summary}");
        for arm in summary["arms"].as_object().expect("arms").keys() {
            for png in [format!("joints_{arm}.png"), format!("task_{arm}_time.png")] {
                assert!(out.join(&png).is_file(), "{name}: {png}");
            }
        }
        assert!(out.join("det_lambda_inv.png").is_file(), "{name}");
        std::fs::remove_dir_all(&out).ok();

        // the same run in-process, for the behaviour
        let (mut sim, _) = preset_sim(name);
        let (rec, s) = sim.run(10, |_| {});
        let ends = final_error_and_travel(&rec, &s);
        let det = s
            .arms
            .values()
            .map(|a| a.min_det_lambda_inv)
            .fold(f64::INFINITY, f64::min);
        min_det.insert(name, (det, s.unstable.is_some()));
        for (arm, a) in &s.arms {
            let rms = a.task_error.expect("task error").rms;
            let (_, err, moved) = ends.iter().find(|(n, ..)| n == arm).expect("arm");
            let last_period = a.task_error_per_period.last().map_or(f64::NAN, |p| p.rms);
            println!(
                "{name}.{arm}: RMS {rms:.4} m, last period RMS {last_period:.4} m, final error {err:.4} m, moved {moved:.3} m, \
                 min det {:.3e}, max |τ| {:.3e} N·m, diverged at {:?}",
                a.min_det_lambda_inv,
                a.max_abs_torque_nm,
                s.unstable.as_ref().map(|d| d.time_s)
            );
            match e.behaviour {
                Behaviour::Playground {
                    moved_min_m,
                    final_error_max_m,
                    rms_max_m,
                } => assert!(
                    *moved >= moved_min_m && *err <= final_error_max_m && rms <= rms_max_m,
                    "{name}.{arm}: moved {moved:.3} m, final error {err:.4} m, RMS {rms:.4} m"
                ),
                Behaviour::Circle { last_period_rms_max_m } => assert!(
                    last_period <= last_period_rms_max_m,
                    "{name}.{arm}: last period RMS {last_period:.4} m"
                ),
                Behaviour::Osc { det_max, diverges } => {
                    assert_eq!(s.unstable.is_some(), diverges, "{name}");
                    assert!(
                        diverges || a.min_det_lambda_inv <= det_max,
                        "{name}.{arm}: min det {:e}",
                        a.min_det_lambda_inv
                    );
                }
                Behaviour::Impedance { det_min, moved_min_m } => {
                    assert!(s.unstable.is_none(), "{name}");
                    assert!(
                        a.min_det_lambda_inv >= det_min && *moved >= moved_min_m,
                        "{name}.{arm}: min det {:e}, moved {moved:.3} m",
                        a.min_det_lambda_inv
                    );
                }
            }
        }
    }
    // towards the same target OSC drives det(J M⁻¹ Jᵀ) at least 100 times lower than impedance, or diverges
    for (name, (det, diverged)) in &min_det {
        if let Some(robot) = name.strip_suffix("_singularity") {
            let (imp, _) = min_det[format!("{robot}_singularity_impedance").as_str()];
            assert!(
                *diverged || *det * 100.0 <= imp,
                "{name}: OSC {det:e} vs impedance {imp:e}"
            );
        }
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn robot_presets_through_mujoco_match_our_engine() {
    use impedance_lab::mujoco::MujocoSim;
    use impedance_lab::sim::Simulator;
    for e in EXPECT {
        let name = e.name;
        let (mut ours, scene) = preset_sim(name);
        let (mut controls, _) = preset_sim(name);
        let mut mj = MujocoSim::load(&scene, None).expect("MuJoCo loads");
        // contacts on in both engines, except where some collision mesh's hull is not yet MuJoCo's (qhull's
        // merging, issue 20, open: tests/support/hulls.rs): those models run without contacts in both
        if !support::hulls::every_hull_is_mujocos(&mj, &ours.engine.model) {
            mj.disable(MujocoSim::DISABLE_CONTACT);
            ours.engine.model.opt.contact_enabled = false;
            controls.engine.model.opt.contact_enabled = false;
        }
        mj.set_timestep(ours.engine.model.opt.timestep_s);
        for &a in &ours.motorized {
            mj.make_torque_motor(a);
        }
        mj.set_state(0.0, ours.engine.qpos(), ours.engine.qvel());
        let until_steps = (e.mujoco_until_s / ours.engine.model.opt.timestep_s).round() as usize;
        let (mut worst, mut worst_after) = (0.0f64, 0.0f64);
        let mut first_over: Option<f64> = None;
        for k in 0..ours.total_steps() {
            ours.control();
            controls.engine.set_state(mj.time(), mj.qpos(), mj.qvel());
            controls.control();
            mj.set_ctrl(&controls.engine.data.ctrl);
            mj.step();
            ours.integrate();
            if ours.divergence.is_some() {
                break;
            }
            let d = ours
                .engine
                .qpos()
                .iter()
                .zip(mj.qpos())
                .fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
            if k < until_steps {
                worst = worst.max(d);
            } else {
                worst_after = worst_after.max(d);
            }
            if d > MUJOCO_TOL_RAD && first_over.is_none() {
                first_over = Some(ours.time());
            }
        }
        println!(
            "{name}: max |q ours − q MuJoCo| up to {} s = {worst:.3e} rad (after: {worst_after:.3e}; first over \
             {MUJOCO_TOL_RAD:e} at {first_over:?} s)",
            e.mujoco_until_s
        );
        assert!(
            worst <= MUJOCO_TOL_RAD,
            "{name}: {worst:e} rad up to {} s",
            e.mujoco_until_s
        );
    }
}
