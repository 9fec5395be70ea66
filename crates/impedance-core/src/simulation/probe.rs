//! The impedance probe: push an arm's end effector with known forces and compare what it does with what its
//! controller predicts ([`crate::analysis::ellipsoids`]).
//!
//! The procedure ([`probe`]), on a freshly built [`Simulation`]:
//!
//! 1. **Hold the targets.** Every arm's targets are held at their values at `hold_at_s` (default: the end of
//!    the scenario): q₀ constant, p₀ at rest, R_d as it is.
//! 2. **Settle.** Step until the probed arm is at rest — every one of its joint speeds below
//!    [`SettleCriterion::max_joint_speed`] (10⁻⁶ rad/s or m/s) for [`SettleCriterion::hold_s`] (0.2 s) without a
//!    break — within [`SettleCriterion::time_limit_s`] (60 s simulated) per phase. An arm that does not settle
//!    (an undamped null space, a drifting target) is an error naming the phase and the speed left, not a wrong
//!    number; a run that diverges is an error with the engine's account.
//! 3. **Three static probes**, along orthogonal unit directions u₁ = F/|F|, u₂ ⊥ u₁ (from the world axis least
//!    aligned with u₁), u₃ = u₁ × u₂: for each, a constant force +|F| uᵢ at the site, settle, then −|F| uᵢ,
//!    settle. The displacement is the central difference Δxᵢ = (p(+F uᵢ) − p(−F uᵢ)) / 2, which cancels the
//!    terms of even order in |F| (the arm's geometry curving under the push), leaving an error of O(|F|²)
//!    relative. With X = [Δx₁ Δx₂ Δx₃] and F = |F| [u₁ u₂ u₃], the measured stiffness is K = F X⁻¹ (N/m,
//!    world frame), against K_x of the settled posture.
//! 4. **The step response** is the first of these probes: the force +|F| u₁ switched on at once from rest. Along
//!    u₁, x(t) = u₁·(p(t) − p_rest) rises to its final value x_f; its overshoot OS = (x_max − x_f)/x_f gives
//!    ζ = −ln OS / √(π² + ln² OS) ([`damping_ratio_from_overshoot`]), the first two maxima of x − x_f the
//!    logarithmic decrement δ = ln(e₁/e₂), ζ = δ/√(4π² + δ²) ([`damping_ratio_from_log_decrement`]), and the
//!    peak time t_p the damped frequency ω_d = π/t_p, so ω_n = ω_d/√(1 − ζ²) with ζ from the overshoot. (The
//!    spacing of the maxima is not used: on a redundant arm the second maximum is often a slower mode's.)
//!
//! **The prediction along u₁ is a one-degree-of-freedom approximation**: m ẍ + b ẋ + k x = F with
//! k = 1/(u₁ᵀ K_x⁻¹ u₁), b = 1/(u₁ᵀ B_x⁻¹ u₁), m = 1/(u₁ᵀ Λ⁻¹ u₁) — what a force along u₁ meets when the hand
//! is free to move sideways (compliance, mobility and inverse inertia seen along u₁) — so ζ = b / (2√(k m)) and
//! ω_n = √(k/m) ([`one_dof`]). It is exact when u₁ is a common principal axis of K_x, B_x and Λ and the joints
//! move only as the hand does; a redundant arm's null-space motion and the coupling between directions make the
//! measured response a sum of modes, so the two are compared, not expected equal.
//!
//! With a torque, two more static probes (+τ, −τ, no force) give the site's rotation and displacement per
//! torque against the 6-D compliance [J_p; J_ω] K_eff⁻¹ [J_p; J_ω]ᵀ.

use super::{Divergence, ExternalWrench, Simulation, WrenchProfile};
use crate::analysis::ellipsoids::{ArmEllipsoids, ArmMatrices, cartesian_compliance};
use crate::control::{TermKind, axis_angle};
use crate::numbers::Num;
use crate::trajectory::{JointTrajectory, PointSample, PointTrajectory};
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::Serialize;

/// The largest force and torque a probe applies (an input limit: 1 MN, 1 MN·m).
pub const MAX_PROBE_FORCE_N: f64 = 1e6;
/// The most samples of the step response kept (decimated beyond).
pub const MAX_STEP_SAMPLES: usize = 200_000;

/// When an arm counts as settled (module docs, step 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleCriterion {
    /// Every joint speed of the arm below this (rad/s, m/s for a slide).
    pub max_joint_speed: f64,
    /// … for this long without a break (s).
    pub hold_s: f64,
    /// Give up after this much simulated time in one phase (s).
    pub time_limit_s: f64,
}

