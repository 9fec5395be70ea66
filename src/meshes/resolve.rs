//! Which meshes a model is drawn with, decided once for every path a model comes by — a built-in robot, a
//! scenario's `model` (a robot name or an MJCF path), an MJCF opened or dropped in the app, a folder or `.zip` the
//! browser was given:
//!
//! 1. a model without mesh geoms needs nothing;
//! 2. the report's Baxter (every mesh file one of [`super::manifest`]'s) gets the report's meshes from the shell's
//!    [`BaxterMeshes`] (natively `--meshes`, `IMPEDANCE_LAB_MESHES`, `assets/baxter/meshes/`, the cache, the pinned
//!    download; in the browser the files fetched with the page), and only when those are missing its own folder's;
//! 3. any other model gets its own mesh files: from its mesh directory ([`crate::Model::mesh_dir`], where the loader
//!    already read them for the inertia) on disk, or from the files in memory it was loaded from;
//! 4. primitives only when the files are truly absent, with a note naming what is missing.
//!
//! [`draw_meshes_for`] is that decision; the shells only say where the model's files are ([`ModelFiles`]) and how
//! Baxter's meshes are had.

use super::{MeshError, TriangleMesh};
use crate::Model;

/// Where a model's own files are.
#[derive(Clone, Copy)]
pub enum ModelFiles<'a> {
    /// On disk: the mesh files under [`Model::mesh_dir`] (natively).
    Disk,
    /// In memory: the set the model was loaded from ([`crate::mjcf::load_memory`]).
    Memory(&'a crate::files::MemoryFiles),
    /// None of its own (the embedded Baxter model, or a shell without files): only the Baxter meshes can apply.
    Nowhere,
}

/// Where the drawn meshes came from, or why there are none.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DrawSource {
    /// The model has no mesh geoms.
    NoMeshes,
    /// The model's own files (its mesh directory, or the set in memory it came from; named here).
    Own(String),
    /// The report's Baxter meshes as the shell found or fetched them ([`BaxterFound`]).
    Baxter { from: String, fetched: bool },
    /// None: the collision primitives are drawn. The reason names what is missing.
    Missing(String),
}

impl std::fmt::Display for DrawSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DrawSource::NoMeshes => f.write_str("the model has no meshes"),
            DrawSource::Own(from) => write!(f, "meshes from {from}"),
            DrawSource::Baxter { from, .. } => f.write_str(from),
            DrawSource::Missing(why) => write!(f, "no meshes: drawing collision primitives ({why})"),
        }
    }
}

/// A model's meshes as drawn (in model order; `None`: the primitives stand in) and where they came from.
pub struct DrawMeshes {
    pub meshes: Option<Vec<TriangleMesh>>,
    pub source: DrawSource,
}

impl DrawMeshes {
    fn drawn(meshes: Vec<TriangleMesh>, source: DrawSource) -> Self {
        DrawMeshes {
            meshes: Some(meshes),
            source,
        }
    }

    fn missing(why: String) -> Self {
        DrawMeshes {
            meshes: None,
            source: DrawSource::Missing(why),
        }
    }

    /// The line for the log or the status bar when it is worth one: a download, or primitives and why.
    pub fn note(&self) -> Option<String> {
        match &self.source {
            DrawSource::Missing(_) => Some(self.source.to_string()),
            DrawSource::Baxter { from, fetched: true } => Some(from.clone()),
            _ => None,
        }
    }
}

/// The report's Baxter meshes as a shell has them: the meshes as drawn, a sentence saying where they came from,
/// and whether they were downloaded just now.
pub struct BaxterFound {
    pub meshes: Vec<TriangleMesh>,
    pub from: String,
    pub fetched: bool,
}

/// How a shell has the report's Baxter meshes.
pub trait BaxterMeshes {
    /// The Baxter meshes of `model` as drawn, or why not.
    fn baxter_meshes(&self, model: &Model) -> Result<BaxterFound, String>;
}

