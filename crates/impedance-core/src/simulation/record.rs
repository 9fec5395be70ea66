//! The rows of `trajectory.csv`. Columns, in this order:
//! - `t`;
//! - for every hinge and slide joint in model order `q.<joint>`, `dq.<joint>`;
//! - for every actuated joint (actuator order) `tau.<joint>` (the applied torque, gear · clamped control) and, when
//!   its arm has a joint term, `q0.<joint>`;
//! - for every arm's end-effector site `p.<site>.x/.y/.z`; when the arm has a task-space target (position or
//!   operational space term) `p0.<site>.x/.y/.z`; `det_lambda_inv.<site>` (det(Jp M⁻¹ Jpᵀ), always); with an
//!   orientation term `ori_err.<site>` (‖R_cᵀR_d − I‖, Frobenius);
//! - for every term the arm's scenario configures (enabled or not) `tau_term.<arm>.<term>.<joint>`;
//! - for every sensor the model computes, in model order, `sensor.<name>` (one value) or `sensor.<name>.<k>`
//!   (k = 0 … dim − 1), an unnamed sensor by its index (`sensor.<i>`); types this engine does not compute
//!   (NaN in `sensordata`) get no column. Position and velocity sensors are those of the row's state; the
//!   acceleration-stage ones (touch, force, torque, actuatorfrc) are those of the last acceleration stage, the
//!   previous step's (as MuJoCo's `sensordata` after `mj_step1`).
//!
//! A row is the state at time t together with the targets and torques computed from it, so record after
//! [`super::Simulation::control`] and before [`super::Simulation::integrate`].

use super::Simulation;
use crate::control::TermKind;
use crate::model::JointKind;
use std::io::Write;

/// An arm of the running scenario: an index into [`Simulation::arms`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ArmId(pub usize);

/// A sensor of the model: an index into [`crate::Model::sensors`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SensorId(pub usize);

/// A world axis of a position column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// One column of the recording, as a typed id: built from the model's joints and actuators and the scenario's
/// arms ([`Recorder::new`]), shared by the CSV writer, the plots, the app and the tests. Its CSV name is
/// [`Recorder::name_of`]; asking a recorder for a column it does not have is an error ([`MissingColumn`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Column {
    Time,
    /// Position / velocity of a hinge or slide joint (index into the model's joints).
    Qpos {
        joint: usize,
    },
    Qvel {
        joint: usize,
    },
    /// The generalised force of an actuator (gear · its force) on its joint or tendon.
    Torque {
        actuator: usize,
    },
    /// The joint target q₀ of joint `k` of an arm with a joint term.
    Q0 {
        arm: ArmId,
        k: usize,
    },
    /// The end-effector point and its task-space target.
    P {
        arm: ArmId,
        axis: Axis,
    },
    P0 {
        arm: ArmId,
        axis: Axis,
    },
    DetLambdaInv {
        arm: ArmId,
    },
    OriErr {
        arm: ArmId,
    },
    /// One term's torque on joint `k` of an arm.
    TermTorque {
        arm: ArmId,
        term: TermKind,
        k: usize,
    },
    /// Value `k` of a sensor (`sensordata[adr + k]`).
    Sensor {
        sensor: SensorId,
        k: usize,
    },
}

/// A column the recording does not have (its arm has no such term, the joint is not an arm's).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the recording has no column {column:?}")]
pub struct MissingColumn {
    pub column: Column,
}

/// Recorded rows in memory (kept whole, so a run that diverges keeps everything up to that point).
#[derive(Debug, Clone)]
pub struct Recorder {
    /// The CSV names, one per column.
    pub columns: Vec<String>,
    /// The typed ids, one per column.
    pub ids: Vec<Column>,
    /// Row-major values, `columns.len()` per row.
    values: Vec<f64>,
}

impl Recorder {
    pub fn new(sim: &Simulation) -> Recorder {
        let model = &sim.engine.model;
        let mut ids = vec![Column::Time];
        for (j, joint) in model.joints.iter().enumerate() {
            if matches!(joint.kind, JointKind::Hinge | JointKind::Slide) {
                ids.push(Column::Qpos { joint: j });
                ids.push(Column::Qvel { joint: j });
            }
        }
        for a in 0..model.actuators.len() {
            ids.push(Column::Torque { actuator: a });
            for (i, arm) in sim.arms.iter().enumerate() {
                if let Some(k) = arm.controller.arm.actuators.iter().position(|&x| x == a)
                    && arm.has(TermKind::Joint)
                {
                    ids.push(Column::Q0 { arm: ArmId(i), k });
                }
            }
        }
        for (i, arm) in sim.arms.iter().enumerate() {
            let arm_id = ArmId(i);
            ids.extend(Axis::ALL.map(|axis| Column::P { arm: arm_id, axis }));
            if arm.has_point_target() {
                ids.extend(Axis::ALL.map(|axis| Column::P0 { arm: arm_id, axis }));
            }
            ids.push(Column::DetLambdaInv { arm: arm_id });
            if arm.has(TermKind::Orientation) {
                ids.push(Column::OriErr { arm: arm_id });
            }
        }
        for (i, arm) in sim.arms.iter().enumerate() {
            for &term in &arm.terms {
                for k in 0..arm.controller.arm.n() {
                    ids.push(Column::TermTorque { arm: ArmId(i), term, k });
                }
            }
        }
        for (i, sensor) in model.sensors.iter().enumerate() {
            if !matches!(sensor.kind, crate::model::SensorKind::Unsupported { .. }) {
                ids.extend((0..sensor.dim).map(|k| Column::Sensor { sensor: SensorId(i), k }));
            }
        }
        Recorder {
            columns: ids.iter().map(|&c| Recorder::name_of(sim, c)).collect(),
            ids,
            values: Vec::new(),
        }
    }

