//! The command line of `impedance-lab`: its arguments (clap) and every check of their values, kept apart from
//! `main.rs` so that the checks are tested and fuzzed (`fuzz/fuzz_targets/cli_args.rs`) without running anything.
//!
//! Every numeric flag is checked before any work starts: finite, in range, and the work it implies — steps,
//! frames, pixels — within a stated limit, with a message that names the flag and the limit.

use crate::analysis::EllipsoidKind;
use crate::render::{CameraPreset, MAX_PIXELS};
use crate::scenario::{fmt_count, fmt_num};
use crate::simulation::RunLimits;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Exit status of a command that finished what it was asked.
pub const EXIT_OK: u8 = 0;
/// Exit status of an error: bad input (the file, field and reason are printed), or output that cannot be written.
pub const EXIT_ERROR: u8 = 1;
/// Exit status of a usage error (clap's: unknown command or flag, a flag value that does not parse).
pub const EXIT_USAGE: u8 = 2;
/// Exit status of a run that diverged: it was stopped and reported, and its data up to then written. `figures`
/// reports its presets' divergences in `index.md` and exits 0: one of them (fig7_osc) diverges by design.
pub const EXIT_DIVERGED: u8 = 3;

/// The most frames one `render --frames` writes.
pub const MAX_FRAMES: u64 = 100_000;
/// The longest side of a rendered image (wgpu's guaranteed texture size).
pub const MAX_SIDE: u32 = 8192;

