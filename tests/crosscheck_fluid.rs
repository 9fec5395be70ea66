//! MuJoCo's inertia-box fluid model — viscous and quadratic (density) drag in a wind — agrees with MuJoCo 4.0.1:
//! qfrc_passive to 1e-10 relative at 200 seeded random states of a hinge-slide-ball chain and a free body, and
//! 5 s runs with random applied torques follow MuJoCo's trajectory to 1e-6 in every qpos coordinate with Euler
//! and with implicitfast (whose velocity derivative includes the fluid drag's, MuJoCo `mjd_inertiaBoxFluid`).
#![cfg(feature = "mujoco")]

mod support;

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::Integrator;
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::Path;
use support::compare::rel_err;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fluid/fluid.xml");
const REL_TOL: f64 = 1e-10;
const RUN_TOL: f64 = 1e-6;

fn engines(integrator: Integrator) -> (Engine, MujocoSim) {
    let path = Path::new(FILE);
    let mut loaded = load_file(path, &LoadOptions::default()).expect("loads");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    loaded.model.opt.integrator = integrator;
    let mut theirs = MujocoSim::load(path, None).expect("MuJoCo loads it");
    if integrator == Integrator::Euler {
        theirs.use_euler();
    }
    (Engine::new(loaded.model), theirs)
}

#[test]
fn fluid_passive_forces_match_mujoco() {
    let (mut ours, mut theirs) = engines(Integrator::ImplicitFast);
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let joints = theirs.joints();
    let mut rng = fastrand::Rng::with_seed(7);
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for _ in 0..200 {
        let (qpos, qvel) = support::states::random_state(&joints, nq, nv, 3.0, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        worst = worst.max(rel_err(ours.passive(), theirs.passive()));
        largest = largest.max(support::compare::max_abs(theirs.passive()));
    }
    eprintln!("qfrc_passive: worst relative error {worst:.1e} (largest entry {largest:.2} N·m) over 200 states");
    assert!(
        largest > 1.0,
        "the fluid forces are too small to test anything: {largest}"
    );
    assert!(worst <= REL_TOL, "qfrc_passive relative error {worst:e}");
}

/// 5 s from a moving start with random applied torques (±0.3) on the chain every 0.1 s; the largest difference
/// of any qpos coordinate.
fn run_5s(integrator: Integrator) -> f64 {
    let (mut ours, mut theirs) = engines(integrator);
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let q0 = theirs.qpos().to_vec();
    let v0: Vec<f64> = (0..nv)
        .map(|d| [1.0, -0.5, 2.0, -1.0, 0.5, 0.3, -0.2, 0.1, 1.5, -2.0, 1.0, 0.7][d])
        .collect();
    ours.set_state(0.0, &q0, &v0);
    theirs.set_state(0.0, &q0, &v0);
    let mut rng = fastrand::Rng::with_seed(99);
    let h = theirs.timestep();
    let (steps, every) = ((5.0 / h).round() as usize, (0.1 / h).round() as usize);
    let mut worst = 0.0f64;
    for k in 0..steps {
        if k % every == 0 {
            let frc: Vec<f64> = (0..nv)
                .map(|d| if d < 5 { 0.3 * (rng.f64() * 2.0 - 1.0) } else { 0.0 })
                .collect();
            ours.data.qfrc_applied.copy_from_slice(&frc);
            theirs.qfrc_applied_mut().copy_from_slice(&frc);
        }
        ours.step();
        theirs.step();
        for i in 0..nq {
            worst = worst.max((ours.qpos()[i] - theirs.qpos()[i]).abs());
        }
    }
    worst
}

#[test]
fn fluid_runs_follow_mujoco_euler_and_implicitfast() {
    let euler = run_5s(Integrator::Euler);
    let implicit = run_5s(Integrator::ImplicitFast);
    eprintln!("5 s run, largest qpos difference: Euler {euler:.1e}, implicitfast {implicit:.1e}");
    assert!(euler <= RUN_TOL, "Euler run differs by {euler:e}");
    assert!(implicit <= RUN_TOL, "implicitfast run differs by {implicit:e}");
}
