//! The end-effector ellipsoids in the real app's 3-D view (issue 13 §1, egui_kittest): each kind's switch draws
//! it at every arm, with the analysis's values at the drawn state in the legend (the same numbers, to the digits
//! shown); a kind that cannot be drawn says why instead; the choice survives a change of scenario and travels in
//! the URL fragment (with the formula panel's); switched off, nothing is drawn; the view on Baxter near Fig. 7's
//! singularity and on the Panda matches its snapshot.

#[path = "support/app.rs"]
mod app;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use impedance_lab::analysis::{ArmEllipsoids, EllipsoidKind, Refusal};
use impedance_lab::app::ImpedanceLabApp;
use impedance_lab::app::ellipsoids::{legend_lines, significant};
use impedance_lab::robots::RobotId;
use impedance_lab::simulation::Simulation;

/// Run the app's main simulation to `t_s`, paused, and draw a few frames.
fn run_to(h: &mut Harness<'static, ImpedanceLabApp>, t_s: f64) {
    let dt = h.state().main_sim().engine.model.opt.timestep_s;
    let steps = ((t_s - h.state().main_sim().time()) / dt).round().max(0.0) as usize;
    h.state_mut().runs[0].advance(steps);
    h.state_mut().clock.paused = true;
    h.run_steps(3);
}

/// The app on `preset` with the switches `labels` clicked, at `t_s`, paused.
fn with_switches(preset: &str, labels: &[&str], t_s: f64) -> Harness<'static, ImpedanceLabApp> {
    let sim = Simulation::preset(preset).expect("preset");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(1);
    for label in labels {
        h.get_by_label(label).click();
        h.run_steps(1);
    }
    run_to(&mut h, t_s);
    h
}

#[test]
fn the_legend_shows_the_analysis_at_the_drawn_state() {
    let h = with_switches("fig7_impedance", &["K_x", "J J^T", "Λ"], 4.5);
    let app = h.state();
    let kinds = [
        EllipsoidKind::Stiffness,
        EllipsoidKind::Manipulability,
        EllipsoidKind::Inertia,
    ];
    assert!(
        EllipsoidKind::ALL
            .iter()
            .all(|k| app.ellipsoids[*k] == kinds.contains(k))
    );
    let run = &app.runs[0];
    assert_eq!(run.overlays.ellipsoids, kinds, "the switched kinds, in order");
    let sim = app.main_sim();
    assert_eq!(run.overlays.ellipsoid_readout.len(), sim.arms.len(), "every arm");
    // independently: the analysis on a copy of the drawn state (kinematics and M's factor current)
    for (a, arm) in sim.arms.iter().enumerate() {
        let mut analysis = ArmEllipsoids::new(&arm.controller, &sim.engine.model);
        let want = analysis
            .compute(&sim.engine.model, &sim.engine.data, &arm.controller)
            .ellipsoids();
        for kind in kinds {
            let got = run.overlays.ellipsoid_readout[a][kind].as_ref().expect("drawn");
            let want = want[kind].as_ref().expect("drawable");
            // the same computation on the same state: the same numbers, to the last bit
            assert_eq!(got.semi_axes, want.semi_axes, "{} {kind:?}", arm.name());
            assert!(got.semi_axes.iter().all(|s| s.is_finite() && *s > 0.0));
            // and the legend shows them (four significant digits, the unit)
            let line = format!(
                "{} {}: {} {}",
                arm.name(),
                impedance_lab::app::ellipsoids::switch_label(kind),
                got.semi_axes.map(significant).join(" · "),
                got.unit()
            );
            assert!(h.query_by_label(&line).is_some(), "legend line `{line}`");
        }
    }
    // near the singularity (4.5 s: both arms stretched) the inertia along the arm is large against the others
    // (≈ 6.9 kg against 1.4 kg, README's picture) and the manipulability's smallest axis small: Fig. 7's shapes
    for per in &run.overlays.ellipsoid_readout {
        let lam = per[EllipsoidKind::Inertia].as_ref().unwrap().semi_axes;
        let man = per[EllipsoidKind::Manipulability].as_ref().unwrap().semi_axes;
        eprintln!("Λ {lam:?} kg, J J^T {man:?}");
        assert!(lam[0] > 4.0 * lam[2], "Λ {lam:?}");
        assert!(man[2] < 0.5 * man[0], "J J^T {man:?}");
    }
}

