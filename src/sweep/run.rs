//! Running a sweep: each point is the scenario with the point's gains written into it ([`ParamPath::apply`]),
//! built afresh on a copy of the model and run headless to the end or its divergence (a divergence is a result:
//! when it happened is recorded); the points run in parallel on a rayon pool, in any order, their results kept
//! in grid order.

use super::spec::{Axis, Grid, Metric, ParamPath, Shard};
use super::{SweepError, SweepRecord, SweepSpec, VaryRecord};
use crate::model::Model;
use crate::scenario::{Scenario, fmt_num};
use crate::simulation::{Recorder, RowSink, RunLimits, Simulation, SimulationError, Summary};
use rayon::prelude::*;

/// What every point starts from: the scenario as read and its model as loaded, before any arm is set up.
#[derive(Debug, Clone)]
pub struct SweepBase {
    pub scenario: Scenario,
    /// Where the scenario came from, for messages and `sweep.json`.
    pub file: String,
    /// SHA-256 (hex) of the scenario file's text.
    pub scenario_sha256: String,
    pub model: Model,
}

impl SweepBase {
    /// `text` is the scenario file's text (hashed into `sweep.json`).
    pub fn new(scenario: Scenario, file: &str, text: &str, model: Model) -> SweepBase {
        use sha2::Digest;
        let digest = sha2::Sha256::digest(text.as_bytes());
        let scenario_sha256 = digest.iter().map(|b| format!("{b:02x}")).collect();
        SweepBase {
            scenario,
            file: file.to_string(),
            scenario_sha256,
            model,
        }
    }
}

/// A sweep ready to run: the base, the grid and metrics checked against the scenario, the points' duration.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub base: SweepBase,
    pub spec: SweepSpec,
    /// The arms the parameters name (the metrics are over them).
    pub arms: Vec<String>,
}

/// One point's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Its place in the grid ([`Grid::coords`]).
    pub index: usize,
    /// The parameters' values, one per axis.
    pub values: Vec<f64>,
    /// The metrics with a column ([`SweepSpec::value_metrics`]), in order.
    pub metrics: Vec<f64>,
    /// When the run diverged, if it did.
    pub diverged_at_s: Option<f64>,
}

/// A sink that keeps no rows: a sweep needs only the summary, which is accumulated over every step anyway.
struct Discard;