    /// The CSV name of a column: `t`, `q.<joint>`, `dq.<joint>`, `tau.<joint or tendon>`, `q0.<joint>`,
    /// `p.<site>.<axis>`, `p0.<site>.<axis>`, `det_lambda_inv.<site>`, `ori_err.<site>`,
    /// `tau_term.<arm>.<term>.<joint>`, `sensor.<name>[.<k>]` — the one place these names are made.
    pub fn name_of(sim: &Simulation, column: Column) -> String {
        let model = &sim.engine.model;
        let arm = |a: ArmId| &sim.arms[a.0].controller.arm;
        let site = |a: ArmId| &model.sites[arm(a).site].name;
        let arm_joint = |a: ArmId, k: usize| &model.joints[arm(a).joints[k]].name;
        match column {
            Column::Time => "t".into(),
            Column::Qpos { joint } => format!("q.{}", model.joints[joint].name),
            Column::Qvel { joint } => format!("dq.{}", model.joints[joint].name),
            Column::Torque { actuator } => {
                let target = match model.actuators[actuator].transmission {
                    crate::model::Transmission::Joint(j) => &model.joints[j].name,
                    crate::model::Transmission::Tendon(t) => &model.tendons[t].name,
                };
                format!("tau.{target}")
            }
            Column::Q0 { arm: a, k } => format!("q0.{}", arm_joint(a, k)),
            Column::P { arm: a, axis } => format!("p.{}.{}", site(a), axis.name()),
            Column::P0 { arm: a, axis } => format!("p0.{}.{}", site(a), axis.name()),
            Column::DetLambdaInv { arm: a } => format!("det_lambda_inv.{}", site(a)),
            Column::OriErr { arm: a } => format!("ori_err.{}", site(a)),
            Column::TermTorque { arm: a, term, k } => {
                format!("tau_term.{}.{}.{}", arm(a).name, term.name(), arm_joint(a, k))
            }
            Column::Sensor { sensor, k } => {
                let s = &model.sensors[sensor.0];
                let name = if s.name.is_empty() {
                    sensor.0.to_string()
                } else {
                    s.name.clone()
                };
                if s.dim == 1 {
                    format!("sensor.{name}")
                } else {
                    format!("sensor.{name}.{k}")
                }
            }
        }
    }

    /// Where a column is, or [`MissingColumn`].
    pub fn index_of(&self, column: Column) -> Result<usize, MissingColumn> {
        self.ids
            .iter()
            .position(|&c| c == column)
            .ok_or(MissingColumn { column })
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
        for &column in &self.ids {
            out.push(value_of(sim, column));
        }
    }

    pub fn rows(&self) -> usize {
        self.values.len() / self.columns.len()
    }

    /// The values of one column over all rows.
    pub fn values(&self, column: Column) -> Result<Vec<f64>, MissingColumn> {
        let c = self.index_of(column)?;
        Ok(self
            .values
            .iter()
            .skip(c)
            .step_by(self.columns.len())
            .copied()
            .collect())
    }

    /// The values of the column of a CSV name over all rows (for tests and tools that read names).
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

/// A column's value at the current step (state at t, targets and torques computed from it).
pub fn value_of(sim: &Simulation, column: Column) -> f64 {
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    match column {
        Column::Time => data.time,
        Column::Qpos { joint } => data.qpos[model.joints[joint].qpos_adr],
        Column::Qvel { joint } => data.qvel[model.joints[joint].dof],
        // the actuator's generalised force on its joint (or tendon) for the current control and state: gear ·
        // clamped control for a motor, gear · the servo's force otherwise
        Column::Torque { actuator: a } => {
            let act = &model.actuators[a];
            let force = crate::dynamics::actuation::actuator_force(
                act,
                data.ctrl[a],
                data.actuator_length[a],
                data.actuator_velocity[a],
            );
            act.gear * force
        }
        Column::Q0 { arm, k } => sim.arms[arm.0].q0[k],
        Column::P { arm, axis } => sim.arms[arm.0].controller.diagnostics.p[axis.index()],
        Column::P0 { arm, axis } => sim.arms[arm.0].p0.p[axis.index()],
        Column::DetLambdaInv { arm } => sim.arms[arm.0].controller.diagnostics.det_lambda_inv,
        Column::OriErr { arm } => sim.arms[arm.0].controller.diagnostics.ori_err,
        Column::TermTorque { arm, term, k } => sim.arms[arm.0].controller.term(term)[k],
        Column::Sensor { sensor, k } => data.sensordata[model.sensors[sensor.0].adr + k],
    }
}