/// A shell without Baxter's meshes (a test, a browser build without them).
pub struct NoBaxterMeshes(pub &'static str);

impl BaxterMeshes for NoBaxterMeshes {
    fn baxter_meshes(&self, _model: &Model) -> Result<BaxterFound, String> {
        Err(self.0.to_string())
    }
}

/// Whether `model` draws the report's Baxter meshes: it has mesh geoms and every mesh file is one of the
/// committed list's ([`super::manifest`], matched by its path below the mesh directory).
pub fn uses_baxter_meshes(model: &Model) -> bool {
    if model.meshes.is_empty() {
        return false;
    }
    let list = super::manifest();
    model.meshes.iter().all(|m| {
        let path = super::draw::list_path(&m.file);
        list.iter().any(|e| e.path == path)
    })
}

/// The model's meshes as drawn, decided as the module doc says: Baxter's through `baxter`, any other model's from
/// its own `files`, primitives with a note naming what is missing.
pub fn draw_meshes_for(model: &Model, files: ModelFiles<'_>, baxter: &dyn BaxterMeshes) -> DrawMeshes {
    if model.meshes.is_empty() {
        return DrawMeshes::drawn(Vec::new(), DrawSource::NoMeshes);
    }
    if uses_baxter_meshes(model) {
        let why = match baxter.baxter_meshes(model) {
            Ok(found) => {
                let source = DrawSource::Baxter {
                    from: found.from,
                    fetched: found.fetched,
                };
                return DrawMeshes::drawn(found.meshes, source);
            }
            Err(why) => why,
        };
        // a copy of the Baxter model with its meshes beside it still draws them (the embedded model's own
        // folder, `assets/baxter/meshes/`, is one the shell's search already had)
        if model.mesh_dir != std::path::Path::new(super::REPO_MESH_DIR)
            && let Some(Ok((meshes, from))) = own_meshes(model, files)
        {
            return DrawMeshes::drawn(meshes, DrawSource::Own(from));
        }
        return DrawMeshes::missing(why);
    }
    match own_meshes(model, files) {
        Some(Ok((meshes, from))) => DrawMeshes::drawn(meshes, DrawSource::Own(from)),
        Some(Err(e)) => DrawMeshes::missing(missing_reason(model, &e)),
        None => DrawMeshes::missing(format!(
            "the model `{}` came without its mesh files ({} meshes, e.g. `{}`)",
            model.name,
            model.meshes.len(),
            model.meshes[0].file.display()
        )),
    }
}

/// The model's own meshes from `files` and where they are (`None`: it has no files of its own).
fn own_meshes(model: &Model, files: ModelFiles<'_>) -> Option<Result<(Vec<TriangleMesh>, String), MeshError>> {
    match files {
        #[cfg(not(target_arch = "wasm32"))]
        ModelFiles::Disk => {
            Some(super::load_draw_meshes(model, &model.mesh_dir).map(|m| (m, model.mesh_dir.display().to_string())))
        }
        #[cfg(target_arch = "wasm32")]
        ModelFiles::Disk => None,
        ModelFiles::Memory(set) => Some(
            super::draw_meshes_in(model, set).map(|m| (m, format!("the model's files ({})", model.mesh_dir.display()))),
        ),
        ModelFiles::Nowhere => None,
    }
}

/// Why the model's own meshes are not drawn: the file and the folder it was looked for in.
fn missing_reason(model: &Model, e: &MeshError) -> String {
    match e {
        MeshError::Read(_) | MeshError::MissingFile { .. } => format!(
            "{e} (the model's mesh directory is {})",
            if model.mesh_dir.as_os_str().is_empty() {
                ".".to_string()
            } else {
                model.mesh_dir.display().to_string()
            }
        ),
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mjcf::{LoadOptions, load_memory, load_str};
    use std::path::Path;

    /// A tetrahedron, ASCII STL.
    fn tet() -> String {
        let facet = |a: &str, b: &str, c: &str| {
            format!("facet normal 0 0 0\nouter loop\nvertex {a}\nvertex {b}\nvertex {c}\nendloop\nendfacet\n")
        };
        let (o, x, y, z) = ("0 0 0", "0.1 0 0", "0 0.1 0", "0 0 0.1");
        format!(
            "solid t\n{}{}{}{}endsolid t\n",
            facet(o, y, x),
            facet(o, x, z),
            facet(o, z, y),
            facet(x, y, z)
        )
    }

    fn xml(file: &str) -> String {
        format!(
            r#"<mujoco model="m"><compiler meshdir="assets"/>
            <asset><mesh name="a" file="{file}"/></asset>
            <worldbody><body name="b"><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
                <geom type="mesh" mesh="a"/></body></worldbody></mujoco>"#
        )
    }

    struct FakeBaxter;
    impl BaxterMeshes for FakeBaxter {
        fn baxter_meshes(&self, model: &Model) -> Result<BaxterFound, String> {
            Ok(BaxterFound {
                meshes: vec![TriangleMesh::default(); model.meshes.len()],
                from: "baxter's".into(),
                fetched: false,
            })
        }
    }

    #[test]
    fn a_models_own_files_are_drawn_and_baxters_come_from_the_shell() {
        let mut set = crate::files::MemoryFiles::new();
        set.insert("r/m.xml", xml("part.stl").into_bytes()).unwrap();
        set.insert("r/assets/part.stl", tet().into_bytes()).unwrap();
        let model = load_memory(&set, "r/m.xml", &LoadOptions::default()).unwrap().model;
        assert!(!uses_baxter_meshes(&model));
        let d = draw_meshes_for(&model, ModelFiles::Memory(&set), &FakeBaxter);
        assert_eq!(d.meshes.as_ref().map(Vec::len), Some(1));
        assert!(matches!(d.source, DrawSource::Own(_)), "{}", d.source);
        assert_eq!(d.meshes.unwrap()[0].triangle_count(), 4);
        // the files truly absent: primitives, and the note names the file
        let d = draw_meshes_for(&model, ModelFiles::Nowhere, &FakeBaxter);
        assert!(d.meshes.is_none());
        assert!(d.note().unwrap().contains("part.stl"), "{:?}", d.note());
        // a Baxter mesh name goes to the shell's Baxter meshes, even with no files of its own
        let bax = load_str(
            &xml("base/PEDESTAL.STL"),
            "b.xml",
            Path::new("/nonexistent"),
            &LoadOptions::default(),
        );
        // the loader reads meshes it needs for inertia only; an explicit inertial leaves the file unread
        let bax = bax.unwrap().model;
        assert!(uses_baxter_meshes(&bax));
        let d = draw_meshes_for(&bax, ModelFiles::Nowhere, &FakeBaxter);
        assert_eq!(
            d.source,
            DrawSource::Baxter {
                from: "baxter's".into(),
                fetched: false
            }
        );
        assert_eq!(d.note(), None, "found, not downloaded: nothing to say");
        let d = draw_meshes_for(&bax, ModelFiles::Nowhere, &NoBaxterMeshes("none here"));
        assert_eq!(d.source, DrawSource::Missing("none here".into()));
    }
}
