//! The side panel's per-arm editors: term switches, K and B (scalar × I, or per-axis diagonal), the damping
//! ratio ζ next to B, and the virtual trajectory's parameters. Every edit is applied to a copy, checked
//! (`ArmController::validate`: SPD gains, `validate()` of the trajectory) and only then written back, so an
//! invalid value never reaches the simulation; slider ranges keep the values positive in the first place.
//!
//! ζ = B / (2 √(K m_eff)) per axis, with m_eff:
//! - joint term: the diagonal of the joint-space inertia M(q) at the arm's joints (ignores the coupling);
//! - position term: 1 / (J_p M⁻¹ J_pᵀ)ᵢᵢ, the end-effector's apparent mass along world axis i (Λ⁻¹ diagonal);
//! - orientation term: 1 / (J_ω M⁻¹ J_ωᵀ)ᵢᵢ, the apparent rotational inertia, for k_θ, b_θ about each axis;
//! - operational space: 1 (the closed loop is a unit mass, ë = −K e − B ė).

use crate::control::{JointProjection, PerTerm, TermKind, osc::lambda_inv};
use crate::dynamics::jacobian_site;
use crate::numbers::Num;
use crate::simulation::{ArmRun, Simulation};
use crate::trajectory::{JointTrajectory, PointTrajectory};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::ops::RangeInclusive;

pub const JOINT_STIFFNESS_RANGE: RangeInclusive<f64> = 0.1..=2000.0;
pub const JOINT_DAMPING_RANGE: RangeInclusive<f64> = 0.01..=200.0;
pub const TASK_STIFFNESS_RANGE: RangeInclusive<f64> = 1.0..=10000.0;
pub const TASK_DAMPING_RANGE: RangeInclusive<f64> = 0.1..=1000.0;
pub const ORIENTATION_STIFFNESS_RANGE: RangeInclusive<f64> = 0.1..=1000.0;
pub const ORIENTATION_DAMPING_RANGE: RangeInclusive<f64> = 0.0..=100.0;

/// Apparent masses of one arm at the current state (see the module doc); NaN before the first step.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectiveMass {
    pub joint_kg_m2: Vec<f64>,
    pub translation_kg: Vector3<f64>,
    pub rotation_kg_m2: Vector3<f64>,
}

impl EffectiveMass {
    pub fn of(sim: &Simulation, arm: &ArmRun) -> EffectiveMass {
        let (model, data) = (&sim.engine.model, &sim.engine.data);
        let nv = model.nv;
        // the diagonal entries straight from the packed M: no dense nv × nv matrix per frame
        let joint_kg_m2 = arm.controller.arm.dofs.iter().map(|&d| data.mass_entry(d, d)).collect();
        let (mut jacp, mut jacr, mut scratch) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
        jacobian_site(model, data, arm.controller.arm.site, &mut jacp, &mut jacr);
        let inv_diag = |a: Matrix3<f64>| Vector3::from_fn(|i, _| 1.0 / a[(i, i)]);
        EffectiveMass {
            joint_kg_m2,
            translation_kg: inv_diag(lambda_inv(data, &jacp, &mut scratch)),
            rotation_kg_m2: inv_diag(lambda_inv(data, &jacr, &mut scratch)),
        }
    }
}

/// ζᵢ = Bᵢ / (2 √(Kᵢ mᵢ)) over the axes, as "ζ = a" or "ζ = a … b"; "ζ —" when not finite yet.
pub fn damping_ratio_text(k: &[f64], b: &[f64], m: &[f64]) -> String {
    let z: Vec<f64> = k
        .iter()
        .zip(b)
        .zip(m)
        .map(|((k, b), m)| b / (2.0 * (k * m).sqrt()))
        .collect();
    if z.is_empty() || z.iter().any(|v| !v.is_finite()) {
        return "ζ —".into();
    }
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if hi - lo < 5e-3 * hi.max(1e-12) {
        format!("ζ = {:.2}", Num(lo))
    } else {
        format!("ζ = {:.2} … {:.2}", Num(lo), Num(hi))
    }
}

fn diagonal(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows()).map(|i| m[(i, i)]).collect()
}

fn to_d(m: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| m[(i, j)])
}

fn to_3(m: &DMatrix<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(i, j)])
}

