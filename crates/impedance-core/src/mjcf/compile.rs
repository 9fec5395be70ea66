//! From the parsed document to a [`Model`]: compiler settings, options, assets, the body tree (joints, geoms,
//! sites, inertias) and motors.

mod constraints;
mod keyframes;

use super::defaults::{ACTUATOR_TAGS, ClassDef, Defaults, MAX_DEPTH};
use super::error::MjcfError;
use super::inertia::{self, Part};
use super::meshinertia::MeshInertia;
use super::orientation as ori;
use super::parse::{AttrVal, Ctx, Elem, Node, at, at_attr, check_attrs, orient_names};
use super::source::Files;
use crate::model::{
    Actuator, ActuatorKind, BiasKind, Body, GainKind, Geom, GeomKind, Inertial, Integrator, Joint, JointKind, Material,
    Mesh, Model, NPRM, Options, Site, Tendon, Transmission, WORLD,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum InertiaFromGeom {
    False,
    True,
    Auto,
}

/// MuJoCo's actuator spec (`mjsActuator`), the part this engine models: what a default class holds and what each
/// actuator element edits. Mechanical attributes stay as written (they are read where the actuator is compiled).
#[derive(Debug, Clone)]
struct ActSpec<'a> {
    kind: ActuatorKind,
    gain: GainKind,
    bias: BiasKind,
    gainprm: [f64; NPRM],
    biasprm: [f64; NPRM],
    inheritrange: f64,
    /// Control models this engine does not simulate, kept until a shortcut resets the control model; refused
    /// when an actuator uses them.
    unsupported_dyn: Option<AttrVal<'a>>,
    unsupported_gain: Option<AttrVal<'a>>,
    unsupported_bias: Option<AttrVal<'a>>,
    unsupported_element: Option<Node<'a>>,
    gear: Option<AttrVal<'a>>,
    ctrlrange: Option<AttrVal<'a>>,
    ctrllimited: Option<AttrVal<'a>>,
    forcerange: Option<AttrVal<'a>>,
    forcelimited: Option<AttrVal<'a>>,
    damping: Option<AttrVal<'a>>,
    armature: Option<AttrVal<'a>>,
}

impl<'a> ActSpec<'a> {
    /// MuJoCo's default actuator: a general actuator with gain 1 and no bias.
    fn fresh() -> Self {
        let mut gainprm = [0.0; NPRM];
        gainprm[0] = 1.0;
        Self {
            kind: ActuatorKind::General,
            gain: GainKind::Fixed,
            bias: BiasKind::None,
            gainprm,
            biasprm: [0.0; NPRM],
            inheritrange: 0.0,
            unsupported_dyn: None,
            unsupported_gain: None,
            unsupported_bias: None,
            unsupported_element: None,
            gear: None,
            ctrlrange: None,
            ctrllimited: None,
            forcerange: None,
            forcelimited: None,
            damping: None,
            armature: None,
        }
    }

    /// A shortcut owns the control model: start it from the general defaults (MuJoCo `user_api.cc` `SetControl`).
    fn set_control(&mut self, kind: ActuatorKind) {
        let fresh = Self::fresh();
        self.kind = kind;
        self.gain = fresh.gain;
        self.bias = fresh.bias;
        self.gainprm = fresh.gainprm;
        self.biasprm = fresh.biasprm;
        self.unsupported_dyn = None;
        self.unsupported_gain = None;
        self.unsupported_bias = None;
        self.unsupported_element = None;
    }
}

/// `<compiler>` settings (MuJoCo defaults: angle in degrees, eulerseq "xyz", autolimits on).
struct Compiler<'a> {
    angle_deg: bool,
    meshdir: Option<&'a str>,
    assetdir: Option<&'a str>,
    eulerseq: [u8; 3],
    autolimits: bool,
    inertiafromgeom: InertiaFromGeom,
    inertiagrouprange: (i32, i32),
    boundmass: f64,
    boundinertia: f64,
    balanceinertia: bool,
    settotalmass: f64,
    discardvisual: bool,
    strippath: bool,
    fitaabb: bool,
}

impl Default for Compiler<'_> {
    fn default() -> Self {
        Compiler {
            angle_deg: true,
            meshdir: None,
            assetdir: None,
            eulerseq: *b"xyz",
            autolimits: true,
            inertiafromgeom: InertiaFromGeom::Auto,
            inertiagrouprange: (0, 5),
            boundmass: 0.0,
            boundinertia: 0.0,
            balanceinertia: false,
            settotalmass: -1.0,
            discardvisual: false,
            strippath: false,
            fitaabb: false,
        }
    }
}

impl Compiler<'_> {
    fn angle(&self, v: f64) -> f64 {
        if self.angle_deg { v.to_radians() } else { v }
    }
}

fn own<'a>(node: Node<'a>, name: &str) -> Option<AttrVal<'a>> {
    node.attribute_node(name).map(|a| AttrVal::of(node, a))
}

/// Compile the document rooted at `<mujoco>`.
pub(crate) fn compile<'a>(
    ctx: &mut Ctx<'a>,
    root: Node<'a>,
    files: Files<'a>,
    base_dir: &Path,
    mesh_dir_override: Option<&Path>,
) -> Result<Model, MjcfError> {
    if root.tag_name().name() != "mujoco" {
        return Err(ctx.invalid_node(root, "the root element must be <mujoco>"));
    }
    for a in root.attributes() {
        if a.name() != "model" {
            ctx.warn(
                at_attr(root, a),
                format!("<mujoco> attribute '{}' is unknown, ignored", a.name()),
            );
        }
    }
    let mut comp = Compiler::default();
    for n in ctx
        .elements(root)
        .into_iter()
        .filter(|n| n.tag_name().name() == "compiler")
    {
        read_compiler(ctx, n, &mut comp)?;
    }
    let tops: Vec<Node<'a>> = ctx
        .elements(root)
        .into_iter()
        .filter(|n| n.tag_name().name() == "default")
        .collect();
    let defs = Defaults::build(ctx, &tops)?;

    let mut opt = Options::default();
    let mut worldbodies = Vec::new();
    let mut actuators = Vec::new();
    let mut assets = Vec::new();
    let mut tendon_sections = Vec::new();
    let mut equality_sections = Vec::new();
    let mut keyframe_sections = Vec::new();
    let mut contact_flag_pos = at(root);
    // Unsupported features: all of them are reported together once the tree is read.
    let refusals = Vec::new();
    for n in ctx.elements(root) {
        match n.tag_name().name() {
            "compiler" | "default" => {}
            "option" => {
                if let Some(p) = read_option(ctx, n, &mut opt)? {
                    contact_flag_pos = p;
                }
            }
            "asset" => assets.push(n),
            "worldbody" => worldbodies.push(n),
            "actuator" => actuators.push(n),
            // Rendering and bookkeeping only, deliberately ignored; contacts are not simulated (see the warning
            // below), so `<contact>` pairs and excludes have nothing to change.
            "size" | "visual" | "statistic" | "contact" => {}
            "tendon" => tendon_sections.push(n),
            "equality" => equality_sections.push(n),
            "keyframe" => keyframe_sections.push(n),
            tag @ ("sensor" | "custom" | "extension" | "deformable") => {
                let count = ctx.elements(n).len();
                if count > 0 {
                    ctx.warn(
                        at(n),
                        format!("<{tag}> is not supported by this engine: {count} element(s) skipped"),
                    );
                }
            }
            tag => ctx.warn(at(n), format!("unknown element <{tag}> in <mujoco>, ignored")),
        }
    }

    let mesh_dir = match mesh_dir_override {
        Some(p) => p.to_path_buf(),
        None => match comp.meshdir.or(comp.assetdir) {
            Some(d) => base_dir.join(d),
            None => base_dir.to_path_buf(),
        },
    };
    let mesh_dir = files.normalised(&mesh_dir);
    let mut b = Builder {
        ctx,
        defs: &defs,
        comp: &comp,
        bodies: Vec::new(),
        joints: Vec::new(),
        geoms: Vec::new(),
        sites: Vec::new(),
        meshes: Vec::new(),
        materials: Vec::new(),
        parts: Vec::new(),
        explicit: Vec::new(),
        mesh_missing: Vec::new(),
        mesh_specs: Vec::new(),
        mesh_proc: Vec::new(),
        mesh_dir: mesh_dir.clone(),
        files,
        body_at: Vec::new(),
        names: HashMap::new(),
        act_specs: HashMap::new(),
        tendons: Vec::new(),
        in_frame: (Vector3::zeros(), UnitQuaternion::identity()),
        refusals,
    };
    for n in assets {
        b.assets(n)?;
    }
    b.bodies.push(Body {
        name: "world".into(),
        parent: WORLD,
        pos_parent: Vector3::zeros(),
        quat_parent: UnitQuaternion::identity(),
        inertial: Inertial::zero(),
        joints: 0..0,
        gravcomp: 0.0,
    });
    b.parts.push(Vec::new());
    b.explicit.push(true);
    b.mesh_missing.push(Vec::new());
    b.body_at.push(at(root));
    b.names.insert(("body", "world".to_string()), ());
    for &n in &worldbodies {
        for a in n.attributes() {
            b.ctx.warn(
                at_attr(n, a),
                format!("<worldbody> attribute '{}' is unknown, ignored", a.name()),
            );
        }
    }
    b.body_children(&worldbodies, WORLD, None, 0)?;
    b.finish_inertias()?;
    for (m, p) in b.meshes.iter_mut().zip(&b.mesh_proc) {
        if let Some(Some(p)) = p {
            m.frame_pos = p.pos;
            m.frame_quat = p.unit_quat();
            m.read = true;
        }
    }
    let mut tendons = Vec::new();
    for n in tendon_sections {
        b.tendons(n, &mut tendons)?;
    }
    let mut equalities = Vec::new();
    for n in equality_sections {
        b.equalities(n, &tendons, &mut equalities)?;
    }
    b.tendons = tendons;
    let mut acts = Vec::new();
    b.actuator_defaults()?;
    for n in actuators {
        b.actuators(n, &mut acts)?;
    }
    if !b.refusals.is_empty() {
        let mut all = std::mem::take(&mut b.refusals);
        return Err(if all.len() == 1 {
            all.remove(0)
        } else {
            MjcfError::Several(all)
        });
    }
    b.check_moving_masses()?;

    if opt.contact_enabled && !b.geoms.is_empty() {
        b.ctx.warn(
            contact_flag_pos,
            "contacts are enabled but not simulated by this engine (add <flag contact=\"disable\"/> to silence)",
        );
    }

    let (nq, nv) = b.next_joint_address();
    let mut model = Model {
        name: root.attribute("model").unwrap_or("MuJoCo Model").to_string(),
        opt,
        bodies: b.bodies,
        joints: b.joints,
        geoms: b.geoms,
        sites: b.sites,
        actuators: acts,
        meshes: b.meshes,
        materials: b.materials,
        mesh_dir,
        nq,
        nv,
        dof_parent: Vec::new(),
        dof_body: Vec::new(),
        dof_invweight0: vec![0.0; nv],
        tendons: std::mem::take(&mut b.tendons),
        equalities,
        body_invweight0: Vec::new(),
        keyframes: Vec::new(),
        tree: Default::default(),
    };
    // every tree constant (DoF chains, the constants each Data copies, invweights, tendon lengths at qpos0),
    // then what MuJoCo's compiler derives from them: equality frames at qpos0, position servos' dampratio
    model.finish();
    constraints::resolve_equality_frames(&mut model);
    resolve_dampratio(&mut model);
    model.keyframes = keyframes::keyframes(b.ctx, &keyframe_sections, &model)?;
    Ok(model)
}