#[test]
fn a_kind_that_cannot_be_drawn_says_why() {
    // fig7_osc has no position term: K_p does not exist; its stiffness K_x does (Λ K_o through J)
    let h = with_switches("fig7_osc", &["K_p", "K_x"], 0.5);
    let app = h.state();
    for (per, arm) in app.runs[0].overlays.ellipsoid_readout.iter().zip(&app.main_sim().arms) {
        assert!(
            matches!(per[EllipsoidKind::CommandedStiffness], Err(Refusal::TermOff { .. })),
            "{:?}",
            per[EllipsoidKind::CommandedStiffness]
        );
        assert!(per[EllipsoidKind::Stiffness].is_ok());
        let name = arm.name();
        assert!(
            h.query_by_label(&format!("{name} K_p: not drawn")).is_some(),
            "{name}: the refusal's line"
        );
    }
    assert!(
        h.query_all_by_label_contains("the position term is off").count() >= 1,
        "the reason, in words"
    );
    let lines = legend_lines(
        app.main_sim(),
        &app.runs[0].overlays.ellipsoid_readout,
        &app.runs[0].overlays.ellipsoids,
    );
    assert!(
        lines.iter().all(|l| !l.hover.contains('ᵀ') && !l.hover.contains('⁻')),
        "the fonts' glyphs"
    );
}

#[test]
fn the_choice_survives_a_scenario_change_and_off_draws_nothing() {
    let mut h = with_switches("fig3", &["Λ"], 0.2);
    h.state_mut().open_preset("fig4").expect("fig4");
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.main_sim().scenario.name, "fig4");
    assert_eq!(app.runs[0].overlays.ellipsoids, [EllipsoidKind::Inertia]);
    assert_eq!(app.runs[0].overlays.ellipsoid_readout.len(), app.main_sim().arms.len());
    assert!(
        h.query_by_label_contains("right Λ: ").is_some(),
        "the legend on the new run"
    );
    h.get_by_label("Λ").click();
    h.run_steps(2);
    assert!(h.state().runs[0].overlays.ellipsoids.is_empty());
    assert!(h.query_by_label_contains("right Λ: ").is_none(), "no legend");
}

#[test]
fn the_ellipsoids_on_baxter_near_the_singularity_match_their_snapshot() {
    let mut h = with_switches("fig7_impedance", &["K_x", "Λ"], 4.5);
    app::snapshot(&mut h, "app_ellipsoids_baxter");
}

#[test]
fn the_ellipsoids_on_panda_match_their_snapshot() {
    let sim = Simulation::preset("fig3").expect("fig3");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(1);
    h.state_mut().pick_robot(RobotId::Panda);
    h.run_steps(2);
    h.state_mut()
        .open_preset("panda_singularity_impedance")
        .expect("the Panda's preset");
    h.run_steps(1);
    for label in ["K_x", "J J^T", "Λ"] {
        h.get_by_label(label).click();
        h.run_steps(1);
    }
    run_to(&mut h, 3.0);
    // the camera on the hand, from a little farther: the arm reaches out of the default framing
    let hand = {
        let sim = h.state().main_sim();
        sim.engine.data.site_xpos[sim.arms[0].controller.arm.site]
    };
    let camera = &mut h.state_mut().camera;
    camera.target = hand.cast::<f32>();
    camera.zoom(1.3);
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.main_sim().scenario.name, "panda_singularity_impedance");
    let per = &app.runs[0].overlays.ellipsoid_readout[0];
    for kind in [
        EllipsoidKind::Stiffness,
        EllipsoidKind::Manipulability,
        EllipsoidKind::Inertia,
    ] {
        assert!(per[kind].is_ok(), "{kind:?}: {:?}", per[kind]);
    }
    app::snapshot(&mut h, "app_ellipsoids_panda");
}

#[test]
fn the_fragment_carries_the_switches_both_ways() {
    let sim = Simulation::preset("fig3").expect("fig3");
    let mut h = app::harness(sim, Box::new(app::SharedRobots));
    h.run_steps(1);
    assert_eq!(
        h.state().fragment(),
        "scenario=fig3",
        "the preset's own link names no switch"
    );
    let problems = h
        .state_mut()
        .apply_fragment("scenario=fig3&ellipsoids=inertia,stiffness&formulas=1");
    assert!(problems.is_empty(), "{problems:?}");
    h.run_steps(2);
    let app = h.state();
    assert_eq!(
        app.runs[0].overlays.ellipsoids,
        [EllipsoidKind::Stiffness, EllipsoidKind::Inertia]
    );
    assert!(app.show_formulas);
    // written back in EllipsoidKind::ALL's order, so the link is stable
    assert_eq!(app.fragment(), "scenario=fig3&ellipsoids=stiffness,inertia&formulas=1");
    // a fragment that does not name them switches them off (a fragment is the whole state)
    h.state_mut().apply_fragment("scenario=fig3");
    h.run_steps(1);
    assert!(h.state().runs[0].overlays.ellipsoids.is_empty() && !h.state().show_formulas);
    let problems = h.state_mut().apply_fragment("scenario=fig3&ellipsoids=mass");
    assert!(problems.iter().any(|p| p.contains("`mass` is not one")), "{problems:?}");
}
