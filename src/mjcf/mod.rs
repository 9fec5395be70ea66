//! MJCF (MuJoCo XML) loader: parses with roxmltree and compiles into a [`crate::Model`].
//!
//! API contract (implemented in this module's files):
//! - [`load_file`] reads a file; [`load_str`] parses text with a source name used in messages.
//! - Errors are [`MjcfError`] naming file, line:column, element and attribute; unknown elements/attributes become
//!   [`Warning`]s in [`Loaded::warnings`].
//! - At the end the loader calls [`crate::dynamics::set_constants`] to fill model constants (`dof_invweight0`).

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

/// Something the loader skipped (unknown element or attribute), with where it was.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    pub file: String,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file, self.line, self.column, self.message)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum MjcfError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {message}")]
    Invalid { file: String, line: u32, column: u32, message: String },
}

pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| MjcfError::Io { file: path.display().to_string(), source })?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    load_str(&text, &path.display().to_string(), base_dir, opts)
}

pub fn load_str(_xml: &str, source_name: &str, _base_dir: &Path, _opts: &LoadOptions) -> Result<Loaded, MjcfError> {
    Err(MjcfError::Invalid {
        file: source_name.to_string(),
        line: 1,
        column: 1,
        message: "MJCF loader not implemented yet".into(),
    })
}
