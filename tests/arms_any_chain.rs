//! An arm is any chain of hinge/slide joints of any model: found from its end effector (site or body) by walking
//! to the root or listed by name, started from a model keyframe, its servos turned into torque motors while the
//! scenario drives it, gravity compensated exactly by the `gravity` term (a Menagerie arm holds its posture to
//! 1e-9 rad, and sags without it), recorded under typed columns named after the model's joints; through MuJoCo
//! 4.0.1 (the same servos turned into motors there) a Panda scenario follows our engine to 1e-6 rad.

mod support;

use impedance_lab::control::TermKind;
use impedance_lab::scenario::Scenario;
use impedance_lab::simulation::{ArmId, Column, Recorder, Simulation, SimulationError};
use std::path::Path;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

fn sim(toml: &str) -> Result<Simulation, SimulationError> {
    let scenario = Scenario::from_toml(toml, "test.toml").expect("scenario parses");
    Simulation::new(scenario, "test.toml", Path::new(MENAGERIE))
}

/// Gravity compensation and a soft joint spring about the keyframe. (The damping is low: Menagerie's iiwa has
/// no armature and relies on its servos' implicit damping, which the torque motors do not have; an explicit
/// damper beyond B h / I ≈ 2 on its light last link is unstable at h = 2 ms.)
fn hold(model: &str, end_effector: &str, gravity: bool) -> String {
    format!(
        r#"
name = "hold"
model = "{model}"
duration = 2.0
keyframe = "home"
[arms.arm]
{end_effector}
[[arms.arm.terms]]
kind = "gravity"
enabled = {gravity}
[[arms.arm.terms]]
kind = "joint"
stiffness = 5.0
damping = 0.02
target = {{ kind = "initial" }}
"#
    )
}

/// Largest |q − q(0)| of the arm's joints over a run.
fn drift(sim: &mut Simulation) -> f64 {
    let arm = sim.arms[0].controller.arm.clone();
    let q0: Vec<f64> = arm.qpos.iter().map(|&a| sim.engine.data.qpos[a]).collect();
    let mut worst = 0.0f64;
    for _ in 0..sim.total_steps() {
        sim.step();
        for (k, &a) in arm.qpos.iter().enumerate() {
            worst = worst.max((sim.engine.data.qpos[a] - q0[k]).abs());
        }
    }
    assert!(sim.divergence.is_none(), "{:?}", sim.divergence);
    worst
}

