//! Invariant: no input makes the MJCF loader panic; every malformed file in `tests/data/malformed/` is refused
//! with its specific typed error (variant, line, element, attribute and message fragment).

use impedance_lab::mjcf::{LoadOptions, MjcfError, load_file};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/malformed")
}

fn load_err(name: &str) -> MjcfError {
    match load_file(&dir().join(name), &LoadOptions::default()) {
        Ok(_) => panic!("{name}: loaded, expected an error"),
        Err(e) => e,
    }
}

/// (variant, line, element, attribute, message) of an error.
fn parts(e: &MjcfError) -> (&'static str, u32, Option<&str>, Option<&str>, &str) {
    match e {
        MjcfError::Io { .. } => ("Io", 0, None, None, ""),
        MjcfError::Xml { line, message, .. } => ("Xml", *line, None, None, message),
        MjcfError::Invalid { at, message } => ("Invalid", at.line, Some(&at.element), at.attribute.as_deref(), message),
        MjcfError::Unsupported { at, message } => (
            "Unsupported",
            at.line,
            Some(&at.element),
            at.attribute.as_deref(),
            message,
        ),
    }
}

macro_rules! case {
    ($test:ident, $file:literal, $variant:literal, $line:literal, $element:expr, $attr:expr, $fragment:literal) => {
        #[test]
        fn $test() {
            let e = load_err($file);
            let (variant, line, element, attr, message) = parts(&e);
            assert_eq!(variant, $variant, "{e}");
            assert_eq!(line, $line, "{e}");
            assert_eq!(element, $element, "{e}");
            assert_eq!(attr, $attr, "{e}");
            assert!(message.contains($fragment), "{e}");
            let text = e.to_string();
            assert!(
                text.starts_with(&format!("{}:{}:", dir().join($file).display(), $line)),
                "{text}"
            );
        }
    };
}

const N: Option<&str> = None;

