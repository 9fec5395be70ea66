//! Our engine (`dynamics::Engine` on the model from `mjcf::load_file`) reproduces MuJoCo 4.0.1 on the Baxter model:
//! M, bias and passive forces, body/site poses and site Jacobians to 1e-10 relative at random states, a 5 s
//! joint-impedance run to 1e-6 rad, and a run into the right_w1 joint limit to 1e-3 rad.
#![cfg(feature = "mujoco")]

use impedance_lab::Model;
use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::Path;

const XML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml");
const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

/// The 14 arm joints in actuator order (`motor_right_s0` .. `motor_left_w2`).
const ARM_JOINTS: [&str; 14] = [
    "right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2", "left_s0", "left_s1",
    "left_e0", "left_e1", "left_w0", "left_w1", "left_w2",
];

/// Tolerance for the static quantities, relative to the largest absolute entry of MuJoCo's value.
const STATIC_REL_TOL: f64 = 1e-10;

// ---------------------------------------------------------------------------------------------------------------
// Shared helpers (kept here until a second test needs them).

/// Minimum-jerk interpolation from `xi` to `xf` starting at `t0` over `d` seconds: position and velocity.
/// x(t) = xi + (xf − xi)(10 s³ − 15 s⁴ + 6 s⁵), s = (t − t0)/d clamped to [0, 1]; ẋ its time derivative.
fn min_jerk(xi: f64, xf: f64, t0: f64, d: f64, t: f64) -> (f64, f64) {
    let s = ((t - t0) / d).clamp(0.0, 1.0);
    let pos = xi + (xf - xi) * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let vel = if (0.0..1.0).contains(&s) && t >= t0 {
        (xf - xi) * 30.0 * s * s * (1.0 - s) * (1.0 - s) / d
    } else {
        0.0
    };
    (pos, vel)
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, &v| a.max(v.abs()))
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// max |ours − theirs| / max |theirs| (0 when both are exactly zero).
fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    let diff = max_abs_diff(ours, theirs);
    if diff == 0.0 {
        0.0
    } else {
        diff / max_abs(theirs).max(f64::MIN_POSITIVE)
    }
}

/// Both backends on the Baxter model, with index maps from MuJoCo's ids to ours (matched by name).
struct Pair {
    ours: Engine,
    theirs: MujocoSim,
    /// (name, our body id, MuJoCo body id)
    bodies: Vec<(String, usize, usize)>,
    sites: Vec<(String, usize, usize)>,
    /// qpos address of each arm joint in actuator order (the same in both, checked).
    arm_qpos: Vec<usize>,
    arm_dof: Vec<usize>,
}

fn load_pair() -> Pair {
    let loaded = load_file(Path::new(XML), &LoadOptions::default()).expect("our loader reads baxter.xml");
    let model: Model = loaded.model;
    let theirs = MujocoSim::load(Path::new(XML), Some(Path::new(MESHES))).expect("MuJoCo loads baxter.xml");

    assert_eq!(model.nq, theirs.nq(), "nq");
    assert_eq!(model.nv, theirs.nv(), "nv");
    assert_eq!(model.nu(), theirs.nu(), "nu");
    assert_eq!(model.bodies.len(), theirs.model_nbody(), "nbody");
    assert_eq!(model.sites.len(), theirs.nsite(), "nsite");
    assert_eq!(model.joints.len(), theirs.njnt(), "njnt");
    assert_eq!(model.opt.timestep_s, theirs.timestep(), "timestep");
    // State vectors are compared entry by entry: every joint must sit at the same qpos/dof address.
    for j in theirs.joints() {
        let ours = &model.joints[model
            .joint_id(&j.name)
            .unwrap_or_else(|| panic!("joint {} missing", j.name))];
        assert_eq!(
            (ours.qpos_adr, ours.dof),
            (j.qpos_adr, j.dof_adr),
            "addresses of joint {}",
            j.name
        );
        assert_eq!(ours.range, j.range, "range of joint {}", j.name);
    }
    for (k, name) in ARM_JOINTS.iter().enumerate() {
        assert_eq!(
            theirs.actuator_id(&format!("motor_{name}")),
            Some(k),
            "MuJoCo actuator order"
        );
        assert_eq!(
            model.actuator_id(&format!("motor_{name}")),
            Some(k),
            "our actuator order"
        );
    }
    let bodies = (0..theirs.model_nbody())
        .map(|b| {
            let name = theirs
                .body_name(b)
                .unwrap_or_else(|| panic!("MuJoCo body {b} has no name"));
            let ours = model.body_id(&name).unwrap_or_else(|| panic!("body {name} missing"));
            (name, ours, b)
        })
        .collect();
    let sites = (0..theirs.nsite())
        .map(|s| {
            let name = theirs
                .site_name(s)
                .unwrap_or_else(|| panic!("MuJoCo site {s} has no name"));
            let ours = model.site_id(&name).unwrap_or_else(|| panic!("site {name} missing"));
            (name, ours, s)
        })
        .collect();
    let arm_qpos = ARM_JOINTS.iter().map(|n| theirs.joint_qpos_adr(n).unwrap()).collect();
    let arm_dof = ARM_JOINTS.iter().map(|n| theirs.joint_dof_adr(n).unwrap()).collect();
    Pair {
        ours: Engine::new(model),
        theirs,
        bodies,
        sites,
        arm_qpos,
        arm_dof,
    }
}

