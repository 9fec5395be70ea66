//! What a sweep varies and measures: typed parameter paths (`right.position.k`), their values (`A..B:lin:N`,
//! `A..B:log:N`, `a,b,c`), the metrics, the grid of every combination in a fixed order, and its shards.
//!
//! Every count from the command line has a limit ([`MAX_PER_AXIS`], [`MAX_POINTS`], [`MAX_AXES`]) and every
//! error names the flag (`--vary`, `--metric`, `--shard`) and what it found.

use crate::control::TermKind;
use crate::scenario::{Scenario, TermSpec, fmt_num};

/// The most values one `--vary` may take.
pub const MAX_PER_AXIS: usize = 1000;
/// The most points (runs) one sweep may have: the product of the axes' sizes.
pub const MAX_POINTS: usize = 10_000;
/// The most `--vary` flags.
pub const MAX_AXES: usize = 6;

/// Which gain of a term a parameter sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// `k`: the stiffness, isotropic (k·I) for the position, OSC and joint terms, the scalar k_θ for orientation.
    Stiffness,
    /// `b`: the damping, as `k`.
    Damping,
    /// `lambda`: the OSC's damped-inverse λ in Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹ (the term becomes damped).
    Lambda,
}

impl Field {
    pub fn name(self) -> &'static str {
        match self {
            Field::Stiffness => "k",
            Field::Damping => "b",
            Field::Lambda => "lambda",
        }
    }
}

/// One varied gain, `<arm>.<term>.<field>`: `right.position.k`, `left.joint.b`, `right.osc.lambda`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamPath {
    pub arm: String,
    pub term: TermKind,
    pub field: Field,
}

impl std::fmt::Display for ParamPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}.{}", self.arm, self.term.name(), self.field.name())
    }
}

/// The fields each term has (`gravity` has none).
fn fields_of(term: TermKind) -> &'static [Field] {
    match term {
        TermKind::Joint | TermKind::Position | TermKind::Orientation => &[Field::Stiffness, Field::Damping],
        TermKind::OperationalSpace => &[Field::Stiffness, Field::Damping, Field::Lambda],
        TermKind::Gravity => &[],
    }
}

impl ParamPath {
    /// `<arm>.<term>.<field>`, the term by [`TermKind::from_name`], the field one the term has.
    pub fn parse(text: &str) -> Result<ParamPath, String> {
        let parts: Vec<&str> = text.split('.').collect();
        let [arm, term, field] = parts[..] else {
            return Err(format!(
                "`{}`: a parameter is <arm>.<term>.<field>, e.g. right.position.k",
                text.escape_debug()
            ));
        };
        if arm.is_empty() {
            return Err(format!("`{}`: the arm's name is empty", text.escape_debug()));
        }
        let term = TermKind::from_name(term).ok_or_else(|| {
            let names: Vec<&str> = TermKind::ALL.iter().map(|t| t.name()).collect();
            format!(
                "`{}`: `{}` is not a term ({})",
                text.escape_debug(),
                term.escape_debug(),
                names.join(", ")
            )
        })?;
        let fields = fields_of(term);
        let field = fields.iter().copied().find(|f| f.name() == field).ok_or_else(|| {
            if fields.is_empty() {
                format!(
                    "`{}`: the {} term has no gains to vary",
                    text.escape_debug(),
                    term.name()
                )
            } else {
                let names: Vec<&str> = fields.iter().map(|f| f.name()).collect();
                format!(
                    "`{}`: the {} term's fields are {}",
                    text.escape_debug(),
                    term.name(),
                    names.join(", ")
                )
            }
        })?;
        Ok(ParamPath {
            arm: arm.to_string(),
            term,
            field,
        })
    }