const EXIT_CODES_HELP: &str = "\
Exit codes:
  0  completed
  1  error: bad input (the file, field and reason are printed) or output that cannot be written
  2  usage error: unknown command or flag, a flag value that does not parse or is out of range
  3  the simulation diverged (run, render, probe, the no-display fallback): stopped, reported, its data kept
     (figures exits 0 with divergences listed in index.md: fig7_osc reproduces the report's OSC blow-up;
     it exits 1 when a robot preset's robot cannot be obtained, unless --offline lists them as not run)";

/// What the app opens with when no scenario is named (the browser shell uses the same constant).
pub use crate::app::DEFAULT_SCENARIO;

#[derive(Parser, Debug)]
#[command(
    name = "impedance-lab",
    version,
    about = "Impedance control laboratory for robot arms (the Baxter report's experiments and beyond)",
    after_help = EXIT_CODES_HELP
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Bounds of one run (see [`RunLimits`]).
#[derive(Args, Debug, Clone, Copy)]
pub struct LimitArgs {
    /// Refuse a run of more steps than this
    #[arg(long, default_value_t = RunLimits::default().max_steps)]
    pub max_steps: u64,
    /// Refuse a run that would record more values (rows × columns) than this
    #[arg(long, default_value_t = RunLimits::default().max_recorded_values)]
    pub max_values: u64,
}

impl LimitArgs {
    pub fn limits(&self) -> RunLimits {
        RunLimits {
            max_steps: self.max_steps,
            max_recorded_values: self.max_values,
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The interactive app (the default): 3-D view, controls, live plots. Needs a display; without one it runs
    /// the scenario headless into impedance-lab-out/<name>/.
    #[command(after_help = EXIT_CODES_HELP)]
    App {
        /// Scenario file, or the name of a preset
        #[arg(default_value = DEFAULT_SCENARIO)]
        scenario: String,
        /// Mesh directory (else IMPEDANCE_LAB_MESHES, assets/baxter/meshes, the cache; none: primitives)
        #[arg(long)]
        meshes: Option<PathBuf>,
        /// Never download the meshes (draw primitives when none are found) or the robots
        #[arg(long)]
        offline: bool,
        /// Directory of robot folders for the robot picker (else IMPEDANCE_LAB_ROBOTS, the cache, a download)
        #[arg(long, value_parser = parse_robots_dir)]
        robots: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Print a model's degrees of freedom, joints, bodies, sites, actuators and the loader's warnings.
    Info {
        /// MJCF file (default: the embedded Baxter model)
        model: Option<PathBuf>,
        /// Directory to resolve mesh files against (overrides the model's meshdir)
        #[arg(long)]
        meshes: Option<PathBuf>,
    },
    /// A model's numbers at given states (M, bias and passive forces, body and site positions, tendon lengths),
    /// the same quantities as MuJoCo's after mj_forward, for debugging a model and comparing with other tools.
    Inspect {
        /// MJCF file
        model: PathBuf,
        /// States as JSON, {"states": [{"qpos": [...], "qvel": [...]}]} in MuJoCo's order (default: qpos0 at
        /// rest)
        #[arg(long)]
        state: Option<PathBuf>,
        /// Print one JSON object with every number (else a summary)
        #[arg(long)]
        json: bool,
        /// Directory to resolve mesh files against (overrides the model's meshdir)
        #[arg(long)]
        meshes: Option<PathBuf>,
    },
    /// Run a scenario headless: trajectory.csv, summary.json, PNG plots and manifest.txt in --out.
    #[command(after_help = EXIT_CODES_HELP)]
    Run {
        /// Scenario file, or the name of a preset (fig2, fig3, fig4, fig6, fig6_swapped, fig7_osc, ...)
        scenario: String,
        /// Output directory
        #[arg(long)]
        out: PathBuf,
        /// Record a row every N steps (default: the scenario's sample_interval)
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
        every: Option<u64>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Run every preset (Baxter's, then the robot presets on the built-in Menagerie robots) into --out/<name>/
    /// and write an index (index.md) showing all plots. A robot that cannot be obtained is an error after the
    /// rest is written; with --offline its presets are listed in the index as not run.
    #[command(after_help = EXIT_CODES_HELP)]
    Figures {
        #[arg(long)]
        out: PathBuf,
        /// Directory of robot folders for the robot presets (else IMPEDANCE_LAB_ROBOTS, the cache, a download)
        #[arg(long, value_parser = parse_robots_dir)]
        robots: Option<PathBuf>,
        /// Never download a robot: the presets of robots not found are listed in index.md as not run
        #[arg(long)]
        offline: bool,
        /// Record a row every N steps (default: each scenario's sample_interval)
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
        every: Option<u64>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Run a scenario to time --t and render the robot into a PNG (off-screen, no window), or with --frames the
    /// whole run as a PNG sequence.
    #[command(after_help = EXIT_CODES_HELP)]
    Render {
        /// Scenario file, or the name of a preset
        #[arg(required_unless_present = "robot", conflicts_with = "robot")]
        scenario: Option<String>,
        /// Draw a built-in robot at its first keyframe (else qpos0), framed whole, instead of a scenario:
        /// baxter, panda, iiwa14, xarm7, gen3 or aloha (downloaded on first use unless --offline)
        #[arg(long, value_parser = parse_robot, conflicts_with_all = ["frames", "t"])]
        robot: Option<crate::robots::RobotId>,
        /// Directory of robot folders for --robot or a scenario on a built-in robot (else IMPEDANCE_LAB_ROBOTS, the
        /// cache, a download)
        #[arg(long, value_parser = parse_robots_dir)]
        robots: Option<PathBuf>,
        /// With --robot: draw the collision geoms too (by default they give way to the visual geoms)
        #[arg(long, requires = "robot")]
        show_collision: bool,
        /// Simulated time of the frame (s), 0 to the scenario's duration (default 0)
        #[arg(long, value_parser = parse_time)]
        t: Option<f64>,
        /// Output PNG (one frame at --t; the name ends in .png)
        #[arg(long, required_unless_present = "frames", conflicts_with = "frames", value_parser = parse_png_path)]
        out: Option<PathBuf>,
        /// Write the run as a PNG sequence into this directory (frame_00000.png, ...)
        #[arg(long)]
        frames: Option<PathBuf>,
        /// Frames per simulated second for --frames (at most one frame per timestep)
        #[arg(long, default_value_t = 30.0, requires = "frames", value_parser = parse_fps)]
        fps: f64,
        /// End of the --frames sequence (s), at most the scenario's duration (the default)
        #[arg(long, requires = "frames", value_parser = parse_time)]
        until: Option<f64>,
        /// Leave out the overlays (targets, springs, frames, paths, trails, limit tint)
        #[arg(long)]
        no_overlays: bool,
        /// Draw these end-effector ellipsoids at every arm, comma-separated: stiffness, damping, manipulability,
        /// inertia, commanded_stiffness, commanded_damping (their values and units are printed as a legend)
        #[arg(long, value_parser = parse_ellipsoids, conflicts_with_all = ["robot", "no_overlays"])]
        ellipsoids: Option<EllipsoidList>,
        /// Never download the meshes (draw primitives when none are found)
        #[arg(long)]
        offline: bool,
        /// Image size, WIDTHxHEIGHT (each side ≤ 8192, at most 4096×4096 pixels)
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Camera preset: default, front, top or side
        #[arg(long, default_value = "default", value_parser = parse_camera)]
        camera: CameraPreset,
        /// Mesh directory (else IMPEDANCE_LAB_MESHES, assets/baxter/meshes, the cache; none: primitives)
        #[arg(long)]
        meshes: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Push an arm's end effector with known forces once it has settled at its target: three orthogonal static
    /// probes (the first along --force, each +F then −F) give the measured 3×3 stiffness against the
    /// controller's K_x = (J K_eff⁻¹ Jᵀ)⁻¹, and the first probe's step response its overshoot, damping ratio
    /// and natural frequency against ζ and ω_n from K_x, B_x and Λ (a 1-DoF approximation along --force).
    #[command(after_help = EXIT_CODES_HELP)]
    Probe {
        /// Scenario file, or the name of a preset
        scenario: String,
        /// The arm to probe (an arm of the scenario: right, left, …)
        #[arg(long)]
        arm: String,
        /// Force of each static probe FX,FY,FZ (N, world frame); the first probe is along it
        #[arg(long, value_parser = parse_vector3, allow_hyphen_values = true)]
        force: [f64; 3],
        /// Also probe with this torque TX,TY,TZ (N·m, world frame): the site's rotation against the prediction
        #[arg(long, value_parser = parse_vector3, allow_hyphen_values = true)]
        torque: Option<[f64; 3]>,
        /// Hold the targets at their values at this time (s; default the scenario's duration)
        #[arg(long, value_parser = parse_time)]
        at: Option<f64>,
        /// Give up when a phase has not settled after this much simulated time (s)
        #[arg(long, default_value_t = 60.0, value_parser = parse_settle_limit)]
        settle_limit: f64,
        /// Print one JSON object (measured_stiffness, predicted_stiffness, damping_ratio, …) instead of text
        #[arg(long)]
        json: bool,
    },
    /// Step a model with zero torque and print simulation steps per second (wall clock; warm-up, then the best
    /// of several rounds — measured as the browser's `?bench` measures it).
    Bench {
        /// MJCF file (default: the embedded Baxter model)
        model: Option<PathBuf>,
        /// Number of steps
        #[arg(long, default_value_t = crate::throughput::DEFAULT_STEPS,
              value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
        steps: u64,
        /// Timed rounds, each from the initial state (the best is the figure)
        #[arg(long, default_value_t = crate::throughput::DEFAULT_ROUNDS,
              value_parser = clap::value_parser!(u32).range(1..=1000))]
        rounds: u32,
    },
    /// Run a scenario at every point of a grid of gains, in parallel: sweep.csv (one row per point: parameters,
    /// metrics, whether and when it diverged), sweep.json and a heatmap PNG per metric in --out.
    #[command(after_help = SWEEP_HELP)]
    Sweep(SweepArgs),
    /// Join the directories of `sweep --shard I/N` runs (all N of them, any order) into one sweep in --out:
    /// sweep.csv byte for byte what one unsharded run writes, sweep.json, the heatmaps.
    SweepMerge {
        /// The shards' --out directories
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory of the whole sweep
        #[arg(long)]
        out: PathBuf,
    },
}

const SWEEP_HELP: &str = "\
Parameters: <arm>.<term>.<field>, term joint | position | orientation | osc, field k or b (k·I, b·I on the
  position, osc and joint terms; the scalar k_θ, b_θ of orientation), osc also lambda (a damped inverse).
Values: A..B:lin:N, A..B:log:N (2 ≤ N ≤ 1000) or a,b,c; at most 10000 points in all.
Metrics (over the arms the parameters name; a diverged run's up to its divergence):
  task_rms           RMS of ‖p₀ − p‖ over the run, m (needs a position or osc term)
  task_max           largest ‖p₀ − p‖, m
  max_torque         largest commanded |τ| over the arm's joints, N·m
  final_joint_error  ‖q − q₀‖ at the end, rad (needs a joint term)
  diverged           1 if the engine saw a NaN, infinite or > 1e10 acceleration, else 0
  Default: task_rms (where it applies), max_torque, diverged. sweep.csv always has diverged, diverged_at_s.
Example:
  impedance-lab sweep fig3 --vary right.position.k=10..1000:log:20 --vary right.position.b=1..100:log:20 \\
      --metric task_rms,max_torque,diverged --out out/sweep
Exit codes: 0 done (diverged points are results), 1 error, 2 usage error.";

/// `impedance-lab sweep`'s flags.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scenario file, or the name of a preset
    pub scenario: String,
    /// A parameter and its values, PATH=A..B:lin:N, PATH=A..B:log:N or PATH=a,b,c (repeat for more axes; the
    /// heatmaps show the first two)
    #[arg(long = "vary", required = true, value_parser = parse_vary)]
    pub vary: Vec<crate::sweep::Axis>,
    /// Metrics, comma-separated or repeated: task_rms, task_max, max_torque, final_joint_error, diverged
    #[arg(long = "metric", value_delimiter = ',', value_parser = parse_metric)]
    pub metric: Vec<crate::sweep::Metric>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Run only the I-th of N interleaved slices of the grid (1 ≤ I ≤ N); join them with sweep-merge
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<crate::sweep::Shard>,
    /// Threads (default: one per core)
    #[arg(short = 'j', long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub jobs: Option<u16>,
    /// Simulated time of each point, s (default: the scenario's duration)
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<f64>,
    /// No progress bar (there is none anyway when stdout is not a terminal)
    #[arg(short, long)]
    pub quiet: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// `--vary PATH=VALUES` ([`crate::sweep::Axis::parse`]).
pub fn parse_vary(s: &str) -> Result<crate::sweep::Axis, String> {
    crate::sweep::Axis::parse(s)
}

/// One `--metric` name ([`crate::sweep::Metric::from_name`]).
pub fn parse_metric(s: &str) -> Result<crate::sweep::Metric, String> {
    crate::sweep::spec::parse_metrics(&[s.to_string()]).map(|m| m[0])
}

/// `--shard I/N` ([`crate::sweep::Shard::parse`]).
pub fn parse_shard(s: &str) -> Result<crate::sweep::Shard, String> {
    crate::sweep::Shard::parse(s)
}

/// A positive, finite number of seconds.
pub fn parse_duration(s: &str) -> Result<f64, String> {
    let t = parse_time(s)?;
    if t == 0.0 {
        return Err("0 s: must be a positive time".into());
    }
    Ok(t)
}

/// `--robots DIR`: an existing directory (of robot folders); a file or a missing path is refused here, so the flag
/// is never ignored.
pub fn parse_robots_dir(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match std::fs::metadata(&p) {
        Ok(m) if m.is_dir() => Ok(p),
        Ok(_) => Err(format!(
            "{s}: not a directory (--robots names a directory of robot folders)"
        )),
        Err(e) => Err(format!("{s}: {e}")),
    }
}

/// An output image's path: PNG is what is written, so the name must say `.png` (any case) — a `.jpg` would hold
/// PNG bytes.
pub fn parse_png_path(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match p.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(p),
        Some(e) => Err(format!(
            "{s}: `.{e}` is not written; the frame is a PNG (name it *.png)"
        )),
        None => Err(format!("{s}: the frame is a PNG: name it *.png")),
    }
}

/// A built-in robot's name ([`crate::robots::RobotId::from_name`]).
pub fn parse_robot(s: &str) -> Result<crate::robots::RobotId, String> {
    crate::robots::RobotId::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = crate::robots::RobotId::ALL.iter().map(|r| r.name()).collect();
        format!("`{}`: not a built-in robot ({})", s.escape_debug(), names.join(", "))
    })
}

/// `WIDTHxHEIGHT`, each side 1..=[`MAX_SIDE`], at most [`MAX_PIXELS`] in all.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{}`: expected WIDTHxHEIGHT, e.g. 1280x720", s.escape_debug()))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=MAX_SIDE).contains(n))
            .ok_or_else(|| {
                format!(
                    "`{}`: each side must be a whole number from 1 to {MAX_SIDE}",
                    s.escape_debug()
                )
            })
    };
    let (w, h) = (side(w)?, side(h)?);
    if u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(format!("{w}x{h} is more than {MAX_PIXELS} pixels (4096×4096)"));
    }
    Ok((w, h))
}