case!(
    not_well_formed,
    "not_well_formed.xml",
    "Xml",
    3,
    N,
    N,
    "expected 'worldbody' tag"
);
case!(dtd_entity, "dtd_entity.xml", "Xml", 1, N, N, "DTD");
case!(empty, "empty.xml", "Xml", 1, N, N, "root");
case!(
    wrong_root,
    "wrong_root.xml",
    "Invalid",
    1,
    Some("robot"),
    N,
    "root element must be <mujoco>"
);
case!(
    nan_pos,
    "nan_pos.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("pos"),
    "'nan' is not a finite number"
);
case!(
    inf_mass,
    "inf_mass.xml",
    "Invalid",
    4,
    Some("inertial"),
    Some("mass"),
    "'inf' is not a finite"
);
case!(
    pos_count,
    "pos_count.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("pos"),
    "expected 3 numbers"
);
case!(
    not_a_number,
    "not_a_number.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("pos"),
    "'1,2,3' is not a number"
);
case!(
    zero_quat,
    "zero_quat.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("quat"),
    "zero quaternion"
);
case!(
    two_orientations,
    "two_orientations.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("euler"),
    "more than one orientation"
);
case!(
    unknown_mesh,
    "unknown_mesh.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("mesh"),
    "unknown mesh 'nope'"
);
case!(
    unknown_material,
    "unknown_material.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("material"),
    "unknown material"
);
case!(
    unknown_class,
    "unknown_class.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("class"),
    "unknown default class 'nope'"
);
case!(
    unknown_childclass,
    "unknown_childclass.xml",
    "Invalid",
    3,
    Some("body"),
    Some("childclass"),
    "unknown default class"
);
case!(
    unknown_motor_joint,
    "unknown_motor_joint.xml",
    "Invalid",
    9,
    Some("motor"),
    Some("joint"),
    "unknown joint 'k'"
);
case!(
    duplicate_body,
    "duplicate_body.xml",
    "Invalid",
    4,
    Some("body"),
    Some("name"),
    "duplicate body name 'b'"
);
case!(
    duplicate_joint,
    "duplicate_joint.xml",
    "Invalid",
    5,
    Some("joint"),
    Some("name"),
    "duplicate joint name 'j'"
);
case!(
    duplicate_mesh,
    "duplicate_mesh.xml",
    "Invalid",
    4,
    Some("mesh"),
    Some("name"),
    "duplicate mesh name 'a'"
);
case!(
    negative_mass,
    "negative_mass.xml",
    "Invalid",
    4,
    Some("inertial"),
    Some("mass"),
    "non-negative"
);
case!(
    negative_geom_mass,
    "negative_geom_mass.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("mass"),
    "non-negative"
);
case!(
    bad_range,
    "bad_range.xml",
    "Invalid",
    4,
    Some("joint"),
    Some("range"),
    "lower bound 1 is above upper bound -1"
);
case!(
    zero_axis,
    "zero_axis.xml",
    "Invalid",
    4,
    Some("joint"),
    Some("axis"),
    "zero joint axis"
);
case!(
    freejoint_nested,
    "freejoint_nested.xml",
    "Invalid",
    6,
    Some("body"),
    N,
    "a free joint can only be used in a top-level body (a child of <worldbody>); 'floating' is inside 'base'"
);
case!(
    freejoint_attribute,
    "freejoint_attribute.xml",
    "Invalid",
    4,
    Some("freejoint"),
    Some("damping"),
    "unknown attribute 'damping' of <freejoint>"
);
case!(
    ball_range,
    "ball_range.xml",
    "Invalid",
    4,
    Some("joint"),
    Some("range"),
    "range[0] should be 0 in a ball joint"
);
case!(
    too_many_dofs,
    "too_many_dofs.xml",
    "Invalid",
    3,
    Some("body"),
    N,
    "more than 6 DoFs in body 'b' (7"
);
case!(
    tendon_unknown_joint,
    "tendon_unknown_joint.xml",
    "Invalid",
    10,
    Some("joint"),
    Some("joint"),
    "unknown joint 'nope'"
);
case!(
    tendon_empty,
    "tendon_empty.xml",
    "Invalid",
    9,
    Some("fixed"),
    N,
    "path cannot be empty"
);
case!(
    tendon_bad_range,
    "tendon_bad_range.xml",
    "Invalid",
    9,
    Some("fixed"),
    Some("range"),
    "lower bound 0.5 is above upper bound -0.5"
);
case!(
    tendon_spatial,
    "tendon_spatial.xml",
    "Unsupported",
    9,
    Some("spatial"),
    N,
    "spatial tendons"
);
case!(
    equality_no_joint,
    "equality_no_joint.xml",
    "Invalid",
    9,
    Some("joint"),
    N,
    "needs 'joint1'"
);
case!(
    equality_unknown_body,
    "equality_unknown_body.xml",
    "Invalid",
    9,
    Some("connect"),
    Some("body1"),
    "unknown body 'nope'"
);
case!(
    equality_polycoef_count,
    "equality_polycoef_count.xml",
    "Invalid",
    9,
    Some("joint"),
    Some("polycoef"),
    "expected 5 numbers"
);
case!(
    equality_connect_no_anchor,
    "equality_connect_no_anchor.xml",
    "Invalid",
    9,
    Some("connect"),
    N,
    "needs an 'anchor'"
);
case!(
    include,
    "include.xml",
    "Unsupported",
    2,
    Some("include"),
    N,
    "file inclusion"
);
case!(
    bad_joint_type,
    "bad_joint_type.xml",
    "Invalid",
    4,
    Some("joint"),
    Some("type"),
    "'hinged' is not one of"
);
case!(
    sphere_without_size,
    "sphere_without_size.xml",
    "Invalid",
    4,
    Some("geom"),
    N,
    "must be positive"
);
case!(
    inertial_without_mass,
    "inertial_without_mass.xml",
    "Invalid",
    4,
    Some("inertial"),
    N,
    "'mass'"
);
case!(
    fullinertia_not_psd,
    "fullinertia_not_psd.xml",
    "Invalid",
    4,
    Some("inertial"),
    Some("fullinertia"),
    "positive semi-definite"
);
case!(
    inertia_triangle,
    "inertia_triangle.xml",
    "Invalid",
    4,
    Some("inertial"),
    Some("diaginertia"),
    "A + B >= C"
);
case!(
    bad_angle_unit,
    "bad_angle_unit.xml",
    "Invalid",
    2,
    Some("compiler"),
    Some("angle"),
    "'grad'"
);
case!(
    bad_eulerseq,
    "bad_eulerseq.xml",
    "Invalid",
    2,
    Some("compiler"),
    Some("eulerseq"),
    "3 characters"
);
case!(
    duplicate_default_class,
    "duplicate_default_class.xml",
    "Invalid",
    4,
    Some("default"),
    Some("class"),
    "duplicate default class 'a'"
);
case!(
    nested_default_without_class,
    "nested_default_without_class.xml",
    "Invalid",
    3,
    Some("default"),
    N,
    "needs a 'class'"
);
case!(
    limited_without_range,
    "limited_without_range.xml",
    "Invalid",
    4,
    Some("joint"),
    N,
    "no 'range'"
);
case!(
    bad_ctrlrange,
    "bad_ctrlrange.xml",
    "Invalid",
    9,
    Some("motor"),
    Some("ctrlrange"),
    "a limited ctrl range needs lower < upper, got [1, -1]"
);
case!(
    bad_gaintype,
    "bad_gaintype.xml",
    "Invalid",
    9,
    Some("general"),
    Some("gaintype"),
    "'spring' is not one of fixed, affine"
);
case!(
    actuator_dyntype,
    "actuator_dyntype.xml",
    "Unsupported",
    9,
    Some("general"),
    Some("dyntype"),
    "actuator dynamics"
);
case!(
    default_actuator_dyntype,
    "default_actuator_dyntype.xml",
    "Unsupported",
    3,
    Some("general"),
    Some("dyntype"),
    "actuator dynamics"
);
case!(
    actuator_muscle_gain,
    "actuator_muscle_gain.xml",
    "Unsupported",
    9,
    Some("general"),
    Some("gaintype"),
    "only fixed and affine"
);
case!(
    biasprm_count,
    "biasprm_count.xml",
    "Invalid",
    9,
    Some("general"),
    Some("biasprm"),
    "expected 0 to 10 numbers"
);
case!(
    negative_kv,
    "negative_kv.xml",
    "Invalid",
    9,
    Some("position"),
    Some("kv"),
    "kv cannot be negative"
);
case!(
    kv_and_dampratio,
    "kv_and_dampratio.xml",
    "Invalid",
    9,
    Some("position"),
    Some("dampratio"),
    "kv and dampratio cannot both be defined"
);
case!(
    actuator_unknown_tendon,
    "actuator_unknown_tendon.xml",
    "Invalid",
    9,
    Some("motor"),
    Some("tendon"),
    "unknown tendon 't'"
);
case!(
    muscle_actuator,
    "muscle_actuator.xml",
    "Unsupported",
    9,
    Some("muscle"),
    N,
    "actuator <muscle>"
);
case!(
    inheritrange_unlimited,
    "inheritrange_unlimited.xml",
    "Invalid",
    9,
    Some("position"),
    Some("joint"),
    "inheritrange is used but 'j' has no range"
);
case!(
    joint_in_worldbody,
    "joint_in_worldbody.xml",
    "Invalid",
    3,
    Some("joint"),
    N,
    "not allowed in <worldbody>"
);
case!(
    bad_default_value,
    "bad_default_value.xml",
    "Invalid",
    3,
    Some("joint"),
    Some("damping"),
    "inherited from default class 'main'"
);
case!(
    bad_bool,
    "bad_bool.xml",
    "Invalid",
    2,
    Some("compiler"),
    Some("autolimits"),
    "'yes' is not 'true' or 'false'"
);
case!(
    bad_integrator,
    "bad_integrator.xml",
    "Invalid",
    2,
    Some("option"),
    Some("integrator"),
    "'Verlet'"
);
case!(
    negative_timestep,
    "negative_timestep.xml",
    "Invalid",
    2,
    Some("option"),
    Some("timestep"),
    "positive"
);
case!(
    fromto_points_coincide,
    "fromto_points_coincide.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("fromto"),
    "coincide"
);
case!(
    bad_integer,
    "bad_integer.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("contype"),
    "not an integer"
);

