//! Actuators (motor, position with kv / dampratio / inheritrange, velocity, general with fixed or affine gain and
//! bias, defaults through class hierarchies, ctrl / force / joint actuator force ranges), gravity compensation
//! (passive and `actuatorgravcomp`) and the `implicitfast` integrator agree with MuJoCo 4.0.1: at 200 seeded random
//! states with random controls, actuator lengths, velocities and forces, qfrc_actuator, qfrc_passive and
//! qfrc_gravcomp ≤ 1e-10 relative; over 5 s of servos tracking random setpoints (Euler and implicitfast), joint
//! positions ≤ 1e-6 of MuJoCo's. Models: tests/data/actuators_arm.xml and Menagerie's iiwa 14, Gen3, Panda and
//! xArm7 without hands (contacts off on both sides; xArm7's joint friction loss on in both).
#![cfg(feature = "mujoco")]

use impedance_lab::Model;
use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_str};
use impedance_lab::model::{BiasKind, GainKind};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

const ARM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/actuators_arm.xml");
const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

/// A model's text with the integrator set, contacts disabled (this engine has none) and the mesh directory made
/// absolute, so MuJoCo can load it from a temporary file.
fn variant(path: &Path, integrator: &str, timestep: Option<f64>) -> String {
    let text = std::fs::read_to_string(path).expect("model file");
    let dir = path.parent().expect("parent").display().to_string();
    let integrator_attr = match timestep {
        Some(h) => format!("integrator=\"{integrator}\" timestep=\"{h:e}\""),
        None => format!("integrator=\"{integrator}\""),
    };
    let mut out = text
        .replace("integrator=\"implicitfast\"", &integrator_attr)
        .replace("meshdir=\"assets\"", &format!("meshdir=\"{dir}/assets\""));
    if !out.contains("contact=\"disable\"") {
        if !out.contains("<option") {
            let at = out.find("<mujoco").expect("<mujoco>");
            let end = at + out[at..].find('>').expect("mujoco tag ends");
            out.insert_str(end + 1, &format!("<option {integrator_attr}/>"));
        }
        let at = out.find("<option").expect("<option>");
        let end = at + out[at..].find('>').expect("option tag ends");
        if out[..end].ends_with('/') {
            out.replace_range(end - 1..end + 1, "><flag contact=\"disable\"/></option>");
        } else {
            out.insert_str(end + 1, "<flag contact=\"disable\"/>");
        }
    }
    out
}

struct Pair {
    model: Model,
    ours: Engine,
    theirs: MujocoSim,
}

/// Our engine and MuJoCo on the same [`variant`] of a model, its text edited first.
fn load_edited_pair(path: &Path, integrator: &str, timestep: Option<f64>, edit: fn(String) -> String) -> Pair {
    let xml = edit(variant(path, integrator, timestep));
    let name = path.file_name().expect("file name").to_string_lossy().into_owned();
    // one file per call: the tests run in parallel and may edit the same model
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = std::env::temp_dir().join(format!(
        "impedance-lab-actuators-{}-{call}-{integrator}-{name}",
        std::process::id()
    ));
    std::fs::write(&tmp, &xml).expect("write temp model");
    let dir = path.parent().expect("parent");
    let model = load_str(&xml, &name, dir, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("our loader: {e}"))
        .model;
    let theirs = MujocoSim::load(&tmp, None).unwrap_or_else(|e| panic!("MuJoCo: {e}"));
    let _ = std::fs::remove_file(&tmp);
    let ours = Engine::new(model.clone());
    assert_eq!(
        (ours.nq(), ours.nv(), ours.nu()),
        (theirs.nq(), theirs.nv(), theirs.nu())
    );
    assert_eq!(theirs.nout(), theirs.nu());
    Pair { model, ours, theirs }
}

/// max |a − b| / max(1, max |b|).
fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    ours.iter().zip(theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

/// Random positions within the joint ranges (±π for unlimited hinges), velocities in ±2, controls spread 30 %
/// beyond each control range (so clamping is exercised) or in ±3 without one.
fn random_state(model: &Model, rng: &mut fastrand::Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.f64();
    let qpos = model
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = j.range.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            u(lo, hi)
        })
        .collect();
    let qvel = (0..model.nv).map(|_| u(-2.0, 2.0)).collect();
    let ctrl = model
        .actuators
        .iter()
        .map(|a| match a.ctrlrange {
            Some((lo, hi)) => u(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo)),
            None => u(-3.0, 3.0),
        })
        .collect();
    (qpos, qvel, ctrl)
}

