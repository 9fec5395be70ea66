//! Gain sweeps (`impedance-lab sweep`, `sweep-merge`): a scenario run headless at every point of a grid of gains
//! ([`spec`]: `--vary right.position.k=10..1000:log:20`), in parallel ([`run`], rayon), measured ([`Metric`]) and
//! written as `sweep.csv` (one row per point in grid order, numbers in one fixed format), `sweep.json` (what was
//! swept, to check shards against each other) and one heatmap PNG per metric ([`heatmap`]) with the stability
//! boundary outlined. `--shard I/N` runs one of N interleaved slices; [`merge`] joins the shards' directories
//! into the same files, `sweep.csv` byte for byte what one unsharded run writes.

pub mod heatmap;
pub mod merge;
pub mod run;
pub mod spec;

pub use run::{PointResult, Sweep, SweepBase};
pub use spec::{Axis, Field, Grid, Metric, ParamPath, Scale, Shard};

use crate::output::OutputError;
use crate::plot::PlotError;
use crate::scenario::fmt_num;
use crate::simulation::SimulationError;

/// `sweep.json`'s first field: the layout of these files (bumped when it changes; a merge refuses others).
pub const FORMAT: &str = "impedance-lab sweep 1";
/// The program that wrote a sweep; shards from different builds are not merged (their numbers may differ).
pub const PROGRAM: &str = concat!("impedance-lab ", env!("CARGO_PKG_VERSION"));

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A bad flag value or one the scenario does not fit; the message names the flag.
    #[error("{0}")]
    Spec(String),
    /// A point's run could not be built (its gains, the scenario).
    #[error("sweep point {point}: {source}")]
    Simulation {
        point: String,
        #[source]
        source: Box<SimulationError>,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A shard directory that does not fit the others (or is not a shard); names the directory.
    #[error("{dir}: {message}")]
    Merge { dir: String, message: String },
}

/// One varied parameter in `sweep.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VaryRecord {
    /// The `--vary` value as written; a merge re-parses it, so every shard's grid is the same to the bit.
    pub spec: String,
    pub param: String,
    pub scale: String,
    pub unit: String,
    pub values: Vec<f64>,
}

/// `sweep.json`: what was swept, enough to check that shards belong together and to redraw the heatmaps.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepRecord {
    pub format: String,
    pub program: String,
    pub scenario: String,
    /// Where the scenario came from (a file as given, or `assets/scenarios/<preset>.toml`).
    pub scenario_source: String,
    /// SHA-256 of the scenario file's text: shards of different scenario files are not merged.
    pub scenario_sha256: String,
    /// Simulated time of each point (the scenario's, or `--duration`).
    pub duration_s: f64,
    pub vary: Vec<VaryRecord>,
    pub metrics: Vec<String>,
    /// Points of the whole grid.
    pub points: usize,
    /// Columns of `sweep.csv`.
    pub columns: Vec<String>,
    /// This directory's slice, or none for a whole sweep.
    pub shard: Option<Shard>,
}

/// What a sweep measures over which grid (from the flags, or re-read from a `sweep.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub grid: Grid,
    pub metrics: Vec<Metric>,
}

impl SweepSpec {
    /// The metrics with a column of their own (`diverged` is always written, with `diverged_at_s`).
    pub fn value_metrics(&self) -> impl Iterator<Item = Metric> + '_ {
        self.metrics.iter().copied().filter(|m| *m != Metric::Diverged)
    }

    /// `sweep.csv`'s columns: `index`, each parameter, each metric but `diverged`, `diverged`, `diverged_at_s`.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["index".to_string()];
        c.extend(self.grid.axes.iter().map(|a| a.param.to_string()));
        c.extend(self.value_metrics().map(|m| m.column().to_string()));
        c.push("diverged".into());
        c.push("diverged_at_s".into());
        c
    }

    /// The spec a `sweep.json` describes: its `--vary` values re-parsed (not checked against a scenario: the
    /// sweep that wrote it did) and its metric names.
    pub fn from_record(r: &SweepRecord) -> Result<SweepSpec, String> {
        let axes = r
            .vary
            .iter()
            .map(|v| Axis::parse(&v.spec))
            .collect::<Result<Vec<_>, _>>()?;
        let grid = Grid::new(axes)?;
        let metrics = spec::parse_metrics(&r.metrics)?;
        Ok(SweepSpec { grid, metrics })
    }
}

/// The header line of `sweep.csv` (with its newline).
pub fn csv_header(spec: &SweepSpec) -> String {
    let mut s = spec.columns().join(",");
    s.push('\n');
    s
}

/// A number in `sweep.csv`: [`fmt_num`], the shortest text that reads back as the same `f64` (plain in
/// 1e-4..1e7, `1.5e-7` beyond, `NaN`, `inf`), so a merged sweep is byte-identical and re-reads exactly.
pub fn csv_num(x: f64) -> String {
    fmt_num(x)
}

