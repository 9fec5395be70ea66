//! The rows of `trajectory.csv`. Columns, in this order:
//! - `t`;
//! - for every joint in model order `q.<joint>`, `dq.<joint>`;
//! - for every actuated joint (actuator order) `tau.<joint>` (the applied torque, gear · clamped control) and, when
//!   its arm has a joint term, `q0.<joint>`;
//! - for every arm's end-effector site `p.<site>.x/.y/.z`; when the arm has a task-space target (position or
//!   operational space term) `p0.<site>.x/.y/.z`; `det_lambda_inv.<site>` (det(Jp M⁻¹ Jpᵀ), always); with an
//!   orientation term `ori_err.<site>` (‖R_cᵀR_d − I‖, Frobenius);
//! - for every term the arm's scenario configures (enabled or not) `tau_term.<arm>.<term>.<joint>`.
//!
//! A row is the state at time t together with the targets and torques computed from it, so record after
//! [`super::Simulation::control`] and before [`super::Simulation::integrate`].

use super::Simulation;
use crate::control::{ARM_JOINTS, TermKind};
use std::io::Write;

/// What a column holds, resolved once so recording a row is a walk over this list.
#[derive(Debug, Clone, Copy)]
enum Source {
    Time,
    Qpos(usize),
    Qvel(usize),
    Torque(usize),
    Q0 { arm: usize, k: usize },
    P { arm: usize, axis: usize },
    P0 { arm: usize, axis: usize },
    DetLambdaInv(usize),
    OriErr(usize),
    TermTorque { arm: usize, term: TermKind, k: usize },
}

/// Recorded rows in memory (kept whole, so a run that diverges keeps everything up to that point).
#[derive(Debug, Clone)]
pub struct Recorder {
    pub columns: Vec<String>,
    sources: Vec<Source>,
    /// Row-major values, `columns.len()` per row.
    values: Vec<f64>,
}

impl Recorder {
    pub fn new(sim: &Simulation) -> Recorder {
        let model = &sim.engine.model;
        let mut columns = vec!["t".to_string()];
        let mut sources = vec![Source::Time];
        let mut push = |name: String, source: Source| {
            columns.push(name);
            sources.push(source);
        };
        for j in &model.joints {
            push(format!("q.{}", j.name), Source::Qpos(j.qpos_adr));
            push(format!("dq.{}", j.name), Source::Qvel(j.dof));
        }
        for (a, act) in model.actuators.iter().enumerate() {
            let target = match act.transmission {
                crate::model::Transmission::Joint(j) => &model.joints[j].name,
                crate::model::Transmission::Tendon(t) => &model.tendons[t].name,
            };
            push(format!("tau.{target}"), Source::Torque(a));
            for (i, arm) in sim.arms.iter().enumerate() {
                if let Some(k) = arm.controller.arm.actuators.iter().position(|&x| x == a)
                    && arm.has(TermKind::Joint)
                {
                    push(format!("q0.{target}"), Source::Q0 { arm: i, k });
                }
            }
        }
        for (i, arm) in sim.arms.iter().enumerate() {
            let site = &model.sites[arm.controller.arm.site].name;
            for (axis, c) in ["x", "y", "z"].iter().enumerate() {
                push(format!("p.{site}.{c}"), Source::P { arm: i, axis });
            }
            if arm.has_point_target() {
                for (axis, c) in ["x", "y", "z"].iter().enumerate() {
                    push(format!("p0.{site}.{c}"), Source::P0 { arm: i, axis });
                }
            }
            push(format!("det_lambda_inv.{site}"), Source::DetLambdaInv(i));
            if arm.has(TermKind::Orientation) {
                push(format!("ori_err.{site}"), Source::OriErr(i));
            }
        }
        for (i, arm) in sim.arms.iter().enumerate() {
            for &term in &arm.terms {
                for (k, j) in ARM_JOINTS.iter().enumerate() {
                    push(
                        format!("tau_term.{}.{}.{}_{j}", arm.name(), term.name(), arm.name()),
                        Source::TermTorque { arm: i, term, k },
                    );
                }
            }
        }
        Recorder {
            columns,
            sources,
            values: Vec::new(),
        }
    }

    /// Append one row of values (one per column) computed elsewhere ([`Self::row_into`]).
    pub fn push_values(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.values.extend_from_slice(row);
    }

    /// Keep every other row (the first, third, …), halving the memory a bounded copy of a long run takes.
    pub fn keep_every_other_row(&mut self) {
        let n = self.columns.len();
        let rows = self.rows();
        for r in 1..rows.div_ceil(2) {
            self.values.copy_within(2 * r * n..(2 * r + 1) * n, r * n);
        }
        self.values.truncate(rows.div_ceil(2) * n);
    }

    /// Append the current row's values (one per column) to `out`, without keeping them: for callers that hold
    /// rows themselves (the app's bounded history).
    pub fn row_into(&self, sim: &Simulation, out: &mut Vec<f64>) {
        let (model, data) = (&sim.engine.model, &sim.engine.data);
        for source in &self.sources {
            let v = match *source {
                Source::Time => data.time,
                Source::Qpos(i) => data.qpos[i],
                Source::Qvel(i) => data.qvel[i],
                // the actuator's generalised force on its joint (or tendon) for the current control and state:
                // gear · clamped control for a motor, gear · the servo's force otherwise
                Source::Torque(a) => {
                    let act = &model.actuators[a];
                    let force = crate::dynamics::actuation::actuator_force(
                        act,
                        data.ctrl[a],
                        data.actuator_length[a],
                        data.actuator_velocity[a],
                    );
                    act.gear * force
                }
                Source::Q0 { arm, k } => sim.arms[arm].q0[k],
                Source::P { arm, axis } => sim.arms[arm].controller.diagnostics.p[axis],
                Source::P0 { arm, axis } => sim.arms[arm].p0.p[axis],
                Source::DetLambdaInv(arm) => sim.arms[arm].controller.diagnostics.det_lambda_inv,
                Source::OriErr(arm) => sim.arms[arm].controller.diagnostics.ori_err,
                Source::TermTorque { arm, term, k } => sim.arms[arm].controller.term(term)[k],
            };
            out.push(v);
        }
    }

    pub fn rows(&self) -> usize {
        self.values.len() / self.columns.len()
    }

    /// The values of one column over all rows.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.columns.iter().position(|n| n == name)?;
        Some(
            self.values
                .iter()
                .skip(c)
                .step_by(self.columns.len())
                .copied()
                .collect(),
        )
    }

    /// CSV with a header line; floats in Rust's shortest round-trip form (full precision, `.` decimal).
    pub fn write_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        self.write_csv_rows(w, self.values.chunks(self.columns.len()))
    }

    /// [`Self::write_csv`] of rows held elsewhere (each `columns.len()` values, as [`Self::row_into`] gives them).
    pub fn write_csv_rows<'a>(
        &self,
        w: &mut impl Write,
        rows: impl IntoIterator<Item = &'a [f64]>,
    ) -> std::io::Result<()> {
        writeln!(w, "{}", self.columns.join(","))?;
        for row in rows {
            Recorder::write_csv_row(w, row)?;
        }
        Ok(())
    }

    /// One CSV line of values, in [`Self::write_csv`]'s number format.
    pub fn write_csv_row(w: &mut impl Write, row: &[f64]) -> std::io::Result<()> {
        let mut first = true;
        for v in row {
            if !first {
                w.write_all(b",")?;
            }
            first = false;
            write!(w, "{v:?}")?;
        }
        w.write_all(b"\n")
    }
}
