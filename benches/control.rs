//! Controller and scenario speed: each term's cost per step (`ArmController::compute` with only that term on), a
//! whole preset run, all of Baxter's presets as `impedance-lab figures` runs them (without writing files), and
//! each robot preset (`scenario::ROBOT_PRESETS`) on its Menagerie robot, found offline (`IMPEDANCE_LAB_ROBOTS`,
//! the cache, else the shared copies beside the repository); a robot whose files are not found is skipped, with a
//! note.
//!
//! `cargo bench --bench control` (`-- preset` for the preset group only)

use criterion::{Criterion, criterion_group, criterion_main};
use impedance_lab::control::{Targets, TermKind};
use impedance_lab::scenario::{PRESETS, ROBOT_PRESETS, Scenario};
use impedance_lab::simulation::Simulation;

fn term_cost(c: &mut Criterion) {
    let mut g = c.benchmark_group("term");
    // fig6 configures joint, position and orientation; fig7_osc the operational space term
    for (preset, kind) in [
        ("fig6", TermKind::Joint),
        ("fig6", TermKind::Position),
        ("fig6", TermKind::Orientation),
        ("fig7_osc", TermKind::OperationalSpace),
    ] {
        let mut sim = Simulation::preset(preset).expect("preset");
        sim.control();
        let arm = &mut sim.arms[0];
        for k in [
            TermKind::Joint,
            TermKind::Position,
            TermKind::Orientation,
            TermKind::OperationalSpace,
        ] {
            arm.controller.set_enabled(k, k == kind);
        }
        let (model, data) = (&sim.engine.model, &sim.engine.data);
        let targets = Targets::new(&arm.q0, &arm.qd0, &arm.p0, arm.r_d);
        let controller = &mut arm.controller;
        g.bench_function(kind.name(), |b| b.iter(|| controller.compute(model, data, &targets)));
    }
    // what every step pays even with all terms off: site Jacobian, orientation error, det(Λ⁻¹)
    let mut sim = Simulation::preset("fig6").expect("preset");
    sim.control();
    let arm = &mut sim.arms[0];
    arm.controller.enabled = impedance_lab::control::PerTerm::default();
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let targets = Targets::new(&arm.q0, &arm.qd0, &arm.p0, arm.r_d);
    let controller = &mut arm.controller;
    g.bench_function("diagnostics_only", |b| {
        b.iter(|| controller.compute(model, data, &targets))
    });
    g.finish();
}

fn preset_cost(c: &mut Criterion) {
    let mut g = c.benchmark_group("preset");
    g.sample_size(10);
    g.bench_function("fig3_4s", |b| {
        b.iter(|| {
            let mut sim = Simulation::preset("fig3").expect("preset");
            let every = sim.record_every(None);
            sim.run(every, |_| {})
        })
    });
    g.bench_function("all_presets", |b| {
        b.iter(|| {
            for (file, _) in PRESETS {
                let mut sim = Simulation::preset(file).expect("preset");
                let every = sim.record_every(None);
                let _ = sim.run(every, |_| {});
            }
        })
    });
    for (file, _) in ROBOT_PRESETS {
        let name = file.trim_end_matches(".toml");
        let scenario = Scenario::preset(name).expect("preset");
        let Some(model) = robot_model(&scenario.model) else {
            eprintln!("preset/{name}: robot files not found (IMPEDANCE_LAB_ROBOTS, the cache, ../shared); skipped");
            continue;
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = Simulation::with_model(scenario.clone(), name, model.clone()).expect("builds");
                let every = sim.record_every(None);
                sim.run(every, |_| {})
            })
        });
    }
    g.finish();
}

/// A built-in robot's model, found without downloading: `IMPEDANCE_LAB_ROBOTS`, the cache, then the shared
/// Menagerie copies beside the repository.
fn robot_model(robot: &str) -> Option<impedance_lab::model::Model> {
    use impedance_lab::robots::{RobotId, RobotOptions, obtain_robot};
    let id = RobotId::from_name(robot)?;
    let shared = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");
    let scene = obtain_robot(
        id,
        &RobotOptions {
            offline: true,
            ..RobotOptions::default()
        },
    )
    .or_else(|_| {
        obtain_robot(
            id,
            &RobotOptions {
                dir: Some(shared.into()),
                offline: true,
                ..RobotOptions::default()
            },
        )
    })
    .ok()?;
    let options = impedance_lab::mjcf::LoadOptions::default();
    Some(impedance_lab::mjcf::load_file(&scene, &options).ok()?.model)
}

criterion_group!(control, term_cost, preset_cost);
criterion_main!(control);
