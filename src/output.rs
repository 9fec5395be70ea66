//! Headless output of a run into a directory: `trajectory.csv`, `summary.json` and PNG plots mirroring the
//! report's panels — q vs q0 per arm, p vs p0 in the YZ plane and over time, orientation error, det(Λ⁻¹).

use crate::control::TermKind;
use crate::plot::{Panel, PlotError, Series, line_plot};
use crate::simulation::{
    ArmId, Axis, Column, MissingColumn, Recorder, RowSink, RunLimits, Simulation, SimulationError, Summary,
};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: cannot write: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{path}: another impedance-lab run is writing into this directory (it holds {lock}); wait for it or use another --out"
    )]
    Busy { path: String, lock: String },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{path}: cannot encode the summary: {source}")]
    Json {
        path: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("plotting: {0}")]
    Column(#[from] MissingColumn),
}

const PLOT_SIZE: (u32, u32) = (960, 540);

/// The most rows the plots of one run keep in memory: a longer run's plots show every 2ᵏ-th row (and the last),
/// so memory stays flat however long the run is, while `trajectory.csv` gets every row.
pub const MAX_PLOT_ROWS: usize = 20_000;

/// The lock file in an output directory, held (an OS advisory lock, released when the process ends, however it
/// ends) while a run writes there, so two runs into one directory cannot interleave.
const LOCK_FILE: &str = ".impedance-lab.lock";
/// The list of the files the last run wrote, one per line; files of an earlier run that this one did not write
/// again are removed when it finishes.
pub const MANIFEST_FILE: &str = "manifest.txt";

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// An output directory owned by this run: created and locked before anything is simulated (an unwritable or busy
/// directory is found at once), files written whole or not at all ([`OutputDir::write_atomic`],
/// [`OutputDir::create`] + [`PartialFile::commit`]), and on [`OutputDir::finish`] a manifest naming this run's
/// files, with any file an earlier run listed and this one did not write removed.
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
    /// Held for the life of the value (the lock is released when the file closes).
    _lock: std::fs::File,
    written: Vec<String>,
}

