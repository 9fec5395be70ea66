//! The live formula panel (issue 13 §2): for the selected arm, each enabled term's equation with the current
//! numbers — its gains, its errors, the force or moment it makes, its torque on the arm's joints and its share of
//! the torque — and their sum (Eq. 5), in plain Unicode.
//!
//! One state: the app calls [`Simulation::control`] before the panel is built (step1 and the controllers at the
//! current time, no integration: idempotent), so q, q₀, p, p₀, the orientation error and each term's τ are what a
//! recorder row written now holds — the numbers come through [`value_of`] over the recorder's own [`Column`]s.
//! Quantities the recorder has no column for (q̇₀ − q̇, ṗ₀ − ṗ, the task forces, ε, Λ) are computed here from the
//! same state, by the same formulas as the controllers.
//!
//! A term's share of |τ| is ‖τ_term‖ / Σ_terms ‖τ_term‖ (Euclidean norms over the arm's joints), so the shares
//! of the enabled terms add up to 100 % even when terms oppose each other.

use crate::control::osc::{lambda, lambda_inv};
use crate::control::{TermKind, orientation};
use crate::dynamics::jacobian_site;
use crate::simulation::record::value_of;
use crate::simulation::{ArmId, Column, Simulation};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A gain as shown: k·I, a diagonal, or the whole matrix.
#[derive(Debug, Clone, PartialEq)]
pub enum GainShape {
    Scalar(f64),
    Diagonal(Vec<f64>),
    Full(DMatrix<f64>),
}

impl GainShape {
    pub fn of(m: &DMatrix<f64>) -> GainShape {
        let n = m.nrows();
        let off_diagonal_zero = (0..n).all(|i| (0..n).all(|j| i == j || m[(i, j)] == 0.0));
        if !off_diagonal_zero {
            return GainShape::Full(m.clone());
        }
        let d: Vec<f64> = (0..n).map(|i| m[(i, i)]).collect();
        if d.iter().all(|&x| x == d[0]) {
            GainShape::Scalar(d[0])
        } else {
            GainShape::Diagonal(d)
        }
    }

    pub fn of3(m: &Matrix3<f64>) -> GainShape {
        GainShape::of(&DMatrix::from_fn(3, 3, |i, j| m[(i, j)]))
    }

    pub fn text(&self) -> String {
        match self {
            GainShape::Scalar(k) => format!("{}·I", number(*k)),
            GainShape::Diagonal(d) => format!("diag({})", d.iter().map(|&x| number(x)).collect::<Vec<_>>().join(", ")),
            GainShape::Full(m) => {
                let rows: Vec<String> = (0..m.nrows())
                    .map(|i| (0..m.ncols()).map(|j| number(m[(i, j)])).collect::<Vec<_>>().join(" "))
                    .collect();
                format!("[{}]", rows.join("; "))
            }
        }
    }
}

/// One line of a term's block: a name, its value and its unit.
#[derive(Debug, Clone, PartialEq)]
pub enum Quantity {
    Gain {
        name: &'static str,
        gain: GainShape,
        unit: &'static str,
    },
    Vector {
        name: &'static str,
        values: Vec<f64>,
        unit: &'static str,
    },
    Scalar {
        name: &'static str,
        value: f64,
        unit: &'static str,
    },
}

impl Quantity {
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Gain { name, .. } | Quantity::Vector { name, .. } | Quantity::Scalar { name, .. } => name,
        }
    }

    pub fn text(&self) -> String {
        match self {
            Quantity::Gain { name, gain, unit } => format!("{name} = {} {unit}", gain.text()),
            Quantity::Vector { name, values, unit } => format!("{name} = {} {unit}", vector(values)),
            Quantity::Scalar { name, value, unit } => format!("{name} = {} {unit}", number(*value)),
        }
    }
}

