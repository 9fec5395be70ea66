//! From the parsed document to a [`Model`]: compiler settings, options, assets, the body tree (joints, geoms,
//! sites, inertias) and motors.

use super::defaults::{ACTUATOR_TAGS, ClassDef, Defaults, MAX_DEPTH};
use super::error::MjcfError;
use super::inertia::{self, Part};
use super::meshinertia::MeshInertia;
use super::orientation as ori;
use super::parse::{AttrVal, Ctx, Elem, Node, at, at_attr, check_attrs, orient_names};
use crate::model::{
    Actuator, Body, Geom, GeomKind, Inertial, Integrator, Joint, JointKind, Material, Mesh, Model, Options, Site, WORLD,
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
    let mut contact_flag_pos = at(root);
    // Unsupported features: all of them are reported together once the tree is read.
    let mut refusals = Vec::new();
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
            tag @ ("tendon" | "equality") => {
                if let Some(first) = ctx.elements(n).first().copied() {
                    let what = if tag == "tendon" {
                        "tendons"
                    } else {
                        "equality constraints"
                    };
                    let name = first.attribute("name").map(|s| format!(" '{s}'")).unwrap_or_default();
                    refusals.push(ctx.unsupported_node(
                        first,
                        format!(
                            "{what} (<{}>{name} in <{tag}>) are not representable in this kinematic-tree engine",
                            first.tag_name().name()
                        ),
                    ));
                }
            }
            tag @ ("sensor" | "keyframe" | "custom" | "extension" | "deformable") => {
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
        body_at: Vec::new(),
        names: HashMap::new(),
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
    let mut acts = Vec::new();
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

    let nv = b.joints.len();
    let mut dof_parent = vec![None; nv];
    let mut dof_body = vec![0; nv];
    let mut last_dof: Vec<Option<usize>> = vec![None; b.bodies.len()];
    for (i, body) in b.bodies.iter().enumerate() {
        let mut prev = if i == WORLD { None } else { last_dof[body.parent] };
        for j in body.joints.clone() {
            dof_parent[j] = prev;
            dof_body[j] = i;
            prev = Some(j);
        }
        last_dof[i] = prev;
    }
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
        nq: nv,
        nv,
        dof_parent,
        dof_body,
        dof_invweight0: vec![0.0; nv],
    };
    crate::dynamics::set_constants(&mut model);
    Ok(model)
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
            "integrator" => match ctx.keyword(&a, &["Euler", "RK4", "implicit", "implicitfast"])? {
                0 => opt.integrator = Integrator::Euler,
                1 => opt.integrator = Integrator::Rk4,
                _ => {
                    opt.integrator = Integrator::Euler;
                    ctx.warn(
                        a.pos,
                        format!("integrator '{}' is not supported, using Euler", a.value.trim()),
                    );
                }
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
                "gravity" => gravity_off = !enable,
                name => {
                    const DEFAULT_ON: [&str; 19] = [
                        "constraint",
                        "equality",
                        "frictionloss",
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
    /// `None`: `convex`, not supported.
    mode: Option<MeshInertia>,
    inertia_attr: Option<AttrVal<'a>>,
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
    /// Per mesh: `inertia` mode, refpos, refquat and the `file` attribute (for messages).
    mesh_specs: Vec<MeshSpec<'a>>,
    /// Per mesh: not read yet (`None`), file absent (`Some(None)`) or compiled.
    mesh_proc: Vec<Option<Option<std::rc::Rc<super::meshinertia::Processed>>>>,
    /// Directory mesh files are read from.
    mesh_dir: PathBuf,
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
                    let inertia_attr = e.get("inertia");
                    let mode = match inertia_attr {
                        Some(a) => match self.ctx.keyword(&a, &["legacy", "exact", "shell", "convex"])? {
                            0 => Some(MeshInertia::Legacy),
                            1 => Some(MeshInertia::Exact),
                            2 => Some(MeshInertia::Shell),
                            _ => None,
                        },
                        // MuJoCo 4.0.1's default (mjsMesh.inertia = mjMESH_INERTIA_LEGACY).
                        None => Some(MeshInertia::Legacy),
                    };
                    self.mesh_specs.push(MeshSpec {
                        mode,
                        inertia_attr,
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
                    self.materials.push(Material {
                        name: na.value.to_string(),
                        rgba,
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
                "freejoint" => {
                    self.refuse(
                        self.ctx
                            .unsupported_node(ch, "free joints (this engine has hinge and slide joints only)"),
                    );
                }
                "inertial" | "joint" => {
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
        let (file_attr, spec_mode, inertia_attr) = (spec.file_attr, spec.mode, spec.inertia_attr);
        let (refpos, refquat) = (spec.refpos, spec.refquat);
        let path = self.mesh_dir.join(&mesh.file);
        let shown = path.display().to_string();
        let bytes = match crate::files::read_capped(&path, crate::files::FileKind::Mesh) {
            Ok(b) => b,
            Err(crate::files::FileError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
                if let Some(p) = self.mesh_proc.get_mut(idx) {
                    *p = Some(None);
                }
                return Ok(None);
            }
            Err(e) => return Err(self.ctx.bad(&file_attr, format!("mesh file: {e}"))),
        };
        let Some(mode) = spec_mode else {
            let a = inertia_attr.unwrap_or(file_attr);
            return Err(self.ctx.unsupported(
                a.pos,
                "mesh",
                Some("inertia"),
                "inertia=\"convex\" (the convex hull of a mesh is not computed by this loader)",
            ));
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
            .map(|m| self.mesh_dir.join(&m.file).display().to_string())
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
    fn refuse(&mut self, e: MjcfError) {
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
        let (pos, quat) = self.framed(pos, quat);
        let idx = self.bodies.len();
        self.bodies.push(Body {
            name,
            parent,
            pos_parent: pos,
            quat_parent: quat,
            inertial: Inertial::zero(),
            joints: 0..0,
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
                _ => {
                    let e = self.ctx.unsupported(
                        a.pos,
                        a.element,
                        Some("type"),
                        format!(
                            "{} joints (this engine has hinge and slide joints only)",
                            a.value.trim()
                        ),
                    );
                    self.refuse(e);
                    return Ok(());
                }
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
            if kind == JointKind::Hinge {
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
        let range = if limited {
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
        let (fp, fq) = self.in_frame;
        let joint = Joint {
            name,
            kind,
            body,
            pos_body: fp + fq * pos,
            axis_body: fq * axis,
            range,
            damping: self.nonneg(&e, "damping", 0.0)?,
            armature: self.nonneg(&e, "armature", 0.0)?,
            stiffness: self.nonneg(&e, "stiffness", 0.0)?,
            springref: ang(self.f64_or(&e, "springref", 0.0)?),
            qpos_ref: ang(self.f64_or(&e, "ref", 0.0)?),
            qpos_adr: self.joints.len(),
            dof: self.joints.len(),
        };
        self.joints.push(joint);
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

    fn actuators(&mut self, n: Node<'a>, out: &mut Vec<Actuator>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            let tag = ch.tag_name().name();
            if tag != "motor" {
                if ACTUATOR_TAGS.contains(&tag) {
                    let name = ch.attribute("name").map(|s| format!(" '{s}'")).unwrap_or_default();
                    self.ctx.warn(
                        at(ch),
                        format!("actuator <{tag}>{name} is not supported (only <motor>), skipped"),
                    );
                } else {
                    self.ctx
                        .warn(at(ch), format!("unknown element <{tag}> in <actuator>, ignored"));
                }
                continue;
            }
            check_attrs(self.ctx, ch, "motor");
            let e = Elem::new(ch, "actuator", self.class_of(ch, None)?);
            for t in [
                "tendon",
                "site",
                "body",
                "jointinparent",
                "cranksite",
                "slidersite",
                "refsite",
            ] {
                if let Some(a) = e.own(t) {
                    return Err(self.ctx.unsupported(
                        a.pos,
                        "motor",
                        Some(t),
                        "only joint transmissions are supported",
                    ));
                }
            }
            let Some(ja) = e.own("joint") else {
                return Err(self.ctx.invalid_node(ch, "a motor needs a 'joint'"));
            };
            let joint = self
                .joints
                .iter()
                .position(|j| j.name == ja.value)
                .ok_or_else(|| self.ctx.bad(&ja, format!("unknown joint '{}'", ja.value)))?;
            let name = self.unique("actuator", e.own("name"))?;
            let gear = match e.get("gear") {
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
            let cr = e.get("ctrlrange");
            let ctrl_limited = self.limited(&e, "ctrllimited", cr)?;
            let ctrlrange = match (ctrl_limited, cr) {
                (false, _) => None,
                (true, Some(a)) => {
                    let (lo, hi) = self.range(&a)?;
                    if lo >= hi {
                        return Err(self.ctx.bad(&a, "a limited control range needs lower < upper"));
                    }
                    Some((lo, hi))
                }
                (true, None) => {
                    return Err(self
                        .ctx
                        .invalid_node(ch, "ctrllimited is true but there is no 'ctrlrange'"));
                }
            };
            let fr = e.get("forcerange");
            if self.limited(&e, "forcelimited", fr)? {
                let at = fr.map_or(at(ch), |a| a.pos);
                self.ctx
                    .warn(at, "motor force limits are not supported by this engine, ignored");
            }
            out.push(Actuator {
                name,
                joint,
                gear,
                ctrlrange,
            });
        }
        Ok(())
    }
}
