//! A small hand-built tree for the engine's unit tests (no loader needed): a base with two branches, hinges
//! about skewed axes with offset anchors, a slide, a body with two joints, and off-centre, rotated inertias.

use crate::model::*;
use nalgebra::{UnitQuaternion, Vector3};

fn body(name: &str, parent: usize, pos: [f64; 3], rpy: [f64; 3], mass: f64, joints: std::ops::Range<usize>) -> Body {
    Body {
        name: name.into(),
        parent,
        pos_parent: Vector3::from(pos),
        quat_parent: UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        inertial: Inertial {
            mass_kg: mass,
            com_body: Vector3::new(0.05, -0.02, 0.1) * mass,
            principal_quat_body: UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
            principal_inertia_kg_m2: Vector3::new(0.03, 0.02, 0.015) * mass,
        },
        joints,
        gravcomp: 0.0,
    }
}

fn joint(name: &str, kind: JointKind, body: usize, axis: [f64; 3], pos: [f64; 3], dof: usize) -> Joint {
    // a little armature on every joint, more on the slides, so M's diagonal terms are exercised
    let armature = if kind == JointKind::Slide { 0.05 } else { 0.01 };
    Joint {
        name: name.into(),
        kind,
        body,
        pos_body: Vector3::from(pos),
        axis_body: Vector3::from(axis).normalize(),
        range: Some((-1.0, 1.0)),
        damping: 0.0,
        armature,
        stiffness: 0.0,
        springref: 0.0,
        qpos_ref: 0.0,
        qpos_adr: dof,
        dof,
        solref_limit: crate::dynamics::SOLREF,
        solimp_limit: crate::dynamics::SOLIMP,
        frictionloss: 0.0,
        solref_friction: crate::dynamics::SOLREF,
        solimp_friction: crate::dynamics::SOLIMP,
        actfrcrange: None,
        actgravcomp: false,
    }
}

/// World → base(hinge) → {arm a: a1(hinge), a2(hinge+slide), a3(hinge) → a4 (welded, carries a site)},
/// {arm b: b1(hinge), b2(slide)}.
pub fn tree_model() -> Model {
    use JointKind::*;
    let bodies = vec![
        Body {
            name: "world".into(),
            parent: 0,
            pos_parent: Vector3::zeros(),
            quat_parent: UnitQuaternion::identity(),
            inertial: Inertial::zero(),
            joints: 0..0,
            gravcomp: 0.0,
        },
        body("base", 0, [0.0, 0.0, 0.5], [0.0, 0.0, 0.2], 3.0, 0..1),
        body("a1", 1, [0.1, 0.2, 0.1], [0.4, 0.0, 0.0], 2.0, 1..2),
        body("a2", 2, [0.0, 0.0, 0.3], [0.0, 0.7, 0.0], 1.5, 2..4),
        body("a3", 3, [0.05, 0.0, 0.25], [0.1, 0.2, 0.3], 1.0, 4..5),
        body("b1", 1, [0.1, -0.2, 0.1], [-0.4, 0.0, 0.0], 2.0, 5..6),
        body("b2", 5, [0.0, 0.1, 0.3], [0.0, -0.5, 0.2], 0.8, 6..7),
        body("a4", 4, [0.0, 0.05, 0.15], [0.3, 0.0, -0.4], 0.6, 7..7),
    ];
    let joints = vec![
        joint("j_base", Hinge, 1, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 0),
        joint("j_a1", Hinge, 2, [0.0, 1.0, 0.2], [0.0, 0.02, -0.01], 1),
        joint("j_a2h", Hinge, 3, [1.0, 0.0, 0.3], [0.01, 0.0, 0.0], 2),
        joint("j_a2s", Slide, 3, [0.2, 0.1, 1.0], [0.0, 0.0, 0.0], 3),
        joint("j_a3", Hinge, 4, [0.3, 1.0, 0.0], [0.0, 0.0, 0.05], 4),
        joint("j_b1", Hinge, 5, [0.0, 1.0, -0.3], [0.0, 0.0, 0.0], 5),
        joint("j_b2", Slide, 6, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], 6),
    ];
    let sites = vec![Site::point(
        "tip",
        7,
        Vector3::new(0.02, 0.01, 0.2),
        UnitQuaternion::from_euler_angles(0.1, 0.0, 0.0),
    )];
    let dof_parent = vec![None, Some(0), Some(1), Some(2), Some(3), Some(0), Some(5)];
    let dof_body = vec![1, 2, 3, 3, 4, 5, 6];
    let opt = Options {
        gravity_m_per_s2: Vector3::new(0.0, 0.0, -9.81),
        timestep_s: 0.001,
        ..Default::default()
    };
    let mut model = Model {
        name: "tree".into(),
        opt,
        bodies,
        joints,
        geoms: vec![],
        sites,
        actuators: vec![],
        meshes: vec![],
        materials: vec![],
        mesh_dir: ".".into(),
        nq: 7,
        nv: 7,
        dof_parent,
        dof_body,
        dof_invweight0: vec![],
        pairs: vec![],
        excludes: vec![],
        tendons: vec![],
        equalities: vec![],
        body_invweight0: vec![],
        keyframes: vec![],
        sensors: vec![],
        nsensordata: 0,
        tree: Default::default(),
    };
    let (hand_parent, hand_body) = (model.dof_parent.clone(), model.dof_body.clone());
    model.finish();
    // the DoF chains Model::finish derives are the ones written by hand above
    assert_eq!((&model.dof_parent, &model.dof_body), (&hand_parent, &hand_body));
    model
}