/// One row of `sweep.csv` (with its newline).
pub fn csv_row(r: &PointResult) -> String {
    let mut s = r.index.to_string();
    for &v in r.values.iter().chain(&r.metrics) {
        s.push(',');
        s.push_str(&csv_num(v));
    }
    s.push_str(if r.diverged_at_s.is_some() { ",1," } else { ",0," });
    if let Some(t) = r.diverged_at_s {
        s.push_str(&csv_num(t));
    }
    s.push('\n');
    s
}

/// The whole `sweep.csv` of these rows (in the order given).
pub fn csv_text(spec: &SweepSpec, rows: &[PointResult]) -> String {
    let mut s = csv_header(spec);
    for r in rows {
        s.push_str(&csv_row(r));
    }
    s
}

/// A row of `sweep.csv` read back (the inverse of [`csv_row`]); the message says what is wrong.
pub fn parse_csv_row(line: &str, spec: &SweepSpec) -> Result<PointResult, String> {
    let fields: Vec<&str> = line.split(',').collect();
    let n_axes = spec.grid.axes.len();
    let n_metrics = spec.value_metrics().count();
    let want = 1 + n_axes + n_metrics + 2;
    if fields.len() != want {
        return Err(format!("{} fields, expected {want}", fields.len()));
    }
    let index: usize = fields[0]
        .parse()
        .map_err(|_| format!("index `{}` is not a whole number", fields[0].escape_debug()))?;
    if index >= spec.grid.len() {
        return Err(format!("index {index} is beyond the grid's {} points", spec.grid.len()));
    }
    let num = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("`{}` is not a number", s.escape_debug()))
    };
    let values = fields[1..1 + n_axes]
        .iter()
        .map(|s| num(s))
        .collect::<Result<Vec<_>, _>>()?;
    if values != spec.grid.values(index) {
        return Err(format!("the parameters of point {index} are not the grid's"));
    }
    let metrics = fields[1 + n_axes..1 + n_axes + n_metrics]
        .iter()
        .map(|s| num(s))
        .collect::<Result<Vec<_>, _>>()?;
    let diverged_at_s = match (fields[want - 2], fields[want - 1]) {
        ("0", "") => None,
        ("1", t) => Some(num(t)?),
        (d, t) => {
            return Err(format!(
                "diverged `{}`, diverged_at_s `{}`: expected 0 and nothing, or 1 and a time",
                d.escape_debug(),
                t.escape_debug()
            ));
        }
    };
    Ok(PointResult {
        index,
        values,
        metrics,
        diverged_at_s,
    })
}

/// What a sweep (or a merge) wrote.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// Points in this directory's `sweep.csv`.
    pub points: usize,
    /// How many of them diverged.
    pub diverged: usize,
    pub files: Vec<std::path::PathBuf>,
}

/// The heatmap file of a metric.
pub fn heatmap_file(m: Metric) -> String {
    format!("heatmap_{}.png", m.name())
}

/// `sweep.json`, `sweep.csv` and, for a whole sweep (not a shard), one heatmap per metric into `out`, each
/// written whole under a temporary name and renamed; then the manifest.
pub fn write_outputs(
    mut out: crate::output::OutputDir,
    record: &SweepRecord,
    spec: &SweepSpec,
    rows: &[PointResult],
) -> Result<SweepOutcome, SweepError> {
    let json_path = out.path().join("sweep.json");
    let json = serde_json::to_string_pretty(record).map_err(|source| OutputError::Json {
        path: json_path.display().to_string(),
        source,
    })?;
    out.write_atomic("sweep.json", (json + "\n").as_bytes())?;
    out.write_atomic("sweep.csv", csv_text(spec, rows).as_bytes())?;
    if record.shard.is_none() {
        for &m in &spec.metrics {
            let name = heatmap_file(m);
            let temp = crate::files::partial_path(&out.path().join(&name));
            heatmap::draw(&temp, &record.scenario, spec, rows, m)?;
            out.rename_into_place(&temp, &name)?;
        }
    }
    let diverged = rows.iter().filter(|r| r.diverged_at_s.is_some()).count();
    let files = out.finish()?;
    Ok(SweepOutcome {
        points: rows.len(),
        diverged,
        files,
    })
}

/// Run `sweep` (or `shard` of it) into `dir`: the directory is locked first (a busy or unwritable one is found
/// before any point runs), then the points run ([`Sweep::run_points`]) and the files are written.
pub fn run_to_dir(
    sweep: &Sweep,
    dir: &std::path::Path,
    shard: Option<Shard>,
    jobs: Option<usize>,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepOutcome, SweepError> {
    if let Some(s) = shard {
        sweep.spec.grid.check_shard(s).map_err(SweepError::Spec)?;
    }
    let out = crate::output::OutputDir::open(dir)?;
    let rows = sweep.run_points(shard, jobs, progress)?;
    write_outputs(out, &sweep.record(shard), &sweep.spec, &rows)
}
