//! MJCF (MuJoCo XML) loader: parses with roxmltree and compiles into a [`crate::Model`].
//!
//! API contract:
//! - [`load_file`] reads a file; [`load_str`] parses text with a source name used in messages; [`load_memory`]
//!   reads a model from a [`crate::files::MemoryFiles`] set (the browser, an uploaded folder or `.zip`): the main
//!   file, its includes and its meshes from the set, as [`load_file`] reads them from disk.
//! - Errors are [`MjcfError`] naming file, line:column, element and attribute; unknown elements/attributes become
//!   [`Warning`]s in [`Loaded::warnings`].
//! - At the end the loader calls [`crate::Model::finish`], which computes every constant derived from the tree
//!   (DoF chains, the constants each [`crate::dynamics::Data`] copies, and through
//!   [`crate::dynamics::set_constants`] `dof_invweight0`, `body_invweight0`, tendon `length0`/`invweight0`),
//!   then the equality frames MuJoCo computes at qpos0 and position servos' `dampratio`.
//!
//! Supported subset and decisions (MuJoCo's semantics unless said otherwise):
//! - `<include file>` anywhere (see `source.rs`): the included file's root element is dropped and its children
//!   take the `<include>`'s place; paths are looked up relative to the main model file's directory first, then
//!   relative to the including file's (what MuJoCo 4.0.1 does); a file is included at most once (which refuses
//!   cycles, reported as `include cycle: a.xml → b.xml → a.xml`), at most 16 nested and 256 files in all, an
//!   empty or missing file is refused at the including `<include>`; messages from an included file name that
//!   file and line. [`load_str`] resolves includes against its `base_dir` as the main file's directory.
//!   Several top-level `<default>`s add to the "main" class and several `<worldbody>`s make one world body.
//! - `<frame>` in bodies and the world, nested: pos and one orientation (compiler angle/eulerseq), `childclass`;
//!   its pose is composed into the bodies, joints, geoms and sites it holds (MuJoCo allows joints in frames).
//! - `<compiler>`: angle (default degree), meshdir/assetdir, eulerseq, autolimits, inertiafromgeom,
//!   inertiagrouprange, boundmass, boundinertia, balanceinertia, settotalmass, discardvisual, strippath, fitaabb;
//!   fusestatic="true" warns (bodies are kept); texturedir, usethread, saveinertial, alignfree have no effect;
//!   exactmeshinertia, convexhull, maxhullvert are refused as MuJoCo 4.0.1 refuses them. (Menagerie's compilers
//!   use angle, autolimits, meshdir, texturedir, discardvisual, fusestatic only.)
//! - `<option>`: timestep, gravity, integrator (Euler, RK4, implicitfast; implicit loads as implicitfast with a
//!   warning), viscosity, density and wind (MuJoCo's inertia-box fluid model, viscous and quadratic drag,
//!   `dynamics::fluid`), flags contact/limit/gravity/frictionloss; the contact settings (`compile/options.rs`,
//!   into [`crate::model::ContactOptions`]): cone, impratio (> 0), o_margin (≥ 0), o_solref, o_solimp,
//!   o_friction (1 to 5 numbers written over the defaults, ≥ 0), ccd_iterations, ccd_tolerance (≥ 0), flags
//!   override, filterparent, multiccd (on by default: a disable flag in MuJoCo 4.0.1); `nativeccd="disable"`
//!   warns (only MuJoCo's native convex collider is implemented), `noslip_iterations` > 0 warns (no no-slip
//!   solver); any other option attribute or non-default flag warns. Geom `fluidshape="ellipsoid"` (MuJoCo's
//!   ellipsoid fluid model) is refused.
//! - Contact parameters (`compile/contact.rs`), read although contacts are not simulated yet (an enabled contact
//!   flag still warns once): geom condim (1, 3, 4 or 6), friction (1 to 3 numbers), solmix, solref, solimp,
//!   margin, gap, priority, in geoms and `<default><geom>`; `<contact>` `<pair>` (geom1, geom2, condim, friction
//!   1 to 5 numbers, solref, solreffriction, solimp, margin, gap, class; `<default><pair>`) and `<exclude>`
//!   (body1, body2). As in MuJoCo 4.0.1, a vector attribute writes its numbers over those of its default class
//!   chain (`friction="0.2"` over a class's `0.7 0.8 0.9` gives `0.2 0.8 0.9`; so do the joints', tendons' and
//!   equalities' solref/solimp attributes); a pair's unset attributes take the pair defaults,
//!   never the geoms'; a pair's geoms are swapped so that geom1's body comes first; pairs and excludes are
//!   sorted by body signature (`(body1 << 16) + body2`), file order among equals, so `pairs[i]` is MuJoCo's
//!   pair i; with `discardvisual` a visual geom a pair names is kept. Refused although MuJoCo accepts them:
//!   negative friction, margin or gap. Accepted with a warning: a negative solmix (weighs as 0), a pair of two
//!   geoms of one body, an exclude of a body with itself. A model has at most 65,533 bodies with the world
//!   (MuJoCo's limit; a signature holds a body id in 16 bits).
//! - Bodies, inertials (diaginertia / fullinertia), primitive and mesh geoms, sites, meshes, materials (`rgba`,
//!   and for a renderer `specular`, `shininess` in 0..1 and the `texture` name; textures are not read), default
//!   classes with class/childclass; body `gravcomp`, joint `actuatorfrcrange`/`actuatorfrclimited`/
//!   `actuatorgravcomp`.
//! - Joints: hinge, slide, ball (quaternion qpos, limit on the rotation angle, range = "0 max") and free
//!   (`type="free"` or `<freejoint>`, only in a child of the world, its body's only joint); at most 6 DoFs per
//!   body; `frictionloss` with solreffriction/solimpfriction (a friction-loss constraint row per DoF). Tendons
//!   and joint equalities couple hinge and slide joints only.
//! - Meshes (`meshfile.rs`, `meshinertia.rs`): STL (binary; ASCII too, which MuJoCo does not read) and OBJ files
//!   are read from the mesh directory (size-capped, vertex and face counts limited, malformed files refused
//!   naming the file and line) for MuJoCo 4.0.1's mesh compilation: `scale`, `refpos`, `refquat`, `inertia`
//!   legacy (the default), exact, shell and convex (volume and inertia of the convex hull of the vertices,
//!   `hull.rs`; vertices with no 3-D hull — coplanar, collinear — are refused as MuJoCo refuses them), the volume,
//!   centre and principal frame, geom mass (`mass` or `density`) and box-equivalent inertia. Mesh geoms' poses include the
//!   mesh's inertial frame (MuJoCo's `geom_pos`/`geom_quat`; [`crate::model::Mesh::frame_pos`] /
//!   `frame_quat` say how to place the file's vertices). Primitives with a `mesh` are fitted to it (inertia box,
//!   or compiler `fitaabb`; geom `fitscale`). Absent mesh files: a moving body that takes its inertia from mesh
//!   geoms is refused naming the body and files; a static one warns; geoms keep their authored pose; a
//!   primitive fitted to an absent mesh is skipped with a warning. Mesh principal frames are MuJoCo's: its Jacobi
//!   iteration, stopped at 1e-7 of the mesh tensor's largest element (`meshinertia::eig3`).
//! - Tendons: fixed (`<fixed>`, joint coefficients) and spatial (`<spatial>` through `<site>`s, straight between
//!   them), with `range`/`limited`, `stiffness`, `damping`, `springlength` (one value or a dead band; the default
//!   is the length at qpos_spring), solreflimit/solimplimit, `frictionloss` with solreffriction/solimpfriction,
//!   defaults. Equality constraints:
//!   `connect` and `weld` (body or site forms, anchor, relpose, torquescale), `joint` and `tendon` (polycoef),
//!   `active`, solref/solimp, defaults.
//! - Actuators: `motor`, `position` (kp, kv, dampratio resolved at load from the reflected inertia at qpos0,
//!   inheritrange), `velocity` (kv) and `general` (gaintype/biastype fixed/none or affine, gainprm/biasprm up to
//!   10 numbers, dyntype none, inheritrange), with gear (first component), ctrlrange/ctrllimited and
//!   forcerange/forcelimited (autolimits: limited when lower < upper), on a hinge or slide joint or a tendon.
//!   Defaults as MuJoCo 4.0: each class holds one actuator default edited by its actuator elements in order; a
//!   shortcut takes kp/kv/... from the nearest class up the hierarchy whose default was written with the same
//!   shortcut or `general`, mechanical attributes from any.
//! - Errors ([`MjcfError::Unsupported`]): wrapping geoms and pulleys in spatial tendons, `composite`/`replicate`/`attach` in bodies,
//!   hfield/sdf geoms, geom `fluidshape="ellipsoid"`, `<freejoint align="true">`, actuators on ball/free joints or with
//!   site/body/slider-crank transmissions, actuator dynamics (dyntype other than none, a position `timeconst`),
//!   gain/bias types other than fixed/affine/none, the other actuator elements (`intvelocity`, `damper`,
//!   `cylinder`, `muscle`, `adhesion`, ...), actuator `damping`/`armature`. Every unsupported feature of a file is
//!   reported ([`MjcfError::Several`], one per line), not only the first.
//! - Invalid ([`MjcfError::Invalid`], at a [`Location`]): non-finite or malformed numbers, wrong component
//!   counts, unknown mesh/material/class/joint/tendon/body/site/geom names, duplicate names, bad contact
//!   parameters (see above), negative masses/inertias,
//!   lower > upper ranges, zero axes/quaternions, inertias violating A + B >= C, bad includes and mesh files, a
//!   free joint below the top level, more than 6 DoFs in a body, a ball range not starting at 0, and (as MuJoCo)
//!   moving bodies whose welded subtree has no mass or rotational inertia; limited ctrl/force ranges with
//!   lower >= upper, negative position kv/dampratio/timeconst, kv with dampratio, inheritrange without a range.
//!   A negative kp or velocity kv loads with a warning (MuJoCo accepts them).
//! - Size: loading is linear in the model's size (names are looked up in hash maps, the constants of
//!   [`crate::Model::finish`] walk each DoF's path, never all nv). A model whose [`crate::dynamics::Data`] would
//!   need an array of more than [`crate::model::MAX_DENSE_ENTRIES`] (2²³) entries is refused
//!   ([`crate::model::check_dense_sizes`], at `<worldbody>`, naming the quantity): the packed mass matrix `nM`
//!   (Σ over DoFs of their depth: a wide tree of 60,000 bodies has nM = 60,000, a chain of depth d adds
//!   d(d+1)/2), constraint rows × nv, rows², ntendon × nv.
//! - Attributes that affect dynamics but are not modelled (joint and tendon `margin`, actuator `delay`,
//!   non-default flags...) are ignored with a warning; unknown elements and
//!   attributes warn too.
//! - Deliberately ignored without a warning: `size`, `visual`, `statistic`, cameras, lights, textures;
//!   rendering-only attributes.
//!   `custom`, `extension`, `deformable` warn with the number of skipped elements.
//! - `<sensor>`: `touch`, `force`, `torque`, `gyro`, `velocimeter`, `accelerometer`, `magnetometer`, the frame
//!   sensors (`framepos`, `framequat`, `framexaxis`/`y`/`z`, `framelinvel`, `frameangvel`, `framelinacc`,
//!   `frameangacc`), `subtreecom`, `subtreelinvel`, `subtreeangmom`, the joint, ball-joint, tendon and actuator
//!   sensors (`jointpos`, `jointvel`, `jointactuatorfrc`, `jointlimitpos`/`vel`/`frc`, `ballquat`, `ballangvel`,
//!   `tendonpos`, `tendonvel`, `tendonlimitpos`/`vel`/`frc`, `actuatorpos`, `actuatorvel`, `actuatorfrc`) and
//!   `clock` into [`crate::model::Sensor`]s (`compile/sensors.rs`, computed by `dynamics/sensor.rs`); the other
//!   fixed-size MuJoCo sensor types (`camprojection`, the geom-distance and energy sensors, `insidesite`) keep
//!   their place and MuJoCo dimension in `sensordata` as NaN, with a warning (so do a site's distance-only
//!   `rangefinder` and a `user` sensor of given `dim`); the other variable-size types (`rangefinder` with more
//!   data or on a camera, `contact`, `plugin`, `tactile`), the sampling history (`nsample`, `delay`,
//!   `interval`) and camera frames are refused; unknown sites, joints (or joints of the wrong type), tendons,
//!   actuators, bodies and geoms, negative `noise` or `cutoff`, a cutoff on a quaternion or axis sensor are
//!   errors naming the attribute.
//! - `<keyframe><key>`: name, time, qpos, qvel, ctrl into [`crate::model::Keyframe`]s (`compile/keyframes.rs`);
//!   as MuJoCo 4.0.1, a vector shorter than the model's is filled from qpos0 (qvel, ctrl: zeros), a longer one is
//!   refused.

