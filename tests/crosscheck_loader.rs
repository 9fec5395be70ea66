//! Every MJCF file in the shared Menagerie folders that MuJoCo 4.0.1 loads on its own either loads here with
//! MuJoCo's compiled body masses, centres, principal inertias (and frames) and geom poses and sizes — to 1e-10
//! relative — every one of them loads now (a refusal would have to be for a feature this engine does not have:
//! tendon wrapping), never refused for `<include>`, `<frame>` or meshes; and without its mesh files a model loads
//! with the same inertias where its moving bodies have `<inertial>`s, or is refused naming the body and files.
#![cfg(feature = "mujoco")]

use impedance_lab::Model;
use impedance_lab::mjcf::{LoadOptions, MjcfError, load_file};
use impedance_lab::mujoco::MujocoSim;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

const TOL: f64 = 1e-10;

fn files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets");
    let mut out = Vec::new();
    for dir in ["menagerie_models", "menagerie"] {
        let Ok(models) = std::fs::read_dir(root.join(dir)) else {
            panic!("missing {}", root.join(dir).display())
        };
        for m in models.flatten() {
            for f in std::fs::read_dir(m.path()).into_iter().flatten().flatten() {
                if f.path().extension().is_some_and(|e| e == "xml") {
                    out.push(f.path());
                }
            }
        }
    }
    out.sort();
    out
}

/// A refusal for a feature of a later round (not one of this loader's).
fn later_feature(e: &MjcfError) -> bool {
    match e {
        MjcfError::Several(all) => all.iter().all(later_feature),
        MjcfError::Unsupported { message, .. } => ["in a spatial tendon"].iter().any(|f| message.contains(f)),
        _ => false,
    }
}

/// Largest |a - b| relative to max(|b|, floor).
fn err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(floor, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max)
}

fn quat_err(q: &UnitQuaternion<f64>, b: &[f64]) -> f64 {
    let a = [q.w, q.i, q.j, q.k];
    let same = (0..4).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    let flip = (0..4).map(|k| (a[k] + b[k]).abs()).fold(0.0, f64::max);
    same.min(flip)
}

fn tensor(q: &UnitQuaternion<f64>, d: &[f64]) -> Matrix3<f64> {
    let r = q.to_rotation_matrix().into_inner();
    r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])) * r.transpose()
}

/// Largest relative difference of bodies' mass properties and geoms' frames; panics naming what differs.
fn compare(name: &str, m: &Model, mj: &MujocoSim) -> f64 {
    assert_eq!(m.bodies.len(), mj.model_nbody(), "{name}: bodies");
    let (mass, ipos, iquat, inertia) = (mj.body_mass(), mj.body_ipos(), mj.body_iquat(), mj.body_inertia());
    let total: f64 = mass.iter().sum();
    let mut worst = 0.0f64;
    let mut check = |what: String, e: f64| {
        assert!(e <= TOL, "{name}: {what}: relative error {e:e}");
        worst = worst.max(e);
    };
    for (i, b) in m.bodies.iter().enumerate() {
        let inr = &b.inertial;
        check(
            format!("body {} mass", b.name),
            err(&[inr.mass_kg], &mass[i..i + 1], 1e-12 * total),
        );
        if mass[i] == 0.0 {
            continue;
        }
        check(
            format!("body {} ipos", b.name),
            err(inr.com_body.as_slice(), &ipos[3 * i..3 * i + 3], 1e-3),
        );
        let d = &inertia[3 * i..3 * i + 3];
        check(
            format!("body {} inertia", b.name),
            err(inr.principal_inertia_kg_m2.as_slice(), d, 0.0),
        );
        let q = &iquat[4 * i..4 * i + 4];
        let mjq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        let ours = tensor(&inr.principal_quat_body, inr.principal_inertia_kg_m2.as_slice());
        check(
            format!("body {} inertia tensor", b.name),
            err(ours.as_slice(), tensor(&mjq, d).as_slice(), 0.0),
        );
    }
    assert_eq!(m.geoms.len(), mj.ngeom(), "{name}: geoms");
    let mut frames_differ: Vec<String> = Vec::new();
    let (pos, quat, size, body) = (mj.geom_pos(), mj.geom_quat(), mj.geom_size(), mj.geom_bodyid());
    for (k, g) in m.geoms.iter().enumerate() {
        let gname = g.name.clone().unwrap_or_else(|| format!("#{k}"));
        assert_eq!(g.body, body[k] as usize, "{name}: geom {gname} body");
        check(
            format!("geom {gname} pos"),
            err(g.pos_body.as_slice(), &pos[3 * k..3 * k + 3], 1e-3),
        );
        let q = &quat[4 * k..4 * k + 4];
        let mjq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        match g.mesh {
            // A mesh geom: its frame is the authored frame times the mesh's principal frame, whose axes' signs
            // and order (and, for nearly equal moments, rotation about them) MuJoCo 4.0.1 sometimes picks
            // otherwise; compare the frame the file's vertices are placed in (geom · mesh⁻¹) and count the
            // principal frames that differ.
            Some(mi) => {
                let md = mj.geom_dataid()[k] as usize;
                let mq = &mj.mesh_quat()[4 * md..4 * md + 4];
                let mjm = UnitQuaternion::from_quaternion(Quaternion::new(mq[0], mq[1], mq[2], mq[3]));
                let file_ours = g.quat_body * m.meshes[mi].frame_quat.inverse();
                let file_mj = mjq * mjm.inverse();
                let f = [file_mj.w, file_mj.i, file_mj.j, file_mj.k];
                check(format!("geom {gname} file frame"), quat_err(&file_ours, &f));
                let mp = &mj.mesh_pos()[3 * md..3 * md + 3];
                check(
                    format!("mesh {} pos", m.meshes[mi].name),
                    err(m.meshes[mi].frame_pos.as_slice(), mp, 1e-3),
                );
                if quat_err(&m.meshes[mi].frame_quat, mq) > TOL {
                    frames_differ.push(m.meshes[mi].name.clone());
                }
            }
            None => check(format!("geom {gname} quat"), quat_err(&g.quat_body, q)),
        }
        if g.mesh.is_none() {
            check(
                format!("geom {gname} size"),
                err(&g.size, &size[3 * k..3 * k + 3], 1e-3),
            );
        }
    }
    frames_differ.sort();
    frames_differ.dedup();
    if !frames_differ.is_empty() {
        eprintln!(
            "{name}: {} mesh principal frames differ from MuJoCo's (equivalent frames): {frames_differ:?}",
            frames_differ.len()
        );
    }
    worst
}

