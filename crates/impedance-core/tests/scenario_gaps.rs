//! Scenario values the runner used to take silently are checked: an `initial_q` outside a limited joint's range
//! warns naming arm, joint and field; absurd or non-finite `initial_q`, `damped_lambda` and body `point` values
//! are refused naming the field.

use impedance_core::scenario::{Scenario, limits};
use impedance_core::simulation::Simulation;
use std::path::Path;

/// Baxter's right arm from Fig. 3's start, under `terms`, with `arm_extra` lines in the arm's table.
fn scenario(initial_q: &str, arm_extra: &str, terms: &str) -> String {
    format!(
        r#"name = "gaps"
model = "baxter"
duration = 0.01
[arms.right]
initial_q = {initial_q}
{arm_extra}
{terms}
"#
    )
}

const FIG3_Q: &str = "[-0.511, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017]";
const POSITION: &str = r#"[[arms.right.terms]]
kind = "position"
stiffness = 500.0
damping = 10.0
target = { kind = "initial" }"#;

fn simulation(text: &str) -> Result<Simulation, String> {
    let s = Scenario::from_toml(text, "gaps.toml").map_err(|e| e.to_string())?;
    Simulation::new(s, "gaps.toml", Path::new(".")).map_err(|e| e.to_string())
}

fn refused(text: &str) -> String {
    match simulation(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn an_initial_q_inside_the_ranges_gives_no_warning() {
    let sim = simulation(&scenario(FIG3_Q, "site = \"right_ee\"", POSITION)).unwrap_or_else(|e| panic!("{e}"));
    assert!(sim.warnings.is_empty(), "{:?}", sim.warnings);
}

#[test]
fn an_initial_q_outside_a_joint_range_warns_naming_arm_joint_and_field() {
    // right_s0's range is [-1.70168, 1.70168] rad; 2.0 is past it, and right_e0 (±3.05418) at -3.1 too
    let q = "[2.0, 0.538, -3.1, 1.609, -0.009, 0.590, -0.017]";
    let sim = simulation(&scenario(q, "site = \"right_ee\"", POSITION)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sim.warnings.len(), 2, "{:?}", sim.warnings);
    let w = &sim.warnings[0];
    assert_eq!(
        (w.file.as_str(), w.field.as_str()),
        ("gaps.toml", "arms.right.initial_q[0]")
    );
    assert!(
        w.message
            .starts_with("joint `right_s0` starts at 2, outside its range [-1.70168, 1.70168]"),
        "{}",
        w.message
    );
    assert_eq!(sim.warnings[1].field, "arms.right.initial_q[2]");
    assert!(
        sim.warnings[1].message.contains("`right_e0` starts at -3.1"),
        "{}",
        sim.warnings[1]
    );
    assert!(
        sim.warnings[0]
            .to_string()
            .starts_with("gaps.toml: warning: arms.right.initial_q[0]: joint")
    );
    // the run starts where it was told
    let model = &sim.engine.model;
    let s0 = model.joint_id("right_s0").expect("Baxter has right_s0");
    assert!((sim.engine.data.qpos[model.joints[s0].qpos_range().start] - 2.0).abs() <= 1e-12);
}

#[test]
fn an_absurd_initial_q_is_refused_naming_the_field() {
    assert_eq!(limits::MAX_INITIAL_Q, 1e3);
    let q = "[1e6, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017]";
    let e = refused(&scenario(q, "site = \"right_ee\"", POSITION));
    assert!(e.contains("gaps.toml") && e.contains("arms.right.initial_q[0]"), "{e}");
    assert!(e.ends_with("must be at most 1000 in magnitude, got 1000000"), "{e}");
    // non-finite values (TOML's nan, inf) are refused too, at any index
    let q = "[-0.511, 0.538, 1.561, 1.609, -0.009, nan, -0.017]";
    let e = refused(&scenario(q, "site = \"right_ee\"", POSITION));
    assert!(e.contains("arms.right.initial_q[5]") && e.contains("finite"), "{e}");
    let q = "[-0.511, 0.538, 1.561, 1.609, -0.009, 0.59, -inf]";
    let e = refused(&scenario(q, "site = \"right_ee\"", POSITION));
    assert!(e.contains("arms.right.initial_q[6]"), "{e}");
    // 1000 rad itself is within the bound (and only warns: it is outside right_s0's range)
    let q = "[1000.0, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017]";
    let sim = simulation(&scenario(q, "site = \"right_ee\"", POSITION)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sim.warnings.len(), 1);
}

fn osc(lambda: &str) -> String {
    format!(
        r#"[[arms.right.terms]]
kind = "osc"
stiffness = 400.0
damping = 40.0
target = {{ kind = "initial" }}
damped_lambda = {lambda}"#
    )
}

#[test]
fn damped_lambda_is_bounded() {
    assert_eq!(limits::MAX_DAMPED_LAMBDA, 1e3);
    for bad in ["1e200", "1001.0", "inf", "nan", "0.0", "-0.1"] {
        let e = refused(&scenario(FIG3_Q, "site = \"right_ee\"", &osc(bad)));
        assert!(
            e.contains("gaps.toml") && e.contains("arms.right.terms[0].damped_lambda"),
            "{bad}: {e}"
        );
    }
    let e = refused(&scenario(FIG3_Q, "site = \"right_ee\"", &osc("1e200")));
    assert!(e.contains("must be at most 1000") && e.contains("got 1e200"), "{e}");
    for good in ["0.1", "1000.0"] {
        let sim = simulation(&scenario(FIG3_Q, "site = \"right_ee\"", &osc(good)));
        assert!(sim.is_ok(), "{good}: {:?}", sim.err());
    }
}

#[test]
fn a_body_point_must_be_finite_and_within_a_kilometre() {
    assert_eq!(limits::MAX_POINT_M, 1e3);
    // an arm `hand` at Baxter's right hand (the arm's end-effector site is added as `hand_ee`)
    let body = |p: &str| {
        scenario(FIG3_Q, &format!("body = \"right_hand\"\npoint = {p}"), POSITION).replace("arms.right", "arms.hand")
    };
    let e = refused(&body("[nan, 0.0, 0.0]"));
    assert!(
        e.contains("gaps.toml") && e.contains("arms.hand.point[0]") && e.contains("finite"),
        "{e}"
    );
    let e = refused(&body("[0.0, 0.0, 2e3]"));
    assert!(
        e.ends_with("arms.hand.point[2]: must be at most 1000 in magnitude, got 2000"),
        "{e}"
    );
    let e = refused(&body("[0.0, -inf, 0.0]"));
    assert!(e.contains("arms.hand.point[1]"), "{e}");
    let sim = simulation(&body("[0.0, 0.0, 0.1]"));
    assert!(sim.is_ok(), "{:?}", sim.err());
}
