//! Fuzz target: any command line for `run` and `render` (arguments split at spaces) is refused by clap or by the
//! flag checks, or accepted with the work it implies within the limits — steps, frames, pixels — never a panic.
#![no_main]

use clap::Parser;
use impedance_lab::cli::{Cli, Command, MAX_FRAMES, RenderPlan, plan_render};
use impedance_lab::render::MAX_PIXELS;
use impedance_lab::scenario::Scenario;
use impedance_lab::simulation::Simulation;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let args = std::iter::once("impedance-lab").chain(text.split(' ').filter(|a| !a.is_empty()));
    let Ok(cli) = Cli::try_parse_from(args) else {
        return;
    };
    match cli.command {
        Some(Command::Run {
            scenario,
            every,
            limits,
            ..
        }) => {
            let Some(sim) = Simulation::preset(&scenario) else {
                return;
            };
            let limits = limits.limits();
            if let Ok(plan) = sim.plan(sim.record_every(every.map(|e| e as usize)), &limits) {
                assert!(plan.steps <= limits.max_steps);
                assert!(plan.rows * plan.columns <= limits.max_recorded_values);
            }
        }
        Some(Command::Render {
            scenario,
            t,
            frames,
            fps,
            until,
            size,
            limits,
            ..
        }) => {
            assert!(u64::from(size.0) * u64::from(size.1) <= MAX_PIXELS && size.0 > 0 && size.1 > 0);
            // `render --robot NAME` has no scenario (clap requires one or the other)
            let Some(s) = scenario.as_deref().and_then(Scenario::preset) else {
                return;
            };
            let limits = limits.limits();
            let h = 0.001;
            match plan_render(t, frames.is_some(), fps, until, s.duration, h, &limits, |_| {}) {
                Ok(RenderPlan::Still { t_s }) => {
                    assert!(t_s.is_finite() && (0.0..=s.duration).contains(&t_s));
                    assert!(t_s / h <= limits.max_steps as f64 + 1.0);
                }
                Ok(RenderPlan::Frames { fps, end_s, count }) => {
                    assert!(count <= MAX_FRAMES && fps.is_finite() && fps > 0.0);
                    assert!(end_s <= s.duration && end_s / h <= limits.max_steps as f64 + 1.0);
                }
                Err(_) => {}
            }
        }
        _ => {}
    }
});
