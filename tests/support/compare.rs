//! Error measures of the MuJoCo cross-checks: largest absolute difference, and that difference relative to the
//! largest entry of MuJoCo's value.
#![allow(dead_code)]

/// max |x|.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// max |a − b| (same lengths).
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// max |ours − theirs| / max |theirs| (0 when they are equal, also when both are zero).
pub fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    let d = max_diff(ours, theirs);
    if d == 0.0 {
        0.0
    } else {
        d / max_abs(theirs).max(f64::MIN_POSITIVE)
    }
}

/// max |ours − theirs| / max(1, max |theirs|): relative to MuJoCo's largest entry, absolute below 1 (rows, forces
/// and accelerations that may all be small).
pub fn rel_err_floor1(ours: &[f64], theirs: &[f64]) -> f64 {
    max_diff(ours, theirs) / max_abs(theirs).max(1.0)
}