/// Largest relative error per quantity seen so far.
#[derive(Debug, Default)]
struct StaticErrors {
    mass_matrix: f64,
    bias: f64,
    passive: f64,
    body_pos: f64,
    body_rot: f64,
    site_pos: f64,
    site_rot: f64,
    jac_pos: f64,
    jac_rot: f64,
}

/// All positions and all rotation matrices of a list of poses, concatenated.
fn stack_poses(poses: impl Iterator<Item = ([f64; 3], [f64; 9])>) -> (Vec<f64>, Vec<f64>) {
    let (mut p, mut r) = (Vec::new(), Vec::new());
    for (pos, rot) in poses {
        p.extend_from_slice(&pos);
        r.extend_from_slice(&rot);
    }
    (p, r)
}

/// One step as both backends are driven: `step1`, controls from the state at time t, `step2`.
fn controlled_step(sim: &mut impl Simulator, controller: &impl Fn(f64, &[f64], &[f64]) -> Vec<f64>) {
    sim.step1();
    let ctrl = controller(sim.time(), sim.qpos(), sim.qvel());
    sim.set_ctrl(&ctrl);
    sim.step2();
}

/// Compare the position/velocity-dependent quantities of two simulators in their current states.
/// `bodies`/`sites` map (name, id in `ours`, id in `theirs`); `jac_sites` are the sites whose Jacobians are compared.
fn compare_static(
    ours: &impl Simulator,
    theirs: &impl Simulator,
    bodies: &[(String, usize, usize)],
    sites: &[(String, usize, usize)],
    jac_sites: &[(String, usize, usize)],
    errs: &mut StaticErrors,
) {
    let nv = theirs.nv();
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    ours.mass_matrix(&mut m_ours);
    theirs.mass_matrix(&mut m_theirs);
    errs.mass_matrix = errs.mass_matrix.max(rel_err(&m_ours, &m_theirs));
    errs.bias = errs.bias.max(rel_err(ours.bias(), theirs.bias()));
    errs.passive = errs.passive.max(rel_err(ours.passive(), theirs.passive()));

    let (bp_o, br_o) = stack_poses(bodies.iter().map(|b| ours.body_pose(b.1)));
    let (bp_t, br_t) = stack_poses(bodies.iter().map(|b| theirs.body_pose(b.2)));
    errs.body_pos = errs.body_pos.max(rel_err(&bp_o, &bp_t));
    errs.body_rot = errs.body_rot.max(rel_err(&br_o, &br_t));
    let (sp_o, sr_o) = stack_poses(sites.iter().map(|s| ours.site_pose(s.1)));
    let (sp_t, sr_t) = stack_poses(sites.iter().map(|s| theirs.site_pose(s.2)));
    errs.site_pos = errs.site_pos.max(rel_err(&sp_o, &sp_t));
    errs.site_rot = errs.site_rot.max(rel_err(&sr_o, &sr_t));

    for (_, o, t) in jac_sites {
        let (mut jp_o, mut jr_o) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
        let (mut jp_t, mut jr_t) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
        ours.site_jacobian(*o, &mut jp_o, &mut jr_o);
        theirs.site_jacobian(*t, &mut jp_t, &mut jr_t);
        errs.jac_pos = errs.jac_pos.max(rel_err(&jp_o, &jp_t));
        errs.jac_rot = errs.jac_rot.max(rel_err(&jr_o, &jr_t));
    }
}

