//! Free and ball joints (quaternion positions, nq ≠ nv) as MuJoCo 4.0.1 simulates them: at 200 random states
//! (unit quaternions, random velocities) M, qfrc_bias, qfrc_passive and qacc to 1e-10 relative, body and site
//! positions to 1e-12 m; over 5 s with gravity (Euler and RK4) a free-flying box and a ball-hinge-ball pendulum
//! follow MuJoCo's trajectory to 1e-6 in every qpos coordinate.
#![cfg(feature = "mujoco")]

mod support;

use support::compare::{max_diff, rel_err};

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

const XML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/free_ball.xml");

/// The model file with `integrator` set, written beside the temp dir (MuJoCo reads a file).
fn with_integrator(dir: &Path, integrator: &str) -> PathBuf {
    let text = std::fs::read_to_string(XML).expect("read the model");
    let text = text.replace(
        "<option timestep=\"0.001\"",
        &format!("<option integrator=\"{integrator}\" timestep=\"0.001\""),
    );
    let path = dir.join(format!("free_ball_{integrator}.xml"));
    std::fs::write(&path, text).expect("write the model");
    path
}

fn load(path: &Path) -> (Engine, MujocoSim) {
    let loaded = load_file(path, &LoadOptions::default()).expect("our loader reads it");
    let theirs = MujocoSim::load(path, None).expect("MuJoCo loads it");
    (Engine::new(loaded.model), theirs)
}

/// A random state: unit quaternions uniform on the sphere, hinge angles in ±π, free positions within ±1 m,
/// velocities within ±3.
fn random_state(sim: &MujocoSim, rng: &mut fastrand::Rng) -> (Vec<f64>, Vec<f64>) {
    support::states::random_state(&sim.joints(), sim.nq(), sim.nv(), 3.0, rng)
}

#[test]
fn layout_matches_mujoco() {
    let (ours, theirs) = load(Path::new(XML));
    assert_eq!((ours.nq(), ours.nv()), (16, 13));
    assert_eq!((theirs.nq(), theirs.nv()), (16, 13));
    for (j, t) in ours.model.joints.iter().zip(theirs.joints()) {
        assert_eq!(j.name, t.name);
        assert_eq!((j.qpos_adr, j.dof), (t.qpos_adr, t.dof_adr), "{}", j.name);
    }
    // qpos0: the free body's authored pose (normalised quaternion), identity quaternions for ball joints
    assert!(
        max_diff(ours.qpos(), theirs.qpos()) < 1e-15,
        "{:?} vs {:?}",
        ours.qpos(),
        theirs.qpos()
    );
}

#[test]
fn dynamics_match_mujoco_at_random_states() {
    let (mut ours, mut theirs) = load(Path::new(XML));
    let nv = theirs.nv();
    let mut rng = fastrand::Rng::with_seed(5);
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let (mut worst_rel, mut worst_pos) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let (qpos, qvel) = random_state(&theirs, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.mass_matrix(&mut m_ours);
        theirs.mass_matrix(&mut m_theirs);
        for (what, e) in [
            ("M", rel_err(&m_ours, &m_theirs)),
            ("bias", rel_err(ours.bias(), theirs.bias())),
            ("passive", rel_err(ours.passive(), theirs.passive())),
            ("qacc", rel_err(ours.qacc(), theirs.qacc())),
        ] {
            assert!(e <= 1e-10, "{what}: relative error {e:e}");
            worst_rel = worst_rel.max(e);
        }
        for b in 0..theirs.model_nbody() {
            worst_pos = worst_pos.max(max_diff(&ours.body_pose(b).0, &theirs.body_pose(b).0));
            worst_pos = worst_pos.max(max_diff(&ours.body_pose(b).1, &theirs.body_pose(b).1));
        }
        for s in 0..theirs.nsite() {
            worst_pos = worst_pos.max(max_diff(&ours.site_pose(s).0, &theirs.site_pose(s).0));
        }
    }
    eprintln!("200 states: worst relative error {worst_rel:.2e}, worst pose error {worst_pos:.2e}");
    assert!(worst_pos <= 1e-12, "pose error {worst_pos:e}");
}

