//! The Baxter link meshes: where they are ([`resolve_mesh_dir`]), what they must be (the committed SHA-256 list,
//! [`manifest`]), how they are parsed ([`load_stl`]; OBJ files, as Menagerie's, through the loader's own reader
//! [`crate::mjcf::read_mesh_triangles`]) and simplified ([`cluster_simplify`]), and, natively, how they
//! are downloaded and verified ([`fetch_meshes`]). Verify, parse, simplify is one pipeline for both shells: files
//! from a directory ([`load_draw_meshes`], natively) or fetched into memory ([`MeshFiles`], the browser) become the
//! [`TriangleMesh`]es that the renderer draws.
//!
//! The meshes are not in the repository: `scripts/fetch-meshes` (or [`fetch_meshes`]) downloads them from a pinned
//! commit and checks each file against `assets/baxter/MESHES.sha256`, which is committed and embedded here.

mod draw;
#[cfg(not(target_arch = "wasm32"))]
mod fetch;
#[cfg(not(target_arch = "wasm32"))]
mod obtain;
mod resolve;
mod simplify;
mod stl;

pub use draw::{MeshFiles, draw_meshes_in};
#[cfg(not(target_arch = "wasm32"))]
pub(crate) use fetch::hash_file as file_sha256;
#[cfg(not(target_arch = "wasm32"))]
pub use fetch::{DEFAULT_MESH_URL, FetchReport, MESH_URL_ENV, fetch_files, fetch_meshes, mesh_base_url};
#[cfg(not(target_arch = "wasm32"))]
pub use obtain::{MeshSource, NativeBaxterMeshes, obtain_meshes};
pub use resolve::{
    BaxterFound, BaxterMeshes, DrawMeshes, DrawSource, ModelFiles, NoBaxterMeshes, draw_meshes_for, uses_baxter_meshes,
};
pub use simplify::{DRAW_CELL_M, cluster_simplify};
pub use stl::{TriangleMesh, load_stl};

use std::path::{Path, PathBuf};

/// Environment variable naming the mesh directory (after `--meshes DIR`, before `assets/baxter/meshes/`).
pub const MESH_DIR_ENV: &str = "IMPEDANCE_LAB_MESHES";

/// The mesh directory of a checkout, relative to the working directory.
pub const REPO_MESH_DIR: &str = "assets/baxter/meshes";

/// The committed SHA-256 list (`sha256  ./path` lines, paths relative to the mesh directory).
pub const MANIFEST_TEXT: &str = include_str!("../../assets/baxter/MESHES.sha256");

/// Everything that can go wrong with meshes; each variant names the file it is about.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The bytes are not a valid STL (truncated, corrupt, non-finite coordinates, no triangles).
    #[error("STL `{name}`: {reason}")]
    Stl { name: String, reason: String },
    /// The bytes are not a valid Wavefront OBJ (as the loader's reader judges it: bad index, no triangles, …).
    #[error("OBJ `{name}`: {reason}")]
    Obj { name: String, reason: String },
    /// A mesh file is missing, not a regular file or larger than [`crate::files::FileKind::Mesh`]'s limit.
    #[error(transparent)]
    Read(#[from] crate::files::FileError),
    /// Reading or writing a local file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A mesh could not be downloaded (connection, HTTP status, interrupted body).
    #[error("downloading `{file}` from {url}: {reason}")]
    Download { file: String, url: String, reason: String },
    /// A file's SHA-256 is not the one in the committed list.
    #[error("SHA-256 mismatch for `{file}`: expected {expected}, got {actual}")]
    HashMismatch {
        file: String,
        expected: String,
        actual: String,
    },
    /// A line of a SHA-256 list is malformed.
    #[error("SHA-256 list, line {line}: {reason}")]
    Manifest { line: usize, reason: String },
    /// A mesh the model names is not among the files at hand ([`MeshFiles`]).
    #[error("mesh `{file}` is not among the fetched files")]
    MissingFile { file: String },
}

/// One file of the SHA-256 list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshEntry {
    /// Path relative to the mesh directory, `/`-separated, without the leading `./` (e.g. `head/H0.STL`).
    pub path: String,
    /// Expected SHA-256, lowercase hex (64 characters).
    pub sha256: String,
}