/// One enabled term: its equation with the numbers in it.
#[derive(Debug, Clone, PartialEq)]
pub struct TermFormula {
    pub term: TermKind,
    pub title: &'static str,
    pub equation: &'static str,
    pub quantities: Vec<Quantity>,
    /// τ of the term on the arm's joints (N·m or N), the recorder's `tau_term` columns.
    pub torque: Vec<f64>,
    /// ‖τ_term‖ / Σ ‖τ_term‖ (see the module doc), 0 … 1.
    pub share: f64,
}

/// The panel's content for one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmFormulas {
    pub arm: String,
    pub joints: Vec<String>,
    pub terms: Vec<TermFormula>,
    /// Σ of the terms (Eq. 5), before the motors' limits.
    pub sum: Vec<f64>,
    /// What the motors apply (the recorder's `tau` columns: gear · the clamped control).
    pub applied: Vec<f64>,
}

/// The content of the panel for `arm`, read from `sim` as it is (after [`Simulation::control`]).
pub fn arm_formulas(sim: &Simulation, arm: ArmId) -> ArmFormulas {
    let run = &sim.arms[arm.0];
    let c = &run.controller;
    let model = &sim.engine.model;
    let n = c.arm.n();
    let joints: Vec<String> = c.arm.joints.iter().map(|&j| model.joints[j].name.clone()).collect();
    let q = |k: usize| value_of(sim, Column::Qpos { joint: c.arm.joints[k] });
    let qd = |k: usize| value_of(sim, Column::Qvel { joint: c.arm.joints[k] });
    let p = Vector3::from_fn(|i, _| {
        value_of(
            sim,
            Column::P {
                arm,
                axis: crate::simulation::Axis::ALL[i],
            },
        )
    });
    let p0 = || {
        Vector3::from_fn(|i, _| {
            value_of(
                sim,
                Column::P0 {
                    arm,
                    axis: crate::simulation::Axis::ALL[i],
                },
            )
        })
    };
    let v = c.diagnostics.v;
    let mut terms = Vec::new();
    for &term in &run.terms {
        if !c.is_enabled(term) {
            continue;
        }
        let torque: Vec<f64> = (0..n)
            .map(|k| value_of(sim, Column::TermTorque { arm, term, k }))
            .collect();
        let (title, equation, quantities) = match term {
            TermKind::Joint => {
                let e: Vec<f64> = (0..n).map(|k| value_of(sim, Column::Q0 { arm, k }) - q(k)).collect();
                let ed: Vec<f64> = (0..n).map(|k| run.qd0[k] - qd(k)).collect();
                let mut quantities = vec![
                    Quantity::Gain {
                        name: "K_q",
                        gain: GainShape::of(&c.gains.joint.stiffness),
                        unit: "N·m/rad",
                    },
                    Quantity::Gain {
                        name: "B_q",
                        gain: GainShape::of(&c.gains.joint.damping),
                        unit: "N·m·s/rad",
                    },
                    Quantity::Vector {
                        name: "q₀ − q",
                        values: e.clone(),
                        unit: "rad",
                    },
                    Quantity::Vector {
                        name: "dq₀ − dq",
                        values: ed.clone(),
                        unit: "rad/s",
                    },
                ];
                if c.joint_projection.is_null_space() {
                    let unprojected = &c.gains.joint.stiffness * nalgebra::DVector::from_vec(e)
                        + &c.gains.joint.damping * nalgebra::DVector::from_vec(ed);
                    quantities.push(Quantity::Vector {
                        name: "before N^T",
                        values: unprojected.iter().copied().collect(),
                        unit: "N·m",
                    });
                    (
                        "Joint impedance in the null space (Eq. 2, Khatib 1987)",
                        "τ_q = N^T [K_q (q₀ − q) + B_q (dq₀ − dq)],  N^T = I − J^T Λ J M^-1",
                        quantities,
                    )
                } else {
                    (
                        "Joint impedance (Eq. 2)",
                        "τ_q = K_q (q₀ − q) + B_q (dq₀ − dq)",
                        quantities,
                    )
                }
            }
            TermKind::Position => {
                let (e, ed) = (p0() - p, run.p0.v - v);
                let (k, b) = (&c.gains.position.stiffness, &c.gains.position.damping);
                let f = k * e + b * ed;
                (
                    "Task-space position impedance (Eq. 3)",
                    "τ_p = J_p^T F,  F = K_p (p₀ − p) + B_p (dp₀ − dp)",
                    vec![
                        Quantity::Gain {
                            name: "K_p",
                            gain: GainShape::of3(k),
                            unit: "N/m",
                        },
                        Quantity::Gain {
                            name: "B_p",
                            gain: GainShape::of3(b),
                            unit: "N·s/m",
                        },
                        Quantity::Vector {
                            name: "p₀ − p",
                            values: e.as_slice().to_vec(),
                            unit: "m",
                        },
                        Quantity::Vector {
                            name: "dp₀ − dp",
                            values: ed.as_slice().to_vec(),
                            unit: "m/s",
                        },
                        Quantity::Vector {
                            name: "F",
                            values: f.as_slice().to_vec(),
                            unit: "N",
                        },
                    ],
                )
            }
            TermKind::Orientation => {
                let (theta, axis) = orientation::orientation_error_axis(&c.diagnostics.r_c, &run.r_d);
                let omega = site_omega(sim, arm);
                let (k, b) = (c.gains.orientation.stiffness, c.gains.orientation.damping);
                let moment = axis * (k * theta) - omega * b;
                (
                    "Task-space orientation impedance (Eq. 4)",
                    "τ_o = J_ω^T μ,  μ = k_θ θ ε − b_θ ω",
                    vec![
                        Quantity::Scalar {
                            name: "k_θ",
                            value: k,
                            unit: "N·m/rad",
                        },
                        Quantity::Scalar {
                            name: "b_θ",
                            value: b,
                            unit: "N·m·s/rad",
                        },
                        Quantity::Scalar {
                            name: "θ",
                            value: theta,
                            unit: "rad",
                        },
                        Quantity::Vector {
                            name: "ε",
                            values: axis.as_slice().to_vec(),
                            unit: "(world)",
                        },
                        Quantity::Scalar {
                            name: "|R_c^T R_d − I|",
                            value: value_of(sim, Column::OriErr { arm }),
                            unit: "",
                        },
                        Quantity::Vector {
                            name: "ω",
                            values: omega.as_slice().to_vec(),
                            unit: "rad/s",
                        },
                        Quantity::Vector {
                            name: "μ",
                            values: moment.as_slice().to_vec(),
                            unit: "N·m",
                        },
                    ],
                )
            }
            TermKind::OperationalSpace => {
                let (e, ed) = (p0() - p, run.p0.v - v);
                let (k, b) = (&c.gains.osc.stiffness, &c.gains.osc.damping);
                let desired = run.p0.a + k * e + b * ed;
                let lam = task_lambda(sim, arm);
                (
                    "Operational space control (Eq. 8)",
                    "τ_x = J^T F,  F = Λ (a₀ + K_o (p₀ − p) + B_o (dp₀ − dp)) + Λ (−b* − dJ dq)",
                    vec![
                        Quantity::Gain {
                            name: "K_o",
                            gain: GainShape::of3(k),
                            unit: "1/s²",
                        },
                        Quantity::Gain {
                            name: "B_o",
                            gain: GainShape::of3(b),
                            unit: "1/s",
                        },
                        Quantity::Vector {
                            name: "p₀ − p",
                            values: e.as_slice().to_vec(),
                            unit: "m",
                        },
                        Quantity::Vector {
                            name: "dp₀ − dp",
                            values: ed.as_slice().to_vec(),
                            unit: "m/s",
                        },
                        Quantity::Vector {
                            name: "a₀ + K_o e + B_o de",
                            values: desired.as_slice().to_vec(),
                            unit: "m/s²",
                        },
                        Quantity::Gain {
                            name: "Λ",
                            gain: GainShape::of3(&lam),
                            unit: "kg",
                        },
                        Quantity::Scalar {
                            name: "det(J M^-1 J^T)",
                            value: value_of(sim, Column::DetLambdaInv { arm }),
                            unit: "kg^-3",
                        },
                    ],
                )
            }
            TermKind::Gravity => ("Gravity compensation", "τ_g = g(q)", Vec::new()),
        };
        terms.push(TermFormula {
            term,
            title,
            equation,
            quantities,
            torque,
            share: 0.0,
        });
    }
    let total: f64 = terms.iter().map(|t| norm(&t.torque)).sum();
    for t in &mut terms {
        t.share = if total > 0.0 { norm(&t.torque) / total } else { 0.0 };
    }
    let applied = c
        .arm
        .actuators
        .iter()
        .map(|&actuator| value_of(sim, Column::Torque { actuator }))
        .collect();
    ArmFormulas {
        arm: run.name().to_string(),
        joints,
        terms,
        sum: c.tau.clone(),
        applied,
    }
}

