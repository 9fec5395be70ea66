//! Reading input files with a size limit per kind, so no input — `/dev/zero`, a FIFO, a 100 MB scenario — can
//! exhaust memory or hang: only regular files are read, their size is checked before reading (and the read
//! itself stops one byte past the limit, in case the file grows meanwhile), and the error names the file and
//! the limit. Output files are written with [`write_atomic`]. A model's files can also be held in memory
//! ([`MemoryFiles`], filled file by file or from a `.zip`: [`read_zip`], one central-directory reader for both
//! targets), for the browser, which has no file system.

use std::io::Read;
use std::path::Path;

mod memory;
mod ziparchive;
#[cfg(not(target_arch = "wasm32"))]
mod zipfile;

pub use memory::{MemoryFiles, MemoryLimits, kind_of, normalise_folder, normalise_path};
pub use ziparchive::{ARCHIVE, MAX_COMPRESSION_RATIO, RATIO_EXEMPT_BYTES, ZipEntry, ZipMethod, crc32, read_zip};
#[cfg(not(target_arch = "wasm32"))]
pub use zipfile::inflate;

/// What a file is read as; each kind has its own size limit ([`FileKind::limit_bytes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A scenario (TOML): the presets are ~2 KB.
    Scenario,
    /// An MJCF model (XML): Menagerie's largest robot files are ~100 KB.
    Mjcf,
    /// A mesh (STL / OBJ): Menagerie's largest are a few MB.
    Mesh,
    /// An output directory's `manifest.txt` (100,000 frame names are 2 MB).
    Manifest,
    /// An `inspect --state` file (JSON): 10,000 states of a 30-DoF model are ~10 MB.
    States,
}

impl FileKind {
    /// The largest file of this kind that is read (bytes).
    pub const fn limit_bytes(self) -> u64 {
        match self {
            FileKind::Scenario => 1 << 20,
            FileKind::Mjcf => 16 << 20,
            FileKind::Mesh => 128 << 20,
            FileKind::Manifest => 16 << 20,
            FileKind::States => 32 << 20,
        }
    }

    /// The kind's name in messages.
    pub const fn name(self) -> &'static str {
        match self {
            FileKind::Scenario => "scenario",
            FileKind::Mjcf => "MJCF model",
            FileKind::Mesh => "mesh",
            FileKind::Manifest => "manifest",
            FileKind::States => "states",
        }
    }
}

/// Why an input file was not read. Each message starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{file}: cannot read the file: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: not a regular file (a {kind} file is read only from a regular file)")]
    NotRegular { file: String, kind: &'static str },
    #[error("{file}: {size} bytes is more than a {kind} file may have ({limit} bytes)")]
    TooLarge {
        file: String,
        kind: &'static str,
        size: u64,
        limit: u64,
    },
    #[error("{file}: not UTF-8 text (byte {offset})")]
    NotText { file: String, offset: usize },
    /// A path a [`MemoryFiles`] refuses (absolute, leaving the set's root, empty).
    #[error("{file}: {reason}")]
    BadPath { file: String, reason: &'static str },
    /// No file at this path in a [`MemoryFiles`].
    #[error("{file}: no such file in the model's files")]
    NotInSet { file: String },
    /// A path given twice to a [`MemoryFiles`] (also two zip entries naming one file).
    #[error("{file}: the path is in the set twice")]
    Duplicate { file: String },
    /// One file more than [`MemoryLimits::max_files`].
    #[error("{file}: more than the set's limit of {limit} files")]
    TooManyFiles { file: String, limit: usize },
    /// One file whose bytes take the set past [`MemoryLimits::max_total_bytes`].
    #[error("{file}: the set's files would total {total} bytes, more than its limit of {limit} bytes")]
    TotalTooLarge { file: String, total: u64, limit: u64 },
    /// A file a model names, absent at its path in a [`MemoryFiles`] whose folders were lost, whose name two
    /// files of the set have ([`MemoryFiles::resolve`]).
    #[error(
        "{file}: not in the model's files at that path, and both {first} and {second} have its name (give the files \
         with their folders: the folder itself or a .zip of it)"
    )]
    Ambiguous {
        file: String,
        first: String,
        second: String,
    },
    /// Two paths a model names, both found by name as one file of a [`MemoryFiles`] whose folders were lost.
    #[error(
        "{first} and {second}: both found by name as {found}, one file for two (give the files with their \
         folders: the folder itself or a .zip of it)"
    )]
    NameClash {
        first: String,
        second: String,
        found: String,
    },
    /// A `.zip` that cannot be read (`file` is the entry, or "zip archive" for the whole).
    #[error("{file}: {message}")]
    Zip { file: String, message: String },
    /// A zip entry that inflates past the size it declares (a zip bomb): reading stopped one byte past it.
    #[error("{file}: inflates to more than the {declared} bytes it declares (refused as a zip bomb)")]
    Inflates { file: String, declared: u64 },
}

