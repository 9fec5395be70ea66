//! Headless output of a run into a directory: `trajectory.csv`, `summary.json` and PNG plots mirroring the
//! report's panels — q vs q0 per arm, p vs p0 in the YZ plane and over time, orientation error, det(Λ⁻¹); and
//! the figures' `index.md` over the runs of every preset ([`write_figures_index`]).

use crate::control::{ARM_JOINTS, TermKind};
use crate::plot::{Panel, PlotError, Series, line_plot};
use crate::simulation::{Recorder, Simulation, Summary};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: cannot write: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{path}: cannot encode the summary: {source}")]
    Json {
        path: String,
        #[source]
        source: serde_json::Error,
    },
}

const PLOT_SIZE: (u32, u32) = (960, 540);

/// Write everything for one run; returns the files written (CSV, JSON, then the plots).
pub fn write_run(dir: &Path, sim: &Simulation, rec: &Recorder, summary: &Summary) -> Result<Vec<PathBuf>, OutputError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| OutputError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let csv = dir.join("trajectory.csv");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&csv).map_err(io(&csv))?);
    rec.write_csv(&mut w)
        .and_then(|()| std::io::Write::flush(&mut w))
        .map_err(io(&csv))?;
    let json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary).map_err(|source| OutputError::Json {
        path: json.display().to_string(),
        source,
    })?;
    std::fs::write(&json, text + "\n").map_err(io(&json))?;
    let mut files = vec![csv, json];
    files.extend(write_plots(dir, sim, rec)?);
    Ok(files)
}

/// The PNG panels of a run.
pub fn write_plots(dir: &Path, sim: &Simulation, rec: &Recorder) -> Result<Vec<PathBuf>, OutputError> {
    let col = |name: &str| rec.column(name).unwrap_or_default();
    let t = col("t");
    let mut files = Vec::new();
    let mut plot = |file: String, what: &str, axes: (&str, &str), series: &[Series], equal_axes: bool| {
        let path = dir.join(file);
        let title = format!("{} — {what}", sim.scenario.name);
        let panel = Panel {
            title: &title,
            x_label: axes.0,
            y_label: axes.1,
            equal_axes,
        };
        line_plot(&path, &panel, series, PLOT_SIZE)?;
        files.push(path);
        Ok::<(), OutputError>(())
    };
    for arm in &sim.arms {
        let name = arm.name();
        // q vs q0, one colour per joint
        let q: Vec<(String, Vec<f64>, Option<Vec<f64>>)> = ARM_JOINTS
            .iter()
            .map(|j| {
                (
                    format!("{name}_{j}"),
                    col(&format!("q.{name}_{j}")),
                    rec.column(&format!("q0.{name}_{j}")),
                )
            })
            .collect();
        let mut series = Vec::new();
        for (k, (joint, y, y0)) in q.iter().enumerate() {
            series.push(Series::solid(joint.clone(), &t, y, k));
            if let Some(y0) = y0 {
                series.push(Series::dashed(&t, y0, k));
            }
        }
        let what = if arm.has(TermKind::Joint) {
            "q (solid) vs q0 (dashed)"
        } else {
            "q"
        };
        plot(
            format!("joints_{name}.png"),
            &format!("{name} arm: {what}"),
            ("t (s)", "joint angle (rad)"),
            &series,
            false,
        )?;

        // the end-effector point: in the YZ plane (where the report's paths lie) and over time
        let site = &sim.engine.model.sites[arm.controller.arm.site].name;
        let p: Vec<Vec<f64>> = ["x", "y", "z"].iter().map(|c| col(&format!("p.{site}.{c}"))).collect();
        let p0: Vec<Vec<f64>> = ["x", "y", "z"].iter().map(|c| col(&format!("p0.{site}.{c}"))).collect();
        let mut yz = vec![Series::solid("p", &p[1], &p[2], 0)];
        if arm.has_point_target() {
            yz.push(Series {
                label: "p0".into(),
                ..Series::dashed(&p0[1], &p0[2], 1)
            });
            plot(
                format!("task_{name}_yz.png"),
                &format!("{site}: p vs p0, YZ plane"),
                ("y (m)", "z (m)"),
                &yz,
                true,
            )?;
            let mut over_time = Vec::new();
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                over_time.push(Series::solid(format!("p.{c}"), &t, &p[k], k));
                over_time.push(Series::dashed(&t, &p0[k], k));
            }
            let what = format!("{site}: p (solid) vs p0 (dashed)");
            plot(
                format!("task_{name}_time.png"),
                &what,
                ("t (s)", "m"),
                &over_time,
                false,
            )?;
        } else {
            plot(
                format!("task_{name}_yz.png"),
                &format!("{site}: path in the YZ plane"),
                ("y (m)", "z (m)"),
                &yz,
                true,
            )?;
        }
        if arm.has(TermKind::Orientation) {
            let e = col(&format!("ori_err.{site}"));
            let s = [Series::solid("||Rc^T Rd - I|| (Frobenius)", &t, &e, 2)];
            plot(
                format!("orientation_{name}.png"),
                &format!("{site}: orientation error"),
                ("t (s)", "Frobenius norm"),
                &s,
                false,
            )?;
        }
    }
    // det(Λ⁻¹) of every site, on a log scale
    let logs: Vec<(String, Vec<f64>)> = sim
        .arms
        .iter()
        .map(|arm| {
            let site = sim.engine.model.sites[arm.controller.arm.site].name.clone();
            let d = col(&format!("det_lambda_inv.{site}"))
                .iter()
                .map(|v| v.log10())
                .collect();
            (site, d)
        })
        .collect();
    let series: Vec<Series> = logs
        .iter()
        .enumerate()
        .map(|(k, (site, d))| Series::solid(site.clone(), &t, d, k))
        .collect();
    plot(
        "det_lambda_inv.png".into(),
        "log10 det(Jp M^-1 Jp^T)",
        ("t (s)", "log10 det"),
        &series,
        false,
    )?;
    Ok(files)
}

