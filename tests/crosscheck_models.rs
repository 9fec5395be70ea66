//! Every MJCF file in `../shared/assets/menagerie/` and `../shared/assets/menagerie_models/` that MuJoCo 4.0.1
//! loads on its own loads in our engine and agrees with MuJoCo at 200 seeded random states with random controls —
//! M, qfrc_bias, qfrc_passive, tendon moment arms and actuator forces to 1e-10 relative, constraint forces and
//! qacc to 1e-9 (MuJoCo's solver run to 1e-15), body and site positions and tendon lengths to 1e-12 m — and over
//! a 5 s run with random controls and applied torques follows MuJoCo's trajectory to 1e-6 in every qpos
//! coordinate. A file may
//! only be refused if listed in `NOT_YET` with the feature its message names (a file that loaded and now refuses
//! fails here). MuJoCo's contacts, which this engine does not model, are disabled; joint and tendon friction loss
//! are on in both.
#![cfg(feature = "mujoco")]

mod support;

use support::compare::{max_diff, rel_err};

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, MjcfError, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets");

/// Files MuJoCo loads and we refuse for now, with the words the refusal must contain (relative to `SHARED`).
const NOT_YET: &[(&str, &str)] = &[];

/// Relative tolerance of M, qfrc_bias and qfrc_passive (to the largest entry of MuJoCo's), and of positions (m).
const REL_TOL: f64 = 1e-10;
const POS_TOL_M: f64 = 1e-12;
/// Relative tolerance of the constraint forces and qacc (MuJoCo's solver stops near, not at, the minimiser); the
/// report scales their errors by REL_TOL / SOLVE_TOL so one number is compared with REL_TOL.
const SOLVE_TOL: f64 = 1e-9;
const STATES: usize = 200;
/// Largest difference of any qpos coordinate over the 5 s run (rad, m, quaternion components).
const RUN_TOL: f64 = 1e-6;

/// Every `*.xml` in the two folders' model directories, sorted.
fn corpus() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for top in ["menagerie", "menagerie_models"] {
        let dir = Path::new(SHARED).join(top);
        let models = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for model in models {
            let model = model.expect("directory entry").path();
            if !model.is_dir() {
                continue;
            }
            for f in std::fs::read_dir(&model).expect("model directory") {
                let f = f.expect("directory entry").path();
                if f.extension().is_some_and(|e| e == "xml") {
                    files.push(f);
                }
            }
        }
    }
    files.sort();
    files
}

fn rel_name(path: &Path) -> String {
    path.strip_prefix(SHARED)
        .expect("under SHARED")
        .to_string_lossy()
        .into_owned()
}

/// Controls in the middle `band` of each actuator's ctrlrange (or within ±`band` when unlimited).
fn random_ctrl(ours: &Engine, band: f64, rng: &mut fastrand::Rng) -> Vec<f64> {
    ours.model
        .actuators
        .iter()
        .map(|a| match a.ctrlrange {
            Some((lo, hi)) => 0.5 * (lo + hi) + band * (hi - lo) * (rng.f64() - 0.5),
            None => band * (rng.f64() * 2.0 - 1.0),
        })
        .collect()
}

/// Worst relative error of the dynamics quantities and worst position error over `STATES` random states.
fn compare(ours: &mut Engine, theirs: &mut MujocoSim, seed: u64) -> (f64, f64) {
    let (nq, nv) = (theirs.nq(), theirs.nv());
    assert_eq!((ours.nq(), ours.nv(), ours.nu()), (nq, nv, theirs.nu()), "nq, nv, nu");
    assert_eq!(ours.model.bodies.len(), theirs.model_nbody(), "nbody");
    for b in 1..theirs.model_nbody() {
        assert_eq!(Some(ours.model.bodies[b].name.clone()), theirs.body_name(b), "body {b}");
    }
    assert_eq!(ours.model.sites.len(), theirs.nsite(), "nsite");
    assert_eq!(ours.model.tendons.len(), theirs.ntendon(), "ntendon");
    let joints = theirs.joints();
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let mut ten_theirs = vec![0.0; theirs.ntendon() * nv];
    let (mut worst_rel, mut worst_pos) = (0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (qpos, qvel) = support::states::random_state(&joints, nq, nv, 2.0, &mut rng);
        let ctrl = random_ctrl(ours, 1.0, &mut rng);
        ours.set_ctrl(&ctrl);
        theirs.set_ctrl(&ctrl);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.mass_matrix(&mut m_ours);
        theirs.mass_matrix(&mut m_theirs);
        theirs.ten_moment(&mut ten_theirs);
        for e in [
            rel_err(&m_ours, &m_theirs),
            rel_err(ours.bias(), theirs.bias()),
            rel_err(ours.passive(), theirs.passive()),
            rel_err(&ours.data.ten_moment, &ten_theirs),
            rel_err(&ours.data.actuator_force, theirs.actuator_force()),
        ] {
            worst_rel = worst_rel.max(e);
        }
        // the constraint solve: MuJoCo's iterative solver at its 1e-15 tolerance against our exact one
        for e in [
            rel_err(&ours.data.qfrc_constraint, theirs.qfrc_constraint()),
            rel_err(ours.qacc(), theirs.qacc()),
        ] {
            worst_rel = worst_rel.max(e * REL_TOL / SOLVE_TOL);
        }
        worst_pos = worst_pos.max(max_diff(&ours.data.ten_length, theirs.ten_length()));
        for b in 0..theirs.model_nbody() {
            worst_pos = worst_pos.max(max_diff(&ours.body_pose(b).0, &theirs.body_pose(b).0));
        }
        for s in 0..theirs.nsite() {
            worst_pos = worst_pos.max(max_diff(&ours.site_pose(s).0, &theirs.site_pose(s).0));
        }
    }
    (worst_rel, worst_pos)
}