impl Default for SettleCriterion {
    /// 10⁻⁶ rad/s for 0.2 s within 60 s. At rest to 10⁻⁶ rad/s, the slowest mode (ω ≳ 1 rad/s) has an
    /// amplitude left of at most ~10⁻⁶ rad, ~10⁻⁶ m at the hand: under 0.1 % of a 1 mm probe displacement.
    fn default() -> Self {
        SettleCriterion {
            max_joint_speed: 1e-6,
            hold_s: 0.2,
            time_limit_s: 60.0,
        }
    }
}

/// What to probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSpec {
    pub arm: String,
    /// The force of each static probe, the first along this vector (N, world frame).
    pub force_world_n: Vector3<f64>,
    /// A torque probe as well (N·m, world frame).
    pub torque_world_n_m: Option<Vector3<f64>>,
    /// The targets are held at their values at this time (s; default the scenario's duration).
    pub hold_at_s: Option<f64>,
    pub settle: SettleCriterion,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProbeError {
    #[error("--arm {arm}: the scenario has no such arm (it has {known})")]
    UnknownArm { arm: String, known: String },
    #[error("--{flag} {value}: {requirement}")]
    BadVector {
        flag: &'static str,
        value: String,
        requirement: String,
    },
    #[error("--at {} s: must be a time from 0 to the scenario's duration ({} s)", Num(*value), Num(*duration_s))]
    BadHoldTime { value: f64, duration_s: f64 },
    #[error("{field}: {message}")]
    BadSettle { field: &'static str, message: String },
    #[error(
        "{phase}: arm `{arm}` did not settle within {} s (a joint still moves at {speed:e} rad/s; settled \
         means every joint below {threshold:e} for {} s)", Num(*limit_s), Num(*hold_s)
    )]
    NotSettled {
        arm: String,
        phase: String,
        limit_s: f64,
        speed: f64,
        threshold: f64,
        hold_s: f64,
    },
    #[error("{phase}: the simulation diverged at t = {} s: {divergence}", Num(*time_s))]
    Diverged {
        phase: String,
        time_s: f64,
        divergence: String,
    },
    #[error("the three probes' displacements are not independent (det = {det:e} m³): the arm does not give way")]
    SingularDisplacements { det: f64 },
}

impl ProbeError {
    /// Whether the error is about a flag's value (`--force 0,0,0`, `--at` beyond the duration, `--arm` unknown):
    /// a usage error, as the command line counts them, rather than a failed probe.
    pub fn is_flag_value(&self) -> bool {
        matches!(
            self,
            ProbeError::UnknownArm { .. }
                | ProbeError::BadVector { .. }
                | ProbeError::BadHoldTime { .. }
                | ProbeError::BadSettle { .. }
        )
    }
}

/// A predicted and a measured value (null in JSON where there is none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Compared {
    pub measured: Option<f64>,
    pub predicted: Option<f64>,
}

/// The step response along u₁ (module docs, step 4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepResponse {
    pub direction: [f64; 3],
    /// x_f, x_max (m) and when x peaked after the step (s).
    pub final_displacement_m: f64,
    pub peak_displacement_m: f64,
    pub peak_time_s: f64,
    /// From the step until settled (s).
    pub settle_time_s: f64,
    /// (x_max − x_f)/x_f, 0 without one.
    pub overshoot: Compared,
    /// ζ from the logarithmic decrement of the first two maxima, when there are two.
    pub damping_ratio_log_decrement: Option<f64>,
    /// The 1-DoF model's k, b, m along u₁.
    pub stiffness_along_n_per_m: Compared,
    pub damping_along_n_s_per_m: Option<f64>,
    pub mass_along_kg: Option<f64>,
}

/// The torque probe.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueProbe {
    pub torque_n_m: [f64; 3],
    /// The site's rotation vector and displacement (half the difference of +τ and −τ).
    pub rotation_rad: [f64; 3],
    pub displacement_m: [f64; 3],
    pub predicted_rotation_rad: Option<[f64; 3]>,
    pub predicted_displacement_m: Option<[f64; 3]>,
}