/// One preset's run as the figures' index lists it ([`write_figures_index`]); its outputs are in `<out>/<name>/`.
pub struct FigureRun {
    /// The preset's name (`fig3`), which is also its directory beside the index.
    pub name: String,
    /// The scenario's description.
    pub description: String,
    /// The run's summary.
    pub summary: Summary,
}

/// Writes `out/index.md`, the page that shows every run of `runs` (what `impedance-lab figures` wrote): per run a
/// heading, the description, the outcome (completed, or where it diverged), each arm's task error and per-period
/// joint drift, then its PNG plots (`<name>/*.png`, by file name). Returns the index's path.
pub fn write_figures_index(out: &Path, runs: &[FigureRun]) -> Result<PathBuf, OutputError> {
    let mut index = String::from(
        "# Impedance Lab: the report's figures\n\nEvery preset in `assets/scenarios/`, run headless by `impedance-lab figures`.\n",
    );
    for FigureRun {
        name,
        description,
        summary,
    } in runs
    {
        index.push_str(&format!("\n## {name}\n\n{description}\n\n"));
        match &summary.unstable {
            Some(d) => index.push_str(&format!("**Diverged** at t = {:.3} s: {d}.\n\n", d.time_s)),
            None => index.push_str(&format!("Completed {} s.\n\n", summary.simulated_s)),
        }
        for (arm, a) in &summary.arms {
            if let Some(e) = a.task_error {
                index.push_str(&format!("- {arm}: task error RMS {:.4} m, max {:.4} m\n", e.rms, e.max));
            }
            if !a.per_period_drift_rad.is_empty() {
                let d: Vec<String> = a.per_period_drift_rad.iter().map(|d| format!("{d:.2e}")).collect();
                index.push_str(&format!("- {arm}: joint drift per period {} rad\n", d.join(", ")));
            }
        }
        index.push('\n');
        let dir = out.join(name);
        let read = |source| OutputError::Read {
            path: dir.display().to_string(),
            source,
        };
        let mut pngs: Vec<_> = std::fs::read_dir(&dir)
            .map_err(read)?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .collect();
        pngs.sort();
        for png in pngs {
            if let Some(f) = png.file_name().and_then(|f| f.to_str()) {
                index.push_str(&format!("![{name} {f}]({name}/{f})\n"));
            }
        }
    }
    let path = out.join("index.md");
    std::fs::write(&path, index).map_err(|source| OutputError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(path)
}
