//! Model features the Baxter model does not exercise match MuJoCo 4.0.1 step by step: joint damping (implicit in
//! Euler), armature, springs with springref, joint `ref`, off-origin anchors, skewed axes, slides, gravity, motors
//! with gear and ctrlrange, and the RK4 integrator.
#![cfg(feature = "mujoco")]

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_str};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;

/// A two-branch tree; `{integrator}` is filled in per test.
const XML: &str = r#"
<mujoco model="features">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0.3 -0.2 -9.81" integrator="{integrator}"/>
  <default>
    <joint damping="0.4" armature="0.01"/>
  </default>
  <worldbody>
    <body name="base" pos="0 0 1" quat="0.9 0.1 0.2 0.3">
      <joint name="j0" type="hinge" axis="0 0 1" pos="0.01 0.02 0"/>
      <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03"/>
      <body name="a1" pos="0.2 0 0" euler="0.3 0.2 0.1">
        <joint name="j1" type="hinge" axis="0 1 0.2" pos="0 0 0.05" range="-0.5 0.5" stiffness="2" springref="0.3"/>
        <inertial pos="0.1 0.01 0" mass="1.2" diaginertia="0.01 0.02 0.015" quat="0.8 0 0.6 0"/>
        <body name="a2" pos="0.2 0 0">
          <joint name="j2" type="slide" axis="1 0.2 0" range="-0.05 0.05" ref="0.01"/>
          <joint name="j3" type="hinge" axis="1 0 0" damping="1.5"/>
          <inertial pos="0.05 0 0" mass="0.5" fullinertia="0.002 0.003 0.004 0.0001 0 0.0002"/>
          <site name="tip" pos="0.1 0 0"/>
        </body>
      </body>
      <body name="b1" pos="0 0.2 0" quat="0.7071068 0.7071068 0 0">
        <joint name="j4" type="hinge" axis="0 0 1" range="-1 1"/>
        <geom type="box" size="0.05 0.02 0.1" pos="0 0 0.1" mass="0.7"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" gear="2"/>
    <motor name="m4" joint="j4" gear="1" ctrlrange="-0.5 0.5"/>
  </actuator>
</mujoco>
"#;

/// Run both engines 1 s from a moving start with motor inputs and return the largest qpos difference.
fn max_difference(integrator: &str) -> f64 {
    let xml = XML.replace("{integrator}", integrator);
    let dir = std::env::temp_dir().join(format!("impedance-lab-features-{integrator}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("features.xml");
    std::fs::write(&path, &xml).expect("write temp model");
    let model = load_str(&xml, "features.xml", &dir, &LoadOptions::default())
        .expect("our loader")
        .model;
    let mut ours = Engine::new(model.clone());
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the model");
    assert_eq!(
        (ours.nq(), ours.nv(), ours.nu()),
        (theirs.nq(), theirs.nv(), theirs.nu())
    );
    let qpos: Vec<f64> = (0..model.nq).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
    let qvel: Vec<f64> = (0..model.nv).map(|i| 0.8 * (i as f64 * 1.7).cos()).collect();
    ours.set_state(0.0, &qpos, &qvel);
    theirs.set_state(0.0, &qpos, &qvel);
    let mut worst: f64 = 0.0;
    let mut travel: f64 = 0.0;
    for k in 0..500 {
        let t = k as f64 * 0.002;
        // the second control exceeds its ctrlrange half the time
        let ctrl = [0.3 * (5.0 * t).sin(), 0.9 * (3.0 * t).cos()];
        for sim in [&mut ours as &mut dyn Simulator, &mut theirs] {
            sim.set_ctrl(&ctrl);
            sim.step();
        }
        for (a, b) in ours.qpos().iter().zip(theirs.qpos()) {
            worst = worst.max((a - b).abs());
        }
        for (a, q0) in ours.qpos().iter().zip(&qpos) {
            travel = travel.max((a - q0).abs());
        }
    }
    // the comparison means something only if the model really moves
    assert!(travel > 0.1, "the model barely moved: {travel}");
    let _ = std::fs::remove_dir_all(&dir);
    worst
}

#[test]
fn euler_with_damping_armature_springs_and_slides_matches_mujoco() {
    let err = max_difference("Euler");
    println!("Euler feature model, 1 s: max |qpos ours − MuJoCo| = {err:.3e}");
    assert!(err < 1e-9, "max qpos difference {err}");
}

#[test]
fn rk4_matches_mujoco() {
    let err = max_difference("RK4");
    println!("RK4 feature model, 1 s: max |qpos ours − MuJoCo| = {err:.3e}");
    assert!(err < 1e-9, "max qpos difference {err}");
}