/// Position servos written with `dampratio` (a positive biasprm[2]) get kv = dampratio · 2 √(kp · m), m the
/// reflected inertia (J M⁻¹ Jᵀ)⁻¹ at qpos0 = 1 / (gear² (M⁻¹)ᵢᵢ) for a joint transmission (MuJoCo's
/// `position/@dampratio`, resolved at compile time since 4.0.0); biasprm[2] becomes −kv.
fn resolve_dampratio(model: &mut Model) {
    let invweight = model.dof_invweight0.clone();
    for act in &mut model.actuators {
        // as MuJoCo 4.0.1: an affine bias whose position gain cancels the gain's constant term, either gain type
        let servo = act.bias == BiasKind::Affine && act.gainprm[0] == -act.biasprm[1];
        if !(servo && act.biasprm[2] > 0.0) {
            continue;
        }
        let minv = act.gear
            * act.gear
            * match act.transmission {
                Transmission::Joint(j) => invweight[model.joints[j].dof],
                Transmission::Tendon(t) => model.tendons[t].invweight0,
            };
        if minv > 0.0 {
            let mass = 1.0 / minv;
            act.biasprm[2] = -act.biasprm[2] * 2.0 * (act.gainprm[0] * mass).sqrt();
        }
    }
}

fn read_compiler<'a>(ctx: &mut Ctx<'a>, n: Node<'a>, c: &mut Compiler<'a>) -> Result<(), MjcfError> {
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        match a.name {
            "angle" => c.angle_deg = ctx.keyword(&a, &["radian", "degree"])? == 1,
            "meshdir" => c.meshdir = Some(a.value),
            "assetdir" => c.assetdir = Some(a.value),
            "eulerseq" => {
                let s = a.value.as_bytes();
                match <[u8; 3]>::try_from(s) {
                    Ok(seq) if seq.iter().all(|ch| b"xyzXYZ".contains(ch)) => c.eulerseq = seq,
                    _ => return Err(ctx.bad(&a, "expected 3 characters from x, y, z, X, Y, Z")),
                }
            }
            "autolimits" => c.autolimits = ctx.boolean(&a)?,
            "inertiafromgeom" => {
                c.inertiafromgeom = match ctx.keyword(&a, &["false", "true", "auto"])? {
                    0 => InertiaFromGeom::False,
                    1 => InertiaFromGeom::True,
                    _ => InertiaFromGeom::Auto,
                }
            }
            "inertiagrouprange" => {
                let v = ctx.floats(&a, 2, 2)?;
                if v.iter().any(|x| x.fract() != 0.0) {
                    return Err(ctx.bad(&a, "expected two integers"));
                }
                c.inertiagrouprange = (v[0] as i32, v[1] as i32);
            }
            "boundmass" | "boundinertia" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "must be non-negative"));
                }
                if a.name == "boundmass" {
                    c.boundmass = v
                } else {
                    c.boundinertia = v
                }
            }
            "balanceinertia" => c.balanceinertia = ctx.boolean(&a)?,
            "settotalmass" => c.settotalmass = ctx.float(&a)?,
            "discardvisual" => c.discardvisual = ctx.boolean(&a)?,
            "strippath" => c.strippath = ctx.boolean(&a)?,
            "fitaabb" => c.fitaabb = ctx.boolean(&a)?,
            "coordinate" => {
                if a.value.trim() != "local" {
                    return Err(ctx.unsupported(a.pos, "compiler", Some("coordinate"), "only local coordinates"));
                }
            }
            "fusestatic" => {
                if ctx.boolean(&a)? {
                    ctx.warn(
                        a.pos,
                        "compiler fusestatic=\"true\" is not implemented: static bodies are kept",
                    );
                }
            }
            // Rendering, compiler threads, saving inertials to XML, free-joint alignment (free joints are
            // refused): no effect on this engine's model.
            "texturedir" | "usethread" | "saveinertial" | "alignfree" => {}
            // Not in MuJoCo 4.0.1's schema (it refuses them: "unrecognized attribute"); `exactmeshinertia` is
            // now `mesh/@inertia`.
            "exactmeshinertia" | "convexhull" | "maxhullvert" => {
                return Err(ctx.bad(
                    &a,
                    "is not a <compiler> attribute in MuJoCo 4.0.1 (mesh inertia is set by <mesh inertia=...>)",
                ));
            }
            other => ctx.warn(
                a.pos,
                format!("<compiler> attribute '{other}' is not supported, ignored"),
            ),
        }
    }
    for ch in ctx.elements(n) {
        ctx.warn(
            at(ch),
            format!(
                "element <{}> in <compiler> is not supported, ignored",
                ch.tag_name().name()
            ),
        );
    }
    Ok(())
}

/// Returns the position of the contact flag when one is given.
fn read_option<'a>(ctx: &mut Ctx<'a>, n: Node<'a>, opt: &mut Options) -> Result<Option<usize>, MjcfError> {
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        match a.name {
            "timestep" => {
                let v = ctx.float(&a)?;
                if v <= 0.0 {
                    return Err(ctx.bad(&a, "timestep must be positive"));
                }
                opt.timestep_s = v;
            }
            "gravity" => opt.gravity_m_per_s2 = Vector3::from(ctx.vec3(&a)?),
            "viscosity" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "viscosity must be non-negative"));
                }
                opt.viscosity = v;
            }
            "density" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "density must be non-negative"));
                }
                opt.density_kg_per_m3 = v;
            }
            "wind" => opt.wind_m_per_s = Vector3::from(ctx.vec3(&a)?),
            "integrator" => match ctx.keyword(&a, &["Euler", "RK4", "implicit", "implicitfast"])? {
                0 => opt.integrator = Integrator::Euler,
                1 => opt.integrator = Integrator::Rk4,
                2 => {
                    opt.integrator = Integrator::ImplicitFast;
                    ctx.warn(
                        a.pos,
                        "integrator 'implicit' is not supported, using implicitfast (no Coriolis derivatives)",
                    );
                }
                _ => opt.integrator = Integrator::ImplicitFast,
            },
            other => ctx.warn(
                a.pos,
                format!("<option> attribute '{other}' is not supported by this engine, ignored"),
            ),
        }
    }
    let mut contact_pos = None;
    let mut gravity_off = false;
    for ch in ctx.elements(n) {
        if ch.tag_name().name() != "flag" {
            ctx.warn(
                at(ch),
                format!(
                    "element <{}> in <option> is not supported, ignored",
                    ch.tag_name().name()
                ),
            );
            continue;
        }
        for attr in ch.attributes() {
            let a = AttrVal::of(ch, attr);
            let enable = ctx.keyword(&a, &["disable", "enable"])? == 1;
            match a.name {
                "contact" => {
                    opt.contact_enabled = enable;
                    contact_pos = Some(a.pos);
                }
                "limit" => opt.limit_enabled = enable,
                "frictionloss" => opt.frictionloss_enabled = enable,
                "gravity" => gravity_off = !enable,
                name => {
                    const DEFAULT_ON: [&str; 18] = [
                        "constraint",
                        "equality",
                        "spring",
                        "damper",
                        "clampctrl",
                        "warmstart",
                        "filterparent",
                        "actuation",
                        "refsafe",
                        "sensor",
                        "midphase",
                        "nativeccd",
                        "eulerdamp",
                        "autoreset",
                        "passive",
                        "island",
                        "contact",
                        "limit",
                    ];
                    const DEFAULT_OFF: [&str; 6] = ["override", "energy", "fwdinv", "invdiscrete", "multiccd", "sleep"];
                    if DEFAULT_ON.contains(&name) {
                        if !enable {
                            ctx.warn(
                                a.pos,
                                format!("option flag '{name}' is not supported by this engine, ignored"),
                            );
                        }
                    } else if DEFAULT_OFF.contains(&name) {
                        if enable {
                            ctx.warn(
                                a.pos,
                                format!("option flag '{name}' is not supported by this engine, ignored"),
                            );
                        }
                    } else {
                        ctx.warn(a.pos, format!("unknown option flag '{name}', ignored"));
                    }
                }
            }
        }
    }
    if gravity_off {
        opt.gravity_m_per_s2 = Vector3::zeros();
    }
    Ok(contact_pos)
}

/// What a `<mesh>` asset says about compiling its file.
struct MeshSpec<'a> {
    mode: MeshInertia,
    refpos: [f64; 3],
    refquat: [f64; 4],
    file_attr: AttrVal<'a>,
}

