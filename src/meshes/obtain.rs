//! A newcomer's first run shows the real robot: find the meshes, or download them into the user's cache, or say
//! why the primitives are drawn instead — one decision, shared by the CLI and the desktop app.

use super::{
    FetchReport, MeshError, TriangleMesh, default_cache_dir, fetch_meshes, load_draw_meshes, mesh_base_url,
    resolve_mesh_dir,
};
use crate::Model;
use std::path::{Path, PathBuf};

/// Where the drawn meshes came from, or why there are none.
#[derive(Debug)]
pub enum MeshSource {
    /// Found in a directory (`--meshes`, `IMPEDANCE_LAB_MESHES`, `assets/baxter/meshes/` or the cache).
    Found(PathBuf),
    /// Downloaded into the cache directory just now (verified against the committed SHA-256 list).
    Fetched(PathBuf, FetchReport),
    /// None: draw the collision primitives. The reason is a sentence for the log and the screen.
    Missing(String),
}

/// The meshes to draw (simplified for drawing, see [`load_draw_meshes`]) and where they came from. `model`'s meshes
/// are loaded from the first directory
/// [`resolve_mesh_dir`] finds; when there is none (or the cache is incomplete) and `offline` is false, the committed
/// list is downloaded from [`mesh_base_url`] into [`default_cache_dir`] first, `progress(done, total, path)`
/// reporting each file. Any failure (download, hash, a malformed STL) is not an error: it is the `Missing` reason
/// and the caller draws primitives. A model without mesh geoms needs nothing and is `Found` in no directory.
pub fn obtain_meshes(
    model: &Model,
    cli_dir: Option<&Path>,
    offline: bool,
    mut progress: impl FnMut(usize, usize, &str),
) -> (Option<Vec<TriangleMesh>>, MeshSource) {
    if model.meshes.is_empty() {
        return (Some(Vec::new()), MeshSource::Found(PathBuf::new()));
    }
    let load = |dir: &Path| -> Result<Vec<TriangleMesh>, MeshError> { load_draw_meshes(model, dir) };
    let cache = default_cache_dir();
    let found = resolve_mesh_dir(cli_dir);
    let mut note = String::new();
    if let Some(cli) = cli_dir
        && found.as_deref() != Some(cli)
    {
        note = format!("--meshes {} is not a directory; ", cli.display());
    }
    // A directory that is not the cache is the user's: use it as it is (a broken file there is theirs to fix).
    if let Some(dir) = found.as_ref().filter(|d| cache.as_ref() != Some(*d) || offline) {
        return match load(dir) {
            Ok(meshes) => (Some(meshes), MeshSource::Found(dir.clone())),
            Err(e) => (None, MeshSource::Missing(format!("{note}{e}"))),
        };
    }
    if offline {
        return (
            None,
            MeshSource::Missing(format!("{note}no mesh directory found and --offline given")),
        );
    }
    let Some(cache) = cache else {
        return (
            None,
            MeshSource::Missing(format!(
                "{note}no mesh directory found and no cache directory (HOME unset)"
            )),
        );
    };
    let url = mesh_base_url();
    match fetch_meshes(&url, &cache, &mut progress) {
        Ok(report) => match load(&cache) {
            Ok(meshes) if report.downloaded.is_empty() => (Some(meshes), MeshSource::Found(cache)),
            Ok(meshes) => (Some(meshes), MeshSource::Fetched(cache, report)),
            Err(e) => (None, MeshSource::Missing(format!("{note}{e}"))),
        },
        Err(e) => (
            None,
            MeshSource::Missing(format!("{note}fetching the meshes failed: {e}")),
        ),
    }
}

impl std::fmt::Display for MeshSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshSource::Found(dir) if dir.as_os_str().is_empty() => write!(f, "the model has no meshes"),
            MeshSource::Found(dir) => write!(f, "meshes from {}", dir.display()),
            MeshSource::Fetched(dir, r) => write!(
                f,
                "downloaded {} meshes ({:.1} MB) into {}",
                r.downloaded.len(),
                r.bytes as f64 / 1e6,
                dir.display()
            ),
            MeshSource::Missing(why) => write!(f, "no meshes: drawing collision primitives ({why})"),
        }
    }
}

/// The desktop's Baxter meshes for [`super::draw_meshes_for`]: [`obtain_meshes`] with `--meshes DIR` (`cli_dir`)
/// and `offline`, `progress(done, total, path)` while files download.
#[derive(Default)]
pub struct NativeBaxterMeshes {
    pub cli_dir: Option<PathBuf>,
    pub offline: bool,
    #[allow(clippy::type_complexity)]
    pub progress: Option<Box<dyn Fn(usize, usize, &str) + Send + Sync>>,
}

impl super::BaxterMeshes for NativeBaxterMeshes {
    fn baxter_meshes(&self, model: &Model) -> Result<super::BaxterFound, String> {
        let (meshes, source) = obtain_meshes(model, self.cli_dir.as_deref(), self.offline, |done, total, path| {
            if let Some(p) = &self.progress {
                p(done, total, path)
            }
        });
        match (meshes, source) {
            (Some(meshes), source) => Ok(super::BaxterFound {
                fetched: matches!(source, MeshSource::Fetched(..)),
                from: source.to_string(),
                meshes,
            }),
            (None, MeshSource::Missing(why)) => Err(why),
            (None, source) => Err(source.to_string()),
        }
    }
}
