//! Fuzz target: any text as a scenario file is refused with an error or accepted within the run limits — never a
//! panic, and never a planned run over `RunLimits` (steps, recorded values); an accepted one also steps.
#![no_main]

use impedance_lab::scenario::Scenario;
use impedance_lab::simulation::{RunLimits, Simulation};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

/// Steps an accepted scenario takes here (enough to reach the controllers and the integrator).
const STEPS: usize = 20;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scenario) = Scenario::from_toml(text, "fuzz.toml") else {
        return;
    };
    // a model path from the input is resolved in an empty directory: only the embedded model loads
    let Ok(mut sim) = Simulation::new(scenario, "fuzz.toml", Path::new("/nonexistent-fuzz-dir")) else {
        return;
    };
    let limits = RunLimits::default();
    let every = sim.record_every(None);
    if let Ok(plan) = sim.plan(every, &limits) {
        assert!(plan.steps <= limits.max_steps, "{plan:?}");
        assert!(plan.rows * plan.columns <= limits.max_recorded_values, "{plan:?}");
        for _ in 0..STEPS.min(plan.steps as usize) {
            sim.step();
        }
    }
});
