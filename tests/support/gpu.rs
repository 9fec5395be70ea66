//! The one rule for tests that need a graphics adapter: under CI (`CI` set) or with `IMPEDANCE_LAB_REQUIRE_GPU=1`
//! a missing adapter fails the test; elsewhere the test prints one `SKIPPED` line and returns. Any other
//! rendering error (device, shader, validation) always fails.
#![allow(dead_code)]

use impedance_lab::render::{Offscreen, RenderError};

/// Asks for an adapter to be required.
pub const REQUIRE_ENV: &str = "IMPEDANCE_LAB_REQUIRE_GPU";

/// What a test does after asking for an adapter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Policy {
    /// An adapter exists: run.
    Run,
    /// No adapter and none required: print this line and return.
    Skip(String),
    /// No adapter but one is required: panic with this message.
    Fail(String),
}

/// Whether an adapter is required, from the values of `CI` and [`REQUIRE_ENV`] (`None`: unset). `CI` counts as
/// set unless empty, `0` or `false` (CI services set `CI=true` or `CI=1`); [`REQUIRE_ENV`] must be exactly `1`.
pub fn required(ci: Option<&str>, require: Option<&str>) -> bool {
    let ci = ci.is_some_and(|v| !matches!(v.trim().to_ascii_lowercase().as_str(), "" | "0" | "false"));
    ci || require.is_some_and(|v| v.trim() == "1")
}

/// The rule itself, pure: `adapter` is `Ok(())` when an adapter was found, else why not.
pub fn adapter_policy(ci: Option<&str>, require: Option<&str>, adapter: Result<(), &str>) -> Policy {
    match adapter {
        Ok(()) => Policy::Run,
        Err(why) if required(ci, require) => Policy::Fail(format!(
            "no graphics adapter can be created ({why}), and one is required here (CI is set or \
             {REQUIRE_ENV}=1): a GPU test must not pass by skipping. Install lavapipe, the CPU Vulkan driver the \
             golden images were made on: apt-get install mesa-vulkan-drivers libvulkan1"
        )),
        Err(why) => Policy::Skip(format!(
            "SKIPPED: no graphics adapter can be created ({why}); set {REQUIRE_ENV}=1 to make this a failure, \
             or install lavapipe: apt-get install mesa-vulkan-drivers libvulkan1"
        )),
    }
}

/// [`adapter_policy`] with this process's environment.
pub fn policy_from_env(adapter: Result<(), &str>) -> Policy {
    let ci = std::env::var("CI").ok();
    let require = std::env::var(REQUIRE_ENV).ok();
    adapter_policy(ci.as_deref(), require.as_deref(), adapter)
}

/// `Some(value)` to run; `None` after printing the SKIPPED line; panics where an adapter is required.
pub fn gate<T>(found: Result<T, String>) -> Option<T> {
    let why = found.as_ref().err().cloned();
    match policy_from_env(why.as_deref().map_or(Ok(()), Err)) {
        Policy::Run => found.ok(),
        Policy::Skip(line) => {
            eprintln!("{line}");
            None
        }
        Policy::Fail(message) => panic!("{message}"),
    }
}

/// A headless device ([`Offscreen::new`]) under the rule above; any error other than "no adapter" panics.
pub fn offscreen() -> Option<Offscreen> {
    let found = match Offscreen::new() {
        Ok(gpu) => Ok(gpu),
        Err(RenderError::NoAdapter(why)) => Err(why),
        Err(e) => panic!("an adapter exists but the device fails: {e}"),
    };
    let gpu = gate(found)?;
    eprintln!("rendering on {} ({} samples)", gpu.adapter_name(), gpu.sample_count);
    Some(gpu)
}
