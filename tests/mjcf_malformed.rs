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
        // Several problems: the first one's parts.
        MjcfError::Several(all) => match all.first() {
            Some(first) => parts(first),
            None => ("Several", 0, None, None, ""),
        },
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
    material_shininess_range,
    "material_shininess_range.xml",
    "Invalid",
    3,
    Some("material"),
    Some("shininess"),
    "must be between 0 and 1"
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
    tendon_spatial_unknown_site,
    "tendon_spatial_unknown_site.xml",
    "Invalid",
    10,
    Some("site"),
    Some("site"),
    "unknown site 's'"
);
case!(
    tendon_wrap,
    "tendon_wrap.xml",
    "Unsupported",
    13,
    Some("geom"),
    N,
    "<geom> in a spatial tendon (wrapping and pulleys"
);
case!(
    tendon_one_site,
    "tendon_one_site.xml",
    "Invalid",
    10,
    Some("spatial"),
    N,
    "a spatial tendon needs at least two <site>s"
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
    include_missing,
    "include.xml",
    "Invalid",
    2,
    Some("include"),
    Some("file"),
    "cannot open included file 'other.xml'"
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
    keyframe_qpos_length,
    "keyframe_qpos_length.xml",
    "Invalid",
    4,
    Some("key"),
    Some("qpos"),
    "qpos of key 0 ('home') has 3 numbers, expected at most 2"
);
case!(
    frictionloss_not_a_number,
    "frictionloss_not_a_number.xml",
    "Invalid",
    3,
    Some("joint"),
    Some("frictionloss"),
    "'much' is not a number"
);
case!(
    fluidshape_ellipsoid,
    "fluidshape_ellipsoid.xml",
    "Unsupported",
    4,
    Some("geom"),
    Some("fluidshape"),
    "MuJoCo's ellipsoid fluid model"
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

// Contact parameters (geoms, <contact> pairs and excludes, <option>): MuJoCo 4.0.1 refuses the condims,
// counts, unknown names, missing attributes, keywords and non-integers too; it accepts negative friction, margin,
// gap, o_margin, ccd values, impratio <= 0 and NaN, which this loader refuses (see mjcf/compile/contact.rs).
case!(
    geom_bad_condim,
    "geom_bad_condim.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("condim"),
    "condim must be 1, 3, 4 or 6, got 2"
);
case!(
    geom_negative_friction,
    "geom_negative_friction.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("friction"),
    "friction must be non-negative, number 2 is -0.1"
);
case!(
    geom_friction_count,
    "geom_friction_count.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("friction"),
    "expected 1 to 3 numbers"
);
case!(
    geom_negative_margin,
    "geom_negative_margin.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("margin"),
    "margin must be non-negative, got -0.01"
);
case!(
    geom_negative_gap,
    "geom_negative_gap.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("gap"),
    "gap must be non-negative, got -0.001"
);
case!(
    geom_nan_solref,
    "geom_nan_solref.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("solref"),
    "'nan' is not a finite number"
);
case!(
    geom_priority_not_integer,
    "geom_priority_not_integer.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("priority"),
    "'0.5' is not an integer"
);
case!(
    default_geom_bad_condim,
    "default_geom_bad_condim.xml",
    "Invalid",
    4,
    Some("geom"),
    Some("condim"),
    "got 5 (inherited from default class 'c')"
);
case!(
    default_pair_bad_friction,
    "default_pair_bad_friction.xml",
    "Invalid",
    3,
    Some("pair"),
    Some("friction"),
    "'inf' is not a finite number (inherited from default class 'main')"
);
case!(
    pair_unknown_geom,
    "pair_unknown_geom.xml",
    "Invalid",
    10,
    Some("pair"),
    Some("geom2"),
    "unknown geom 'flor'"
);
case!(
    pair_missing_geom,
    "pair_missing_geom.xml",
    "Invalid",
    10,
    Some("pair"),
    N,
    "missing required attribute 'geom2'"
);
case!(
    pair_bad_condim,
    "pair_bad_condim.xml",
    "Invalid",
    10,
    Some("pair"),
    Some("condim"),
    "condim must be 1, 3, 4 or 6, got 0"
);
case!(
    pair_negative_friction,
    "pair_negative_friction.xml",
    "Invalid",
    10,
    Some("pair"),
    Some("friction"),
    "friction must be non-negative, number 5 is -0.0001"
);
case!(
    pair_negative_margin,
    "pair_negative_margin.xml",
    "Invalid",
    10,
    Some("pair"),
    Some("margin"),
    "margin must be non-negative, got -1"
);
case!(
    pair_duplicate_name,
    "pair_duplicate_name.xml",
    "Invalid",
    10,
    Some("pair"),
    Some("name"),
    "duplicate pair name 'p'"
);
case!(
    exclude_unknown_body,
    "exclude_unknown_body.xml",
    "Invalid",
    10,
    Some("exclude"),
    Some("body2"),
    "unknown body 'c'"
);
case!(
    exclude_missing_body,
    "exclude_missing_body.xml",
    "Invalid",
    10,
    Some("exclude"),
    N,
    "missing required attribute 'body2'"
);
case!(
    option_bad_cone,
    "option_bad_cone.xml",
    "Invalid",
    2,
    Some("option"),
    Some("cone"),
    "'conic' is not one of pyramidal, elliptic"
);
case!(
    option_impratio_zero,
    "option_impratio_zero.xml",
    "Invalid",
    2,
    Some("option"),
    Some("impratio"),
    "impratio must be positive, got 0"
);
case!(
    option_negative_o_margin,
    "option_negative_o_margin.xml",
    "Invalid",
    2,
    Some("option"),
    Some("o_margin"),
    "o_margin must be non-negative"
);
case!(
    option_o_friction_count,
    "option_o_friction_count.xml",
    "Invalid",
    2,
    Some("option"),
    Some("o_friction"),
    "expected 1 to 5 numbers"
);
case!(
    option_negative_ccd_iterations,
    "option_negative_ccd_iterations.xml",
    "Invalid",
    2,
    Some("option"),
    Some("ccd_iterations"),
    "ccd_iterations must be a non-negative integer, got -5"
);
case!(
    option_negative_ccd_tolerance,
    "option_negative_ccd_tolerance.xml",
    "Invalid",
    2,
    Some("option"),
    Some("ccd_tolerance"),
    "ccd_tolerance must be non-negative"
);

#[test]
fn missing_file_is_io_error() {
    let e = load_err("does_not_exist.xml");
    assert!(matches!(e, MjcfError::Io { .. }), "{e}");
}

// As MuJoCo 4.0.1 ("mesh 'flat' has coplanar vertices, cannot compute convex hull"): a geom that collides
// needs its mesh's 3-D convex hull, which a flat mesh has not; the error names the mesh and its file.
case!(
    collision_mesh_coplanar,
    "collision_mesh_coplanar.xml",
    "Invalid",
    10,
    Some("geom"),
    Some("mesh"),
    "flat_square.obj"
);

/// The same flat mesh on a geom that collides with nothing is only drawn: it loads, without a hull (MuJoCo 4.0.1
/// loads it too).
#[test]
fn collision_mesh_coplanar_visual_only_loads() {
    let meshes = dir().join("../contact_meshes");
    let text = std::fs::read_to_string(dir().join("collision_mesh_coplanar.xml"))
        .unwrap()
        .replace("mesh=\"flat\"/>", "mesh=\"flat\" contype=\"0\" conaffinity=\"0\"/>")
        .replace("../contact_meshes", &meshes.display().to_string());
    let d = Scratch::new("visual-flat");
    let file = d.write("visual_flat.xml", text.as_bytes());
    let loaded = load_file(&file, &LoadOptions::default()).expect("a visual-only flat mesh loads");
    assert!(loaded.model.meshes[0].hull.is_none());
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
    assert!(n >= 99, "corpus has {n} files");
}

/// A scratch directory for malformed inputs made of several files (removed when dropped).
struct Scratch(PathBuf);
impl Scratch {
    fn new(tag: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("impedance-malformed-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
    fn err(&self, main: &Path) -> MjcfError {
        match load_file(main, &LoadOptions::default()) {
            Ok(_) => panic!("{}: loaded, expected an error", main.display()),
            Err(e) => e,
        }
    }
}
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn include_cycle() {
    let d = Scratch::new("cycle");
    let a = d.write("a.xml", b"<mujoco>\n  <include file=\"b.xml\"/>\n</mujoco>");
    let b = d.write("b.xml", b"<mujoco>\n\n  <include file=\"a.xml\"/>\n</mujoco>");
    let e = d.err(&a);
    assert_eq!(
        parts(&e),
        ("Invalid", 3, Some("include"), Some("file"), parts(&e).4),
        "{e}"
    );
    let (a, b) = (a.display().to_string(), b.display().to_string());
    assert!(e.to_string().starts_with(&format!("{b}:3:")), "{e}");
    assert!(
        e.to_string().contains(&format!("include cycle: {a} → {b} → {a}")),
        "{e}"
    );
}

#[test]
fn include_too_deep() {
    let d = Scratch::new("deep");
    for k in 0..20 {
        d.write(
            &format!("f{k}.xml"),
            format!("<mujoco><include file=\"f{}.xml\"/></mujoco>", k + 1).as_bytes(),
        );
    }
    let e = d.err(&d.0.join("f0.xml"));
    assert_eq!(parts(&e).0, "Invalid", "{e}");
    assert!(e.to_string().contains("includes nested deeper than 16 files"), "{e}");
    assert!(
        e.to_string().starts_with(&d.0.join("f16.xml").display().to_string()),
        "{e}"
    );
}

/// A model with one moving body whose inertia comes from the mesh `file`, written as `bytes`.
fn mesh_model(d: &Scratch, file: &str, bytes: &[u8]) -> PathBuf {
    d.write(file, bytes);
    d.write(
        "model.xml",
        format!(
            "<mujoco>\n  <asset>\n    <mesh name=\"m\" file=\"{file}\"/>\n  </asset>\n  <worldbody>\n    <body><joint/>\
             <geom type=\"mesh\" mesh=\"m\"/></body>\n  </worldbody>\n</mujoco>"
        )
        .as_bytes(),
    )
}

fn assert_mesh_error(e: &MjcfError, file: &Path, fragment: &str) {
    let (variant, line, element, attr, message) = parts(e);
    assert_eq!(
        (variant, line, element, attr),
        ("Invalid", 3, Some("mesh"), Some("file")),
        "{e}"
    );
    assert!(message.contains(&format!("{}: {fragment}", file.display())), "{e}");
}

#[test]
fn mesh_truncated_binary_stl() {
    let d = Scratch::new("stl");
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&4u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 150]);
    let main = mesh_model(&d, "t.stl", &stl);
    assert_mesh_error(
        &d.err(&main),
        &d.0.join("t.stl"),
        "binary STL file with 4 triangles must have 284 bytes, it has 234",
    );
}

#[test]
fn mesh_coordinates_beyond_2_30_are_refused_by_the_loader_and_for_drawing() {
    // issue 19: a tetrahedron with a 3e38 vertex (finite in f32): `info` refused it while `render --meshes`
    // drew nothing without a word; both refuse it now, each naming the file
    let d = Scratch::new("huge");
    let v: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [3e38, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&4u32.to_le_bytes());
    for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        stl.extend_from_slice(&[0u8; 12]);
        for k in f {
            for c in v[k] {
                stl.extend_from_slice(&c.to_le_bytes());
            }
        }
        stl.extend_from_slice(&[0u8; 2]);
    }
    let main = mesh_model(&d, "huge.stl", &stl);
    let e = d.err(&main).to_string();
    assert!(e.contains("huge.stl") && e.contains("2^30"), "{e}");
    let draw = impedance_lab::meshes::load_stl(&stl, [1.0; 3], "huge.stl")
        .unwrap_err()
        .to_string();
    assert!(draw.contains("huge.stl") && draw.contains("2^30"), "{draw}");
}