mod compile;
mod defaults;
mod error;

mod inertia;
mod meshfile;
mod meshinertia;
mod orientation;
mod parse;
mod source;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_contact;
#[cfg(test)]
mod tests_include;
#[cfg(test)]
mod tests_keyframes;
#[cfg(test)]
mod tests_memory;
#[cfg(test)]
mod tests_mesh;
#[cfg(test)]
mod tests_scale;

pub use error::{Location, MjcfError, Warning};
pub use meshfile::coord_ok as mesh_coordinate_ok;
pub(crate) use source::parse_xml as parse_xml_document;

/// A mesh file's vertices (file frame, unscaled) and triangles (indices into the vertices).
pub type MeshTriangles = (Vec<[f32; 3]>, Vec<[u32; 3]>);

/// The vertices and triangles of a mesh file (`extension` `stl` or `obj`, any case), read by the loader's own
/// parser (`meshfile.rs`, MuJoCo 4.0.1's `LoadSTL` / `LoadOBJ` rules: OBJ polygons fan-triangulated, the first
/// shape only, identical STL vertices merged), for drawing: vertices in the file's frame, unscaled; triangles index
/// `vertices`. Place a vertex in a geom's frame with [`crate::model::Mesh::vertex_in_geom_frame`]. The error says
/// what is wrong (and on which line); the caller adds the file name.
pub fn read_mesh_triangles(bytes: &[u8], extension: &str) -> Result<MeshTriangles, String> {
    let data = meshfile::parse(bytes, extension)?;
    Ok((data.vertices, data.faces))
}