/// Whether a gain matrix is a multiple of the identity (then the scalar slider is shown by default).
pub fn is_scalar(m: &DMatrix<f64>) -> bool {
    let d = m[(0, 0)];
    m.iter().enumerate().all(|(k, &v)| {
        let (i, j) = (k % m.nrows(), k / m.nrows());
        let want = if i == j { d } else { 0.0 };
        (v - want).abs() <= 1e-12 * d.abs().max(1.0)
    })
}

/// One gain matrix: a single slider `label` for s·I, or one per diagonal entry (`label` + axis name: `Kx` for a
/// one-letter axis, `K joint1` for a joint's name). Returns whether it changed.
fn matrix_editor(
    ui: &mut egui::Ui,
    label: &str,
    unit: &str,
    m: &mut DMatrix<f64>,
    per_axis: bool,
    range: RangeInclusive<f64>,
    axes: &[&str],
) -> bool {
    let n = m.nrows();
    let mut changed = false;
    if per_axis {
        for (i, axis) in axes.iter().enumerate().take(n) {
            let mut v = m[(i, i)];
            if ui
                .add(
                    egui::Slider::new(&mut v, range.clone())
                        .logarithmic(true)
                        .suffix(unit)
                        .text(if axis.chars().count() == 1 {
                            format!("{label}{axis}")
                        } else {
                            format!("{label} {axis}")
                        }),
                )
                .changed()
            {
                m[(i, i)] = v;
                changed = true;
            }
        }
    } else {
        let mut v = m.trace() / n as f64;
        if ui
            .add(
                egui::Slider::new(&mut v, range)
                    .logarithmic(true)
                    .suffix(unit)
                    .text(label),
            )
            .changed()
        {
            *m = DMatrix::identity(n, n) * v;
            changed = true;
        }
    }
    changed
}

const XYZ: [&str; 3] = ["x", "y", "z"];

/// Per-arm editor state kept by the app: which terms show per-axis sliders.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArmUi {
    pub per_axis: PerTerm<bool>,
}