/// Run `steps` steps of both simulators from the same start, controls computed by `controller(t, qpos, qvel)`
/// from each simulator's own state after `step1`, then `step2`. Returns the largest |Δqpos| over all steps and
/// coordinates, and asserts it stays within `tol` at every step.
fn compare_runs(
    ours: &mut impl Simulator,
    theirs: &mut impl Simulator,
    qpos0: &[f64],
    steps: usize,
    tol: f64,
    controller: impl Fn(f64, &[f64], &[f64]) -> Vec<f64>,
) -> f64 {
    let qvel0 = vec![0.0; theirs.nv()];
    ours.set_state(0.0, qpos0, &qvel0);
    theirs.set_state(0.0, qpos0, &qvel0);
    let mut max_err = 0.0f64;
    for k in 0..steps {
        controlled_step(ours, &controller);
        controlled_step(theirs, &controller);
        let err = max_abs_diff(ours.qpos(), theirs.qpos());
        max_err = max_err.max(err);
        assert!(
            err <= tol,
            "step {k} (t = {:.3} s): qpos differs by {err:.3e} > {tol:.0e}\nours   {:?}\nMuJoCo {:?}",
            theirs.time(),
            ours.qpos(),
            theirs.qpos()
        );
        assert!((ours.time() - theirs.time()).abs() < 1e-12, "time differs at step {k}");
    }
    max_err
}

// ---------------------------------------------------------------------------------------------------------------

#[test]
fn random_states_match_mujoco() {
    let Pair {
        mut ours,
        mut theirs,
        bodies,
        sites,
        ..
    } = load_pair();
    let jac_sites: Vec<_> = sites
        .iter()
        .filter(|s| s.0 == "right_ee" || s.0 == "left_ee")
        .cloned()
        .collect();
    assert_eq!(jac_sites.len(), 2, "right_ee and left_ee sites");
    let joints = theirs.joints();
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let mut rng = fastrand::Rng::with_seed(0x1A_B0_0B);
    let mut errs = StaticErrors::default();
    const STATES: usize = 1000;
    for _ in 0..STATES {
        let mut qpos = vec![0.0; nq];
        for j in &joints {
            let (lo, hi) = j.range.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
            qpos[j.qpos_adr] = lo + (hi - lo) * rng.f64();
        }
        let qvel: Vec<f64> = (0..nv).map(|_| -2.0 + 4.0 * rng.f64()).collect();
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        compare_static(&ours, &theirs, &bodies, &sites, &jac_sites, &mut errs);
    }
    println!("max relative errors over {STATES} random states (relative to MuJoCo's max |entry|): {errs:#?}");
    let all = [
        ("M", errs.mass_matrix),
        ("bias", errs.bias),
        ("passive", errs.passive),
        ("body pos", errs.body_pos),
        ("body rot", errs.body_rot),
        ("site pos", errs.site_pos),
        ("site rot", errs.site_rot),
        ("site jacp", errs.jac_pos),
        ("site jacr", errs.jac_rot),
    ];
    for (what, e) in all {
        assert!(
            e <= STATIC_REL_TOL,
            "{what}: relative error {e:.3e} > {STATIC_REL_TOL:.0e}"
        );
    }
}