/// A 5 s run from qpos0 in the model's own integrator: servo setpoints in the middle 60 % of their ranges,
/// redrawn every 0.5 s and moved there linearly over 0.3 s (a jump would saturate the force limits, and a
/// saturated MuJoCo 4 servo loses its implicit damping and chatters in both engines), random applied torques
/// (±0.5) on the jointed DoFs every 0.1 s; free bodies only fall and hang (the scenes' 3 cm boxes, pushed, spin
/// into tumbling where round-off grows to 1e-2 in 5 s); the largest difference of any qpos coordinate.
fn run_5s(ours: &mut Engine, theirs: &mut MujocoSim, seed: u64) -> f64 {
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let q0 = theirs.qpos().to_vec();
    ours.set_state(0.0, &q0, &vec![0.0; nv]);
    theirs.set_state(0.0, &q0, &vec![0.0; nv]);
    let mut rng = fastrand::Rng::with_seed(seed);
    let free: Vec<bool> = (0..nv)
        .map(|d| {
            ours.model
                .joints
                .iter()
                .any(|j| j.kind == impedance_lab::model::JointKind::Free && j.dofs().contains(&d))
        })
        .collect();
    let h = theirs.timestep();
    let steps = (5.0 / h).round() as usize;
    let (every_ctrl, every_frc, ramp) = (
        (0.5 / h).round() as usize,
        (0.1 / h).round() as usize,
        (0.3 / h) as usize,
    );
    let (mut from, mut to) = (vec![0.0; theirs.nu()], random_ctrl(ours, 0.6, &mut rng));
    let mut worst = 0.0f64;
    for k in 0..steps {
        if k % every_ctrl == 0 && k > 0 {
            from = to;
            to = random_ctrl(ours, 0.6, &mut rng);
        }
        let s = ((k % every_ctrl) as f64 / ramp.max(1) as f64).min(1.0);
        let ctrl: Vec<f64> = from.iter().zip(&to).map(|(a, b)| a + (b - a) * s).collect();
        ours.set_ctrl(&ctrl);
        theirs.set_ctrl(&ctrl);
        if k % every_frc == 0 {
            let frc: Vec<f64> = (0..nv)
                .map(|d| if free[d] { 0.0 } else { 0.5 * (rng.f64() * 2.0 - 1.0) })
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
fn every_model_mujoco_loads_loads_and_agrees_or_is_listed() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    let mut compared = 0;
    for (k, path) in corpus().iter().enumerate() {
        let name = rel_name(path);
        let Ok(mut theirs) = MujocoSim::load(path, None) else {
            report.push(format!(
                "{name:<58} MuJoCo refuses it on its own (a fragment, or its meshes are absent)"
            ));
            continue;
        };
        let listed = NOT_YET.iter().find(|(f, _)| *f == name);
        match (load_file(path, &LoadOptions::default()), listed) {
            (Ok(loaded), None) => {
                theirs.set_solver_tolerance(1e-15, 1000);
                let mut ours = Engine::new(loaded.model);
                // contacts on in both engines, except where some collision mesh's hull is not yet MuJoCo's (qhull's
                // merging, issue 20, open: tests/support/hulls.rs): those models run without contacts in both
                if !support::hulls::every_hull_is_mujocos(&theirs, &ours.model) {
                    theirs.disable(MujocoSim::DISABLE_CONTACT);
                    ours.model.opt.contact_enabled = false;
                }
                let (rel, pos) = compare(&mut ours, &mut theirs, 1000 + k as u64);
                let run = run_5s(&mut ours, &mut theirs, 2000 + k as u64);
                report.push(format!(
                    "{name:<58} loads: worst rel {rel:.1e}, pos {pos:.1e} m, 5 s run {run:.1e}"
                ));
                if rel > REL_TOL || pos > POS_TOL_M || run > RUN_TOL || run.is_nan() {
                    failures.push(format!(
                        "{name}: relative error {rel:e}, position error {pos:e} m, 5 s run {run:e}"
                    ));
                }
                compared += 1;
            }
            (Ok(_), Some(_)) => failures.push(format!("{name} loads now: take it off NOT_YET")),
            (Err(e @ MjcfError::Unsupported { .. }), Some((_, words))) => {
                let text = e.to_string();
                report.push(format!("{name:<58} refused: {}", text.lines().next().unwrap_or("")));
                if !text.contains(words) {
                    failures.push(format!("{name}: refused for another reason than {words:?}: {text}"));
                }
            }
            (Err(e), _) => failures.push(format!("{name}: {e}")),
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    for (f, _) in NOT_YET {
        assert!(Path::new(SHARED).join(f).exists(), "NOT_YET names a missing file {f}");
    }
    assert!(compared >= 20, "only {compared} models compared");
}