    /// The unit of the parameter's values (a hinge arm's joint gains; a slide joint's would be N/m, N·s/m).
    pub fn unit(&self) -> &'static str {
        match (self.term, self.field) {
            (TermKind::Position | TermKind::OperationalSpace, Field::Stiffness) => "N/m",
            (TermKind::Position | TermKind::OperationalSpace, Field::Damping) => "N·s/m",
            (TermKind::Joint | TermKind::Orientation, Field::Stiffness) => "N·m/rad",
            (TermKind::Joint | TermKind::Orientation, Field::Damping) => "N·m·s/rad",
            // Λ⁻¹ = J M⁻¹ Jᵀ is in 1/kg, so λ² is too
            (_, Field::Lambda) => "kg^-1/2",
            (TermKind::Gravity, _) => "",
        }
    }

    /// Whether `v` is a value this gain may take: finite and positive (the matrices must be positive definite,
    /// a damped λ positive), except k_θ's damping b_θ, which may be 0.
    pub fn check_value(&self, v: f64) -> Result<(), String> {
        let zero_ok = self.term == TermKind::Orientation && self.field == Field::Damping;
        if !v.is_finite() || v < 0.0 || (v == 0.0 && !zero_ok) {
            let need = if zero_ok { "≥ 0" } else { "> 0" };
            return Err(format!("{self} = {}: must be finite and {need}", fmt_num(v)));
        }
        Ok(())
    }

    /// The scenario's term this parameter sets: the arm must exist and configure the term, switched on.
    pub fn check(&self, scenario: &Scenario) -> Result<(), String> {
        let Some(arm) = scenario.arms.get(&self.arm) else {
            let names: Vec<&str> = scenario.arms.keys().map(String::as_str).collect();
            return Err(format!(
                "{self}: scenario `{}` has no arm `{}` (its arms: {})",
                scenario.name,
                self.arm,
                names.join(", ")
            ));
        };
        let Some(term) = arm.terms.iter().find(|t| term_kind(t) == self.term) else {
            let names: Vec<&str> = arm.terms.iter().map(|t| term_kind(t).name()).collect();
            return Err(format!(
                "{self}: arm `{}` has no {} term (its terms: {})",
                self.arm,
                self.term.name(),
                names.join(", ")
            ));
        };
        if !term_enabled(term) {
            return Err(format!(
                "{self}: arm `{}`'s {} term is switched off (enabled = false): varying it changes nothing",
                self.arm,
                self.term.name()
            ));
        }
        Ok(())
    }

    /// Set the gain in `scenario` (checked by [`Self::check`]): `k` and `b` become the isotropic `Gain::Scalar`
    /// a scenario file writes as one number; `lambda` makes the OSC damped.
    pub fn apply(&self, scenario: &mut Scenario, v: f64) {
        use crate::scenario::Gain;
        let Some(arm) = scenario.arms.get_mut(&self.arm) else {
            return;
        };
        for term in arm.terms.iter_mut().filter(|t| term_kind(t) == self.term) {
            match (term, self.field) {
                (
                    TermSpec::Joint { stiffness, .. }
                    | TermSpec::Position { stiffness, .. }
                    | TermSpec::Osc { stiffness, .. },
                    Field::Stiffness,
                ) => *stiffness = Gain::Scalar(v),
                (
                    TermSpec::Joint { damping, .. }
                    | TermSpec::Position { damping, .. }
                    | TermSpec::Osc { damping, .. },
                    Field::Damping,
                ) => *damping = Gain::Scalar(v),
                (TermSpec::Orientation { stiffness, .. }, Field::Stiffness) => *stiffness = v,
                (TermSpec::Orientation { damping, .. }, Field::Damping) => *damping = v,
                (TermSpec::Osc { damped_lambda, .. }, Field::Lambda) => *damped_lambda = Some(v),
                _ => {}
            }
        }
    }
}

/// A scenario term's kind.
pub fn term_kind(t: &TermSpec) -> TermKind {
    match t {
        TermSpec::Joint { .. } => TermKind::Joint,
        TermSpec::Position { .. } => TermKind::Position,
        TermSpec::Orientation { .. } => TermKind::Orientation,
        TermSpec::Gravity { .. } => TermKind::Gravity,
        TermSpec::Osc { .. } => TermKind::OperationalSpace,
    }
}

fn term_enabled(t: &TermSpec) -> bool {
    match t {
        TermSpec::Joint { enabled, .. }
        | TermSpec::Position { enabled, .. }
        | TermSpec::Orientation { enabled, .. }
        | TermSpec::Gravity { enabled }
        | TermSpec::Osc { enabled, .. } => *enabled,
    }
}

/// How an axis's values were given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `A..B:lin:N`: evenly spaced.
    Lin,
    /// `A..B:log:N`: evenly spaced in log (a geometric sequence); plotted on a log axis.
    Log,
    /// `a,b,c`: as listed (increasing).
    List,
}

