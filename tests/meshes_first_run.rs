//! A first `render` with no meshes anywhere downloads them into the user's cache (from the pinned address, here a
//! loopback mirror), verified, and draws the real meshes; the next run uses the cache without a request;
//! `--offline` never downloads and says once that primitives are drawn.
#![cfg(not(target_arch = "wasm32"))]

mod support;

use impedance_lab::meshes::{MESH_DIR_ENV, MESH_URL_ENV, manifest};
use std::path::Path;
use std::process::{Command, Output};
use support::http::{Fault, serve};

fn render(home: &Path, cwd: &Path, url: &str, extra: &[&str]) -> Output {
    let out = cwd.join("frame.png");
    Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .current_dir(cwd)
        .env("HOME", home)
        .env_remove("XDG_CACHE_HOME")
        .env_remove(MESH_DIR_ENV)
        .env(MESH_URL_ENV, url)
        .args(["render", "fig3", "--size", "64x36", "--out"])
        .arg(&out)
        .args(extra)
        .output()
        .expect("run impedance-lab")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn first_run_fetches_into_the_cache_then_reuses_it_and_offline_draws_primitives() {
    if cfg!(any(windows, target_os = "macos")) {
        return; // the cache path below is the XDG one
    }
    if support::gpu::offscreen().is_none() {
        return;
    }
    let home = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let files = manifest();

    // Offline first: no request, primitives, one note.
    let o = render(home.path(), cwd.path(), "http://127.0.0.1:9", &["--offline"]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("primitive geoms"), "{stdout}");
    assert_eq!(
        stderr.matches("no meshes: drawing collision primitives").count(),
        1,
        "said once: {stderr}"
    );
    assert!(!home.path().join(".cache/impedance-lab/meshes").exists());

    // First online run: every file downloaded and verified, the real meshes drawn.
    let (url, server) = serve(files.len(), Fault::None);
    let o = render(home.path(), cwd.path(), &url, &[]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(server.join().unwrap(), files.len(), "one request per mesh");
    assert!(
        stderr.contains(&format!("downloaded {} meshes", files.len())),
        "{stderr}"
    );
    assert!(!stdout.contains("primitive geoms"), "{stdout}");
    let cache = home.path().join(".cache/impedance-lab/meshes");
    for e in &files {
        assert!(cache.join(&e.path).is_file(), "{} in the cache", e.path);
    }

    // Second run: the cache is complete, nothing is requested (a dead port would fail any request), no note.
    let o = render(home.path(), cwd.path(), "http://127.0.0.1:9", &[]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(
        !stdout.contains("primitive geoms") && !stderr.contains("note:"),
        "{stdout}{stderr}"
    );

    // A failed download (a corrupt file) is reported and the primitives are drawn; nothing partial is left.
    let home2 = tempfile::tempdir().unwrap();
    let bad = files[3].path.clone();
    let (url, server) = serve(files.len(), Fault::Corrupt(Box::leak(bad.clone().into_boxed_str())));
    let o = render(home2.path(), cwd.path(), &url, &[]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    drop(server);
    assert!(stderr.contains("SHA-256 mismatch") && stderr.contains(&bad), "{stderr}");
    assert!(stdout.contains("primitive geoms"), "{stdout}");
    assert!(!home2.path().join(".cache/impedance-lab/meshes").join(&bad).exists());
}
