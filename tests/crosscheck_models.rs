//! Every MJCF file in `../shared/assets/menagerie/` and `../shared/assets/menagerie_models/` that MuJoCo 4.0.1
//! loads on its own either loads in our engine and agrees with MuJoCo at 200 seeded random states — M,
//! qfrc_bias, qfrc_passive to 1e-10 relative, body and site positions to 1e-12 m — or is refused, and then only
//! as `Unsupported`, only if listed in `NOT_YET` with the feature its message names (the list shrinks as issue
//! 11's features land; a file that loaded and now refuses fails here).
#![cfg(feature = "mujoco")]

mod support;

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
const STATES: usize = 200;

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

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    let d = max_diff(ours, theirs);
    if d == 0.0 {
        0.0
    } else {
        d / max_abs(theirs).max(f64::MIN_POSITIVE)
    }
}

/// Worst relative error of the dynamics quantities and worst position error over `STATES` random states.
fn compare(ours: &mut Engine, theirs: &mut MujocoSim, seed: u64) -> (f64, f64) {
    let (nq, nv) = (theirs.nq(), theirs.nv());
    assert_eq!((ours.nq(), ours.nv()), (nq, nv), "nq, nv");
    assert_eq!(ours.model.bodies.len(), theirs.model_nbody(), "nbody");
    for b in 1..theirs.model_nbody() {
        assert_eq!(Some(ours.model.bodies[b].name.clone()), theirs.body_name(b), "body {b}");
    }
    assert_eq!(ours.model.sites.len(), theirs.nsite(), "nsite");
    let joints = theirs.joints();
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let (mut worst_rel, mut worst_pos) = (0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (qpos, qvel) = support::states::random_state(&joints, nq, nv, 2.0, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.mass_matrix(&mut m_ours);
        theirs.mass_matrix(&mut m_theirs);
        worst_rel = worst_rel
            .max(rel_err(&m_ours, &m_theirs))
            .max(rel_err(ours.bias(), theirs.bias()))
            .max(rel_err(ours.passive(), theirs.passive()));
        for b in 0..theirs.model_nbody() {
            worst_pos = worst_pos.max(max_diff(&ours.body_pose(b).0, &theirs.body_pose(b).0));
        }
        for s in 0..theirs.nsite() {
            worst_pos = worst_pos.max(max_diff(&ours.site_pose(s).0, &theirs.site_pose(s).0));
        }
    }
    (worst_rel, worst_pos)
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
                let mut ours = Engine::new(loaded.model);
                let (rel, pos) = compare(&mut ours, &mut theirs, 1000 + k as u64);
                report.push(format!("{name:<58} loads: worst rel {rel:.1e}, pos {pos:.1e} m"));
                if rel > REL_TOL || pos > POS_TOL_M {
                    failures.push(format!("{name}: relative error {rel:e}, position error {pos:e} m"));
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
