//! Meshes with `inertia="convex"` compile as MuJoCo 4.0.1 compiles them (mass, volume, centre and inertia of the
//! convex hull of the vertices): a non-convex L-shaped mesh (also scaled with a mirror, `refpos`, `refquat`) and
//! Franka Panda meshes from the shared Menagerie folder give MuJoCo's body masses, centres and inertia tensors to
//! 1e-10 relative and MuJoCo's joint-space inertia M to 1e-10 relative at 200 seeded random states; the convex
//! mass of the L is that of its hull (5/4 of its own), not of the mesh.
#![cfg(feature = "mujoco")]

mod support;

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::path::Path;
use support::compare::rel_err;

const TOL: f64 = 1e-10;
const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/convex/convex.xml");

fn tensor(q: &UnitQuaternion<f64>, d: &[f64]) -> Matrix3<f64> {
    let r = q.to_rotation_matrix().into_inner();
    r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])) * r.transpose()
}

#[test]
fn convex_mesh_inertia_matches_mujoco() {
    let path = Path::new(FILE);
    let mut theirs = MujocoSim::load(path, None).expect("MuJoCo loads the test model");
    let loaded = load_file(path, &LoadOptions::default()).expect("loads");
    let m = &loaded.model;
    assert_eq!(m.bodies.len(), theirs.model_nbody());
    let (mass, ipos, iquat, inertia) = (
        theirs.body_mass().to_vec(),
        theirs.body_ipos().to_vec(),
        theirs.body_iquat().to_vec(),
        theirs.body_inertia().to_vec(),
    );
    let mut worst = 0.0f64;
    for (i, b) in m.bodies.iter().enumerate().skip(1) {
        let inr = &b.inertial;
        let q = &iquat[4 * i..4 * i + 4];
        let mjq = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
        let d = &inertia[3 * i..3 * i + 3];
        let ours = tensor(&inr.principal_quat_body, inr.principal_inertia_kg_m2.as_slice());
        for (what, e) in [
            ("mass", rel_err(&[inr.mass_kg], &mass[i..i + 1])),
            ("ipos", rel_err(inr.com_body.as_slice(), &ipos[3 * i..3 * i + 3])),
            ("principal inertia", rel_err(inr.principal_inertia_kg_m2.as_slice(), d)),
            ("inertia tensor", rel_err(ours.as_slice(), tensor(&mjq, d).as_slice())),
        ] {
            eprintln!("body {}: {what} relative error {e:.1e}", b.name);
            assert!(e <= TOL, "body {}: {what}: relative error {e:e}", b.name);
            worst = worst.max(e);
        }
    }
    // The L's hull: the 0.2 × 0.3 × 0.05 m box minus the triangle (0.1 × 0.2 / 2) cut off, at density 800
    // (to the single precision of the file's vertices); the L itself has 4/5 of that volume.
    let hull_volume = 0.2 * 0.3 * 0.05 - 0.5 * 0.1 * 0.2 * 0.05;
    let rel = (m.bodies[1].inertial.mass_kg / (800.0 * hull_volume) - 1.0).abs();
    assert!(rel < 1e-6, "L hull mass off by {rel:e}");

    let mut ours = Engine::new(loaded.model);
    let (nq, nv) = (theirs.nq(), theirs.nv());
    let joints = theirs.joints();
    let mut rng = fastrand::Rng::with_seed(11);
    let (mut m_ours, mut m_theirs) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
    let mut worst_m = 0.0f64;
    for _ in 0..200 {
        let (qpos, qvel) = support::states::random_state(&joints, nq, nv, 2.0, &mut rng);
        ours.set_state(0.0, &qpos, &qvel);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.mass_matrix(&mut m_ours);
        theirs.mass_matrix(&mut m_theirs);
        worst_m = worst_m.max(rel_err(&m_ours, &m_theirs));
    }
    eprintln!("worst body error {worst:.1e}, worst M error {worst_m:.1e} (200 states)");
    assert!(worst_m <= TOL, "M: relative error {worst_m:e}");
}