#[test]
fn iiwa_found_from_its_site_holds_under_gravity_compensation() {
    let mut s = sim(&hold("kuka_iiwa_14/scene.xml", r#"site = "attachment_site""#, true)).expect("builds");
    let model = s.engine.model.clone();
    let arm = s.arms[0].controller.arm.clone();
    let names: Vec<&str> = arm.joints.iter().map(|&j| model.joints[j].name.as_str()).collect();
    assert_eq!(
        names,
        ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"]
    );
    // the seven position servos are torque motors now, and the run starts at the keyframe
    assert_eq!(s.motorized.len(), 7);
    assert!(
        s.motorized
            .iter()
            .all(|&a| model.actuators[a].bias == impedance_lab::model::BiasKind::None)
    );
    // the keyframe writes -1.5708 for joint4 (not −π/2)
    let home = "-1.5708".parse::<f64>().unwrap();
    assert!((s.engine.data.qpos[arm.qpos[3]] - home).abs() < 1e-12);
    // the gravity term is g(q): the bias at rest
    s.control();
    let g: Vec<f64> = arm.dofs.iter().map(|&d| s.engine.data.qfrc_bias[d]).collect();
    let tau = s.arms[0].controller.term(TermKind::Gravity);
    for (a, b) in tau.iter().zip(&g) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "gravity term {a} vs bias {b}"
        );
    }
    assert!(g.iter().any(|x| x.abs() > 10.0), "gravity matters here: {g:?}");
    let mut s = sim(&hold("kuka_iiwa_14/scene.xml", r#"site = "attachment_site""#, true)).expect("builds");
    let held = drift(&mut s);
    assert!(held < 1e-9, "compensated: drift {held:e} rad");
    let mut s = sim(&hold("kuka_iiwa_14/scene.xml", r#"site = "attachment_site""#, false)).expect("builds");
    let sagged = drift(&mut s);
    assert!(sagged > 1e-2, "uncompensated the arm sags: {sagged:e} rad");
}

#[test]
fn panda_from_its_hand_body_keeps_its_gripper_servo_and_records_typed_columns() {
    let toml = hold(
        "franka_emika_panda/scene.xml",
        r#"body = "hand"
point = [0.0, 0.0, 0.1034]"#,
        true,
    );
    let mut s = sim(&toml).expect("builds");
    let model = s.engine.model.clone();
    let arm = s.arms[0].controller.arm.clone();
    assert_eq!(arm.n(), 7);
    assert_eq!(model.sites[arm.site].name, "arm_ee");
    // the tendon-driven gripper's actuator is not the arm's: it keeps its servo and the keyframe's control
    let gripper = model.actuator_id("actuator8").expect("gripper actuator");
    assert!(!s.motorized.contains(&gripper));
    s.control();
    assert_eq!(s.engine.data.ctrl[gripper], 255.0);
    let held = drift(&mut s);
    assert!(held < 1e-6, "compensated: drift {held:e} rad");
    // columns: typed ids, named after the model's joints
    let rec = Recorder::new(&s);
    let k3 = Column::TermTorque {
        arm: ArmId(0),
        term: TermKind::Gravity,
        k: 3,
    };
    assert_eq!(Recorder::name_of(&s, k3), "tau_term.arm.gravity.joint4");
    assert!(rec.index_of(k3).is_ok());
    let missing = Column::TermTorque {
        arm: ArmId(0),
        term: TermKind::Position,
        k: 0,
    };
    assert!(rec.index_of(missing).is_err(), "no position term, no column");
    assert!(rec.columns.contains(&"q0.joint7".to_string()));
}

#[test]
fn arm_errors_name_the_field() {
    let err = |toml: &str| sim(toml).err().map(|e| e.to_string()).unwrap_or_default();
    let base = |arm: &str| {
        format!(
            "name = \"e\"\nmodel = \"kuka_iiwa_14/scene.xml\"\nduration = 0.01\n{arm}\n[[arms.a.terms]]\nkind = \"gravity\"\n"
        )
    };
    let e = err(&base("[arms.a]\nsite = \"attachment_site\"\ninitial_q = [0.0, 0.1]"));
    assert!(e.contains("arms.a.initial_q") && e.contains("needs 7 values"), "{e}");
    let e = err(&base("[arms.a]\nsite = \"attachment_site\"\nkeyframe = \"away\""));
    assert!(
        e.contains("arms.a.keyframe") && e.contains("no keyframe `away`") && e.contains("`home`"),
        "{e}"
    );
    let e = err(&base("[arms.a]\nsite = \"nowhere\""));
    assert!(e.contains("no site `nowhere`"), "{e}");
    let e = err(&base("[arms.a]\nbody = \"link9\""));
    assert!(e.contains("arms.a.body") && e.contains("no body `link9`"), "{e}");
    let e = err(&base(
        "[arms.a]\njoints = [\"joint1\", \"joint1\"]\nsite = \"attachment_site\"",
    ));
    assert!(e.contains("`joint1` is listed twice"), "{e}");
    // two arms may not share a joint
    let two = "name = \"e\"\nmodel = \"kuka_iiwa_14/scene.xml\"\nduration = 0.01\n[arms.a]\nsite = \"attachment_site\"\n\
               [arms.b]\njoints = [\"joint6\", \"joint7\"]\nsite = \"attachment_site\"\n";
    let e = err(two);
    assert!(e.contains("arms.b") && e.contains("`joint6` belongs to arm `a`"), "{e}");
    // an arm's name must be usable in column names and URLs
    let bad = Scenario::from_toml("name = \"e\"\nduration = 1.0\n[arms.\"a b\"]\nsite = \"x\"\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(bad.contains("arms.a b") && bad.contains("ASCII letters"), "{bad}");
}

#[cfg(feature = "mujoco")]
#[test]
fn panda_scenario_through_mujoco_matches_our_engine() {
    use impedance_lab::mujoco::MujocoSim;
    use impedance_lab::sim::Simulator;
    let toml = r#"
name = "panda_move"
model = "franka_emika_panda/scene.xml"
duration = 3.0
keyframe = "home"
[arms.arm]
body = "hand"
point = [0.0, 0.0, 0.1034]
[[arms.arm.terms]]
kind = "gravity"
[[arms.arm.terms]]
kind = "joint"
stiffness = 10.0
damping = 2.0
target = { kind = "initial" }
[[arms.arm.terms]]
kind = "position"
stiffness = 300.0
damping = 30.0
target = { kind = "min_jerk", end_offset = [0.0, 0.15, -0.1], t0 = 0.5, duration = 1.5 }
[[arms.arm.terms]]
kind = "orientation"
stiffness = 20.0
damping = 2.0
target = { kind = "initial" }
"#;
    let mut ours = sim(toml).expect("builds");
    let mut controls = sim(toml).expect("builds");
    let mut mj = MujocoSim::load(&Path::new(MENAGERIE).join("franka_emika_panda/scene.xml"), None).expect("loads");
    // contacts on in both engines, except where some collision mesh's hull is not yet MuJoCo's (qhull's
    // merging, issue 20, open: tests/support/hulls.rs): those models run without contacts in both
    if !support::hulls::every_hull_is_mujocos(&mj, &ours.engine.model) {
        mj.disable(MujocoSim::DISABLE_CONTACT);
        ours.engine.model.opt.contact_enabled = false;
        controls.engine.model.opt.contact_enabled = false;
    }
    for &a in &ours.motorized {
        mj.make_torque_motor(a);
    }
    mj.set_state(0.0, ours.engine.qpos(), ours.engine.qvel());
    let mut worst = 0.0f64;
    let mut travel = 0.0f64;
    let start = ours.engine.data.site_xpos[ours.arms[0].controller.arm.site];
    for _ in 0..ours.total_steps() {
        ours.control();
        controls.engine.set_state(mj.time(), mj.qpos(), mj.qvel());
        controls.control();
        mj.set_ctrl(&controls.engine.data.ctrl);
        mj.step();
        ours.integrate();
        travel = travel.max((ours.arms[0].controller.diagnostics.p - start).norm());
        for (a, b) in ours.engine.qpos().iter().zip(mj.qpos()) {
            worst = worst.max((a - b).abs());
        }
    }
    println!("panda through MuJoCo: max |q ours − q MuJoCo| = {worst:.3e} rad, hand travelled {travel:.3} m");
    assert!(travel > 0.1, "the hand moves: {travel}");
    assert!(worst <= 1e-6, "{worst:e}");
}
