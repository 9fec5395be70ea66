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

use super::error::{Location, MjcfError};
use crate::files::{FileKind, read_text_capped};
use std::path::{Path, PathBuf};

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
pub(crate) fn gather(main: Source, model_dir: &Path, main_path: Option<&Path>) -> Result<Sources, MjcfError> {
    let mut g = Gather {
        model_dir,
        files: vec![main],
        ids: vec![main_path.map(identity)],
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
            if own != candidates[0] {
                candidates.push(own);
            }
            let Some(path) = candidates.iter().find(|p| p.is_file()).cloned() else {
                let tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
                return Err(invalid(format!(
                    "cannot open included file '{file}' (looked for {})",
                    tried.join(" and ")
                )));
            };
            let id = identity(&path);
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
            let name = path.display().to_string();
            let text = read_text_capped(&path, FileKind::Mjcf).map_err(|e| invalid(format!("included file: {e}")))?;
            let k = self.files.len();
            self.files.push(Source { name, text });
            self.ids.push(Some(id));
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
