//! `impedance-lab` command line: with no subcommand (or `app [SCENARIO]`) the interactive app, `info` describes a model, `run` runs a scenario headless, `figures` runs every
//! preset, `render` draws a scenario's posture at a time into a PNG, `bench` measures the engine.

use anyhow::Context;
use clap::{Parser, Subcommand};
use impedance_lab::app::DEFAULT_SCENARIO;
use impedance_lab::dynamics::{self, Engine};
use impedance_lab::meshes::{MeshSource, obtain_meshes};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::{JointKind, Model};
use impedance_lab::output::{FigureRun, write_figures_index, write_run};
use impedance_lab::render::{CameraPreset, Frame, Offscreen, OrbitCamera, OverlayState, SceneRenderer};
use impedance_lab::scenario::{PRESETS, Scenario};
use impedance_lab::sim::Simulator;
use impedance_lab::simulation::{Simulation, Summary};
use impedance_lab::throughput::{DEFAULT_ROUNDS, DEFAULT_STEPS, WARM_UP_S, time_steps};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "impedance-lab",
    version,
    about = "Impedance control laboratory for the Baxter robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The interactive app (the default): 3-D view, controls, live plots. Needs a display.
    App {
        /// Scenario file, or the name of a preset
        #[arg(default_value = DEFAULT_SCENARIO)]
        scenario: String,
        /// Mesh directory (else IMPEDANCE_LAB_MESHES, assets/baxter/meshes, the cache; none: primitives)
        #[arg(long)]
        meshes: Option<PathBuf>,
        /// Never download the meshes (draw primitives when none are found)
        #[arg(long)]
        offline: bool,
    },
    /// Print a model's degrees of freedom, joints, bodies, sites, actuators and the loader's warnings.
    Info {
        /// MJCF file, e.g. assets/baxter/baxter.xml
        model: PathBuf,
        /// Directory to resolve mesh files against (overrides the model's meshdir)
        #[arg(long)]
        meshes: Option<PathBuf>,
    },
    /// Run a scenario headless: trajectory.csv, summary.json and PNG plots in --out.
    Run {
        /// Scenario file, or the name of a preset (fig2, fig3, fig4, fig6, fig6_swapped, fig7_osc, ...)
        scenario: String,
        /// Output directory
        #[arg(long)]
        out: PathBuf,
        /// Record a row every N steps (default: the scenario's sample_interval)
        #[arg(long)]
        every: Option<usize>,
    },
    /// Run every preset into --out/<name>/ and write an index (index.md) showing all plots.
    Figures {
        #[arg(long)]
        out: PathBuf,
        /// Record a row every N steps (default: each scenario's sample_interval)
        #[arg(long)]
        every: Option<usize>,
    },
    /// Run a scenario to time --t and render the robot into a PNG (off-screen, no window), or with --frames the
    /// whole run as a PNG sequence.
    Render {
        /// Scenario file, or the name of a preset
        scenario: String,
        /// Simulated time of the frame (s)
        #[arg(long, default_value_t = 0.0)]
        t: f64,
        /// Output PNG (one frame at --t)
        #[arg(long, required_unless_present = "frames", conflicts_with = "frames")]
        out: Option<PathBuf>,
        /// Write the run as a PNG sequence into this directory (frame_00000.png, ...)
        #[arg(long)]
        frames: Option<PathBuf>,
        /// Frames per simulated second for --frames
        #[arg(long, default_value_t = 30.0, requires = "frames")]
        fps: f64,
        /// End of the --frames sequence (s); default: the scenario's duration
        #[arg(long, requires = "frames")]
        until: Option<f64>,
        /// Leave out the overlays (targets, springs, frames, paths, trails, limit tint)
        #[arg(long)]
        no_overlays: bool,
        /// Never download the meshes (draw primitives when none are found)
        #[arg(long)]
        offline: bool,
        /// Image size, WIDTHxHEIGHT
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Camera preset: default, front, top or side
        #[arg(long, default_value = "default", value_parser = parse_camera)]
        camera: CameraPreset,
        /// Mesh directory (else IMPEDANCE_LAB_MESHES, assets/baxter/meshes, the cache; none: primitives)
        #[arg(long)]
        meshes: Option<PathBuf>,
    },
    /// Step a model with zero torque and print simulation steps per second (wall clock; warm-up, then the best
    /// of several rounds — measured as the browser's `?bench` measures it).
    Bench {
        /// MJCF file
        #[arg(default_value = "assets/baxter/baxter.xml")]
        model: PathBuf,
        /// Number of steps
        #[arg(long, default_value_t = DEFAULT_STEPS)]
        steps: u64,
        /// Timed rounds, each from the initial state (the best is the figure)
        #[arg(long, default_value_t = DEFAULT_ROUNDS)]
        rounds: u32,
    },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::App {
        scenario: DEFAULT_SCENARIO.into(),
        meshes: None,
        offline: false,
    });
    match command {
        Command::App {
            scenario,
            meshes,
            offline,
        } => run_app(&scenario, meshes, offline)?,
        Command::Info { model, meshes } => {
            let loaded = load_file(&model, &LoadOptions { mesh_dir: meshes })
                .with_context(|| format!("loading {}", model.display()))?;
            print!("{}", describe(&loaded.model));
            if loaded.warnings.is_empty() {
                println!("warnings: none");
            } else {
                println!("warnings ({}):", loaded.warnings.len());
                for w in &loaded.warnings {
                    println!("  {w}");
                }
            }
        }
        Command::Run { scenario, out, every } => {
            let mut sim = open_scenario(&scenario)?;
            let bar = progress_bar(sim.total_steps() as u64, &sim.scenario.name);
            let summary = run_into(&mut sim, &out, every, &bar)?;
            bar.finish_and_clear();
            report(&summary, &out);
        }
        Command::Figures { out, every } => {
            let total: u64 = PRESETS.len() as u64;
            let bar = progress_bar(total, "presets");
            let mut runs = Vec::new();
            for (file, _) in PRESETS {
                let name = file.trim_end_matches(".toml");
                let mut sim = open_scenario(name)?;
                bar.set_message(name.to_string());
                let dir = out.join(name);
                let hidden = indicatif::ProgressBar::hidden();
                let summary = run_into(&mut sim, &dir, every, &hidden)?;
                bar.inc(1);
                runs.push(FigureRun {
                    name: name.to_string(),
                    description: sim.scenario.description.clone(),
                    summary,
                });
            }
            bar.finish_and_clear();
            let path = write_figures_index(&out, &runs)?;
            println!("{} presets → {}", total, path.display());
        }
        Command::Render {
            scenario,
            t,
            out,
            frames,
            fps,
            until,
            no_overlays,
            offline,
            size,
            camera,
            meshes,
        } => {
            let mut sim = open_scenario(&scenario)?;
            let mesh_data = load_meshes(&sim.engine.model, meshes.as_deref(), offline);
            let gpu = Offscreen::new()?;
            let mut scene = gpu.scene(&sim.engine.model, mesh_data.as_deref())?;
            scene.tint_limits = !no_overlays;
            let mut view = OverlayState::new(&sim);
            view.enabled = !no_overlays;
            let camera = OrbitCamera::preset(camera);
            match (frames, out) {
                (Some(dir), _) => {
                    let end = until.unwrap_or(sim.scenario.duration);
                    render_frames(&gpu, &mut scene, &mut view, &mut sim, &camera, size, &dir, fps, end)?;
                }
                (None, Some(out)) => {
                    let h = sim.engine.model.opt.timestep_s;
                    while sim.time() < t - 0.5 * h && sim.divergence.is_none() {
                        sim.step();
                        view.observe(&sim);
                    }
                    if let Some(d) = &sim.divergence {
                        eprintln!(
                            "note: the run diverged at t = {:.3} s ({d}); rendering its last state",
                            d.time_s
                        );
                    }
                    let mut frame = empty_frame(size);
                    render_frame(&gpu, &mut scene, &mut view, &mut sim, &camera, &mut frame)?;
                    frame.save_png(&out)?;
                    println!(
                        "{} at t = {:.3} s → {} ({}×{}{})",
                        sim.scenario.name,
                        sim.time(),
                        out.display(),
                        size.0,
                        size.1,
                        if frame.primitive_fallback {
                            ", primitive geoms (no meshes)"
                        } else {
                            ""
                        }
                    );
                }
                (None, None) => anyhow::bail!("render needs --out FILE or --frames DIR"),
            }
        }
        Command::Bench { model, steps, rounds } => {
            let loaded =
                load_file(&model, &LoadOptions::default()).with_context(|| format!("loading {}", model.display()))?;
            let start = std::time::Instant::now();
            let t = time_steps(
                || Engine::new(loaded.model.clone()),
                |engine| engine.step(),
                steps,
                rounds,
                WARM_UP_S,
                || start.elapsed().as_secs_f64(),
            );
            println!("engine: {}", t.line());
        }
    }
    Ok(())
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s}: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("{s}: bad size"))
    };
    Ok((side(w)?, side(h)?))
}