impl OutputDir {
    /// Create and lock `dir`, and remove partial files an interrupted run left.
    pub fn open(dir: &Path) -> Result<OutputDir, OutputError> {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let lock_path = dir.join(LOCK_FILE);
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io_error(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(OutputError::Busy {
                    path: dir.display().to_string(),
                    lock: LOCK_FILE.into(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io_error(&lock_path)(e)),
        }
        for entry in std::fs::read_dir(dir).map_err(io_error(dir))?.flatten() {
            if entry
                .file_name()
                .to_string_lossy()
                .starts_with(crate::files::PARTIAL_PREFIX)
            {
                let _ = std::fs::remove_file(entry.path());
            }
        }
        Ok(OutputDir {
            dir: dir.to_path_buf(),
            _lock: lock,
            written: Vec::new(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A file being written under a temporary name in this directory; [`PartialFile::commit`] renames it to `name`.
    pub fn create(&self, name: &str) -> Result<PartialFile, OutputError> {
        let temp = crate::files::partial_path(&self.dir.join(name));
        let file = std::fs::File::create(&temp).map_err(io_error(&temp))?;
        Ok(PartialFile {
            writer: std::io::BufWriter::new(file),
            temp,
            path: self.dir.join(name),
        })
    }

    /// `bytes` into `name`, whole or not at all ([`crate::files::write_atomic`]).
    pub fn write_atomic(&mut self, name: &str, bytes: &[u8]) -> Result<PathBuf, OutputError> {
        let path = self.dir.join(name);
        crate::files::write_atomic(&path, bytes).map_err(io_error(&path))?;
        self.record_written(name);
        Ok(path)
    }

    /// Flush, rename into place, and remember the file for the manifest.
    pub fn commit(&mut self, f: PartialFile) -> Result<PathBuf, OutputError> {
        let PartialFile { writer, temp, path } = f;
        let file = writer.into_inner().map_err(|e| io_error(&temp)(e.into_error()))?;
        file.sync_all().map_err(io_error(&temp))?;
        drop(file);
        std::fs::rename(&temp, &path).map_err(io_error(&path))?;
        if let Some(name) = path.file_name().and_then(|n| n.to_str()) {
            self.record_written(name);
        }
        Ok(path)
    }

    /// Count `name`, written whole by someone else (e.g. [`crate::render::write_png`]), among this run's files.
    pub fn record_written(&mut self, name: &str) {
        self.written.push(name.to_string());
    }

    /// A complete file that a writer produced at `temp` (its [`crate::files::partial_path`]), renamed to `name`.
    pub fn rename_into_place(&mut self, temp: &Path, name: &str) -> Result<PathBuf, OutputError> {
        let path = self.dir.join(name);
        std::fs::rename(temp, &path).map_err(io_error(&path))?;
        self.record_written(name);
        Ok(path)
    }

    /// Write the manifest of this run's files and remove the files an earlier run's manifest named that this run
    /// did not write (only those: nothing else in the directory is touched).
    pub fn finish(mut self) -> Result<Vec<PathBuf>, OutputError> {
        let manifest = self.dir.join(MANIFEST_FILE);
        if let Ok(old) = crate::files::read_text_capped(&manifest, crate::files::FileKind::Manifest) {
            for name in old.lines().map(str::trim) {
                let safe = !name.is_empty() && Path::new(name).file_name() == Some(std::ffi::OsStr::new(name));
                if safe && name != MANIFEST_FILE && !self.written.iter().any(|w| w == name) {
                    let _ = std::fs::remove_file(self.dir.join(name));
                }
            }
        }
        let mut text = self.written.join("\n");
        text.push('\n');
        let files: Vec<PathBuf> = self.written.iter().map(|n| self.dir.join(n)).collect();
        self.write_atomic(MANIFEST_FILE, text.as_bytes())?;
        Ok(files)
    }
}

/// A file being written under a temporary name ([`OutputDir::create`]); dropped without
/// [`OutputDir::commit`], the temporary file stays and the next run into the directory removes it.
#[derive(Debug)]
pub struct PartialFile {
    pub writer: std::io::BufWriter<std::fs::File>,
    temp: PathBuf,
    path: PathBuf,
}

/// Where a headless run's rows go: every row into `trajectory.csv` as it comes, and a bounded, evenly thinned
/// copy ([`MAX_PLOT_ROWS`]) for the plots, so a long run's memory stays flat.
pub struct RunSink {
    csv: PartialFile,
    /// The plotted rows: every `stride`-th row.
    pub plot_rows: Recorder,
    stride: usize,
    seen: usize,
    /// The latest row, added to the plots at the end if the stride skipped it.
    last: Vec<f64>,
    last_kept: bool,
}

impl RunSink {
    /// Start `trajectory.csv` (header written) in `out`.
    pub fn new(out: &OutputDir, layout: &Recorder) -> Result<RunSink, OutputError> {
        let mut csv = out.create("trajectory.csv")?;
        layout
            .write_csv_rows(&mut csv.writer, std::iter::empty())
            .map_err(io_error(&csv.temp))?;
        Ok(RunSink {
            csv,
            plot_rows: layout.clone(),
            stride: 1,
            seen: 0,
            last: Vec::new(),
            last_kept: false,
        })
    }

    /// Complete `trajectory.csv` and the plotted rows (the last row always among them).
    pub fn finish(mut self, out: &mut OutputDir) -> Result<(PathBuf, Recorder), OutputError> {
        if !self.last_kept && !self.last.is_empty() {
            self.plot_rows.push_values(&self.last);
        }
        let path = out.commit(self.csv)?;
        Ok((path, self.plot_rows))
    }
}

impl RowSink for RunSink {
    type Error = OutputError;
    fn push_row(&mut self, row: &[f64]) -> Result<(), OutputError> {
        Recorder::write_csv_row(&mut self.csv.writer, row).map_err(io_error(&self.csv.temp))?;
        self.last_kept = self.seen.is_multiple_of(self.stride);
        if self.last_kept {
            self.plot_rows.push_values(row);
            if self.plot_rows.rows() > MAX_PLOT_ROWS {
                self.plot_rows.keep_every_other_row();
                self.stride *= 2;
            }
        }
        self.last.clear();
        self.last.extend_from_slice(row);
        self.seen += 1;
        Ok(())
    }
}

/// Run `sim` headless into `dir`: the directory is locked and checked first, rows stream into
/// `trajectory.csv`, then `summary.json`, the plots and the manifest; every file appears whole or not at all.
/// A divergence is a result (in the summary), not an error. Returns the summary and the files written.
pub fn run_to_dir(
    sim: &mut Simulation,
    dir: &Path,
    every: usize,
    limits: &RunLimits,
    progress: impl FnMut(usize),
) -> Result<(Summary, Vec<PathBuf>), RunError> {
    sim.plan(every, limits)?;
    let mut out = OutputDir::open(dir)?;
    let layout = Recorder::new(sim);
    let mut sink = RunSink::new(&out, &layout)?;
    let summary = sim.run_with(every, &layout, &mut sink, progress)?;
    let (_, plot_rows) = sink.finish(&mut out)?;
    write_summary_and_plots(&mut out, sim, &plot_rows, &summary)?;
    let files = out.finish()?;
    Ok((summary, files))
}

/// Why a headless run did not produce its files: the scenario asks for more than the limits, or writing failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Limits(#[from] SimulationError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Write everything for one run held in memory into `dir` (locked, atomic, with a manifest); returns the files
/// written (CSV, JSON, the plots, the manifest).
pub fn write_run(dir: &Path, sim: &Simulation, rec: &Recorder, summary: &Summary) -> Result<Vec<PathBuf>, OutputError> {
    let mut out = OutputDir::open(dir)?;
    let mut csv = out.create("trajectory.csv")?;
    rec.write_csv(&mut csv.writer).map_err(io_error(&csv.temp))?;
    out.commit(csv)?;
    write_summary_and_plots(&mut out, sim, rec, summary)?;
    out.finish()
}

/// `summary.json` and the PNG panels into `out`.
fn write_summary_and_plots(
    out: &mut OutputDir,
    sim: &Simulation,
    rec: &Recorder,
    summary: &Summary,
) -> Result<(), OutputError> {
    let json_path = out.path().join("summary.json");
    let text = serde_json::to_string_pretty(summary).map_err(|source| OutputError::Json {
        path: json_path.display().to_string(),
        source,
    })?;
    out.write_atomic("summary.json", (text + "\n").as_bytes())?;
    write_plots(out, sim, rec)
}

/// The PNG panels of a run, each written whole into `out`.
pub fn write_plots(out: &mut OutputDir, sim: &Simulation, rec: &Recorder) -> Result<(), OutputError> {
    let col = |column: Column| rec.values(column);
    let t = col(Column::Time)?;
    let mut plot = |file: String, what: &str, axes: (&str, &str), series: &[Series], equal_axes: bool| {
        // plotters writes the file itself: into the temporary name, renamed when complete
        let path = crate::files::partial_path(&out.path().join(&file));
        let title = format!("{} — {what}", sim.scenario.name);
        let panel = Panel {
            title: &title,
            x_label: axes.0,
            y_label: axes.1,
            equal_axes,
        };
        line_plot(&path, &panel, series, PLOT_SIZE)?;
        out.rename_into_place(&path, &file)?;
        Ok::<(), OutputError>(())
    };
    for (i, arm) in sim.arms.iter().enumerate() {
        let (name, arm_id) = (arm.name(), ArmId(i));
        let model = &sim.engine.model;
        // q vs q0, one colour per joint
        let mut q: Vec<(String, Vec<f64>, Option<Vec<f64>>)> = Vec::new();
        for (k, &joint) in arm.controller.arm.joints.iter().enumerate() {
            let q0 = if arm.has(TermKind::Joint) {
                Some(col(Column::Q0 { arm: arm_id, k })?)
            } else {
                None
            };
            q.push((model.joints[joint].name.clone(), col(Column::Qpos { joint })?, q0));
        }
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
        let p = Axis::ALL
            .map(|axis| col(Column::P { arm: arm_id, axis }))
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let p0 = if arm.has_point_target() {
            Axis::ALL
                .map(|axis| col(Column::P0 { arm: arm_id, axis }))
                .into_iter()
                .collect::<Result<Vec<_>, _>>()?
        } else {
            Vec::new()
        };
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
            let e = col(Column::OriErr { arm: arm_id })?;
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
    let mut logs: Vec<(String, Vec<f64>)> = Vec::new();
    for (i, arm) in sim.arms.iter().enumerate() {
        let site = sim.engine.model.sites[arm.controller.arm.site].name.clone();
        let d = col(Column::DetLambdaInv { arm: ArmId(i) })?;
        logs.push((site, d.iter().map(|v| v.log10()).collect()));
    }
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
    Ok(())
}

/// `index.md` of `impedance-lab figures`: per preset (`(description, summary, files written)`, in order) its
/// description, whether it completed, the task errors and drifts, and its plots.
pub fn figures_index(entries: &[(String, Summary, Vec<PathBuf>)]) -> String {
    let mut index = String::from(FIGURES_INDEX_HEADER);
    for (description, summary, files) in entries {
        write_figure_entry(&mut index, description, summary, files);
    }
    index
}

const FIGURES_INDEX_HEADER: &str = "# Impedance Lab: the report's figures\n\nEvery preset in `assets/scenarios/`, run headless by `impedance-lab figures`.\n";

/// One preset of `impedance-lab figures`: run, or not run because its robot could not be obtained.
#[derive(Debug, Clone)]
pub enum FigureEntry {
    Ran {
        description: String,
        summary: Summary,
        files: Vec<PathBuf>,
    },
    NotRun {
        name: String,
        description: String,
        /// Why (the robot's error).
        reason: String,
    },
}

/// [`figures_index`] with Baxter's presets first, then a `# Robot presets` part with the presets on the
/// built-in Menagerie robots (`scenario::ROBOT_PRESETS`), those not run saying why.
pub fn figures_index_with_robots(baxter: &[FigureEntry], robots: &[FigureEntry]) -> String {
    use std::fmt::Write;
    let mut index = String::from(FIGURES_INDEX_HEADER);
    let write_all = |index: &mut String, entries: &[FigureEntry]| {
        for e in entries {
            match e {
                FigureEntry::Ran {
                    description,
                    summary,
                    files,
                } => write_figure_entry(index, description, summary, files),
                FigureEntry::NotRun {
                    name,
                    description,
                    reason,
                } => {
                    let _ = write!(index, "\n## {name}\n\n{description}\n\n**Not run**: {reason}.\n");
                }
            }
        }
    };
    write_all(&mut index, baxter);
    if !robots.is_empty() {
        index.push_str(
            "\n# Robot presets\n\nThe presets on the built-in MuJoCo Menagerie robots (Panda, iiwa 14, xArm7, Gen3, ALOHA), \
             gravity on and compensated; each robot's files are found in `--robots DIR`, `IMPEDANCE_LAB_ROBOTS`, the cache, \
             or downloaded from the pinned Menagerie commit.\n",
        );
        write_all(&mut index, robots);
    }
    index
}

/// One preset's section of the figures index: description, outcome, task errors and drifts, plots.
fn write_figure_entry(index: &mut String, description: &str, summary: &Summary, files: &[PathBuf]) {
    use std::fmt::Write;
    let name = &summary.scenario;
    let _ = write!(index, "\n## {name}\n\n{description}\n\n");
    match &summary.unstable {
        Some(d) => {
            let _ = write!(index, "**Diverged** at t = {:.3} s: {d}.\n\n", d.time_s);
        }
        None => {
            let _ = write!(index, "Completed {:.3} s.\n\n", summary.simulated_s);
        }
    }
    for (arm, a) in &summary.arms {
        if let Some(e) = a.task_error {
            let _ = writeln!(index, "- {arm}: task error RMS {:.4} m, max {:.4} m", e.rms, e.max);
        }
        if !a.per_period_drift_rad.is_empty() {
            let d: Vec<String> = a.per_period_drift_rad.iter().map(|d| format!("{d:.2e}")).collect();
            let _ = writeln!(index, "- {arm}: joint drift per period {} rad", d.join(", "));
        }
        let _ = writeln!(
            index,
            "- {arm}: max |τ| commanded {:.3e} N·m, min det(J M⁻¹ Jᵀ) {:.3e}",
            a.max_abs_torque_nm, a.min_det_lambda_inv
        );
    }
    index.push('\n');
    let mut pngs: Vec<&str> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .filter_map(|p| p.file_name().and_then(|f| f.to_str()))
        .collect();
    pngs.sort();
    for f in pngs {
        let _ = writeln!(index, "![{name} {f}]({name}/{f})");
    }
}
