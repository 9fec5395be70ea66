//! A user's robot files in the browser ("Load robot…"), however they arrive — a folder or several files picked
//! in the file chooser, a `.zip`, several files or a folder dropped on the page — read into one
//! [`MemoryFiles`] set within its limits and handed to the app as an [`IncomingRobot`], which loads it as the
//! desktop does.
//!
//! - `.zip`: the core's central-directory reader ([`read_zip`]: every limit, the ratio cap, encrypted entries,
//!   unsupported methods and escaping paths refused before anything is inflated), each deflated entry inflated by
//!   the browser's `DecompressionStream("deflate-raw")` through the same size cap as the built-in robots' gzip
//!   files ([`super::inflate`]), then checked (size, CRC-32) and added by the same core code as natively
//!   ([`MemoryFiles::from_zip_entries`]).
//! - Drops: eframe hands the app only flat files, one by one, and no folders. [`install_drop`] adds a
//!   capture-phase `drop` listener on the window that takes the drops of a folder (its `webkitGetAsEntry()` tree
//!   walked, at most [`MAX_DROP_DEPTH`] folders deep and within [`MemoryFiles`]' file and byte limits) or of
//!   several files, and leaves a single dropped file — a scenario `.toml`, a lone `.xml`, a `.zip` — to eframe as
//!   before ([`crate::app::files::receive_dropped`]).
//! - Files picked or dropped together without their folders are found by name ([`MemoryFiles::resolve`]).

use crate::app::files::{Inbox, IncomingRobot, MAX_ROBOT_ZIP_BYTES, RobotSource};
use crate::files::{FileError, MemoryFiles, MemoryLimits, ZipMethod, read_zip};
use std::collections::BTreeMap;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// Deepest folder nesting walked in a dropped folder (Menagerie's robot folders are two deep).
pub const MAX_DROP_DEPTH: u32 = 16;

#[wasm_bindgen(inline_js = r#"
// Every file under the dropped entries: [path, File] pairs (the paths as in the dropped tree, without a leading
// "/"), within the limits; an Error naming the entry past one.
async function walk(roots, maxDepth, maxFiles, maxBytes) {
  const out = [];
  let total = 0;
  const entries = async (dir) => {
    const reader = dir.createReader();
    const all = [];
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (batch.length === 0) return all;
      all.push(...batch);
      if (all.length > maxFiles) throw new Error(`${dir.fullPath}: more than ${maxFiles} entries in one folder`);
    }
  };
  const visit = async (entry, depth) => {
    if (entry.isFile) {
      if (out.length >= maxFiles) throw new Error(`${entry.fullPath}: more than the ${maxFiles} files a robot's set may have`);
      const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
      total += file.size;
      if (total > maxBytes) throw new Error(`${entry.fullPath}: the files total more than the ${maxBytes} bytes a robot's set may have`);
      out.push([entry.fullPath.replace(/^\/+/, ""), file]);
    } else if (entry.isDirectory) {
      if (depth >= maxDepth) throw new Error(`${entry.fullPath}: folders nested deeper than ${maxDepth}`);
      for (const child of await entries(entry)) await visit(child, depth + 1);
    }
  };
  for (const root of roots) await visit(root, 0);
  return out;
}

export function install_drop(onDrop, maxDepth, maxFiles, maxBytes) {
  window.addEventListener("drop", (event) => {
    const transfer = event.dataTransfer;
    if (!transfer) return;
    // read now: the drag data is only readable during the event
    const files = Array.from(transfer.files ?? []);
    const roots = Array.from(transfer.items ?? [])
      .filter((item) => item.kind === "file")
      .map((item) => item.webkitGetAsEntry?.())
      .filter(Boolean);
    const folder = roots.some((entry) => entry.isDirectory);
    // one plain file: eframe's own drop handling, as before (a scenario .toml, a lone .xml, a .zip)
    if (!folder && files.length <= 1) return;
    event.preventDefault();
    event.stopPropagation();
    // eframe saw the dragover but will not see this drop: its dragleave clears the "drop here" overlay
    event.target?.dispatchEvent?.(new DragEvent("dragleave"));
    const picked = folder
      ? walk(roots, maxDepth, maxFiles, maxBytes)
      : Promise.resolve(files.map((file) => [file.name, file]));
    picked.then((list) => onDrop(list, null), (error) => onDrop(null, String(error?.message ?? error)));
  }, { capture: true });
}
"#)]
extern "C" {
    /// Installs the window's capture-phase drop listener; `on_drop(list, error)` gets the `[path, File]` pairs
    /// of a dropped folder or of several dropped files, or why they could not be read.
    fn install_drop(on_drop: &Closure<dyn FnMut(JsValue, JsValue)>, max_depth: u32, max_files: f64, max_bytes: f64);
}

