//! `resolve_mesh_dir`: `--meshes DIR`, then `IMPEDANCE_LAB_MESHES`, then `assets/baxter/meshes/`, then the cache
//! directory; only existing directories count. One test function, because it changes the process environment.

use impedance_lab::meshes::{MESH_DIR_ENV, resolve_mesh_dir};
use std::path::Path;

#[test]
fn cli_then_env_then_repo_then_cache() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let home = tempfile::tempdir().unwrap();
    let cwd = tempfile::tempdir().unwrap();
    let missing = a.path().join("nope");
    // SAFETY: this test binary runs a single test, so no other thread reads the environment meanwhile.
    unsafe {
        std::env::set_var(MESH_DIR_ENV, b.path());
        std::env::set_var("HOME", home.path());
        std::env::remove_var("XDG_CACHE_HOME");
    }
    std::env::set_current_dir(cwd.path()).unwrap();

    assert_eq!(resolve_mesh_dir(Some(a.path())).as_deref(), Some(a.path()));
    assert_eq!(
        resolve_mesh_dir(Some(&missing)).as_deref(),
        Some(b.path()),
        "a missing --meshes is skipped"
    );
    assert_eq!(resolve_mesh_dir(None).as_deref(), Some(b.path()));

    unsafe { std::env::set_var(MESH_DIR_ENV, "") };
    assert_eq!(resolve_mesh_dir(None), None, "nothing anywhere");

    if cfg!(all(unix, not(target_os = "macos"))) {
        let cache = home.path().join(".cache/impedance-lab/meshes");
        std::fs::create_dir_all(&cache).unwrap();
        assert_eq!(resolve_mesh_dir(None).as_deref(), Some(cache.as_path()));
    }

    std::fs::create_dir_all(cwd.path().join("assets/baxter/meshes")).unwrap();
    assert_eq!(
        resolve_mesh_dir(None).as_deref(),
        Some(Path::new("assets/baxter/meshes"))
    );
}
