//! Live plots of the history window (egui_plot), one tab at a time. Values that are not finite (a diverging
//! run's last rows) are left out of the lines.

use super::history::History;
use crate::control::TermKind;
use crate::simulation::Simulation;
use crate::simulation::{ArmId, Axis, Column};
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
    /// Which of the selected arm's joints the joint and torque tabs show (by the arm's joint index; joints past
    /// the end are shown when `default_shown` says so).
    pub joints: Vec<bool>,
}

impl PlotState {
    /// The first two joints are shown at first.
    fn shown(&mut self, k: usize) -> &mut bool {
        if self.joints.len() <= k {
            let start = self.joints.len();
            self.joints.extend((start..=k).map(|i| i < 2));
        }
        &mut self.joints[k]
    }
}

impl Default for PlotState {
    fn default() -> Self {
        PlotState {
            tab: PlotTab::Joints,
            joints: vec![true, true],
        }
    }
}

fn finite_points(points: impl Iterator<Item = (f64, f64)>) -> PlotPoints<'static> {
    points
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|(t, v)| [t, v])
        .collect()
}

/// Line colours, in order; a ghost's line has its main line's colour, dashed and paler.
const PALETTE: [egui::Color32; 8] = [
    egui::Color32::from_rgb(230, 90, 80),
    egui::Color32::from_rgb(90, 150, 240),
    egui::Color32::from_rgb(120, 200, 90),
    egui::Color32::from_rgb(240, 180, 60),
    egui::Color32::from_rgb(190, 110, 230),
    egui::Color32::from_rgb(70, 200, 200),
    egui::Color32::from_rgb(240, 120, 180),
    egui::Color32::from_rgb(200, 200, 200),
];

/// The tab bar, the joint choice and the chosen plot for arm `arm`, with a ghost run's recorded window dashed
/// beside the main one's.
pub fn plots(
    ui: &mut egui::Ui,
    state: &mut PlotState,
    sim: &Simulation,
    history: &History,
    ghost: Option<&History>,
    arm: usize,
) {
    ui.horizontal(|ui| {
        for tab in PlotTab::ALL {
            ui.selectable_value(&mut state.tab, tab, tab.title());
        }
    });
    let Some(run) = sim.arms.get(arm) else { return };
    let model = &sim.engine.model;
    let joint_names: Vec<&str> = run
        .controller
        .arm
        .joints
        .iter()
        .map(|&j| model.joints[j].name.as_str())
        .collect();
    if matches!(state.tab, PlotTab::Joints | PlotTab::Torques) {
        ui.horizontal_wrapped(|ui| {
            for (k, j) in joint_names.iter().enumerate() {
                ui.checkbox(state.shown(k), *j);
            }
        });
    }
    let joints: Vec<(usize, &str)> = joint_names
        .iter()
        .enumerate()
        .filter(|(k, _)| *state.shown(*k))
        .map(|(k, j)| (k, *j))
        .collect();
    let arm_id = ArmId(arm);
    if state.tab == PlotTab::Torques && (run.terms.is_empty() || !TermKind::ALL.iter().any(|t| run.has(*t))) {
        ui.label("this arm has no terms");
    }
    let main = tab_lines(state.tab, history, run, arm_id, &joints);
    if main.is_empty() {
        ui.label("nothing to plot for this arm");
    }
    let ghost_lines = ghost.map(|g| tab_lines(state.tab, g, run, arm_id, &joints));
    let mut lines: Vec<Line<'static>> = Vec::new();
    for (i, (label, points)) in main.into_iter().enumerate() {
        lines.push(Line::new(label, points).color(PALETTE[i % PALETTE.len()]));
    }
    for (i, (label, points)) in ghost_lines.into_iter().flatten().enumerate() {
        let color = PALETTE[i % PALETTE.len()].gamma_multiply(0.7);
        lines.push(
            Line::new(format!("{label} (ghost)"), points)
                .color(color)
                .style(egui_plot::LineStyle::dashed_dense()),
        );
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

/// The curves of one tab from a recorded window: (legend label, points). A curve whose column the recording
/// does not have (an arm without a joint term has no q0) is left out.
fn tab_lines(
    tab: PlotTab,
    history: &History,
    run: &crate::simulation::ArmRun,
    arm: ArmId,
    joints: &[(usize, &str)],
) -> Vec<(String, PlotPoints<'static>)> {
    let mut lines = Vec::new();
    let column_line = |column: Column, label: String| {
        let c = history.index_of(column).ok()?;
        Some((label, finite_points(history.series(c))))
    };
    match tab {
        PlotTab::Joints => {
            for &(k, j) in joints {
                let joint = run.controller.arm.joints[k];
                lines.extend(column_line(Column::Qpos { joint }, format!("q {j}")));
                lines.extend(column_line(Column::Q0 { arm, k }, format!("q0 {j}")));
            }
        }
        PlotTab::Position => {
            for axis in Axis::ALL {
                let a = axis.name();
                lines.extend(column_line(Column::P { arm, axis }, format!("p {a}")));
                lines.extend(column_line(Column::P0 { arm, axis }, format!("p0 {a}")));
            }
        }
        PlotTab::TaskError => {
            let cols: Option<Vec<(usize, usize)>> = Axis::ALL
                .iter()
                .map(|&axis| {
                    Some((
                        history.index_of(Column::P { arm, axis }).ok()?,
                        history.index_of(Column::P0 { arm, axis }).ok()?,
                    ))
                })
                .collect();
            if let Some(cols) = cols {
                let points = history.rows().map(|r| {
                    let e2: f64 = cols.iter().map(|&(p, p0)| (r[p0] - r[p]).powi(2)).sum();
                    (r[0], e2.sqrt())
                });
                lines.push(("|p0 - p| (m)".to_string(), finite_points(points)));
            }
        }
        PlotTab::Orientation => {
            lines.extend(column_line(Column::OriErr { arm }, "|R_c^T R_d - I|".into()));
        }
        PlotTab::DetLambdaInv => {
            lines.extend(column_line(Column::DetLambdaInv { arm }, "det(J M^-1 J^T)".into()));
        }
        PlotTab::Torques => {
            for &term in &run.terms {
                for &(k, j) in joints {
                    let t = term.name();
                    lines.extend(column_line(Column::TermTorque { arm, term, k }, format!("{t} {j}")));
                }
            }
        }
    }
    lines
}
