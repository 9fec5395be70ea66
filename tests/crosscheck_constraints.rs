//! Fixed tendons, equality constraints (joint with polycoef, tendon, connect, weld), joint/tendon limits and
//! joint/tendon friction loss agree with MuJoCo 4.0.1: the load-time constants, and at ≥ 200 seeded random
//! states per model tendon lengths and moment arms, qfrc_passive, every constraint row's residual, regulariser, reference acceleration and force,
//! qfrc_constraint and qacc; 5 s runs under random joint torques follow MuJoCo's joint trajectories.
//! MuJoCo's solver is run with `opt.tolerance` = 1e-15 and 1000 iterations, so both sides return the exact
//! minimiser of the same convex problem and the forces agree to round-off.
#![cfg(feature = "mujoco")]

mod support;

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

/// Static and per-state quantities: relative to the largest entry of MuJoCo's value.
const REL_TOL: f64 = 1e-10;
/// Constraint forces, qfrc_constraint and qacc, relative (MuJoCo's Newton solver at tolerance 1e-15).
const FORCE_REL_TOL: f64 = 1e-9;
/// Joint trajectories over 5 s (rad or m).
const TRAJ_TOL: f64 = 1e-6;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/constraints")
        .join(name)
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, &v| a.max(v.abs()))
}

/// max |ours − theirs| / max |theirs| (absolute when MuJoCo's value is below 1).
fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "lengths differ");
    let diff = ours.iter().zip(theirs).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / max_abs(theirs).max(1.0)
}

struct Pair {
    ours: Engine,
    theirs: MujocoSim,
}

