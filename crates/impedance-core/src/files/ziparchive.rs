//! A `.zip` archive's entries, read from its central directory (PKWARE's APPNOTE.TXT 6.3.10, sections 4.3.12
//! "central directory structure" and 4.3.16 "end of central directory record"), pure Rust on every target: the
//! browser inflates the entries with its own `DecompressionStream("deflate-raw")` (the `.wasm` carries no
//! inflater), the desktop with flate2 ([`MemoryFiles::from_zip`]); both go through [`read_zip`] first and
//! [`ZipEntry::check`] after, so they accept and refuse the same archives with the same messages.
//!
//! Everything is checked before any entry is inflated: the entry count (at most twice
//! [`MemoryLimits::max_files`], a folder entry per file), each kept file's declared size against its kind's limit
//! and their sum against the set's total ([`MemoryFiles::insert`]'s rules), the compression ratio of each entry
//! larger than [`RATIO_EXEMPT_BYTES`] (at most [`MAX_COMPRESSION_RATIO`]: a zip bomb declares its true size but
//! squeezes it 1000:1), and each entry's local header and data lying inside the archive. Refused, naming the
//! entry: encrypted entries, compression methods other than stored (0) and deflate (8), ZIP64 archives and
//! entries (sizes past 4 GiB or more than 65 535 entries: no robot folder is that large), archives split over
//! several disks, names that are not UTF-8, paths that leave the archive's root or are absolute
//! ([`normalise_path`]), two entries naming one file. Skipped: folders, symbolic links and the by-products of
//! archivers (`__MACOSX/`, `._*`, `.DS_Store`, `Thumbs.db`). After inflating, an entry must have exactly its
//! declared size (one byte more is refused as a bomb: the inflaters stop there) and its CRC-32.

use super::FileError;
use super::memory::{Held, MemoryFiles, MemoryLimits, admit, normalise_path};
use std::collections::BTreeSet;

/// Name of the archive in messages about it as a whole.
pub const ARCHIVE: &str = "zip archive";

/// Largest ratio of an entry's inflated size to its compressed size that is accepted (for entries larger than
/// [`RATIO_EXEMPT_BYTES`]): Menagerie's meshes deflate 2:1 to 8:1 (text OBJ files the most), deflate itself
/// cannot exceed ~1032:1, and a zip bomb's entries reach that.
pub const MAX_COMPRESSION_RATIO: u64 = 200;

/// Entries of at most this many bytes inflated are exempt from [`MAX_COMPRESSION_RATIO`] (an empty or repetitive
/// small file compresses well and costs nothing).
pub const RATIO_EXEMPT_BYTES: u64 = 1 << 20;

/// How an entry's data is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZipMethod {
    /// Method 0: the bytes as they are.
    Stored,
    /// Method 8: raw deflate (RFC 1951), no zlib or gzip header.
    Deflated,
}

/// One file of the archive, as its central directory describes it: its path (normalised), how its data is
/// stored, the data as it lies in the archive, and the size and CRC-32 it declares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZipEntry<'z> {
    /// The entry's name as a [`MemoryFiles`] path ([`normalise_path`]).
    pub path: String,
    pub method: ZipMethod,
    /// The stored or deflated bytes.
    pub data: &'z [u8],
    /// The inflated size the archive declares (bytes): inflating must give exactly this many.
    pub size_bytes: u64,
    /// The CRC-32 the archive declares for the inflated bytes.
    pub crc32: u32,
}

impl ZipEntry<'_> {
    /// Whether `bytes` (the entry inflated, read at most one byte past [`ZipEntry::size_bytes`]) are the entry:
    /// exactly its declared size and CRC-32.
    pub fn check(&self, bytes: &[u8]) -> Result<(), FileError> {
        let got = bytes.len() as u64;
        if got > self.size_bytes {
            return Err(FileError::Inflates {
                file: self.path.clone(),
                declared: self.size_bytes,
            });
        }
        if got < self.size_bytes {
            return Err(zip_error(
                &self.path,
                format!(
                    "inflates to {got} bytes, {} declared (the archive is damaged)",
                    self.size_bytes
                ),
            ));
        }
        let crc = crc32(bytes);
        if crc != self.crc32 {
            return Err(zip_error(
                &self.path,
                format!("CRC-32 {crc:08x}, {:08x} declared (the archive is damaged)", self.crc32),
            ));
        }
        Ok(())
    }

    /// The entry's bytes when it is stored (checked), `None` when it must be inflated.
    pub fn stored_bytes(&self) -> Option<Result<Vec<u8>, FileError>> {
        (self.method == ZipMethod::Stored).then(|| self.check(self.data).map(|()| self.data.to_vec()))
    }
}