fn parse_camera(s: &str) -> Result<CameraPreset, String> {
    CameraPreset::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = CameraPreset::ALL.iter().map(|p| p.name()).collect();
        format!("{s}: not a camera preset ({})", names.join(", "))
    })
}

/// The interactive app in a window; without a display (or when the window cannot be made) say how to run
/// headless and run the scenario headless into `impedance-lab-out/<name>/` instead.
fn run_app(scenario: &str, meshes: Option<PathBuf>, offline: bool) -> anyhow::Result<()> {
    let sim = open_scenario(scenario)?;
    let has_display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()));
    let why = if has_display {
        let options = eframe::NativeOptions {
            viewport: eframe::egui::ViewportBuilder::default()
                .with_inner_size([1400.0, 900.0])
                .with_title("Impedance Lab"),
            // the 3-D view renders into its own MSAA + depth target (src/app/viewport.rs): egui's pass needs neither
            depth_buffer: 0,
            multisampling: 1,
            ..Default::default()
        };
        let first = sim.clone();
        let result = eframe::run_native(
            "Impedance Lab",
            options,
            Box::new(move |cc| {
                impedance_lab::app::setup_context(&cc.egui_ctx);
                let loader: impedance_lab::app::MeshLoader =
                    Box::new(move |model| load_meshes(model, meshes.as_deref(), offline));
                Ok(Box::new(impedance_lab::app::ImpedanceLabApp::new(
                    cc.wgpu_render_state.as_ref(),
                    first,
                    Some(loader),
                )))
            }),
        );
        match result {
            Ok(()) => return Ok(()),
            Err(e) => format!("the window could not be created ({e})"),
        }
    } else {
        "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)".to_string()
    };
    let out = PathBuf::from("impedance-lab-out").join(&sim.scenario.name);
    eprintln!(
        "impedance-lab: {why}, so the interactive app cannot start.\n\
         Headless use: `impedance-lab run {name} --out {out}` (one scenario), `impedance-lab figures --out figures` \
         (every preset), `impedance-lab render {name} --t 1.0 --out frame.png` (a picture).\n\
         Running `impedance-lab run {name} --out {out}` now.",
        name = sim.scenario.name,
        out = out.display()
    );
    let mut sim = sim;
    let bar = progress_bar(sim.total_steps() as u64, &sim.scenario.name);
    let summary = run_into(&mut sim, &out, None, &bar)?;
    bar.finish_and_clear();
    report(&summary, &out);
    Ok(())
}

