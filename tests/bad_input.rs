//! No input can hurt a run, its files or the machine: each class of bad input found against the release binary
//! (issue 10) is refused with a clear message naming the file, field or flag and the limit — never a hang, a
//! panic, unbounded memory or disk, a path outside the output directory, or a silently wrong result.
//!
//! | class                | test                                   |
//! | -------------------- | -------------------------------------- |
//! | unbounded work       | `unbounded_work_is_refused_before_it_starts`, `long_runs_stream_their_rows` |
//! | unbounded reads      | `unbounded_reads_are_refused_by_kind_and_size` |
//! | nonsense accepted    | `a_site_off_the_arm_is_refused_naming_its_chain` |
//! | paths from data      | `names_never_become_paths_and_are_printed_escaped` |
//! | output integrity     | `output_is_checked_first_written_whole_and_owned_by_one_run`, `only_this_runs_files_remain` |
//! | render / frames      | `render_flags_are_checked_before_rendering` |
//! | unclear messages     | `messages_name_the_field_and_read_well`, `the_last_state_is_always_recorded` |
//! | exit codes           | `exit_codes_tell_completed_error_usage_and_diverged` |
//! | the embedded model   | `commands_default_to_the_embedded_model` |
//! | numbers for people   | `numbers_from_input_are_printed_short` |
//! | flags never ignored  | `flags_are_never_ignored_or_misread` |

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impedance-lab-bad-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn cli(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(args)
        .current_dir(cwd)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run the binary")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The command failed with exit code 1 and its stderr contains every piece.
fn assert_error(o: &Output, pieces: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "exit code; stderr: {e}");
    for p in pieces {
        assert!(e.contains(p), "stderr lacks `{p}`:\n{e}");
    }
    assert!(e.lines().count() <= 3, "one short message, no backtrace:\n{e}");
}

const ARM: &str = "[arms.right]\ninitial_q = [0, -0.55, 0, 0.75, 0, 1.26, 0]\n";

fn scenario(dir: &Path, file: &str, head: &str, rest: &str) -> String {
    let path = dir.join(file);
    std::fs::write(&path, format!("{head}\n{ARM}{rest}")).expect("write scenario");
    file.to_string()
}

#[test]
fn unbounded_work_is_refused_before_it_starts() {
    let dir = temp_dir("work");
    let f = scenario(&dir, "long.toml", "name = \"long\"\nduration = 1e9", "");
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &[
            "long.toml: duration: 1e9 s",
            "1000000000000 steps, more than the limit of 20000000 steps",
            "--max-steps",
        ],
    );
    let f = scenario(&dir, "huge.toml", "name = \"huge\"\nduration = 1e300", "");
    assert_error(&cli(&["run", &f, "--out", "o"], &dir), &["duration: 1e300 s"]);
    // a tiny model timestep is as much work
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml"))
        .expect("baxter.xml")
        .replace("timestep=\"0.001\"", "timestep=\"1e-300\"");
    assert!(xml.contains("1e-300"));
    std::fs::write(dir.join("tiny.xml"), xml).expect("tiny.xml");
    let f = scenario(
        &dir,
        "tiny.toml",
        "name = \"tiny\"\nmodel = \"tiny.xml\"\nduration = 1",
        "",
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["tiny.toml: duration: 1 s at the model's timestep of 1e-300 s is 1.000e300 steps, more than the limit"],
    );
    // a run shorter than one timestep
    let f = scenario(&dir, "short.toml", "name = \"short\"\nduration = 1e-5", "");
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["duration: 1e-5 s is shorter than one timestep of the model (0.001 s)"],
    );
    // the recorded size: every step of a long run
    let f = scenario(&dir, "rows.toml", "name = \"rows\"\nduration = 10000", "");
    assert_error(
        &cli(&["run", &f, "--out", "o", "--every", "1"], &dir),
        &["more than the limit of 100000000 recorded values", "--max-values"],
    );
    // the limits are the user's to raise
    assert_error(
        &cli(&["run", &f, "--out", "o", "--every", "1", "--max-steps", "100"], &dir),
        &["more than the limit of 100 steps per run"],
    );
    assert!(!dir.join("o").exists(), "nothing ran, nothing was written");
}