fn zip_error(file: &str, message: impl Into<String>) -> FileError {
    FileError::Zip {
        file: file.to_string(),
        message: message.into(),
    }
}

/// A little-endian reader over the archive that names what it was reading when the bytes end.
struct At<'z> {
    bytes: &'z [u8],
}

impl<'z> At<'z> {
    fn slice(&self, at: usize, len: usize, what: &str) -> Result<&'z [u8], FileError> {
        at.checked_add(len)
            .and_then(|end| self.bytes.get(at..end))
            .ok_or_else(|| {
                zip_error(
                    ARCHIVE,
                    format!(
                        "{what} at byte {at} runs past the end of the archive ({} bytes): truncated or damaged",
                        self.bytes.len()
                    ),
                )
            })
    }

    fn u16(&self, at: usize, what: &str) -> Result<u16, FileError> {
        let b = self.slice(at, 2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&self, at: usize, what: &str) -> Result<u32, FileError> {
        let b = self.slice(at, 4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
}

/// Signatures (APPNOTE 4.3.7, 4.3.12, 4.3.15, 4.3.16).
const LOCAL_HEADER: u32 = 0x0403_4b50;
const CENTRAL_HEADER: u32 = 0x0201_4b50;
const END_OF_CENTRAL_DIRECTORY: u32 = 0x0605_4b50;
const ZIP64_LOCATOR: u32 = 0x0706_4b50;
/// Fixed sizes of the records (bytes, before their variable fields).
const LOCAL_HEADER_LEN: usize = 30;
const CENTRAL_HEADER_LEN: usize = 46;
const EOCD_LEN: usize = 22;

/// Whether an entry is an archiver's by-product rather than a file of the folder.
fn is_junk(path: &str) -> bool {
    path.split('/').any(|c| c == "__MACOSX")
        || path
            .rsplit('/')
            .next()
            .is_some_and(|n| n.starts_with("._") || n == ".DS_Store" || n.eq_ignore_ascii_case("Thumbs.db"))
}

/// The end of central directory record's offset: the last signature from which the record and its comment
/// reach exactly the end of the archive (APPNOTE 4.3.16: the comment is at most 65 535 bytes).
fn find_eocd(at: &At<'_>) -> Result<usize, FileError> {
    let len = at.bytes.len();
    if len < EOCD_LEN {
        return Err(zip_error(
            ARCHIVE,
            format!("{len} bytes: too short for a zip archive (not a .zip, or truncated)"),
        ));
    }
    let lowest = len.saturating_sub(EOCD_LEN + u16::MAX as usize);
    (lowest..=len - EOCD_LEN)
        .rev()
        .find(|&i| {
            at.u32(i, "").ok() == Some(END_OF_CENTRAL_DIRECTORY)
                && at.u16(i + 20, "").is_ok_and(|c| i + EOCD_LEN + c as usize == len)
        })
        .ok_or_else(|| zip_error(ARCHIVE, "no end of central directory record: not a .zip, or truncated"))
}

/// The archive's files (see the module doc), in central-directory order, checked against `limits` before
/// anything is inflated.
pub fn read_zip(bytes: &[u8], limits: MemoryLimits) -> Result<Vec<ZipEntry<'_>>, FileError> {
    let at = At { bytes };
    let eocd = find_eocd(&at)?;
    let what = "the end of central directory record";
    let disk = at.u16(eocd + 4, what)?;
    let cd_disk = at.u16(eocd + 6, what)?;
    let entries_here = at.u16(eocd + 8, what)?;
    let entries = at.u16(eocd + 10, what)?;
    let cd_size = at.u32(eocd + 12, what)?;
    let cd_offset = at.u32(eocd + 16, what)?;
    let zip64_locator = eocd >= 20 && at.u32(eocd - 20, what)? == ZIP64_LOCATOR;
    if zip64_locator || entries == u16::MAX || cd_size == u32::MAX || cd_offset == u32::MAX {
        return Err(zip_error(
            ARCHIVE,
            "a ZIP64 archive (over 4 GiB or 65 535 entries): not read; no robot folder is that large",
        ));
    }
    if disk != 0 || cd_disk != 0 || entries_here != entries {
        return Err(zip_error(ARCHIVE, "an archive split over several disks: not read"));
    }
    let max_entries = limits.max_files.saturating_mul(2);
    if entries as usize > max_entries {
        return Err(zip_error(
            ARCHIVE,
            format!(
                "{entries} entries, more than {max_entries} (twice the limit of {} files)",
                limits.max_files
            ),
        ));
    }
    let (cd_offset, cd_size) = (cd_offset as usize, cd_size as usize);
    if cd_offset.checked_add(cd_size).is_none_or(|end| end > eocd) {
        return Err(zip_error(
            ARCHIVE,
            format!(
                "the central directory ({cd_size} bytes at byte {cd_offset}) does not lie before its end record \
                 (byte {eocd}): damaged"
            ),
        ));
    }
    let mut out = Vec::new();
    let mut keys = BTreeSet::new();
    let mut declared_total = 0u64;
    let mut pos = cd_offset;
    for index in 0..entries as usize {
        let what = format!("central directory entry {}", index + 1);
        if at.u32(pos, &what)? != CENTRAL_HEADER {
            return Err(zip_error(
                ARCHIVE,
                format!("{what} at byte {pos}: no central directory signature (damaged)"),
            ));
        }
        at.slice(pos, CENTRAL_HEADER_LEN, &what)?;
        let made_by = at.u16(pos + 4, &what)?;
        let flags = at.u16(pos + 8, &what)?;
        let method = at.u16(pos + 10, &what)?;
        let crc32 = at.u32(pos + 16, &what)?;
        let compressed = at.u32(pos + 20, &what)?;
        let size = at.u32(pos + 24, &what)?;
        let name_len = at.u16(pos + 28, &what)? as usize;
        let extra_len = at.u16(pos + 30, &what)? as usize;
        let comment_len = at.u16(pos + 32, &what)? as usize;
        let external = at.u32(pos + 38, &what)?;
        let local = at.u32(pos + 42, &what)?;
        let raw_name = at.slice(pos + CENTRAL_HEADER_LEN, name_len, &what)?;
        pos += CENTRAL_HEADER_LEN + name_len + extra_len + comment_len;
        if pos > cd_offset + cd_size {
            return Err(zip_error(
                ARCHIVE,
                format!("{what} runs past the central directory's {cd_size} bytes (damaged)"),
            ));
        }
        let name = std::str::from_utf8(raw_name).map_err(|_| {
            zip_error(
                ARCHIVE,
                format!(
                    "{what}: its name ({}) is not UTF-8 (re-zip it with a current archiver)",
                    String::from_utf8_lossy(raw_name)
                ),
            )
        })?;
        // Unix archivers keep the file's mode in the high half of the external attributes (APPNOTE 4.4.15).
        let unix_symlink = made_by >> 8 == 3 && (external >> 16) & 0o170_000 == 0o120_000;
        if name.ends_with('/') || name.ends_with('\\') || unix_symlink {
            continue;
        }
        let key = normalise_path(name)?;
        if is_junk(&key) {
            continue;
        }
        // Flag bit 0: encrypted; bit 6: strong encryption; method 99: AES (APPNOTE 4.4.4, 4.4.5).
        if flags & 0x0041 != 0 || method == 99 {
            return Err(zip_error(
                &key,
                "an encrypted entry: not read (zip the folder without a password)",
            ));
        }
        let method = match method {
            0 => ZipMethod::Stored,
            8 => ZipMethod::Deflated,
            m => {
                return Err(zip_error(
                    &key,
                    format!(
                        "compression method {m} ({}): not read; only stored (0) and deflate (8) are",
                        method_name(m)
                    ),
                ));
            }
        };
        if size == u32::MAX || compressed == u32::MAX || local == u32::MAX {
            return Err(zip_error(&key, "a ZIP64 entry (over 4 GiB): not read"));
        }
        let (size, compressed) = (size as u64, compressed as u64);
        admit(
            limits,
            Held {
                files: out.len(),
                bytes: declared_total,
                has_key: keys.contains(&key),
            },
            &key,
            size,
        )?;
        if size > RATIO_EXEMPT_BYTES && size > compressed.saturating_mul(MAX_COMPRESSION_RATIO) {
            return Err(zip_error(
                &key,
                format!(
                    "{size} bytes from {compressed} compressed: a ratio over {MAX_COMPRESSION_RATIO}:1 (refused as a \
                     zip bomb)"
                ),
            ));
        }
        if method == ZipMethod::Stored && size != compressed {
            return Err(zip_error(
                &key,
                format!("stored, but {compressed} bytes in the archive for {size} declared (damaged)"),
            ));
        }
        let data = entry_data(&at, &key, local as usize, compressed as usize, cd_offset)?;
        keys.insert(key.clone());
        declared_total += size;
        out.push(ZipEntry {
            path: key,
            method,
            data,
            size_bytes: size,
            crc32,
        });
    }
    Ok(out)
}

/// The data of the entry whose local header is at `local` (APPNOTE 4.3.7): after the header's fixed part, name
/// and extra field, `compressed` bytes (the central directory's size: with flag bit 3 the local header's sizes are
/// zero), all before the central directory.
fn entry_data<'z>(
    at: &At<'z>,
    key: &str,
    local: usize,
    compressed: usize,
    cd_offset: usize,
) -> Result<&'z [u8], FileError> {
    let damaged = |what: String| zip_error(key, format!("{what} (the archive is truncated or damaged)"));
    if local >= cd_offset || at.u32(local, key).ok() != Some(LOCAL_HEADER) {
        return Err(damaged(format!("no local header at byte {local}")));
    }
    let name_len = at.u16(local + 26, key)? as usize;
    let extra_len = at.u16(local + 28, key)? as usize;
    let start = local + LOCAL_HEADER_LEN + name_len + extra_len;
    if start.checked_add(compressed).is_none_or(|end| end > cd_offset) {
        return Err(damaged(format!(
            "its {compressed} bytes at byte {start} run past the entries' end (byte {cd_offset})"
        )));
    }
    at.slice(start, compressed, key)
}