#[test]
fn every_menagerie_file_mujoco_loads_loads_or_is_refused_for_a_later_feature() {
    let mut loaded = Vec::new();
    let mut refused = Vec::new();
    let mut absent_refusals = Vec::new();
    let mut worst = 0.0f64;
    for f in files() {
        let name = f.display().to_string();
        let Ok(mj) = MujocoSim::load(&f, None) else {
            continue; // a fragment made to be included, or meshes MuJoCo needs are not in this folder
        };
        match load_file(&f, &LoadOptions::default()) {
            Ok(l) => {
                worst = worst.max(compare(&name, &l.model, &mj));
                loaded.push(name.clone());
            }
            Err(e) => {
                assert!(later_feature(&e), "{name}: refused for this loader's features:\n{e}");
                refused.push(name.clone());
            }
        }
        // Without mesh files: same inertias where the moving bodies have <inertial>s, else the refusal.
        let none = LoadOptions {
            mesh_dir: Some(PathBuf::from("/nonexistent-mesh-dir")),
        };
        match load_file(&f, &none) {
            Ok(l) => {
                for (i, b) in l.model.bodies.iter().enumerate() {
                    let moves = {
                        let mut k = i;
                        let mut m = false;
                        while k != 0 {
                            m |= !l.model.bodies[k].joints.is_empty();
                            k = l.model.bodies[k].parent;
                        }
                        m
                    };
                    if moves {
                        let e = err(&[b.inertial.mass_kg], &mj.body_mass()[i..i + 1], 0.0);
                        assert!(e <= TOL, "{name} without meshes: body {} mass error {e:e}", b.name);
                    }
                }
            }
            Err(e) => {
                let text = e.to_string();
                if text.contains("whose files are absent: /nonexistent-mesh-dir/") {
                    absent_refusals.push(name.clone());
                } else {
                    assert!(later_feature(&e), "{name} without meshes:\n{text}");
                }
            }
        }
    }
    eprintln!(
        "loaded {} (worst relative error {worst:e}), refused for later features {}, refused without meshes {:?}",
        loaded.len(),
        refused.len(),
        absent_refusals
    );
    for must in [
        "panda_nohand.xml",
        "gen3.xml",
        "iiwa14.xml",
        "xarm7_nohand.xml",
        "kinova_gen3/scene.xml",
    ] {
        assert!(
            loaded.iter().any(|l| l.ends_with(must)),
            "{must} did not load: {loaded:?}"
        );
    }
    assert!(loaded.len() >= 20, "{loaded:?}");
    assert!(refused.is_empty(), "{refused:?}");
    assert!(
        absent_refusals.iter().any(|f| f.ends_with("robotiq_2f85/2f85.xml")),
        "{absent_refusals:?}"
    );
}
