//! MJCF (MuJoCo XML) loader: parses with roxmltree and compiles into a [`crate::Model`].
//!
//! API contract:
//! - [`load_file`] reads a file; [`load_str`] parses text with a source name used in messages.
//! - Errors are [`MjcfError`] naming file, line:column, element and attribute; unknown elements/attributes become
//!   [`Warning`]s in [`Loaded::warnings`].
//! - At the end the loader calls [`crate::dynamics::set_constants`] to fill model constants (`dof_invweight0`).
//!
//! Supported subset and decisions (MuJoCo's semantics unless said otherwise):
//! - `<compiler>`: angle (default degree), meshdir/assetdir, eulerseq, autolimits, inertiafromgeom,
//!   inertiagrouprange, boundmass, boundinertia, balanceinertia, settotalmass, discardvisual, strippath;
//!   fusestatic="true" warns (bodies are kept); texture/mesh-processing settings are ignored silently.
//! - `<option>`: timestep, gravity, integrator (Euler, RK4; implicit/implicitfast load as Euler with a warning),
//!   flags contact/limit/gravity; any other option attribute or non-default flag warns.
//! - Bodies, inertials (diaginertia / fullinertia), hinge and slide joints, primitive and mesh geoms, sites,
//!   meshes (files are not read), materials, default classes with class/childclass, `<motor>` actuators.
//! - Other actuator types (`general`, `position`, ...) are skipped with a warning so the tree still loads.
//! - Errors ([`MjcfError::Unsupported`]): ball/free joints, `freejoint`, tendons, equality constraints,
//!   `include`, `frame`/`composite`/`replicate`/`attach` in bodies, hfield/sdf geoms, mesh fitting, non-joint
//!   motor transmissions.
//! - Invalid ([`MjcfError::Invalid`], at a [`Location`]): non-finite or malformed numbers, wrong component
//!   counts, unknown mesh/material/class/joint names, duplicate names, negative masses/inertias, lower > upper
//!   ranges, zero axes/quaternions, inertias violating A + B >= C, and (as MuJoCo) moving bodies whose welded
//!   subtree has no mass or rotational inertia.
//! - Attributes that affect dynamics but are not modelled (`frictionloss`, `solreflimit`, motor `forcerange`,
//!   option `density`/`viscosity`, non-default flags...) are ignored with a warning; unknown elements and
//!   attributes warn too. Mesh geoms add no mass when a body takes its inertia from geoms (mesh files are not
//!   read; warned). Mesh geoms keep their authored pose (MuJoCo re-centres them at the mesh's inertial frame).
//! - Deliberately ignored without a warning: `size`, `visual`, `statistic`, `contact` (contacts are not simulated;
//!   an enabled contact flag warns once), cameras, lights, textures; rendering/contact-only attributes.
//!   `sensor`, `keyframe`, `custom`, `extension`, `deformable` warn with the number of skipped elements.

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
mod tests_include;
#[cfg(test)]
mod tests_mesh;

pub use error::{Location, MjcfError, Warning};

use crate::Model;
use std::path::{Path, PathBuf};

/// Caller's choices for loading.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Overrides the compiler's `meshdir` (resolved against the current directory when relative).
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
    load_text(text, &path.display().to_string(), base_dir, Some(path), opts)
}

/// Parse and compile MJCF text. `source_name` names the text in messages; `base_dir` stands for the directory
/// of the main model file: the compiler's `meshdir` and the paths of `<include>` elements are resolved against it
/// (includes then also relative to the including file's directory, as [`load_file`] does).
pub fn load_str(xml: &str, source_name: &str, base_dir: &Path, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    load_text(xml.to_string(), source_name, base_dir, None, opts)
}

fn load_text(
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
    let sources = source::gather(main, base_dir, main_path)?;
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
    let model = compile::compile(&mut ctx, docs[0].doc.root_element(), base_dir, opts.mesh_dir.as_deref())?;
    Ok(Loaded {
        model,
        warnings: ctx.warnings,
    })
}
