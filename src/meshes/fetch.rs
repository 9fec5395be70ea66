//! Native mesh download: every file of the committed SHA-256 list, verified, written atomically.
//!
//! HTTP client: `ureq` 3 — blocking (a one-off download of 18 files needs no async runtime), small, and with
//! rustls, so no system OpenSSL. We build it with rustls' `ring` provider instead of ureq's default `aws-lc-rs`:
//! the same TLS, but a much smaller C build (no cmake, no large assembler step) on every machine that builds the
//! app. rustls 0.23.48 deprecates `ring::default_provider` because it lacks post-quantum key exchange; that
//! protects the secrecy of recorded traffic, and these are public files whose integrity comes from the committed
//! SHA-256 list, not from TLS, so we keep ring (switching to aws-lc-rs is ureq's default feature set). Trust roots
//! are Mozilla's (webpki-roots), compiled in. Environment proxies (`HTTPS_PROXY`, `NO_PROXY`) are honoured as
//! ureq does by default, except for a loopback base URL (a local mirror or a test server), which a proxy could
//! not reach.

use super::draw::{hex, sha256_hex};
use super::{MeshEntry, MeshError, manifest};
use sha2::{Digest, Sha256};
use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// The pinned address of the report's meshes (the commit that `assets/baxter/MESHES.sha256` was computed from);
/// each file is at `<this>/<path from the list>`.
pub const DEFAULT_MESH_URL: &str = "https://raw.githubusercontent.com/mosesnah-shared/baxter-mujoco-playground/9e35d90159d00e7c49d72cd4e9ec1c3cf89788af/models/meshes";

/// Environment variable overriding [`DEFAULT_MESH_URL`] (a mirror, or a loopback server in tests).
pub const MESH_URL_ENV: &str = "IMPEDANCE_LAB_MESH_URL";

/// No mesh of the list is larger than 4 MB; refuse bodies beyond this.
const MAX_FILE_BYTES: u64 = 64 << 20;

/// What [`fetch_meshes`] did, paths as in the SHA-256 list.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FetchReport {
    /// Downloaded and verified (missing before, or present with a wrong hash and replaced).
    pub downloaded: Vec<String>,
    /// Already present with the right hash; not downloaded.
    pub skipped: Vec<String>,
    /// Bytes downloaded.
    pub bytes: u64,
}

/// [`MESH_URL_ENV`] if set and non-empty, else [`DEFAULT_MESH_URL`].
pub fn mesh_base_url() -> String {
    std::env::var(MESH_URL_ENV)
        .ok()
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| DEFAULT_MESH_URL.to_string())
}

/// Downloads every file of the committed SHA-256 list ([`super::manifest`]) from `base_url` (`<base_url>/<path>`)
/// into `dest` (created if needed), in list order. A file already at its path with the right hash is skipped
/// without a request. Each download streams into a temporary file beside its target (`.<name>.part-<pid>`) while
/// hashing, and is renamed over the target only once its SHA-256 matches, so a failed download, a mismatch or an
/// interruption never leaves a partial or wrong file at a mesh's path. Stops at the first error, which names the
/// file. `progress(done, total, path)` is called after each file (downloaded or skipped).
pub fn fetch_meshes(
    base_url: &str,
    dest: &Path,
    progress: impl FnMut(usize, usize, &str),
) -> Result<FetchReport, MeshError> {
    fetch_files(base_url, &manifest(), dest, progress)
}