/// Worst relative errors over 200 random states: (length, velocity, force, qfrc_actuator, qfrc_passive,
/// qfrc_gravcomp, q̇ after one implicitfast step).
fn random_states(path: &Path) -> [f64; 7] {
    random_edited_states(path, |x| x)
}

fn random_edited_states(path: &Path, edit: fn(String) -> String) -> [f64; 7] {
    let Pair {
        model,
        mut ours,
        mut theirs,
    } = load_edited_pair(path, "implicitfast", None, edit);
    let mut rng = fastrand::Rng::with_seed(11);
    let mut worst = [0.0f64; 7];
    let mut clamped_forces = 0;
    for _ in 0..200 {
        let (qpos, qvel, ctrl) = random_state(&model, &mut rng);
        for sim in [&mut ours as &mut dyn Simulator, &mut theirs] {
            sim.set_ctrl(&ctrl);
            sim.set_state(0.0, &qpos, &qvel);
        }
        let d = &ours.data;
        let errs = [
            rel_err(&d.actuator_length, theirs.actuator_length()),
            rel_err(&d.actuator_velocity, theirs.actuator_velocity()),
            rel_err(&d.actuator_force, theirs.actuator_force()),
            rel_err(&d.qfrc_actuator, theirs.qfrc_actuator()),
            rel_err(&d.qfrc_passive, theirs.passive()),
            rel_err(&d.qfrc_gravcomp, theirs.qfrc_gravcomp()),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        // one implicitfast step from here: the actuator velocity derivative, saturated actuators left out
        for sim in [&mut ours as &mut dyn Simulator, &mut theirs] {
            sim.step();
        }
        worst[6] = worst[6].max(rel_err(ours.qvel(), theirs.qvel()));
        let d = &ours.data;
        clamped_forces += model
            .actuators
            .iter()
            .zip(&d.actuator_force)
            .filter(|(a, f)| a.forcerange.is_some_and(|(lo, hi)| **f == lo || **f == hi))
            .count();
    }
    println!(
        "{}: worst relative error over 200 states: length {:.1e}, velocity {:.1e}, force {:.1e}, qfrc_actuator \
         {:.1e}, qfrc_passive {:.1e}, qfrc_gravcomp {:.1e}, qvel after a step {:.1e}; {clamped_forces} forces \
         clamped",
        path.display(),
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4],
        worst[5],
        worst[6]
    );
    for (w, what) in worst.iter().zip([
        "length",
        "velocity",
        "force",
        "qfrc_actuator",
        "qfrc_passive",
        "gravcomp",
    ]) {
        assert!(*w <= 1e-10, "{}: {what} relative error {w:e}", path.display());
    }
    if model.actuators.iter().any(|a| a.forcerange.is_some()) {
        assert!(clamped_forces > 0, "no random state reached a force limit");
    }
    worst
}

/// How a run went: the largest |qpos ours − MuJoCo|, how far the joints travelled, and the step at which the
/// run diverged (both engines at the same step, else the test fails), if it did.
struct Run {
    worst: f64,
    travel: f64,
    diverged_at: Option<usize>,
}