/// Drops of folders and of several files onto the page arrive in `inbox` as one robot each (see the module doc);
/// installed once, when the app starts.
pub fn install_drop_listener(inbox: Inbox, ctx: egui::Context) {
    let limits = MemoryLimits::DEFAULT;
    let on_drop = Closure::<dyn FnMut(JsValue, JsValue)>::new(move |list: JsValue, error: JsValue| {
        let (inbox, ctx) = (inbox.clone(), ctx.clone());
        if let Some(e) = error.as_string() {
            inbox.push_robot(IncomingRobot {
                name: "dropped files".into(),
                source: Err(format!("dropped files: {e}")),
            });
            ctx.request_repaint();
            return;
        }
        let files = js_sys::Array::from(&list)
            .iter()
            .filter_map(|pair| {
                let pair = js_sys::Array::from(&pair);
                Some((pair.get(0).as_string()?, pair.get(1).dyn_into::<web_sys::File>().ok()?))
            })
            .collect();
        wasm_bindgen_futures::spawn_local(async move {
            inbox.push_robot(read_files(files, "dropped files").await);
            ctx.request_repaint();
        });
    });
    install_drop(
        &on_drop,
        MAX_DROP_DEPTH,
        limits.max_files as f64,
        limits.max_total_bytes as f64,
    );
    // the listener lives as long as the page
    on_drop.forget();
}

/// The bytes of a picked or dropped file.
async fn read_file(file: &web_sys::File) -> Result<Vec<u8>, String> {
    let buffer = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
        .await
        .map_err(|e| format!("{}: {}", file.name(), super::js_error(e)))?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

fn is_zip(name: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".zip")
}

/// A robot from files picked or dropped together, each at its path (`webkitRelativePath` or the dropped tree's;
/// a bare name when picked without folders): a lone `.zip` is read as one ([`zip_robot`]); otherwise the files
/// form the set, within [`MemoryFiles`]' limits (checked from their sizes before anything is read), the folder
/// that wraps them all stripped. `fallback_name` names the robot when no folder wraps the files.
pub async fn read_files(files: Vec<(String, web_sys::File)>, fallback_name: &str) -> IncomingRobot {
    let fail = |name: &str, e: String| IncomingRobot {
        name: name.to_string(),
        source: Err(e),
    };
    if let [(path, file)] = files.as_slice()
        && is_zip(path)
    {
        let name = file.name();
        if file.size() > MAX_ROBOT_ZIP_BYTES as f64 {
            return fail(
                &name,
                format!(
                    "{name}: {} bytes, larger than a robot's .zip may be ({MAX_ROBOT_ZIP_BYTES})",
                    file.size()
                ),
            );
        }
        return match read_file(file).await {
            Ok(bytes) => zip_robot(name, bytes).await,
            Err(e) => fail(&name, e),
        };
    }
    if let Some((zip, _)) = files.iter().find(|(p, _)| is_zip(p)) {
        return fail(
            fallback_name,
            format!(
                "{zip}: a .zip among {} files: give the .zip alone, or the unpacked files",
                files.len()
            ),
        );
    }
    let mut set = MemoryFiles::new();
    let limits = set.limits();
    if files.len() > limits.max_files {
        return fail(
            fallback_name,
            format!(
                "{fallback_name}: {} files, more than a robot's set may have ({})",
                files.len(),
                limits.max_files
            ),
        );
    }
    let total: f64 = files.iter().map(|(_, f)| f.size()).sum();
    if total > limits.max_total_bytes as f64 {
        return fail(
            fallback_name,
            format!(
                "{fallback_name}: {total} bytes in all, more than a robot's set may have ({})",
                limits.max_total_bytes
            ),
        );
    }
    for (path, file) in &files {
        let bytes = match read_file(file).await {
            Ok(b) => b,
            Err(e) => return fail(fallback_name, e),
        };
        if let Err(e) = set.insert(path, bytes) {
            return fail(fallback_name, e.to_string());
        }
    }
    let name = match set.strip_common_folder() {
        Some(folder) => folder,
        None if set.len() == 1 => set.paths().next().unwrap_or(fallback_name).to_string(),
        None => fallback_name.to_string(),
    };
    IncomingRobot {
        name,
        source: Ok(RobotSource::Memory(set)),
    }
}

/// A `.zip` of a robot folder from its bytes: read as the desktop reads one (see the module doc), the folder
/// that wraps everything stripped; every error names the archive and the entry.
pub async fn zip_robot(name: String, bytes: Vec<u8>) -> IncomingRobot {
    let source = zip_files(&bytes)
        .await
        .map(|mut files| {
            files.strip_common_folder();
            RobotSource::Memory(files)
        })
        .map_err(|e| format!("{name}: {e}"));
    IncomingRobot { name, source }
}

/// The set of a `.zip`'s entries, the deflated ones inflated by the browser.
async fn zip_files(bytes: &[u8]) -> Result<MemoryFiles, FileError> {
    let limits = MemoryLimits::DEFAULT;
    let entries = read_zip(bytes, limits)?;
    let mut inflated: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    for entry in entries.iter().filter(|e| e.method == ZipMethod::Deflated) {
        let bytes = super::inflate::inflate(entry.data, entry.size_bytes)
            .await
            .map_err(|e| FileError::Zip {
                file: entry.path.clone(),
                message: format!("cannot inflate: {e} (the archive is damaged)"),
            })?
            .ok_or_else(|| FileError::Inflates {
                file: entry.path.clone(),
                declared: entry.size_bytes,
            })?;
        entry.check(&bytes)?;
        inflated.insert(entry.path.clone(), bytes);
    }
    MemoryFiles::from_zip_entries(&entries, limits, |entry| {
        inflated.remove(&entry.path).ok_or_else(|| FileError::NotInSet {
            file: entry.path.clone(),
        })
    })
}