use crate::Model;
use crate::files::MemoryFiles;
use source::Files;
use std::path::{Path, PathBuf};

/// Caller's choices for loading.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Overrides the compiler's `meshdir` (resolved against the current directory when relative; with
    /// [`load_memory`], a folder of the set, relative to its root).
    pub mesh_dir: Option<PathBuf>,
}

/// A loaded model and what the loader had to say about it.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub model: Model,
    pub warnings: Vec<Warning>,
}

pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    let text = crate::files::read_text_capped(path, crate::files::FileKind::Mjcf).map_err(|error| MjcfError::Io {
        file: path.display().to_string(),
        error,
    })?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    load_text(
        Files::Disk,
        text,
        &path.display().to_string(),
        base_dir,
        Some(path),
        opts,
    )
}

/// Load the model whose main file is `main` in `files` (a path in the set, normalised as
/// [`crate::files::normalise_path`] does): its `<include>`s are looked up in the set as [`load_file`] looks
/// them up on disk (the main file's folder first, then the including file's), its meshes in the compiler's
/// `meshdir`/`assetdir` inside the set, on every target (the browser too). A mesh absent from the set is
/// treated as an absent file on disk. Messages name files by their paths in the set; the model's
/// [`Model::mesh_dir`] is the mesh folder's path in the set (empty for its root), so
/// `files.find(&model.mesh_dir.join(&mesh.file).to_string_lossy())` finds a mesh's bytes for drawing. Files of a
/// set without their folders are found by name ([`MemoryFiles::resolve`]); two mesh paths found as one file so
/// are refused.
pub fn load_memory(files: &MemoryFiles, main: &str, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    let io = |file: &str, error| MjcfError::Io {
        file: file.to_string(),
        error,
    };
    let key = crate::files::normalise_path(main).map_err(|e| io(main, e))?;
    let src = Files::Memory(files);
    let path = Path::new(&key);
    let text = src
        .read_text(path, crate::files::FileKind::Mjcf)
        .map_err(|e| io(&key, e))?;
    let base_dir = path.parent().unwrap_or(Path::new(""));
    let loaded = load_text(src, text, &key, base_dir, Some(path), opts)?;
    one_file_per_mesh_path(files, &loaded.model).map_err(|e| io(&key, e))?;
    Ok(loaded)
}

