//! From the parsed document to a [`Model`]: `compile` and the `Builder` it fills, its shared helpers, and one
//! file per concern beside it: `options.rs` (`<compiler>`, `<option>`), `assets.rs` (meshes, materials),
//! `bodies.rs` (the body tree, frames, inertias), `joints.rs`, `geoms.rs` (geoms and sites), `contact.rs` (geom
//! contact parameters, `<contact>` pairs and excludes), `actuators.rs`, `constraints.rs` (tendons, equalities) and
//! `keyframes.rs`.

mod actuators;
mod assets;
mod bodies;
mod constraints;
mod contact;
mod geoms;
mod joints;
mod keyframes;
mod options;
mod sensors;

use super::defaults::{ClassDef, Defaults};
use super::error::MjcfError;
use super::inertia::Part;
use super::meshinertia::MeshInertia;
use super::orientation as ori;
use super::parse::{AttrVal, Ctx, Elem, Node, at, at_attr, orient_names};
use super::source::Files;
use crate::model::{
    ActuatorKind, BiasKind, Body, GainKind, Geom, Inertial, Joint, Material, Mesh, Model, NPRM, Options, Site, Tendon,
    WORLD,
};
use actuators::resolve_dampratio;
use nalgebra::{UnitQuaternion, Vector3};
use options::{read_compiler, read_option};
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
    let mut sensor_sections = Vec::new();
    let mut contact_sections = Vec::new();
    // Unsupported features: all of them are reported together once the tree is read.
    let refusals = Vec::new();
    for n in ctx.elements(root) {
        match n.tag_name().name() {
            "compiler" | "default" => {}
            "option" => {
                read_option(ctx, n, &mut opt)?;
            }
            "asset" => assets.push(n),
            "worldbody" => worldbodies.push(n),
            "actuator" => actuators.push(n),
            // Rendering and bookkeeping only, deliberately ignored.
            "size" | "visual" | "statistic" => {}
            // Pairs and excludes, compiled once the geoms and bodies exist (contacts themselves are not simulated
            // yet, see the warning below).
            "contact" => contact_sections.push(n),
            "tendon" => tendon_sections.push(n),
            "equality" => equality_sections.push(n),
            "keyframe" => keyframe_sections.push(n),
            "sensor" => sensor_sections.push(n),
            tag @ ("custom" | "extension" | "deformable") => {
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
    let pair_geoms = contact::pair_geom_names(ctx, &contact_sections);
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
        index: NameIndex::default(),
        act_specs: HashMap::new(),
        tendons: Vec::new(),
        in_frame: (Vector3::zeros(), UnitQuaternion::identity()),
        refusals,
        pair_geoms,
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
    b.index_tree();
    b.finish_inertias()?;
    let (mut pairs, mut excludes) = (Vec::new(), Vec::new());
    for n in contact_sections {
        b.contact_section(n, &mut pairs, &mut excludes)?;
    }
    // as MuJoCo's compiler: by signature, file order among equal ones (a stable sort)
    pairs.sort_by_key(|(sig, _)| *sig);
    excludes.sort_by_key(|(sig, _)| *sig);
    for (m, p) in b.meshes.iter_mut().zip(&b.mesh_proc) {
        if let Some(Some(p)) = p {
            m.frame_pos = p.pos;
            m.frame_quat = p.unit_quat();
            m.read = true;
            m.hull = p.hull.as_ref().ok().cloned();
        }
    }
    let mut tendons = Vec::new();
    for n in tendon_sections {
        b.tendons(n, &mut tendons)?;
    }
    b.index_tendons(&tendons);
    let mut equalities = Vec::new();
    for n in equality_sections {
        b.equalities(n, &mut equalities)?;
    }
    b.tendons = tendons;
    let mut acts = Vec::new();
    b.actuator_defaults()?;
    for n in actuators {
        b.actuators(n, &mut acts)?;
    }
    let (mut sensors, mut nsensordata) = (Vec::new(), 0);
    for n in sensor_sections {
        b.sensors(n, &acts, &mut sensors, &mut nsensordata)?;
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
        pairs: pairs.into_iter().map(|(_, p)| p).collect(),
        excludes: excludes.into_iter().map(|(_, x)| x).collect(),
        tendons: std::mem::take(&mut b.tendons),
        equalities,
        body_invweight0: Vec::new(),
        keyframes: Vec::new(),
        sensors,
        nsensordata,
        tree: Default::default(),
    };
    // a Data's dense and tree-packed arrays must fit (refused before anything allocates them)
    if let Err(message) = crate::model::check_dense_sizes(&model) {
        let pos = worldbodies.first().map_or(at(root), |&n| at(n));
        return Err(b.ctx.invalid(pos, "worldbody", None, message));
    }
    // every tree constant (DoF chains, the constants each Data copies, invweights, tendon lengths at qpos0),
    // then what MuJoCo's compiler derives from them: equality frames at qpos0, position servos' dampratio
    model.finish();
    constraints::resolve_equality_frames(&mut model);
    resolve_dampratio(&mut model);
    model.keyframes = keyframes::keyframes(b.ctx, &keyframe_sections, &model)?;
    Ok(model)
}

/// A vector attribute filled as MuJoCo fills it ([`Builder::filled`]): the values and, per component, the
/// attribute that wrote it (`None`: the built-in default).
#[derive(Debug, Clone, Copy)]
pub(super) struct Filled<'a, const N: usize> {
    pub v: [f64; N],
    pub from: [Option<AttrVal<'a>>; N],
}

/// Positions of named objects by kind, each name mapped to its first object (the one `iter().position` would find).
#[derive(Default)]
struct NameIndex {
    meshes: HashMap<String, usize>,
    materials: HashMap<String, usize>,
    joints: HashMap<String, usize>,
    bodies: HashMap<String, usize>,
    sites: HashMap<String, usize>,
    tendons: HashMap<String, usize>,
    /// Named geoms only (an unnamed geom cannot be referred to).
    geoms: HashMap<String, usize>,
}

/// Each name of `names` (in order) mapped to its first position: O(n) expected.
fn first_positions<'n>(names: impl Iterator<Item = &'n str>) -> HashMap<String, usize> {
    let mut map = HashMap::new();
    for (i, name) in names.enumerate() {
        map.entry(name.to_string()).or_insert(i);
        crate::model::work::tick(1);
    }
    map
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
    /// Objects by name (the first of a name, as a search from the start finds it), so that each reference by name
    /// is one hash lookup, not a scan: meshes and materials as they are declared, joints, bodies, sites and tendons
    /// once the tree and the tendons are read ([`Builder::index_tree`], [`Builder::index_tendons`]).
    index: NameIndex,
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
    /// Names of the geoms the `<contact>` pairs refer to (kept by compiler `discardvisual`, as in MuJoCo).
    pair_geoms: std::collections::HashSet<&'a str>,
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

    /// Vector attribute `name` as MuJoCo 4.0.1's XML reader fills it (`xml_native_reader.cc`, `ReadAttr` with
    /// `exact=false` into a spec initialised from the element's default class): from `base`, each value written
    /// along the element's class chain (oldest first, [`ClassDef::layers`]) and then the element's own value
    /// write their `min..=N` numbers over the first components, the others keep what was there. A value with
    /// fewer than `min` or more than `N` numbers, or a non-finite one, is refused where it was written.
    pub(super) fn filled<const N: usize>(
        &self,
        e: &Elem<'a, '_>,
        name: &str,
        base: [f64; N],
        min: usize,
    ) -> Result<Filled<'a, N>, MjcfError> {
        let mut out = Filled {
            v: base,
            from: [None; N],
        };
        let own = match e.own(name) {
            Some(a) => Some((a, self.ctx.floats(&a, min, N)?)),
            None => None,
        };
        let mut layers = Vec::new();
        if own.as_ref().is_none_or(|(_, v)| v.len() < N)
            && let Some(c) = e.class
        {
            for a in c.layers(e.kind, name, N) {
                let v = self.ctx.floats(&a, min, N)?;
                layers.push((a, v));
            }
        }
        layers.extend(own);
        for (a, v) in layers {
            for (k, x) in v.into_iter().enumerate() {
                out.v[k] = x;
                out.from[k] = Some(a);
            }
        }
        Ok(out)
    }

    /// Refuse the first component of `f` that is negative, at the attribute that wrote it (`what` names the
    /// quantity in the message): friction coefficients, which MuJoCo 4.0.1 stores unchecked (see `contact.rs`).
    pub(super) fn nonneg_filled<const N: usize>(&self, f: &Filled<'a, N>, what: &str) -> Result<(), MjcfError> {
        for (k, (x, a)) in f.v.iter().zip(&f.from).enumerate() {
            if *x < 0.0
                && let Some(a) = a
            {
                return Err(self
                    .ctx
                    .bad(a, format!("{what} must be non-negative, number {} is {x}", k + 1)));
            }
        }
        Ok(())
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

    /// Index the body tree's joints, bodies and sites by name (once the tree is read).
    fn index_tree(&mut self) {
        self.index.joints = first_positions(self.joints.iter().map(|j| j.name.as_str()));
        self.index.bodies = first_positions(self.bodies.iter().map(|b| b.name.as_str()));
        self.index.sites = first_positions(self.sites.iter().map(|s| s.name.as_str()));
        let mut geoms = HashMap::new();
        for (i, g) in self.geoms.iter().enumerate() {
            if let Some(name) = &g.name {
                geoms.entry(name.clone()).or_insert(i);
            }
            crate::model::work::tick(1);
        }
        self.index.geoms = geoms;
    }

    /// Index the compiled tendons by name (once the `<tendon>` sections are read).
    fn index_tendons(&mut self, tendons: &[Tendon]) {
        self.index.tendons = first_positions(tendons.iter().map(|t| t.name.as_str()));
    }

    /// Keep an unsupported feature to report with the others of the file, and go on.
    pub(super) fn refuse(&mut self, e: MjcfError) {
        self.refusals.push(e);
    }
}
