//! Live plots of the history window (egui_plot), one tab at a time. Values that are not finite (a diverging
//! run's last rows) are left out of the lines.

use super::history::History;
use crate::control::{ARM_JOINTS, TermKind};
use crate::simulation::Simulation;
use egui_plot::{Legend, Line, Plot, PlotPoints};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlotTab {
    #[default]
    Joints,
    Position,
    TaskError,
    Orientation,
    DetLambdaInv,
    Torques,
}

impl PlotTab {
    pub const ALL: [PlotTab; 6] = [
        PlotTab::Joints,
        PlotTab::Position,
        PlotTab::TaskError,
        PlotTab::Orientation,
        PlotTab::DetLambdaInv,
        PlotTab::Torques,
    ];

    pub fn title(self) -> &'static str {
        match self {
            PlotTab::Joints => "q vs q0",
            PlotTab::Position => "p vs p0",
            PlotTab::TaskError => "task error",
            PlotTab::Orientation => "orientation error",
            PlotTab::DetLambdaInv => "det(Λ^-1)",
            PlotTab::Torques => "torque per term",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlotState {
    pub tab: PlotTab,
    /// Which of the selected arm's joints the joint and torque tabs show.
    pub joints: [bool; 7],
}

impl Default for PlotState {
    fn default() -> Self {
        PlotState {
            tab: PlotTab::Joints,
            joints: [true, true, false, false, false, false, false],
        }
    }
}

fn finite_points(points: impl Iterator<Item = (f64, f64)>) -> PlotPoints<'static> {
    points
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|(t, v)| [t, v])
        .collect()
}

fn column_line(history: &History, column: &str, name: String) -> Option<Line<'static>> {
    let c = history.column_index(column)?;
    Some(Line::new(name, finite_points(history.series(c))))
}

/// The tab bar, the joint choice and the chosen plot for arm `arm`.
pub fn plots(ui: &mut egui::Ui, state: &mut PlotState, sim: &Simulation, history: &History, arm: usize) {
    ui.horizontal(|ui| {
        for tab in PlotTab::ALL {
            ui.selectable_value(&mut state.tab, tab, tab.title());
        }
    });
    let Some(run) = sim.arms.get(arm) else { return };
    let name = run.name().to_string();
    let site = sim.engine.model.sites[run.controller.arm.site].name.clone();
    if matches!(state.tab, PlotTab::Joints | PlotTab::Torques) {
        ui.horizontal(|ui| {
            for (k, j) in ARM_JOINTS.iter().enumerate() {
                ui.checkbox(&mut state.joints[k], format!("{name}_{j}"));
            }
        });
    }
    let mut lines: Vec<Line<'static>> = Vec::new();
    let joints: Vec<String> = ARM_JOINTS
        .iter()
        .enumerate()
        .filter(|(k, _)| state.joints[*k])
        .map(|(_, j)| format!("{name}_{j}"))
        .collect();
    match state.tab {
        PlotTab::Joints => {
            for j in &joints {
                lines.extend(column_line(history, &format!("q.{j}"), format!("q {j}")));
                lines.extend(column_line(history, &format!("q0.{j}"), format!("q0 {j}")));
            }
        }
        PlotTab::Position => {
            for axis in ["x", "y", "z"] {
                lines.extend(column_line(history, &format!("p.{site}.{axis}"), format!("p {axis}")));
                lines.extend(column_line(history, &format!("p0.{site}.{axis}"), format!("p0 {axis}")));
            }
        }
        PlotTab::TaskError => {
            let cols: Option<Vec<(usize, usize)>> = ["x", "y", "z"]
                .iter()
                .map(|a| {
                    Some((
                        history.column_index(&format!("p.{site}.{a}"))?,
                        history.column_index(&format!("p0.{site}.{a}"))?,
                    ))
                })
                .collect();
            if let Some(cols) = cols {
                let points = history.rows().map(|r| {
                    let e2: f64 = cols.iter().map(|&(p, p0)| (r[p0] - r[p]).powi(2)).sum();
                    (r[0], e2.sqrt())
                });
                lines.push(Line::new("|p0 - p| (m)", finite_points(points)));
            }
        }
        PlotTab::Orientation => {
            lines.extend(column_line(
                history,
                &format!("ori_err.{site}"),
                "|R_c^T R_d - I|".into(),
            ));
        }
        PlotTab::DetLambdaInv => {
            lines.extend(column_line(
                history,
                &format!("det_lambda_inv.{site}"),
                "det(J M^-1 J^T)".into(),
            ));
        }
        PlotTab::Torques => {
            for &term in &run.terms {
                for j in &joints {
                    let t = term.name();
                    lines.extend(column_line(
                        history,
                        &format!("tau_term.{name}.{t}.{j}"),
                        format!("{t} {j}"),
                    ));
                }
            }
            if run.terms.is_empty() || !TermKind::ALL.iter().any(|t| run.has(*t)) {
                ui.label("this arm has no terms");
            }
        }
    }
    if lines.is_empty() {
        ui.label("nothing to plot for this arm");
    }
    Plot::new(("plot", state.tab as usize))
        .legend(Legend::default())
        .x_axis_label("t (s)")
        .show(ui, |plot_ui| {
            for line in lines {
                plot_ui.line(line);
            }
        });
}
