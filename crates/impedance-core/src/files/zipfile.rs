//! A `.zip` of a model's folder read into a [`MemoryFiles`], zip-bomb safe: the archive's central directory is
//! checked first — entry count, each kept file's declared size against its kind's limit, their sum against the
//! set's total — before any entry is inflated, and each entry is then read through a hard cap of its declared
//! size (one byte more is an error), so no archive makes the reader hold more than the limits allow. Stored and
//! deflate entries only; directories, symbolic links and the junk archivers add (`__MACOSX/`, `._*`,
//! `.DS_Store`, `Thumbs.db`) are skipped; encrypted entries are refused.

use super::FileError;
use super::memory::{Held, MemoryFiles, MemoryLimits, admit, normalise_path};
use std::collections::BTreeSet;
use std::io::Read;

/// Name of the archive in messages about it as a whole.
const ARCHIVE: &str = "zip archive";

/// Whether an entry is an archiver's by-product rather than a file of the folder.
fn is_junk(path: &str) -> bool {
    path.split('/').any(|c| c == "__MACOSX")
        || path
            .rsplit('/')
            .next()
            .is_some_and(|n| n.starts_with("._") || n == ".DS_Store" || n.eq_ignore_ascii_case("Thumbs.db"))
}

impl MemoryFiles {
    /// The files of a `.zip` archive with [`MemoryLimits::DEFAULT`] (see the module doc). Paths are the
    /// entries' names, normalised; call [`MemoryFiles::strip_common_folder`] to drop a wrapping folder.
    pub fn from_zip(bytes: &[u8]) -> Result<MemoryFiles, FileError> {
        MemoryFiles::from_zip_with_limits(bytes, MemoryLimits::DEFAULT)
    }

