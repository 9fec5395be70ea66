//! Loader errors and warnings, each naming file, line:column and (where it applies) element and attribute.

/// Something the loader skipped or approximated (unknown element or attribute, unsupported feature that is safe
/// to leave out), with where it was.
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

/// Why a model could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MjcfError {
    /// The file could not be read (missing, not a regular file, larger than [`crate::files::FileKind::Mjcf`]'s
    /// limit, not UTF-8); the message names the file.
    #[error("{error}")]
    Io {
        file: String,
        error: crate::files::FileError,
    },
    /// The text is not well-formed XML (or uses a DTD, which is refused).
    #[error("{file}:{line}:{column}: XML error: {message}")]
    Xml {
        file: String,
        line: u32,
        column: u32,
        message: String,
    },
    /// Well-formed XML that is not a valid model: bad number, wrong count, unknown name, bad value...
    #[error("{at}: {message}")]
    Invalid { at: Location, message: String },
    /// A valid MJCF feature this engine does not represent (tendons, equality constraints, ball/free joints,
    /// `include`, ...); loading it without the feature would give a wrong model.
    #[error("{at} is not supported: {message}")]
    Unsupported { at: Location, message: String },
    /// Several problems found in one model (every unsupported feature, not only the first: top-level sections
    /// first, then the body tree), shown one per line.
    #[error("{}", several(.0))]
    Several(Vec<MjcfError>),
}

fn several(all: &[MjcfError]) -> String {
    let lines: Vec<String> = all.iter().map(ToString::to_string).collect();
    format!("{} problems:\n{}", all.len(), lines.join("\n"))
}

/// Where in a model file a problem is: file, line:column (of the element's start tag or of the attribute), the
/// element, and the attribute when the problem is one attribute's value (`None` when it is the element itself:
/// a missing child, a duplicate name...). Shown as `file:line:column: <element> attribute 'name'`.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    pub file: String,
    pub line: u32,
    pub column: u32,
    pub element: String,
    pub attribute: Option<String>,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: <{}>", self.file, self.line, self.column, self.element)?;
        match &self.attribute {
            Some(a) => write!(f, " attribute '{a}'"),
            None => Ok(()),
        }
    }
}

impl MjcfError {
    /// Line of the error (0 for I/O errors).
    pub fn line(&self) -> u32 {
        match self {
            MjcfError::Io { .. } => 0,
            MjcfError::Xml { line, .. } => *line,
            MjcfError::Invalid { at, .. } | MjcfError::Unsupported { at, .. } => at.line,
            MjcfError::Several(all) => all.first().map_or(0, MjcfError::line),
        }
    }
}
