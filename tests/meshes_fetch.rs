//! `fetch_meshes` against a loopback HTTP server (127.0.0.1, port 0) that serves
//! `../shared/assets/baxter/meshes/`: a tiny std-only static server in a thread that answers a bounded number of
//! requests and stops by itself (also after a deadline). Nothing but 127.0.0.1 is contacted.
#![cfg(not(target_arch = "wasm32"))]

use impedance_lab::meshes::{MeshError, fetch_meshes, manifest};
use sha2::{Digest, Sha256};
use std::path::Path;

mod support;
use support::http::{Fault, MESHES, no_temp_files, serve};

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn fetches_every_mesh_verified_then_skips_them() {
    let entries = manifest();
    let (base, server) = serve(entries.len(), Fault::None);
    let dest = tempfile::tempdir().unwrap();
    let mut calls = Vec::new();
    let report = fetch_meshes(&base, dest.path(), |done, total, path| {
        calls.push((done, total, path.to_string()))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(server.join().unwrap(), entries.len());
    assert_eq!(report.downloaded.len(), entries.len());
    assert!(report.skipped.is_empty());
    assert_eq!(calls.len(), entries.len());
    assert_eq!(calls.last().unwrap().0, entries.len());
    let mut total = 0;
    for e in &entries {
        let bytes = std::fs::read(dest.path().join(&e.path)).unwrap();
        assert_eq!(sha256_hex(&bytes), e.sha256, "{}", e.path);
        assert_eq!(bytes, std::fs::read(Path::new(MESHES).join(&e.path)).unwrap());
        total += bytes.len() as u64;
    }
    assert_eq!(report.bytes, total);
    assert!(no_temp_files(dest.path()));

    // Second run: everything present with the right hash, so no request at all (the server is gone).
    let again = fetch_meshes(&base, dest.path(), |_, _, _| {}).unwrap();
    assert_eq!(again.skipped.len(), entries.len());
    assert!(again.downloaded.is_empty());
}

#[test]
fn corrupt_file_is_a_hash_mismatch_naming_it_and_leaves_nothing() {
    let bad = "head/H1.STL";
    let position = manifest().iter().position(|e| e.path == bad).unwrap();
    let (base, server) = serve(position + 1, Fault::Corrupt(bad));
    let dest = tempfile::tempdir().unwrap();
    let err = fetch_meshes(&base, dest.path(), |_, _, _| {}).unwrap_err();
    server.join().unwrap();
    match &err {
        MeshError::HashMismatch { file, expected, actual } => {
            assert_eq!(file, bad);
            assert_ne!(expected, actual);
        }
        other => panic!("expected a hash mismatch, got {other:?}"),
    }
    assert!(err.to_string().contains(bad), "{err}");
    assert!(!dest.path().join(bad).exists());
    assert!(no_temp_files(dest.path()));
    // The files before it arrived and are good.
    assert!(dest.path().join("head/H0.STL").is_file());
}

#[test]
fn missing_file_is_a_download_error_naming_it() {
    let missing = "wrist/W2.STL";
    let position = manifest().iter().position(|e| e.path == missing).unwrap();
    let (base, server) = serve(position + 1, Fault::Missing(missing));
    let dest = tempfile::tempdir().unwrap();
    let err = fetch_meshes(&base, dest.path(), |_, _, _| {}).unwrap_err();
    server.join().unwrap();
    match &err {
        MeshError::Download { file, reason, .. } => {
            assert_eq!(file, missing);
            assert!(reason.contains("404"), "{reason}");
        }
        other => panic!("expected a download error, got {other:?}"),
    }
    assert!(err.to_string().contains(missing), "{err}");
    assert!(!dest.path().join(missing).exists());
    assert!(no_temp_files(dest.path()));
}