/// 5 s from a perturbed qpos0 under a fixed random control sequence: every 0.5 s a new random target within the
/// middle 60 % of each control range (or of the joint range for servos without one, ±1 else), reached by a
/// cosine blend so that the servos track without saturating their forces (saturated servos lose their implicit
/// damping and chatter on light links, in MuJoCo as here, which makes a run chaotic).
fn run(path: &Path, integrator: &str, timestep: Option<f64>) -> Run {
    let Pair {
        model,
        mut ours,
        mut theirs,
    } = load_edited_pair(path, integrator, timestep, |x| x);
    let mut rng = fastrand::Rng::with_seed(5);
    let q0 = model.qpos0();
    let qpos: Vec<f64> = q0.iter().map(|q| q + 0.05 * (rng.f64() - 0.5)).collect();
    let qvel = vec![0.0; model.nv];
    ours.set_state(0.0, &qpos, &qvel);
    theirs.set_state(0.0, &qpos, &qvel);
    let h = model.opt.timestep_s;
    let steps = (5.0 / h).round() as usize;
    let hold = (0.5 / h).round() as usize;
    let ranges: Vec<(f64, f64)> = model
        .actuators
        .iter()
        .map(|a| {
            a.ctrlrange
                .or(a
                    .joint()
                    .and_then(|j| model.joints[j].range)
                    .map(|(lo, hi)| (a.gear * lo, a.gear * hi)))
                .unwrap_or((-1.0, 1.0))
        })
        .collect();
    let target = |rng: &mut fastrand::Rng| -> Vec<f64> {
        ranges
            .iter()
            .map(|(lo, hi)| 0.5 * (lo + hi) + 0.6 * (hi - lo) * (rng.f64() - 0.5))
            .collect()
    };
    let (mut from, mut to) = (vec![0.0; model.nu()], target(&mut rng));
    for (f, (a, q)) in from.iter_mut().zip(model.actuators.iter().zip(&qpos)) {
        *f = if a.biasprm[1] != 0.0 { a.gear * q } else { 0.0 };
    }
    let mut ctrl = vec![0.0; model.nu()];
    let (mut worst, mut travel) = (0.0f64, 0.0f64);
    for k in 0..steps {
        if k > 0 && k % hold == 0 {
            from = std::mem::replace(&mut to, target(&mut rng));
        }
        let s = (k % hold) as f64 / hold as f64;
        let blend = 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        for ((c, f), t) in ctrl.iter_mut().zip(&from).zip(&to) {
            *c = f + (t - f) * blend;
        }
        for sim in [&mut ours as &mut dyn Simulator, &mut theirs] {
            sim.set_ctrl(&ctrl);
            sim.step();
        }
        let (we, they) = (ours.data.instability.is_some(), theirs.bad_qacc_warnings() > 0);
        assert_eq!(
            we,
            they,
            "{} ({integrator}) step {k}: diverged: ours {we}, MuJoCo {they}",
            path.display()
        );
        if we {
            println!(
                "{} ({integrator}): both engines diverge at step {k} (t = {:.4} s); until then max |qpos ours − \
                 MuJoCo| = {worst:.3e}",
                path.display(),
                k as f64 * h
            );
            return Run {
                worst,
                travel,
                diverged_at: Some(k),
            };
        }
        for ((a, b), q) in ours.qpos().iter().zip(theirs.qpos()).zip(&qpos) {
            worst = worst.max((a - b).abs());
            travel = travel.max((a - q).abs());
        }
    }
    println!(
        "{} ({integrator}, h = {h:e} s), 5 s: max |qpos ours − MuJoCo| = {worst:.3e} (joints travelled up to \
         {travel:.4})",
        path.display()
    );
    Run {
        worst,
        travel,
        diverged_at: None,
    }
}

fn menagerie(rel: &str) -> PathBuf {
    Path::new(MENAGERIE).join(rel)
}

#[test]
fn arm_random_states_match_mujoco() {
    random_states(Path::new(ARM));
}

#[test]
fn iiwa14_random_states_match_mujoco() {
    random_states(&menagerie("kuka_iiwa_14/iiwa14.xml"));
}

/// The iiwa with gravity compensation on its links (as Menagerie's Panda has): 1 on links 1–4, 0.5 on 5–7 with
/// link 6 compensated through its joint's actuator force.
#[test]
fn iiwa14_gravcomp_random_states_match_mujoco() {
    let worst = random_edited_states(&menagerie("kuka_iiwa_14/iiwa14.xml"), |x| {
        let mut x = x;
        for (i, g) in [
            (1, "1"),
            (2, "1"),
            (3, "1"),
            (4, "1"),
            (5, "0.5"),
            (6, "0.5"),
            (7, "0.5"),
        ] {
            let from = format!("<body name=\"link{i}\"");
            assert!(x.contains(&from), "{from}");
            x = x.replacen(&from, &format!("<body gravcomp=\"{g}\" name=\"link{i}\""), 1);
        }
        let j6 = "<joint name=\"joint6\"";
        assert!(x.contains(j6));
        x.replacen(j6, "<joint actuatorgravcomp=\"true\" name=\"joint6\"", 1)
    });
    assert!(worst[5] <= 1e-10);
}

/// The other Menagerie arms: Panda and xArm7 without their tendon-driven hands (xArm7's joints with their friction
/// loss), and the MJX Panda (position shortcuts with a class forcerange, Euler).
#[test]
fn other_menagerie_arms_random_states_match_mujoco() {
    for rel in [
        "franka_emika_panda/panda_nohand.xml",
        "franka_emika_panda/mjx_panda_nohand.xml",
        "ufactory_xarm7/xarm7_nohand.xml",
    ] {
        random_edited_states(&menagerie(rel), |x| x);
    }
}

#[test]
fn gen3_random_states_match_mujoco() {
    random_states(&menagerie("kinova_gen3/gen3.xml"));
}