struct Builder<'a, 'c> {
    ctx: &'c mut Ctx<'a>,
    defs: &'c Defaults<'a>,
    comp: &'c Compiler<'a>,
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    geoms: Vec<Geom>,
    sites: Vec<Site>,
    meshes: Vec<Mesh>,
    materials: Vec<Material>,
    /// Per body: geom mass contributions.
    parts: Vec<Vec<Part>>,
    /// Per body: has an explicit `<inertial>` (the world counts as explicit).
    explicit: Vec<bool>,
    /// Per body: the meshes (indices) whose files are absent but whose geoms would give the body mass.
    mesh_missing: Vec<Vec<usize>>,
    /// Per body: byte offset of its element (for messages about the body).
    body_at: Vec<usize>,
    /// (kind, name) of every named object, for duplicate detection.
    names: HashMap<(&'static str, String), ()>,
    /// The actuator default of each class.
    act_specs: HashMap<&'a str, ActSpec<'a>>,
    /// The compiled tendons, once the `<tendon>` sections are read (actuators may act on them).
    tendons: Vec<Tendon>,
    /// Per mesh: `inertia` mode, refpos, refquat and the `file` attribute (for messages).
    mesh_specs: Vec<MeshSpec<'a>>,
    /// Per mesh: not read yet (`None`), file absent (`Some(None)`) or compiled.
    mesh_proc: Vec<Option<Option<std::rc::Rc<super::meshinertia::Processed>>>>,
    /// Directory mesh files are read from.
    mesh_dir: PathBuf,
    /// Where mesh files are read from (disk or a set in memory).
    files: Files<'a>,
    /// Pose of the `<frame>` the element being compiled is in, in its body's frame (identity outside frames).
    in_frame: (Vector3<f64>, UnitQuaternion<f64>),
    /// Unsupported features found so far (all are reported together).
    refusals: Vec<MjcfError>,
}

impl<'a, 'c> Builder<'a, 'c> {
    /// The class an element uses: its `class`, else the inherited childclass, else "main".
    fn class_of(
        &self,
        node: Node<'a>,
        childclass: Option<&'c ClassDef<'a>>,
    ) -> Result<Option<&'c ClassDef<'a>>, MjcfError> {
        let defs: &'c Defaults<'a> = self.defs;
        if let Some(a) = own(node, "class") {
            return defs.class(self.ctx, &a).map(Some);
        }
        Ok(childclass.or(defs.main()))
    }

    fn unique(&mut self, kind: &'static str, a: Option<AttrVal<'a>>) -> Result<String, MjcfError> {
        let Some(a) = a else { return Ok(String::new()) };
        let name = a.value.to_string();
        if name.is_empty() {
            return Ok(name);
        }
        if self.names.insert((kind, name.clone()), ()).is_some() {
            return Err(self.ctx.bad(&a, format!("duplicate {kind} name '{name}'")));
        }
        Ok(name)
    }

    fn f64_or(&self, e: &Elem<'a, '_>, name: &str, default: f64) -> Result<f64, MjcfError> {
        match e.get(name) {
            Some(a) => self.ctx.float(&a),
            None => Ok(default),
        }
    }

    /// `frictionloss` (default 0): as in MuJoCo, a value ≤ 0 adds no friction-loss row; a negative one warns.
    pub(super) fn frictionloss(&mut self, e: &Elem<'a, '_>) -> Result<f64, MjcfError> {
        let f = self.f64_or(e, "frictionloss", 0.0)?;
        if f < 0.0
            && let Some(a) = e.get("frictionloss")
        {
            self.ctx
                .warn(a.pos, format!("negative frictionloss {f} has no effect (as in MuJoCo)"));
        }
        Ok(f.max(0.0))
    }

    fn nonneg(&self, e: &Elem<'a, '_>, name: &str, default: f64) -> Result<f64, MjcfError> {
        match e.get(name) {
            Some(a) => {
                let v = self.ctx.float(&a)?;
                if v < 0.0 {
                    return Err(self.ctx.bad(&a, "must be non-negative"));
                }
                Ok(v)
            }
            None => Ok(default),
        }
    }

    fn vec3_or(&self, e: &Elem<'a, '_>, name: &str, default: [f64; 3]) -> Result<Vector3<f64>, MjcfError> {
        Ok(Vector3::from(match e.get(name) {
            Some(a) => self.ctx.vec3(&a)?,
            None => default,
        }))
    }

    fn range(&self, a: &AttrVal<'a>) -> Result<(f64, f64), MjcfError> {
        let v = self.ctx.floats(a, 2, 2)?;
        if v[0] > v[1] {
            return Err(self
                .ctx
                .bad(a, format!("lower bound {} is above upper bound {}", v[0], v[1])));
        }
        Ok((v[0], v[1]))
    }

    fn rgba(&self, e: &Elem<'a, '_>, default: [f32; 4]) -> Result<[f32; 4], MjcfError> {
        match e.get("rgba") {
            Some(a) => {
                let v = self.ctx.floats(&a, 4, 4)?;
                Ok([v[0] as f32, v[1] as f32, v[2] as f32, v[3] as f32])
            }
            None => Ok(default),
        }
    }

    /// Orientation from at most one specifier, own attributes taking precedence over the class's.
    fn orientation(&self, e: &Elem<'a, '_>) -> Result<Option<UnitQuaternion<f64>>, MjcfError> {
        let mut found: Vec<AttrVal<'a>> = orient_names().iter().filter_map(|n| e.own(n)).collect();
        if found.is_empty() {
            found = orient_names()
                .iter()
                .filter_map(|n| e.class.and_then(|c| c.get(e.kind, n)))
                .collect();
        }
        let Some(a) = found.first().copied() else {
            return Ok(None);
        };
        if let Some(b) = found.get(1) {
            return Err(self.ctx.bad(
                b,
                format!("more than one orientation specifier ('{}' and '{}')", a.name, b.name),
            ));
        }
        let ctx = &*self.ctx;
        let q = match a.name {
            "quat" => {
                let v = ctx.floats(&a, 4, 4)?;
                ori::from_quat([v[0], v[1], v[2], v[3]]).ok_or_else(|| ctx.bad(&a, "zero quaternion"))?
            }
            "axisangle" => {
                let v = ctx.floats(&a, 4, 4)?;
                ori::from_axis_angle([v[0], v[1], v[2]], self.comp.angle(v[3]))
                    .ok_or_else(|| ctx.bad(&a, "zero rotation axis"))?
            }
            "euler" => {
                let v = ctx.vec3(&a)?;
                ori::from_euler(v.map(|x| self.comp.angle(x)), &self.comp.eulerseq)
            }
            "xyaxes" => {
                let v = ctx.floats(&a, 6, 6)?;
                ori::from_xyaxes([v[0], v[1], v[2], v[3], v[4], v[5]])
                    .ok_or_else(|| ctx.bad(&a, "x axis is zero or y axis is parallel to it"))?
            }
            _ => ori::from_zaxis(ctx.vec3(&a)?).ok_or_else(|| ctx.bad(&a, "zero z axis"))?,
        };
        Ok(Some(q))
    }

    fn frame(&self, e: &Elem<'a, '_>) -> Result<(Vector3<f64>, UnitQuaternion<f64>), MjcfError> {
        let pos = self.vec3_or(e, "pos", [0.0; 3])?;
        let q = self.orientation(e)?.unwrap_or_else(UnitQuaternion::identity);
        Ok((pos, q))
    }