/// [`fetch_meshes`] for any SHA-256 list (`entries`, e.g. a robot's `assets/robots/<robot>/FILES.sha256`): each
/// file from `<base_url>/<path>` into `dest/<path>`, skipped when present with the right hash, else streamed into a
/// temporary file, verified, renamed into place; the first error stops it, naming the file.
pub fn fetch_files(
    base_url: &str,
    entries: &[MeshEntry],
    dest: &Path,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<FetchReport, MeshError> {
    let base = base_url.trim_end_matches('/');
    let agent = agent(is_loopback(base));
    let mut report = FetchReport::default();
    for (i, entry) in entries.iter().enumerate() {
        let target = dest.join(&entry.path);
        if hash_file(&target).is_some_and(|h| h == entry.sha256) {
            report.skipped.push(entry.path.clone());
        } else {
            report.bytes += download_one(&agent, base, entry, &target)?;
            report.downloaded.push(entry.path.clone());
        }
        progress(i + 1, entries.len(), &entry.path);
    }
    Ok(report)
}

// ring's provider is deprecated only for lacking post-quantum key exchange; see the module doc.
#[allow(deprecated)]
fn agent(no_proxy: bool) -> ureq::Agent {
    let tls = ureq::tls::TlsConfig::builder()
        .provider(ureq::tls::TlsProvider::Rustls)
        .unversioned_rustls_crypto_provider(Arc::new(rustls::crypto::ring::default_provider()))
        .build();
    let mut config = ureq::Agent::config_builder().tls_config(tls);
    if no_proxy {
        config = config.proxy(None);
    }
    config
        .http_status_as_error(false)
        .timeout_connect(Some(Duration::from_secs(30)))
        .timeout_per_read(Some(Duration::from_secs(60)))
        .user_agent(concat!("impedance-lab/", env!("CARGO_PKG_VERSION")))
        .build()
        .new_agent()
}

/// Whether `url`'s host is `localhost`, `127.x.x.x` or `[::1]`.
fn is_loopback(url: &str) -> bool {
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let authority = rest.split('/').next().unwrap_or("");
    let host = authority.rsplit_once('@').map_or(authority, |(_, h)| h);
    let host = if host.starts_with('[') {
        host.split(']').next().map(|h| &h[1..]).unwrap_or("")
    } else {
        host.split(':').next().unwrap_or("")
    };
    host.eq_ignore_ascii_case("localhost") || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// SHA-256 (lowercase hex) of a file, `None` if it cannot be read.
pub(crate) fn hash_file(path: &Path) -> Option<String> {
    Some(sha256_hex(
        &crate::files::read_capped(path, crate::files::FileKind::Mesh).ok()?,
    ))
}

/// Removes the temporary file on drop unless it was renamed into place.
struct TempFile(Option<PathBuf>);

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = fs::remove_file(p);
        }
    }
}

/// Downloads `entry` from `base` into `target` (see [`fetch_meshes`]): streamed into a temporary file while
/// hashing, renamed into place only once its SHA-256 matches. Returns the bytes downloaded.
fn download_one(agent: &ureq::Agent, base: &str, entry: &MeshEntry, target: &Path) -> Result<u64, MeshError> {
    let url = format!("{base}/{}", entry.path);
    let fail = |reason: String| MeshError::Download {
        file: entry.path.clone(),
        url: url.clone(),
        reason,
    };
    let io_err = |path: &Path, source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    };

    let mut response = agent.get(&url).call().map_err(|e| fail(e.to_string()))?;
    let status = response.status();
    if !status.is_success() {
        return Err(fail(format!("HTTP {status}")));
    }

    let dir = target.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let file_name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp_path = dir.join(format!(".{file_name}.part-{}", std::process::id()));
    let mut file = File::create(&tmp_path).map_err(|e| io_err(&tmp_path, e))?;
    let mut guard = TempFile(Some(tmp_path.clone()));

    let mut reader = response.body_mut().with_config().limit(MAX_FILE_BYTES).reader();
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 64 * 1024];
    let mut total = 0u64;
    loop {
        let n = match reader.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(fail(format!("reading the body: {e}"))),
        };
        hasher.update(&buf[..n]);
        file.write_all(&buf[..n]).map_err(|e| io_err(&tmp_path, e))?;
        total += n as u64;
    }
    file.sync_all().map_err(|e| io_err(&tmp_path, e))?;
    drop(file);

    entry.check_sha256(hex(&hasher.finalize()))?;
    fs::rename(&tmp_path, target).map_err(|e| io_err(target, e))?;
    guard.0 = None;
    Ok(total)
}

#[cfg(test)]
mod tests {
    #[test]
    fn loopback_hosts() {
        for (url, yes) in [
            ("http://127.0.0.1:8000", true),
            ("http://localhost/x", true),
            ("http://[::1]:80/m", true),
            ("http://127.1.2.3", true),
            ("https://example.org/x", false),
            ("http://10.0.0.1:8000", false),
            ("http://127.0.0.1.example.org", false),
        ] {
            assert_eq!(super::is_loopback(url), yes, "{url}");
        }
    }
}
