//! A model's files held in memory — a robot folder fetched by the browser, a folder the user picked, the entries
//! of a `.zip` ([`MemoryFiles::from_zip`]) — for [`crate::mjcf::load_memory`], which reads the main file, its
//! `<include>`s and its meshes from the set as [`crate::mjcf::load_file`] reads them from disk.
//!
//! Paths in the set are relative and `/`-separated, normalised on the way in ([`normalise_path`]): `\` (Windows
//! zips) reads as `/`, `.` and empty components are dropped, `a/..` is resolved; absolute paths (`/x`, `C:x`)
//! and paths that leave the set's root (`../x`) are refused. Every set has [`MemoryLimits`]: at most
//! [`MemoryLimits::DEFAULT`]'s 4096 files and 512 MiB in all, and each file within its [`FileKind`]'s limit as
//! [`super::read_capped`] applies it on disk ([`kind_of`]: `.xml` files are [`FileKind::Mjcf`], 16 MiB; every
//! other file is held to [`FileKind::Mesh`]'s 128 MiB). Each error names the file by its path in the set.

use super::{FileError, FileKind};
use std::collections::{BTreeMap, BTreeSet};

/// How many files, and how many bytes in all, one [`MemoryFiles`] may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryLimits {
    /// Most files in the set (Menagerie's largest robot folders have ~100).
    pub max_files: usize,
    /// Most bytes of all files together (Menagerie's largest robot folders are ~35 MB).
    pub max_total_bytes: u64,
}

impl MemoryLimits {
    /// 4096 files, 512 MiB in all.
    pub const DEFAULT: MemoryLimits = MemoryLimits {
        max_files: 4096,
        max_total_bytes: 512 << 20,
    };
}

impl Default for MemoryLimits {
    fn default() -> Self {
        MemoryLimits::DEFAULT
    }
}

/// The kind a file in a set is held to, by its name: `.xml` (any case) is an MJCF model, anything else is held
/// to the mesh limit (the largest of the kinds a model's folder holds).
pub fn kind_of(path: &str) -> FileKind {
    if has_extension(path, "xml") {
        FileKind::Mjcf
    } else {
        FileKind::Mesh
    }
}

fn has_extension(path: &str, ext: &str) -> bool {
    path.rsplit_once('.')
        .is_some_and(|(stem, e)| !stem.is_empty() && !stem.ends_with('/') && e.eq_ignore_ascii_case(ext))
}

/// `path` as a key of a set: `/`-separated, relative, with no `.`, `..` or empty components (see the module
/// doc). The error says why a path is refused.
pub fn normalise_path(path: &str) -> Result<String, FileError> {
    let key = normalise_folder(path)?;
    if key.is_empty() {
        return Err(FileError::BadPath {
            file: path.to_string(),
            reason: "an empty path",
        });
    }
    Ok(key)
}

/// [`normalise_path`] for a folder: the set's root (`""`, `.`, `a/..`) is the empty string.
pub fn normalise_folder(path: &str) -> Result<String, FileError> {
    let bad = |reason: &'static str| FileError::BadPath {
        file: path.to_string(),
        reason,
    };
    let unified = path.replace('\\', "/");
    let bytes = unified.as_bytes();
    if unified.starts_with('/') || (bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':') {
        return Err(bad(
            "an absolute path (files in a set are named relative to its root folder)",
        ));
    }
    if unified.contains('\0') {
        return Err(bad("a NUL character in the path"));
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in unified.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(bad("the path leaves the set's root folder ('..')"));
                }
            }
            p => parts.push(p),
        }
    }
    Ok(parts.join("/"))
}

/// What a set holds before one more file is added (for [`admit`]).
pub(crate) struct Held {
    pub files: usize,
    pub bytes: u64,
    /// Whether the set already holds the new file's path.
    pub has_key: bool,
}