/// Everything a probe found ([`probe`]); `impedance-lab probe --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeReport {
    pub scenario: String,
    pub arm: String,
    pub site: String,
    /// Targets held at this time (s).
    pub hold_at_s: f64,
    /// Each probe's force magnitude (N) and the three directions (unit, world frame), the first along --force.
    pub force_magnitude_n: f64,
    pub directions: [[f64; 3]; 3],
    /// Time to settle at the start (s) and where the site rests (m).
    pub initial_settle_time_s: f64,
    pub site_at_rest_m: [f64; 3],
    /// |K_p (p₀ − p)| at rest (N): a stretched position spring adds stiffness K_x leaves out (see
    /// [`crate::analysis::ellipsoids`]), of relative size ~ its stretch over the arm's length.
    pub position_spring_force_at_rest_n: f64,
    /// The angle between R_c and R_d at rest (rad).
    pub orientation_error_at_rest_rad: f64,
    /// Δxᵢ of each probe (m, world frame), in the order of `directions`.
    pub displacements_m: [[f64; 3]; 3],
    /// K = F X⁻¹ and K_x (rows, N/m, world frame).
    pub measured_stiffness: [[f64; 3]; 3],
    pub predicted_stiffness: Option<[[f64; 3]; 3]>,
    /// ‖K − K_x‖ / ‖K_x‖ (Frobenius).
    pub stiffness_relative_error: Option<f64>,
    /// B_x and Λ at rest (rows).
    pub predicted_damping: Option<[[f64; 3]; 3]>,
    pub predicted_inertia: Option<[[f64; 3]; 3]>,
    /// Why a prediction is missing.
    pub prediction_notes: Vec<String>,
    /// The model has gravity no term compensates (K_x then leaves out −∂g/∂q).
    pub gravity_uncompensated: bool,
    pub step: StepResponse,
    pub damping_ratio: Compared,
    pub natural_frequency_rad_per_s: Compared,
    pub torque: Option<TorqueProbe>,
    /// The step response (t since the step in s, x along u₁ in m), decimated to at most [`MAX_STEP_SAMPLES`]:
    /// for plots, not printed.
    #[serde(skip)]
    pub step_samples: Vec<[f64; 2]>,
}

impl ProbeReport {
    /// The report for a reader: the stiffness measured against predicted, the step response against the 1-DoF
    /// model, the torque probe, and why a prediction is missing.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let opt = |x: Option<f64>, digits: usize| match x {
            Some(v) => format!("{:.*}", digits, Num(v + 0.0)),
            None => "—".to_string(),
        };
        let mat = |s: &mut String, name: &str, m: &[[f64; 3]; 3]| {
            let _ = writeln!(s, "  {name}");
            for r in m {
                let _ = writeln!(
                    s,
                    "    {:>12.3} {:>12.3} {:>12.3}",
                    Num(r[0] + 0.0),
                    Num(r[1] + 0.0),
                    Num(r[2] + 0.0)
                );
            }
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: arm `{}` (site `{}`), targets held at t = {} s, settled in {:.3} s at ({:.4}, {:.4}, {:.4}) m",
            self.scenario,
            self.arm,
            self.site,
            Num(self.hold_at_s),
            Num(self.initial_settle_time_s),
            Num(self.site_at_rest_m[0]),
            Num(self.site_at_rest_m[1]),
            Num(self.site_at_rest_m[2])
        );
        let _ = writeln!(s, "static probes: ±{} N along", Num(self.force_magnitude_n));
        for (u, d) in self.directions.iter().zip(&self.displacements_m) {
            let _ = writeln!(
                s,
                "  ({:+.4}, {:+.4}, {:+.4}): displacement ({:+.4e}, {:+.4e}, {:+.4e}) m",
                u[0], u[1], u[2], d[0], d[1], d[2]
            );
        }
        let _ = writeln!(s, "stiffness (N/m, world frame):");
        mat(&mut s, "measured K = F X⁻¹", &self.measured_stiffness);
        match &self.predicted_stiffness {
            Some(k) => mat(&mut s, "predicted K_x = (J K_eff⁻¹ Jᵀ)⁻¹", k),
            None => {
                let _ = writeln!(s, "  predicted K_x: none");
            }
        }
        if let Some(e) = self.stiffness_relative_error {
            let _ = writeln!(s, "  ‖K − K_x‖ / ‖K_x‖ = {:.3} %", Num(e * 100.0));
        }
        let st = &self.step;
        let _ = writeln!(
            s,
            "step response along u₁: final {:.4e} m, peak {:.4e} m at {:.3} s, settled after {:.3} s",
            st.final_displacement_m,
            st.peak_displacement_m,
            Num(st.peak_time_s),
            Num(st.settle_time_s)
        );
        let _ = writeln!(
            s,
            "  overshoot {} (predicted {}); damping ratio ζ {} (log decrement {}; predicted {}); ω_n {} rad/s \
             (predicted {})",
            opt(st.overshoot.measured, 4),
            opt(st.overshoot.predicted, 4),
            opt(self.damping_ratio.measured, 3),
            opt(st.damping_ratio_log_decrement, 3),
            opt(self.damping_ratio.predicted, 3),
            opt(self.natural_frequency_rad_per_s.measured, 3),
            opt(self.natural_frequency_rad_per_s.predicted, 3)
        );
        let _ = writeln!(
            s,
            "  1-DoF model along u₁: k {} N/m (measured {}), b {} N·s/m, m {} kg",
            opt(st.stiffness_along_n_per_m.predicted, 2),
            opt(st.stiffness_along_n_per_m.measured, 2),
            opt(st.damping_along_n_s_per_m, 3),
            opt(st.mass_along_kg, 4)
        );
        if let Some(t) = &self.torque {
            let v = |a: &[f64; 3]| format!("({:+.4e}, {:+.4e}, {:+.4e})", a[0], a[1], a[2]);
            let _ = writeln!(
                s,
                "torque probe ±{}: rotation {} rad (predicted {}), displacement {} m (predicted {})",
                v(&t.torque_n_m),
                v(&t.rotation_rad),
                t.predicted_rotation_rad.as_ref().map_or("—".into(), v),
                v(&t.displacement_m),
                t.predicted_displacement_m.as_ref().map_or("—".into(), v)
            );
        }
        if self.position_spring_force_at_rest_n > 1e-3 {
            let _ = writeln!(
                s,
                "note: the position spring pulls {:.3e} N at rest (a stretched spring adds a geometric stiffness K_x \
                 leaves out)",
                self.position_spring_force_at_rest_n
            );
        }
        for n in &self.prediction_notes {
            let _ = writeln!(s, "note: {n}");
        }
        s
    }
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)]))
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// A finite, non-zero vector of at most [`MAX_PROBE_FORCE_N`] (`flag` names it in the error).
pub fn check_probe_vector(flag: &'static str, v: &Vector3<f64>, allow_zero: bool) -> Result<(), ProbeError> {
    let bad = |requirement: String| ProbeError::BadVector {
        flag,
        value: format!("{},{},{}", Num(v[0]), Num(v[1]), Num(v[2])),
        requirement,
    };
    if !v.iter().all(|x| x.is_finite()) {
        return Err(bad("every component must be finite".into()));
    }
    // |v| scaled by its largest component, so 1e300 stays 1e300 (v.norm() squares it to inf)
    let largest = v.amax();
    let n = if largest > 0.0 {
        largest * (v / largest).norm()
    } else {
        0.0
    };
    if !allow_zero && n == 0.0 {
        return Err(bad("must not be zero (it sets the first probe's direction)".into()));
    }
    if n > MAX_PROBE_FORCE_N {
        return Err(bad(format!(
            "magnitude {n:e} is more than the limit of {MAX_PROBE_FORCE_N:e}"
        )));
    }
    Ok(())
}

