//! The MuJoCo golden tables in `tests/support/mujoco_goldens.rs` are what MuJoCo 4.0.1 compiles today from the
//! same MJCF files: `scripts/mujoco-goldens.py --check` regenerates every table and finds each number equal (to
//! 1e-15 relative; in practice identical in text). Where MuJoCo's Python is expected (CI set, or `MUJOCO_PYTHON`
//! set as `scripts/test` does) and absent, this fails; elsewhere without `.venv` it prints SKIPPED.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, PartialEq, Eq)]
enum Plan {
    Run,
    Skip,
    Fail,
}

/// `ci`: the value of `CI`; `explicit`: whether `MUJOCO_PYTHON` named the interpreter; `exists`: whether it is
/// there.
fn plan(ci: Option<&str>, explicit: bool, exists: bool) -> Plan {
    match (exists, explicit || support::gpu::required(ci, None)) {
        (true, _) => Plan::Run,
        (false, true) => Plan::Fail,
        (false, false) => Plan::Skip,
    }
}

#[test]
fn a_missing_mujoco_fails_where_it_is_expected() {
    assert_eq!(plan(None, false, true), Plan::Run);
    assert_eq!(plan(Some("true"), true, true), Plan::Run);
    assert_eq!(plan(Some("true"), false, false), Plan::Fail);
    assert_eq!(plan(Some("1"), false, false), Plan::Fail);
    assert_eq!(plan(None, true, false), Plan::Fail);
    assert_eq!(plan(None, false, false), Plan::Skip);
    assert_eq!(plan(Some("false"), false, false), Plan::Skip);
}

#[test]
fn the_committed_tables_are_what_mujoco_compiles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let explicit = std::env::var_os("MUJOCO_PYTHON").map(PathBuf::from);
    let python = explicit.clone().unwrap_or_else(|| root.join(".venv/bin/python"));
    let ci = std::env::var("CI").ok();
    match plan(ci.as_deref(), explicit.is_some(), python.exists()) {
        Plan::Run => {}
        Plan::Skip => {
            eprintln!(
                "SKIPPED: no MuJoCo Python at {} (bash scripts/install-mujoco.sh makes .venv)",
                python.display()
            );
            return;
        }
        Plan::Fail => panic!(
            "MuJoCo's Python {} is missing, and the golden check must run here (CI or MUJOCO_PYTHON set): \
             bash scripts/install-mujoco.sh",
            python.display()
        ),
    }
    let out = Command::new(&python)
        .arg(root.join("scripts/mujoco-goldens.py"))
        .arg("--check")
        .output()
        .unwrap_or_else(|e| panic!("run {}: {e}", python.display()));
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    eprintln!("{stdout}{stderr}");
    assert!(
        out.status.success(),
        "scripts/mujoco-goldens.py --check failed:\n{stdout}{stderr}"
    );
    // every table of the module was regenerated, compared and found equal
    let module = std::fs::read_to_string(root.join("tests/support/mujoco_goldens.rs")).expect("the module");
    let tables = module.matches("pub const ").count();
    assert!(tables >= 30, "{tables} tables in the module");
    let summary = stdout.lines().last().unwrap_or_default();
    assert!(
        summary.starts_with(&format!("{tables} tables,")) && summary.ends_with("; OK"),
        "{summary}"
    );
    assert_eq!(stdout.matches("DIFFERS").count() + stdout.matches("MISSING").count(), 0);
}