fn load_pair(path: &Path) -> Pair {
    let loaded = load_file(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    let mut theirs = MujocoSim::load(path, None).expect("MuJoCo loads the model");
    theirs.set_solver_tolerance(1e-15, 1000);
    let ours = Engine::new(loaded.model);
    assert_eq!(ours.model.nv, theirs.nv(), "nv");
    assert_eq!(ours.model.tendons.len(), theirs.ntendon(), "ntendon");
    assert_eq!(ours.model.equalities.len(), theirs.neq(), "neq");
    Pair { ours, theirs }
}

/// The constants MuJoCo computes at load: dof/body/tendon invweight0, tendon length0 and spring lengths, and the
/// equality frames of eq_data (connect anchor on body2, weld anchor on body1 and relative quaternion).
fn check_constants(p: &Pair) {
    let m = &p.ours.model;
    let e = rel_err(&m.dof_invweight0, p.theirs.dof_invweight0());
    let (ours, theirs) = (&m.dof_invweight0, p.theirs.dof_invweight0());
    assert!(e <= REL_TOL, "dof_invweight0 {e:e}: {ours:?} vs {theirs:?}");
    let biw: Vec<f64> = m.body_invweight0.iter().flatten().copied().collect();
    let e = rel_err(&biw, p.theirs.body_invweight0());
    assert!(
        e <= REL_TOL,
        "body_invweight0 {e:e}: {biw:?} vs {:?}",
        p.theirs.body_invweight0()
    );
    let l0: Vec<f64> = m.tendons.iter().map(|t| t.length0).collect();
    let iw: Vec<f64> = m.tendons.iter().map(|t| t.invweight0).collect();
    let ls: Vec<f64> = m
        .tendons
        .iter()
        .flat_map(|t| [t.springlength.0, t.springlength.1])
        .collect();
    assert!(rel_err(&l0, p.theirs.tendon_length0()) <= REL_TOL, "tendon_length0");
    assert!(
        rel_err(&iw, p.theirs.tendon_invweight0()) <= REL_TOL,
        "tendon_invweight0"
    );
    assert!(
        rel_err(&ls, p.theirs.tendon_lengthspring()) <= REL_TOL,
        "tendon_lengthspring"
    );
    use impedance_lab::model::EqualityKind as K;
    for (i, eq) in m.equalities.iter().enumerate() {
        let d = &p.theirs.eq_data()[12 * i..12 * i + 12];
        let ours: Vec<f64> = match &eq.kind {
            K::Connect { anchor1, anchor2, .. } => {
                vec![anchor1.x, anchor1.y, anchor1.z, anchor2.x, anchor2.y, anchor2.z]
            }
            K::Weld {
                anchor1,
                anchor2,
                relquat,
                torquescale,
                ..
            } => {
                let mut v = vec![anchor2.x, anchor2.y, anchor2.z, anchor1.x, anchor1.y, anchor1.z];
                v.extend_from_slice(relquat);
                v.push(*torquescale);
                v
            }
            K::Joint { polycoef, .. } | K::Tendon { polycoef, .. } => polycoef.to_vec(),
            K::ConnectSites { .. } => vec![],
            K::WeldSites { torquescale, .. } => {
                assert_eq!(d[10], *torquescale, "site weld torquescale");
                vec![]
            }
        };
        let e = rel_err(&ours, &d[..ours.len()]);
        assert!(e <= REL_TOL, "eq_data of equality {i}: {ours:?} vs {d:?}");
    }
}

/// Per-state comparison at `states` random states; returns (rows seen, max force error).
fn check_states(p: &mut Pair, seed: u64, states: usize) -> (usize, f64) {
    let (nq, nv, nt) = (p.theirs.nq(), p.theirs.nv(), p.theirs.ntendon());
    let joints = p.theirs.joints();
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut rows = 0;
    let (mut worst_frc, mut worst_static) = (0.0f64, 0.0f64);
    let mut moment = vec![0.0; nt * nv];
    for _ in 0..states {
        let mut qpos = vec![0.0; nq];
        for j in &joints {
            let (lo, hi) = j.range.unwrap_or((-1.0, 1.0));
            let w = hi - lo;
            qpos[j.qpos_adr] = lo - 0.1 * w + 1.2 * w * rng.f64();
        }
        let qvel: Vec<f64> = (0..nv).map(|_| -2.0 + 4.0 * rng.f64()).collect();
        let frc: Vec<f64> = (0..nv).map(|_| -3.0 + 6.0 * rng.f64()).collect();
        p.ours.data.qfrc_applied.copy_from_slice(&frc);
        p.theirs.qfrc_applied_mut().copy_from_slice(&frc);
        p.ours.set_state(0.0, &qpos, &qvel);
        p.theirs.set_state(0.0, &qpos, &qvel);
        let d = &p.ours.data;
        p.theirs.ten_moment(&mut moment);
        let statics = [
            ("ten_length", rel_err(&d.ten_length, p.theirs.ten_length())),
            ("ten_velocity", rel_err(&d.ten_velocity, p.theirs.ten_velocity())),
            ("ten_moment", rel_err(&d.ten_moment, &moment)),
            ("qfrc_passive", rel_err(p.ours.passive(), p.theirs.passive())),
        ];
        for (what, e) in statics {
            assert!(e <= REL_TOL, "{what}: relative error {e:e}");
            worst_static = worst_static.max(e);
        }
        let n = d.efc.n;
        assert_eq!(n, p.theirs.nefc(), "number of constraint rows");
        rows += n;
        let l = &d.efc;
        for (what, ours, theirs) in [
            ("efc_pos", &l.pos[..n], p.theirs.efc_pos()),
            ("efc_R", &l.r[..n], p.theirs.efc_r()),
            ("efc_aref", &l.aref[..n], p.theirs.efc_aref()),
        ] {
            let e = rel_err(ours, theirs);
            assert!(
                e <= REL_TOL,
                "{what}: relative error {e:e}\nours   {ours:?}\ntheirs {theirs:?}"
            );
        }
        for (what, ours, theirs) in [
            ("efc_force", &l.force[..n], p.theirs.efc_force()),
            ("qfrc_constraint", &d.qfrc_constraint[..], p.theirs.qfrc_constraint()),
            ("qacc", &d.qacc[..], p.theirs.qacc()),
        ] {
            let e = rel_err(ours, theirs);
            assert!(
                e <= FORCE_REL_TOL,
                "{what}: relative error {e:e}\nours   {ours:?}\ntheirs {theirs:?}"
            );
            worst_frc = worst_frc.max(e);
        }
        assert!(l.converged, "pivoting did not converge");
    }
    println!("  {states} states: {rows} rows; worst static {worst_static:.2e}, worst force/qacc {worst_frc:.2e}");
    (rows, worst_frc)
}

/// 5 s under piecewise-constant random joint torques (changed every 0.1 s): max |q_ours − q_MuJoCo|.
fn run_5s(p: &mut Pair, seed: u64, torque: f64) -> f64 {
    let (nq, nv) = (p.theirs.nq(), p.theirs.nv());
    let q0 = p.theirs.qpos().to_vec();
    p.ours.set_state(0.0, &q0, &vec![0.0; nv]);
    p.theirs.set_state(0.0, &q0, &vec![0.0; nv]);
    let mut rng = fastrand::Rng::with_seed(seed);
    let steps = (5.0 / p.theirs.timestep()).round() as usize;
    let mut worst = 0.0f64;
    for k in 0..steps {
        if k % 50 == 0 {
            let frc: Vec<f64> = (0..nv).map(|_| torque * (2.0 * rng.f64() - 1.0)).collect();
            p.ours.data.qfrc_applied.copy_from_slice(&frc);
            p.theirs.qfrc_applied_mut().copy_from_slice(&frc);
        }
        p.ours.step();
        p.theirs.step();
        for i in 0..nq {
            worst = worst.max((p.ours.qpos()[i] - p.theirs.qpos()[i]).abs());
        }
    }
    println!("  5 s run: max joint deviation {worst:.2e}");
    worst
}

fn full_check(file: &str, seed: u64, min_rows: usize, torque: f64) {
    println!("{file}");
    let mut p = load_pair(&data(file));
    check_constants(&p);
    let (rows, _) = check_states(&mut p, seed, 250);
    assert!(
        rows >= min_rows,
        "{file}: expected at least {min_rows} constraint rows, saw {rows}"
    );
    let dev = run_5s(&mut p, seed + 1, torque);
    assert!(dev <= TRAJ_TOL, "{file}: 5 s trajectory deviates by {dev:e}");
    // the same under RK4 (every stage runs the whole forward dynamics, constraints included)
    p.ours.model.opt.integrator = impedance_lab::model::Integrator::Rk4;
    p.theirs.use_rk4();
    let dev = run_5s(&mut p, seed + 2, torque);
    assert!(dev <= TRAJ_TOL, "{file}: 5 s RK4 trajectory deviates by {dev:e}");
}

#[test]
fn tendon_limits_springs_and_joint_limits_match_mujoco() {
    full_check("tendon_pair.xml", 11, 200, 2.0);
}

#[test]
fn joint_and_tendon_equalities_match_mujoco() {
    full_check("joint_equality.xml", 12, 750, 2.0);
}

/// Dry friction on joints and a tendon (box-bounded rows) with a limit and an equality in the same solve.
#[test]
fn friction_loss_matches_mujoco() {
    full_check("friction.xml", 15, 1000, 3.0);
}

#[test]
fn four_bar_connect_matches_mujoco() {
    full_check("fourbar.xml", 13, 1500, 2.0);
}

#[test]
fn welds_match_mujoco() {
    full_check("weld.xml", 14, 4500, 1.0);
}

// ---------------------------------------------------------------------------------------------------------------
// The real grippers, with their servos (`general` actuators holding ctrl = 0, the gripper's on its tendon) and
// the files' own implicitfast integrator; MuJoCo's contacts are disabled (not modelled here), joint and tendon
// friction loss are on in both. M, bias, joint and tendon passive forces, tendon kinematics, actuator forces and the equality
// + limit rows must agree.

fn menagerie(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/assets/menagerie_models")
        .join(rel)
}

fn gripper_check(rel: &str, seed: u64, min_rows: usize, torque: f64) {
    gripper_check_with(rel, seed, min_rows, torque, true)
}

/// [`gripper_check`]; `run_contacts` false runs the 5 s trajectory without contacts in both engines (a scene whose
/// contacts are chaotic: a free cube tumbling onto the floor; `tests/crosscheck_contacts.rs` states its horizon).
fn gripper_check_with(rel: &str, seed: u64, min_rows: usize, torque: f64, run_contacts: bool) {
    println!("{rel}");
    let mut p = load_pair(&menagerie(rel));
    // contacts on in both engines, except where some collision mesh's hull is not yet MuJoCo's (qhull's
    // merging, issue 20, open: tests/support/hulls.rs): those models run without contacts in both
    if !support::hulls::every_hull_is_mujocos(&p.theirs, &p.ours.model) {
        p.theirs.disable(MujocoSim::DISABLE_CONTACT);
        p.ours.model.opt.contact_enabled = false;
    }
    for (j, info) in p.theirs.joints().iter().enumerate() {
        assert_eq!(p.ours.model.joints[j].name, info.name, "joint order");
    }
    check_constants(&p);
    let (rows, _) = check_states(&mut p, seed, 250);
    assert!(
        rows >= min_rows,
        "{rel}: expected at least {min_rows} constraint rows, saw {rows}"
    );
    if !run_contacts {
        p.theirs.disable(MujocoSim::DISABLE_CONTACT);
        p.ours.model.opt.contact_enabled = false;
    }
    if !run_contacts {
        p.theirs.disable(MujocoSim::DISABLE_CONTACT);
        p.ours.model.opt.contact_enabled = false;
    }
    let dev = run_5s(&mut p, seed + 1, torque);
    assert!(dev <= TRAJ_TOL, "{rel}: 5 s trajectory deviates by {dev:e}");
}

#[test]
fn panda_hand_matches_mujoco() {
    gripper_check("franka_emika_panda/hand.xml", 21, 250, 1.0);
}

#[test]
fn panda_matches_mujoco() {
    gripper_check("franka_emika_panda/panda.xml", 22, 250, 2.0);
}

#[test]
fn xarm7_matches_mujoco() {
    gripper_check("ufactory_xarm7/xarm7.xml", 23, 750, 2.0);
}

/// The 2F-85's closed four-bar linkages (two connects and a joint equality) and its tendon actuator; its
/// silicone pads take their mass from their meshes (no `<inertial>`), which the loader now reads.
#[test]
fn robotiq_2f85_matches_mujoco() {
    gripper_check("robotiq_2f85/2f85.xml", 24, 1750, 0.5);
}

/// ALOHA: two arms through `<include>`d actuators, each gripper's fingers tied by a joint equality (polycoef).
#[test]
fn aloha_matches_mujoco() {
    gripper_check("aloha/aloha.xml", 25, 100, 1.0);
}

/// The Panda beside a free-floating cube (`mjx_single_cube.xml`): implicitfast's own 6×6 solve of a standalone
/// free body (MuJoCo 4's `mjd_freeMhat`, with the gyroscopic derivative) while the cube tumbles and falls.
#[test]
fn panda_with_a_free_cube_matches_mujoco() {
    // 0.05 N / N·m: the 3 cm, 96 g cube spins up to ~100 rad/s (1 N·m would spin it to thousands)
    gripper_check_with("franka_emika_panda/mjx_single_cube.xml", 26, 50, 0.05, false);
}

/// The 2F-85 scene: a free box hanging from a site by a limited spatial tendon (range 0 – 2 cm), in a fluid of
/// viscosity 0.1 (MuJoCo's inertia-box drag), beside the gripper's closed linkages.
#[test]
fn robotiq_scene_with_a_hanging_box_matches_mujoco() {
    gripper_check("robotiq_2f85/scene.xml", 27, 100, 0.05);
}