#[test]
fn long_runs_stream_their_rows() {
    // 60 s at every step: 60,001 rows stream into the CSV while the plots keep at most MAX_PLOT_ROWS
    let dir = temp_dir("stream");
    let f = scenario(&dir, "s.toml", "name = \"s\"\nduration = 60", "");
    let o = cli(&["run", &f, "--out", "o", "--every", "1"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("o/trajectory.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 60_001);
    let last_t: f64 = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .expect("t");
    assert!((last_t - 60.0).abs() < 1e-9, "{last_t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unbounded_reads_are_refused_by_kind_and_size() {
    let dir = temp_dir("reads");
    assert_error(
        &cli(&["run", "/dev/zero", "--out", "o"], &dir),
        &["/dev/zero: not a regular file (a scenario file is read only from a regular file)"],
    );
    assert_error(
        &cli(&["info", "/dev/zero"], &dir),
        &["/dev/zero: not a regular file (a MJCF model file"],
    );
    let f = scenario(
        &dir,
        "zero.toml",
        "name = \"z\"\nmodel = \"/dev/zero\"\nduration = 1",
        "",
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["zero.toml: model: /dev/zero: not a regular file"],
    );
    // a scenario past 1 MiB (e.g. a 20-million-element array) is refused from its size, before reading
    let mut big = String::from("name = \"big\"\nduration = 1\nx = [");
    big.push_str(&"0,".repeat(600_000));
    big.push_str("0]\n");
    let size = big.len();
    std::fs::write(dir.join("big.toml"), big).expect("big");
    assert_error(
        &cli(&["run", "big.toml", "--out", "o"], &dir),
        &[&format!(
            "big.toml: {size} bytes is more than a scenario file may have (1048576 bytes)"
        )],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_site_off_the_arm_is_refused_naming_its_chain() {
    let dir = temp_dir("site");
    // listed joints and a site they do not move
    let joints =
        "joints = [\"right_s0\", \"right_s1\", \"right_e0\", \"right_e1\", \"right_w0\", \"right_w1\", \"right_w2\"]\n";
    let f = scenario(
        &dir,
        "other.toml",
        "name = \"o\"\nduration = 1",
        &format!("{joints}site = \"left_ee\"\n"),
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &[
            "other.toml: arms.right",
            "site `left_ee` is on body `left_gripper_base`, which the arm's joints do not move",
            "`left_s0` … `left_w2`",
        ],
    );
    // without a list the arm is the chain that moves its site; a site on no chain: one added to the world body
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml"))
        .expect("baxter.xml")
        .replacen(
            "<worldbody>",
            "<worldbody>\n    <site name=\"world_site\" pos=\"1 0 0\"/>",
            1,
        );
    std::fs::write(dir.join("world_site.xml"), xml).expect("xml");
    let f = scenario(
        &dir,
        "none.toml",
        "name = \"n\"\nmodel = \"world_site.xml\"\nduration = 1",
        "site = \"world_site\"\n",
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &[
            "none.toml: arms.right",
            "no hinge or slide joint moves site `world_site`",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn names_never_become_paths_and_are_printed_escaped() {
    let dir = temp_dir("names");
    std::fs::create_dir_all(dir.join("work")).expect("work");
    let f = scenario(&dir, "esc.toml", "name = \"../../x\\u001b[31m\"\nduration = 0.01", "");
    // no display: the app runs the scenario headless into impedance-lab-out/<safe name>/
    let o = cli(&["app", &format!("../{f}")], &dir.join("work"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("work/impedance-lab-out/_._.._x__31m/trajectory.csv").is_file());
    assert!(!dir.join("x\u{1b}[31m").exists() && !dir.parent().expect("tmp").join("x\u{1b}[31m").exists());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("../../x\\u{1b}[31m: completed 0.010 s"), "{out}");
    assert!(
        !out.contains('\u{1b}') && !stderr(&o).contains('\u{1b}'),
        "no raw escape reaches the terminal"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_is_checked_first_written_whole_and_owned_by_one_run() {
    let dir = temp_dir("integrity");
    std::fs::write(dir.join("a-file"), "x").expect("file");
    // an unwritable --out is found before simulating
    let f = scenario(&dir, "s.toml", "name = \"s\"\nduration = 1", "");
    assert_error(
        &cli(&["run", &f, "--out", "a-file/out"], &dir),
        &["a-file/out: cannot write"],
    );
    // while one run holds the directory, another fails at once
    let held = impedance_lab::output::OutputDir::open(&dir.join("busy")).expect("lock");
    assert_error(
        &cli(&["run", &f, "--out", "busy"], &dir),
        &["busy: another impedance-lab run is writing into this directory"],
    );
    drop(held);
    let o = cli(&["run", &f, "--out", "busy"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let complete = std::fs::read(dir.join("busy/trajectory.csv")).expect("csv");
    // a run killed mid-write leaves the complete file of the last run, never a truncated one
    let long = scenario(&dir, "long.toml", "name = \"long\"\nduration = 1000", "");
    let mut child = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["run", &long, "--out", "busy", "--every", "1"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn");
    let partial = dir.join("busy/.partial-trajectory.csv");
    for _ in 0..600 {
        if partial.metadata().is_ok_and(|m| m.len() > 0) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(partial.is_file(), "rows stream into a temporary file");
    child.kill().expect("kill");
    child.wait().expect("wait");
    assert_eq!(std::fs::read(dir.join("busy/trajectory.csv")).expect("csv"), complete);
    // the next run removes what the killed one left
    let o = cli(&["run", &f, "--out", "busy"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!partial.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn only_this_runs_files_remain() {
    let dir = temp_dir("stale");
    // fig6 has orientation terms (orientation_*.png); fig3 does not
    let o = cli(&["run", "fig6", "--out", "o", "--every", "100"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("o/orientation_left.png").is_file());
    std::fs::write(dir.join("o/notes.txt"), "mine").expect("user file");
    let o = cli(&["run", "fig3", "--out", "o", "--every", "100"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join("o/orientation_left.png").exists(), "fig6's plot is gone");
    assert!(dir.join("o/notes.txt").is_file(), "files no run wrote are left alone");
    let manifest = std::fs::read_to_string(dir.join("o/manifest.txt")).expect("manifest");
    let mut listed: Vec<&str> = manifest.lines().collect();
    listed.sort();
    let mut present: Vec<String> = std::fs::read_dir(dir.join("o"))
        .expect("dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.') && n != "notes.txt" && n != "manifest.txt")
        .collect();
    present.sort();
    assert_eq!(listed, present);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_flags_are_checked_before_rendering() {
    let dir = temp_dir("render");
    let usage = |args: &[&str], piece: &str| {
        let o = cli(args, &dir);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(piece), "{}", stderr(&o));
    };
    usage(
        &["render", "fig3", "--t=-1", "--out", "f.png"],
        "must be a finite time ≥ 0 s",
    );
    usage(
        &["render", "fig3", "--t", "NaN", "--out", "f.png"],
        "must be a finite time",
    );
    usage(
        &["render", "fig3", "--t", "inf", "--out", "f.png"],
        "must be a finite time",
    );
    usage(
        &["render", "fig3", "--size", "16384x16384", "--out", "f.png"],
        "from 1 to 8192",
    );
    usage(
        &["render", "fig3", "--size", "8192x8192", "--out", "f.png"],
        "more than 16777216 pixels",
    );
    usage(
        &["render", "fig3", "--frames", "fr", "--fps", "0"],
        "positive number of frames per second",
    );
    usage(
        &["render", "fig3", "--frames", "fr", "--fps", "1e9"],
        "--fps 1e9 is more frames per second than the model has steps (1000 per second)",
    );
    usage(
        &["render", "fig3", "--frames", "fr", "--until", "1e9"],
        "--until 1e9 s is beyond the scenario's duration of 4 s",
    );
    usage(
        &["render", "fig3", "--t", "7", "--out", "f.png"],
        "--t 7 s is beyond the scenario's duration of 4 s",
    );
    let f = scenario(&dir, "long.toml", "name = \"long\"\nduration = 1000", "");
    usage(
        &["render", &f, "--frames", "fr", "--fps", "1000"],
        "1000001 frames, more than the limit of 100000",
    );
    assert!(!dir.join("f.png").exists() && !dir.join("fr").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn messages_name_the_field_and_read_well() {
    let dir = temp_dir("messages");
    let term = |body: &str| format!("[[arms.right.terms]]\n{body}\n");
    let f = scenario(
        &dir,
        "gain.toml",
        "name = \"g\"\nduration = 1",
        &term("kind = \"joint\"\nstiffness = \"abc\"\ndamping = 1\ntarget = { kind = \"initial\" }"),
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &[
            "gain.toml: line 7, column 13: arms.right.terms[0].stiffness: invalid type: string \"abc\"",
            "expected a number (k·I), a list of numbers (the diagonal) or a list of rows",
        ],
    );
    let f = scenario(
        &dir,
        "poly.toml",
        "name = \"p\"\nduration = 1",
        &term(
            "kind = \"position\"\nstiffness = 100\ndamping = 10\ntarget = { kind = \"polygon\", vertices = [[0.5, 0, 1], [0.5, 0.1]], t0 = 0, edge_duration = 1 }",
        ),
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["poly.toml: arms.right.terms[0].target.vertices[1]: needs 3 values, got 2"],
    );
    let f = scenario(
        &dir,
        "foreign.toml",
        "name = \"c\"\nduration = 1",
        &term(
            "kind = \"position\"\nstiffness = 100\ndamping = 10\ntarget = { kind = \"circle\", center = [0.5, 0, 1], radius = 0.1, omega = 1, vertices = [] }",
        ),
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &[
            "arms.right.terms[0].target.vertices: not a field of a `circle` target (it takes center, radius, omega, phase)",
        ],
    );
    let f = scenario(
        &dir,
        "si.toml",
        "name = \"si\"\nduration = 1\nsample_interval = 0.0015",
        "",
    );
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["sample_interval: 0.0015 s is not a whole number of the model's timesteps (0.001 s)"],
    );
    let f = scenario(&dir, "neg.toml", "name = \"n\"\nduration = -1e300", "");
    assert_error(
        &cli(&["run", &f, "--out", "o"], &dir),
        &["duration: must be a positive number of seconds, got -1e300"],
    );
    // RUST_BACKTRACE in the environment prints no backtrace under a user error; each cause once
    let o = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["run", "no/such.toml", "--out", "o"])
        .current_dir(&dir)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run");
    assert_error(
        &o,
        &["error: no/such.toml: no such scenario file, and not a preset (fig2"],
    );
    assert!(!stderr(&o).contains("backtrace"), "{}", stderr(&o));
    let f = scenario(
        &dir,
        "e.toml",
        "name = \"e\"\nmodel = \"missing.xml\"\nduration = 1",
        "",
    );
    let o = cli(&["run", &f, "--out", "o"], &dir);
    assert_error(&o, &["missing.xml: cannot read the file: No such file or directory"]);
    assert_eq!(stderr(&o).matches("No such file").count(), 1, "{}", stderr(&o));
    let o = cli(&["run", &f, "--out", "o", "--every", "0"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("0 is not in 1..="),
        "--every 0 is refused: {}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_last_state_is_always_recorded() {
    let dir = temp_dir("last");
    let f = scenario(&dir, "s.toml", "name = \"s\"\nduration = 1", "");
    // 1000 steps, a row every 7: rows at 0, 7, …, 994, then the final state at 1 s
    let o = cli(&["run", &f, "--out", "o", "--every", "7"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("s: completed 1.000 s (1000 steps)"));
    let csv = std::fs::read_to_string(dir.join("o/trajectory.csv")).expect("csv");
    let t: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().expect("t").parse().expect("float"))
        .collect();
    assert_eq!(t.len(), 1000 / 7 + 1 + 1);
    assert!(
        (t[t.len() - 2] - 0.994).abs() < 1e-9 && (t[t.len() - 1] - 1.0).abs() < 1e-9,
        "{:?}",
        &t[t.len() - 2..]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exit_codes_tell_completed_error_usage_and_diverged() {
    let dir = temp_dir("exit");
    let help = cli(&["--help"], &dir);
    let text = String::from_utf8_lossy(&help.stdout);
    for line in [
        "0  completed",
        "1  error",
        "2  usage error",
        "3  the simulation diverged",
    ] {
        assert!(text.contains(line), "--help lists `{line}`:\n{text}");
    }
    let f = scenario(
        &dir,
        "blow.toml",
        "name = \"blow\"\nduration = 1",
        "[[arms.right.terms]]\nkind = \"joint\"\nstiffness = 1e12\ndamping = 1\ntarget = { kind = \"constant\", q = [1, 0, 0, 0, 0, 0, 0] }\n",
    );
    let o = cli(&["run", &f, "--out", "o"], &dir);
    assert_eq!(o.status.code(), Some(3), "diverged: {}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("blow: DIVERGED at t = "));
    assert!(
        dir.join("o/trajectory.csv").is_file() && dir.join("o/summary.json").is_file(),
        "data kept"
    );
    assert_eq!(cli(&["run", "fig99", "--out", "o"], &dir).status.code(), Some(1));
    assert_eq!(cli(&["run", "fig3", "--bogus"], &dir).status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn commands_default_to_the_embedded_model() {
    // run outside the repository: no assets/ next to the working directory
    let dir = temp_dir("embedded");
    let o = cli(&["info"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("nq = "));
    let o = cli(&["bench", "--steps", "200", "--rounds", "1"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("steps/s"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every line of `text` is short: no number is printed with its 300 digits.
fn assert_short_lines(what: &str, text: &str) {
    for line in text.lines() {
        assert!(
            line.chars().count() < 400,
            "{what}: a line of {} characters:\n{line}",
            line.len()
        );
        assert!(
            !line.contains("0000000000000000000000000"),
            "{what}: a number in full:\n{line}"
        );
    }
}

#[test]
fn numbers_from_input_are_printed_short() {
    let dir = temp_dir("numbers");
    std::fs::write(
        dir.join("heavy.xml"),
        r#"<mujoco model="heavy"><worldbody><body name="b"><joint name="j"/>
           <inertial pos="0 0 0" mass="1e308" diaginertia="1 1 1"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let o = cli(&["info", "heavy.xml"], &dir);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_short_lines("info", &out);
    assert!(out.contains("mass 1.000000e308 kg"), "{out}");
    // a diverged run's largest torque
    let f = scenario(
        &dir,
        "blow.toml",
        "name = \"blow\"\nduration = 1",
        "[[arms.right.terms]]\nkind = \"joint\"\nstiffness = 1e12\ndamping = 1\ntarget = { kind = \"constant\", q = [1, 0, 0, 0, 0, 0, 0] }\n",
    );
    let o = cli(&["run", &f, "--out", "o"], &dir);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_short_lines("run", &String::from_utf8_lossy(&o.stdout));
    assert_short_lines("run", &stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn flags_are_never_ignored_or_misread() {
    let dir = temp_dir("flags");
    std::fs::write(dir.join("plain.txt"), "not a directory").unwrap();
    // --robots names a directory: a file is refused (exit 2), not ignored
    for args in [
        &["figures", "--out", "f", "--robots", "plain.txt"][..],
        &["render", "--robot", "panda", "--robots", "plain.txt", "--out", "p.png"][..],
        &["app", "fig3", "--robots", "plain.txt"][..],
    ] {
        let o = cli(args, &dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("plain.txt: not a directory"), "{}", stderr(&o));
    }
    // so is IMPEDANCE_LAB_ROBOTS naming a file, when a robot is looked for
    let o = Command::new(env!("CARGO_BIN_EXE_impedance-lab"))
        .args(["run", "panda_playground", "--out", "o"])
        .current_dir(&dir)
        .env("IMPEDANCE_LAB_ROBOTS", "plain.txt")
        .output()
        .expect("run the binary");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("IMPEDANCE_LAB_ROBOTS = plain.txt: not a directory"),
        "{}",
        stderr(&o)
    );
    // the frame is a PNG: a .jpg name is refused rather than filled with PNG bytes
    let o = cli(&["render", "fig3", "--out", "f.jpg"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`.jpg` is not written"), "{}", stderr(&o));
    assert!(!dir.join("f.jpg").exists());
    // a symlink loop is reported as what it is, not as "no such file"
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("loop_b.toml", dir.join("loop_a.toml")).unwrap();
        std::os::unix::fs::symlink("loop_a.toml", dir.join("loop_b.toml")).unwrap();
        let o = cli(&["run", "loop_a.toml", "--out", "o"], &dir);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("loop_a.toml") && !e.contains("no such scenario file"), "{e}");
        assert!(e.to_lowercase().contains("symbolic links"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
