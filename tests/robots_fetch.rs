//! `obtain_robot` finds a built-in robot's folder or downloads it, verified and atomic, into the cache, from a
//! loopback HTTP server (127.0.0.1, port 0) serving the shared Menagerie copies: each robot's committed SHA-256
//! list is complete (the downloaded folder loads with every mesh), a second call needs no request, `--offline`
//! never downloads, a corrupted file is refused and never left at its path, and `render --robot` writes a PNG.
#![cfg(not(target_arch = "wasm32"))]

mod support;

use impedance_lab::meshes::MeshError;
use impedance_lab::robots::{RobotError, RobotId, RobotOptions, RobotScene, obtain_robot, obtain_robot_with_progress};
use std::path::Path;
use support::http::{Fault, no_temp_files, serve_dir};

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

fn options(cache: &Path, base: Option<String>, offline: bool) -> RobotOptions {
    RobotOptions {
        dir: None,
        offline,
        cache_dir: Some(cache.to_path_buf()),
        base_url: base,
    }
}

#[test]
fn every_robot_downloads_verified_and_loads_with_every_mesh() {
    for id in RobotId::ALL.into_iter().filter(|r| *r != RobotId::Baxter) {
        let entries = id.manifest();
        let (base, server) = serve_dir(MENAGERIE, entries.len(), Fault::None);
        let cache = tempfile::tempdir().unwrap();
        let mut calls = 0;
        let (path, report) =
            obtain_robot_with_progress(id, &options(cache.path(), Some(base), false), |_, _, _| calls += 1)
                .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(server.join().unwrap(), entries.len(), "{id}: one request per file");
        assert_eq!(calls, entries.len());
        let report = report.expect("downloaded");
        assert_eq!(report.downloaded.len(), entries.len(), "{id}");
        let folder = id.menagerie_folder().unwrap();
        assert_eq!(path, cache.path().join(folder).join("scene.xml"));
        assert!(no_temp_files(cache.path()));
        // the list is complete: the downloaded folder loads, every mesh with it
        let scene = RobotScene::load(&path).unwrap_or_else(|e| panic!("{id}: {e}"));
        assert!(scene.note.is_none(), "{id}: {:?}", scene.note);
        assert_eq!(
            scene.meshes.as_ref().map(Vec::len),
            Some(scene.model.meshes.len()),
            "{id}"
        );
        // second time: verified in place, offline or not, without a request (the server is gone)
        let again = obtain_robot(id, &options(cache.path(), Some("http://127.0.0.1:9".into()), false)).unwrap();
        assert_eq!(again, path);
        assert_eq!(obtain_robot(id, &options(cache.path(), None, true)).unwrap(), path);
    }
}

#[test]
fn offline_without_a_cache_is_an_error_naming_the_missing_file() {
    let cache = tempfile::tempdir().unwrap();
    let e = obtain_robot(RobotId::Gen3, &options(cache.path(), None, true)).unwrap_err();
    assert!(matches!(&e, RobotError::Offline { robot: "gen3", .. }), "{e}");
    assert!(
        e.to_string().contains("scene.xml") && e.to_string().contains("--offline"),
        "{e}"
    );
}

#[test]
fn a_corrupted_file_is_refused_and_not_left_in_place() {
    let cache = tempfile::tempdir().unwrap();
    let bad = "kinova_gen3/assets/base_link.stl";
    // scene.xml, gen3.xml, then the first mesh: the third request is the corrupted one
    let (base, server) = serve_dir(MENAGERIE, 3, Fault::Corrupt(bad));
    let e = obtain_robot(RobotId::Gen3, &options(cache.path(), Some(base), false)).unwrap_err();
    server.join().unwrap();
    match &e {
        RobotError::Fetch {
            robot: "gen3",
            source: MeshError::HashMismatch { file, .. },
        } => assert_eq!(file, "assets/base_link.stl"),
        other => panic!("{other}"),
    }
    assert!(!cache.path().join(bad).exists(), "a wrong file is never at its path");
    assert!(no_temp_files(cache.path()));
}

#[test]
fn a_robots_directory_is_used_as_it_is() {
    let cache = tempfile::tempdir().unwrap();
    let opts = RobotOptions {
        dir: Some(MENAGERIE.into()),
        ..options(cache.path(), Some("http://127.0.0.1:9".into()), false)
    };
    let path = obtain_robot(RobotId::Panda, &opts).unwrap();
    assert_eq!(path, Path::new(MENAGERIE).join("franka_emika_panda/scene.xml"));
    // Baxter is embedded: written into the cache as it is
    let baxter = obtain_robot(RobotId::Baxter, &opts).unwrap();
    assert_eq!(
        std::fs::read_to_string(&baxter).unwrap(),
        impedance_lab::scenario::BAXTER_XML
    );
}

#[test]
fn render_robot_writes_a_png() {
    if support::gpu::offscreen().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gen3.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args([
            "render",
            "--robot",
            "gen3",
            "--offline",
            "--size",
            "120x90",
            "--robots",
            MENAGERIE,
            "--out",
        ])
        .arg(&out)
        .status()
        .expect("run impedance-lab");
    assert!(status.success());
    let (w, h, rgba) = impedance_lab::render::read_png(&out).unwrap();
    assert_eq!((w, h, rgba.len()), (120, 90, 120 * 90 * 4));
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["render", "--robot", "ur5e", "--out"])
        .arg(&out)
        .output()
        .expect("run impedance-lab");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not a built-in robot"));
}
