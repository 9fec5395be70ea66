//! Contact scenes for `benches/step.rs` (`cargo bench --bench step --features mujoco`): ours against MuJoCo per
//! step in one run, both with contacts on, the same XML, the same controls, from the same state after the same
//! warm-up (so the contacts are made): resting primitives, ten stacked boxes, the Panda pressing its hand on a
//! table (servos driving it down), and the Robotiq 2F-85 closing on its hanging box. Before timing, each scene
//! checks that the two engines have the same number of contacts and states within 1e-6 after the warm-up (the
//! box stack, chaotic, within 1e-3; the elliptic grasp within 1e-4, MuJoCo's solver at its default tolerance):
//! like against like.

use criterion::Criterion;
use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

const MANIFEST: &str = env!("CARGO_MANIFEST_DIR");

/// The Panda's scene with a table under its hand: written beside a copy of the Menagerie folder (the scene's
/// `meshdir` is relative to the main file) in a temporary directory.
fn panda_press_scene() -> Option<PathBuf> {
    let src = Path::new(MANIFEST).join("../shared/assets/menagerie_models/franka_emika_panda");
    if !src.exists() {
        return None;
    }
    let dir = std::env::temp_dir().join(format!("impedance-lab-bench-panda-{}", std::process::id()));
    copy_dir(&src, &dir).ok()?;
    let scene = dir.join("press.xml");
    std::fs::write(
        &scene,
        r#"<mujoco model="panda press">
  <include file="panda.xml"/>
  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane"/>
    <body name="table" pos="0.55 0 0.2">
      <geom name="table" type="box" size="0.25 0.3 0.2"/>
    </body>
  </worldbody>
</mujoco>
"#,
    )
    .ok()?;
    Some(scene)
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)?;
        }
    }
    Ok(())
}

/// One scene: its file, the controls held, the warm-up and the agreement required after it.
struct Scene {
    name: &'static str,
    path: PathBuf,
    ctrl: Vec<f64>,
    warm_up_steps: usize,
    /// The agreement with MuJoCo required after the warm-up (checked with `--features mujoco`).
    #[cfg_attr(not(feature = "mujoco"), allow(dead_code))]
    tolerance: f64,
}

fn scenes() -> Vec<Scene> {
    let mut v = vec![
        Scene {
            name: "resting_primitives",
            path: Path::new(MANIFEST).join("tests/data/contact/resting.xml"),
            ctrl: vec![],
            warm_up_steps: 500,
            tolerance: 1e-6,
        },
        Scene {
            name: "box_stack_10",
            path: Path::new(MANIFEST).join("tests/data/contact/box_stack.xml"),
            ctrl: vec![],
            warm_up_steps: 500,
            tolerance: 1e-3,
        },
    ];
    if let Some(path) = panda_press_scene() {
        // the home posture with the shoulder and elbow bent further, so the hand presses down on the table
        v.push(Scene {
            name: "panda_press_table",
            path,
            ctrl: vec![0.0, 0.6, 0.0, -1.9, 0.0, 2.4, 0.785, 0.0],
            warm_up_steps: 1000,
            tolerance: 1e-6,
        });
    }
    let grasp = Path::new(MANIFEST).join("../shared/assets/menagerie_models/robotiq_2f85/scene.xml");
    if grasp.exists() {
        v.push(Scene {
            name: "grasp_2f85",
            path: grasp,
            ctrl: vec![255.0],
            warm_up_steps: 1000,
            // elliptic cones: MuJoCo's Newton at its default tolerance (1e-8), ours exact
            tolerance: 1e-4,
        });
    }
    v
}

pub fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("contact");
    for scene in scenes().into_iter().filter(|s| super::wanted(s.name)) {
        let loaded = load_file(&scene.path, &LoadOptions::default()).expect("our loader reads the scene");
        let mut ours = Engine::new(loaded.model);
        ours.set_ctrl(&scene.ctrl);
        #[cfg(feature = "mujoco")]
        let mut mj = {
            let mut mj = impedance_lab::mujoco::MujocoSim::load(&scene.path, None).expect("MuJoCo loads the scene");
            mj.set_ctrl(&scene.ctrl);
            mj
        };
        for _ in 0..scene.warm_up_steps {
            ours.step();
            #[cfg(feature = "mujoco")]
            mj.step();
        }
        assert_eq!(ours.data.instability, None, "{}: our run is stable", scene.name);
        #[cfg(feature = "mujoco")]
        {
            let dev = ours
                .qpos()
                .iter()
                .zip(mj.qpos())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let (n_ours, n_mj) = (ours.data.collisions.contacts().len(), mj.ncon());
            eprintln!(
                "contact/{}: after {} steps {n_ours} contacts (MuJoCo {n_mj}), qpos within {dev:e}",
                scene.name, scene.warm_up_steps
            );
            assert!(dev <= scene.tolerance, "{}: the two runs differ by {dev:e}", scene.name);
            assert_eq!(n_ours, n_mj, "{}: contacts", scene.name);
            assert!(n_ours > 0, "{}: the scene is in contact", scene.name);
        }
        g.bench_function(format!("ours/{}", scene.name), |b| b.iter(|| ours.step()));
        #[cfg(feature = "mujoco")]
        g.bench_function(format!("mujoco/{}", scene.name), |b| b.iter(|| mj.step()));
    }
    g.finish();
}