#[test]
fn five_second_flight_and_swing_match_mujoco() {
    let dir = tempfile::tempdir().expect("temp dir");
    for integrator in ["Euler", "RK4"] {
        let (mut ours, mut theirs) = load(&with_integrator(dir.path(), integrator));
        // start moving: the box tumbles and flies, the pendulum swings
        let mut rng = fastrand::Rng::with_seed(9);
        let qvel: Vec<f64> = (0..theirs.nv()).map(|_| rng.f64() * 4.0 - 2.0).collect();
        let qpos = theirs.qpos().to_vec();
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        let steps = (5.0 / theirs.timestep()).round() as usize;
        let mut worst = 0.0f64;
        for _ in 0..steps {
            ours.step();
            theirs.step();
            worst = worst.max(max_diff(ours.qpos(), theirs.qpos()));
        }
        assert!((ours.time() - 5.0).abs() < 1e-9);
        // the box fell about ½ g t² = 122 m: the run did move
        assert!(ours.qpos()[2] < -100.0, "box z {}", ours.qpos()[2]);
        eprintln!("{integrator}: worst qpos difference over 5 s {worst:.2e}");
        assert!(worst <= 1e-6, "{integrator}: qpos differs from MuJoCo's by {worst:e}");
    }
}

/// Ball joints in their cones: at random states (many beyond the 25° and 40° limits) the constraint forces and
/// qacc equal MuJoCo's (its solver run to 1e-15), and a 5 s swing into the limits follows MuJoCo's to 1e-6.
#[test]
fn ball_joint_limits_match_mujoco() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ball_limit.xml");
    let (mut ours, mut theirs) = load(&path);
    theirs.set_solver_tolerance(1e-15, 1000);
    let mut rng = fastrand::Rng::with_seed(21);
    let mut active = 0;
    for _ in 0..200 {
        let (qpos, qvel) = random_state(&theirs, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        active += ours.data.efc.n;
        assert_eq!(ours.data.efc.n, theirs.nefc(), "rows");
        let e = rel_err(ours.qacc(), theirs.qacc());
        assert!(e <= 1e-9, "qacc: relative error {e:e}");
        let e = rel_err(&ours.data.qfrc_constraint, theirs.qfrc_constraint());
        assert!(e <= 1e-9, "qfrc_constraint: relative error {e:e}");
    }
    assert!(
        active > 100,
        "the states should violate the cones often, saw {active} rows"
    );
    // released 10° beyond both cones, at rest: it springs back and swings against them
    let tilt = |deg: f64| {
        let h = 0.5 * deg.to_radians();
        [h.cos(), h.sin() * 0.6, h.sin() * 0.8, 0.0]
    };
    let mut qpos = theirs.qpos().to_vec();
    qpos[0..4].copy_from_slice(&tilt(35.0));
    qpos[4..8].copy_from_slice(&tilt(50.0));
    let qvel = vec![0.0; theirs.nv()];
    ours.set_state(0.0, &qpos, &qvel);
    theirs.set_state(0.0, &qpos, &qvel);
    let mut worst = 0.0f64;
    let mut limited_steps = 0;
    for _ in 0..5000 {
        ours.step();
        theirs.step();
        limited_steps += usize::from(ours.data.efc.n > 0);
        worst = worst.max(max_diff(ours.qpos(), theirs.qpos()));
    }
    eprintln!("ball limits: worst qpos difference over 5 s {worst:.2e}, {limited_steps} steps with a limit row");
    assert!(limited_steps > 100, "the swing should press the cones");
    assert!(worst <= 1e-6, "qpos differs from MuJoCo's by {worst:e}");
}