/// Why a file of `size` bytes cannot join a set holding `held` at (normalised) `key` under `limits`, if it
/// cannot: the rules of [`MemoryFiles::insert`], also applied to a zip's declared sizes before it is inflated.
pub(crate) fn admit(limits: MemoryLimits, held: Held, key: &str, size: u64) -> Result<(), FileError> {
    if held.has_key {
        return Err(FileError::Duplicate { file: key.to_string() });
    }
    let kind = kind_of(key);
    if size > kind.limit_bytes() {
        return Err(FileError::TooLarge {
            file: key.to_string(),
            kind: kind.name(),
            size,
            limit: kind.limit_bytes(),
        });
    }
    if held.files >= limits.max_files {
        return Err(FileError::TooManyFiles {
            file: key.to_string(),
            limit: limits.max_files,
        });
    }
    let total = held.bytes.saturating_add(size);
    if total > limits.max_total_bytes {
        return Err(FileError::TotalTooLarge {
            file: key.to_string(),
            total,
            limit: limits.max_total_bytes,
        });
    }
    Ok(())
}

/// A set of files by relative path (see the module doc), in path order.
#[derive(Debug, Clone, Default)]
pub struct MemoryFiles {
    files: BTreeMap<String, Vec<u8>>,
    total: u64,
    limits: MemoryLimits,
}

impl MemoryFiles {
    /// An empty set with [`MemoryLimits::DEFAULT`].
    pub fn new() -> MemoryFiles {
        MemoryFiles::default()
    }

    /// An empty set with other limits.
    pub fn with_limits(limits: MemoryLimits) -> MemoryFiles {
        MemoryFiles {
            limits,
            ..MemoryFiles::default()
        }
    }

    /// The set's limits.
    pub fn limits(&self) -> MemoryLimits {
        self.limits
    }

    /// Add a file. Refused (and the set left as it was) when the path is refused ([`normalise_path`]), is in the
    /// set already, the file is larger than its kind's limit ([`kind_of`]), or the set would hold too many files
    /// or bytes.
    pub fn insert(&mut self, path: &str, bytes: Vec<u8>) -> Result<(), FileError> {
        let key = normalise_path(path)?;
        self.check_new(&key, bytes.len() as u64)?;
        self.total += bytes.len() as u64;
        self.files.insert(key, bytes);
        Ok(())
    }

    /// Why a file of `size` bytes cannot be added at (normalised) `key`, if it cannot.
    fn check_new(&self, key: &str, size: u64) -> Result<(), FileError> {
        admit(
            self.limits,
            Held {
                files: self.files.len(),
                bytes: self.total,
                has_key: self.files.contains_key(key),
            },
            key,
            size,
        )
    }

    /// The bytes of the file at `path` (normalised first, so `./a/b.xml` and `a\b.xml` find `a/b.xml`).
    pub fn get(&self, path: &str) -> Option<&[u8]> {
        let key = normalise_path(path).ok()?;
        self.files.get(&key).map(Vec::as_slice)
    }

    /// Whether the set holds a file at `path` (normalised first).
    pub fn contains(&self, path: &str) -> bool {
        self.get(path).is_some()
    }

    /// The path in the set of the file a model names `path` (what [`crate::mjcf::load_memory`] and the mesh
    /// drawing look up): `path` itself (normalised) when the set holds it. Otherwise, when no file of the set lies
    /// in `path`'s folder — the folders were lost, as when files are picked together in a browser's chooser or
    /// dropped together, which gives names only (`link0.obj` for the MJCF's `meshdir="assets"` `file="link0.obj"`)
    /// — the one file of the same name anywhere in the set. `Ok(None)` when there is none (or `path` is
    /// refused); two or more of that name are [`FileError::Ambiguous`], naming two of them.
    pub fn resolve(&self, path: &str) -> Result<Option<&str>, FileError> {
        let Ok(key) = normalise_path(path) else {
            return Ok(None);
        };
        if let Some((k, _)) = self.files.get_key_value(&key) {
            return Ok(Some(k.as_str()));
        }
        let Some((folder, name)) = key.rsplit_once('/') else {
            return Ok(None);
        };
        let prefix = format!("{folder}/");
        let folder_held = self
            .files
            .range(prefix.clone()..)
            .next()
            .is_some_and(|(k, _)| k.starts_with(&prefix));
        if folder_held {
            return Ok(None);
        }
        let mut same_name = self
            .files
            .keys()
            .filter(|k| k.rsplit('/').next() == Some(name))
            .map(String::as_str);
        match (same_name.next(), same_name.next()) {
            (Some(only), None) => Ok(Some(only)),
            (Some(first), Some(second)) => Err(FileError::Ambiguous {
                file: key.clone(),
                first: first.to_string(),
                second: second.to_string(),
            }),
            _ => Ok(None),
        }
    }