/// The editors of one arm; `message` receives the reason an edit was refused.
pub fn arm_controls(
    ui: &mut egui::Ui,
    sim: &mut Simulation,
    arm_index: usize,
    state: &mut ArmUi,
    message: &mut Option<String>,
) {
    let masses = EffectiveMass::of(sim, &sim.arms[arm_index]);
    let time_s = sim.time();
    let joint_names: Vec<String> = sim.arms[arm_index]
        .controller
        .arm
        .joints
        .iter()
        .map(|&j| sim.engine.model.joints[j].name.clone())
        .collect();
    let joint_labels: Vec<&str> = joint_names.iter().map(String::as_str).collect();
    let arm = &mut sim.arms[arm_index];
    let name = arm.name().to_string();
    for term in arm.terms.clone() {
        let t = term.name();
        let mut on = arm.controller.is_enabled(term);
        if ui.checkbox(&mut on, format!("{name} {t}")).changed() {
            let mut trial = arm.controller.clone();
            trial.set_enabled(term, on);
            match trial.validate() {
                Ok(()) => arm.controller.set_enabled(term, on),
                Err(e) => *message = Some(e.to_string()),
            }
        }
        ui.indent(format!("{name}.{t}"), |ui| {
            let per_axis = &mut state.per_axis[term];
            let before = arm.controller.gains.clone();
            let g = &mut arm.controller.gains;
            let mut changed = false;
            match term {
                TermKind::Joint => {
                    ui.checkbox(per_axis, format!("{name} {t} per axis"));
                    changed |= matrix_editor(
                        ui,
                        &format!("{name} {t} K"),
                        " N·m/rad",
                        &mut g.joint.stiffness,
                        *per_axis,
                        JOINT_STIFFNESS_RANGE,
                        &joint_labels,
                    );
                    changed |= matrix_editor(
                        ui,
                        &format!("{name} {t} B"),
                        " N·m·s/rad",
                        &mut g.joint.damping,
                        *per_axis,
                        JOINT_DAMPING_RANGE,
                        &joint_labels,
                    );
                    ui.label(damping_ratio_text(
                        &diagonal(&g.joint.stiffness),
                        &diagonal(&g.joint.damping),
                        &masses.joint_kg_m2,
                    ))
                    .on_hover_text("m_eff: the diagonal of M(q) at the arm's joints");
                    let mut null_space = arm.controller.joint_projection.is_null_space();
                    if ui
                        .checkbox(&mut null_space, format!("{name} {t} in the null space"))
                        .on_hover_text(
                            "τ = τ_task + N^T τ_joint, N^T = I − J^T Λ J M^-1 (Khatib 1987): the posture spring acts only \
                             where it does not move the hand, so it no longer disturbs the task (off: Eq. 5's sum)",
                        )
                        .changed()
                    {
                        arm.controller.joint_projection =
                            if null_space { JointProjection::NullSpace } else { JointProjection::Full };
                    }
                }
                TermKind::Position | TermKind::OperationalSpace => {
                    ui.checkbox(per_axis, format!("{name} {t} per axis"));
                    let (k, b) = if term == TermKind::Position {
                        (&mut g.position.stiffness, &mut g.position.damping)
                    } else {
                        (&mut g.osc.stiffness, &mut g.osc.damping)
                    };
                    let (mut kd, mut bd) = (to_d(k), to_d(b));
                    changed |= matrix_editor(
                        ui,
                        &format!("{name} {t} K"),
                        " N/m",
                        &mut kd,
                        *per_axis,
                        TASK_STIFFNESS_RANGE,
                        &XYZ,
                    );
                    changed |= matrix_editor(
                        ui,
                        &format!("{name} {t} B"),
                        " N·s/m",
                        &mut bd,
                        *per_axis,
                        TASK_DAMPING_RANGE,
                        &XYZ,
                    );
                    (*k, *b) = (to_3(&kd), to_3(&bd));
                    let (m, hint) = if term == TermKind::Position {
                        (
                            masses.translation_kg.as_slice().to_vec(),
                            "m_eff: 1/(J M^-1 J^T)_ii, the apparent end-effector mass along each axis",
                        )
                    } else {
                        (
                            vec![1.0; 3],
                            "m_eff = 1: operational space control makes the error a unit mass",
                        )
                    };
                    ui.label(damping_ratio_text(&diagonal(&kd), &diagonal(&bd), &m))
                        .on_hover_text(hint);
                }
                TermKind::Orientation => {
                    let o = &mut g.orientation;
                    changed |= ui
                        .add(
                            egui::Slider::new(&mut o.stiffness, ORIENTATION_STIFFNESS_RANGE)
                                .logarithmic(true)
                                .suffix(" N·m/rad")
                                .text(format!("{name} {t} K")),
                        )
                        .changed();
                    changed |= ui
                        .add(
                            egui::Slider::new(&mut o.damping, ORIENTATION_DAMPING_RANGE)
                                .logarithmic(true)
                                .smallest_positive(0.01)
                                .suffix(" N·m·s/rad")
                                .text(format!("{name} {t} B")),
                        )
                        .changed();
                    let (k, b) = ([o.stiffness; 3], [o.damping; 3]);
                    ui.label(damping_ratio_text(&k, &b, masses.rotation_kg_m2.as_slice()))
                        .on_hover_text("m_eff: 1/(J_ω M^-1 J_ω^T)_ii, the apparent rotational inertia about each axis");
                }
                TermKind::Gravity => {
                    ui.label("τ = g(q) on the arm's joints (no gains)");
                }
            }
            if changed && let Err(e) = arm.controller.validate() {
                *message = Some(format!("refused: {e}"));
                arm.controller.gains = before;
            }
        });
    }
    trajectory_controls(ui, arm, &name, time_s, message);
}

