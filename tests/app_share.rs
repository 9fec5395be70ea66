//! The URL fragment (the browser's shareable view) round-trips: applying it sets exactly the scenario, switches and gains it names (the rest is the scenario's own), bad keys and refused values are reported and change nothing, and the app writes back the fragment it reads.

use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::control::TermKind;
use impedance_lab::simulation::Simulation;

fn app() -> ImpedanceLabApp {
    ImpedanceLabApp::new(None, Simulation::preset("fig3").expect("fig3 loads"), None)
}

fn position_k_n_per_m(app: &ImpedanceLabApp, arm: usize) -> f64 {
    app.main_sim().arms[arm].controller.gains.position.stiffness[(0, 0)]
}

fn arm_index(app: &ImpedanceLabApp, name: &str) -> usize {
    app.main_sim()
        .arms
        .iter()
        .position(|a| a.name() == name)
        .expect("arm exists")
}

#[test]
fn preset_fragment_is_just_the_scenario() {
    let app = app();
    assert_eq!(app.fragment(), "scenario=fig3");
}

#[test]
fn gains_and_switches_apply_and_round_trip() {
    let mut app = app();
    let problems = app.apply_fragment("#scenario=fig3&right.position.k=300&right.position.b=12.5&left.position.on=0");
    assert!(problems.is_empty(), "{problems:?}");
    let (right, left) = (arm_index(&app, "right"), arm_index(&app, "left"));
    // exact: the value is parsed and written as is (tolerance 0)
    assert_eq!(position_k_n_per_m(&app, right), 300.0);
    let k = &app.main_sim().arms[right].controller.gains.position.stiffness;
    assert_eq!(k[(1, 1)], 300.0);
    assert_eq!(k[(0, 1)], 0.0);
    assert_eq!(
        app.main_sim().arms[right].controller.gains.position.damping[(2, 2)],
        12.5
    );
    // fig3's preset: Kp = 500 I
    assert_eq!(position_k_n_per_m(&app, left), 500.0);
    assert!(!app.main_sim().arms[left].controller.is_enabled(TermKind::Position));
    let written = app.fragment();
    for pair in [
        "scenario=fig3",
        "right.position.k=300",
        "right.position.b=12.5",
        "left.position.on=0",
    ] {
        assert!(written.split('&').any(|p| p == pair), "{pair} missing from {written}");
    }
    // a fragment that no longer names a gain puts the scenario's value back
    assert!(app.apply_fragment("scenario=fig3").is_empty());
    assert_eq!(position_k_n_per_m(&app, right), 500.0);
    assert!(app.main_sim().arms[left].controller.is_enabled(TermKind::Position));
    assert_eq!(app.fragment(), "scenario=fig3");
}

#[test]
fn per_axis_gains_round_trip_as_a_diagonal() {
    let mut app = app();
    assert!(
        app.apply_fragment("scenario=fig3&right.position.k=100,200,400")
            .is_empty()
    );
    let right = arm_index(&app, "right");
    let k = &app.main_sim().arms[right].controller.gains.position.stiffness;
    assert_eq!((k[(0, 0)], k[(1, 1)], k[(2, 2)]), (100.0, 200.0, 400.0));
    assert!(app.fragment().contains("right.position.k=100,200,400"));
}

#[test]
fn bad_input_is_reported_and_changes_nothing() {
    let mut app = app();
    let right = arm_index(&app, "right");
    let problems = app.apply_fragment(
        "scenario=fig3&bogus=1&right.position.k=abc&right.position.b=1e9&right.joint.k=10&nosuch.position.k=3&right.orbit.k=1&=&&right.position.k=1,2",
    );
    // bogus, abc, out of range, no joint term in fig3, no arm `nosuch`, unknown term, empty key, wrong arity
    assert_eq!(problems.len(), 8, "{problems:#?}");
    assert!(problems.iter().any(|p| p.contains("bogus")));
    assert!(problems.iter().any(|p| p.contains("outside")));
    assert_eq!(position_k_n_per_m(&app, right), 500.0);
    assert_eq!(
        app.main_sim().arms[right].controller.gains.position.damping[(0, 0)],
        10.0
    );
    assert_eq!(app.fragment(), "scenario=fig3");
}

#[test]
fn another_scenario_loads_and_an_unknown_one_is_reported() {
    let mut app = app();
    assert!(app.apply_fragment("scenario=fig2").is_empty());
    assert_eq!(app.main_sim().scenario.name, "fig2");
    let problems = app.apply_fragment("scenario=nope");
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(app.main_sim().scenario.name, "fig2");
}