impl RowSink for Discard {
    type Error = std::convert::Infallible;
    fn push_row(&mut self, _row: &[f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Run `sim` to its end (or divergence) as `impedance-lab run` does ([`Simulation::run_with`]), keeping no rows.
pub fn run_summary(sim: &mut Simulation) -> Summary {
    let layout = Recorder::new(sim);
    match sim.run_with(usize::MAX, &layout, &mut Discard, |_| {}) {
        Ok(summary) => summary,
        Err(never) => match never {},
    }
}

impl Sweep {
    /// Check the axes and metrics against the scenario (every parameter's arm and term exist and are on, every
    /// metric applies to the swept arms), set the duration (`--duration`, else the scenario's), and build the
    /// grid's first and last points (so a gain the controller refuses, or a run beyond `limits`, is found
    /// before any work). `metrics` empty: `task_rms` (where every swept arm has a task target), `max_torque`,
    /// `diverged`.
    pub fn prepare(
        mut base: SweepBase,
        axes: Vec<Axis>,
        mut metrics: Vec<Metric>,
        duration_s: Option<f64>,
        limits: &RunLimits,
    ) -> Result<Sweep, SweepError> {
        let spec_err = |flag: &str, m: String| SweepError::Spec(format!("{flag}: {m}"));
        for a in &axes {
            a.param
                .check(&base.scenario)
                .map_err(|m| spec_err(&format!("--vary {}", a.text.escape_debug()), m))?;
        }
        let grid = Grid::new(axes).map_err(SweepError::Spec)?;
        let arms = grid.arms();
        if metrics.is_empty() {
            if Metric::TaskRms.check(&base.scenario, &arms).is_ok() {
                metrics.push(Metric::TaskRms);
            }
            metrics.extend([Metric::MaxTorque, Metric::Diverged]);
        }
        for (i, m) in metrics.iter().enumerate() {
            if metrics[..i].contains(m) {
                return Err(spec_err("--metric", format!("`{}` is named twice", m.name())));
            }
            m.check(&base.scenario, &arms).map_err(|e| spec_err("--metric", e))?;
        }
        if let Some(d) = duration_s {
            if !(d.is_finite() && d > 0.0) {
                return Err(spec_err(
                    "--duration",
                    format!("{}: must be a positive time (s)", fmt_num(d)),
                ));
            }
            base.scenario.duration = d;
        }
        let sweep = Sweep {
            base,
            spec: SweepSpec { grid, metrics },
            arms,
        };
        for i in [0, sweep.spec.grid.len() - 1] {
            let sim = sweep.simulation(i)?;
            sim.plan(usize::MAX, limits)
                .map_err(|source| match (&source, duration_s) {
                    // the duration is the flag's, not the file's: the flag is named
                    (SimulationError::Invalid { field, message, .. }, Some(_)) if field == "duration" => {
                        spec_err("--duration", message.clone())
                    }
                    _ => SweepError::Simulation {
                        point: sweep.point_name(i),
                        source: Box::new(source),
                    },
                })?;
        }
        Ok(sweep)
    }

    /// `right.position.k = 100, right.position.b = 10` (point 3).
    pub fn point_name(&self, i: usize) -> String {
        let parts: Vec<String> = self
            .spec
            .grid
            .axes
            .iter()
            .zip(self.spec.grid.values(i))
            .map(|(a, v)| format!("{} = {}", a.param, fmt_num(v)))
            .collect();
        format!("{i} ({})", parts.join(", "))
    }

    /// The scenario of point `i`: the base with the point's gains written in.
    pub fn scenario(&self, i: usize) -> Scenario {
        let mut scenario = self.base.scenario.clone();
        for (axis, v) in self.spec.grid.axes.iter().zip(self.spec.grid.values(i)) {
            axis.param.apply(&mut scenario, v);
        }
        scenario
    }

    /// Point `i` built, at t = 0.
    pub fn simulation(&self, i: usize) -> Result<Simulation, SweepError> {
        Simulation::with_model(self.scenario(i), &self.base.file, self.base.model.clone()).map_err(|source| {
            SweepError::Simulation {
                point: self.point_name(i),
                source: Box::new(source),
            }
        })
    }

    /// Run point `i` and measure it.
    pub fn run_point(&self, i: usize) -> Result<PointResult, SweepError> {
        let mut sim = self.simulation(i)?;
        let summary = run_summary(&mut sim);
        Ok(PointResult {
            index: i,
            values: self.spec.grid.values(i),
            metrics: self
                .spec
                .value_metrics()
                .map(|m| m.value(&summary, &self.arms))
                .collect(),
            diverged_at_s: summary.unstable.as_ref().map(|d| d.time_s),
        })
    }

    /// The points of `shard` (all without one), in parallel on `jobs` threads (rayon's default, one per core,
    /// without), `progress` called once per finished point (from any thread); results in grid order.
    pub fn run_points(
        &self,
        shard: Option<Shard>,
        jobs: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<PointResult>, SweepError> {
        let total = self.spec.grid.len();
        let indices: Vec<usize> = match shard {
            Some(s) => {
                self.spec.grid.check_shard(s).map_err(SweepError::Spec)?;
                s.indices(total).collect()
            }
            None => (0..total).collect(),
        };
        let mut pool = rayon::ThreadPoolBuilder::new();
        if let Some(j) = jobs {
            pool = pool.num_threads(j);
        }
        let pool = pool
            .build()
            .map_err(|e| SweepError::Spec(format!("--jobs: cannot start the threads: {e}")))?;
        pool.install(|| {
            indices
                .par_iter()
                .map(|&i| {
                    let r = self.run_point(i);
                    progress();
                    r
                })
                .collect()
        })
    }

    /// `sweep.json` of this sweep (of `shard` of it).
    pub fn record(&self, shard: Option<Shard>) -> SweepRecord {
        record_of(
            &self.spec,
            &self.base.scenario.name,
            &self.base.file,
            &self.base.scenario_sha256,
            self.base.scenario.duration,
            shard,
        )
    }
}

/// `sweep.json`'s content for `spec`.
pub fn record_of(
    spec: &SweepSpec,
    scenario: &str,
    source: &str,
    sha256: &str,
    duration_s: f64,
    shard: Option<Shard>,
) -> SweepRecord {
    SweepRecord {
        format: super::FORMAT.into(),
        program: super::PROGRAM.into(),
        scenario: scenario.into(),
        scenario_source: source.into(),
        scenario_sha256: sha256.into(),
        duration_s,
        vary: spec
            .grid
            .axes
            .iter()
            .map(|a| VaryRecord {
                spec: a.text.clone(),
                param: a.param.to_string(),
                scale: a.scale.name().into(),
                unit: ParamPath::unit(&a.param).into(),
                values: a.values.clone(),
            })
            .collect(),
        metrics: spec.metrics.iter().map(|m| m.name().to_string()).collect(),
        points: spec.grid.len(),
        columns: spec.columns(),
        shard,
    }
}
