//! A model with no scenario gets a generated playground (`scenario::playground`): on every built-in robot its arms
//! are the ones people name (Panda's 7 joints up to the hand, ALOHA's two 6-joint arms, Baxter's two 7-joint arms
//! and not its head) and the playground follows a dragged target under gravity on each: stable, no divergence,
//! less than half of a 6 cm move of the target left after 4 s.

use impedance_lab::mjcf::{LoadOptions, load_file, load_str};
use impedance_lab::scenario::playground::{find_arms, playground_for};
use impedance_lab::simulation::Simulation;
use std::path::Path;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

fn menagerie(folder: &str) -> impedance_lab::Model {
    load_file(
        &Path::new(MENAGERIE).join(folder).join("scene.xml"),
        &LoadOptions::default(),
    )
    .expect("loads")
    .model
}

fn baxter() -> impedance_lab::Model {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter");
    load_str(
        impedance_lab::scenario::BAXTER_XML,
        "baxter.xml",
        Path::new(dir),
        &LoadOptions::default(),
    )
    .expect("loads")
    .model
}

/// (arm name, its joints' names, the end body's name) per arm.
fn arms_of(model: &impedance_lab::Model) -> Vec<(String, Vec<String>, String)> {
    find_arms(model)
        .into_iter()
        .map(|a| {
            let joints = a.joints.iter().map(|&j| model.joints[j].name.clone()).collect();
            (a.name, joints, model.bodies[a.end_body].name.clone())
        })
        .collect()
}

#[test]
fn the_arms_found_are_the_arms_people_name() {
    let panda = arms_of(&menagerie("franka_emika_panda"));
    assert_eq!(panda.len(), 1, "{panda:?}");
    assert_eq!(panda[0].1, (1..=7).map(|i| format!("joint{i}")).collect::<Vec<_>>());
    assert_eq!(panda[0].2, "hand");

    let iiwa = arms_of(&menagerie("kuka_iiwa_14"));
    assert_eq!(iiwa.len(), 1, "{iiwa:?}");
    assert_eq!(iiwa[0].1.len(), 7);
    assert_eq!(iiwa[0].2, "link7");

    for (folder, n) in [("ufactory_xarm7", 7), ("kinova_gen3", 7)] {
        let arms = arms_of(&menagerie(folder));
        assert_eq!(arms.len(), 1, "{folder}: {arms:?}");
        assert_eq!(arms[0].1.len(), n, "{folder}: {arms:?}");
    }

    let aloha = arms_of(&menagerie("aloha"));
    let names: Vec<&str> = aloha.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["left", "right"], "{aloha:?}");
    assert!(aloha.iter().all(|a| a.1.len() == 6), "{aloha:?}");

    let baxter = arms_of(&baxter());
    let names: Vec<&str> = baxter.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names.len(), 2, "{baxter:?}");
    assert!(names.contains(&"right") && names.contains(&"left"), "{baxter:?}");
    assert!(baxter.iter().all(|a| a.1.len() == 7), "{baxter:?}");
}

/// Runs the generated playground for 4 s with every arm's target held 5 cm above (and 3 cm beside) where its
/// hand starts, as a drag in the app does; the largest final distance of an end effector from its target.
fn reach(model: impedance_lab::Model, label: &str) -> f64 {
    let scenario = playground_for(&model, label).expect("a playground");
    let mut sim = Simulation::with_model(scenario, label, model).expect("builds");
    sim.control();
    for arm in &mut sim.arms {
        let mut target = arm.p0;
        target.p += nalgebra::Vector3::new(0.0, 0.03, 0.05);
        arm.point_override = Some(target);
    }
    let steps = (4.0 / sim.engine.model.opt.timestep_s).round() as usize;
    for _ in 0..steps {
        sim.step();
        assert!(sim.divergence.is_none(), "{label}: {:?}", sim.divergence);
    }
    sim.arms
        .iter()
        .map(|arm| (sim.engine.data.site_xpos[arm.controller.arm.site] - arm.p0.p).norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_generated_playground_follows_a_dragged_target_on_every_robot() {
    // Measured final distances (of the 5.8 cm move): Panda 4.7 mm, iiwa 1.7 mm, Gen3 4.4 mm, xArm7 16 mm (its
    // joints' friction loss of 1 N·m holds it back), Baxter 23 mm (from its straight-armed reference posture,
    // near the elbow's singularity), ALOHA 26 mm (small 6-joint arms whose posture and joint limits resist the
    // full move). The bound: less than half the move remains, and nothing diverged.
    let offset_m = nalgebra::Vector3::new(0.0, 0.03, 0.05).norm();
    let models = [
        "franka_emika_panda",
        "kuka_iiwa_14",
        "ufactory_xarm7",
        "kinova_gen3",
        "aloha",
    ]
    .map(|f| (menagerie(f), f))
    .into_iter()
    .chain([(baxter(), "baxter")]);
    for (model, label) in models {
        let error = reach(model, label);
        eprintln!("{label}: {error:.3e} m");
        assert!(
            error < 0.5 * offset_m,
            "{label}: the hand ends {error:.2e} m from its target"
        );
    }
}

#[test]
fn a_model_whose_step_is_too_long_for_the_controller_gets_a_shorter_one() {
    // Menagerie's iiwa 14 (2 ms, no armature): its light last link under the orientation damper needs less
    let iiwa = menagerie("kuka_iiwa_14");
    let scenario = playground_for(&iiwa, "iiwa").expect("a playground");
    let h = scenario.timestep.expect("a shorter timestep");
    assert!(h < iiwa.opt.timestep_s, "{h}");
    // Panda's armature keeps its own step
    let panda = menagerie("franka_emika_panda");
    assert_eq!(playground_for(&panda, "panda").expect("a playground").timestep, None);
}
