//! The built-in robots in the browser: `web/build.sh` puts each robot's files (its committed SHA-256 list's
//! MJCFs and meshes, gzip-compressed, `robots/<folder>/<path>.gz`) beside the page, and lists the robots present
//! in `robots/ROBOTS`. Here they are fetched (all requests at once), inflated by the browser's own
//! `DecompressionStream` (no inflater in the `.wasm`) through a size cap, each checked against the committed list
//! ([`crate::meshes::MeshEntry::verify`]), and loaded from memory ([`crate::mjcf::load_memory`]) with the meshes
//! drawn from the same bytes.

use crate::files::FileKind;
use crate::robots::RobotId;
use wasm_bindgen::prelude::*;

#[wasm_bindgen(inline_js = r#"
export async function fetch_gunzip(url, maxBytes) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const reader = response.body.pipeThrough(new DecompressionStream("gzip")).getReader();
  const chunks = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > maxBytes) {
      await reader.cancel();
      throw new Error(`${url}: inflates to more than ${maxBytes} bytes`);
    }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) { out.set(c, at); at += c.length; }
  return out;
}
"#)]
extern "C" {
    /// The body of `url`, gzip-inflated by the browser, refused past `max_bytes`.
    #[wasm_bindgen(catch)]
    async fn fetch_gunzip(url: &str, max_bytes: f64) -> Result<JsValue, JsValue>;
}

/// The robots this build of the page carries (`robots/ROBOTS`, one name per line); none when the list is absent.
pub async fn robots_present() -> Vec<RobotId> {
    let Ok(promise) = super::fetch_start("robots/ROBOTS") else { return Vec::new() };
    match super::fetch_wait(promise, "robots/ROBOTS").await {
        Ok(bytes) => String::from_utf8_lossy(&bytes)
            .lines()
            .filter_map(|l| RobotId::from_name(l.trim()))
            .collect(),
        Err(_) => Vec::new(),
    }
}

/// Every file of `robot`'s list, fetched, inflated and verified: (list path, bytes), in list order.
pub async fn fetch_robot_files(robot: RobotId) -> Result<Vec<(String, Vec<u8>)>, String> {
    let folder = robot
        .menagerie_folder()
        .ok_or_else(|| format!("{robot} is built into the page"))?;
    let entries = robot.manifest();
    let mut pending = Vec::with_capacity(entries.len());
    for entry in entries {
        let kind = if entry.path.ends_with(".xml") { FileKind::Mjcf } else { FileKind::Mesh };
        let url = format!("robots/{folder}/{}.gz", entry.path);
        // the promise starts the request now; awaiting them in order lets them all run at once
        let future = fetch_gunzip_owned(url.clone(), kind.limit_bytes() as f64);
        pending.push((future, url, entry));
    }
    let mut files = Vec::with_capacity(pending.len());
    for (future, url, entry) in pending {
        let value = future.await.map_err(|e| format!("{url}: {}", super::js_error(e)))?;
        let bytes = js_sys::Uint8Array::new(&value).to_vec();
        entry.verify(&bytes).map_err(|e| e.to_string())?;
        files.push((entry.path, bytes));
    }
    Ok(files)
}

/// [`fetch_gunzip`] as a future that owns its URL and has already started.
fn fetch_gunzip_owned(url: String, max_bytes: f64) -> impl std::future::Future<Output = Result<JsValue, JsValue>> {
    let promise = wasm_bindgen_futures::future_to_promise(async move { fetch_gunzip(&url, max_bytes).await });
    wasm_bindgen_futures::JsFuture::from(promise)
}
