//! `impedance-lab run` writes what the issue specifies: trajectory.csv with exactly the named columns in order and
//! full-precision floats, summary.json with the run's numbers (and the divergence when there is one, keeping the
//! rows up to it), and PNG plots; bad input ends the command with a message naming file and field.

use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impedance-lab-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(args)
        .output()
        .expect("run the binary")
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("header").split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("not a float: {v}")))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn fig6_writes_every_kind_of_column_plots_and_summary() {
    let out = temp_dir("fig6");
    let o = run_cli(&["run", "fig6", "--out", out.to_str().expect("utf-8"), "--every", "50"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("trajectory.csv"));
    // the first columns: t, then q./dq. per joint in model order
    assert_eq!(
        &header[..5],
        &["t", "q.head_pan", "dq.head_pan", "q.right_s0", "dq.right_s0"]
    );
    for needed in [
        "tau.right_s0",
        "q0.right_s0",
        "tau.left_w2",
        "q0.left_w2",
        "p.right_ee.x",
        "p0.right_ee.z",
        "det_lambda_inv.right_ee",
        "ori_err.left_ee",
        "tau_term.right.joint.right_s0",
        "tau_term.left.position.left_w2",
        "tau_term.left.orientation.left_e1",
    ] {
        assert!(header.iter().any(|h| h == needed), "missing column {needed}");
    }
    // tau.<joint> comes right before q0.<joint>
    let i = header.iter().position(|h| h == "tau.right_e0").expect("tau");
    assert_eq!(header[i + 1], "q0.right_e0");
    // 10 s at one row per 50 steps, plus the final state
    assert_eq!(rows.len(), 201);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let t = header.iter().position(|h| h == "t").expect("t");
    assert!((rows[1][t] - 0.05).abs() < 1e-9 && (rows[200][t] - 10.0).abs() < 1e-9);
    // the applied torque is the sum of the terms
    let tau = header.iter().position(|h| h == "tau.right_w1").expect("tau");
    let terms: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("tau_term.right.") && h.ends_with(".right_w1"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(terms.len(), 3);
    for r in &rows {
        let sum: f64 = terms.iter().map(|&i| r[i]).sum();
        assert!(
            (r[tau] - sum).abs() <= 1e-12 * sum.abs().max(1.0),
            "τ {} vs Σ terms {sum}",
            r[tau]
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(summary["completed"], true);
    assert!(
        summary["arms"]["right"]["orientation_error"]["mean"]
            .as_f64()
            .expect("mean")
            > 0.0
    );
    assert!(
        summary["arms"]["left"]["task_error"]["max"].as_f64().expect("max") > 0.1,
        "fig6 as printed stays off the square"
    );
    for png in [
        "joints_right.png",
        "task_left_yz.png",
        "task_right_time.png",
        "orientation_left.png",
        "det_lambda_inv.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap_or_else(|_| panic!("{png}"));
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
            "{png}: {} bytes",
            bytes.len()
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_diverging_run_keeps_its_rows_and_says_when() {
    let out = temp_dir("fig7osc");
    let o = run_cli(&["run", "fig7_osc", "--out", out.to_str().expect("utf-8")]);
    assert_eq!(
        o.status.code(),
        Some(impedance_lab::cli::EXIT_DIVERGED.into()),
        "a divergence has its own exit code: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("DIVERGED at t = 1.8"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    let when = summary["unstable"]["time_s"].as_f64().expect("time");
    assert_eq!(summary["completed"], false);
    assert!(summary["unstable"]["term"].as_str().expect("term").ends_with(".osc"));
    let (_, rows) = read_csv(&out.join("trajectory.csv"));
    assert_eq!(
        rows.len(),
        (when / 0.01).floor() as usize + 1,
        "rows every 10 ms up to {when} s"
    );
    assert!(
        rows.iter().flatten().all(|v| v.is_finite()),
        "no row after the divergence"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_scenarios_fail_with_file_and_field() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "name = \"x\"\nduration = -1.0\n[arms.right]\ninitial_q = [0, 0, 0, 0, 0, 0, 0]\n",
    )
    .expect("write");
    let o = run_cli(&[
        "run",
        file.to_str().expect("utf-8"),
        "--out",
        dir.join("out").to_str().expect("utf-8"),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("bad.toml") && stderr.contains("duration"), "{stderr}");
    let o = run_cli(&["run", "fig99", "--out", dir.join("out").to_str().expect("utf-8")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a preset"));
    let _ = std::fs::remove_dir_all(&dir);
}

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");

#[test]
fn figures_runs_every_preset_and_writes_an_index() {
    let out = temp_dir("figures");
    let o = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["figures", "--out", out.to_str().expect("utf-8"), "--every", "100"])
        .env("IMPEDANCE_LAB_ROBOTS", MENAGERIE)
        .env("IMPEDANCE_LAB_ROBOTS_URL", "http://127.0.0.1:9/")
        .output()
        .expect("run the binary");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let index = std::fs::read_to_string(out.join("index.md")).expect("index");
    let robots_at = index.find("\n# Robot presets\n").expect("a robots heading");
    for (file, _) in impedance_lab::scenario::PRESETS {
        let name = file.trim_end_matches(".toml");
        let at = index
            .find(&format!("## {name}\n"))
            .unwrap_or_else(|| panic!("index lacks {name}"));
        assert!(at < robots_at, "{name} is before the robots heading");
        assert!(out.join(name).join("summary.json").is_file());
        assert!(index.contains(&format!("]({name}/det_lambda_inv.png)")));
    }
    for (file, _) in impedance_lab::scenario::ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        let at = index
            .find(&format!("## {name}\n"))
            .unwrap_or_else(|| panic!("index lacks {name}"));
        assert!(at > robots_at, "{name} is under the robots heading");
        assert!(out.join(name).join("summary.json").is_file(), "{name}");
        assert!(index.contains(&format!("]({name}/det_lambda_inv.png)")), "{name}");
    }
    assert!(index.contains("**Diverged**"), "fig7_osc's divergence is in the index");
    assert!(!index.contains("**Not run**"), "every robot was found");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn figures_offline_without_robots_runs_baxter_and_lists_the_robot_presets_as_not_run() {
    let out = temp_dir("figures-offline");
    let empty = temp_dir("figures-offline-robots");
    std::fs::create_dir_all(&empty).expect("dir");
    let run = |offline: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_impedance-lab"));
        c.args(["figures", "--out", out.to_str().expect("utf-8"), "--every", "1000"])
            .args(["--robots", empty.to_str().expect("utf-8")])
            .env_remove("IMPEDANCE_LAB_ROBOTS")
            .env("XDG_CACHE_HOME", &empty)
            .env("HOME", &empty)
            .env("IMPEDANCE_LAB_ROBOTS_URL", "http://127.0.0.1:9/");
        if offline {
            c.arg("--offline");
        }
        c.output().expect("run the binary")
    };
    // without --offline a robot that cannot be obtained is an error, after the rest is written
    let o = run(false);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("robot presets not run") && stderr.contains("panda"),
        "{stderr}"
    );
    assert!(out.join("index.md").is_file());
    let o = run(true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let index = std::fs::read_to_string(out.join("index.md")).expect("index");
    assert!(index.contains("## fig3\n") && out.join("fig3").join("summary.json").is_file());
    for (file, _) in impedance_lab::scenario::ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        let at = index
            .find(&format!("## {name}\n"))
            .unwrap_or_else(|| panic!("index lacks {name}"));
        let section = &index[at..];
        let section = &section[..section[3..].find("\n## ").map_or(section.len(), |e| e + 3)];
        assert!(section.contains("**Not run**: robot `"), "{name}: {section}");
        assert!(!out.join(name).exists(), "{name} was not run");
    }
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&empty);
}

/// A model with sensors records one column per computed sensor value, named `sensor.<name>` (dim 1) or
/// `sensor.<name>.<k>`, holding `sensordata`; a sensor this engine does not compute has none.
#[test]
fn sensor_columns_record_sensordata() {
    use impedance_lab::scenario::Scenario;
    use impedance_lab::simulation::{Column, Recorder, SensorId, Simulation};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sensors");
    let toml = "name = \"sensors\"\nmodel = \"sensors.xml\"\nduration = 0.01\n\
                [arms.arm]\njoints = [\"shoulder\", \"elbow\"]\nsite = \"palm\"\n\
                [[arms.arm.terms]]\nkind = \"gravity\"\n";
    let scenario = Scenario::from_toml(toml, "sensors.toml").expect("scenario parses");
    let mut sim = Simulation::new(scenario, "sensors.toml", &dir).expect("builds");
    let (recorder, _) = sim.run(1, |_| {});
    let names = &recorder.columns;
    for needed in [
        "sensor.crate_touch",
        "sensor.elbow_force.0",
        "sensor.elbow_force.2",
        "sensor.hand_quat.3",
        "sensor.shoulder_pos",
        "sensor.elbow_frc",
    ] {
        assert!(names.iter().any(|h| h == needed), "missing column {needed}: {names:?}");
    }
    assert!(!names.iter().any(|h| h.starts_with("sensor.ball_crate")), "{names:?}");
    let model = &sim.engine.model;
    let s = model.sensor_id("palm_in_arm").expect("sensor");
    let column = Column::Sensor {
        sensor: SensorId(s),
        k: 2,
    };
    assert_eq!(Recorder::name_of(&sim, column), "sensor.palm_in_arm.2");
    assert_eq!(
        recorder.values(column).expect("column").len(),
        recorder.rows(),
        "one value per row"
    );
    // position sensors are those of the row's state: the shoulder's is q, the elbow's q clamped to its cutoff
    let shoulder = recorder.column("sensor.shoulder_pos").expect("column");
    assert_eq!(shoulder, recorder.column("q.shoulder").expect("column"));
    let elbow = recorder.column("sensor.elbow_pos").expect("column");
    let q = recorder.column("q.elbow").expect("column");
    assert_eq!(elbow.len(), q.len());
    for (e, q) in elbow.iter().zip(&q) {
        assert_eq!(*e, q.clamp(-1.0, 1.0), "the elbow sensor is q clamped to its cutoff");
    }
}