/// u₁ = v/|v|, u₂ ⊥ u₁ from the world axis least aligned with u₁, u₃ = u₁ × u₂: a right-handed orthonormal set.
pub fn probe_directions(v: &Vector3<f64>) -> [Vector3<f64>; 3] {
    let u1 = v.normalize();
    let axis = (0..3).min_by(|&a, &b| u1[a].abs().total_cmp(&u1[b].abs())).unwrap_or(0);
    let u2 = u1.cross(&Vector3::ith(axis, 1.0)).normalize();
    [u1, u2, u1.cross(&u2)]
}

/// ζ from a step response's fractional overshoot OS ∈ (0, 1): ζ = −ln OS / √(π² + ln² OS), the inverse of
/// OS = exp(−πζ/√(1 − ζ²)) for m ẍ + b ẋ + k x = F (Ogata, *Modern Control Engineering*, §5-3).
pub fn damping_ratio_from_overshoot(overshoot: f64) -> f64 {
    let l = overshoot.ln();
    -l / (std::f64::consts::PI * std::f64::consts::PI + l * l).sqrt()
}

/// The overshoot of a step response of damping ratio ζ < 1: exp(−πζ/√(1 − ζ²)) (0 for ζ ≥ 1).
pub fn overshoot_of_damping_ratio(zeta: f64) -> f64 {
    if zeta < 1.0 {
        (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
    } else {
        0.0
    }
}

/// ζ from the logarithmic decrement δ = ln(e₁/e₂) of two successive maxima: ζ = δ / √(4π² + δ²) (Ogata §5-3;
/// Thomson, *Theory of Vibration*, §2.7).
pub fn damping_ratio_from_log_decrement(delta: f64) -> f64 {
    delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt()
}

/// The 1-DoF model along a direction ([`one_dof`]); `None` for a value whose matrix is missing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneDof {
    pub k_n_per_m: Option<f64>,
    pub b_n_s_per_m: Option<f64>,
    pub m_kg: Option<f64>,
    pub zeta: Option<f64>,
    pub omega_n_rad_per_s: Option<f64>,
}

