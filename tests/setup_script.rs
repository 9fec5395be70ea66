//! `scripts/setup` detects each piece by what its consumer really loads: a directory holding only Mesa's
//! `libclang-cpp.so.14` has no libclang for bindgen; `libclang.so`, `libclang.so.N` and `libclang-N.so[.N]` are
//! libclang; and a user who is not root is told the exact `apt-get install` line at once instead of a half-done
//! set-up.

use std::path::Path;
use std::process::{Command, Output};

const SETUP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/setup");

fn find_libclang(dir: &Path) -> Output {
    Command::new("bash")
        .arg(SETUP)
        .arg("--find-libclang")
        .env("SETUP_LIBCLANG_DIRS", dir)
        .output()
        .expect("bash")
}

#[test]
fn libclang_cpp_is_not_libclang() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("libclang-cpp.so.14"), b"").expect("file");
    let o = find_libclang(dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stderr).contains("libclang-cpp does not count"));
    for name in ["libclang.so", "libclang.so.1", "libclang-14.so.1", "libclang-14.0.6.so"] {
        let d = tempfile::tempdir().expect("temp dir");
        std::fs::write(d.path().join("libclang-cpp.so.14"), b"").expect("file");
        std::fs::write(d.path().join(name), b"").expect("file");
        let o = find_libclang(d.path());
        assert!(o.status.success(), "{name} is libclang");
        assert_eq!(
            String::from_utf8_lossy(&o.stdout).trim(),
            d.path().join(name).display().to_string()
        );
    }
}

#[test]
fn a_user_who_is_not_root_gets_the_apt_line_at_once() {
    let empty = tempfile::tempdir().expect("temp dir");
    // as root, become `nobody` for this one command (setpriv, util-linux); otherwise we are not root already
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"));
    let mut cmd = if root {
        let mut c = Command::new("setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups", "bash", SETUP]);
        c
    } else {
        let mut c = Command::new("bash");
        c.arg(SETUP);
        c
    };
    // SETUP_LIBCLANG_DIRS names an empty directory, so libclang-dev is missing whatever this machine has
    let o = cmd
        .env("SETUP_LIBCLANG_DIRS", empty.path())
        .env("MUJOCO_VENV", empty.path().join("venv"))
        .output()
        .expect("run setup");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("sudo apt-get update && sudo apt-get install -y libclang-dev"),
        "{stderr}"
    );
    assert!(o.stdout.is_empty(), "nothing to evaluate after a failed set-up");
    assert!(
        !empty.path().join("venv").exists(),
        "it stopped before installing anything"
    );
}
