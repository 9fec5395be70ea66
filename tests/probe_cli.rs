//! `impedance-lab probe SCENARIO --arm NAME --force FX,FY,FZ --json` prints measured_stiffness and
//! predicted_stiffness (3×3, N/m, world frame) that agree to 1 % on a 7-DoF arm with position + joint impedance,
//! and damping_ratio {measured, predicted}; bad arguments (an unknown arm, a zero or non-finite force, a
//! malformed vector) are refused with a message naming the flag, and a diverging probe exits 3.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_impedance-lab");

const SCENARIO: &str = include_str!("data/scenarios/probe_arm.toml");

fn probe(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("probe")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn matrix(v: &Value, key: &str) -> [[f64; 3]; 3] {
    let rows = v[key].as_array().unwrap_or_else(|| panic!("{key} is an array"));
    assert_eq!(rows.len(), 3, "{key}: 3 rows");
    let mut m = [[0.0; 3]; 3];
    for (r, row) in rows.iter().enumerate() {
        let row = row.as_array().expect("a row");
        assert_eq!(row.len(), 3, "{key}: 3 columns");
        for (c, x) in row.iter().enumerate() {
            m[r][c] = x.as_f64().expect("a number");
        }
    }
    m
}

#[test]
fn json_has_the_measured_and_predicted_stiffness_and_damping_ratio() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("probe.toml"), SCENARIO).unwrap();
    let o = probe(
        dir.path(),
        &["probe.toml", "--arm", "right", "--force", "0.3,-0.2,0.4", "--json"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON object");
    let (k, kx) = (matrix(&v, "measured_stiffness"), matrix(&v, "predicted_stiffness"));
    let (mut diff, mut norm) = (0.0, 0.0);
    for r in 0..3 {
        for c in 0..3 {
            diff += (k[r][c] - kx[r][c]).powi(2);
            norm += kx[r][c].powi(2);
        }
    }
    // 1 %: the acceptance tolerance of crates/impedance-core/tests/probe.rs (reasons there)
    assert!((diff / norm).sqrt() < 0.01, "measured {k:?} vs predicted {kx:?}");
    // the joint springs act in parallel with K_p = [[400, 50, 0], …] N/m (K_eff ⪰ J_pᵀ K_p J_p, so
    // K_x − K_p ⪰ 0): each diagonal entry is above K_p's
    for (i, kp) in [400.0, 250.0, 150.0].into_iter().enumerate() {
        assert!(kx[i][i] > kp, "K_x[{i}][{i}] = {}", kx[i][i]);
    }
    let zeta = &v["damping_ratio"];
    for key in ["measured", "predicted"] {
        let z = zeta[key]
            .as_f64()
            .unwrap_or_else(|| panic!("damping_ratio.{key} is a number: {zeta}"));
        assert!(z > 0.0 && z < 1.0, "damping_ratio.{key} = {z} (the arm overshoots)");
    }
    assert!(v["natural_frequency_rad_per_s"]["predicted"].as_f64().is_some());
    assert_eq!(v["arm"], "right");
    assert_eq!(v["displacements_m"].as_array().map(Vec::len), Some(3));
}

#[test]
fn bad_arguments_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("probe.toml"), SCENARIO).unwrap();
    // every flag value out of range exits 2 (as --help says), its number echoed short: never 300 digits
    let cases: [(&[&str], i32, &str); 7] = [
        (
            &["probe.toml", "--arm", "right", "--force", "1e300,0,0"],
            2,
            "--force 1e300,0,0: magnitude 1e300 is more than the limit",
        ),
        (
            &["probe.toml", "--arm", "right", "--force", "0,0,1", "--at", "1e300"],
            2,
            "--at 1e300 s: must be a time from 0",
        ),
        (
            &["probe.toml", "--arm", "left", "--force", "0,0,1"],
            2,
            "--arm left: the scenario has no such arm (it has `right`)",
        ),
        (
            &["probe.toml", "--arm", "right", "--force", "0,0,0"],
            2,
            "--force 0,0,0: must not be zero",
        ),
        (
            &["probe.toml", "--arm", "right", "--force", "nan,0,1"],
            2,
            "not a finite number",
        ),
        (
            &["probe.toml", "--arm", "right", "--force", "1,2"],
            2,
            "expected three comma-separated numbers",
        ),
        (
            &["probe.toml", "--arm", "right", "--force", "0,0,1", "--at", "9"],
            2,
            "--at 9 s",
        ),
    ];
    for (args, code, message) in cases {
        let o = probe(dir.path(), args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: `{message}` in {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.len() < 400, "a short message: {err}");
    }
}

#[test]
fn a_diverging_probe_exits_3() {
    let dir = tempfile::tempdir().expect("temp dir");
    // a joint spring far too stiff for the 1 ms Euler step: the arm blows up while settling
    let text = SCENARIO.replace("stiffness = 20.0", "stiffness = 1e12");
    std::fs::write(dir.path().join("blow.toml"), text).unwrap();
    let o = probe(dir.path(), &["blow.toml", "--arm", "right", "--force", "0,0,1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("diverged"), "{err}");
}
