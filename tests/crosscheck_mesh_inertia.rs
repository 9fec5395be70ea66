//! Mesh inertia through MuJoCo 4.0.1's principal-axes iteration (`mjuu_eig3`, stopped at 1e-7 of the mesh
//! tensor's largest element): bodies whose inertia comes from visual STL meshes (default density, no `<inertial>`;
//! `tests/data/meshes_inertia`: sheared boxes whose off-diagonal inertia is just below or above MuJoCo's relative
//! tolerance, the same box at 4 mm and 1 mm, an irregular triangle soup, mirrored, in a thumb-like chain) give
//! MuJoCo's body masses, centres, principal inertias and inertia tensors to 1e-12 relative (observed ≤ 7e-16),
//! MuJoCo's mesh frames (`mesh_pos`, `mesh_quat`) to 1e-14 (observed: identical) and MuJoCo's joint-space inertia M
//! to 1e-12 relative at 200 seeded random states (observed ≤ 2e-15). With the absolute stopping threshold this
//! port had (off-diagonal below 2e-15), the bodies were off by up to 4.7e-4 relative and M's diagonal by 1.6e-4.
//! And every mesh the shared Menagerie robots (STL and OBJ) use gets MuJoCo's frame to 1e-14 (45 of them differed,
//! as equivalent frames, before), their bodies MuJoCo's inertia tensors to 1e-13 (observed ≤ 1e-14; Robotiq's
//! `base_mount`, 2.6e-12 before).
#![cfg(feature = "mujoco")]

mod support;

use impedance_lab::Model;
use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::path::Path;
use support::compare::rel_err;

const TOL: f64 = 1e-12;
const TOL_FRAME: f64 = 1e-14;
const TOL_MENAGERIE: f64 = 1e-13;
const FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/meshes_inertia/mesh_inertia.xml"
);
const MENAGERIE: [&str; 8] = [
    "kinova_gen3/gen3.xml",
    "robotiq_2f85/2f85.xml",
    "aloha/aloha.xml",
    "franka_emika_panda/panda.xml",
    "franka_emika_panda/hand.xml",
    "kuka_iiwa_14/iiwa14.xml",
    "ufactory_xarm7/xarm7.xml",
    "ufactory_xarm7/hand.xml",
];

fn tensor(q: &UnitQuaternion<f64>, d: &[f64]) -> Matrix3<f64> {
    let r = q.to_rotation_matrix().into_inner();
    r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])) * r.transpose()
}

fn quat_err(q: &UnitQuaternion<f64>, b: &[f64]) -> f64 {
    let a = [q.w, q.i, q.j, q.k];
    let same = (0..4).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    let flip = (0..4).map(|k| (a[k] + b[k]).abs()).fold(0.0, f64::max);
    same.min(flip)
}

/// Largest relative error of the bodies' mass properties (each below `tol`, else a panic naming it).
fn compare_bodies(name: &str, m: &Model, theirs: &MujocoSim, tol: f64) -> f64 {
    assert_eq!(m.bodies.len(), theirs.model_nbody(), "{name}: bodies");
    let (mass, ipos, iquat, inertia) = (
        theirs.body_mass(),
        theirs.body_ipos(),
        theirs.body_iquat(),
        theirs.body_inertia(),
    );
    let mut worst = 0.0f64;
    for (i, b) in m.bodies.iter().enumerate().skip(1) {
        if mass[i] == 0.0 {
            assert_eq!(b.inertial.mass_kg, 0.0, "{name}: body {} mass", b.name);
            continue;
        }
        let inr = &b.inertial;
        let q = &iquat[4 * i..4 * i + 4];
        let mjq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        let d = &inertia[3 * i..3 * i + 3];
        let ours = tensor(&inr.principal_quat_body, inr.principal_inertia_kg_m2.as_slice());
        for (what, e) in [
            ("mass", rel_err(&[inr.mass_kg], &mass[i..i + 1])),
            ("inertia tensor", rel_err(ours.as_slice(), tensor(&mjq, d).as_slice())),
        ] {
            assert!(e <= tol, "{name}: body {}: {what}: relative error {e:e}", b.name);
            worst = worst.max(e);
        }
        // A centre at the body origin is compared absolutely (MuJoCo's is 1e-20 there, from round-off).
        let c = &ipos[3 * i..3 * i + 3];
        let scale = c.iter().fold(1e-3f64, |s, x| s.max(x.abs()));
        let e = (inr.com_body - Vector3::new(c[0], c[1], c[2])).amax() / scale;
        assert!(e <= tol, "{name}: body {}: ipos: relative error {e:e}", b.name);
        worst = worst.max(e);
    }
    worst
}