/// The task-space target's kind and parameters, and a joint min-jerk's duration.
fn trajectory_controls(ui: &mut egui::Ui, arm: &mut ArmRun, name: &str, time_s: f64, message: &mut Option<String>) {
    if arm.has_point_target() {
        let mut trial = arm.point_target.clone();
        let kinds = ["constant", "min-jerk", "circle", "polygon"];
        let kind_of = |t: &PointTrajectory| match t {
            PointTrajectory::Constant { .. } => 0,
            PointTrajectory::MinJerk { .. } => 1,
            PointTrajectory::Circle { .. } => 2,
            PointTrajectory::Polygon(_) => 3,
        };
        let mut kind = kind_of(&trial);
        let p_now = arm.p0.p;
        egui::ComboBox::from_label(format!("{name} target"))
            .selected_text(kinds[kind])
            .show_ui(ui, |ui| {
                for (i, k) in kinds.iter().enumerate().take(3) {
                    ui.selectable_value(&mut kind, i, *k);
                }
            });
        if kind != kind_of(&trial) {
            // start the new trajectory where the target is now, at the current time
            trial = match kind {
                0 => PointTrajectory::Constant { p: p_now },
                1 => PointTrajectory::MinJerk {
                    start: p_now,
                    end: p_now + Vector3::new(0.0, 0.0, 0.1),
                    t0: time_s,
                    duration: 2.0,
                },
                _ => {
                    let (radius, omega) = (0.1, std::f64::consts::PI);
                    PointTrajectory::Circle {
                        center: p_now - Vector3::new(0.0, radius, 0.0),
                        radius,
                        omega,
                        phase: -omega * time_s,
                    }
                }
            };
        }
        match &mut trial {
            PointTrajectory::Constant { p } => vector_editor(ui, &format!("{name} p"), p),
            PointTrajectory::MinJerk { end, duration, .. } => {
                vector_editor(ui, &format!("{name} end"), end);
                ui.add(
                    egui::Slider::new(duration, 0.1..=20.0)
                        .logarithmic(true)
                        .suffix(" s")
                        .text(format!("{name} duration")),
                );
            }
            PointTrajectory::Circle {
                center, radius, omega, ..
            } => {
                vector_editor(ui, &format!("{name} center"), center);
                ui.add(
                    egui::Slider::new(radius, 0.0..=0.4)
                        .suffix(" m")
                        .text(format!("{name} radius")),
                );
                let sign = if *omega < 0.0 { -1.0 } else { 1.0 };
                let mut period_s = if *omega == 0.0 {
                    f64::INFINITY
                } else {
                    std::f64::consts::TAU / omega.abs()
                };
                if period_s.is_finite()
                    && ui
                        .add(
                            egui::Slider::new(&mut period_s, 0.2..=60.0)
                                .logarithmic(true)
                                .suffix(" s")
                                .text(format!("{name} period")),
                        )
                        .changed()
                {
                    *omega = sign * std::f64::consts::TAU / period_s;
                }
            }
            PointTrajectory::Polygon(polygon) => {
                ui.add(
                    egui::Slider::new(&mut polygon.edge_duration, 0.1..=10.0)
                        .logarithmic(true)
                        .suffix(" s")
                        .text(format!("{name} edge duration")),
                );
            }
        }
        if trial != arm.point_target {
            match trial.validate() {
                Ok(()) => arm.point_target = trial,
                Err(e) => *message = Some(format!("refused: {e}")),
            }
        }
    }
    if let JointTrajectory::MinJerk { duration, .. } = &arm.joint_target {
        let mut d = *duration;
        if ui
            .add(
                egui::Slider::new(&mut d, 0.1..=20.0)
                    .logarithmic(true)
                    .suffix(" s")
                    .text(format!("{name} joint duration")),
            )
            .changed()
        {
            let mut trial = arm.joint_target.clone();
            if let JointTrajectory::MinJerk { duration, .. } = &mut trial {
                *duration = d;
            }
            match trial.validate() {
                Ok(()) => arm.joint_target = trial,
                Err(e) => *message = Some(format!("refused: {e}")),
            }
        }
    }
}

fn vector_editor(ui: &mut egui::Ui, label: &str, v: &mut Vector3<f64>) {
    ui.horizontal(|ui| {
        ui.label(label);
        for (i, axis) in XYZ.iter().enumerate() {
            ui.add(
                egui::DragValue::new(&mut v[i])
                    .speed(0.005)
                    .range(-2.0..=2.0)
                    .prefix(format!("{axis} "))
                    .suffix(" m"),
            );
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_ratio_of_critical_damping_is_one() {
        // B = 2 √(K m): K = 400, m = 4 → B = 80
        assert_eq!(damping_ratio_text(&[400.0; 3], &[80.0; 3], &[4.0; 3]), "ζ = 1.00");
        assert_eq!(
            damping_ratio_text(&[100.0, 400.0], &[20.0, 20.0], &[1.0, 1.0]),
            "ζ = 0.50 … 1.00"
        );
        assert_eq!(damping_ratio_text(&[1.0], &[1.0], &[f64::NAN]), "ζ —");
    }

    #[test]
    fn scalar_gains_are_recognised() {
        assert!(is_scalar(&(DMatrix::identity(3, 3) * 500.0)));
        let mut m = DMatrix::identity(3, 3) * 500.0;
        m[(1, 1)] = 400.0;
        assert!(!is_scalar(&m));
    }
}
