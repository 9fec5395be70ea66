//! A model's source files: the main MJCF text and, recursively, the files its `<include>` elements name.
//!
//! MuJoCo's semantics (XML reference, `include`; checked against MuJoCo 4.0.1): the included file must be
//! well-formed XML; its root element (of any name) is dropped and its children take the place of the
//! `<include>` element, anywhere in the tree; `file` is required; the path is looked up relative to the main
//! model file's directory first, then relative to the directory of the file holding the `<include>` (MuJoCo
//! 4.0.1 finds `b.xml` included from `sub/a.xml` as `./b.xml` when that exists, else as `sub/b.xml`); a file is
//! included at most once (MuJoCo: "File '…' already included"), which also refuses cycles; an included file
//! that inserts no element is an error ("Empty include file"). Limits of this loader: at most
//! [`MAX_INCLUDE_DEPTH`] nested includes and [`MAX_INCLUDED_FILES`] included files, each read through
//! [`crate::files::read_text_capped`] as [`crate::files::FileKind::Mjcf`].
//!
//! The files are read through [`Files`]: from disk, or from a [`MemoryFiles`] set (the browser, an uploaded
//! folder or zip), where the same lookup order applies to the set's relative paths (normalised, so
//! `sub/../a.xml` is `a.xml`; a path leaving the set's root finds nothing), a file is "already included" when
//! its normalised path is, and messages name files by their paths in the set. A file absent at its path in a set
//! whose folders were lost is found by its name ([`MemoryFiles::resolve`]).

use super::error::{Location, MjcfError};
use crate::files::{FileError, FileKind, MemoryFiles, normalise_path, read_text_capped};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Where a model's files — main file, includes, meshes — are read from.
#[derive(Clone, Copy)]
pub(crate) enum Files<'f> {
    /// The file system (paths as given, relative ones against the current directory).
    Disk,
    /// A set of files in memory (paths relative to the set's root).
    Memory(&'f MemoryFiles),
}

impl<'f> Files<'f> {
    /// `p` as a path in a memory set (`None` on disk, or when the set refuses the path).
    fn key(self, p: &Path) -> Option<String> {
        match self {
            Files::Disk => None,
            Files::Memory(_) => normalise_path(p.to_str()?).ok(),
        }
    }

    /// Whether `p` names a file (on disk, a regular file; in memory, one [`MemoryFiles::resolve`] finds, or
    /// one whose name is ambiguous: reading it then says so).
    fn is_file(self, p: &Path) -> bool {
        match self {
            Files::Disk => p.is_file(),
            Files::Memory(set) => self.key(p).is_some_and(|k| !matches!(set.resolve(&k), Ok(None))),
        }
    }

    /// How a file is recognised when included twice: its canonical path on disk, its path in the set in memory
    /// (as [`MemoryFiles::resolve`] finds it).
    fn identity(self, p: &Path) -> PathBuf {
        match self {
            Files::Disk => identity(p),
            Files::Memory(set) => match self.key(p) {
                Some(k) => PathBuf::from(set.resolve(&k).ok().flatten().unwrap_or(&k)),
                None => p.to_path_buf(),
            },
        }
    }

    /// The name of `p` in messages: as given on disk, its path in the set in memory.
    pub(crate) fn shown(self, p: &Path) -> String {
        self.key(p).unwrap_or_else(|| p.display().to_string())
    }

    /// The text of an MJCF file (at most `kind`'s limit; in memory the set held it to that on the way in).
    pub(crate) fn read_text(self, p: &Path, kind: FileKind) -> Result<String, FileError> {
        let set = match self {
            Files::Disk => return read_text_capped(p, kind),
            Files::Memory(set) => set,
        };
        let file = self.shown(p);
        let bytes = set
            .find(&file)?
            .ok_or_else(|| FileError::NotInSet { file: file.clone() })?;
        String::from_utf8(bytes.to_vec()).map_err(|e| FileError::NotText {
            file,
            offset: e.utf8_error().valid_up_to(),
        })
    }

    /// A mesh file's bytes, or `None` when it is absent. On disk the browser build has no file system: there
    /// every mesh file is absent (the model loads as without its meshes); from memory meshes are read on every
    /// target.
    pub(crate) fn read_mesh(self, p: &Path) -> Result<Option<Cow<'f, [u8]>>, FileError> {
        match self {
            Files::Memory(set) => match self.key(p) {
                Some(k) => Ok(set.find(&k)?.map(Cow::Borrowed)),
                None => Ok(None),
            },
            Files::Disk => {
                if cfg!(target_arch = "wasm32") {
                    return Ok(None);
                }
                match crate::files::read_capped(p, FileKind::Mesh) {
                    Ok(b) => Ok(Some(Cow::Owned(b))),
                    Err(FileError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => Ok(None),
                    Err(e) => Err(e),
                }
            }
        }
    }

    /// A path as the loader keeps it (a directory for [`crate::Model::mesh_dir`], an included file's path):
    /// unchanged on disk; in memory its normalised path in the set (empty for the set's root; unchanged when
    /// the set refuses it).
    pub(crate) fn normalised(self, p: &Path) -> PathBuf {
        match self {
            Files::Disk => p.to_path_buf(),
            Files::Memory(_) => match p.to_str().map(crate::files::normalise_folder) {
                Some(Ok(k)) => PathBuf::from(k),
                _ => p.to_path_buf(),
            },
        }
    }
}

/// Deepest chain of nested includes accepted (main file → a → b … counts the included files).
pub(crate) const MAX_INCLUDE_DEPTH: usize = 16;
/// Most files one model may include in all.
pub(crate) const MAX_INCLUDED_FILES: usize = 256;