/// The 1-DoF model along a unit direction u (module docs): k = 1/(uᵀ C_x u), b = 1/(uᵀ B_x⁻¹ u),
/// m = 1/(uᵀ Λ⁻¹ u), then ζ = b/(2√(k m)) and ω_n = √(k/m) of m ẍ + b ẋ + k x = F.
pub fn one_dof(
    u: &Vector3<f64>,
    compliance: Option<&Matrix3<f64>>,
    mobility: Option<&Matrix3<f64>>,
    lambda_inv: &Matrix3<f64>,
) -> OneDof {
    let along = |a: &Matrix3<f64>| {
        let x = u.dot(&(a * u));
        (x > 0.0 && x.is_finite()).then(|| 1.0 / x)
    };
    let k = compliance.and_then(along);
    let b = mobility.and_then(along);
    let m = along(lambda_inv);
    let zeta = match (k, b, m) {
        (Some(k), Some(b), Some(m)) => Some(b / (2.0 * (k * m).sqrt())),
        _ => None,
    };
    let omega_n_rad_per_s = match (k, m) {
        (Some(k), Some(m)) => Some((k / m).sqrt()),
        _ => None,
    };
    OneDof {
        k_n_per_m: k,
        b_n_s_per_m: b,
        m_kg: m,
        zeta,
        omega_n_rad_per_s,
    }
}

/// Overshoot, ζ (from the overshoot and from the log decrement), ω_n and the peak of a step response x(t)
/// sampled at `t` (from the step), settling at `x_final`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    pub overshoot: f64,
    pub peak: f64,
    pub peak_time_s: f64,
    pub zeta_overshoot: Option<f64>,
    pub zeta_log_decrement: Option<f64>,
    pub omega_n: Option<f64>,
}

/// Below this fraction of x_f an overshoot or a maximum is not one (the settle criterion's residue and the
/// integrator's rounding are far below it).
const OVERSHOOT_THRESHOLD: f64 = 1e-3;

/// [`StepMetrics`] of a sampled step response (module docs, step 4).
pub fn step_metrics(t: &[f64], x: &[f64], x_final: f64) -> StepMetrics {
    let (mut peak, mut peak_time_s) = (f64::NEG_INFINITY, 0.0);
    for (&ti, &xi) in t.iter().zip(x) {
        if xi > peak {
            peak = xi;
            peak_time_s = ti;
        }
    }
    let overshoot = if x_final > 0.0 {
        ((peak - x_final) / x_final).max(0.0)
    } else {
        0.0
    };
    let has = overshoot > OVERSHOOT_THRESHOLD && overshoot < 1.0;
    let zeta_overshoot = has.then(|| damping_ratio_from_overshoot(overshoot));
    // successive maxima of e = x − x_f above the threshold
    let floor = OVERSHOOT_THRESHOLD * x_final.abs();
    let mut maxima: Vec<(f64, f64)> = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        let e = x[i] - x_final;
        if e > floor && x[i] > x[i - 1] && x[i] >= x[i + 1] {
            maxima.push((t[i], e));
            if maxima.len() == 2 {
                break;
            }
        }
    }
    let zeta_log_decrement = match maxima.as_slice() {
        [(_, e1), (_, e2)] => Some(damping_ratio_from_log_decrement((e1 / e2).ln())),
        _ => None,
    };
    // ω_d = π / t_peak: the first peak belongs to the mode that overshoots, while a later maximum may be a
    // slower mode's (a redundant arm's null space), so the spacing of maxima is not used for ω_n
    let omega_n = match zeta_overshoot {
        Some(z) if z < 1.0 && peak_time_s > 0.0 => Some(std::f64::consts::PI / peak_time_s / (1.0 - z * z).sqrt()),
        _ => None,
    };
    StepMetrics {
        overshoot,
        peak,
        peak_time_s,
        zeta_overshoot,
        zeta_log_decrement,
        omega_n,
    }
}

/// Hold every arm's targets at their values at `t_s` (module docs, step 1).
fn hold_targets(sim: &mut Simulation, t_s: f64) {
    for arm in &mut sim.arms {
        let n = arm.q0.len();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        arm.joint_target.sample(t_s, &mut q, &mut qd, &mut qdd);
        arm.joint_target = JointTrajectory::Constant { q };
        let p = arm.point_override.unwrap_or_else(|| arm.point_target.sample(t_s)).p;
        arm.point_target = PointTrajectory::Constant { p };
        arm.point_override = Some(PointSample::at_rest(p));
    }
}

