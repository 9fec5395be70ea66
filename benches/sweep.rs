//! Sweep throughput: points per second of a small fig3 gain grid (16 points of 0.5 s, 500 steps each) on 1 and 2
//! threads (`--jobs`), as `impedance-lab sweep` runs them (without writing files). Criterion's throughput line
//! is the points per second.
//!
//! `cargo bench --bench sweep`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use impedance_lab::mjcf::{LoadOptions, load_str};
use impedance_lab::scenario::{BAXTER_XML, PRESETS, Scenario};
use impedance_lab::simulation::RunLimits;
use impedance_lab::sweep::{Axis, Metric, Sweep, SweepBase};
use std::path::Path;

fn fig3_sweep() -> Sweep {
    let text = PRESETS.iter().find(|(f, _)| *f == "fig3.toml").expect("fig3").1;
    let file = "assets/scenarios/fig3.toml";
    let scenario = Scenario::from_toml(text, file).expect("fig3 parses");
    let model = load_str(
        BAXTER_XML,
        "baxter.xml",
        Path::new("assets/baxter"),
        &LoadOptions::default(),
    )
    .expect("Baxter loads")
    .model;
    let axes = ["right.position.k=100..1000:log:4", "right.position.b=5..20:log:4"]
        .iter()
        .map(|s| Axis::parse(s).expect("axis"))
        .collect();
    Sweep::prepare(
        SweepBase::new(scenario, file, text, model),
        axes,
        vec![Metric::TaskRms, Metric::MaxTorque, Metric::Diverged],
        Some(0.5),
        &RunLimits::default(),
    )
    .expect("sweep")
}

fn points_per_second(c: &mut Criterion) {
    let sweep = fig3_sweep();
    let points = sweep.spec.grid.len() as u64;
    let mut g = c.benchmark_group("sweep_fig3_16x0.5s");
    g.sample_size(10);
    g.throughput(Throughput::Elements(points));
    for jobs in [1, 2] {
        g.bench_function(format!("jobs_{jobs}"), |b| {
            b.iter(|| sweep.run_points(None, Some(jobs), &|| {}).expect("runs"))
        });
    }
    g.finish();
}

criterion_group!(benches, points_per_second);
criterion_main!(benches);