/// The model's meshes (found, or downloaded into the cache with a progress bar unless `offline`), or None with
/// one line in the log saying that primitives are drawn and why.
fn load_meshes(model: &Model, cli: Option<&Path>, offline: bool) -> Option<Vec<impedance_lab::meshes::TriangleMesh>> {
    let bar = indicatif::ProgressBar::hidden();
    let (meshes, source) = obtain_meshes(model, cli, offline, |done, total, path| {
        if bar.is_hidden() && done < total {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            bar.set_length(total as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} {wide_msg}") {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_message("meshes");
        }
        bar.set_position(done as u64);
        let _ = path;
    });
    bar.finish_and_clear();
    match &source {
        MeshSource::Found(_) => {}
        MeshSource::Fetched(..) | MeshSource::Missing(_) => eprintln!("note: {source}"),
    }
    meshes
}

/// Geom poses at the simulation's current state, this view's overlays, one frame read back into `frame`.
fn render_frame(
    gpu: &Offscreen,
    scene: &mut SceneRenderer,
    view: &mut OverlayState,
    sim: &mut Simulation,
    camera: &OrbitCamera,
    frame: &mut Frame,
) -> anyhow::Result<()> {
    dynamics::forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    let size = (frame.width, frame.height);
    let overlays = view.build(sim, camera, size.1 as f32);
    scene.set_overlays(&gpu.device, &gpu.queue, overlays);
    gpu.render_into(
        scene,
        &sim.engine.model,
        &sim.engine.data,
        camera,
        size,
        Some(&mut frame.rgba),
    )?;
    frame.primitive_fallback = scene.primitive_fallback();
    Ok(())
}

