//! Every preset, with the physics stepped by MuJoCo 4.0.1 instead of our engine (the controls computed by our
//! controller code from MuJoCo's state), follows our engine's run to ≤ 1e-6 rad up to the first joint-limit
//! contact, and to ≤ 1e-4 rad after it (MuJoCo's Newton solver stops at a relative cost improvement of 1e-8 while
//! ours solves the limit problem exactly; the difference collects in the light passive fingers over 10 s runs),
//! until operational space control diverges.
#![cfg(feature = "mujoco")]

use impedance_lab::mujoco::MujocoSim;
use impedance_lab::scenario::PRESETS;
use impedance_lab::sim::Simulator;
use impedance_lab::simulation::Simulation;
use std::path::Path;

const XML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml");
const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

#[test]
fn presets_through_mujoco_match_our_engine_until_the_first_limit_contact() {
    for (file, _) in PRESETS {
        let name = file.trim_end_matches(".toml");
        let mut ours = Simulation::preset(name).expect("preset");
        // the controller side of the MuJoCo run: our controllers, fed MuJoCo's state each step
        let mut controls = Simulation::preset(name).expect("preset");
        let mut mj = MujocoSim::load(Path::new(XML), Some(Path::new(MESHES))).expect("MuJoCo loads");
        mj.set_state(0.0, ours.engine.qpos(), ours.engine.qvel());
        let (mut worst, mut worst_after, mut steps, mut contact_at) = (0.0f64, 0.0f64, 0usize, None);
        for _ in 0..ours.total_steps() {
            ours.control();
            controls.engine.set_state(mj.time(), mj.qpos(), mj.qvel());
            controls.control();
            if contact_at.is_none() && (ours.engine.data.efc.n > 0 || controls.engine.data.efc.n > 0) {
                contact_at = Some(ours.time());
            }
            mj.step1();
            mj.set_ctrl(&controls.engine.data.ctrl);
            mj.step2();
            ours.integrate();
            if ours.divergence.is_some() || ours.time() > 1.8 && name == "fig7_osc" {
                // past ~1.8 s OSC is blowing up (torques 1e5 N·m and more): both runs diverge, not comparably
                break;
            }
            steps += 1;
            let err = ours
                .engine
                .qpos()
                .iter()
                .zip(mj.qpos())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let tol = if contact_at.is_none() {
                worst = worst.max(err);
                1e-6
            } else {
                worst_after = worst_after.max(err);
                1e-4
            };
            assert!(
                err <= tol,
                "{name}: step {steps} (t = {:.3} s): |Δq| = {err:.3e} > {tol:.0e}",
                ours.time()
            );
        }
        println!(
            "{name}: {steps} steps; max |q ours − q MuJoCo| {worst:.3e} rad before the first limit contact (at {}), \
             {worst_after:.3e} rad after",
            contact_at.map_or("none".into(), |t| format!("{t:.3} s"))
        );
        assert!(steps >= 1800, "{name}: only {steps} steps compared");
    }
}