#[test]
fn mesh_obj_face_index_out_of_range() {
    let d = Scratch::new("obj");
    let main = mesh_model(&d, "o.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 -7\n");
    assert_mesh_error(
        &d.err(&main),
        &d.0.join("o.obj"),
        "line 6: vertex index -7 is out of range (4 vertices read)",
    );
}

#[test]
fn mesh_empty() {
    let d = Scratch::new("empty");
    let main = mesh_model(&d, "e.obj", b"# nothing\n");
    assert_mesh_error(&d.err(&main), &d.0.join("e.obj"), "the mesh has no triangles");
    let main = mesh_model(&d, "e.stl", b"");
    assert_mesh_error(&d.err(&main), &d.0.join("e.stl"), "the STL file is empty");
}

/// `inertia="convex"` on a mesh whose vertices have no 3-D convex hull: MuJoCo's refusal (coplanar, collinear).
#[test]
fn mesh_convex_hull_degenerate() {
    let d = Scratch::new("convexflat");
    for (bytes, words) in [
        (
            &b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"[..],
            "coplanar vertices, cannot compute convex hull",
        ),
        (
            &b"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 1 3 4\n"[..],
            "collinear vertices, cannot compute convex hull",
        ),
    ] {
        d.write("flat.obj", bytes);
        let main = d.write(
            "model.xml",
            b"<mujoco>\n  <asset>\n    <mesh name=\"m\" file=\"flat.obj\" inertia=\"convex\"/>\n  </asset>\n  \
              <worldbody>\n    <body><joint/><geom type=\"mesh\" mesh=\"m\"/></body>\n  </worldbody>\n</mujoco>",
        );
        let e = d.err(&main);
        let (variant, line, element, attr, message) = parts(&e);
        assert_eq!(
            (variant, line, element, attr),
            ("Invalid", 3, Some("mesh"), Some("file")),
            "{e}"
        );
        assert!(
            message.contains(&format!("mesh 'm' ({}): {words}", d.0.join("flat.obj").display())),
            "{e}"
        );
    }
}

