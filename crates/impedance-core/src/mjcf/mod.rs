//! MJCF (MuJoCo XML) loader: parses with roxmltree and compiles into a [`crate::Model`].
//!
//! API contract:
//! - [`load_file`] reads a file; [`load_str`] parses text with a source name used in messages.
//! - Errors are [`MjcfError`] naming file, line:column, element and attribute; unknown elements/attributes become
//!   [`Warning`]s in [`Loaded::warnings`].
//! - At the end the loader calls [`crate::dynamics::set_constants`] to fill model constants (`dof_invweight0`,
//!   `body_invweight0`, tendon `length0`/`invweight0`), after the equality frames MuJoCo computes at qpos0.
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
//! - `<tendon><fixed>` (joint/coef lists): `range`/`limited` (autolimits), `solreflimit`/`solimplimit`,
//!   `stiffness`, `damping`, `springlength` (one value, or a two-value deadband; "-1 -1" = the length at the
//!   joints' springref), default classes and `class`; `frictionloss`/`margin` warn, `armature` and `<spatial>`
//!   tendons are refused.
//! - `<equality>`: `connect` (body1/body2/anchor, or site1/site2), `weld` (body1/body2/anchor/relpose/
//!   torquescale, or site1/site2), `joint` (joint1/joint2/polycoef), `tendon` (tendon1/tendon2/polycoef), with
//!   `active`, `solref`, `solimp` and default classes; flex equalities are refused. Joint `solreflimit` and
//!   `solimplimit` are honoured.
//! - Errors ([`MjcfError::Unsupported`]): ball/free joints, `freejoint`, spatial tendons, flex equalities,
//!   `include`, `frame`/`composite`/`replicate`/`attach` in bodies, hfield/sdf geoms, mesh fitting, non-joint
//!   motor transmissions.
//! - Invalid ([`MjcfError::Invalid`], at a [`Location`]): non-finite or malformed numbers, wrong component
//!   counts, unknown mesh/material/class/joint/body/site/tendon names, empty fixed tendons, equalities without
//!   their objects, duplicate names, negative masses/inertias, lower > upper
//!   ranges, zero axes/quaternions, inertias violating A + B >= C, and (as MuJoCo) moving bodies whose welded
//!   subtree has no mass or rotational inertia.
//! - Attributes that affect dynamics but are not modelled (`frictionloss`, joint `margin`, motor `forcerange`,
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
mod orientation;
mod parse;
#[cfg(test)]
mod tests;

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
    load_str(&text, &path.display().to_string(), base_dir, opts)
}

/// Parse and compile MJCF text. `source_name` names the text in messages; `base_dir` is the directory the
/// compiler's `meshdir` is resolved against.
pub fn load_str(xml: &str, source_name: &str, base_dir: &Path, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    let popts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: 1_000_000,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, popts).map_err(|e| {
        let p = e.pos();
        MjcfError::Xml {
            file: source_name.to_string(),
            line: p.row,
            column: p.col,
            message: e.to_string(),
        }
    })?;
    let mut ctx = parse::Ctx {
        file: source_name,
        doc: &doc,
        warnings: Vec::new(),
    };
    let model = compile::compile(&mut ctx, doc.root_element(), base_dir, opts.mesh_dir.as_deref())?;
    Ok(Loaded {
        model,
        warnings: ctx.warnings,
    })
}