#[test]
fn servo_runs_match_mujoco() {
    for path in [
        PathBuf::from(ARM),
        menagerie("kuka_iiwa_14/iiwa14.xml"),
        menagerie("kinova_gen3/gen3.xml"),
        menagerie("franka_emika_panda/panda_nohand.xml"),
        menagerie("ufactory_xarm7/xarm7_nohand.xml"),
    ] {
        let arm = path == Path::new(ARM);
        // Euler takes kv explicitly: the Menagerie servos (kv = 50…200 on wrist inertias of 4e-4…9e-4 kg·m²) are
        // stable only below h = 2 I / kv ≈ 9e-6 s, so Euler runs them at 5e-6 s; implicitfast at their 2 ms.
        for (integrator, timestep) in [("Euler", (!arm).then_some(5e-6)), ("implicitfast", None)] {
            let r = run(&path, integrator, timestep);
            assert_eq!(r.diverged_at, None, "{} ({integrator}) diverged", path.display());
            assert!(
                r.worst <= 1e-6,
                "{} ({integrator}): qpos differs by {:e}",
                path.display(),
                r.worst
            );
            assert!(r.travel > 0.1, "{}: the servos barely moved the joints", path.display());
        }
    }
}

/// At its own 2 ms timestep the iiwa's explicit kv makes Euler diverge within steps, in MuJoCo as here, at the
/// same step (that is why Menagerie sets implicitfast).
#[test]
fn iiwa14_euler_diverges_as_in_mujoco() {
    let r = run(&menagerie("kuka_iiwa_14/iiwa14.xml"), "Euler", None);
    assert!(
        r.diverged_at.is_some_and(|k| k < 50),
        "iiwa14 with Euler was expected to diverge"
    );
    assert!(r.worst <= 1e-6, "before diverging, qpos differs by {:e}", r.worst);
}

/// The dampratio servo's kv (compile time, reflected inertia at qpos0) and inheritrange agree with MuJoCo.
#[test]
fn arm_compiled_parameters_match_mujoco() {
    let xml = std::fs::read_to_string(ARM).expect("arm");
    let model = load_str(
        &xml,
        "actuators_arm.xml",
        Path::new(ARM).parent().unwrap(),
        &LoadOptions::default(),
    )
    .expect("loads")
    .model;
    let p2 = &model.actuators[model.actuator_id("p2").expect("p2")];
    // MuJoCo 4.0.1: biasprm[2] = −1.09003327…, ctrlrange ±1.8 (0.9 × the joint's ±2)
    assert!((p2.biasprm[2] - -1.09003327).abs() < 1e-8, "{}", p2.biasprm[2]);
    let (lo, hi) = p2.ctrlrange.expect("inherited range");
    assert!((lo + 1.8).abs() < 1e-15 && (hi - 1.8).abs() < 1e-15, "{lo} {hi}");
    assert_eq!(p2.forcerange, Some((-8.0, 8.0)));
}