#[test]
fn mesh_not_a_mesh() {
    let d = Scratch::new("notmesh");
    let main = mesh_model(
        &d,
        "x.stl",
        b"PK\x03\x04 this is a zip archive, not a mesh at all; it is long enough for a binary STL header: 0123456789",
    );
    assert_mesh_error(
        &d.err(&main),
        &d.0.join("x.stl"),
        "binary STL file with 1701322828 triangles must have 85066141484 bytes, it has 100 (truncated or not an STL file)",
    );
}

#[test]
fn several_unsupported_features_are_all_reported() {
    let d = Scratch::new("several");
    let main = d.write(
        "m.xml",
        b"<mujoco>\n  <worldbody>\n    <body><joint/><geom size=\"1\"/><composite type=\"grid\"/></body>\n    \
          <body><joint/><geom type=\"sdf\" size=\"1\"/></body>\n  </worldbody>\n  <tendon><spatial><pulley divisor=\"2\"/>\
          <site site=\"s\"/></spatial></tendon>\n</mujoco>",
    );
    let e = d.err(&main);
    let MjcfError::Several(all) = &e else { panic!("{e}") };
    let lines: Vec<u32> = all.iter().map(MjcfError::line).collect();
    assert_eq!(lines, [3, 4, 6], "{e}");
    let text = e.to_string();
    assert_eq!(text.lines().count(), 4, "{text}");
    assert!(text.starts_with("3 problems:\n"), "{text}");
}
case!(
    sensor_unknown_site,
    "sensor_unknown_site.xml",
    "Invalid",
    13,
    Some("touch"),
    Some("site"),
    "unknown site 'nope'"
);
case!(
    sensor_unknown_joint,
    "sensor_unknown_joint.xml",
    "Invalid",
    13,
    Some("jointpos"),
    Some("joint"),
    "unknown joint 'nope'"
);
case!(
    sensor_unknown_actuator,
    "sensor_unknown_actuator.xml",
    "Invalid",
    13,
    Some("actuatorfrc"),
    Some("actuator"),
    "unknown actuator 'nope'"
);
case!(
    sensor_negative_noise,
    "sensor_negative_noise.xml",
    "Invalid",
    13,
    Some("force"),
    Some("noise"),
    "must be non-negative"
);
case!(
    sensor_negative_cutoff,
    "sensor_negative_cutoff.xml",
    "Invalid",
    13,
    Some("jointvel"),
    Some("cutoff"),
    "must be non-negative"
);
case!(
    sensor_quat_cutoff,
    "sensor_quat_cutoff.xml",
    "Invalid",
    13,
    Some("framequat"),
    Some("cutoff"),
    "quaternion or axis sensor cannot have a cutoff"
);
case!(
    sensor_unknown_objname,
    "sensor_unknown_objname.xml",
    "Invalid",
    13,
    Some("framepos"),
    Some("objname"),
    "unknown geom 'nope'"
);
case!(
    sensor_refname_without_reftype,
    "sensor_refname_without_reftype.xml",
    "Invalid",
    13,
    Some("framelinvel"),
    Some("refname"),
    "'refname' needs 'reftype'"
);
case!(
    sensor_no_site,
    "sensor_no_site.xml",
    "Invalid",
    13,
    Some("touch"),
    N,
    "needs a 'site'"
);
case!(
    sensor_ball_joint,
    "sensor_ball_joint.xml",
    "Invalid",
    9,
    Some("jointvel"),
    Some("joint"),
    "a joint sensor needs a hinge or slide joint"
);
case!(
    sensor_rangefinder,
    "sensor_rangefinder.xml",
    "Unsupported",
    13,
    Some("rangefinder"),
    N,
    "size in sensordata depends on its settings"
);
case!(
    sensor_delay,
    "sensor_delay.xml",
    "Unsupported",
    13,
    Some("jointpos"),
    Some("delay"),
    "sampling history"
);
case!(
    sensor_user_dim_overflow,
    "sensor_user_dim_overflow.xml",
    "Invalid",
    9,
    Some("user"),
    N,
    "more than the 8388608 numbers"
);