/// Step `sim` until arm `a` has settled (module docs, step 2), calling `observe(t since start, site position)`
/// at every step (after `control`, so the kinematics are current); returns the time it took. On return the
/// state is the settled one with `control` applied (step1 current).
fn settle(
    sim: &mut Simulation,
    a: usize,
    crit: &SettleCriterion,
    phase: &str,
    mut observe: impl FnMut(f64, &Vector3<f64>),
) -> Result<f64, ProbeError> {
    let h = sim.engine.model.opt.timestep_s;
    let start = sim.time();
    let mut quiet_since: Option<f64> = None;
    let site = sim.arms[a].controller.arm.site;
    loop {
        sim.control();
        let t = sim.time();
        observe(t - start, &sim.engine.data.site_xpos[site]);
        let speed = sim.arms[a]
            .controller
            .arm
            .dofs
            .iter()
            .map(|&d| sim.engine.data.qvel[d].abs())
            .fold(0.0, |m: f64, v| if v.is_nan() { f64::NAN } else { m.max(v) });
        if speed < crit.max_joint_speed {
            let since = *quiet_since.get_or_insert(t);
            if t - since >= crit.hold_s - 0.5 * h {
                return Ok(t - start);
            }
        } else {
            quiet_since = None;
        }
        if t - start > crit.time_limit_s {
            return Err(ProbeError::NotSettled {
                arm: sim.arms[a].name().to_string(),
                phase: phase.to_string(),
                limit_s: crit.time_limit_s,
                speed,
                threshold: crit.max_joint_speed,
                hold_s: crit.hold_s,
            });
        }
        sim.integrate();
        if let Some(d) = &sim.divergence {
            return Err(diverged(phase, d));
        }
    }
}

fn diverged(phase: &str, d: &Divergence) -> ProbeError {
    ProbeError::Diverged {
        phase: phase.to_string(),
        time_s: d.time_s,
        divergence: d.to_string(),
    }
}