    /// [`MemoryFiles::from_zip`] with other limits.
    pub fn from_zip_with_limits(bytes: &[u8], limits: MemoryLimits) -> Result<MemoryFiles, FileError> {
        let zip_err = |file: &str, e: zip::result::ZipError| FileError::Zip {
            file: file.to_string(),
            message: e.to_string(),
        };
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| zip_err(ARCHIVE, e))?;
        // A folder entry per file at most, besides the files themselves.
        let max_entries = limits.max_files.saturating_mul(2);
        if archive.len() > max_entries {
            return Err(FileError::Zip {
                file: ARCHIVE.into(),
                message: format!(
                    "{} entries, more than {max_entries} (twice the limit of {} files)",
                    archive.len(),
                    limits.max_files
                ),
            });
        }
        // First pass, the central directory only: which entries are kept, under which path, of what size.
        let mut set = MemoryFiles::with_limits(limits);
        let mut keep: Vec<(usize, String, u64)> = Vec::new();
        let mut keys = BTreeSet::new();
        let mut declared_total = 0u64;
        for i in 0..archive.len() {
            let entry = archive.by_index_raw(i).map_err(|e| zip_err(ARCHIVE, e))?;
            let name = entry.name().map_err(|e| zip_err(ARCHIVE, e))?.into_owned();
            if entry.is_dir() || entry.is_symlink() || name.ends_with('/') || name.ends_with('\\') {
                continue;
            }
            let key = normalise_path(&name)?;
            if is_junk(&key) {
                continue;
            }
            if entry.encrypted() {
                return Err(FileError::Zip {
                    file: key,
                    message: "an encrypted entry (not read)".into(),
                });
            }
            let size = entry.size();
            // The limits as `insert` applies them, on the declared sizes, before anything is inflated.
            let held = Held {
                files: keep.len(),
                bytes: declared_total,
                has_key: keys.contains(&key),
            };
            admit(limits, held, &key, size)?;
            keys.insert(key.clone());
            declared_total += size;
            keep.push((i, key, size));
        }
        // Second pass: inflate each kept entry through a hard cap of its declared size.
        for (i, key, declared) in keep {
            let mut entry = archive.by_index(i).map_err(|e| zip_err(&key, e))?;
            let mut data = Vec::with_capacity(declared as usize);
            let io_err = |file: &str, e: std::io::Error| FileError::Zip {
                file: file.to_string(),
                message: e.to_string(),
            };
            (&mut entry)
                .take(declared)
                .read_to_end(&mut data)
                .map_err(|e| io_err(&key, e))?;
            if (data.len() as u64) < declared {
                return Err(FileError::Zip {
                    file: key,
                    message: format!("{} bytes inflated, {declared} declared", data.len()),
                });
            }
            // One byte more (or the reader's own complaint about it) is a bomb.
            if !matches!(entry.read(&mut [0u8; 1]), Ok(0)) {
                return Err(FileError::Inflates { file: key, declared });
            }
            set.insert(&key, data)?;
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A zip of `(name, bytes)` entries, deflated.
    pub(crate) fn zip_of(entries: &[(&str, &[u8])]) -> Vec<u8> {
        let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in entries {
            if name.ends_with('/') {
                w.add_directory(*name, opts).unwrap();
            } else {
                w.start_file(*name, opts).unwrap();
                w.write_all(bytes).unwrap();
            }
        }
        w.finish().unwrap().into_inner()
    }

    /// Overwrite the uncompressed size every header of the archive declares for its entries (local headers at
    /// offset 22, central directory records at offset 24).
    fn declare_size(zip: &mut [u8], size: u32) {
        let mut i = 0;
        while i + 4 <= zip.len() {
            let sig = u32::from_le_bytes([zip[i], zip[i + 1], zip[i + 2], zip[i + 3]]);
            let at = match sig {
                0x0403_4b50 => Some(i + 22),
                0x0201_4b50 => Some(i + 24),
                _ => None,
            };
            if let Some(at) = at {
                zip[at..at + 4].copy_from_slice(&size.to_le_bytes());
            }
            i += 1;
        }
    }

    #[test]
    fn entries_are_read_and_junk_skipped() {
        let zip = zip_of(&[
            ("robot/", b""),
            ("robot/scene.xml", b"<mujoco/>"),
            ("robot\\assets\\a.stl", &[7u8; 1000]),
            ("__MACOSX/robot/._scene.xml", b"junk"),
            ("robot/.DS_Store", b"junk"),
        ]);
        let mut s = MemoryFiles::from_zip(&zip).unwrap();
        assert_eq!(s.paths().collect::<Vec<_>>(), ["robot/assets/a.stl", "robot/scene.xml"]);
        assert_eq!(s.total_bytes(), 1009);
        assert_eq!(s.strip_common_folder().as_deref(), Some("robot"));
        assert_eq!(s.get("assets/a.stl").unwrap(), &[7u8; 1000][..]);
    }

    #[test]
    fn bombs_escapes_and_excess_are_refused_before_or_while_inflating() {
        let limits = MemoryLimits {
            max_files: 3,
            max_total_bytes: 1 << 20,
        };
        // Declared small, inflates to 4 MiB: stopped one byte past the declared 100.
        let mut bomb = zip_of(&[("r/scene.xml", &vec![b' '; 4 << 20])]);
        assert!(bomb.len() < 64 << 10, "{} bytes", bomb.len());
        declare_size(&mut bomb, 100);
        let e = MemoryFiles::from_zip_with_limits(&bomb, limits)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r/scene.xml: "), "{e}");
        assert!(
            e.contains("more than the 100 bytes it declares") || e.contains("larger than its declared"),
            "{e}"
        );
        // Declared as large as it is: refused from the central directory, before inflating.
        let big = zip_of(&[("r/a.stl", &vec![0u8; 2 << 20])]);
        let e = MemoryFiles::from_zip_with_limits(&big, limits).unwrap_err().to_string();
        assert_eq!(
            e,
            "r/a.stl: the set's files would total 2097152 bytes, more than its limit of 1048576 bytes"
        );
        let many = zip_of(&[("a.xml", b"x"), ("b.xml", b"x"), ("c.xml", b"x"), ("d.xml", b"x")]);
        let e = MemoryFiles::from_zip_with_limits(&many, limits)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "d.xml: more than the set's limit of 3 files");
        let dirs: Vec<String> = (0..7).map(|i| format!("d{i}/")).collect();
        let entries: Vec<(&str, &[u8])> = dirs.iter().map(|d| (d.as_str(), &b""[..])).collect();
        let e = MemoryFiles::from_zip_with_limits(&zip_of(&entries), limits)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "zip archive: 7 entries, more than 6 (twice the limit of 3 files)");
        let escape = zip_of(&[("r/../../etc/passwd", b"x")]);
        let e = MemoryFiles::from_zip(&escape).unwrap_err().to_string();
        assert_eq!(e, "r/../../etc/passwd: the path leaves the set's root folder ('..')");
        let e = MemoryFiles::from_zip(b"PK\x03\x04 not a zip").unwrap_err().to_string();
        assert!(e.starts_with("zip archive: "), "{e}");
    }
}