/// The text of one source file and the name it has in messages.
pub(crate) struct Source {
    pub name: String,
    pub text: String,
}

/// A parsed source file.
pub(crate) struct Parsed<'a> {
    pub name: String,
    pub doc: roxmltree::Document<'a>,
}

/// Every file of a model, the main one first, and each resolved `<include>`: (index of the including file,
/// byte offset of the `<include>` element in it, index of the included file).
pub(crate) struct Sources {
    pub files: Vec<Source>,
    pub includes: Vec<(usize, usize, usize)>,
}

/// Parse one file's text (no DTD; at most a million nodes).
pub(crate) fn parse_xml<'t>(text: &'t str, name: &str) -> Result<roxmltree::Document<'t>, MjcfError> {
    let popts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: 1_000_000,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(text, popts).map_err(|e| {
        let p = e.pos();
        MjcfError::Xml {
            file: name.to_string(),
            line: p.row,
            column: p.col,
            message: e.to_string(),
        }
    })
}

/// Read the files included from `main` (recursively). `model_dir` is the main file's directory; `main_path`,
/// when the text came from a file, identifies it so that including it again is refused.
pub(crate) fn gather(
    src: Files<'_>,
    main: Source,
    model_dir: &Path,
    main_path: Option<&Path>,
) -> Result<Sources, MjcfError> {
    let mut g = Gather {
        src,
        model_dir,
        files: vec![main],
        ids: vec![main_path.map(|p| src.identity(p))],
        dirs: vec![model_dir.to_path_buf()],
        includes: Vec::new(),
        chain: vec![0],
    };
    g.visit(0)?;
    Ok(Sources {
        files: g.files,
        includes: g.includes,
    })
}

/// How a file is recognised when included twice: its canonical path where it has one.
fn identity(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

struct Gather<'m> {
    src: Files<'m>,
    model_dir: &'m Path,
    files: Vec<Source>,
    ids: Vec<Option<PathBuf>>,
    /// Directory of each file (for includes relative to the including file).
    dirs: Vec<PathBuf>,
    includes: Vec<(usize, usize, usize)>,
    /// Files on the current include chain, outermost first.
    chain: Vec<usize>,
}

impl Gather<'_> {
    fn visit(&mut self, idx: usize) -> Result<(), MjcfError> {
        // (byte offset of the include, its location, the file attribute) of each include in this file.
        let mut found = Vec::new();
        {
            let src = &self.files[idx];
            let doc = parse_xml(&src.text, &src.name)?;
            for n in doc
                .descendants()
                .filter(|n| n.is_element() && n.tag_name().name() == "include")
            {
                let p = doc.text_pos_at(n.range().start);
                let mut at = Location {
                    file: src.name.clone(),
                    line: p.row,
                    column: p.col,
                    element: "include".into(),
                    attribute: None,
                };
                let Some(f) = n.attribute_node("file") else {
                    return Err(MjcfError::Invalid {
                        at,
                        message: "required attribute 'file' is missing".into(),
                    });
                };
                at.attribute = Some("file".into());
                found.push((n.range().start, at, f.value().to_string()));
            }
        }
        for (byte, at, file) in found {
            let invalid = |message: String| MjcfError::Invalid {
                at: at.clone(),
                message,
            };
            if self.chain.len() > MAX_INCLUDE_DEPTH {
                return Err(invalid(format!(
                    "includes nested deeper than {MAX_INCLUDE_DEPTH} files"
                )));
            }
            if self.files.len() > MAX_INCLUDED_FILES {
                return Err(invalid(format!("more than {MAX_INCLUDED_FILES} included files")));
            }
            let mut candidates = vec![self.model_dir.join(&file)];
            let own = self.dirs[idx].join(&file);
            if own != candidates[0] && self.src.shown(&own) != self.src.shown(&candidates[0]) {
                candidates.push(own);
            }
            let Some(path) = candidates.iter().find(|p| self.src.is_file(p)).cloned() else {
                let tried: Vec<String> = candidates.iter().map(|p| self.src.shown(p)).collect();
                return Err(invalid(format!(
                    "cannot open included file '{file}' (looked for {})",
                    tried.join(" and ")
                )));
            };
            let id = self.src.identity(&path);
            if let Some(k) = self.ids.iter().position(|i| i.as_ref() == Some(&id)) {
                if let Some(start) = self.chain.iter().position(|c| *c == k) {
                    let mut names: Vec<&str> = self.chain[start..]
                        .iter()
                        .map(|c| self.files[*c].name.as_str())
                        .collect();
                    names.push(&self.files[k].name);
                    return Err(invalid(format!("include cycle: {}", names.join(" → "))));
                }
                return Err(invalid(format!(
                    "file '{file}' is already included (MuJoCo includes a file at most once)"
                )));
            }
            let name = self.src.shown(&path);
            let text = self
                .src
                .read_text(&path, FileKind::Mjcf)
                .map_err(|e| invalid(format!("included file: {e}")))?;
            let k = self.files.len();
            self.files.push(Source { name, text });
            self.ids.push(Some(id));
            let path = self.src.normalised(&path);
            self.dirs
                .push(path.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf));
            self.includes.push((idx, byte, k));
            {
                let src = &self.files[k];
                let doc = parse_xml(&src.text, &src.name)?;
                if !doc.root_element().children().any(|c| c.is_element()) {
                    return Err(invalid(format!(
                        "included file '{file}' is empty (MuJoCo: an include must insert at least one element)"
                    )));
                }
            }
            self.chain.push(k);
            self.visit(k)?;
            self.chain.pop();
        }
        Ok(())
    }
}