/// The bytes of a regular file of at most `kind.limit_bytes()` bytes.
pub fn read_capped(path: &Path, kind: FileKind) -> Result<Vec<u8>, FileError> {
    let file_name = || path.display().to_string();
    let io = |source| FileError::Io {
        file: file_name(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(FileError::NotRegular {
            file: file_name(),
            kind: kind.name(),
        });
    }
    let limit = kind.limit_bytes();
    let too_large = |size| FileError::TooLarge {
        file: file_name(),
        kind: kind.name(),
        size,
        limit,
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Prefix of a file being written: `NAME` is written as `.partial-NAME` beside it and renamed when complete.
pub const PARTIAL_PREFIX: &str = ".partial-";

/// The temporary name `path` is written under before it is renamed into place.
pub fn partial_path(path: &Path) -> std::path::PathBuf {
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy());
    path.with_file_name(format!("{PARTIAL_PREFIX}{name}"))
}

/// Write `bytes` to `path` whole or not at all: into [`partial_path`] beside it, flushed to disk, then renamed
/// over `path` (a rename within one directory is atomic), so a reader never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let temp = partial_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// [`read_capped`] as UTF-8 text.
pub fn read_text_capped(path: &Path, kind: FileKind) -> Result<String, FileError> {
    let bytes = read_capped(path, kind)?;
    String::from_utf8(bytes).map_err(|e| FileError::NotText {
        file: path.display().to_string(),
        offset: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_devices_directories_and_oversized_files() {
        let dir = std::env::temp_dir().join(format!("impedance-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(matches!(
            read_capped(Path::new("/dev/zero"), FileKind::Mjcf),
            Err(FileError::NotRegular { .. })
        ));
        assert!(matches!(
            read_capped(&dir, FileKind::Scenario),
            Err(FileError::NotRegular { .. })
        ));
        let big = dir.join("big.toml");
        std::fs::write(&big, vec![b'#'; (FileKind::Scenario.limit_bytes() + 1) as usize]).unwrap();
        let e = read_capped(&big, FileKind::Scenario).unwrap_err();
        assert!(
            e.to_string()
                .contains("1048577 bytes is more than a scenario file may have (1048576 bytes)"),
            "{e}"
        );
        let ok = dir.join("ok.toml");
        std::fs::write(&ok, b"name = 'x'").unwrap();
        assert_eq!(read_text_capped(&ok, FileKind::Scenario).unwrap(), "name = 'x'");
        std::fs::write(&ok, [0xff, 0xfe]).unwrap();
        assert!(matches!(
            read_text_capped(&ok, FileKind::Scenario),
            Err(FileError::NotText { offset: 0, .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_writes_leave_the_whole_file_or_nothing() {
        let dir = std::env::temp_dir().join(format!("impedance-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.csv");
        write_atomic(&path, b"old").unwrap();
        write_atomic(&path, b"new, complete").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new, complete");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(
            names,
            [std::ffi::OsString::from("out.csv")],
            "no temporary file is left"
        );
        assert!(write_atomic(&dir.join("missing/out.csv"), b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
