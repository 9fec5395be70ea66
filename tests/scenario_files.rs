//! Scenario files: every preset parses and passes its checks; each kind of bad input is refused with an error
//! naming the file, the field and the value (never a panic, never a silently different experiment).

use impedance_lab::scenario::{Gain, PRESETS, PointTarget, Scenario, ScenarioError, TermSpec};

#[test]
fn every_preset_parses_and_is_also_on_disk() {
    assert_eq!(PRESETS.len(), 11, "the report's ten and fig8_null_space");
    for (file, text) in PRESETS {
        let s = Scenario::from_toml(text, file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(format!("{}.toml", s.name), *file);
        assert_eq!(s.arms.len(), 2, "{file}: both arms");
        // the embedded copy is the file in assets/scenarios (the binary carries them for the browser build)
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenarios")
            .join(file);
        assert_eq!(Scenario::from_file(&path).expect("on disk"), s);
    }
    assert!(Scenario::preset("fig3").is_some() && Scenario::preset("fig3.toml").is_some());
    assert!(Scenario::preset("fig99").is_none());
}

#[test]
fn presets_carry_the_reports_gains() {
    let gain = |s: &Scenario, arm: &str, i: usize| match &s.arms[arm].terms[i] {
        TermSpec::Joint { stiffness, damping, .. }
        | TermSpec::Position { stiffness, damping, .. }
        | TermSpec::Osc { stiffness, damping, .. } => (stiffness.clone(), damping.clone()),
        TermSpec::Orientation { stiffness, damping, .. } => (Gain::Scalar(*stiffness), Gain::Scalar(*damping)),
        TermSpec::Gravity { .. } => panic!("the report's presets have no gravity term"),
    };
    let fig3 = Scenario::preset("fig3").expect("fig3");
    assert_eq!(gain(&fig3, "right", 0), (Gain::Scalar(500.0), Gain::Scalar(10.0)));
    let fig6 = Scenario::preset("fig6").expect("fig6");
    let swapped = Scenario::preset("fig6_swapped").expect("fig6_swapped");
    assert_eq!(gain(&fig6, "left", 0).0, Gain::Scalar(200.0));
    assert_eq!(gain(&swapped, "left", 0).0, Gain::Scalar(5.0));
    assert_eq!(gain(&swapped, "left", 1).0, Gain::Scalar(200.0));
    // the left circle is the mirror image of the right one
    let circle = |arm: &str| match &fig3.arms[arm].terms[0] {
        TermSpec::Position {
            target: PointTarget::Circle {
                center, omega, phase, ..
            },
            ..
        } => (*center, *omega, *phase),
        other => panic!("{other:?}"),
    };
    let ((cr, wr, pr), (cl, wl, pl)) = (circle("right"), circle("left"));
    assert_eq!((cr[1], cl[1]), (-0.30, 0.30));
    for t in [0.0, 0.3, 1.1] {
        let y_r = cr[1] + 0.1 * (wr * t + pr).cos();
        let y_l = cl[1] + 0.1 * (wl * t + pl).cos();
        let z_r = cr[2] + 0.1 * (wr * t + pr).sin();
        let z_l = cl[2] + 0.1 * (wl * t + pl).sin();
        assert!(
            (y_r + y_l).abs() < 1e-12 && (z_r - z_l).abs() < 1e-12,
            "mirror at t = {t}"
        );
    }
}

fn error_of(text: &str) -> String {
    match Scenario::from_toml(text, "bad.toml") {
        Ok(s) => panic!("accepted: {s:?}"),
        Err(e) => {
            assert!(matches!(e, ScenarioError::Parse { .. } | ScenarioError::Invalid { .. }));
            e.to_string()
        }
    }
}

const GOOD: &str = r#"
name = "t"
duration = 1.0
[arms.right]
initial_q = [0, 0, 0, 0, 0, 0, 0]
[[arms.right.terms]]
kind = "joint"
stiffness = 5.0
damping = 1.0
target = { kind = "initial" }
"#;

#[test]
fn the_template_is_good() {
    Scenario::from_toml(GOOD, "good.toml").expect("template parses");
}

#[test]
fn bad_inputs_name_file_field_and_value() {
    let cases: &[(&str, &str, &[&str])] = &[
        ("duration = 1.0", "duration = -2.0", &["bad.toml", "duration", "-2"]),
        ("duration = 1.0", "duration = 0.0", &["duration", "positive"]),
        (
            "duration = 1.0",
            "duration = 1.0\nsample_interval = 0.0",
            &["sample_interval"],
        ),
        ("name = \"t\"", "name = \"t\"\ncolour = 3", &["unknown field", "colour"]),
        (
            "initial_q = [0, 0, 0, 0, 0, 0, 0]",
            "joints = [\"a\", \"b\"]\ninitial_q = [0, 0, 0]",
            &["arms.right.initial_q", "2 values", "got 3"],
        ),
        (
            "initial_q = [0, 0, 0, 0, 0, 0, 0]",
            "initial_q = [0, 0, 0, 0, 0, 0, 0]\nkeyframe = \"home\"",
            &["arms.right.keyframe", "not both"],
        ),
        (
            "initial_q = [0, 0, 0, 0, 0, 0, 0]",
            "initial_q = [0, 0, 0, 0, 0, 0, 0]\nsite = \"s\"\nbody = \"b\"",
            &["arms.right.body", "not both"],
        ),
        (
            "duration = 1.0",
            "duration = 1.0\ntimestep = 0.0",
            &["timestep", "positive"],
        ),
        (
            "duration = 1.0",
            "duration = 1.0\ncontact_capacity = 0",
            &["contact_capacity", "must be 1 to 4096", "got 0"],
        ),
        (
            "duration = 1.0",
            "duration = 1.0\ncontact_capacity = 5000",
            &["contact_capacity", "got 5000"],
        ),
        (
            "duration = 1.0",
            "duration = 1.0\ncontact_capacity = -3",
            &["contact_capacity"],
        ),
        (
            "initial_q = [0, 0, 0, 0, 0, 0, 0]",
            "initial_q = [0, 0, 0, 0, 0, 0, nan]",
            &["initial_q[6]", "finite"],
        ),
        (
            "stiffness = 5.0",
            "stiffness = -5.0",
            &["arms.right.terms[0].stiffness", "positive definite", "-5"],
        ),
        (
            "stiffness = 5.0",
            "stiffness = [1, 2, 3]",
            &["terms[0].stiffness", "7 values"],
        ),
        (
            "damping = 1.0",
            "damping = [1, 1, 1, 1, 1, 1, -0.5]",
            &["terms[0].damping", "positive definite"],
        ),
        ("kind = \"joint\"", "kind = \"spring\"", &["unknown variant", "spring"]),
        (
            "target = { kind = \"initial\" }",
            "target = { kind = \"initial\" }\nnull_space = 1",
            &["null_space", "expected a boolean"],
        ),
        (
            "kind = \"joint\"\nstiffness = 5.0\ndamping = 1.0\ntarget = { kind = \"initial\" }",
            "kind = \"gravity\"\nnull_space = true",
            &["terms[0].null_space", "not a field of a gravity term"],
        ),
        (
            "target = { kind = \"initial\" }",
            "target = { kind = \"spiral\" }",
            &["terms[0].target.kind", "unknown target kind `spiral`"],
        ),
        (
            "target = { kind = \"initial\" }",
            "target = { kind = \"min_jerk\", end = [0, 0, 0, 0, 0, 0, 0], t0 = 1.0, duration = 0.0 }",
            &["terms[0].target.duration", "positive"],
        ),
        (
            "duration = 1.0",
            "duration = \"long\"",
            &["line 3", "duration", "long", "expected f64"],
        ),
    ];
    for (from, to, needles) in cases {
        assert!(GOOD.contains(from), "template lacks {from}");
        let msg = error_of(&GOOD.replacen(from, to, 1));
        for n in *needles {
            assert!(msg.contains(n), "error for `{to}` lacks `{n}`: {msg}");
        }
    }
}

#[test]
fn arm_names_must_fit_column_names_and_urls() {
    // any name is an arm's name now (the model says which joints it has) …
    Scenario::from_toml(&GOOD.replace("arms.right", "arms.middle"), "good.toml").expect("any arm name");
    // … made of letters, digits, `_` and `-`
    let msg = error_of(&GOOD.replace("arms.right", "arms.\"a.b\""));
    assert!(msg.contains("arms.a.b") && msg.contains("ASCII letters"), "{msg}");
}

#[test]
fn non_symmetric_and_indefinite_full_gains_are_refused() {
    let position = |k: &str| {
        format!(
            "name = \"t\"\nduration = 1.0\n[arms.left]\ninitial_q = [0, 0, 0, 0, 0, 0, 0]\n[[arms.left.terms]]\n\
             kind = \"position\"\nstiffness = {k}\ndamping = 1.0\ntarget = {{ kind = \"initial\" }}\n"
        )
    };
    let msg = error_of(&position("[[1, 2, 0], [0, 1, 0], [0, 0, 1]]"));
    assert!(
        msg.contains("arms.left.terms[0].stiffness") && msg.contains("symmetric"),
        "{msg}"
    );
    let msg = error_of(&position("[[1, 2, 0], [2, 1, 0], [0, 0, 1]]"));
    assert!(msg.contains("positive definite") && msg.contains("-1"), "{msg}");
    Scenario::from_toml(&position("[[2, 1, 0], [1, 2, 0], [0, 0, 1]]"), "ok.toml").expect("SPD full gain");
    let msg = error_of(&position("[[1, 0], [0, 1]]"));
    assert!(msg.contains("3 rows"), "{msg}");
}

#[test]
fn missing_files_are_io_errors() {
    let e = Scenario::from_file(std::path::Path::new("no/such/scenario.toml")).expect_err("missing file");
    assert!(matches!(e, ScenarioError::Io { .. }) && e.to_string().contains("no/such/scenario.toml"));
}
