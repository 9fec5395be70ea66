//! Inflating in the browser with its own `DecompressionStream` (the `.wasm` carries no inflater), every stream
//! read through one size cap (`readCapped`): the built-in robots' gzip files ([`fetch_gunzip`]) and the deflated
//! entries of a user's `.zip` ([`inflate_raw`]).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(inline_js = r#"
// The stream's bytes, or null once they pass maxBytes (reading stops there).
async function readCapped(stream, maxBytes) {
  const reader = stream.getReader();
  const chunks = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > maxBytes) {
      await reader.cancel();
      return null;
    }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) { out.set(c, at); at += c.length; }
  return out;
}

export async function fetch_gunzip(url, maxBytes) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const out = await readCapped(response.body.pipeThrough(new DecompressionStream("gzip")), maxBytes);
  if (out === null) throw new Error(`${url}: inflates to more than ${maxBytes} bytes`);
  return out;
}

export async function inflate_raw(data, maxBytes) {
  // `data` is a view of the wasm memory: the Blob copies it before anything is awaited
  const stream = new Blob([data]).stream().pipeThrough(new DecompressionStream("deflate-raw"));
  return readCapped(stream, maxBytes);
}
"#)]
extern "C" {
    /// The body of `url`, gzip-inflated by the browser, refused past `max_bytes`.
    #[wasm_bindgen(catch)]
    pub async fn fetch_gunzip(url: &str, max_bytes: f64) -> Result<JsValue, JsValue>;

    /// Raw deflate data (a zip entry's) inflated by the browser: a `Uint8Array`, or `null` once it passes
    /// `max_bytes`; an error when the data is not valid deflate.
    #[wasm_bindgen(catch)]
    async fn inflate_raw(data: &[u8], max_bytes: f64) -> Result<JsValue, JsValue>;
}

/// A zip entry's deflated `data` inflated, at most `max_bytes` plus one (so [`crate::files::ZipEntry::check`]
/// refuses a longer one as a bomb); `Err` with the browser's message when the data is not valid deflate.
pub async fn inflate(data: &[u8], max_bytes: u64) -> Result<Option<Vec<u8>>, String> {
    let value = inflate_raw(data, max_bytes as f64).await.map_err(super::js_error)?;
    Ok((!value.is_null()).then(|| js_sys::Uint8Array::new(&value).to_vec()))
}