impl Scale {
    pub fn name(self) -> &'static str {
        match self {
            Scale::Lin => "lin",
            Scale::Log => "log",
            Scale::List => "list",
        }
    }
}

/// One `--vary PATH=VALUES`: the parameter and its values, increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The flag's value as written (recorded in `sweep.json`; a merge re-reads it).
    pub text: String,
    pub param: ParamPath,
    pub scale: Scale,
    pub values: Vec<f64>,
}

/// `i`-th of `n` values from `a` to `b` evenly spaced: a + (b − a)·i/(n − 1), the ends exact.
pub fn lin_value(a: f64, b: f64, i: usize, n: usize) -> f64 {
    if i + 1 == n {
        return b;
    }
    a + (b - a) * (i as f64 / (n - 1) as f64)
}

/// `i`-th of `n` values from `a` to `b` evenly spaced in log: exp(ln a + (ln b − ln a)·i/(n − 1)), i.e. the
/// geometric sequence a·(b/a)^(i/(n − 1)); the ends exact.
pub fn log_value(a: f64, b: f64, i: usize, n: usize) -> f64 {
    if i == 0 {
        return a;
    }
    if i + 1 == n {
        return b;
    }
    (a.ln() + (b.ln() - a.ln()) * (i as f64 / (n - 1) as f64)).exp()
}