/// Run the probe (module docs) on `sim`, freshly built from its scenario.
pub fn probe(sim: &mut Simulation, spec: &ProbeSpec) -> Result<ProbeReport, ProbeError> {
    let a = sim
        .arms
        .iter()
        .position(|arm| arm.name() == spec.arm)
        .ok_or_else(|| ProbeError::UnknownArm {
            arm: spec.arm.clone(),
            known: sim
                .arms
                .iter()
                .map(|arm| format!("`{}`", arm.name()))
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    check_probe_vector("force", &spec.force_world_n, false)?;
    if let Some(tau) = &spec.torque_world_n_m {
        check_probe_vector("torque", tau, true)?;
    }
    let crit = &spec.settle;
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(crit.max_joint_speed) && positive(crit.hold_s) && positive(crit.time_limit_s)) {
        return Err(ProbeError::BadSettle {
            field: "settle",
            message: format!("{crit:?}: every value must be finite and > 0"),
        });
    }
    let h = sim.engine.model.opt.timestep_s;
    if crit.time_limit_s / h > 20_000_000.0 {
        return Err(ProbeError::BadSettle {
            field: "settle.time_limit_s",
            message: format!(
                "{} s is more than 20 million steps of {h} s per phase",
                crit.time_limit_s
            ),
        });
    }
    let duration = sim.scenario.duration;
    let hold_at_s = spec.hold_at_s.unwrap_or(duration);
    if !(hold_at_s.is_finite() && (0.0..=duration * (1.0 + 1e-12)).contains(&hold_at_s)) {
        return Err(ProbeError::BadHoldTime {
            value: hold_at_s,
            duration_s: duration,
        });
    }
    hold_targets(sim, hold_at_s);
    sim.external_wrench = None;
    let site = sim.arms[a].controller.arm.site;
    let arm_name = sim.arms[a].name().to_string();

    // 2. settle, and the prediction at rest
    let initial_settle_time_s = settle(sim, a, crit, "settling at the target", |_, _| {})?;
    let p_rest = sim.engine.data.site_xpos[site];
    let mut analysis = ArmEllipsoids::new(&sim.arms[a].controller, &sim.engine.model);
    let matrices: ArmMatrices = analysis.compute(&sim.engine.model, &sim.engine.data, &sim.arms[a].controller);
    let arm_run = &sim.arms[a];
    let controller = &arm_run.controller;
    let position_spring_force_at_rest_n = if controller.is_enabled(TermKind::Position) {
        (controller.gains.position.stiffness * (arm_run.p0.p - controller.diagnostics.p)).norm()
    } else {
        0.0
    };
    let orientation_error_at_rest_rad = if controller.is_enabled(TermKind::Orientation) {
        controller.diagnostics.theta
    } else {
        0.0
    };
    let mut notes = Vec::new();
    let k_x = matrices
        .stiffness_n_per_m()
        .map_err(|e| notes.push(format!("stiffness: {e}")))
        .ok();
    let b_x = matrices
        .damping_n_s_per_m()
        .map_err(|e| notes.push(format!("damping: {e}")))
        .ok();
    let lambda = matrices
        .inertia_kg()
        .map_err(|e| notes.push(format!("inertia: {e}")))
        .ok();
    if matrices.gravity_uncompensated {
        notes.push("the model has gravity that no term compensates: K_x leaves out its stiffness −∂g/∂q".into());
    }

    // 3 + 4. the static probes, the first one's rise being the step response
    let magnitude = spec.force_world_n.norm();
    let dirs = probe_directions(&spec.force_world_n);
    let every = ((crit.time_limit_s / h) as usize / MAX_STEP_SAMPLES).max(1);
    let (mut ts, mut xs) = (Vec::new(), Vec::new());
    let mut count = 0usize;
    let mut step_settle_time = 0.0;
    let mut displacements = [Vector3::zeros(); 3];
    for (i, u) in dirs.iter().enumerate() {
        let mut ends = [Vector3::zeros(); 2];
        for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
            let start_s = sim.time();
            sim.external_wrench = Some(ExternalWrench {
                site,
                force_world_n: u * (sign * magnitude),
                torque_world_n_m: Vector3::zeros(),
                profile: WrenchProfile::Step { start_s },
            });
            let phase = format!(
                "probe {} ({} N along ({:.3}, {:.3}, {:.3}))",
                i + 1,
                sign * magnitude,
                u[0],
                u[1],
                u[2]
            );
            let first = i == 0 && s == 0;
            let took = settle(sim, a, crit, &phase, |t, p| {
                if first {
                    if count.is_multiple_of(every) {
                        ts.push(t);
                        xs.push(u.dot(&(p - p_rest)));
                    }
                    count += 1;
                }
            })?;
            if first {
                step_settle_time = took;
            }
            ends[s] = sim.engine.data.site_xpos[site];
        }
        displacements[i] = (ends[0] - ends[1]) * 0.5;
    }
    sim.external_wrench = None;
    let x_mat = Matrix3::from_columns(&displacements);
    let f_mat = Matrix3::from_columns(&dirs) * magnitude;
    let det = x_mat.determinant();
    let measured = x_mat
        .try_inverse()
        .filter(|_| det.is_finite() && det != 0.0)
        .map(|inv| f_mat * inv)
        .ok_or(ProbeError::SingularDisplacements { det })?;
    let stiffness_relative_error = k_x.map(|k| (measured - k).norm() / k.norm());

    // the step response against the 1-DoF model along u₁
    let u1 = dirs[0];
    let x_final = xs.last().copied().unwrap_or(0.0);
    let metrics = step_metrics(&ts, &xs, x_final);
    let compliance = matrices.compliance_m_per_n.ok().filter(|_| k_x.is_some());
    let mobility = matrices.mobility_m_per_n_s.ok().filter(|_| b_x.is_some());
    let model_1dof = one_dof(&u1, compliance.as_ref(), mobility.as_ref(), &matrices.lambda_inv_per_kg);
    let (zeta, wn) = (model_1dof.zeta, model_1dof.omega_n_rad_per_s);
    let measured_k_u = 1.0 / u1.dot(&(measured.try_inverse().unwrap_or(Matrix3::zeros()) * u1));
    let step = StepResponse {
        direction: arr(&u1),
        final_displacement_m: x_final,
        peak_displacement_m: metrics.peak,
        peak_time_s: metrics.peak_time_s,
        settle_time_s: step_settle_time,
        overshoot: Compared {
            measured: Some(metrics.overshoot),
            predicted: zeta.map(overshoot_of_damping_ratio),
        },
        damping_ratio_log_decrement: metrics.zeta_log_decrement,
        stiffness_along_n_per_m: Compared {
            measured: measured_k_u.is_finite().then_some(measured_k_u),
            predicted: model_1dof.k_n_per_m,
        },
        damping_along_n_s_per_m: model_1dof.b_n_s_per_m,
        mass_along_kg: model_1dof.m_kg,
    };

    // the torque probe
    let torque = match spec.torque_world_n_m {
        Some(tau) if tau.norm() > 0.0 => {
            let mut ends = [(Vector3::zeros(), Matrix3::identity()); 2];
            for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
                sim.external_wrench = Some(ExternalWrench {
                    site,
                    force_world_n: Vector3::zeros(),
                    torque_world_n_m: tau * sign,
                    profile: WrenchProfile::Constant,
                });
                let phase = format!("torque probe ({sign:+} τ)");
                settle(sim, a, crit, &phase, |_, _| {})?;
                ends[s] = (sim.engine.data.site_xpos[site], sim.engine.data.site_xmat[site]);
            }
            sim.external_wrench = None;
            let (theta, axis) = axis_angle(&(ends[0].1 * ends[1].1.transpose()));
            let rotation = axis * (theta * 0.5);
            let displacement = (ends[0].0 - ends[1].0) * 0.5;
            let predicted = torque_prediction(&analysis, &tau);
            Some(TorqueProbe {
                torque_n_m: arr(&tau),
                rotation_rad: arr(&rotation),
                displacement_m: arr(&displacement),
                predicted_rotation_rad: predicted.map(|(r, _)| arr(&r)),
                predicted_displacement_m: predicted.map(|(_, d)| arr(&d)),
            })
        }
        _ => None,
    };

    Ok(ProbeReport {
        scenario: sim.scenario.name.clone(),
        arm: arm_name,
        site: sim.engine.model.sites[site].name.clone(),
        hold_at_s,
        force_magnitude_n: magnitude,
        directions: dirs.map(|u| arr(&u)),
        initial_settle_time_s,
        site_at_rest_m: arr(&p_rest),
        position_spring_force_at_rest_n,
        orientation_error_at_rest_rad,
        displacements_m: displacements.map(|d| arr(&d)),
        measured_stiffness: rows(&measured),
        predicted_stiffness: k_x.as_ref().map(rows),
        stiffness_relative_error,
        predicted_damping: b_x.as_ref().map(rows),
        predicted_inertia: lambda.as_ref().map(rows),
        prediction_notes: notes,
        gravity_uncompensated: matrices.gravity_uncompensated,
        step,
        damping_ratio: Compared {
            measured: metrics.zeta_overshoot,
            predicted: zeta,
        },
        natural_frequency_rad_per_s: Compared {
            measured: metrics.omega_n,
            predicted: wn,
        },
        torque,
        step_samples: ts.iter().zip(&xs).map(|(&t, &x)| [t, x]).collect(),
    })
}

