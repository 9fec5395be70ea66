//! Inline-XML checks of the compiler semantics. Expected numbers marked "MuJoCo" were produced by MuJoCo
//! 4.0.1's compiler (Python bindings) from the same XML; they are the reference, not this loader's output.
// Expected values are MuJoCo's printed numbers, kept verbatim rather than as std constants.
#![allow(clippy::approx_constant)]

use super::{LoadOptions, MjcfError, load_str};
use crate::Model;
use crate::model::{GeomKind, JointKind};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::path::Path;

fn load(xml: &str) -> Model {
    match load_str(xml, "test.xml", Path::new("/models"), &LoadOptions::default()) {
        Ok(l) => l.model,
        Err(e) => panic!("{e}"),
    }
}

fn load_err(xml: &str) -> MjcfError {
    match load_str(xml, "test.xml", Path::new("."), &LoadOptions::default()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

fn assert_quat(q: &UnitQuaternion<f64>, b: [f64; 4], what: &str) {
    let a = [q.w, q.i, q.j, q.k];
    let same = (0..4).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    let flip = (0..4).map(|k| (a[k] + b[k]).abs()).fold(0.0, f64::max);
    assert!(same.min(flip) < 1e-12, "{what}: {a:?} vs MuJoCo {b:?}");
}

fn assert_vec(a: &Vector3<f64>, b: [f64; 3], tol: f64, what: &str) {
    assert!(
        (a - Vector3::from(b)).abs().max() <= tol,
        "{what}: {a:?} vs MuJoCo {b:?}"
    );
}

/// Body inertia tensor about the COM in the body frame: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz].
fn tensor(m: &Model, body: usize) -> [f64; 6] {
    let i = &m.bodies[body].inertial;
    let r = i.principal_quat_body.to_rotation_matrix().into_inner();
    let t: Matrix3<f64> = r * Matrix3::from_diagonal(&i.principal_inertia_kg_m2) * r.transpose();
    [t[(0, 0)], t[(1, 1)], t[(2, 2)], t[(0, 1)], t[(0, 2)], t[(1, 2)]]
}

fn assert_tensor(m: &Model, body: usize, b: [f64; 6], tol: f64) {
    let a = tensor(m, body);
    for k in 0..6 {
        assert!((a[k] - b[k]).abs() < tol, "inertia {a:?} vs MuJoCo {b:?}");
    }
}

const ORI: &str = r#"<mujoco><compiler COMPILER/><worldbody>
<body quat="1 -1 0 0"/>
<body euler="10 20 30"/>
<body axisangle="1 1 0 30"/>
<body xyaxes="1 1 0 -1 1 0.3"/>
<body zaxis="1 2 3"/>
<body zaxis="0 0 -1"/>
</worldbody></mujoco>"#;

// MuJoCo body_quat of bodies 1..=6 of ORI (degree, the default unit).
const ORI_DEGREE: [[f64; 4]; 6] = [
    [0.7071067811865475, -0.7071067811865475, 0.0, 0.0],
    [
        0.943714364147489,
        0.12767944069578063,
        0.14487812541736914,
        0.2685358227515692,
    ],
    [0.9659258262890683, 0.1830127018922193, 0.1830127018922193, 0.0],
    [
        0.9188380190683311,
        0.09638508861778866,
        0.03992401091602069,
        0.38059516912213126,
    ],
    [0.9491532346616307, -0.28157860306687144, 0.14078930153343572, 0.0],
    [6.123233995736766e-17, 1.0, 0.0, 0.0],
];

#[test]
fn orientation_forms_default_degree() {
    let m = load(&ORI.replace("COMPILER", ""));
    for (i, q) in ORI_DEGREE.iter().enumerate() {
        assert_quat(&m.bodies[i + 1].quat_parent, *q, &format!("body {}", i + 1));
    }
}

#[test]
fn orientation_forms_radian() {
    let m = load(&ORI.replace("COMPILER", r#"angle="radian""#));
    // MuJoCo: euler "10 20 30" and axisangle "1 1 0 30" read as radians; the others do not depend on the unit.
    assert_quat(
        &m.bodies[2].quat_parent,
        [
            -0.15842344532664895,
            -0.711600756621822,
            -0.4059918508695311,
            -0.551087100351312,
        ],
        "euler",
    );
    assert_quat(
        &m.bodies[3].quat_parent,
        [-0.7596879128588213, 0.459822941498251, 0.459822941498251, 0.0],
        "axisangle",
    );
    for i in [0, 3, 4, 5] {
        assert_quat(&m.bodies[i + 1].quat_parent, ORI_DEGREE[i], "unit-free");
    }
}

#[test]
fn eulerseq_extrinsic_and_mixed() {
    let m = load(&ORI.replace("COMPILER", r#"eulerseq="ZYX""#));
    // MuJoCo, eulerseq="ZYX" (fixed axes).
    assert_quat(
        &m.bodies[2].quat_parent,
        [
            0.943714364147489,
            0.2685358227515692,
            0.14487812541736914,
            0.12767944069578063,
        ],
        "ZYX",
    );
    let m = load(&ORI.replace("COMPILER", r#"eulerseq="xYz""#));
    // MuJoCo, eulerseq="xYz" (mixed).
    assert_quat(
        &m.bodies[2].quat_parent,
        [
            0.9515485246437885,
            0.12767944069578063,
            0.14487812541736914,
            0.2392983377447303,
        ],
        "xYz",
    );
}

#[test]
fn degree_conversion_of_hinge_not_slide() {
    let m = load(
        r#"<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <joint name="h" range="-90 45" ref="10" springref="20"/>
        <joint name="s" type="slide" axis="0 3 4" range="-0.1 0.2" ref="0.05"/>
        </body></worldbody></mujoco>"#,
    );
    let (h, s) = (&m.joints[0], &m.joints[1]);
    assert_eq!((h.kind, s.kind), (JointKind::Hinge, JointKind::Slide));
    // MuJoCo: jnt_range, qpos0, qpos_spring, jnt_axis.
    let (lo, hi) = h.range.unwrap();
    assert!((lo + 1.5707963267948966).abs() < 1e-15 && (hi - 0.7853981633974483).abs() < 1e-15);
    assert!((h.qpos_ref - 0.17453292519943295).abs() < 1e-15);
    assert!((h.springref - 0.3490658503988659).abs() < 1e-15);
    assert_eq!(s.range, Some((-0.1, 0.2)));
    assert_eq!(s.qpos_ref, 0.05);
    assert_vec(&s.axis_body, [0.0, 0.6, 0.8], 1e-15, "axis");
    assert_eq!(m.qpos0(), vec![h.qpos_ref, 0.05]);
}

#[test]
fn fromto_geoms() {
    let m = load(
        r#"<mujoco><worldbody><body>
        <geom type="capsule" fromto="0 0 0 0.1 0.2 0.3" size="0.05"/>
        <geom type="cylinder" fromto="0.1 0 0 0.1 0 -0.4" size="0.02"/>
        <geom type="box" fromto="0 0 0 0 0.3 0" size="0.1 0.2"/>
        <geom type="ellipsoid" fromto="-0.1 -0.1 0.2 0.1 0.1 0.2" size="0.03 0.04"/>
        </body></worldbody></mujoco>"#,
    );
    // MuJoCo geom_size, geom_pos, geom_quat.
    let want: [([f64; 3], [f64; 3], [f64; 4]); 4] = [
        (
            [0.05, 0.18708286933869708, 0.0],
            [0.05, 0.1, 0.15],
            [0.31481444873347764, 0.8489484615068863, -0.42447423075344315, 0.0],
        ),
        ([0.02, 0.2, 0.0], [0.1, 0.0, -0.2], [1.0, 0.0, 0.0, 0.0]),
        (
            [0.1, 0.1, 0.15],
            [0.0, 0.15, 0.0],
            [0.7071067811865476, 0.7071067811865475, 0.0, 0.0],
        ),
        (
            [0.03, 0.03, 0.14142135623730953],
            [0.0, 0.0, 0.2],
            [0.7071067811865476, 0.4999999999999999, -0.4999999999999999, 0.0],
        ),
    ];
    for (g, (size, pos, quat)) in m.geoms.iter().zip(want) {
        assert_vec(&Vector3::from(g.size), size, 1e-15, "size");
        assert_vec(&g.pos_body, pos, 1e-15, "pos");
        assert_quat(&g.quat_body, quat, "quat");
    }
    // MuJoCo body_mass, body_ipos and inertia tensor (from body_inertia, body_iquat).
    assert!((m.bodies[1].inertial.mass_kg - 16.498090392386423).abs() < 1e-11);
    assert_vec(
        &m.bodies[1].inertial.com_body,
        [0.013539746595289299, 0.1300895382724871, 0.03184863553228965],
        1e-14,
        "com",
    );
    assert_tensor(
        &m,
        1,
        [
            0.32073771007899077,
            0.2443072201635447,
            0.1920502567167638,
            0.0029514443741742295,
            -0.020467021171076127,
            -0.006914465428288709,
        ],
        1e-12,
    );
}

#[test]
fn fullinertia_principal_axes() {
    let m = load(
        r#"<mujoco><worldbody><body><inertial pos="0.1 0.2 0.3" mass="2"
        fullinertia="0.3 0.4 0.5 0.01 -0.02 0.03"/><joint/></body></worldbody></mujoco>"#,
    );
    let i = &m.bodies[1].inertial;
    assert_eq!(i.mass_kg, 2.0);
    assert_vec(&i.com_body, [0.1, 0.2, 0.3], 0.0, "com");
    let d = i.principal_inertia_kg_m2;
    assert!(d.x >= d.y && d.y >= d.z, "descending as MuJoCo: {d:?}");
    // MuJoCo reconstructs the tensor to ~1e-14 (it stores its eigen-decomposition).
    assert_tensor(&m, 1, [0.3, 0.4, 0.5, 0.01, -0.02, 0.03], 1e-13);
}

#[test]
fn inertia_from_primitive_geoms() {
    let m = load(
        r#"<mujoco><compiler angle="radian"/><worldbody><body pos="1 0 0">
        <joint/>
        <geom type="sphere" size="0.1" pos="0.1 0 0"/>
        <geom type="box" size="0.1 0.2 0.3" pos="0 0.2 0" euler="0.3 0.2 0.1"/>
        <geom type="capsule" size="0.05 0.2" pos="0 0 0.3" quat="1 1 0 0" density="500"/>
        <geom type="cylinder" size="0.04 0.1" pos="-0.2 0 0" mass="0.7"/>
        <geom type="ellipsoid" size="0.05 0.06 0.07" pos="0 -0.2 0.1" zaxis="1 1 1"/>
        </body></worldbody></mujoco>"#,
    );
    // MuJoCo (inertiafromgeom="auto", density 1000).
    assert!((m.bodies[1].inertial.mass_kg - 55.6010318623856).abs() < 1e-11);
    assert_vec(
        &m.bodies[1].inertial.com_body,
        [0.005015716635778884, 0.16949453086992813, 0.011469990525664416],
        1e-14,
        "com",
    );
    assert_tensor(
        &m,
        1,
        [
            2.604493854072238,
            1.801977121554182,
            1.3904461777116812,
            0.1651796033178554,
            -0.22036236044177201,
            0.3308139442775461,
        ],
        1e-11,
    );
    assert_quat(
        &m.geoms[1].quat_body,
        [
            0.981856172866081,
            0.1534393020242226,
            0.09115754934299071,
            0.06407134770607116,
        ],
        "euler radian",
    );
    assert_quat(
        &m.geoms[4].quat_body,
        [0.8880738339771153, -0.32505758367186816, 0.32505758367186816, 0.0],
        "zaxis",
    );
}

#[test]
fn autolimits_and_explicit_limited() {
    let m = load(
        r#"<mujoco><worldbody><body><geom size="0.1"/>
        <joint name="a" range="-1 1"/>
        <joint name="b" range="-1 1" limited="false"/>
        <joint name="c"/>
        </body></worldbody></mujoco>"#,
    );
    // MuJoCo: jnt_limited = [1, 0, 0]; range of "a" in degrees → radians.
    let r = m.joints[0].range.unwrap();
    assert!((r.1 - 0.017453292519943295).abs() < 1e-15 && (r.0 + r.1).abs() < 1e-15);
    assert_eq!((m.joints[1].range, m.joints[2].range), (None, None));
    // MuJoCo: a sphere of radius 0.1 at density 1000.
    assert!((m.bodies[1].inertial.mass_kg - 4.188790204786391).abs() < 1e-12);
    // autolimits="false": a range needs limited.
    let e = load_err(
        r#"<mujoco><compiler autolimits="false"/><worldbody><body><geom size="0.1"/>
        <joint range="-1 1"/></body></worldbody></mujoco>"#,
    );
    assert!(e.to_string().contains("autolimits"), "{e}");
    assert_eq!(e.line(), 2);
    let m = load(
        r#"<mujoco><compiler autolimits="false"/><worldbody><body><geom size="0.1"/>
        <joint range="-1 1" limited="true"/><joint/></body></worldbody></mujoco>"#,
    );
    assert!(m.joints[0].range.is_some() && m.joints[1].range.is_none());
}

#[test]
fn defaults_class_and_childclass() {
    let m = load(
        r#"<mujoco><compiler angle="radian"/>
        <default>
          <joint damping="1" armature="0.1"/>
          <geom rgba="1 0 0 1" size="0.1"/>
          <default class="arm">
            <joint damping="2" axis="0 1 0"/>
            <geom group="2"/>
            <default class="finger">
              <joint type="slide" range="0 0.04"/>
              <geom contype="0" rgba="0 1 0 1"/>
            </default>
          </default>
        </default>
        <worldbody>
        <body childclass="arm">
          <joint name="j0"/>
          <geom/>
          <body>
            <joint name="j1" class="finger"/>
            <geom class="main"/>
            <body childclass="finger">
              <joint name="j2" damping="5"/>
              <geom size="0.2"/>
            </body>
          </body>
        </body>
        <body><joint name="j3"/><geom/></body>
        </worldbody></mujoco>"#,
    );
    // MuJoCo: jnt_type, jnt_limited/range, jnt_axis, dof_damping, dof_armature.
    let j = &m.joints;
    assert_eq!(
        j.iter().map(|j| j.kind).collect::<Vec<_>>(),
        [JointKind::Hinge, JointKind::Slide, JointKind::Slide, JointKind::Hinge]
    );
    assert_eq!(j.iter().map(|j| j.damping).collect::<Vec<_>>(), [2.0, 2.0, 5.0, 1.0]);
    assert!(j.iter().all(|j| j.armature == 0.1));
    assert_eq!(
        j.iter().map(|j| j.range).collect::<Vec<_>>(),
        [None, Some((0.0, 0.04)), Some((0.0, 0.04)), None]
    );
    assert_vec(&j[0].axis_body, [0.0, 1.0, 0.0], 0.0, "axis");
    assert_vec(&j[3].axis_body, [0.0, 0.0, 1.0], 0.0, "axis");
    // MuJoCo: geom_group, geom_contype, geom_rgba, geom_size[0].
    let g = &m.geoms;
    assert_eq!(g.iter().map(|g| g.group).collect::<Vec<_>>(), [2, 0, 2, 0]);
    assert_eq!(g.iter().map(|g| g.contype).collect::<Vec<_>>(), [1, 1, 0, 1]);
    assert_eq!(g[2].rgba, [0.0, 1.0, 0.0, 1.0]);
    assert_eq!(g[1].rgba, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(g.iter().map(|g| g.size[0]).collect::<Vec<_>>(), [0.1, 0.1, 0.2, 0.1]);
    assert!(g.iter().all(|g| g.kind == GeomKind::Sphere));
    // dof_parent: j0 → None, j1 → j0, j2 → j1, j3 → None.
    assert_eq!(m.dof_parent, vec![None, Some(0), Some(1), None]);
    assert_eq!(m.dof_body, vec![1, 2, 3, 4]);
}

#[test]
fn mesh_dir_and_assets() {
    let xml = r#"<mujoco><compiler meshdir="meshes" angle="radian"/>
        <asset><mesh file="a/b.stl" scale="2 2 2"/><material name="m" rgba="0 0 1 1"/><texture name="t" type="2d" builtin="checker" width="8" height="8"/></asset>
        <worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><joint/>
        <geom type="mesh" mesh="b" material="m"/></body></worldbody></mujoco>"#;
    let m = load(xml);
    assert_eq!(m.mesh_dir, Path::new("/models/meshes"));
    assert_eq!(m.meshes[0].name, "b");
    assert_eq!(m.meshes[0].file, Path::new("a/b.stl"));
    assert_eq!(m.meshes[0].scale, Vector3::new(2.0, 2.0, 2.0));
    assert_eq!((m.geoms[0].mesh, m.geoms[0].material), (Some(0), Some(0)));
    assert_eq!(m.materials[0].rgba, [0.0, 0.0, 1.0, 1.0]);
    let opts = LoadOptions {
        mesh_dir: Some("/elsewhere".into()),
    };
    let l = load_str(xml, "x", Path::new("/models"), &opts).unwrap();
    assert_eq!(l.model.mesh_dir, Path::new("/elsewhere"));
}

#[test]
fn options_and_warnings() {
    let l = load_str(
        r#"<mujoco><option timestep="0.005" gravity="0 0 -1" integrator="implicit"><flag limit="disable"/></option>
        <worldbody><body><geom size="0.1" foo="1"/><joint/></body><light/></worldbody><sensor><e_kinetic/></sensor></mujoco>"#,
        "w.xml",
        Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap();
    let o = &l.model.opt;
    assert_eq!(o.timestep_s, 0.005);
    assert_eq!(o.gravity_m_per_s2, Vector3::new(0.0, 0.0, -1.0));
    assert!(!o.limit_enabled && o.contact_enabled);
    assert_eq!(o.integrator, crate::model::Integrator::ImplicitFast);
    let text: Vec<String> = l.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        text.iter()
            .any(|w| w.starts_with("w.xml:1:") && w.contains("'implicit'") && w.contains("using implicitfast")),
        "{text:?}"
    );
    assert!(
        text.iter().any(|w| w.starts_with("w.xml:2:") && w.contains("'foo'")),
        "{text:?}"
    );
    assert!(
        text.iter().any(|w| w.contains("<e_kinetic> sensor is not computed")),
        "{text:?}"
    );
}

#[test]
fn inertial_orientation_and_boundmass() {
    let m = load(
        r#"<mujoco><compiler boundmass="0.5" boundinertia="0.01"/><worldbody>
        <body><inertial pos="0 0 0" euler="90 0 0" mass="0.1" diaginertia="1 2 2.5"/><joint/></body>
        <body><joint/><geom size="1e-3"/></body></worldbody></mujoco>"#,
    );
    let i = &m.bodies[1].inertial;
    assert_eq!(i.mass_kg, 0.5);
    assert_quat(
        &i.principal_quat_body,
        [0.5f64.sqrt(), 0.5f64.sqrt(), 0.0, 0.0],
        "inertial euler",
    );
    assert_eq!(
        m.bodies[2].inertial.principal_inertia_kg_m2,
        Vector3::new(0.01, 0.01, 0.01)
    );
}

#[test]
fn huge_but_finite_numbers_normalise() {
    let m = load(
        r#"<mujoco><worldbody><body quat="1e308 1e308 0 0"><joint axis="1e308 0 1e308"/>
        <geom size="0.1" zaxis="0 1e308 0"/></body></worldbody></mujoco>"#,
    );
    let h = 0.5f64.sqrt();
    assert_quat(&m.bodies[1].quat_parent, [h, h, 0.0, 0.0], "quat");
    assert_vec(&m.joints[0].axis_body, [h, 0.0, h], 1e-15, "axis");
    assert_quat(&m.geoms[0].quat_body, [h, -h, 0.0, 0.0], "zaxis");
}

#[test]
fn unknown_flag_warns() {
    let l = load_str(
        r#"<mujoco><option><flag bogus="enable" spring="disable" contact="disable"/></option></mujoco>"#,
        "f.xml",
        Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap();
    let w: Vec<String> = l.warnings.iter().map(|w| w.message.clone()).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("unknown option flag 'bogus'") && w[1].contains("'spring'"),
        "{w:?}"
    );
}

#[test]
fn absent_mesh_files_refuse_moving_bodies_and_warn_for_static_ones() {
    let xml = r#"<mujoco><asset><mesh file="m.stl"/><mesh file="n.obj"/></asset><worldbody>
        <body name="a"><joint/><geom type="mesh" mesh="m"/><geom type="mesh" mesh="n"/><geom size="0.1"/></body>
        <body name="b"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><joint/><geom type="mesh" mesh="m"/></body>
        <body name="c"><geom type="mesh" mesh="m"/><geom type="mesh" mesh="n" mass="0"/><geom size="0.1"/>
          <body name="d"><geom type="box" mesh="n"/></body></body>
        </worldbody></mujoco>"#;
    let e = load_str(xml, "mesh.xml", Path::new("/nonexistent"), &LoadOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with("mesh.xml:2:9: <body>:")
            && text.contains(
                "body 'a' moves and takes its inertia from mesh geoms whose files are absent: \
                              /nonexistent/m.stl, /nonexistent/n.obj"
            ),
        "{text}"
    );
    // Without the moving body: the static body loads with the sphere's mass only, and a warning; the box fitted
    // to an absent mesh is skipped with a warning.
    let xml = xml.replace(r#"<body name="a"><joint/>"#, r#"<body name="a">"#);
    let l = load_str(&xml, "mesh.xml", Path::new("/nonexistent"), &LoadOptions::default()).unwrap();
    let c = l.model.body_id("c").unwrap();
    assert!((l.model.bodies[c].inertial.mass_kg - 4.188790204786391).abs() < 1e-12);
    let w: Vec<String> = l.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        w.iter().any(|w| w.contains(
            "static body 'c' takes its inertia from mesh geoms whose files are absent \
                                     (/nonexistent/m.stl)"
        )),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| w.contains("Box geom fitted to it has no size, skipped")),
        "{w:?}"
    );
    assert_eq!(l.model.geoms.iter().filter(|g| g.kind == GeomKind::Box).count(), 0);
    assert!(l.model.meshes.iter().all(|m| !m.read));
}

#[test]
fn moving_body_may_take_mass_from_welded_child() {
    // MuJoCo accepts this (the child is welded to the jointed body).
    let m = load(
        r#"<mujoco><worldbody><body><joint/><body><geom size="0.1" pos="1 0 0"/></body></body></worldbody></mujoco>"#,
    );
    assert_eq!(m.bodies[1].inertial.mass_kg, 0.0);
    assert!((m.bodies[2].inertial.mass_kg - 4.1887902047863905).abs() < 1e-12);
}

#[test]
fn deep_nesting_is_refused_not_overflowed() {
    // Runs on a test thread (2 MiB stack): the depth limit must stop the recursion well before the stack ends.
    let deep = |n: usize, open: &str, close: &str| format!("{}{}", open.repeat(n), close.repeat(n));
    let ok = format!(
        "<mujoco><worldbody>{}</worldbody></mujoco>",
        deep(200, r#"<body><joint/><geom size="0.1"/>"#, "</body>")
    );
    assert_eq!(load(&ok).nv, 200);
    let too_deep = format!(
        "<mujoco><worldbody>{}</worldbody></mujoco>",
        deep(5000, "<body>", "</body>")
    );
    assert!(load_err(&too_deep).to_string().contains("nested deeper than 200"));
    let defaults = format!(
        "<mujoco>{}</mujoco>",
        deep(5000, r#"<default class="c">"#, "</default>")
    );
    let e = load_err(&defaults);
    assert!(
        e.to_string().contains("nested deeper") || e.to_string().contains("duplicate default class"),
        "{e}"
    );
    let defaults: String = (0..5000).map(|i| format!(r#"<default class="c{i}">"#)).collect();
    let defaults = format!("<mujoco>{defaults}{}</mujoco>", "</default>".repeat(5000));
    assert!(load_err(&defaults).to_string().contains("nested deeper than 200"));
}

#[test]
fn compiler_inertia_settings() {
    // MuJoCo 4.0.1 body_mass / body_inertia for each snippet.
    let one = |xml: &str| {
        let m = load(xml);
        (
            m.bodies[1].inertial.mass_kg,
            m.bodies[1].inertial.principal_inertia_kg_m2,
            m.geoms.len(),
        )
    };
    let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
    let (mass, i, _) = one(r#"<mujoco><compiler inertiafromgeom="true"/><worldbody><body><joint/>
        <inertial pos="0 0 0" mass="5" diaginertia="1 1 1"/><geom size="0.1"/></body></worldbody></mujoco>"#);
    assert!(near(mass, 4.188790204786391) && near(i.x, 0.01675516081914557));
    let (mass, _, ngeom) = one(
        r#"<mujoco><compiler discardvisual="true"/><worldbody><body><joint/><geom size="0.1"/>
        <geom size="0.2" contype="0" conaffinity="0"/></body></worldbody></mujoco>"#,
    );
    assert!(near(mass, 37.699111843077524) && ngeom == 1);
    let (mass, i, _) = one(r#"<mujoco><compiler balanceinertia="true"/><worldbody><body><joint/>
        <inertial pos="0 0 0" mass="5" diaginertia="1 1 3"/></body></worldbody></mujoco>"#);
    assert!(near(mass, 5.0) && near(i.x, 1.6666666666666667) && near(i.z, 1.6666666666666667));
    let (mass, _, _) = one(
        r#"<mujoco><compiler inertiagrouprange="0 1"/><worldbody><body><joint/><geom size="0.1"/>
        <geom size="0.2" group="3"/></body></worldbody></mujoco>"#,
    );
    assert!(near(mass, 4.188790204786391));
    let m = load(
        r#"<mujoco><compiler settotalmass="10"/><worldbody><body><joint/><geom size="0.1"/>
        <body><joint/><geom size="0.2"/></body></body></worldbody></mujoco>"#,
    );
    assert!(near(m.bodies[1].inertial.mass_kg, 1.111111111111111));
    assert!(near(m.bodies[2].inertial.mass_kg, 8.888888888888888));
    assert!(near(
        m.bodies[2].inertial.principal_inertia_kg_m2.y,
        0.14222222222222222
    ));
    // inertiafromgeom="false" leaves the body massless, which MuJoCo rejects for a moving body.
    let e = load_err(
        r#"<mujoco><compiler inertiafromgeom="false"/><worldbody><body><joint/><geom size="0.1"/></body></worldbody></mujoco>"#,
    );
    assert!(e.to_string().contains("mjMINVAL"), "{e}");
}

#[test]
fn site_fromto_and_default_orientation() {
    let m = load(
        r#"<mujoco><default><geom euler="0 0 90" pos="1 0 0"/></default><worldbody>
        <site type="capsule" fromto="0 0 0 1 0 0" size="0.1"/>
        <geom size="0.1"/><geom size="0.1" quat="0 1 0 0"/></worldbody></mujoco>"#,
    );
    let h = 0.5f64.sqrt();
    // MuJoCo site_pos / site_quat, geom_pos / geom_quat.
    assert_vec(&m.sites[0].pos_body, [0.5, 0.0, 0.0], 0.0, "site pos");
    assert_quat(&m.sites[0].quat_body, [h, 0.0, -h, 0.0], "site quat");
    assert_vec(&m.geoms[0].pos_body, [1.0, 0.0, 0.0], 0.0, "default pos");
    assert_quat(&m.geoms[0].quat_body, [h, 0.0, 0.0, h], "default euler");
    assert_quat(
        &m.geoms[1].quat_body,
        [0.0, 1.0, 0.0, 0.0],
        "own quat overrides default euler",
    );
}

/// Actuator defaults as MuJoCo 4.0.1 compiles them (numbers from its compiler on the same XML): a shortcut in a
/// class whose default was written with another shortcut takes its gains from the nearest ancestor with the same
/// shortcut; `general` takes the class's default as it is; a motor resets the control model; dampratio becomes kv.
#[test]
fn actuator_defaults_follow_mujoco() {
    let m = load(
        r#"<mujoco><default><default class="A"><position kp="7" kv="1" forcerange="-2 2"/>
        <default class="B"><velocity kv="3"/></default></default></default>
        <worldbody><body><joint name="j" range="-1 1"/><geom size=".1" mass="1"/></body></worldbody>
        <actuator><position class="B" joint="j"/><general class="B" joint="j"/><motor class="A" joint="j"/>
        <position joint="j" kp="10" dampratio="1"/></actuator></mujoco>"#,
    );
    let a = &m.actuators;
    // MuJoCo: gainprm[0], biasprm[0..3], forcerange
    assert_eq!(
        (a[0].gainprm[0], a[0].biasprm[..3].to_vec()),
        (7.0, vec![0.0, -7.0, -1.0])
    );
    assert_eq!(
        (a[1].gainprm[0], a[1].biasprm[..3].to_vec()),
        (3.0, vec![0.0, 0.0, -3.0])
    );
    assert_eq!(
        (a[2].gainprm[0], a[2].biasprm[..3].to_vec()),
        (1.0, vec![0.0, 0.0, 0.0])
    );
    assert_eq!(a[2].forcerange, Some((-2.0, 2.0)));
    assert_eq!(a[2].bias, crate::model::BiasKind::None);
    // MuJoCo: −2·√(10 · 0.004) = −0.4 (the sphere's 2/5 m r² about the hinge)
    assert!((a[3].biasprm[2] + 0.4).abs() < 1e-12, "{}", a[3].biasprm[2]);
}

/// As MuJoCo 4.0.1: with autolimits a range is limited only when lower < upper; a limited one must be so.
#[test]
fn actuator_limits_follow_autolimits() {
    let m = load(
        r#"<mujoco><worldbody><body><joint name="j"/><geom size=".1"/></body></worldbody><actuator>
        <general joint="j" ctrlrange="1 -1" forcerange="1 1"/><general joint="j" ctrlrange="0 1"/></actuator></mujoco>"#,
    );
    assert_eq!((m.actuators[0].ctrlrange, m.actuators[0].forcerange), (None, None));
    assert_eq!(m.actuators[1].ctrlrange, Some((0.0, 1.0)));
    let e = load_err(
        r#"<mujoco><worldbody><body><joint name="j"/><geom size=".1"/></body></worldbody><actuator>
        <general joint="j" forcerange="1 1" forcelimited="true"/></actuator></mujoco>"#,
    );
    assert!(
        e.to_string().contains("a limited force range needs lower < upper"),
        "{e}"
    );
}

#[test]
fn frames_compose_into_poses() {
    // MuJoCo 4.0.1 on the same XML (eulerseq zyx, nested frames, childclass on a frame, a frame in the world).
    let m = load(
        r#"<mujoco>
  <compiler eulerseq="zyx"/>
  <default><default class="c"><geom size="0.2"/></default></default>
  <worldbody>
    <frame pos="1 2 3" euler="10 20 30">
      <body name="b" pos="0.1 0.2 0.3" quat="1 0.2 0.3 0.4">
        <joint axis="1 0 0"/>
        <frame pos="0.5 0 0" axisangle="0 1 0 30" childclass="c">
          <geom name="g" pos="0.1 0 0" euler="0 0 45"/>
          <site name="s" pos="0 0.1 0"/>
          <frame pos="0 0 1" xyaxes="0 1 0 -1 0 0">
            <body name="c" pos="0 0 0.5"><joint axis="0 1 0"/><geom size="0.1"/></body>
          </frame>
        </frame>
        <frame pos="0.1 0.2 0.3" euler="0 90 0"><joint pos="0 0 1" axis="1 0 0"/></frame>
      </body>
      <geom name="wg" size="0.1" pos="0 0 1"/>
    </frame>
  </worldbody>
</mujoco>"#,
    );
    let b = &m.bodies[1];
    assert_vec(
        &b.pos_parent,
        [1.2097040119980296, 2.060539531809566, 3.303906552150836],
        1e-14,
        "b pos",
    );
    assert_quat(
        &b.quat_parent,
        [
            0.7322205419077835,
            0.4348466136639451,
            0.3404527520576874,
            0.39856420337207665,
        ],
        "b quat",
    );
    let c = &m.bodies[2];
    assert_vec(&c.pos_parent, [1.25, 0.0, 1.299038105676658], 1e-14, "c pos");
    assert_quat(
        &c.quat_parent,
        [
            0.6830127018922194,
            0.1830127018922193,
            0.18301270189221933,
            0.6830127018922193,
        ],
        "c quat",
    );
    let wg = &m.geoms[0];
    assert_eq!(wg.name.as_deref(), Some("wg"));
    assert_vec(
        &wg.pos_body,
        [1.3785223063697924, 1.5590303894701176, 3.8137976813493735],
        1e-14,
        "wg pos",
    );
    assert_quat(
        &wg.quat_body,
        [
            0.9515485246437885,
            0.2392983377447303,
            0.18930785741199999,
            0.03813457647485015,
        ],
        "wg quat",
    );
    let g = &m.geoms[1];
    assert_eq!(g.size[0], 0.2, "childclass of the frame");
    assert_vec(
        &g.pos_body,
        [0.5866025403784438, 0.0, -0.049999999999999996],
        1e-14,
        "g pos",
    );
    assert_quat(
        &g.quat_body,
        [
            0.8923991008325228,
            0.3696438106143861,
            0.23911761839433449,
            -0.09904576054128762,
        ],
        "g quat",
    );
    assert_vec(&m.sites[0].pos_body, [0.5, 0.1, 0.0], 1e-14, "s pos");
    assert_quat(
        &m.sites[0].quat_body,
        [0.9659258262890683, 0.0, 0.25881904510252074, 0.0],
        "s quat",
    );
    // Joints: b's two (the second inside a frame), then c's.
    assert_vec(
        &m.joints[1].pos_body,
        [1.1, 0.2, 0.3000000000000002],
        1e-14,
        "framed joint pos",
    );
    assert_vec(&m.joints[1].axis_body, [0.0, 0.0, -1.0], 1e-15, "framed joint axis");
    assert_vec(&m.joints[2].axis_body, [0.0, 1.0, 0.0], 1e-15, "c joint axis");
}

#[test]
fn every_unsupported_feature_is_reported() {
    let e = load_err(
        r#"<mujoco>
  <worldbody>
    <body><joint/><geom size="1"/><composite type="grid" count="2 2 1"/></body>
    <body><joint/><geom type="sdf" size="1"/></body>
  </worldbody>
  <tendon><spatial name="t"><pulley divisor="2"/></spatial></tendon>
</mujoco>"#,
    );
    let MjcfError::Several(all) = &e else { panic!("{e}") };
    assert_eq!(all.len(), 3, "{e}");
    let text = e.to_string();
    assert!(text.starts_with("3 problems:\n"), "{text}");
    assert!(
        text.contains("test.xml:3:") && text.contains("<composite> inside a body"),
        "{text}"
    );
    assert!(
        text.contains("test.xml:4:") && text.contains("geom type 'sdf'"),
        "{text}"
    );
    assert!(text.contains("<pulley> in a spatial tendon"), "{text}");
}

#[test]
fn second_top_level_default_adds_to_main() {
    // MuJoCo 4.0.1: sizes 0.2 (main, overridden by the second <default>), box from class a, capsule from b, all
    // with density 10 from the first; body mass 3.8080232822598874.
    let m = load(
        r#"<mujoco><default><geom size="0.1" density="10"/><default class="a"><geom type="box"/></default></default>
<default><geom size="0.2"/><default class="b"><geom type="capsule" size="0.3 0.4"/></default></default>
<worldbody><body><joint/><geom/><geom class="a" size="0.1 0.1 0.1"/><geom class="b"/></body></worldbody></mujoco>"#,
    );
    assert_eq!(m.geoms[0].size[0], 0.2);
    assert_eq!(m.geoms[1].kind, GeomKind::Box);
    assert_eq!(m.geoms[2].kind, GeomKind::Capsule);
    assert!(
        (m.bodies[1].inertial.mass_kg - 3.8080232822598874).abs() < 1e-12,
        "{}",
        m.bodies[1].inertial.mass_kg
    );
}

#[test]
fn tendon_and_equality_defaults_and_spring_lengths() {
    // MuJoCo: lengthspring [[1, 1], [0.3, 0.3]], stiffness [2, 2], damping [0.5, 0], limited [1, 0],
    // eq_solref [0.01, 0.5], eq_active0 0, jnt_solref[1] [0.03, 2], jnt_solimp[1] [0.8, 0.95, 0.001, 0.5, 2]
    let m = load(
        r#"<mujoco><compiler angle="radian"/>
        <default><tendon stiffness="2"/>
          <default class="c"><tendon range="-1 1" damping="0.5"/><equality solref="0.01 0.5"/></default>
        </default>
        <worldbody><body><joint name="a" springref="0.4"/><geom size=".1"/>
          <body pos="1 0 0"><joint name="b" springref="-0.2" solreflimit="0.03 2" solimplimit="0.8" range="-1 1"/>
          <geom size=".1"/></body></body></worldbody>
        <tendon><fixed name="t" class="c"><joint joint="a" coef="2"/><joint joint="b" coef="-1"/></fixed>
          <fixed name="u" springlength="0.3"><joint joint="a" coef="1"/></fixed></tendon>
        <equality><joint joint1="a" class="c" active="false"/></equality></mujoco>"#,
    );
    let (t, u) = (&m.tendons[0], &m.tendons[1]);
    assert!((t.springlength.0 - 1.0).abs() < 1e-15 && (t.springlength.1 - 1.0).abs() < 1e-15);
    assert_eq!(u.springlength, (0.3, 0.3));
    assert_eq!((t.stiffness, u.stiffness, t.damping, u.damping), (2.0, 2.0, 0.5, 0.0));
    assert_eq!((t.range, u.range), (Some((-1.0, 1.0)), None));
    assert_eq!(m.equalities[0].solref, [0.01, 0.5]);
    assert!(!m.equalities[0].active);
    assert_eq!(m.joints[0].solref_limit, [0.02, 1.0]);
    assert_eq!(m.joints[1].solref_limit, [0.03, 2.0]);
    assert_eq!(m.joints[1].solimp_limit, [0.8, 0.95, 0.001, 0.5, 2.0]);
}

#[test]
fn friction_loss_loads_with_defaults_and_negative_values_warn() {
    let l = load_str(
        r#"<mujoco><default><joint frictionloss="0.2" solreffriction="0.05 2"/></default>
        <worldbody><body><joint name="a"/><geom size=".1"/>
        <body><joint name="b" frictionloss="-1"/><geom size=".1"/></body></body></worldbody>
        <tendon><fixed name="t" frictionloss="0.3" solimpfriction="0.8 0.9 0.01 0.5 2"><joint joint="a" coef="1"/>
        </fixed></tendon></mujoco>"#,
        "test.xml",
        Path::new("."),
        &LoadOptions::default(),
    )
    .expect("loads");
    let m = &l.model;
    assert_eq!(
        (m.joints[0].frictionloss, m.joints[0].solref_friction),
        (0.2, [0.05, 2.0])
    );
    assert_eq!(m.joints[1].frictionloss, 0.0);
    assert_eq!(m.tendons[0].frictionloss, 0.3);
    assert_eq!(m.tendons[0].solimp_friction, [0.8, 0.9, 0.01, 0.5, 2.0]);
    assert_eq!(m.tendons[0].solref_friction, crate::dynamics::SOLREF);
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("negative frictionloss -1")),
        "{:?}",
        l.warnings
    );
    assert!(
        !l.warnings.iter().any(|w| w.message.contains("not supported")),
        "{:?}",
        l.warnings
    );
}

#[test]
fn materials_keep_specular_shininess_and_texture_for_a_renderer() {
    // Menagerie's pattern: specular and shininess from a default class, a texture by name
    let m = load(
        r#"<mujoco>
        <default><default class="arm"><material specular="0.25" shininess="0.75"/></default></default>
        <asset>
            <material class="arm" name="white" rgba="1 1 1 1"/>
            <material name="floor" texture="grid"/>
        </asset>
        <worldbody><geom type="plane" size="1 1 0.1" material="floor"/></worldbody>
    </mujoco>"#,
    );
    let (white, floor) = (&m.materials[0], &m.materials[1]);
    assert_eq!(
        (white.specular, white.shininess, white.texture.as_deref()),
        (0.25, 0.75, None)
    );
    // MuJoCo's defaults: 0.5 and 0.5
    assert_eq!((floor.specular, floor.shininess), (0.5, 0.5));
    assert_eq!(floor.texture.as_deref(), Some("grid"));
}