/// A camera preset by name.
pub fn parse_camera(s: &str) -> Result<CameraPreset, String> {
    CameraPreset::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = CameraPreset::ALL.iter().map(|p| p.name()).collect();
        format!("`{}`: not a camera preset ({})", s.escape_debug(), names.join(", "))
    })
}

/// A simulated time: a finite number of seconds ≥ 0 (checked against the scenario by [`plan_render`]).
pub fn parse_time(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{}`: not a number of seconds", s.escape_debug()))?;
    if !(t.is_finite() && t >= 0.0) {
        return Err(format!("{}: must be a finite time ≥ 0 s", fmt_num(t)));
    }
    Ok(t)
}

/// The ellipsoid kinds of `render --ellipsoids`, in the order given, each once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EllipsoidList(pub Vec<EllipsoidKind>);

/// `stiffness,damping,manipulability,inertia`: names of [`EllipsoidKind`]s, comma-separated, none twice.
pub fn parse_ellipsoids(s: &str) -> Result<EllipsoidList, String> {
    let mut kinds = Vec::new();
    for name in s.split(',').map(str::trim) {
        let kind = EllipsoidKind::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = EllipsoidKind::ALL.iter().map(|k| k.name()).collect();
            format!("`{}`: not an ellipsoid ({})", name.escape_debug(), names.join(", "))
        })?;
        if kinds.contains(&kind) {
            return Err(format!("`{name}` is listed twice"));
        }
        kinds.push(kind);
    }
    Ok(EllipsoidList(kinds))
}

/// A 3-vector `X,Y,Z`: three finite numbers, comma-separated (a force, a torque).
pub fn parse_vector3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "`{}`: expected three comma-separated numbers X,Y,Z, e.g. 0,0,-5",
            s.escape_debug()
        ));
    }
    let mut v = [0.0; 3];
    for (x, p) in v.iter_mut().zip(&parts) {
        *x = p
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{}`: `{}` is not a finite number", s.escape_debug(), p.escape_debug()))?;
    }
    Ok(v)
}