    fn assets(&mut self, n: Node<'a>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "mesh" => {
                    check_attrs(self.ctx, ch, "mesh");
                    let e = Elem::new(ch, "mesh", self.class_of(ch, None)?);
                    let Some(file) = e.get("file") else {
                        return Err(self
                            .ctx
                            .unsupported_node(ch, "a mesh without 'file' (inline vertex data)"));
                    };
                    let mut path = PathBuf::from(file.value);
                    if self.comp.strippath
                        && let Some(f) = path.file_name()
                    {
                        path = PathBuf::from(f);
                    }
                    let name_attr = e.own("name");
                    let name = match name_attr {
                        Some(a) => a.value.to_string(),
                        None => path
                            .file_stem()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_default(),
                    };
                    if self.meshes.iter().any(|m| m.name == name) {
                        let at = name_attr.unwrap_or(file);
                        return Err(self.ctx.bad(&at, format!("duplicate mesh name '{name}'")));
                    }
                    let scale = self.vec3_or(&e, "scale", [1.0; 3])?;
                    let refpos = self.vec3_or(&e, "refpos", [0.0; 3])?;
                    let refquat = match e.get("refquat") {
                        Some(a) => {
                            let v = self.ctx.floats(&a, 4, 4)?;
                            if ori::from_quat([v[0], v[1], v[2], v[3]]).is_none() {
                                return Err(self.ctx.bad(&a, "zero quaternion"));
                            }
                            [v[0], v[1], v[2], v[3]]
                        }
                        None => [1.0, 0.0, 0.0, 0.0],
                    };
                    let mode = match e.get("inertia") {
                        Some(a) => match self.ctx.keyword(&a, &["legacy", "exact", "shell", "convex"])? {
                            0 => MeshInertia::Legacy,
                            1 => MeshInertia::Exact,
                            2 => MeshInertia::Shell,
                            _ => MeshInertia::Convex,
                        },
                        // MuJoCo 4.0.1's default (mjsMesh.inertia = mjMESH_INERTIA_LEGACY).
                        None => MeshInertia::Legacy,
                    };
                    self.mesh_specs.push(MeshSpec {
                        mode,
                        refpos: [refpos.x, refpos.y, refpos.z],
                        refquat,
                        file_attr: file,
                    });
                    self.mesh_proc.push(None);
                    self.meshes.push(Mesh {
                        name,
                        file: path,
                        scale,
                        refpos,
                        refquat: UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                            refquat[0], refquat[1], refquat[2], refquat[3],
                        )),
                        frame_pos: Vector3::zeros(),
                        frame_quat: UnitQuaternion::identity(),
                        read: false,
                    });
                }
                "material" => {
                    check_attrs(self.ctx, ch, "material");
                    let e = Elem::new(ch, "material", self.class_of(ch, None)?);
                    let Some(na) = e.own("name") else {
                        return Err(self.ctx.invalid_node(ch, "a material needs a 'name'"));
                    };
                    if self.materials.iter().any(|m| m.name == na.value) {
                        return Err(self.ctx.bad(&na, format!("duplicate material name '{}'", na.value)));
                    }
                    let rgba = self.rgba(&e, [1.0; 4])?;
                    // visual only, kept for a renderer: MuJoCo's defaults 0.5 and 0.5
                    let unit = |name: &str| -> Result<f32, MjcfError> {
                        let v = self.nonneg(&e, name, 0.5)?;
                        match e.get(name) {
                            Some(a) if v > 1.0 => Err(self.ctx.bad(&a, "must be between 0 and 1")),
                            _ => Ok(v as f32),
                        }
                    };
                    let (specular, shininess) = (unit("specular")?, unit("shininess")?);
                    let texture = e.get("texture").map(|a| a.value.to_string());
                    self.materials.push(Material {
                        name: na.value.to_string(),
                        rgba,
                        specular,
                        shininess,
                        texture,
                    });
                }
                // Textures only matter to a renderer, which reads them itself.
                "texture" => {}
                tag @ ("hfield" | "skin" | "model" | "plugin") => {
                    self.ctx
                        .warn(at(ch), format!("asset <{tag}> is not supported, ignored"));
                }
                tag => self
                    .ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <asset>, ignored")),
            }
        }
        Ok(())
    }

    /// Process the children of a body (or the world): first its own elements, then child bodies, so that
    /// joints, geoms and sites are numbered body by body in depth-first order, as MuJoCo does. Elements inside
    /// `<frame>`s count as the body's own, in document order, with the frame composed into their pose.
    fn body_children(
        &mut self,
        nodes: &[Node<'a>],
        body: usize,
        childclass: Option<&'c ClassDef<'a>>,
        depth: usize,
    ) -> Result<(), MjcfError> {
        let world = body == WORLD;
        let mut inertial_seen = false;
        let first_joint = self.joints.len();
        let mut items = Vec::new();
        let mut child_bodies = Vec::new();
        let identity = (Vector3::zeros(), UnitQuaternion::identity());
        // Several <worldbody> sections (e.g. one per included file) make one world body, as in MuJoCo.
        for &n in nodes {
            self.collect_frames(n, identity, childclass, false, 0, &mut items, &mut child_bodies)?;
        }
        for (ch, pose, childclass, in_frame) in items {
            self.in_frame = pose;
            let tag = ch.tag_name().name();
            match tag {
                "inertial" if in_frame => {
                    return Err(self.ctx.invalid_node(ch, "<inertial> is not allowed in a <frame>"));
                }
                "inertial" if !world => {
                    if inertial_seen {
                        return Err(self.ctx.invalid_node(ch, "more than one <inertial> in a body"));
                    }
                    inertial_seen = true;
                    self.inertial(ch, body)?;
                }
                "joint" if !world => self.joint(ch, body, childclass)?,
                "geom" => self.geom(ch, body, childclass)?,
                "site" => self.site(ch, body, childclass)?,
                // Rendering only.
                "camera" | "light" => {}
                "freejoint" if !world => self.freejoint(ch, body)?,
                "inertial" | "joint" | "freejoint" => {
                    return Err(self
                        .ctx
                        .invalid_node(ch, format!("<{tag}> is not allowed in <worldbody>")));
                }
                "composite" | "flexcomp" | "replicate" | "attach" | "plugin" => {
                    self.refuse(self.ctx.unsupported_node(ch, format!("<{tag}> inside a body")));
                }
                _ => self.ctx.warn(
                    at(ch),
                    format!(
                        "unknown element <{tag}> in <{}>, ignored",
                        ch.parent_element().map_or("", |p| p.tag_name().name())
                    ),
                ),
            }
        }
        self.in_frame = identity;
        if let Some(b) = self.bodies.get_mut(body) {
            b.joints = first_joint..self.joints.len();
        }
        if !world && let Some(&node) = nodes.first() {
            self.check_body_joints(node, body)?;
        }
        for (ch, pose, childclass) in child_bodies {
            self.in_frame = pose;
            self.body(ch, body, childclass, depth + 1)?;
        }
        self.in_frame = identity;
        Ok(())
    }

    /// The children of a body or `<frame>` `n` (whose pose in the body is `pose`): the body's own elements
    /// (element, frame pose, childclass, whether inside a frame) into `items`, child bodies into `bodies`.
    /// MuJoCo (XML reference, `frame`): a frame's pose (pos and one orientation specifier, in the compiler's
    /// angle unit and eulerseq) is composed into the poses of everything it holds, frames nest, and its
    /// `childclass` applies to its children; a frame adds no body.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn collect_frames(
        &mut self,
        n: Node<'a>,
        pose: (Vector3<f64>, UnitQuaternion<f64>),
        childclass: Option<&'c ClassDef<'a>>,
        in_frame: bool,
        depth: usize,
        items: &mut Vec<(
            Node<'a>,
            (Vector3<f64>, UnitQuaternion<f64>),
            Option<&'c ClassDef<'a>>,
            bool,
        )>,
        bodies: &mut Vec<(Node<'a>, (Vector3<f64>, UnitQuaternion<f64>), Option<&'c ClassDef<'a>>)>,
    ) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "body" => bodies.push((ch, pose, childclass)),
                "frame" => {
                    if depth >= MAX_DEPTH {
                        return Err(self
                            .ctx
                            .invalid_node(ch, format!("frames nested deeper than {MAX_DEPTH}")));
                    }
                    check_attrs(self.ctx, ch, "frame");
                    let cc = match own(ch, "childclass") {
                        Some(a) => {
                            let defs: &'c Defaults<'a> = self.defs;
                            Some(defs.class(self.ctx, &a)?)
                        }
                        None => childclass,
                    };
                    let (fp, fq) = self.frame(&Elem::new(ch, "frame", None))?;
                    let composed = (pose.0 + pose.1 * fp, pose.1 * fq);
                    self.collect_frames(ch, composed, cc, true, depth + 1, items, bodies)?;
                }
                _ => items.push((ch, pose, childclass, in_frame)),
            }
        }
        Ok(())
    }

    /// A pose given inside the current `<frame>` (see [`Self::collect_frames`]), in the body frame.
    fn framed(&self, pos: Vector3<f64>, quat: UnitQuaternion<f64>) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let (fp, fq) = self.in_frame;
        (fp + fq * pos, fq * quat)
    }

    /// Mesh `idx` compiled as MuJoCo compiles it (read on first use): `None` when its file is absent. A file that
    /// is there but unreadable or malformed, or a mesh MuJoCo refuses, is an error at the `<mesh>`'s `file`.
    fn mesh_processed(&mut self, idx: usize) -> Result<Option<std::rc::Rc<super::meshinertia::Processed>>, MjcfError> {
        if let Some(Some(done)) = self.mesh_proc.get(idx) {
            return Ok(done.clone());
        }
        let (Some(spec), Some(mesh)) = (self.mesh_specs.get(idx), self.meshes.get(idx)) else {
            return Ok(None);
        };
        let (file_attr, mode) = (spec.file_attr, spec.mode);
        let (refpos, refquat) = (spec.refpos, spec.refquat);
        let path = self.mesh_dir.join(&mesh.file);
        let shown = self.files.shown(&path);
        let bytes = match self.files.read_mesh(&path) {
            Ok(Some(b)) => b,
            Ok(None) => {
                if let Some(p) = self.mesh_proc.get_mut(idx) {
                    *p = Some(None);
                }
                return Ok(None);
            }
            Err(e) => return Err(self.ctx.bad(&file_attr, format!("mesh file: {e}"))),
        };
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        let data =
            super::meshfile::parse(&bytes, &ext).map_err(|m| self.ctx.bad(&file_attr, format!("{shown}: {m}")))?;
        let s = mesh.scale;
        let p = super::meshinertia::process(&data, [s.x, s.y, s.z], refpos, refquat, mode)
            .map_err(|m| self.ctx.bad(&file_attr, format!("mesh '{}' ({shown}): {m}", mesh.name)))?;
        let p = std::rc::Rc::new(p);
        if let Some(slot) = self.mesh_proc.get_mut(idx) {
            *slot = Some(Some(p.clone()));
        }
        Ok(Some(p))
    }

    /// A body taking its inertia from geoms whose mesh files are absent: refused when the body moves (its mass
    /// would be wrong), a warning when it is static.
    fn report_missing_meshes(&mut self, body: usize, missing: &[usize]) {
        let mut moves = false;
        let mut b = body;
        while b != WORLD {
            moves |= !self.bodies[b].joints.is_empty();
            b = self.bodies[b].parent;
        }
        let name = match self.bodies[body].name.as_str() {
            "" => format!("#{body}"),
            n => format!("'{n}'"),
        };
        let files: Vec<String> = missing
            .iter()
            .filter_map(|m| self.meshes.get(*m))
            .map(|m| self.files.shown(&self.mesh_dir.join(&m.file)))
            .collect();
        let at = self.body_at.get(body).copied().unwrap_or(0);
        if moves {
            let e = self.ctx.invalid(
                at,
                "body",
                None,
                format!(
                    "body {name} moves and takes its inertia from mesh geoms whose files are absent: {} (give the \
                     mesh directory, or an <inertial>)",
                    files.join(", ")
                ),
            );
            self.refuse(e);
        } else {
            self.ctx.warn(
                at,
                format!(
                    "static body {name} takes its inertia from mesh geoms whose files are absent ({}): their mass \
                     is left out",
                    files.join(", ")
                ),
            );
        }
    }

    /// Keep an unsupported feature to report with the others of the file, and go on.
    pub(super) fn refuse(&mut self, e: MjcfError) {
        self.refusals.push(e);
    }

    fn body(
        &mut self,
        n: Node<'a>,
        parent: usize,
        childclass: Option<&'c ClassDef<'a>>,
        depth: usize,
    ) -> Result<(), MjcfError> {
        if depth > MAX_DEPTH {
            return Err(self
                .ctx
                .invalid_node(n, format!("bodies nested deeper than {MAX_DEPTH}")));
        }
        check_attrs(self.ctx, n, "body");
        let childclass = match own(n, "childclass") {
            Some(a) => {
                let defs: &'c Defaults<'a> = self.defs;
                Some(defs.class(self.ctx, &a)?)
            }
            None => childclass,
        };
        let e = Elem::new(n, "body", None);
        let name = self.unique("body", e.own("name"))?;
        let (pos, quat) = self.frame(&e)?;
        let gravcomp = self.f64_or(&e, "gravcomp", 0.0)?;
        let (pos, quat) = self.framed(pos, quat);
        let idx = self.bodies.len();
        self.bodies.push(Body {
            name,
            parent,
            pos_parent: pos,
            quat_parent: quat,
            inertial: Inertial::zero(),
            joints: 0..0,
            gravcomp,
        });
        self.parts.push(Vec::new());
        self.explicit.push(false);
        self.mesh_missing.push(Vec::new());
        self.body_at.push(at(n));
        self.body_children(&[n], idx, childclass, depth)
    }

    fn inertial(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "inertial");
        let e = Elem::new(n, "inertial", None);
        let Some(pa) = e.own("pos") else {
            return Err(self.ctx.invalid_node(n, "missing required attribute 'pos'"));
        };
        let pos = Vector3::from(self.ctx.vec3(&pa)?);
        let Some(ma) = e.own("mass") else {
            return Err(self.ctx.invalid_node(n, "missing required attribute 'mass'"));
        };
        let mass = self.ctx.float(&ma)?;
        if mass < 0.0 {
            return Err(self.ctx.bad(&ma, "mass must be non-negative"));
        }
        let q = self.orientation(&e)?;
        let (diag, quat) = match (e.own("diaginertia"), e.own("fullinertia")) {
            (Some(_), Some(f)) => {
                return Err(self.ctx.bad(&f, "give either diaginertia or fullinertia, not both"));
            }
            (None, None) => {
                return Err(self.ctx.invalid_node(n, "missing 'diaginertia' or 'fullinertia'"));
            }
            (Some(d), None) => {
                let v = self.ctx.vec3(&d)?;
                if v.iter().any(|x| *x < 0.0) {
                    return Err(self.ctx.bad(&d, "inertia must be non-negative"));
                }
                (Vector3::from(v), q.unwrap_or_else(UnitQuaternion::identity))
            }
            (None, Some(f)) => {
                if q.is_some() {
                    return Err(self
                        .ctx
                        .bad(&f, "fullinertia cannot be combined with an inertial orientation"));
                }
                let v = self.ctx.floats(&f, 6, 6)?;
                let m = Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2]);
                inertia::principal(&m)
                    .ok_or_else(|| self.ctx.bad(&f, "inertia matrix is not positive semi-definite"))?
            }
        };
        let diag = self.check_inertia(diag, &e)?;
        if let Some(b) = self.bodies.get_mut(body) {
            b.inertial = Inertial {
                mass_kg: mass,
                com_body: pos,
                principal_quat_body: quat,
                principal_inertia_kg_m2: diag,
            };
        }
        if let Some(x) = self.explicit.get_mut(body) {
            *x = true;
        }
        Ok(())
    }

    /// MuJoCo's triangle-inequality check (or `balanceinertia`).
    fn check_inertia(&self, d: Vector3<f64>, e: &Elem<'a, '_>) -> Result<Vector3<f64>, MjcfError> {
        let tol = 1e-12 * (d.x + d.y + d.z);
        let ok = d.x + d.y >= d.z - tol && d.y + d.z >= d.x - tol && d.x + d.z >= d.y - tol;
        if ok {
            return Ok(d);
        }
        if self.comp.balanceinertia {
            let m = (d.x + d.y + d.z) / 3.0;
            return Ok(Vector3::new(m, m, m));
        }
        let at = e.own("diaginertia").or(e.own("fullinertia"));
        let msg = "principal inertia violates A + B >= C (use compiler balanceinertia=\"true\" to fix)";
        Err(match at {
            Some(a) => self.ctx.bad(&a, msg),
            None => self.ctx.invalid_node(e.node, msg),
        })
    }

    fn limited(&self, e: &Elem<'a, '_>, flag: &str, range: Option<AttrVal<'a>>) -> Result<bool, MjcfError> {
        let l = match e.get(flag) {
            Some(a) => self.ctx.tristate(&a)?,
            None => None,
        };
        match l {
            Some(v) => Ok(v),
            None if self.comp.autolimits => Ok(range.is_some()),
            None => match range {
                Some(r) => Err(self.ctx.bad(
                    &r,
                    format!("a range is given but '{flag}' is not, and compiler autolimits is false"),
                )),
                None => Ok(false),
            },
        }
    }

    fn joint(&mut self, n: Node<'a>, body: usize, childclass: Option<&'c ClassDef<'a>>) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "joint");
        let e = Elem::new(n, "joint", self.class_of(n, childclass)?);
        let kind = match e.get("type") {
            Some(a) => match self.ctx.keyword(&a, &["hinge", "slide", "ball", "free"])? {
                0 => JointKind::Hinge,
                1 => JointKind::Slide,
                2 => JointKind::Ball,
                _ => JointKind::Free,
            },
            None => JointKind::Hinge,
        };
        let name = self.unique("joint", e.own("name"))?;
        let pos = self.vec3_or(&e, "pos", [0.0; 3])?;
        let axis = self.vec3_or(&e, "axis", [0.0, 0.0, 1.0])?;
        let Some(axis) = ori::unit(axis) else {
            let a = e.get("axis");
            return Err(match a {
                Some(a) => self.ctx.bad(&a, "zero joint axis"),
                None => self.ctx.invalid_node(n, "zero joint axis"),
            });
        };
        let ang = |v: f64| {
            if matches!(kind, JointKind::Hinge | JointKind::Ball) {
                self.comp.angle(v)
            } else {
                v
            }
        };
        let range_attr = e.get("range");
        let limited = self.limited(&e, "limited", range_attr)?;
        let range = match range_attr {
            Some(a) => Some(self.range(&a)?),
            None => None,
        };
        // MuJoCo: a ball joint's limit is on its rotation angle, range = (0, largest angle); a free joint has none
        if kind == JointKind::Ball
            && limited
            && let (Some(a), Some((lo, _))) = (range_attr, range)
            && lo != 0.0
        {
            return Err(self.ctx.bad(
                &a,
                "range[0] should be 0 in a ball joint (its limit is on the rotation angle: range=\"0 max\")",
            ));
        }
        let range = if kind == JointKind::Free {
            None
        } else if limited {
            match range {
                Some((lo, hi)) if lo < hi => Some((ang(lo), ang(hi))),
                Some(_) => {
                    let a = range_attr.unwrap_or(AttrVal {
                        name: "range",
                        value: "",
                        pos: at(n),
                        element: "joint",
                        class: None,
                    });
                    return Err(self.ctx.bad(&a, "a limited joint needs range lower < upper"));
                }
                None => {
                    return Err(self.ctx.invalid_node(n, "joint is limited but has no 'range'"));
                }
            }
        } else {
            None
        };
        // ball and free joints have no axis, reference or spring reference (MuJoCo sets the axis to z)
        let scalar = matches!(kind, JointKind::Hinge | JointKind::Slide);
        let (qpos_adr, dof) = self.next_joint_address();
        let actfrcrange = self.joint_actfrcrange(&e)?;
        if actfrcrange.is_some()
            && !matches!(kind, JointKind::Hinge | JointKind::Slide)
            && let Some(a) = e.get("actuatorfrcrange")
        {
            return Err(self.ctx.unsupported(
                a.pos,
                "joint",
                Some("actuatorfrcrange"),
                format!("actuator force ranges on {} joints", kind.name()),
            ));
        }
        let actgravcomp = match e.get("actuatorgravcomp") {
            Some(a) => self.ctx.boolean(&a)?,
            None => false,
        };
        let (fp, fq) = self.in_frame;
        let joint = Joint {
            name,
            kind,
            body,
            pos_body: if kind == JointKind::Free {
                Vector3::zeros()
            } else {
                fp + fq * pos
            },
            axis_body: if scalar { fq * axis } else { Vector3::z() },
            range,
            damping: self.nonneg(&e, "damping", 0.0)?,
            armature: self.nonneg(&e, "armature", 0.0)?,
            stiffness: self.nonneg(&e, "stiffness", 0.0)?,
            springref: if scalar {
                ang(self.f64_or(&e, "springref", 0.0)?)
            } else {
                0.0
            },
            qpos_ref: if scalar { ang(self.f64_or(&e, "ref", 0.0)?) } else { 0.0 },
            qpos_adr,
            dof,
            solref_limit: self.solref_attr(&e, "solreflimit", crate::dynamics::SOLREF)?,
            solimp_limit: self.solimp_attr(&e, "solimplimit", crate::dynamics::SOLIMP)?,
            frictionloss: self.frictionloss(&e)?,
            solref_friction: self.solref_attr(&e, "solreffriction", crate::dynamics::SOLREF)?,
            solimp_friction: self.solimp_attr(&e, "solimpfriction", crate::dynamics::SOLIMP)?,
            actfrcrange,
            actgravcomp,
        };
        self.joints.push(joint);
        Ok(())
    }

    /// qpos and qvel addresses of the next joint: after the last one's coordinates.
    fn next_joint_address(&self) -> (usize, usize) {
        self.joints
            .last()
            .map_or((0, 0), |j| (j.qpos_range().end, j.dofs().end))
    }

    /// `<freejoint>`: a free joint with MuJoCo's defaults (no class: damping, armature and stiffness are 0).
    fn freejoint(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        for a in n.attributes() {
            let v = AttrVal::of(n, a);
            match v.name {
                "name" | "group" => {}
                "align" => {
                    if self.ctx.keyword(&v, &["false", "true", "auto"])? == 1 {
                        return Err(self.ctx.unsupported(
                            v.pos,
                            "freejoint",
                            Some("align"),
                            "aligning a free body with its inertial frame (align=\"true\")",
                        ));
                    }
                }
                other => {
                    return Err(self.ctx.bad(&v, format!("unknown attribute '{other}' of <freejoint>")));
                }
            }
        }
        let name = self.unique("joint", own(n, "name"))?;
        let (qpos_adr, dof) = self.next_joint_address();
        self.joints.push(Joint {
            name,
            kind: JointKind::Free,
            body,
            pos_body: Vector3::zeros(),
            axis_body: Vector3::z(),
            range: None,
            damping: 0.0,
            armature: 0.0,
            stiffness: 0.0,
            springref: 0.0,
            qpos_ref: 0.0,
            qpos_adr,
            dof,
            solref_limit: crate::dynamics::SOLREF,
            solimp_limit: crate::dynamics::SOLIMP,
            frictionloss: 0.0,
            solref_friction: crate::dynamics::SOLREF,
            solimp_friction: crate::dynamics::SOLIMP,
            actfrcrange: None,
            actgravcomp: false,
        });
        Ok(())
    }

    /// MuJoCo's rules for a body's joints: a free joint only in a child of the world and alone, at most 6 DoFs.
    fn check_body_joints(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        let Some(b) = self.bodies.get(body) else { return Ok(()) };
        let joints = &self.joints[b.joints.clone()];
        let dofs: usize = joints.iter().map(|j| j.kind.nv()).sum();
        if joints.iter().any(|j| j.kind == JointKind::Free) && b.parent != WORLD {
            return Err(self.ctx.invalid_node(
                n,
                format!(
                    "a free joint can only be used in a top-level body (a child of <worldbody>); '{}' is inside '{}'",
                    b.name, self.bodies[b.parent].name
                ),
            ));
        }
        if dofs > 6 {
            return Err(self.ctx.invalid_node(
                n,
                format!(
                    "more than 6 DoFs in body '{}' ({dofs}; a free joint must be its body's only joint)",
                    b.name
                ),
            ));
        }
        Ok(())
    }

    /// `fromto` on capsule/cylinder/box/ellipsoid: centre, orientation (z along the segment) and half-length.
    fn fromto(&self, a: &AttrVal<'a>) -> Result<(Vector3<f64>, UnitQuaternion<f64>, f64), MjcfError> {
        let v = self.ctx.floats(a, 6, 6)?;
        let from = Vector3::new(v[0], v[1], v[2]);
        let to = Vector3::new(v[3], v[4], v[5]);
        // MuJoCo points the frame's z axis from `to` towards `from`.
        let d = from - to;
        let q = ori::from_zaxis([d.x, d.y, d.z]).ok_or_else(|| self.ctx.bad(a, "the two points coincide"))?;
        Ok(((from + to) * 0.5, q, d.norm() * 0.5))
    }

    fn geom(&mut self, n: Node<'a>, body: usize, childclass: Option<&'c ClassDef<'a>>) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "geom");
        let e = Elem::new(n, "geom", self.class_of(n, childclass)?);
        let type_attr = e.get("type");
        let kind = match type_attr {
            Some(a) => {
                const T: [&str; 9] = [
                    "plane",
                    "sphere",
                    "capsule",
                    "ellipsoid",
                    "cylinder",
                    "box",
                    "mesh",
                    "hfield",
                    "sdf",
                ];
                match self.ctx.keyword(&a, &T)? {
                    0 => GeomKind::Plane,
                    1 => GeomKind::Sphere,
                    2 => GeomKind::Capsule,
                    3 => GeomKind::Ellipsoid,
                    4 => GeomKind::Cylinder,
                    5 => GeomKind::Box,
                    6 => GeomKind::Mesh,
                    _ => {
                        let e = self.ctx.unsupported(
                            a.pos,
                            a.element,
                            Some("type"),
                            format!("geom type '{}'", a.value.trim()),
                        );
                        self.refuse(e);
                        return Ok(());
                    }
                }
            }
            None => GeomKind::Sphere,
        };
        let name = self.unique("geom", e.own("name"))?;
        let mut size = [0.0; 3];
        let size_attr = e.get("size");
        if let Some(a) = size_attr {
            for (s, v) in size.iter_mut().zip(self.ctx.floats(&a, 1, 3)?) {
                *s = v;
            }
        }
        let (mut pos, mut quat) = self.frame(&e)?;
        let fromto = e.get("fromto");
        if let Some(a) = fromto
            && e.get("mesh").is_none()
        {
            let (p, q, half) = match kind {
                GeomKind::Capsule | GeomKind::Cylinder | GeomKind::Box | GeomKind::Ellipsoid => self.fromto(&a)?,
                _ => {
                    return Err(self
                        .ctx
                        .bad(&a, "fromto needs a capsule, cylinder, box or ellipsoid geom"));
                }
            };
            pos = p;
            quat = q;
            match kind {
                GeomKind::Capsule | GeomKind::Cylinder => size[1] = half,
                // As MuJoCo: the cross-section of a box or ellipsoid along fromto is square / circular.
                _ => {
                    size[1] = size[0];
                    size[2] = half;
                }
            }
        }
        // A mesh geom sits at its pose composed with the mesh's inertial frame; a primitive with a `mesh` is fitted
        // to it (MuJoCo `mjCGeom::Compile`, `mjCMesh::FitGeom`). `absent`: the mesh file is not there.
        let mut mesh = None;
        let mut absent = None;
        match e.get("mesh") {
            Some(a) => {
                let idx = self
                    .meshes
                    .iter()
                    .position(|m| m.name == a.value)
                    .ok_or_else(|| self.ctx.bad(&a, format!("unknown mesh '{}'", a.value)))?;
                if let Some(f) = fromto {
                    return Err(self.ctx.bad(&f, "fromto cannot be used with a mesh geom (MuJoCo)"));
                }
                if kind == GeomKind::Plane {
                    return Err(self.ctx.bad(&a, "a plane cannot be fitted to a mesh (MuJoCo)"));
                }
                match self.mesh_processed(idx)? {
                    Some(p) => {
                        let mut mesh_pos = p.pos;
                        if kind != GeomKind::Mesh {
                            let fitscale = self.f64_or(&e, "fitscale", 1.0)?;
                            let (s, mp) = super::meshinertia::fit(kind, &p, self.comp.fitaabb, fitscale, size);
                            size = s;
                            mesh_pos = mp;
                        }
                        pos += quat * mesh_pos;
                        quat *= p.unit_quat();
                    }
                    None => absent = Some(idx),
                }
                if kind == GeomKind::Mesh {
                    mesh = Some(idx);
                }
            }
            None if kind == GeomKind::Mesh => {
                return Err(self.ctx.invalid_node(n, "a mesh geom needs a 'mesh' attribute"));
            }
            None => {}
        }
        let (pos, quat) = self.framed(pos, quat);
        // Sizes a primitive needs, which must be positive (unknown for a primitive fitted to an absent mesh).
        let needed = match kind {
            GeomKind::Sphere => 1,
            GeomKind::Capsule | GeomKind::Cylinder => 2,
            GeomKind::Box | GeomKind::Ellipsoid => 3,
            GeomKind::Plane | GeomKind::Mesh => 0,
        };
        let fitted = e.get("mesh").is_some() && kind != GeomKind::Mesh;
        if let Some(k) = size.iter().take(needed).position(|s| *s <= 0.0)
            && absent.is_none()
        {
            let msg = if fitted {
                format!("size[{k}] of a {kind:?} geom fitted to its mesh is not positive")
            } else {
                format!("size[{k}] of a {kind:?} geom must be positive")
            };
            return Err(match size_attr {
                Some(a) if !fitted => self.ctx.bad(&a, msg),
                _ if fitted => self.ctx.invalid_node(n, msg),
                _ => self.ctx.invalid_node(n, format!("{msg} (no 'size' given)")),
            });
        }
        if kind == GeomKind::Plane
            && size.iter().any(|s| *s < 0.0)
            && let Some(a) = size_attr
        {
            return Err(self.ctx.bad(&a, "plane sizes must be non-negative"));
        }
        let material = match e.get("material") {
            Some(a) => Some(
                self.materials
                    .iter()
                    .position(|m| m.name == a.value)
                    .ok_or_else(|| self.ctx.bad(&a, format!("unknown material '{}'", a.value)))?,
            ),
            None => None,
        };
        let int_or = |s: &Self, name: &str, d: i32| -> Result<i32, MjcfError> {
            match e.get(name) {
                Some(a) => s.ctx.int(&a),
                None => Ok(d),
            }
        };
        if let Some(a) = e.get("fluidshape")
            && self.ctx.keyword(&a, &["none", "ellipsoid"])? == 1
        {
            return Err(self.ctx.unsupported(
                a.pos,
                "geom",
                Some("fluidshape"),
                "fluidshape=\"ellipsoid\" (MuJoCo's ellipsoid fluid model; only the inertia-box model is implemented)",
            ));
        }
        let group = int_or(self, "group", 0)?;
        let contype = int_or(self, "contype", 1)?;
        let conaffinity = int_or(self, "conaffinity", 1)?;
        let rgba = self.rgba(&e, [0.5, 0.5, 0.5, 1.0])?;
        let mass_attr = e.get("mass");
        let mass = match mass_attr {
            Some(a) => {
                let m = self.ctx.float(&a)?;
                if m < 0.0 {
                    return Err(self.ctx.bad(&a, "mass must be non-negative"));
                }
                Some(m)
            }
            None => None,
        };
        let density = self.nonneg(&e, "density", 1000.0)?;
        let (g0, g1) = self.comp.inertiagrouprange;
        if body != WORLD && group >= g0 && group <= g1 {
            match kind {
                // Reported only if the body ends up taking its inertia from geoms (see finish_inertias).
                _ if absent.is_some() => {
                    if mass != Some(0.0)
                        && let (Some(m), Some(list)) = (absent, self.mesh_missing.get_mut(body))
                        && !list.contains(&m)
                    {
                        list.push(m);
                    }
                }
                GeomKind::Mesh => {
                    if let Some(p) = mesh.and_then(|m| self.mesh_proc.get(m).cloned().flatten().flatten()) {
                        let (m, diag) = super::meshinertia::geom_mass_inertia(&p, mass, density);
                        if let Some(parts) = self.parts.get_mut(body) {
                            parts.push(Part {
                                mass: m,
                                pos,
                                quat,
                                diag,
                            });
                        }
                    }
                }
                GeomKind::Plane => {}
                _ => {
                    let vol = inertia::volume(kind, &size);
                    let dens = match mass {
                        Some(m) if vol > 0.0 => m / vol,
                        Some(_) => 0.0,
                        None => density,
                    };
                    let (m, diag) = inertia::geom_inertia(kind, &size, dens);
                    if !m.is_finite() || diag.iter().any(|x| !x.is_finite()) {
                        let msg = "the geom's mass or inertia overflows";
                        return Err(match size_attr {
                            Some(a) => self.ctx.bad(&a, msg),
                            None => self.ctx.invalid_node(n, msg),
                        });
                    }
                    if let Some(p) = self.parts.get_mut(body) {
                        p.push(Part {
                            mass: m,
                            pos,
                            quat,
                            diag,
                        });
                    }
                }
            }
        }
        // As MuJoCo: a discarded visual geom still counts for the body's inertia.
        if self.comp.discardvisual && contype == 0 && conaffinity == 0 {
            return Ok(());
        }
        if fitted && let Some(m) = absent {
            let msg = format!(
                "the file of mesh '{}' is absent: this {kind:?} geom fitted to it has no size, skipped",
                self.meshes[m].name
            );
            self.ctx.warn(at(n), msg);
            return Ok(());
        }
        self.geoms.push(Geom {
            name: (!name.is_empty()).then_some(name),
            body,
            kind,
            size,
            pos_body: pos,
            quat_body: quat,
            rgba,
            mesh,
            material,
            group,
            contype,
            conaffinity,
        });
        Ok(())
    }

    fn site(&mut self, n: Node<'a>, body: usize, childclass: Option<&'c ClassDef<'a>>) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "site");
        let e = Elem::new(n, "site", self.class_of(n, childclass)?);
        let name = self.unique("site", e.own("name"))?;
        let (mut pos, mut quat) = self.frame(&e)?;
        let site_type = match e.get("type") {
            Some(a) => self
                .ctx
                .keyword(&a, &["sphere", "capsule", "ellipsoid", "cylinder", "box"])?,
            None => 0,
        };
        if let Some(a) = e.get("fromto") {
            if site_type == 0 {
                return Err(self
                    .ctx
                    .bad(&a, "fromto needs a capsule, cylinder, box or ellipsoid site"));
            }
            let (p, q, _) = self.fromto(&a)?;
            pos = p;
            quat = q;
        }
        if let Some(a) = e.get("size") {
            self.ctx.floats(&a, 1, 3)?;
        }
        let (pos, quat) = self.framed(pos, quat);
        self.sites.push(Site {
            name,
            body,
            pos_body: pos,
            quat_body: quat,
        });
        Ok(())
    }

    /// Bodies without `<inertial>` take theirs from their geoms (compiler inertiafromgeom); bounds and
    /// settotalmass are applied last.
    fn finish_inertias(&mut self) -> Result<(), MjcfError> {
        for i in 1..self.bodies.len() {
            let explicit = self.explicit.get(i).copied().unwrap_or(false);
            let from_geoms = match self.comp.inertiafromgeom {
                InertiaFromGeom::True => true,
                InertiaFromGeom::False => false,
                InertiaFromGeom::Auto => !explicit,
            };
            if from_geoms {
                let parts = self.parts.get(i).map(Vec::as_slice).unwrap_or(&[]);
                let at = self.body_at.get(i).copied().unwrap_or(0);
                let Some(inertial) = inertia::combine(parts) else {
                    return Err(self.ctx.invalid(
                        at,
                        "body",
                        None,
                        "the inertia computed from the geoms is not finite",
                    ));
                };
                let missing = self.mesh_missing.get(i).cloned().unwrap_or_default();
                if !missing.is_empty() {
                    self.report_missing_meshes(i, &missing);
                }
                self.bodies[i].inertial = inertial;
            }
            let (bm, bi) = (self.comp.boundmass, self.comp.boundinertia);
            let inr = &mut self.bodies[i].inertial;
            inr.mass_kg = inr.mass_kg.max(bm);
            inr.principal_inertia_kg_m2 = inr.principal_inertia_kg_m2.map(|x| x.max(bi));
        }
        if self.comp.settotalmass > 0.0 {
            let total: f64 = self.bodies.iter().map(|b| b.inertial.mass_kg).sum();
            if total > 0.0 {
                let s = self.comp.settotalmass / total;
                for b in &mut self.bodies {
                    b.inertial.mass_kg *= s;
                    b.inertial.principal_inertia_kg_m2 *= s;
                }
            }
        }
        Ok(())
    }

    /// As MuJoCo: every body with joints, together with the bodies welded to it (descendants reached without
    /// crossing another joint), must have mass and rotational inertia above 1e-15; otherwise M is singular.
    fn check_moving_masses(&self) -> Result<(), MjcfError> {
        const MIN: f64 = 1e-15;
        let n = self.bodies.len();
        // Weld root of each body (itself when it has joints) and its pose in the root's frame.
        let mut root = vec![WORLD; n];
        let mut pose = vec![(Vector3::zeros(), UnitQuaternion::identity()); n];
        let mut parts: Vec<Vec<Part>> = (0..n).map(|_| Vec::new()).collect();
        for i in 1..n {
            let b = &self.bodies[i];
            if b.joints.is_empty() {
                root[i] = root[b.parent];
                let (pp, pq) = pose[b.parent];
                pose[i] = (pp + pq * b.pos_parent, pq * b.quat_parent);
            } else {
                root[i] = i;
            }
            let (p, q) = pose[i];
            let inr = &b.inertial;
            parts[root[i]].push(Part {
                mass: inr.mass_kg,
                pos: p + q * inr.com_body,
                quat: q * inr.principal_quat_body,
                diag: inr.principal_inertia_kg_m2,
            });
        }
        for (i, welded) in parts.iter().enumerate().skip(1) {
            if self.bodies[i].joints.is_empty() {
                continue;
            }
            let ok = match inertia::combine(welded) {
                Some(c) => c.mass_kg >= MIN && c.principal_inertia_kg_m2.max() >= MIN,
                None => true, // overflow is reported where the numbers come from
            };
            if !ok {
                let at = self.body_at.get(i).copied().unwrap_or(0);
                return Err(self.ctx.invalid(
                    at,
                    "body",
                    None,
                    format!(
                        "body '{}' moves (has joints) but it and the bodies welded to it have no mass or no \
                         rotational inertia (MuJoCo: mass and inertia of moving bodies must be larger than mjMINVAL)",
                        self.bodies[i].name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The actuator default of every class (MuJoCo's `mjCDef` actuator spec): the parent's, edited by the class's
    /// own actuator elements in document order.
    fn actuator_defaults(&mut self) -> Result<(), MjcfError> {
        let defs: &'c Defaults<'a> = self.defs;
        let mut names: Vec<&'a str> = defs.names().collect();
        // parents first: a class is deeper than its parent
        names.sort_by_key(|n| {
            let mut depth = 0;
            let mut c = defs.by_name(n).and_then(|c| c.parent);
            while let Some(p) = c {
                depth += 1;
                c = defs.by_name(p).and_then(|c| c.parent);
            }
            depth
        });
        for name in names {
            let Some(class) = defs.by_name(name) else { continue };
            let mut spec = match class.parent.and_then(|p| self.act_specs.get(p)) {
                Some(p) => p.clone(),
                None => ActSpec::fresh(),
            };
            for &node in &class.actuator_nodes {
                let source = self.param_source(node.tag_name().name(), &spec, class.parent);
                spec = self.apply_actuator(spec, &source, node)?;
            }
            self.act_specs.insert(name, spec);
        }
        Ok(())
    }

    /// Where a shortcut takes its parameters (kp, kv, …) from, as MuJoCo 4.0 (changelog 4.0.0 "Actuation" 29): the
    /// nearest actuator default up the class hierarchy written with the same shortcut or with `general`, else the
    /// shortcut's documented defaults (which are those of a fresh spec).
    fn param_source(&self, tag: &str, current: &ActSpec<'a>, mut parent: Option<&'a str>) -> ActSpec<'a> {
        let wanted = match tag {
            "motor" => Some(ActuatorKind::Motor),
            "position" => Some(ActuatorKind::Position),
            "velocity" => Some(ActuatorKind::Velocity),
            _ => None,
        };
        let matches = |s: &ActSpec<'a>| s.kind == ActuatorKind::General || Some(s.kind) == wanted;
        if matches(current) {
            return current.clone();
        }
        while let Some(p) = parent {
            if let Some(s) = self.act_specs.get(p)
                && matches(s)
            {
                return s.clone();
            }
            parent = self.defs.by_name(p).and_then(|c| c.parent);
        }
        ActSpec::fresh()
    }

    /// Apply one actuator element (in a default class or in `<actuator>`) to a spec, as MuJoCo's XML reader does
    /// (`OneActuator`, then `mjs_setToMotor` / `mjs_setToPosition` / `mjs_setToVelocity` of `user_api.cc`).
    fn apply_actuator(
        &mut self,
        mut spec: ActSpec<'a>,
        source: &ActSpec<'a>,
        node: Node<'a>,
    ) -> Result<ActSpec<'a>, MjcfError> {
        let tag = node.tag_name().name();
        let own = |name: &str| own(node, name);
        for (slot, name) in [
            (&mut spec.gear, "gear"),
            (&mut spec.ctrlrange, "ctrlrange"),
            (&mut spec.ctrllimited, "ctrllimited"),
            (&mut spec.forcerange, "forcerange"),
            (&mut spec.forcelimited, "forcelimited"),
            (&mut spec.damping, "damping"),
            (&mut spec.armature, "armature"),
        ] {
            if let Some(a) = own(name) {
                *slot = Some(a);
            }
        }
        let ctx = &*self.ctx;
        match tag {
            "general" => {
                spec.kind = ActuatorKind::General;
                if let Some(a) = own("gaintype") {
                    match ctx.keyword(&a, &["fixed", "affine", "muscle", "dcmotor", "pid", "so3", "user"])? {
                        0 => (spec.gain, spec.unsupported_gain) = (GainKind::Fixed, None),
                        1 => (spec.gain, spec.unsupported_gain) = (GainKind::Affine, None),
                        _ => spec.unsupported_gain = Some(a),
                    }
                }
                if let Some(a) = own("biastype") {
                    match ctx.keyword(&a, &["none", "affine", "muscle", "dcmotor", "so3", "user"])? {
                        0 => (spec.bias, spec.unsupported_bias) = (BiasKind::None, None),
                        1 => (spec.bias, spec.unsupported_bias) = (BiasKind::Affine, None),
                        _ => spec.unsupported_bias = Some(a),
                    }
                }
                if let Some(a) = own("dyntype") {
                    let k = ctx.keyword(
                        &a,
                        &[
                            "none",
                            "integrator",
                            "filter",
                            "filterexact",
                            "pid",
                            "dcmotor",
                            "muscle",
                            "user",
                        ],
                    )?;
                    spec.unsupported_dyn = (k != 0).then_some(a);
                }
                for (prm, name) in [(&mut spec.gainprm, "gainprm"), (&mut spec.biasprm, "biasprm")] {
                    if let Some(a) = own(name) {
                        for (p, v) in prm.iter_mut().zip(ctx.floats(&a, 0, NPRM)?) {
                            *p = v;
                        }
                    }
                }
                if let Some(a) = own("inheritrange") {
                    spec.inheritrange = ctx.float(&a)?;
                }
            }
            "motor" => spec.set_control(ActuatorKind::Motor),
            "position" => {
                let kp = match own("kp") {
                    Some(a) => ctx.float(&a)?,
                    None => source.gainprm[0],
                };
                let kv = own("kv");
                let dampratio = own("dampratio");
                if let (Some(_), Some(d)) = (kv, dampratio) {
                    return Err(ctx.bad(&d, "kv and dampratio cannot both be defined"));
                }
                let mut b2 = source.biasprm[2];
                if let Some(a) = kv {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "kv cannot be negative"));
                    }
                    b2 = -v;
                }
                if let Some(a) = dampratio {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "dampratio cannot be negative"));
                    }
                    b2 = v;
                }
                let mut filter = None;
                if let Some(a) = own("timeconst") {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "timeconst cannot be negative"));
                    }
                    filter = (v != 0.0).then_some(a);
                }
                let inheritrange = match own("inheritrange") {
                    Some(a) => ctx.float(&a)?,
                    None => source.inheritrange,
                };
                if inheritrange > 0.0
                    && let Some(a) = own("ctrlrange")
                {
                    return Err(ctx.bad(&a, "ctrlrange and inheritrange cannot both be defined"));
                }
                if kp < 0.0
                    && let Some(a) = own("kp")
                {
                    self.ctx
                        .warn(a.pos, "negative kp: the servo pushes away from its setpoint");
                }
                spec.set_control(ActuatorKind::Position);
                spec.gainprm[0] = kp;
                spec.biasprm[1] = -kp;
                spec.biasprm[2] = b2;
                spec.bias = BiasKind::Affine;
                spec.inheritrange = inheritrange;
                spec.unsupported_dyn = filter;
            }
            "velocity" => {
                let kv = match own("kv") {
                    Some(a) => ctx.float(&a)?,
                    None => source.gainprm[0],
                };
                if kv < 0.0
                    && let Some(a) = own("kv")
                {
                    self.ctx.warn(a.pos, "negative kv: the velocity servo is unstable");
                }
                spec.set_control(ActuatorKind::Velocity);
                spec.gainprm[0] = kv;
                spec.biasprm[2] = -kv;
                spec.bias = BiasKind::Affine;
            }
            _ => {
                spec.set_control(ActuatorKind::General);
                spec.unsupported_element = Some(node);
            }
        }
        Ok(spec)
    }

    /// Actuator limits (`ctrllimited`/`forcelimited` with their ranges): as MuJoCo, a limited range needs
    /// lower < upper, and "auto" with compiler autolimits means limited exactly when lower < upper.
    fn actuator_limits(
        &self,
        node: Node<'a>,
        flag: Option<AttrVal<'a>>,
        range: Option<AttrVal<'a>>,
        what: &str,
    ) -> Result<Option<(f64, f64)>, MjcfError> {
        let r = match range {
            Some(a) => {
                let v = self.ctx.floats(&a, 2, 2)?;
                Some((v[0], v[1]))
            }
            None => None,
        };
        let limited = match flag {
            Some(a) => self.ctx.tristate(&a)?,
            None => None,
        };
        match limited {
            Some(false) => Ok(None),
            Some(true) => match (r, range) {
                (Some((lo, hi)), _) if lo < hi => Ok(Some((lo, hi))),
                (Some((lo, hi)), Some(a)) => Err(self.ctx.bad(
                    &a,
                    format!("a limited {what} range needs lower < upper, got [{lo}, {hi}]"),
                )),
                _ => Err(self
                    .ctx
                    .invalid_node(node, format!("{what}limited is true but there is no '{what}range'"))),
            },
            None if self.comp.autolimits => Ok(r.filter(|(lo, hi)| lo < hi)),
            None => match range {
                Some(a) => Err(self.ctx.bad(
                    &a,
                    format!("a range is given but '{what}limited' is not, and compiler autolimits is false"),
                )),
                None => Ok(None),
            },
        }
    }

    fn actuators(&mut self, n: Node<'a>, out: &mut Vec<Actuator>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            let tag = ch.tag_name().name();
            if !ACTUATOR_TAGS.contains(&tag) {
                self.ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <actuator>, ignored"));
                continue;
            }
            if !matches!(tag, "motor" | "position" | "velocity" | "general") {
                return Err(self.ctx.unsupported_node(
                    ch,
                    format!(
                        "actuator <{tag}> (this engine has motor, position, velocity and general actuators without \
                         internal dynamics)"
                    ),
                ));
            }
            check_attrs(self.ctx, ch, tag);
            let class = self.class_of(ch, None)?;
            let class_name = class.map_or("main", |c| c.name);
            let base = self.act_specs.get(class_name).cloned().unwrap_or_else(ActSpec::fresh);
            let parent = class.and_then(|c| c.parent);
            let source = self.param_source(tag, &base, parent);
            let spec = self.apply_actuator(base, &source, ch)?;
            out.push(self.compile_actuator(ch, spec)?);
        }
        Ok(())
    }

    /// The compiled actuator of a resolved spec: refusals, transmission, gear, limits, inheritrange.
    fn compile_actuator(&mut self, ch: Node<'a>, spec: ActSpec<'a>) -> Result<Actuator, MjcfError> {
        let tag = ch.tag_name().name();
        if let Some(node) = spec.unsupported_element {
            return Err(self.ctx.unsupported_node(
                node,
                format!(
                    "actuator default <{}> (its control model is not simulated by this engine)",
                    node.tag_name().name()
                ),
            ));
        }
        for (a, what) in [
            (
                spec.unsupported_dyn,
                "actuator dynamics (dyntype other than none, or a position timeconst)",
            ),
            (spec.unsupported_gain, "this gaintype (only fixed and affine)"),
            (spec.unsupported_bias, "this biastype (only none and affine)"),
        ] {
            if let Some(a) = a {
                return Err(self.ctx.unsupported(a.pos, a.element, Some(a.name), what));
            }
        }
        for t in ["site", "body", "jointinparent", "cranksite", "slidersite", "refsite"] {
            if let Some(a) = own(ch, t) {
                return Err(self.ctx.unsupported(
                    a.pos,
                    tag,
                    Some(t),
                    "only joint transmissions are supported (tendon ones once tendons are loaded)",
                ));
            }
        }
        let (ja, transmission) = match (own(ch, "joint"), own(ch, "tendon")) {
            (Some(_), Some(t)) => {
                return Err(self.ctx.bad(
                    &t,
                    format!("a {tag} actuator has one transmission: 'joint' or 'tendon'"),
                ));
            }
            (None, None) => {
                return Err(self
                    .ctx
                    .invalid_node(ch, format!("a {tag} actuator needs a 'joint' or a 'tendon'")));
            }
            (Some(ja), None) => {
                let joint = self
                    .joints
                    .iter()
                    .position(|j| j.name == ja.value)
                    .ok_or_else(|| self.ctx.bad(&ja, format!("unknown joint '{}'", ja.value)))?;
                if !matches!(self.joints[joint].kind, JointKind::Hinge | JointKind::Slide) {
                    return Err(self.ctx.unsupported(
                        ja.pos,
                        tag,
                        Some("joint"),
                        format!("actuators on {} joints", self.joints[joint].kind.name()),
                    ));
                }
                (ja, Transmission::Joint(joint))
            }
            (None, Some(ta)) => {
                let tendon = self
                    .tendons
                    .iter()
                    .position(|t| t.name == ta.value)
                    .ok_or_else(|| self.ctx.bad(&ta, format!("unknown tendon '{}'", ta.value)))?;
                (ta, Transmission::Tendon(tendon))
            }
        };
        let name = self.unique("actuator", own(ch, "name"))?;
        let gear = match spec.gear {
            Some(a) => {
                let g = self.ctx.floats(&a, 1, 6)?;
                if g.iter().skip(1).any(|x| *x != 0.0) {
                    self.ctx.warn(
                        a.pos,
                        "gear components after the first only apply to ball/free joints, ignored",
                    );
                }
                g[0]
            }
            None => 1.0,
        };
        if let Some(a) = spec.damping
            && self.ctx.floats(&a, 1, 3)?.iter().any(|x| *x != 0.0)
        {
            return Err(self
                .ctx
                .unsupported(a.pos, a.element, Some("damping"), "actuator damping"));
        }
        if let Some(a) = spec.armature
            && self.ctx.float(&a)? != 0.0
        {
            return Err(self
                .ctx
                .unsupported(a.pos, a.element, Some("armature"), "actuator armature"));
        }
        // inheritrange: a position servo's ctrlrange from its joint's range (MuJoCo's `position/@inheritrange`)
        let servo =
            spec.gain == GainKind::Fixed && spec.bias == BiasKind::Affine && spec.gainprm[0] == -spec.biasprm[1];
        let ctrlrange = if spec.inheritrange > 0.0 && servo {
            let range = match transmission {
                Transmission::Joint(j) => self.joints[j].range,
                Transmission::Tendon(t) => self.tendons[t].range,
            };
            let Some((lo, hi)) = range else {
                return Err(self
                    .ctx
                    .bad(&ja, format!("inheritrange is used but '{}' has no range", ja.value)));
            };
            let (mid, half) = ((lo + hi) / 2.0, spec.inheritrange * (hi - lo) / 2.0);
            Some((mid - half, mid + half))
        } else {
            self.actuator_limits(ch, spec.ctrllimited, spec.ctrlrange, "ctrl")?
        };
        let forcerange = self.actuator_limits(ch, spec.forcelimited, spec.forcerange, "force")?;
        Ok(Actuator {
            name,
            gear,
            ctrlrange,
            kind: spec.kind,
            transmission,
            gain: spec.gain,
            gainprm: spec.gainprm,
            bias: spec.bias,
            biasprm: spec.biasprm,
            forcerange,
        })
    }

    /// A joint's `actuatorfrcrange` / `actuatorfrclimited` (MuJoCo's `jnt_actfrcrange`, `jnt_actfrclimited`).
    fn joint_actfrcrange(&self, e: &Elem<'a, '_>) -> Result<Option<(f64, f64)>, MjcfError> {
        let range_attr = e.get("actuatorfrcrange");
        if !self.limited(e, "actuatorfrclimited", range_attr)? {
            return Ok(None);
        }
        match range_attr {
            Some(a) => {
                let (lo, hi) = self.range(&a)?;
                Ok(Some((lo, hi)))
            }
            None => Err(self
                .ctx
                .invalid_node(e.node, "actuatorfrclimited is true but there is no 'actuatorfrcrange'")),
        }
    }
}