/// The site's angular velocity ω = J_ω q̇ (world), as the orientation term sees it.
fn site_omega(sim: &Simulation, arm: ArmId) -> Vector3<f64> {
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let nv = model.nv;
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_site(model, data, sim.arms[arm.0].controller.arm.site, &mut jacp, &mut jacr);
    crate::control::j_times(&jacr, &data.qvel)
}

/// Λ as the OSC term forms it (its choice of inverse).
fn task_lambda(sim: &Simulation, arm: ArmId) -> Matrix3<f64> {
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let nv = model.nv;
    let c = &sim.arms[arm.0].controller;
    let (mut jacp, mut jacr, mut scratch) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_site(model, data, c.arm.site, &mut jacp, &mut jacr);
    lambda(&lambda_inv(data, &jacp, &mut scratch), c.gains.osc.inverse)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// A number to 4 significant digits (scientific outside 10⁻³ … 10⁵), with a true minus sign.
pub fn number(x: f64) -> String {
    let s = if x == 0.0 {
        "0".to_string()
    } else if !x.is_finite() {
        format!("{x}")
    } else if x.abs() >= 1e5 || x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{x:.digits$}")
    };
    s.replace('-', "−")
}

/// `[a, b, c]` with [`number`].
pub fn vector(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|&x| number(x)).collect::<Vec<_>>().join(", "))
}