fn empty_frame((width, height): (u32, u32)) -> Frame {
    Frame {
        width,
        height,
        rgba: Vec::new(),
        primitive_fallback: false,
    }
}

/// The run from t = 0 to `end_s` as `dir/frame_NNNNN.png`, one frame every 1/`fps` simulated seconds (frame k at
/// the first step at or after k/fps). A divergence ends the sequence with the last state rendered and reported.
#[allow(clippy::too_many_arguments)]
fn render_frames(
    gpu: &Offscreen,
    scene: &mut SceneRenderer,
    view: &mut OverlayState,
    sim: &mut Simulation,
    camera: &OrbitCamera,
    size: (u32, u32),
    dir: &Path,
    fps: f64,
    end_s: f64,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        fps.is_finite() && fps > 0.0,
        "--fps must be a positive number, got {fps}"
    );
    anyhow::ensure!(
        end_s.is_finite() && end_s >= 0.0,
        "--until must be a time ≥ 0, got {end_s}"
    );
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let h = sim.engine.model.opt.timestep_s;
    let count = (end_s * fps + 1e-9).floor() as u64 + 1;
    let bar = progress_bar(count, &format!("{} frames", sim.scenario.name));
    let mut frame = empty_frame(size);
    let mut written = 0;
    for k in 0..count {
        let t_frame = k as f64 / fps;
        while sim.time() < t_frame - 0.5 * h && sim.divergence.is_none() {
            sim.step();
            view.observe(sim);
        }
        render_frame(gpu, scene, view, sim, camera, &mut frame)?;
        let path = dir.join(format!("frame_{k:05}.png"));
        frame.save_png(&path)?;
        written += 1;
        bar.inc(1);
        if sim.divergence.is_some() {
            break;
        }
    }
    bar.finish_and_clear();
    if let Some(d) = &sim.divergence {
        eprintln!(
            "note: the run diverged at t = {:.3} s ({d}); the sequence stops there",
            d.time_s
        );
    }
    println!(
        "{}: {written} frames at {fps} fps up to t = {:.3} s → {}/frame_*.png ({}×{}{})",
        sim.scenario.name,
        sim.time(),
        dir.display(),
        size.0,
        size.1,
        if frame.primitive_fallback {
            ", primitive geoms (no meshes)"
        } else {
            ""
        }
    );
    Ok(())
}