/// Accelerations and joint-limit forces at random states that press limits (q up to 5 % of each range beyond
/// either bound, random velocities and torques). MuJoCo's Newton solver stops at a relative cost improvement of
/// 1e-8 (`opt.tolerance`), so its forces need not be exact to round-off; here they are (~1e-13), and 1e-9 leaves
/// room for that stopping rule.
#[test]
fn constrained_accelerations_match_mujoco() {
    const REL_TOL: f64 = 1e-9;
    let Pair {
        mut ours, mut theirs, ..
    } = load_pair();
    let joints = theirs.joints();
    let (nq, nv, nu) = (theirs.nq(), theirs.nv(), theirs.nu());
    let mut rng = fastrand::Rng::with_seed(0xC0_57_A1);
    let (mut qacc_err, mut frc_err, mut rows) = (0.0f64, 0.0f64, 0usize);
    for _ in 0..500 {
        let mut qpos = vec![0.0; nq];
        for j in &joints {
            let (lo, hi) = j.range.unwrap_or((-3.0, 3.0));
            let w = hi - lo;
            qpos[j.qpos_adr] = lo - 0.05 * w + 1.1 * w * rng.f64();
        }
        let qvel: Vec<f64> = (0..nv).map(|_| -2.0 + 4.0 * rng.f64()).collect();
        let ctrl: Vec<f64> = (0..nu).map(|_| -20.0 + 40.0 * rng.f64()).collect();
        ours.set_ctrl(&ctrl);
        theirs.set_ctrl(&ctrl);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        qacc_err = qacc_err.max(rel_err(ours.qacc(), theirs.qacc()));
        frc_err = frc_err.max(rel_err(&ours.data.qfrc_constraint, theirs.qfrc_constraint()));
        rows += ours.data.efc.n;
        assert_eq!(ours.data.efc.n, theirs.nefc(), "number of limit rows");
    }
    println!(
        "constrained states: {rows} limit rows; max relative error qacc {qacc_err:.3e}, qfrc_constraint {frc_err:.3e}"
    );
    // 19 joints × 2 sides × 4.5 % chance each: about 1.7 rows per state
    assert!(rows > 500, "the states should press many limits, saw {rows} rows");
    assert!(qacc_err <= REL_TOL, "qacc relative error {qacc_err:.3e}");
    assert!(frc_err <= REL_TOL, "qfrc_constraint relative error {frc_err:.3e}");
}

#[test]
fn joint_impedance_min_jerk_run_matches_mujoco() {
    let Pair {
        mut ours,
        mut theirs,
        arm_qpos,
        arm_dof,
        ..
    } = load_pair();
    let q_i = [
        -0.314, 0.1, 1.571, 1.571, 0.393, 1.571, -1.571, // right
        0.314, 0.1, -1.571, 1.571, -0.393, 1.571, 1.571, // left
    ];
    let q_f = [
        -0.105, 0.033, 0.524, 0.524, 0.131, 0.524, -0.524, // right
        0.105, 0.033, -0.524, 0.524, -0.131, 0.524, 0.524, // left
    ];
    let (kq, bq, t0, dur) = (50.0, 10.0, 1.0, 2.0);
    let mut qpos0 = vec![0.0; theirs.nq()];
    for (k, &a) in arm_qpos.iter().enumerate() {
        qpos0[a] = q_i[k];
    }
    let controller = |t: f64, q: &[f64], qd: &[f64]| -> Vec<f64> {
        (0..14)
            .map(|k| {
                let (q0, qd0) = min_jerk(q_i[k], q_f[k], t0, dur, t);
                kq * (q0 - q[arm_qpos[k]]) + bq * (qd0 - qd[arm_dof[k]])
            })
            .collect()
    };
    let steps = (5.0 / theirs.timestep()).round() as usize;
    let err = compare_runs(&mut ours, &mut theirs, &qpos0, steps, 1e-6, controller);
    println!("joint impedance, 5 s ({steps} steps): max |qpos ours − MuJoCo| = {err:.3e} rad");
    // The run did what it should: both arms ended near q_f.
    for (k, &a) in arm_qpos.iter().enumerate() {
        assert!(
            (theirs.qpos()[a] - q_f[k]).abs() < 0.05,
            "joint {} ended at {}",
            ARM_JOINTS[k],
            theirs.qpos()[a]
        );
    }
}

#[test]
fn constant_torque_into_right_w1_limit_matches_mujoco() {
    let Pair {
        mut ours,
        mut theirs,
        arm_qpos,
        ..
    } = load_pair();
    let w1 = ARM_JOINTS.iter().position(|&n| n == "right_w1").unwrap();
    let qpos0 = vec![0.0; theirs.nq()];
    let controller = |_t: f64, _q: &[f64], _qd: &[f64]| -> Vec<f64> {
        let mut u = vec![0.0; 14];
        u[w1] = 2.0;
        u
    };
    let steps = (2.0 / theirs.timestep()).round() as usize;
    let err = compare_runs(&mut ours, &mut theirs, &qpos0, steps, 1e-3, controller);
    let (q_ours, q_theirs) = (ours.qpos()[arm_qpos[w1]], theirs.qpos()[arm_qpos[w1]]);
    println!(
        "right_w1 limit run, 2 s: max |qpos ours − MuJoCo| = {err:.3e} rad; right_w1 ends at {q_ours:.6} (ours), \
         {q_theirs:.6} (MuJoCo)"
    );
    assert!((q_theirs - 2.094).abs() < 0.01, "MuJoCo holds right_w1 at its limit");
}
