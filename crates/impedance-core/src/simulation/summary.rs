//! `summary.json`: the numbers a reader of the report checks, accumulated over every step (not just the
//! recorded rows): task error per site (overall and per period of a periodic target), orientation error, the
//! smallest det(Λ⁻¹), the final joint error, per-period joint drift ‖q(t + T) − q(t)‖, joint-limit contacts with
//! their first time, the largest torque, and whether and when the run diverged.

use super::{Divergence, Simulation};
use crate::control::TermKind;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub duration_s: f64,
    /// Time reached (less than the duration when the run diverged).
    pub simulated_s: f64,
    pub steps: usize,
    pub completed: bool,
    pub unstable: Option<Divergence>,
    pub max_abs_torque_nm: f64,
    pub arms: BTreeMap<String, ArmSummary>,
    /// Joints that pressed a limit: when first, and for how many steps.
    pub joint_limit_contacts: BTreeMap<String, LimitContact>,
    /// Each field above that holds a number that is not finite (JSON writes it as `null`), with why: e.g.
    /// `arms.right.task_error.rms: not finite (the run diverged at t = 0.52 s)`. Absent when all are finite.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_finite: Vec<String>,
}

impl Summary {
    /// The paths of the fields holding a non-finite number, each with the reason ([`Self::not_finite`]).
    fn find_not_finite(&self) -> Vec<String> {
        let why = match &self.unstable {
            Some(d) => format!("the run diverged at t = {} s", crate::numbers::Num(d.time_s)),
            None => "an overflow in the run's numbers".to_string(),
        };
        let mut out = Vec::new();
        let mut check = |path: String, x: f64| {
            if !x.is_finite() {
                out.push(format!("{path}: not finite ({why}); written as null"));
            }
        };
        check("max_abs_torque_nm".into(), self.max_abs_torque_nm);
        for (name, a) in &self.arms {
            let stats = |check: &mut dyn FnMut(String, f64), path: String, e: &ErrorStats| {
                check(format!("{path}.rms"), e.rms);
                check(format!("{path}.max"), e.max);
                check(format!("{path}.mean"), e.mean);
            };
            if let Some(e) = &a.task_error {
                stats(&mut check, format!("arms.{name}.task_error"), e);
            }
            for (k, e) in a.task_error_per_period.iter().enumerate() {
                stats(&mut check, format!("arms.{name}.task_error_per_period[{k}]"), e);
            }
            if let Some(e) = &a.orientation_error {
                stats(&mut check, format!("arms.{name}.orientation_error"), e);
            }
            check(format!("arms.{name}.min_det_lambda_inv"), a.min_det_lambda_inv);
            if let Some(e) = a.final_joint_error_rad {
                check(format!("arms.{name}.final_joint_error_rad"), e);
            }
            for (k, d) in a.per_period_drift_rad.iter().enumerate() {
                check(format!("arms.{name}.per_period_drift_rad[{k}]"), *d);
            }
            check(format!("arms.{name}.max_abs_torque_nm"), a.max_abs_torque_nm);
        }
        out
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArmSummary {
    pub site: String,
    /// ‖p − p0‖ statistics, with a task-space target.
    pub task_error: Option<ErrorStats>,
    /// The same per period of a periodic target (a circle), full periods only.
    pub task_error_per_period: Vec<ErrorStats>,
    pub orientation_error: Option<ErrorStats>,
    pub min_det_lambda_inv: f64,
    /// ‖q − q0‖ over the arm's joints at the end, with a joint term.
    pub final_joint_error_rad: Option<f64>,
    /// ‖q(kT) − q((k − 1)T)‖ for k = 1, 2, … with a periodic target of period T.
    pub per_period_drift_rad: Vec<f64>,
    pub max_abs_torque_nm: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    pub rms: f64,
    pub max: f64,
    pub mean: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimitContact {
    pub first_time_s: f64,
    pub steps: usize,
}

#[derive(Debug, Clone, Default)]
struct Stats {
    n: usize,
    sum: f64,
    sum_sq: f64,
    max: f64,
}

impl Stats {
    fn add(&mut self, e: f64) {
        self.n += 1;
        self.sum += e;
        self.sum_sq += e * e;
        self.max = if e.is_nan() { f64::NAN } else { self.max.max(e) };
    }
    fn get(&self) -> Option<ErrorStats> {
        (self.n > 0).then(|| {
            let n = self.n as f64;
            ErrorStats {
                rms: (self.sum_sq / n).sqrt(),
                max: self.max,
                mean: self.sum / n,
            }
        })
    }
}

#[derive(Debug, Clone)]
struct ArmAccumulator {
    task: Stats,
    task_period: Vec<Stats>,
    orientation: Stats,
    min_det: f64,
    max_torque: f64,
    /// Period of the task target in steps, and q at each period boundary.
    period_steps: Option<usize>,
    q_at_periods: Vec<Vec<f64>>,
}

/// Collects a [`Summary`] step by step: call [`SummaryBuilder::observe`] where a row would be recorded.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    arms: Vec<ArmAccumulator>,
    limits: BTreeMap<String, LimitContact>,
    max_torque: f64,
    steps: usize,
}

impl SummaryBuilder {
    pub fn new(sim: &Simulation) -> SummaryBuilder {
        let h = sim.engine.model.opt.timestep_s;
        let arms = sim
            .arms
            .iter()
            .map(|arm| ArmAccumulator {
                task: Stats::default(),
                task_period: Vec::new(),
                orientation: Stats::default(),
                min_det: f64::INFINITY,
                max_torque: 0.0,
                period_steps: arm
                    .point_target
                    .period()
                    .filter(|_| arm.has_point_target())
                    .map(|t| (t / h).round() as usize)
                    .filter(|&n| n > 0),
                q_at_periods: Vec::new(),
            })
            .collect();
        SummaryBuilder {
            arms,
            limits: BTreeMap::new(),
            max_torque: 0.0,
            steps: 0,
        }
    }

    /// Take in the state at time t with the targets and torques computed from it.
    pub fn observe(&mut self, sim: &Simulation) {
        let data = &sim.engine.data;
        for (arm, acc) in sim.arms.iter().zip(&mut self.arms) {
            let d = &arm.controller.diagnostics;
            if arm.has_point_target() {
                let e = (d.p - arm.p0.p).norm();
                acc.task.add(e);
                if let Some(n) = acc.period_steps {
                    let k = self.steps / n;
                    if acc.task_period.len() <= k {
                        acc.task_period.resize(k + 1, Stats::default());
                    }
                    acc.task_period[k].add(e);
                }
            }
            if let Some(n) = acc.period_steps
                && self.steps.is_multiple_of(n)
            {
                acc.q_at_periods
                    .push(arm.controller.arm.qpos.iter().map(|&i| data.qpos[i]).collect());
            }
            if arm.has(TermKind::Orientation) {
                acc.orientation.add(d.ori_err);
            }
            acc.min_det = acc.min_det.min(d.det_lambda_inv);
            let m = arm.controller.tau.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            acc.max_torque = acc.max_torque.max(m);
            self.max_torque = self.max_torque.max(m);
        }
        let model = &sim.engine.model;
        let rows = &data.efc;
        for r in 0..rows.n {
            // joint-limit rows only (equality and tendon-limit rows have no joint)
            let crate::dynamics::RowKind::JointLimit(j) = rows.kind[r] else {
                continue;
            };
            let name = &model.joints[j].name;
            self.limits
                .entry(name.clone())
                .and_modify(|c| c.steps += 1)
                .or_insert(LimitContact {
                    first_time_s: data.time,
                    steps: 1,
                });
        }
        self.steps += 1;
    }

    pub fn finish(mut self, sim: &Simulation) -> Summary {
        let data = &sim.engine.data;
        // the state reached after the last step closes the last full period
        for (arm, acc) in sim.arms.iter().zip(&mut self.arms) {
            if let Some(n) = acc.period_steps
                && self.steps.is_multiple_of(n)
                && sim.divergence.is_none()
            {
                acc.q_at_periods
                    .push(arm.controller.arm.qpos.iter().map(|&i| data.qpos[i]).collect());
            }
        }
        let mut arms = BTreeMap::new();
        for (arm, acc) in sim.arms.iter().zip(self.arms) {
            let q: Vec<f64> = arm.controller.arm.qpos.iter().map(|&i| data.qpos[i]).collect();
            let final_joint_error_rad = arm.has(TermKind::Joint).then(|| {
                q.iter()
                    .zip(&arm.q0)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            });
            let per_period_drift_rad = acc
                .q_at_periods
                .windows(2)
                .map(|w| {
                    w[0].iter()
                        .zip(&w[1])
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .collect();
            // full periods only: the last, partial one is left out
            let full = acc.period_steps.map_or(0, |n| self.steps / n);
            arms.insert(
                arm.name().to_string(),
                ArmSummary {
                    site: sim.engine.model.sites[arm.controller.arm.site].name.clone(),
                    task_error: acc.task.get(),
                    task_error_per_period: acc.task_period.iter().take(full).filter_map(Stats::get).collect(),
                    orientation_error: acc.orientation.get(),
                    min_det_lambda_inv: acc.min_det,
                    final_joint_error_rad,
                    per_period_drift_rad,
                    max_abs_torque_nm: acc.max_torque,
                },
            );
        }
        let mut summary = Summary {
            scenario: sim.scenario.name.clone(),
            duration_s: sim.scenario.duration,
            simulated_s: data.time,
            steps: self.steps,
            completed: sim.divergence.is_none(),
            unstable: sim.divergence.clone(),
            max_abs_torque_nm: self.max_torque,
            arms,
            joint_limit_contacts: self.limits,
            not_finite: Vec::new(),
        };
        summary.not_finite = summary.find_not_finite();
        summary
    }
}

#[cfg(test)]
mod tests {
    //! A summary's non-finite numbers (null in JSON) are each named with the reason.
    use super::*;

    #[test]
    fn a_not_finite_number_is_named_with_why() {
        let e = ErrorStats {
            rms: f64::NAN,
            max: 0.1,
            mean: f64::INFINITY,
        };
        let arm = ArmSummary {
            site: "s".into(),
            task_error: Some(e),
            task_error_per_period: vec![],
            orientation_error: None,
            min_det_lambda_inv: 1.0,
            final_joint_error_rad: None,
            per_period_drift_rad: vec![0.0, f64::NAN],
            max_abs_torque_nm: 2.0,
        };
        let mut s = Summary {
            scenario: "x".into(),
            duration_s: 1.0,
            simulated_s: 0.5,
            steps: 500,
            completed: false,
            unstable: Some(Divergence {
                time_s: 0.5,
                message: "m".into(),
                term: "right.joint".into(),
                term_max_abs_torque_nm: 1.0,
            }),
            max_abs_torque_nm: 2.0,
            arms: [("right".to_string(), arm)].into_iter().collect(),
            joint_limit_contacts: BTreeMap::new(),
            not_finite: Vec::new(),
        };
        s.not_finite = s.find_not_finite();
        assert_eq!(
            s.not_finite,
            [
                "arms.right.task_error.rms: not finite (the run diverged at t = 0.5 s); written as null",
                "arms.right.task_error.mean: not finite (the run diverged at t = 0.5 s); written as null",
                "arms.right.per_period_drift_rad[1]: not finite (the run diverged at t = 0.5 s); written as null",
            ]
        );
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["arms"]["right"]["task_error"]["rms"].is_null());
        assert_eq!(json["not_finite"].as_array().map(Vec::len), Some(3));
    }
}