/// The site's (rotation, displacement) under a torque τ from the 6-D compliance [J_p; J_ω] K_eff⁻¹ [J_p; J_ω]ᵀ
/// at the settled posture of the last [`ArmEllipsoids::compute`]; `None` when it is unbounded.
pub fn torque_prediction(analysis: &ArmEllipsoids, tau: &Vector3<f64>) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let (k_eff, _) = analysis.joint_space();
    let (jp, jr) = analysis.jacobians();
    let n = k_eff.nrows();
    let j6 = DMatrix::from_fn(6, n, |r, c| if r < 3 { jp[(r, c)] } else { jr[(r - 3, c)] });
    let (mut factor, mut solved, mut c6) = (DMatrix::zeros(n, n), DMatrix::zeros(n, 6), DMatrix::zeros(6, 6));
    cartesian_compliance("K_eff", k_eff, &j6, &mut factor, &mut solved, &mut c6).ok()?;
    let w = nalgebra::DVector::from_column_slice(&[0.0, 0.0, 0.0, tau[0], tau[1], tau[2]]);
    let out = c6 * w;
    Some((
        Vector3::new(out[3], out[4], out[5]),
        Vector3::new(out[0], out[1], out[2]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_are_orthonormal_and_the_first_is_the_force() {
        for v in [Vector3::new(0.0, 0.0, -3.0), Vector3::new(1.0, 2.0, 0.5), Vector3::x()] {
            let d = probe_directions(&v);
            assert!((d[0] - v.normalize()).norm() < 1e-15);
            let m = Matrix3::from_columns(&d);
            assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14);
            assert!((m.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn damping_ratio_formulas_invert_each_other() {
        for zeta in [0.05, 0.2, 0.5, 0.9] {
            let os = overshoot_of_damping_ratio(zeta);
            assert!((damping_ratio_from_overshoot(os) - zeta).abs() < 1e-12);
        }
        // ζ = 0.1: successive maxima of e^(−ζωt) cos(ω_d t) are e^(−ζ ω_n T_d) apart, δ = 2πζ/√(1 − ζ²)
        let zeta: f64 = 0.1;
        let delta = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
        assert!((damping_ratio_from_log_decrement(delta) - zeta).abs() < 1e-12);
    }

    #[test]
    fn step_metrics_of_an_exact_second_order_response() {
        // x(t) = x_f (1 − e^(−ζω t)(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)), ζ = 0.2, ω_n = 10 rad/s, sampled at 0.1 ms
        let (zeta, wn, xf) = (0.2f64, 10.0f64, 0.004);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let t: Vec<f64> = (0..40_000).map(|i| i as f64 * 1e-4).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                xf * (1.0
                    - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()))
            })
            .collect();
        let m = step_metrics(&t, &x, xf);
        // 1e-3 relative: the peak is found on a 0.1 ms grid, ω_d t_p = π known to ω_d · 0.05 ms
        assert!((m.overshoot - overshoot_of_damping_ratio(zeta)).abs() < 1e-3 * m.overshoot);
        assert!((m.zeta_overshoot.unwrap() - zeta).abs() < 1e-3);
        assert!((m.zeta_log_decrement.unwrap() - zeta).abs() < 1e-3);
        assert!((m.omega_n.unwrap() - wn).abs() < 1e-2);
        // an overdamped response has no overshoot and no ζ from it
        let slow: Vec<f64> = t.iter().map(|&t| xf * (1.0 - (-5.0 * t).exp())).collect();
        let m = step_metrics(&t, &slow, xf);
        assert_eq!((m.overshoot, m.zeta_overshoot, m.omega_n), (0.0, None, None));
    }
}