    /// The bytes of the file a model names `path` ([`MemoryFiles::resolve`]).
    pub fn find(&self, path: &str) -> Result<Option<&[u8]>, FileError> {
        Ok(self.resolve(path)?.and_then(|k| self.files.get(k)).map(Vec::as_slice))
    }

    /// The paths of the files, sorted.
    pub fn paths(&self) -> impl Iterator<Item = &str> {
        self.files.keys().map(String::as_str)
    }

    /// Number of files.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether the set holds no file.
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// Bytes of all files together.
    pub fn total_bytes(&self) -> u64 {
        self.total
    }

    /// Remove the folders every file is in (a zip or a picked folder usually wraps everything in one top
    /// folder: `franka_emika_panda/scene.xml`, `franka_emika_panda/assets/…` become `scene.xml`, `assets/…`),
    /// as many levels as all files share. Returns the removed prefix (`franka_emika_panda`), `None` when there
    /// was none. Paths relative to one another are unchanged, so a model loads the same.
    pub fn strip_common_folder(&mut self) -> Option<String> {
        let mut removed: Vec<String> = Vec::new();
        loop {
            let mut top: Option<&str> = None;
            let shared = self.files.keys().all(|k| match k.split_once('/') {
                Some((first, _)) => *top.get_or_insert(first) == first,
                None => false,
            });
            let Some(top) = top.filter(|_| shared).map(str::to_string) else {
                break;
            };
            let cut = top.len() + 1;
            self.files = std::mem::take(&mut self.files)
                .into_iter()
                .map(|(k, v)| (k[cut..].to_string(), v))
                .collect();
            removed.push(top);
        }
        (!removed.is_empty()).then(|| removed.join("/"))
    }

