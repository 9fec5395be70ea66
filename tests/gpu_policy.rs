//! A GPU test cannot pass by skipping where an adapter is required: with `CI` set or `IMPEDANCE_LAB_REQUIRE_GPU=1`
//! a missing adapter fails (naming lavapipe's packages), elsewhere it skips with a `SKIPPED` line, and a found
//! adapter always runs — the rule in `tests/support/gpu.rs`, checked case by case without a GPU-less machine.

mod support;

use support::gpu::{Policy, REQUIRE_ENV, adapter_policy, required};

const NONE: Result<(), &str> = Err("no adapter found");

#[test]
fn an_adapter_runs_whatever_the_environment() {
    for ci in [None, Some("true"), Some("1"), Some("")] {
        for require in [None, Some("1"), Some("0")] {
            assert_eq!(
                adapter_policy(ci, require, Ok(())),
                Policy::Run,
                "CI={ci:?} require={require:?}"
            );
        }
    }
}

#[test]
fn no_adapter_under_ci_fails_and_says_how_to_get_lavapipe() {
    for ci in ["true", "1", "yes", "TRUE"] {
        let Policy::Fail(message) = adapter_policy(Some(ci), None, NONE) else {
            panic!("CI={ci}: no adapter must fail");
        };
        assert!(message.contains("no adapter found"), "{message}");
        assert!(
            message.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
            "{message}"
        );
        assert!(!message.contains("SKIPPED"), "{message}");
    }
    // CI wins over an explicit "not required"
    assert!(matches!(adapter_policy(Some("true"), Some("0"), NONE), Policy::Fail(_)));
}

#[test]
fn no_adapter_with_require_gpu_fails() {
    for ci in [None, Some(""), Some("false"), Some("0")] {
        let p = adapter_policy(ci, Some("1"), NONE);
        assert!(
            matches!(&p, Policy::Fail(m) if m.contains(REQUIRE_ENV) && m.contains("mesa-vulkan-drivers")),
            "CI={ci:?}: {p:?}"
        );
    }
}

#[test]
fn no_adapter_elsewhere_skips_with_a_clear_line() {
    for (ci, require) in [
        (None, None),
        (None, Some("0")),
        (None, Some("")),
        (Some(""), None),
        (Some("false"), None),
        (Some("0"), Some("no")),
    ] {
        let Policy::Skip(line) = adapter_policy(ci, require, NONE) else {
            panic!("CI={ci:?} require={require:?}: no adapter and none required must skip");
        };
        assert!(line.starts_with("SKIPPED: no graphics adapter"), "{line}");
        assert!(
            line.contains("no adapter found") && line.contains(REQUIRE_ENV),
            "{line}"
        );
    }
}

#[test]
fn required_reads_ci_as_set_unless_empty_zero_or_false() {
    assert!(required(Some("true"), None));
    assert!(required(Some("1"), None));
    assert!(required(None, Some("1")));
    assert!(required(None, Some(" 1 ")));
    assert!(!required(None, None));
    assert!(
        !required(Some("false"), Some("true")),
        "only IMPEDANCE_LAB_REQUIRE_GPU=1 requires"
    );
    assert!(!required(Some(" False "), Some("0")));
}