/// Refuses a model whose meshes at two different paths were both found, by name, as one file of a set whose
/// folders were lost ([`MemoryFiles::resolve`]: `visual/link0.obj` and `collision/link0.obj` from the picked
/// files' one `link0.obj`): the model would silently draw and weigh one mesh for two.
fn one_file_per_mesh_path(files: &MemoryFiles, model: &crate::Model) -> Result<(), crate::files::FileError> {
    let mut wanted_by: std::collections::BTreeMap<&str, String> = std::collections::BTreeMap::new();
    for mesh in model.meshes.iter().filter(|m| m.read) {
        let Ok(wanted) = crate::files::normalise_path(&model.mesh_dir.join(&mesh.file).to_string_lossy()) else {
            continue;
        };
        let Ok(Some(found)) = files.resolve(&wanted) else {
            continue;
        };
        match wanted_by.get(found) {
            Some(first) if *first != wanted => {
                return Err(crate::files::FileError::NameClash {
                    first: first.clone(),
                    second: wanted,
                    found: found.to_string(),
                });
            }
            Some(_) => {}
            None => {
                wanted_by.insert(found, wanted);
            }
        }
    }
    Ok(())
}

/// Parse and compile MJCF text. `source_name` names the text in messages; `base_dir` stands for the directory
/// of the main model file: the compiler's `meshdir` and the paths of `<include>` elements are resolved against it
/// (includes then also relative to the including file's directory, as [`load_file`] does).
pub fn load_str(xml: &str, source_name: &str, base_dir: &Path, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    load_text(Files::Disk, xml.to_string(), source_name, base_dir, None, opts)
}

fn load_text(
    files: Files<'_>,
    xml: String,
    source_name: &str,
    base_dir: &Path,
    main_path: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Loaded, MjcfError> {
    let main = source::Source {
        name: source_name.to_string(),
        text: xml,
    };
    let sources = source::gather(files, main, base_dir, main_path)?;
    let mut docs = Vec::with_capacity(sources.files.len());
    for s in &sources.files {
        docs.push(source::Parsed {
            name: s.name.clone(),
            doc: source::parse_xml(&s.text, &s.name)?,
        });
    }
    let includes = sources
        .includes
        .iter()
        .map(|&(from, byte, to)| (docs[from].doc.input_text().as_ptr() as usize + byte, to))
        .collect();
    let mut ctx = parse::Ctx {
        docs: &docs,
        includes,
        warnings: Vec::new(),
    };
    let model = compile::compile(
        &mut ctx,
        docs[0].doc.root_element(),
        files,
        base_dir,
        opts.mesh_dir.as_deref(),
    )?;
    Ok(Loaded {
        model,
        warnings: ctx.warnings,
    })
}