/// Largest difference of the read meshes' frames (`mesh_pos` relative to 1 mm or its size, `mesh_quat` up to
/// sign), each below [`TOL_FRAME`].
fn compare_mesh_frames(name: &str, m: &Model, theirs: &MujocoSim) -> f64 {
    assert_eq!(m.meshes.len(), theirs.nmesh(), "{name}: meshes");
    let mut worst = 0.0f64;
    for (k, mesh) in m.meshes.iter().enumerate() {
        // A mesh no geom uses is not read here (MuJoCo compiles it all the same).
        if !mesh.read {
            continue;
        }
        let e = quat_err(&mesh.frame_quat, &theirs.mesh_quat()[4 * k..4 * k + 4]);
        assert!(
            e <= TOL_FRAME,
            "{name}: mesh {}: frame quat differs by {e:e}",
            mesh.name
        );
        worst = worst.max(e);
        let p = &theirs.mesh_pos()[3 * k..3 * k + 3];
        let scale = p.iter().fold(1e-3f64, |s, x| s.max(x.abs()));
        let e = (mesh.frame_pos - Vector3::new(p[0], p[1], p[2])).amax() / scale;
        assert!(e <= TOL_FRAME, "{name}: mesh {}: frame pos differs by {e:e}", mesh.name);
        worst = worst.max(e);
    }
    worst
}

#[test]
fn visual_mesh_inertia_matches_mujoco() {
    let path = Path::new(FILE);
    let mut theirs = MujocoSim::load(path, None).expect("MuJoCo loads the test model");
    let loaded = load_file(path, &LoadOptions::default()).expect("loads");
    let worst = compare_bodies("mesh_inertia.xml", &loaded.model, &theirs, TOL);
    let worst_frame = compare_mesh_frames("mesh_inertia.xml", &loaded.model, &theirs);

    let mut ours = Engine::new(loaded.model);
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let joints = theirs.joints();
    let mut rng = fastrand::Rng::with_seed(7);
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let mut worst_m = 0.0f64;
    let mut worst_diag = 0.0f64;
    for _ in 0..200 {
        let (qpos, qvel) = support::states::random_state(&joints, nq, nv, 2.0, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.mass_matrix(&mut m_ours);
        theirs.mass_matrix(&mut m_theirs);
        worst_m = worst_m.max(rel_err(&m_ours, &m_theirs));
        // Each joint's own inertia (the symptom: one thumb joint's diagonal entry).
        for i in 0..nv {
            let e = (m_ours[i * nv + i] - m_theirs[i * nv + i]).abs() / m_theirs[i * nv + i].abs();
            worst_diag = worst_diag.max(e);
        }
    }
    eprintln!(
        "worst body error {worst:.1e}, mesh frame {worst_frame:.1e}, M {worst_m:.1e}, M diagonal {worst_diag:.1e} \
         (200 states)"
    );
    assert!(worst_m <= TOL, "M: relative error {worst_m:e}");
    assert!(worst_diag <= TOL, "M's diagonal: relative error {worst_diag:e}");
}

#[test]
fn menagerie_mesh_frames_and_inertias_match_mujoco() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/menagerie_models");
    assert!(root.is_dir(), "missing {}", root.display());
    for f in MENAGERIE {
        let path = root.join(f);
        let theirs = MujocoSim::load(&path, None).unwrap_or_else(|e| panic!("MuJoCo loads {f}: {e}"));
        let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{f}: {e}"));
        let worst = compare_bodies(f, &loaded.model, &theirs, TOL_MENAGERIE);
        let worst_frame = compare_mesh_frames(f, &loaded.model, &theirs);
        eprintln!("{f}: worst body error {worst:.1e}, mesh frame {worst_frame:.1e}");
    }
}