/// `probe --settle-limit`: a finite time > 0 s and at most a day of simulated time.
pub fn parse_settle_limit(s: &str) -> Result<f64, String> {
    let t = parse_time(s)?;
    if !(t > 0.0 && t <= 86_400.0) {
        return Err(format!("{}: must be more than 0 s and at most 86400 s", fmt_num(t)));
    }
    Ok(t)
}

/// Frames per second: finite and positive (checked against the timestep by [`plan_render`]).
pub fn parse_fps(s: &str) -> Result<f64, String> {
    let f: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{}`: not a number", s.escape_debug()))?;
    if !(f.is_finite() && f > 0.0) {
        return Err(format!(
            "{}: must be a positive number of frames per second",
            fmt_num(f)
        ));
    }
    Ok(f)
}

/// What `render` will do, from its flags and the scenario's duration and timestep.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderPlan {
    /// One frame at this time.
    Still { t_s: f64 },
    /// `count` frames, one every 1/`fps` s, from 0 to `end_s`.
    Frames { fps: f64, end_s: f64, count: u64 },
}

/// Check `render`'s times against the scenario: `--t` / `--until` within the duration, at most one frame per
/// timestep, at most [`MAX_FRAMES`] frames, at most `limits.max_steps` steps simulated. `notes` hears what is
/// accepted but ignored (`--t` with `--frames`).
#[allow(clippy::too_many_arguments)]
pub fn plan_render(
    t: Option<f64>,
    frames: bool,
    fps: f64,
    until: Option<f64>,
    duration_s: f64,
    timestep_s: f64,
    limits: &RunLimits,
    mut notes: impl FnMut(String),
) -> Result<RenderPlan, String> {
    let within = |flag: &str, v: f64| {
        if v > duration_s * (1.0 + 1e-12) {
            Err(format!(
                "{flag} {} s is beyond the scenario's duration of {} s",
                fmt_num(v),
                fmt_num(duration_s)
            ))
        } else {
            Ok(v)
        }
    };
    let steps_to = |flag: &str, v: f64| {
        let steps = (v / timestep_s).round();
        if steps > limits.max_steps as f64 {
            Err(format!(
                "{flag} {} s is {} steps of {} s, more than the limit of {} steps (--max-steps raises it)",
                fmt_num(v),
                fmt_count(steps),
                fmt_num(timestep_s),
                limits.max_steps
            ))
        } else {
            Ok(())
        }
    };
    if !frames {
        let t = within("--t", t.unwrap_or(0.0))?;
        steps_to("--t", t)?;
        return Ok(RenderPlan::Still { t_s: t });
    }
    if t.is_some() {
        notes("--t is ignored with --frames (the sequence runs from 0 to --until)".into());
    }
    let end_s = within("--until", until.unwrap_or(duration_s))?;
    steps_to("--until", end_s)?;
    if fps * timestep_s > 1.0 + 1e-9 {
        return Err(format!(
            "--fps {} is more frames per second than the model has steps ({} per second)",
            fmt_num(fps),
            fmt_num(1.0 / timestep_s)
        ));
    }
    let count = (end_s * fps + 1e-9).floor() + 1.0;
    if count > MAX_FRAMES as f64 {
        return Err(format!(
            "--fps {} up to {} s is {} frames, more than the limit of {MAX_FRAMES}",
            fmt_num(fps),
            fmt_num(end_s),
            fmt_count(count)
        ));
    }
    Ok(RenderPlan::Frames {
        fps,
        end_s,
        count: count as u64,
    })
}

/// One safe path component from a name taken from data (a scenario's `name`): letters, digits, `-`, `_` and `.`
/// kept, anything else `_`, no leading dot, at most 64 characters; never empty, never `.` or `..`.
pub fn safe_component(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .take(64)
        .collect();
    while s.starts_with('.') {
        s.replace_range(..1, "_");
    }
    if s.is_empty() {
        s.push_str("scenario");
    }
    s
}

/// Text from data as printed on a terminal: control characters (escape sequences, carriage returns) escaped.
pub fn shown(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\n' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A user error as printed: the message, then each cause that adds something (a cause already contained in the
/// text so far is left out), control characters escaped; never a backtrace.
pub fn error_text(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let line = c.to_string();
        if !text.contains(&line) {
            text.push_str("\n  because: ");
            text.push_str(&line);
        }
        cause = c.source();
    }
    shown(&text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_component_never_leaves_the_directory() {
        for (name, want) in [
            ("fig3", "fig3"),
            ("../../x", "_._.._x"),
            ("/etc/passwd", "_etc_passwd"),
            ("..", "_."),
            ("", "scenario"),
            ("a b\u{1b}[31m", "a_b__31m"),
        ] {
            let got = safe_component(name);
            assert_eq!(got, want, "{name:?}");
            assert!(!got.contains('/') && !got.starts_with('.') && !got.is_empty());
        }
        assert_eq!(safe_component(&"x".repeat(500)).len(), 64);
    }

    #[test]
    fn numeric_flags_are_checked() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("16384x16384").unwrap_err().contains("from 1 to 8192"));
        assert!(
            parse_size("8192x8192")
                .unwrap_err()
                .contains("more than 16777216 pixels")
        );
        assert!(parse_size("0x10").is_err());
        assert_eq!(parse_vector3("0.3,-0.2, 4"), Ok([0.3, -0.2, 4.0]));
        assert_eq!(
            parse_ellipsoids("stiffness, inertia"),
            Ok(EllipsoidList(vec![EllipsoidKind::Stiffness, EllipsoidKind::Inertia]))
        );
        assert!(parse_ellipsoids("stiffness,stiffness").unwrap_err().contains("twice"));
        assert!(parse_ellipsoids("mass").unwrap_err().contains("not an ellipsoid"));
        for bad in ["1,2", "1,2,3,4", "nan,0,0", "1,inf,0", "a,b,c", ""] {
            assert!(parse_vector3(bad).is_err(), "{bad}");
        }
        assert!(parse_settle_limit("0").is_err() && parse_settle_limit("1e6").is_err());
        for bad in ["-1", "NaN", "inf", "1e400"] {
            assert!(parse_time(bad).is_err(), "{bad}");
            assert!(parse_fps(bad).is_err(), "{bad}");
        }
        let limits = RunLimits::default();
        let plan = |t, frames, fps, until| plan_render(t, frames, fps, until, 5.0, 0.001, &limits, |_| {});
        assert_eq!(plan(Some(2.5), false, 30.0, None), Ok(RenderPlan::Still { t_s: 2.5 }));
        assert!(
            plan(Some(7.0), false, 30.0, None)
                .unwrap_err()
                .contains("beyond the scenario's duration")
        );
        assert!(
            plan(None, true, 1e9, None)
                .unwrap_err()
                .contains("more frames per second than the model has")
        );
        assert!(plan(None, true, 30.0, Some(1e9)).unwrap_err().contains("beyond"));
        assert_eq!(
            plan(None, true, 30.0, None),
            Ok(RenderPlan::Frames {
                fps: 30.0,
                end_s: 5.0,
                count: 151
            })
        );
        let long = plan_render(None, true, 1000.0, None, 1000.0, 0.001, &limits, |_| {});
        assert!(
            long.unwrap_err()
                .contains("1000001 frames, more than the limit of 100000")
        );
        let mut notes = Vec::new();
        plan_render(Some(1.0), true, 30.0, None, 5.0, 0.001, &limits, |n| notes.push(n)).unwrap();
        assert_eq!(notes.len(), 1);
    }

    #[test]
    fn errors_print_each_cause_once_with_control_characters_escaped() {
        #[derive(Debug, thiserror::Error)]
        #[error("scenario x\u{1b}y: cannot read: gone")]
        struct Outer(#[source] std::io::Error);
        let e = Outer(std::io::Error::other("gone"));
        assert_eq!(error_text(&e), "scenario x\\u{1b}y: cannot read: gone");
    }
}