    /// The files that can be loaded as a model's main file: the `.xml` files whose root element is `<mujoco>`
    /// and that no other file of the set includes (an `<include file>` resolved against the including file's
    /// folder), sorted by path with the files named `scene.xml` first (shallowest first), so that "Load robot…"
    /// can take the first or ask. Files that are not well-formed XML are left out.
    pub fn model_candidates(&self) -> Vec<String> {
        let mut models = Vec::new();
        let mut included = BTreeSet::new();
        for (path, bytes) in &self.files {
            if !has_extension(path, "xml") {
                continue;
            }
            let Ok(text) = std::str::from_utf8(bytes) else {
                continue;
            };
            let Ok(doc) = crate::mjcf::parse_xml_document(text, path) else {
                continue;
            };
            if doc.root_element().tag_name().name() == "mujoco" {
                models.push(path.clone());
            }
            let dir = path.rsplit_once('/').map_or("", |(d, _)| d);
            for n in doc
                .descendants()
                .filter(|n| n.is_element() && n.tag_name().name() == "include")
            {
                if let Some(f) = n.attribute("file")
                    && let Ok(key) = normalise_path(&if dir.is_empty() {
                        f.to_string()
                    } else {
                        format!("{dir}/{f}")
                    })
                {
                    included.insert(key);
                }
            }
        }
        models.retain(|m| !included.contains(m));
        let depth = |p: &str| p.matches('/').count();
        models.sort_by_key(|p| {
            let name = p.rsplit('/').next().unwrap_or(p);
            (name != "scene.xml", depth(p), p.clone())
        });
        models
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_normalised_and_escapes_refused() {
        assert_eq!(normalise_path("./a/b/../c.xml").unwrap(), "a/c.xml");
        assert_eq!(normalise_path("a\\assets\\x.STL").unwrap(), "a/assets/x.STL");
        assert_eq!(normalise_path("a//b/./c").unwrap(), "a/b/c");
        assert_eq!(normalise_folder("a/..").unwrap(), "");
        assert_eq!(normalise_folder("").unwrap(), "");
        for (bad, why) in [
            ("../x.xml", "leaves the set's root"),
            ("a/../../x.xml", "leaves the set's root"),
            ("/etc/passwd", "absolute path"),
            ("C:\\model.xml", "absolute path"),
            ("\\\\server\\x", "absolute path"),
            ("./", "empty path"),
            ("a\0b", "NUL"),
        ] {
            let e = normalise_path(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("{bad}: ")) && e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn limits_are_kept_and_name_the_file() {
        let mut s = MemoryFiles::with_limits(MemoryLimits {
            max_files: 2,
            max_total_bytes: 10,
        });
        s.insert("r/a.xml", vec![b' '; 6]).unwrap();
        let e = s.insert("r/b.stl", vec![0; 5]).unwrap_err().to_string();
        assert_eq!(
            e,
            "r/b.stl: the set's files would total 11 bytes, more than its limit of 10 bytes"
        );
        let e = s.insert("./r/a.xml", vec![]).unwrap_err().to_string();
        assert_eq!(e, "r/a.xml: the path is in the set twice");
        s.insert("r/b.stl", vec![0; 4]).unwrap();
        let e = s.insert("r/c.stl", vec![]).unwrap_err().to_string();
        assert_eq!(e, "r/c.stl: more than the set's limit of 2 files");
        assert_eq!((s.len(), s.total_bytes()), (2, 10));
        let big = MemoryFiles::new()
            .insert("big.xml", vec![b' '; (FileKind::Mjcf.limit_bytes() + 1) as usize])
            .unwrap_err()
            .to_string();
        assert_eq!(
            big,
            "big.xml: 16777217 bytes is more than a MJCF model file may have (16777216 bytes)"
        );
    }

    #[test]
    fn common_folders_are_stripped_and_candidates_found() {
        let mut s = MemoryFiles::new();
        let mujoco = |body: &str| format!("<mujoco>{body}</mujoco>").into_bytes();
        s.insert("zip/panda/panda.xml", mujoco("")).unwrap();
        s.insert("zip/panda/scene.xml", mujoco(r#"<include file="./panda.xml"/>"#))
            .unwrap();
        s.insert("zip/panda/hand.xml", mujoco("")).unwrap();
        s.insert("zip/panda/sub/scene.xml", mujoco("")).unwrap();
        s.insert("zip/panda/parts.xml", b"<parts/>".to_vec()).unwrap();
        s.insert("zip/panda/broken.xml", b"<mujoco>".to_vec()).unwrap();
        s.insert("zip/panda/assets/l0.obj", b"v 0 0 0".to_vec()).unwrap();
        assert_eq!(s.strip_common_folder().as_deref(), Some("zip/panda"));
        assert_eq!(s.strip_common_folder(), None);
        assert_eq!(s.get("assets\\l0.obj"), Some(&b"v 0 0 0"[..]));
        assert_eq!(s.model_candidates(), ["scene.xml", "sub/scene.xml", "hand.xml"]);
    }
    #[test]
    fn a_path_absent_from_a_set_without_its_folder_is_found_by_a_unique_name() {
        let mut flat = MemoryFiles::new();
        for name in ["scene.xml", "link0.obj", "link1.obj"] {
            flat.insert(name, name.as_bytes().to_vec()).unwrap();
        }
        assert_eq!(flat.resolve("scene.xml").unwrap(), Some("scene.xml"));
        assert_eq!(flat.resolve("assets/link0.obj").unwrap(), Some("link0.obj"));
        assert_eq!(
            flat.find("./assets/../assets/link1.obj").unwrap(),
            Some(&b"link1.obj"[..])
        );
        assert_eq!(flat.resolve("assets/link2.obj").unwrap(), None);
        assert_eq!(
            flat.resolve("../link0.obj").unwrap(),
            None,
            "a refused path finds nothing"
        );
        assert_eq!(flat.get("assets/link0.obj"), None, "get stays exact");
        // the folder is there: its paths are exact, as on disk (a missing file is missing)
        let mut tree = MemoryFiles::new();
        tree.insert("assets/link0.obj", b"a".to_vec()).unwrap();
        tree.insert("other/link1.obj", b"b".to_vec()).unwrap();
        assert_eq!(tree.resolve("assets/link1.obj").unwrap(), None);
        assert_eq!(tree.resolve("meshes/link1.obj").unwrap(), Some("other/link1.obj"));
        // two files of the name: an error naming both
        tree.insert("visual/link0.obj", b"c".to_vec()).unwrap();
        let e = tree.resolve("meshes/link0.obj").unwrap_err().to_string();
        assert_eq!(
            e,
            "meshes/link0.obj: not in the model's files at that path, and both assets/link0.obj and \
             visual/link0.obj have its name (give the files with their folders: the folder itself or a .zip of it)"
        );
    }
}