fn parse_number(s: &str, what: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{}` is not a number", s.trim().escape_debug()))?;
    if !v.is_finite() {
        return Err(format!("{what} `{}` is not finite", s.trim().escape_debug()));
    }
    Ok(v)
}

impl Axis {
    /// `PATH=A..B:lin:N`, `PATH=A..B:log:N` (2 ≤ N ≤ [`MAX_PER_AXIS`], A < B, both > 0 for log) or `PATH=a,b,c`
    /// (1 to [`MAX_PER_AXIS`] increasing values); every value checked by [`ParamPath::check_value`]. The
    /// message does not name the flag (the caller adds `--vary`).
    pub fn parse(text: &str) -> Result<Axis, String> {
        let shown = text.escape_debug();
        let (path, spec) = text
            .split_once('=')
            .ok_or_else(|| format!("`{shown}`: expected PATH=VALUES, e.g. right.position.k=10..1000:log:20"))?;
        let param = ParamPath::parse(path.trim())?;
        let (scale, values) = if let Some((range, rest)) = spec.split_once(':') {
            let (a, b) = range
                .split_once("..")
                .ok_or_else(|| format!("`{shown}`: a range is A..B:lin:N or A..B:log:N"))?;
            let (a, b) = (parse_number(a, "the start")?, parse_number(b, "the end")?);
            let (scale, n) = rest
                .split_once(':')
                .ok_or_else(|| format!("`{shown}`: a range is A..B:lin:N or A..B:log:N (the count N is missing)"))?;
            let scale = match scale.trim() {
                "lin" => Scale::Lin,
                "log" => Scale::Log,
                other => {
                    return Err(format!(
                        "`{shown}`: `{}` is not a spacing (lin or log)",
                        other.escape_debug()
                    ));
                }
            };
            let n: usize = n
                .trim()
                .parse()
                .ok()
                .filter(|n| (2..=MAX_PER_AXIS).contains(n))
                .ok_or_else(|| {
                    format!(
                        "`{shown}`: the count must be a whole number from 2 to {MAX_PER_AXIS} (one value: write it \
                         alone)"
                    )
                })?;
            if a >= b {
                return Err(format!(
                    "`{shown}`: the start {} must be below the end {}",
                    fmt_num(a),
                    fmt_num(b)
                ));
            }
            if scale == Scale::Log && a <= 0.0 {
                return Err(format!("`{shown}`: a log range needs a start > 0, got {}", fmt_num(a)));
            }
            let values: Vec<f64> = (0..n)
                .map(|i| match scale {
                    Scale::Log => log_value(a, b, i, n),
                    _ => lin_value(a, b, i, n),
                })
                .collect();
            (scale, values)
        } else {
            let items: Vec<&str> = spec.split(',').collect();
            if items.len() > MAX_PER_AXIS {
                return Err(format!(
                    "`{}…`: {} values, more than the limit of {MAX_PER_AXIS} per parameter",
                    path.escape_debug(),
                    items.len()
                ));
            }
            let values = items
                .iter()
                .map(|s| parse_number(s, "the value"))
                .collect::<Result<Vec<f64>, String>>()
                .map_err(|e| format!("`{shown}`: {e}"))?;
            if let Some(w) = values.windows(2).find(|w| w[0] >= w[1]) {
                return Err(format!(
                    "`{shown}`: list the values in increasing order ({} then {})",
                    fmt_num(w[0]),
                    fmt_num(w[1])
                ));
            }
            (Scale::List, values)
        };
        for &v in &values {
            param.check_value(v).map_err(|e| format!("`{shown}`: {e}"))?;
        }
        Ok(Axis {
            text: text.to_string(),
            param,
            scale,
            values,
        })
    }
}

/// What is measured per point. Over the run (up to its divergence, if it diverged) and over the swept arms (the
/// arms the `--vary` parameters name; with several, the largest of theirs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// RMS over every step of ‖p₀ − p‖, the arm's end effector from its task-space target (m). Needs a
    /// position or OSC term on each swept arm (an arm with joint terms only has no task target: use
    /// `final_joint_error`).
    TaskRms,
    /// The largest ‖p₀ − p‖ over the run (m); needs a task target as `task_rms`.
    TaskMax,
    /// The largest |τ_k| the controller commanded over the arm's joints and the run (N·m).
    MaxTorque,
    /// ‖q − q₀‖ over the arm's joints at the end (rad); needs a joint term on each swept arm.
    FinalJointError,
    /// 1 when the run diverged (the engine saw a NaN, infinite or > 1e10 acceleration), else 0.
    Diverged,
}

impl Metric {
    pub const ALL: [Metric; 5] = [
        Metric::TaskRms,
        Metric::TaskMax,
        Metric::MaxTorque,
        Metric::FinalJointError,
        Metric::Diverged,
    ];

    /// The name `--metric` takes.
    pub fn name(self) -> &'static str {
        match self {
            Metric::TaskRms => "task_rms",
            Metric::TaskMax => "task_max",
            Metric::MaxTorque => "max_torque",
            Metric::FinalJointError => "final_joint_error",
            Metric::Diverged => "diverged",
        }
    }

    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Its column in `sweep.csv` (the name with the unit); `diverged` is always there, with `diverged_at_s`.
    pub fn column(self) -> &'static str {
        match self {
            Metric::TaskRms => "task_rms_m",
            Metric::TaskMax => "task_max_m",
            Metric::MaxTorque => "max_torque_nm",
            Metric::FinalJointError => "final_joint_error_rad",
            Metric::Diverged => "diverged",
        }
    }

    /// What a heatmap's colour bar says (characters the embedded font has).
    pub fn label(self) -> &'static str {
        match self {
            Metric::TaskRms => "task error RMS |p0 - p| (m)",
            Metric::TaskMax => "largest task error |p0 - p| (m)",
            Metric::MaxTorque => "largest |τ| (N·m)",
            Metric::FinalJointError => "final |q - q0| (rad)",
            Metric::Diverged => "diverged (1) or not (0)",
        }
    }

    /// Whether every swept arm of `scenario` has what the metric measures.
    pub fn check(self, scenario: &Scenario, arms: &[String]) -> Result<(), String> {
        let need: &[TermKind] = match self {
            Metric::TaskRms | Metric::TaskMax => &[TermKind::Position, TermKind::OperationalSpace],
            Metric::FinalJointError => &[TermKind::Joint],
            Metric::MaxTorque | Metric::Diverged => return Ok(()),
        };
        for arm in arms {
            let has = scenario
                .arms
                .get(arm)
                .is_some_and(|a| a.terms.iter().any(|t| need.contains(&term_kind(t))));
            if !has {
                let what = match self {
                    Metric::FinalJointError => "a joint term (its q₀)",
                    _ => "a task-space target (a position or osc term); use final_joint_error",
                };
                return Err(format!("{}: arm `{arm}` has no {what}", self.name()));
            }
        }
        Ok(())
    }

    /// The metric of one finished run over the swept `arms` (the largest among them); NaN when an arm lacks it
    /// (not after [`Self::check`]).
    pub fn value(self, summary: &crate::simulation::Summary, arms: &[String]) -> f64 {
        if self == Metric::Diverged {
            return if summary.unstable.is_some() { 1.0 } else { 0.0 };
        }
        let mut worst = f64::NEG_INFINITY;
        for name in arms {
            let Some(a) = summary.arms.get(name) else {
                return f64::NAN;
            };
            let v = match self {
                Metric::TaskRms => a.task_error.map(|e| e.rms),
                Metric::TaskMax => a.task_error.map(|e| e.max),
                Metric::MaxTorque => Some(a.max_abs_torque_nm),
                Metric::FinalJointError => a.final_joint_error_rad,
                Metric::Diverged => None,
            };
            match v {
                Some(v) if v.is_nan() => return f64::NAN,
                Some(v) => worst = worst.max(v),
                None => return f64::NAN,
            }
        }
        worst
    }
}

/// `--metric a,b,c` (repeatable): names from [`Metric::ALL`], each once.
pub fn parse_metrics(texts: &[String]) -> Result<Vec<Metric>, String> {
    let mut metrics = Vec::new();
    for text in texts {
        for name in text.split(',').map(str::trim) {
            let m = Metric::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "--metric: `{}` is not a metric ({})",
                    name.escape_debug(),
                    names.join(", ")
                )
            })?;
            if metrics.contains(&m) {
                return Err(format!("--metric: `{name}` is named twice"));
            }
            metrics.push(m);
        }
    }
    Ok(metrics)
}

/// `--shard I/N`: the I-th (1-based) of N disjoint slices of the grid, points I − 1, I − 1 + N, I − 1 + 2N, …
/// (interleaved, so each shard gets some of every region: diverging corners end early).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// `I/N` with 1 ≤ I ≤ N ≤ [`MAX_POINTS`] (checked against the grid by [`Grid::check_shard`]).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "--shard `{}`: expected I/N with 1 ≤ I ≤ N ≤ {MAX_POINTS}, e.g. 2/8 (the second of eight)",
                text.escape_debug()
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count || count > MAX_POINTS {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The grid indices of this shard, increasing.
    pub fn indices(self, total: usize) -> impl Iterator<Item = usize> {
        (self.index - 1..total).step_by(self.count)
    }
}

/// The grid: every combination of the axes' values, point `i` in mixed radix with the last axis fastest (the
/// first `--vary` changes slowest).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub axes: Vec<Axis>,
}

impl Grid {
    /// The axes (1 to [`MAX_AXES`], each parameter once), at most [`MAX_POINTS`] points.
    pub fn new(axes: Vec<Axis>) -> Result<Grid, String> {
        if axes.is_empty() {
            return Err("--vary: give at least one parameter to vary".into());
        }
        if axes.len() > MAX_AXES {
            return Err(format!(
                "--vary: {} parameters, more than the limit of {MAX_AXES}",
                axes.len()
            ));
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.param == a.param) {
                return Err(format!("--vary: {} is varied twice", a.param));
            }
        }
        let total = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX);
        if total > MAX_POINTS {
            let sizes: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
            return Err(format!(
                "--vary: {} = {total} points, more than the limit of {MAX_POINTS} per sweep (split it: --shard \
                 does not raise the limit, smaller ranges do)",
                sizes.join(" × ")
            ));
        }
        Ok(Grid { axes })
    }

    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Each axis's value index at point `i`.
    pub fn coords(&self, mut i: usize) -> Vec<usize> {
        let mut c = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len();
            c[k] = i % n;
            i /= n;
        }
        c
    }

    /// The point at grid coordinates `c` ([`Self::coords`]'s inverse).
    pub fn index(&self, c: &[usize]) -> usize {
        self.axes.iter().zip(c).fold(0, |acc, (a, &k)| acc * a.values.len() + k)
    }

    /// The parameter values of point `i`, one per axis.
    pub fn values(&self, i: usize) -> Vec<f64> {
        self.coords(i)
            .iter()
            .zip(&self.axes)
            .map(|(&k, a)| a.values[k])
            .collect()
    }

    /// The arms the parameters name, each once, in the axes' order.
    pub fn arms(&self) -> Vec<String> {
        let mut arms: Vec<String> = Vec::new();
        for a in &self.axes {
            if !arms.contains(&a.param.arm) {
                arms.push(a.param.arm.clone());
            }
        }
        arms
    }

    /// A shard must have at least one point.
    pub fn check_shard(&self, shard: Shard) -> Result<(), String> {
        if shard.count > self.len() {
            return Err(format!(
                "--shard {shard}: more shards than the grid's {} points",
                self.len()
            ));
        }
        Ok(())
    }
}