case!(
    geom_mass_overflow,
    "geom_mass_overflow.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("size"),
    "overflows"
);
case!(
    fullinertia_overflow,
    "fullinertia_overflow.xml",
    "Invalid",
    4,
    Some("inertial"),
    Some("fullinertia"),
    "positive semi-definite"
);
case!(
    body_inertia_overflow,
    "body_inertia_overflow.xml",
    "Invalid",
    3,
    Some("body"),
    N,
    "not finite"
);

case!(
    massless_moving_body,
    "massless_moving_body.xml",
    "Invalid",
    3,
    Some("body"),
    N,
    "moves (has joints)"
);
case!(
    point_mass_moving_body,
    "point_mass_moving_body.xml",
    "Invalid",
    3,
    Some("body"),
    N,
    "no rotational inertia"
);

case!(
    site_fromto_sphere,
    "site_fromto_sphere.xml",
    "Invalid",
    3,
    Some("site"),
    Some("fromto"),
    "capsule, cylinder, box or ellipsoid site"
);
case!(
    geom_fromto_sphere,
    "geom_fromto_sphere.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("fromto"),
    "capsule, cylinder, box or ellipsoid geom"
);

#[test]
fn missing_file_is_io_error() {
    let e = load_err("does_not_exist.xml");
    assert!(matches!(e, MjcfError::Io { .. }), "{e}");
}

/// Every file of the corpus errors (without panicking), and each has its own case above.
#[test]
fn whole_corpus_errors_without_panic() {
    let mut n = 0;
    for entry in std::fs::read_dir(dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "xml") {
            continue;
        }
        let name = path.display().to_string();
        let r = std::panic::catch_unwind(|| load_file(&path, &LoadOptions::default()));
        match r {
            Ok(Err(_)) => n += 1,
            Ok(Ok(_)) => panic!("{name} loaded"),
            Err(_) => panic!("{name} panicked"),
        }
    }
    assert!(n >= 62, "corpus has {n} files");
}