/// Parses a `sha256sum`-style list: `<64 hex>  <path>` per line, blank lines and `#` comments skipped. Paths must
/// be relative and must not contain `..`, so a list can never make a download write outside its directory.
pub fn parse_manifest(text: &str) -> Result<Vec<MeshEntry>, MeshError> {
    let mut entries = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |reason: String| MeshError::Manifest { line: i + 1, reason };
        let (hash, path) = line
            .split_once(char::is_whitespace)
            .ok_or_else(|| err(format!("expected `<sha256>  <path>`, got {line:?}")))?;
        let path = path.trim_start().trim_start_matches('*');
        if hash.len() != 64 || !hash.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err(format!("not a SHA-256 (64 hex digits): {hash:?}")));
        }
        let path = path.strip_prefix("./").unwrap_or(path);
        if path.is_empty()
            || path.starts_with('/')
            || path.contains('\\')
            || path.split('/').any(|c| c.is_empty() || c == "." || c == "..")
        {
            return Err(err(format!(
                "path must be relative, without `.`/`..` components: {path:?}"
            )));
        }
        entries.push(MeshEntry {
            path: path.to_string(),
            sha256: hash.to_ascii_lowercase(),
        });
    }
    Ok(entries)
}

/// The committed list of the report's meshes ([`MANIFEST_TEXT`]). Its validity is checked by a unit test.
pub fn manifest() -> Vec<MeshEntry> {
    parse_manifest(MANIFEST_TEXT).expect("assets/baxter/MESHES.sha256 is valid (checked by a unit test)")
}

/// The mesh directory, in this order: `cli` (`--meshes DIR`), the environment variable [`MESH_DIR_ENV`]
/// (`IMPEDANCE_LAB_MESHES`, ignored when empty), [`REPO_MESH_DIR`] (`assets/baxter/meshes/`, relative to the
/// working directory), and last the cache directory that [`fetch_meshes`] fills by default
/// ([`default_cache_dir`]). A candidate counts only if it is an existing directory; `None` when none is (the caller
/// then draws primitives and says so). A `cli` or environment path that is not a directory is skipped, so a caller
/// that wants to warn about it compares the result with what it passed.
pub fn resolve_mesh_dir(cli: Option<&Path>) -> Option<PathBuf> {
    let env = std::env::var_os(MESH_DIR_ENV)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from);
    cli.map(Path::to_path_buf)
        .into_iter()
        .chain(env)
        .chain(std::iter::once(PathBuf::from(REPO_MESH_DIR)))
        .chain(default_cache_dir())
        .find(|p| p.is_dir())
}

/// Read and parse every mesh of `model` from `dir` (each `model.meshes[i].file`, with its scale), in model order.
/// The first file that is missing or malformed is the error, naming it.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_model_meshes(model: &crate::Model, dir: &Path) -> Result<Vec<TriangleMesh>, MeshError> {
    draw::parse_model_meshes(model, |file| {
        let path = dir.join(file);
        // only a regular file of at most FileKind::Mesh's limit, refused from its size before reading
        let bytes = crate::files::read_capped(&path, crate::files::FileKind::Mesh)?;
        Ok((bytes.into(), path.display().to_string()))
    })
}

/// [`load_model_meshes`], each simplified for drawing ([`cluster_simplify`] at [`DRAW_CELL_M`]), as the browser's
/// [`MeshFiles::draw_meshes`] does: what the renderer takes.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_draw_meshes(model: &crate::Model, dir: &Path) -> Result<Vec<TriangleMesh>, MeshError> {
    Ok(draw::for_drawing(&load_model_meshes(model, dir)?))
}

/// Where downloaded meshes go by default: the user's cache directory + `impedance-lab/meshes`, from std environment
/// variables only (no `dirs` crate: four lines of lookup do not need a dependency): `$XDG_CACHE_HOME`, else
/// `$HOME/.cache` on Linux and other Unixes, `$HOME/Library/Caches` on macOS, `%LOCALAPPDATA%` on Windows. Relative
/// `XDG_CACHE_HOME` values are ignored, as the XDG specification asks. `None` when no variable is set.
pub fn default_cache_dir() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    let base = if cfg!(windows) {
        var("LOCALAPPDATA")
    } else if cfg!(target_os = "macos") {
        var("HOME").map(|h| h.join("Library/Caches"))
    } else {
        var("XDG_CACHE_HOME")
            .filter(|p| p.is_absolute())
            .or_else(|| var("HOME").map(|h| h.join(".cache")))
    };
    base.map(|b| b.join("impedance-lab").join("meshes"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_manifest_is_valid() {
        let m = parse_manifest(MANIFEST_TEXT).unwrap();
        assert_eq!(m.len(), 18);
        assert!(m.iter().all(|e| e.path.ends_with(".STL") && !e.path.starts_with("./")));
        assert_eq!(m[0].path, "base/PEDESTAL.STL");
    }

    #[test]
    fn manifest_rejects_bad_lines() {
        for bad in [
            "nothex  a.STL",
            &format!("{}  ../x.STL", "a".repeat(64)),
            &format!("{}  /abs.STL", "a".repeat(64)),
        ] {
            assert!(
                matches!(parse_manifest(bad), Err(MeshError::Manifest { line: 1, .. })),
                "{bad}"
            );
        }
    }
}