/// Actuator defaults compile as MuJoCo 4.0.1 compiles them: shortcuts reset the control model, take kp/kv from the
/// nearest default written with the same shortcut or `general` up the class hierarchy and mechanical attributes
/// from any, `general` takes its class's default as it is, defaults edit one spec in document order, dampratio
/// becomes kv from the reflected inertia, inheritrange, and autolimits' lower < upper rule.
#[test]
fn actuator_defaults_compile_as_in_mujoco() {
    const CASES: [(&str, &str); 19] = [
        (
            "",
            r#"<general joint="j" biastype="affine" gainprm="5" biasprm="0 -3 2"/>
            <general joint="k" gaintype="affine" biastype="affine" gainprm="5" biasprm="0 -5 2"/>"#,
        ),
        ("", r#"<position joint="j" kp="10" kv="2"/>"#),
        (r#"<position kp="10" kv="2"/>"#, r#"<motor joint="j"/>"#),
        (
            r#"<general biasprm="1 2 3" biastype="affine"/>"#,
            r#"<position joint="j" kp="5"/>"#,
        ),
        (r#"<position kv="3"/>"#, r#"<position joint="j" kp="5"/>"#),
        (r#"<position kp="7"/>"#, r#"<general joint="j"/>"#),
        (r#"<position kp="7"/>"#, r#"<velocity joint="j" kv="4"/>"#),
        (r#"<general gainprm="7" biasprm="0 0 -2"/>"#, r#"<velocity joint="j"/>"#),
        (r#"<velocity kv="4"/>"#, r#"<position joint="j"/>"#),
        (
            r#"<default class="A"><position kp="7" kv="1"/><default class="B"><velocity kv="3"/></default></default>"#,
            r#"<position class="B" joint="j"/><general class="B" joint="k"/><position class="A" joint="k"/>"#,
        ),
        (
            r#"<general gaintype="affine" gainprm="1 2 3"/>"#,
            r#"<motor joint="j"/>"#,
        ),
        (
            r#"<position kp="7" ctrlrange="-1 1" forcerange="-2 2" gear="3"/>"#,
            r#"<motor joint="j"/>"#,
        ),
        (
            r#"<position kp="7" ctrlrange="-1 1"/>"#,
            r#"<position joint="j" inheritrange="0.8"/>"#,
        ),
        (
            r#"<position kp="7"/><general gainprm="9"/>"#,
            r#"<position joint="j"/>"#,
        ),
        (
            r#"<general gainprm="9"/><position kp="7"/>"#,
            r#"<position joint="j"/><general joint="k"/>"#,
        ),
        (
            r#"<position kp="7" kv="2"/>"#,
            r#"<position joint="j" dampratio="1"/><position joint="k" dampratio="0.5" gear="2"/>"#,
        ),
        (r#"<general dyntype="filter"/>"#, r#"<position joint="j"/>"#),
        (
            r#"<motor ctrlrange="-1 1"/>"#,
            r#"<general joint="j" gaintype="affine" gainprm="1 0 2" biastype="affine" biasprm="1 2 3"/>"#,
        ),
        (
            "",
            r#"<general joint="j" ctrlrange="1 -1" forcerange="1 1"/><general joint="k" ctrlrange="0 1" forcerange="-1 1"/>"#,
        ),
    ];
    for (i, (defaults, actuators)) in CASES.iter().enumerate() {
        let xml = format!(
            r#"<mujoco><default>{defaults}</default><worldbody><body><joint name="j" range="-1 1"/>
            <geom size=".1" mass="1" pos="0.1 0 0"/><body pos="0 0 1"><joint name="k" axis="1 0 0"/>
            <geom size=".1" mass="2" pos="0 0.2 0"/></body></body></worldbody><actuator>{actuators}</actuator></mujoco>"#
        );
        let tmp = std::env::temp_dir().join(format!(
            "impedance-lab-actuator-defaults-{}-{i}.xml",
            std::process::id()
        ));
        std::fs::write(&tmp, &xml).expect("write");
        let theirs = MujocoSim::load(&tmp, None).unwrap_or_else(|e| panic!("case {i}: MuJoCo: {e}"));
        let _ = std::fs::remove_file(&tmp);
        let p = theirs.actuator_params();
        let model = load_str(&xml, "case.xml", Path::new("."), &LoadOptions::default())
            .unwrap_or_else(|e| panic!("case {i}: {e}"))
            .model;
        assert_eq!(model.nu(), theirs.nu(), "case {i}");
        for (a, act) in model.actuators.iter().enumerate() {
            let what = format!("case {i} ({defaults} | {actuators}), actuator {a}");
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
            for k in 0..10 {
                assert!(
                    close(act.gainprm[k], p.gainprm[10 * a + k]),
                    "{what}: gainprm {:?} vs {:?}",
                    act.gainprm,
                    &p.gainprm[10 * a..10 * a + 10]
                );
                assert!(
                    close(act.biasprm[k], p.biasprm[10 * a + k]),
                    "{what}: biasprm {:?} vs {:?}",
                    act.biasprm,
                    &p.biasprm[10 * a..10 * a + 10]
                );
            }
            let gain = match act.gain {
                GainKind::Fixed => 0,
                GainKind::Affine => 1,
            };
            let bias = match act.bias {
                BiasKind::None => 0,
                BiasKind::Affine => 1,
            };
            assert_eq!(
                (gain, bias, 0),
                (p.gaintype[a], p.biastype[a], p.dyntype[a]),
                "{what}: types"
            );
            assert_eq!(act.gear, p.gear0[a], "{what}: gear");
            assert_eq!(act.ctrlrange.is_some(), p.ctrllimited[a], "{what}: ctrllimited");
            if let Some((lo, hi)) = act.ctrlrange {
                assert!(
                    close(lo, p.ctrlrange[2 * a]) && close(hi, p.ctrlrange[2 * a + 1]),
                    "{what}: ctrlrange"
                );
            }
            assert_eq!(act.forcerange.is_some(), p.forcelimited[a], "{what}: forcelimited");
            if let Some((lo, hi)) = act.forcerange {
                assert_eq!(
                    (lo, hi),
                    (p.forcerange[2 * a], p.forcerange[2 * a + 1]),
                    "{what}: forcerange"
                );
            }
        }
    }
}