/// The panel: the arm's terms, each as its equation, its numbers, its τ and share, then the sum.
pub fn formula_panel_ui(ui: &mut egui::Ui, f: &ArmFormulas) {
    ui.heading(format!("{} arm: the controller now", f.arm));
    ui.weak(format!("joints: {}", f.joints.join(", ")));
    ui.weak("dq, dp: velocities; a₀: the target's acceleration; ^T transpose");
    if f.terms.is_empty() {
        ui.label("no term is on: τ = 0");
    }
    for t in &f.terms {
        ui.separator();
        ui.strong(t.title);
        ui.monospace(t.equation);
        for q in &t.quantities {
            ui.monospace(q.text());
        }
        ui.monospace(format!("τ_{} = {} N·m", t.term.name(), vector(&t.torque)));
        ui.add(egui::ProgressBar::new(t.share as f32).text(format!("{:.0} % of |τ|", 100.0 * t.share)));
    }
    ui.separator();
    ui.strong("Superposition (Eq. 5)");
    ui.monospace("τ = Σ τ_term");
    ui.monospace(format!("τ = {} N·m", vector(&f.sum)));
    if f.applied != f.sum {
        ui.monospace(format!("motors = {} N·m", vector(&f.applied)))
            .on_hover_text("what the actuators apply: gear · the control after its range (and a servo's own force)");
    }
}