/// A compression method's name for messages (APPNOTE 4.4.5).
fn method_name(method: u16) -> &'static str {
    match method {
        1..=6 => "shrink/reduce/implode",
        9 => "deflate64",
        12 => "bzip2",
        14 => "LZMA",
        93 => "zstd",
        95 => "xz",
        98 => "PPMd",
        _ => "unknown",
    }
}

/// CRC-32 of the zip format (APPNOTE 4.4.7; ISO 3309 / ITU-T V.42: reflected polynomial 0xEDB88320, initial value
/// and final XOR 0xFFFFFFFF), bytewise with a 256-entry table built at compile time (1 KiB; crc32fast's 16 KiB
/// tables would cost the `.wasm` more than the whole zip reader).
pub fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
                k += 1;
            }
            table[i] = c;
            i += 1;
        }
        table
    };
    !bytes
        .iter()
        .fold(!0u32, |c, &b| TABLE[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8))
}

impl MemoryFiles {
    /// The set of an archive's entries (from [`read_zip`]), each given by `inflate` (called for deflated entries
    /// only; it must stop one byte past [`ZipEntry::size_bytes`]) and checked ([`ZipEntry::check`]).
    pub fn from_zip_entries(
        entries: &[ZipEntry<'_>],
        limits: MemoryLimits,
        mut inflate: impl FnMut(&ZipEntry<'_>) -> Result<Vec<u8>, FileError>,
    ) -> Result<MemoryFiles, FileError> {
        let mut set = MemoryFiles::with_limits(limits);
        for entry in entries {
            let bytes = match entry.stored_bytes() {
                Some(stored) => stored?,
                None => {
                    let bytes = inflate(entry)?;
                    entry.check(&bytes)?;
                    bytes
                }
            };
            set.insert(&entry.path, bytes)?;
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn crc32_matches_the_standard_check_value() {
        // The CRC catalogue's check value of CRC-32/ISO-HDLC for the ASCII digits "123456789".
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    /// One entry of a hand-made archive: what its headers say and the data that follows its local header.
    struct Raw {
        name: &'static str,
        method: u16,
        flags: u16,
        /// Unix mode in the high half of the external attributes (0: none).
        unix_mode: u32,
        data: Vec<u8>,
        size: u32,
        crc: u32,
    }

    /// `bytes` deflated (raw deflate, as zip method 8 stores it), by flate2's encoder.
    fn deflate(bytes: &[u8]) -> Vec<u8> {
        let mut e = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
        e.write_all(bytes).unwrap();
        e.finish().unwrap()
    }

    fn stored(name: &'static str, bytes: &[u8]) -> Raw {
        Raw {
            name,
            method: 0,
            flags: 0,
            unix_mode: 0,
            data: bytes.to_vec(),
            size: bytes.len() as u32,
            crc: crc32(bytes),
        }
    }

    fn deflated(name: &'static str, bytes: &[u8]) -> Raw {
        Raw {
            method: 8,
            data: deflate(bytes),
            ..stored(name, bytes)
        }
    }

    /// An archive laid out as APPNOTE 4.3.6 describes it: local headers and data, central directory, end record.
    fn build(entries: &[Raw]) -> Vec<u8> {
        let (mut out, mut cd) = (Vec::new(), Vec::new());
        for e in entries {
            let offset = out.len() as u32;
            let compressed = e.data.len() as u32;
            out.extend_from_slice(&LOCAL_HEADER.to_le_bytes());
            for v in [20u16, e.flags, e.method, 0, 0] {
                out.extend_from_slice(&v.to_le_bytes());
            }
            for v in [e.crc, compressed, e.size] {
                out.extend_from_slice(&v.to_le_bytes());
            }
            out.extend_from_slice(&(e.name.len() as u16).to_le_bytes());
            out.extend_from_slice(&0u16.to_le_bytes());
            out.extend_from_slice(e.name.as_bytes());
            out.extend_from_slice(&e.data);
            cd.extend_from_slice(&CENTRAL_HEADER.to_le_bytes());
            let made_by = if e.unix_mode != 0 { (3 << 8) | 20 } else { 20 };
            for v in [made_by, 20u16, e.flags, e.method, 0, 0] {
                cd.extend_from_slice(&v.to_le_bytes());
            }
            for v in [e.crc, compressed, e.size] {
                cd.extend_from_slice(&v.to_le_bytes());
            }
            for v in [e.name.len() as u16, 0, 0, 0, 0] {
                cd.extend_from_slice(&v.to_le_bytes());
            }
            cd.extend_from_slice(&(e.unix_mode << 16).to_le_bytes());
            cd.extend_from_slice(&offset.to_le_bytes());
            cd.extend_from_slice(e.name.as_bytes());
        }
        let cd_offset = out.len() as u32;
        out.extend_from_slice(&cd);
        out.extend_from_slice(&END_OF_CENTRAL_DIRECTORY.to_le_bytes());
        let n = entries.len() as u16;
        for v in [0u16, 0, n, n] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&(cd.len() as u32).to_le_bytes());
        out.extend_from_slice(&cd_offset.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out
    }

    fn read(zip: &[u8]) -> Result<MemoryFiles, FileError> {
        MemoryFiles::from_zip(zip)
    }

    fn error(zip: &[u8]) -> String {
        read(zip).unwrap_err().to_string()
    }

    /// A mesh-like payload: not all one byte, so deflate does not squeeze it past a realistic ratio.
    fn payload(n: usize) -> Vec<u8> {
        let mut rng = fastrand::Rng::with_seed(7);
        (0..n).map(|_| rng.u8(..)).collect()
    }

    #[test]
    fn stored_and_deflated_entries_are_read_and_folders_links_and_junk_skipped() {
        let mesh = payload(5000);
        let xml = b"<mujoco><compiler meshdir=\"assets\"/></mujoco>".repeat(40);
        let zip = build(&[
            stored("robot/", b""),
            deflated("robot/scene.xml", &xml),
            stored("robot/assets/a.stl", &mesh),
            Raw {
                unix_mode: 0o120_777,
                ..stored("robot/link.stl", b"assets/a.stl")
            },
            deflated("__MACOSX/robot/._scene.xml", b"junk"),
        ]);
        let entries = read_zip(&zip, MemoryLimits::DEFAULT).unwrap();
        let methods: Vec<(&str, ZipMethod)> = entries.iter().map(|e| (e.path.as_str(), e.method)).collect();
        assert_eq!(
            methods,
            [
                ("robot/scene.xml", ZipMethod::Deflated),
                ("robot/assets/a.stl", ZipMethod::Stored)
            ]
        );
        assert!(entries[0].data.len() < xml.len() / 10, "deflated in the archive");
        let set = read(&zip).unwrap();
        assert_eq!(
            set.paths().collect::<Vec<_>>(),
            ["robot/assets/a.stl", "robot/scene.xml"]
        );
        assert_eq!(set.get("robot/scene.xml").unwrap(), &xml[..]);
        assert_eq!(set.get("robot/assets/a.stl").unwrap(), &mesh[..]);
        // the zip crate's writer (an independent implementation) gives an archive read the same
        let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        w.start_file("robot/scene.xml", opts).unwrap();
        w.write_all(&xml).unwrap();
        w.start_file("robot/assets/a.stl", opts).unwrap();
        w.write_all(&mesh).unwrap();
        let theirs = read(&w.finish().unwrap().into_inner()).unwrap();
        assert_eq!(theirs.get("robot/scene.xml").unwrap(), &xml[..]);
        assert_eq!(theirs.get("robot/assets/a.stl").unwrap(), &mesh[..]);
    }

    #[test]
    fn truncated_and_damaged_archives_are_refused_naming_what_is_wrong() {
        let zip = build(&[
            deflated("r/scene.xml", &b"<mujoco/>".repeat(100)),
            stored("r/a.stl", &payload(300)),
        ]);
        assert!(read(&zip).is_ok());
        // cut anywhere: the end record is gone
        for cut in [zip.len() - 1, zip.len() / 2, 10] {
            let e = error(&zip[..cut]);
            assert!(e.starts_with("zip archive: ") && e.contains("truncated"), "{cut}: {e}");
        }
        // the central directory's first signature overwritten
        let cd_offset = u32::from_le_bytes(zip[zip.len() - 6..zip.len() - 2].try_into().unwrap()) as usize;
        let mut bad = zip.clone();
        bad[cd_offset] = b'X';
        assert_eq!(
            error(&bad),
            format!(
                "zip archive: central directory entry 1 at byte {cd_offset}: no central directory signature (damaged)"
            )
        );
        // the end record's central directory offset past the end record
        let mut bad = zip.clone();
        let at = bad.len() - 6;
        bad[at..at + 4].copy_from_slice(&(zip.len() as u32).to_le_bytes());
        let e = error(&bad);
        assert!(
            e.starts_with("zip archive: the central directory") && e.contains("damaged"),
            "{e}"
        );
        // the entries' data cut out from the middle, the directory kept: the local header is not where it says
        let mut gap = zip[..20].to_vec();
        gap.extend_from_slice(&zip[60..]);
        let e = error(&gap);
        assert!(e.starts_with("zip archive: ") && e.contains("damaged"), "{e}");
        // a flipped byte inside the deflated data: the inflater or the CRC-32 says so, naming the entry
        let mut flipped = zip.clone();
        flipped[45] ^= 0x55;
        let e = error(&flipped);
        assert!(e.starts_with("r/scene.xml: ") && e.contains("damaged"), "{e}");
        // a wrong CRC-32 on a stored entry
        let mut wrong = build(&[stored("r/a.stl", b"abc")]);
        let crc_at = u32::from_le_bytes(wrong[wrong.len() - 6..wrong.len() - 2].try_into().unwrap()) as usize + 16;
        wrong[crc_at] ^= 1;
        let e = error(&wrong);
        assert!(e.starts_with("r/a.stl: CRC-32 ") && e.contains("damaged"), "{e}");
        assert!(error(b"PK\x03\x04 not a zip").starts_with("zip archive: "));
    }

    #[test]
    fn escaping_encrypted_unsupported_and_zip64_entries_are_refused_naming_the_entry() {
        assert_eq!(
            error(&build(&[stored("r/../../etc/passwd", b"x")])),
            "r/../../etc/passwd: the path leaves the set's root folder ('..')"
        );
        assert_eq!(
            error(&build(&[stored("/abs.xml", b"x")])),
            "/abs.xml: an absolute path (files in a set are named relative to its root folder)"
        );
        let encrypted = Raw {
            flags: 1,
            ..stored("r/secret.xml", b"x")
        };
        assert_eq!(
            error(&build(&[encrypted])),
            "r/secret.xml: an encrypted entry: not read (zip the folder without a password)"
        );
        let bzip2 = Raw {
            method: 12,
            ..stored("r/mesh.stl", b"x")
        };
        assert_eq!(
            error(&build(&[bzip2])),
            "r/mesh.stl: compression method 12 (bzip2): not read; only stored (0) and deflate (8) are"
        );
        let mut zip64 = build(&[stored("r/a.xml", b"x")]);
        let at = zip64.len() - 12;
        zip64[at..at + 2].copy_from_slice(&u16::MAX.to_le_bytes());
        assert!(
            error(&zip64).starts_with("zip archive: a ZIP64 archive"),
            "{}",
            error(&zip64)
        );
        let big = Raw {
            size: u32::MAX,
            ..stored("r/huge.stl", b"x")
        };
        assert_eq!(
            error(&build(&[big])),
            "r/huge.stl: a ZIP64 entry (over 4 GiB): not read"
        );
        assert_eq!(
            error(&build(&[stored("r/a.xml", b"1"), stored("r/./a.xml", b"2")])),
            "r/a.xml: the path is in the set twice"
        );
    }

    #[test]
    fn bombs_and_excess_are_refused_before_inflating() {
        // 4 MiB of one byte deflates ~1000:1 and declares its true size: refused from the directory
        let bomb = build(&[deflated("r/bomb.stl", &vec![0u8; 4 << 20])]);
        assert!(bomb.len() < 20 << 10, "{} bytes", bomb.len());
        let e = error(&bomb);
        assert!(
            e.starts_with("r/bomb.stl: 4194304 bytes from ")
                && e.ends_with("a ratio over 200:1 (refused as a zip bomb)"),
            "{e}"
        );
        // a realistic mesh at a realistic ratio passes the same check
        let mesh: Vec<u8> = payload(2 << 20).iter().map(|b| b % 16).collect();
        assert!(read(&build(&[deflated("r/mesh.stl", &mesh)])).is_ok());
        // declared small, inflates large: the inflater stops one byte past the declared size
        let liar = Raw {
            size: 100,
            ..deflated("r/scene.xml", &vec![b' '; 4 << 20])
        };
        assert_eq!(
            error(&build(&[liar])),
            "r/scene.xml: inflates to more than the 100 bytes it declares (refused as a zip bomb)"
        );
        let limits = MemoryLimits {
            max_files: 3,
            max_total_bytes: 1000,
        };
        let names = ["a.xml", "b.xml", "c.xml", "d.xml", "e/", "f/", "g/"];
        let many: Vec<Raw> = names.iter().map(|n| stored(n, b"")).collect();
        let e = read_zip(&build(&many), limits).unwrap_err().to_string();
        assert_eq!(e, "zip archive: 7 entries, more than 6 (twice the limit of 3 files)");
        let e = read_zip(&build(&many[..4]), limits).unwrap_err().to_string();
        assert_eq!(e, "d.xml: more than the set's limit of 3 files");
        let large = [stored("a.stl", &[1; 600]), stored("b.stl", &[2; 600])];
        let e = read_zip(&build(&large), limits).unwrap_err().to_string();
        assert_eq!(
            e,
            "b.stl: the set's files would total 1200 bytes, more than its limit of 1000 bytes"
        );
        let xml = Raw {
            size: (16 << 20) + 1,
            ..stored("big.xml", b"")
        };
        assert_eq!(
            error(&build(&[xml])),
            "big.xml: 16777217 bytes is more than a MJCF model file may have (16777216 bytes)"
        );
    }
}