/// A scenario file, or a preset by name.
fn open_scenario(arg: &str) -> anyhow::Result<Simulation> {
    let path = Path::new(arg);
    if path.is_file() {
        let scenario = Scenario::from_file(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Ok(Simulation::new(scenario, arg, base)?)
    } else if let Some(scenario) = Scenario::preset(arg) {
        let file = format!("assets/scenarios/{}.toml", scenario.name);
        Ok(Simulation::new(scenario, &file, Path::new("."))?)
    } else {
        let names: Vec<&str> = PRESETS.iter().map(|(f, _)| f.trim_end_matches(".toml")).collect();
        anyhow::bail!("{arg}: no such scenario file, and not a preset ({})", names.join(", "))
    }
}

fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Run and write the outputs; the run's own divergence is a result, not an error.
fn run_into(
    sim: &mut Simulation,
    out: &Path,
    every: Option<usize>,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Summary> {
    let every = sim.record_every(every);
    let (rec, summary) = sim.run(every, |done| bar.set_position(done as u64));
    write_run(out, sim, &rec, &summary).with_context(|| format!("writing the outputs of {}", sim.file))?;
    Ok(summary)
}

fn report(summary: &Summary, out: &Path) {
    match &summary.unstable {
        Some(d) => println!(
            "{}: DIVERGED at t = {:.4} s — {d}; rows up to then are kept",
            summary.scenario, d.time_s
        ),
        None => println!(
            "{}: completed {} s ({} steps)",
            summary.scenario, summary.simulated_s, summary.steps
        ),
    }
    for (arm, a) in &summary.arms {
        let mut line = format!(
            "  {arm}: max |τ| {:.3} N·m, min det(Λ⁻¹) {:.3e}",
            a.max_abs_torque_nm, a.min_det_lambda_inv
        );
        if let Some(e) = a.task_error {
            line.push_str(&format!(", task error RMS {:.4} m / max {:.4} m", e.rms, e.max));
        }
        if let Some(e) = a.final_joint_error_rad {
            line.push_str(&format!(", final joint error {e:.2e} rad"));
        }
        println!("{line}");
    }
    println!("  outputs in {}", out.display());
}

fn describe(m: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "model: {}", m.name);
    let _ = writeln!(
        s,
        "nq = {}, nv = {}, nu = {}, bodies = {} (with world), geoms = {}, timestep = {} s, integrator = {:?}, gravity = [{}, {}, {}]",
        m.nq,
        m.nv,
        m.nu(),
        m.bodies.len(),
        m.geoms.len(),
        m.opt.timestep_s,
        m.opt.integrator,
        m.opt.gravity_m_per_s2.x,
        m.opt.gravity_m_per_s2.y,
        m.opt.gravity_m_per_s2.z
    );
    let _ = writeln!(s, "joints ({}):", m.joints.len());
    for j in &m.joints {
        let kind = match j.kind {
            JointKind::Hinge => "hinge",
            JointKind::Slide => "slide",
        };
        let range = match j.range {
            Some((lo, hi)) => format!("[{lo}, {hi}]"),
            None => "unlimited".into(),
        };
        let _ = writeln!(
            s,
            "  {:<28} {kind:<6} dof {:>2}  body {:<24} range {range}",
            j.name, j.dof, m.bodies[j.body].name
        );
    }
    let _ = writeln!(s, "bodies ({}):", m.bodies.len());
    for (i, b) in m.bodies.iter().enumerate() {
        let parent = if i == 0 {
            "-".to_string()
        } else {
            m.bodies[b.parent].name.clone()
        };
        let _ = writeln!(
            s,
            "  {:<28} parent {parent:<24} mass {:.6} kg",
            b.name, b.inertial.mass_kg
        );
    }
    let _ = writeln!(s, "sites ({}):", m.sites.len());
    for st in &m.sites {
        let _ = writeln!(s, "  {:<28} body {}", st.name, m.bodies[st.body].name);
    }
    let _ = writeln!(s, "actuators ({}):", m.actuators.len());
    for a in &m.actuators {
        let range = match a.ctrlrange {
            Some((lo, hi)) => format!("ctrlrange [{lo}, {hi}]"),
            None => "unlimited".into(),
        };
        let _ = writeln!(
            s,
            "  {:<28} motor on {:<24} gear {} {range}",
            a.name, m.joints[a.joint].name, a.gear
        );
    }
    s
}
