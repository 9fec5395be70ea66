//! A `.zip` of a model's folder read into a [`MemoryFiles`] on the desktop: the archive's entries from the
//! central-directory reader both targets share ([`super::ziparchive::read_zip`], every limit checked before
//! anything is inflated), each deflated entry inflated by flate2 through a hard cap of one byte past its declared
//! size, then checked ([`ZipEntry::check`]: exactly its size and CRC-32). The browser inflates with its own
//! `DecompressionStream` instead (no inflater in the `.wasm`), after the same [`read_zip`], with the same checks.

use super::FileError;
use super::memory::{MemoryFiles, MemoryLimits};
use super::ziparchive::{ZipEntry, read_zip};
use std::io::Read;

/// The raw-deflate data of `entry` inflated, stopping one byte past its declared size (so a bomb costs at most
/// that; [`ZipEntry::check`] then refuses it).
pub fn inflate(entry: &ZipEntry<'_>) -> Result<Vec<u8>, FileError> {
    let mut out = Vec::with_capacity(entry.size_bytes as usize);
    flate2::read::DeflateDecoder::new(entry.data)
        .take(entry.size_bytes + 1)
        .read_to_end(&mut out)
        .map_err(|e| FileError::Zip {
            file: entry.path.clone(),
            message: format!("cannot inflate: {e} (the archive is damaged)"),
        })?;
    Ok(out)
}

impl MemoryFiles {
    /// The files of a `.zip` archive with [`MemoryLimits::DEFAULT`] (see the module doc). Paths are the
    /// entries' names, normalised; call [`MemoryFiles::strip_common_folder`] to drop a wrapping folder.
    pub fn from_zip(bytes: &[u8]) -> Result<MemoryFiles, FileError> {
        MemoryFiles::from_zip_with_limits(bytes, MemoryLimits::DEFAULT)
    }

    /// [`MemoryFiles::from_zip`] with other limits.
    pub fn from_zip_with_limits(bytes: &[u8], limits: MemoryLimits) -> Result<MemoryFiles, FileError> {
        let entries = read_zip(bytes, limits)?;
        MemoryFiles::from_zip_entries(&entries, limits, inflate)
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
