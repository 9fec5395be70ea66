//! Headless output of a run into a directory: `trajectory.csv`, `summary.json` and PNG plots mirroring the
//! report's panels — q vs q0 per arm, p vs p0 in the YZ plane and over time, orientation error, det(Λ⁻¹).

use crate::control::{ARM_JOINTS, TermKind};
use crate::plot::{PlotError, Series, line_plot};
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
    let title = |what: &str| format!("{} — {what}", sim.scenario.name);
    let mut files = Vec::new();
    for arm in &sim.arms {
        let name = arm.name();
        // q vs q0
        let q: Vec<(String, Vec<f64>, Option<Vec<f64>>)> = ARM_JOINTS
            .iter()
            .map(|j| {
                let joint = format!("{name}_{j}");
                (
                    joint.clone(),
                    col(&format!("q.{joint}")),
                    rec.column(&format!("q0.{joint}")),
                )
            })
            .collect();
        let mut series = Vec::new();
        for (k, (joint, y, y0)) in q.iter().enumerate() {
            series.push(Series {
                label: joint.clone(),
                x: &t,
                y,
                dashed: false,
                colour: k,
            });
            if let Some(y0) = y0 {
                series.push(Series {
                    label: String::new(),
                    x: &t,
                    y: y0,
                    dashed: true,
                    colour: k,
                });
            }
        }
        let path = dir.join(format!("joints_{name}.png"));
        let what = if arm.has(TermKind::Joint) {
            "q (solid) vs q0 (dashed)"
        } else {
            "q"
        };
        line_plot(
            &path,
            &title(&format!("{name} arm: {what}")),
            "t (s)",
            "joint angle (rad)",
            &series,
            PLOT_SIZE,
            false,
        )?;
        files.push(path);

        let site = &sim.engine.model.sites[arm.controller.arm.site].name;
        let p: Vec<Vec<f64>> = ["x", "y", "z"].iter().map(|c| col(&format!("p.{site}.{c}"))).collect();
        if arm.has_point_target() {
            let p0: Vec<Vec<f64>> = ["x", "y", "z"].iter().map(|c| col(&format!("p0.{site}.{c}"))).collect();
            let yz = [
                Series {
                    label: "p".into(),
                    x: &p[1],
                    y: &p[2],
                    dashed: false,
                    colour: 0,
                },
                Series {
                    label: "p0".into(),
                    x: &p0[1],
                    y: &p0[2],
                    dashed: true,
                    colour: 1,
                },
            ];
            let path = dir.join(format!("task_{name}_yz.png"));
            line_plot(
                &path,
                &title(&format!("{site}: p vs p0, YZ plane")),
                "y (m)",
                "z (m)",
                &yz,
                PLOT_SIZE,
                true,
            )?;
            files.push(path);
            let mut over_time = Vec::new();
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                over_time.push(Series {
                    label: format!("p.{c}"),
                    x: &t,
                    y: &p[k],
                    dashed: false,
                    colour: k,
                });
                over_time.push(Series {
                    label: String::new(),
                    x: &t,
                    y: &p0[k],
                    dashed: true,
                    colour: k,
                });
            }
            let path = dir.join(format!("task_{name}_time.png"));
            line_plot(
                &path,
                &title(&format!("{site}: p (solid) vs p0 (dashed)")),
                "t (s)",
                "m",
                &over_time,
                PLOT_SIZE,
                false,
            )?;
            files.push(path);
        } else {
            let yz = [Series {
                label: "p".into(),
                x: &p[1],
                y: &p[2],
                dashed: false,
                colour: 0,
            }];
            let path = dir.join(format!("task_{name}_yz.png"));
            line_plot(
                &path,
                &title(&format!("{site}: path in the YZ plane")),
                "y (m)",
                "z (m)",
                &yz,
                PLOT_SIZE,
                true,
            )?;
            files.push(path);
        }
        if arm.has(TermKind::Orientation) {
            let e = col(&format!("ori_err.{site}"));
            let s = [Series {
                label: "||Rc^T Rd - I|| (Frobenius)".into(),
                x: &t,
                y: &e,
                dashed: false,
                colour: 2,
            }];
            let path = dir.join(format!("orientation_{name}.png"));
            line_plot(
                &path,
                &title(&format!("{site}: orientation error")),
                "t (s)",
                "Frobenius norm",
                &s,
                PLOT_SIZE,
                false,
            )?;
            files.push(path);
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
        .map(|(k, (site, d))| Series {
            label: site.clone(),
            x: &t,
            y: d,
            dashed: false,
            colour: k,
        })
        .collect();
    let path = dir.join("det_lambda_inv.png");
    line_plot(
        &path,
        &title("log10 det(Jp M^-1 Jp^T)"),
        "t (s)",
        "log10 det",
        &series,
        PLOT_SIZE,
        false,
    )?;
    files.push(path);
    Ok(files)
}
