//! `impedance-lab` command line (arguments and their checks: `impedance_lab::cli`): with no subcommand (or
//! `app [SCENARIO]`) the interactive app, `info` describes a model, `inspect` prints its numbers at given states, `run` runs a scenario headless, `figures` runs
//! every preset, `render` draws a scenario's posture at a time into a PNG, `probe` pushes an arm's end effector and
//! compares its stiffness and step response with the controller's prediction, `bench` measures the engine, `sweep`
//! runs a grid of gains (`sweep-merge` joins its shards). Errors are
//! printed once, without a backtrace; the exit codes are listed in `--help`.

use anyhow::Context;
use clap::Parser;
use impedance_lab::cli::{
    Cli, Command, DEFAULT_SCENARIO, EXIT_DIVERGED, EXIT_ERROR, EXIT_USAGE, LimitArgs, RenderPlan, error_text,
    plan_render, safe_component, shown,
};
use impedance_lab::dynamics::Engine;
use impedance_lab::files::{FileKind, read_text_capped};
use impedance_lab::inspect;
use impedance_lab::meshes::{DrawMeshes, ModelFiles, NativeBaxterMeshes, draw_meshes_for};
use impedance_lab::mjcf::{LoadOptions, Loaded, load_file, load_str};
use impedance_lab::model::Model;
use impedance_lab::numbers::Num;
use impedance_lab::output::{FigureEntry, OutputDir, figures_index_with_robots, run_to_dir};
use impedance_lab::render::overlay::ellipsoid_legend;
use impedance_lab::render::scene::{DrawList, GeomVisibility};
use impedance_lab::render::{Frame, Offscreen, OrbitCamera, OverlayState, SceneRenderer};
use impedance_lab::robots::{ModelRef, ModelResolver, RobotId, RobotOptions, RobotScene};
use impedance_lab::scenario::{BAXTER_XML, PRESETS, ROBOT_PRESETS, Scenario};
use impedance_lab::sim::Simulator;
use impedance_lab::simulation::probe::{self, ProbeError, ProbeSpec, SettleCriterion};
use impedance_lab::simulation::{RunLimits, Simulation, Summary};
use impedance_lab::throughput::{WARM_UP_S, time_steps};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// How a command ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Completed,
    Diverged,
    /// A flag's value was refused after the arguments parsed (exit 2, as clap's own usage errors).
    Usage,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(Outcome::Completed) => ExitCode::SUCCESS,
        Ok(Outcome::Diverged) => ExitCode::from(EXIT_DIVERGED),
        Ok(Outcome::Usage) => ExitCode::from(EXIT_USAGE),
        Err(e) => {
            eprintln!("error: {}", error_text(e.as_ref()));
            ExitCode::from(EXIT_ERROR)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<Outcome> {
    let command = cli.command.unwrap_or(Command::App {
        scenario: DEFAULT_SCENARIO.into(),
        meshes: None,
        offline: false,
        robots: None,
        limits: LimitArgs {
            max_steps: RunLimits::default().max_steps,
            max_values: RunLimits::default().max_recorded_values,
        },
    });
    match command {
        Command::App {
            scenario,
            meshes,
            offline,
            robots,
            limits,
        } => {
            let options = RobotOptions {
                dir: robots,
                offline,
                ..RobotOptions::default()
            };
            run_app(&scenario, meshes, options, &limits.limits())
        }
        Command::Info { model, meshes } => {
            let loaded = load_model_arg(model.as_deref(), &LoadOptions { mesh_dir: meshes })?;
            print!("{}", shown(&describe(&loaded.model)));
            if loaded.warnings.is_empty() {
                println!("warnings: none");
            } else {
                println!("warnings ({}):", loaded.warnings.len());
                for w in &loaded.warnings {
                    println!("  {}", shown(&w.to_string()));
                }
            }
            Ok(Outcome::Completed)
        }
        Command::Inspect {
            model,
            state,
            json,
            meshes,
        } => {
            let loaded = load_file(&model, &LoadOptions { mesh_dir: meshes })?;
            inspect::check_size(&loaded.model).with_context(|| model.display().to_string())?;
            let states = match &state {
                Some(path) => {
                    let text = read_text_capped(path, FileKind::States)?;
                    inspect::parse_states(&text, &path.display().to_string(), &loaded.model)?
                }
                None => inspect::default_states(&loaded.model),
            };
            for w in &loaded.warnings {
                eprintln!("warning: {}", shown(&w.to_string()));
            }
            let report = inspect::inspect(&loaded.model, &states);
            for w in report.warnings() {
                eprintln!("warning: {}", shown(&w));
            }
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{}", shown(&report.text()));
            }
            Ok(Outcome::Completed)
        }
        Command::Run {
            scenario,
            out,
            every,
            limits,
        } => {
            let mut sim = open_scenario(&scenario, &resolver(RobotOptions::default()))?;
            let bar = progress_bar(sim.total_steps() as u64, &shown(&sim.scenario.name));
            let summary = run_into(&mut sim, &out, every, &limits.limits(), &bar)?;
            bar.finish_and_clear();
            Ok(report(&summary, &out))
        }
        Command::Figures {
            out,
            robots,
            offline,
            every,
            limits,
        } => {
            let mut top = OutputDir::open(&out)?;
            let resolver = resolver(RobotOptions {
                dir: robots,
                offline,
                ..RobotOptions::default()
            });
            let total = PRESETS.len() + ROBOT_PRESETS.len();
            // each robot is obtained once, before anything runs; one that cannot be is reported for its presets
            let mut missing: Vec<(RobotId, String)> = Vec::new();
            let mut jobs: Vec<Result<(Scenario, String), FigureEntry>> = Vec::new();
            for (file, _) in PRESETS.iter().chain(ROBOT_PRESETS) {
                let scenario = Scenario::preset(file).with_context(|| format!("preset {file}"))?;
                if let ModelRef::Robot(robot) = ModelRef::of(&scenario.model) {
                    let reason = match missing.iter().find(|(r, _)| *r == robot) {
                        Some((_, why)) => Some(why.clone()),
                        None => match resolver.robot_scene(robot) {
                            Ok(_) => None,
                            Err(e) => {
                                let why = error_text(&e);
                                eprintln!("warning: {}: its presets are not run", shown(&why));
                                missing.push((robot, why.clone()));
                                Some(why)
                            }
                        },
                    };
                    if let Some(reason) = reason {
                        jobs.push(Err(FigureEntry::NotRun {
                            name: scenario.name,
                            description: scenario.description,
                            reason,
                        }));
                        continue;
                    }
                }
                jobs.push(Ok((scenario, format!("assets/scenarios/{file}"))));
            }
            let bar = progress_bar(total as u64, "presets");
            // the presets are independent runs into their own directories: in parallel (rayon's order-keeping
            // collect puts the report's own figures first, in preset order, as before)
            use rayon::prelude::*;
            let entries: Vec<FigureEntry> = jobs
                .into_par_iter()
                .map(|job| -> anyhow::Result<FigureEntry> {
                    let (scenario, file) = match job {
                        Ok(j) => j,
                        Err(not_run) => {
                            bar.inc(1);
                            return Ok(not_run);
                        }
                    };
                    let name = scenario.name.clone();
                    let mut sim = resolver
                        .simulation(scenario, &file, Path::new("."))
                        .with_context(|| format!("preset {name}"))?;
                    let every = sim.record_every(every.map(|e| e as usize));
                    let (summary, files) = run_to_dir(&mut sim, &out.join(&name), every, &limits.limits(), |_| {})
                        .with_context(|| format!("preset {name}"))?;
                    bar.inc(1);
                    Ok(FigureEntry::Ran {
                        description: sim.scenario.description.clone(),
                        summary,
                        files,
                    })
                })
                .collect::<anyhow::Result<_>>()?;
            let (baxter, robot_entries) = entries.split_at(PRESETS.len());
            bar.finish_and_clear();
            let index = figures_index_with_robots(baxter, robot_entries);
            let path = top.write_atomic("index.md", index.as_bytes())?;
            top.finish()?;
            let not_run = robot_entries
                .iter()
                .filter(|e| matches!(e, FigureEntry::NotRun { .. }))
                .count();
            println!("{} presets → {}", total - not_run, path.display());
            // a preset's divergence is part of the figures (fig7_osc reproduces the report's), listed in the index
            if not_run > 0 {
                let missing: Vec<&str> = missing.iter().map(|(r, _)| r.name()).collect();
                let note = format!(
                    "{not_run} robot presets not run: robots {} could not be obtained (listed in {})",
                    missing.join(", "),
                    path.display()
                );
                if !offline {
                    anyhow::bail!("{note}");
                }
                eprintln!("note: {note}");
            }
            Ok(Outcome::Completed)
        }
        Command::Render {
            robot: Some(robot),
            robots,
            show_collision,
            out,
            offline,
            size,
            camera,
            meshes,
            ..
        } => {
            let Some(out) = out else {
                anyhow::bail!("render --robot needs --out FILE")
            };
            let visibility = GeomVisibility {
                collision: show_collision,
                ..GeomVisibility::default()
            };
            let options = RobotOptions {
                dir: robots,
                offline,
                ..RobotOptions::default()
            };
            render_robot(robot, &options, meshes.as_deref(), size, camera, &visibility, &out)
        }
        Command::Render {
            scenario,
            robots,
            t,
            out,
            frames,
            fps,
            until,
            no_overlays,
            ellipsoids,
            offline,
            size,
            camera,
            meshes,
            limits,
            ..
        } => {
            let Some(scenario) = scenario else {
                anyhow::bail!("render needs a SCENARIO or --robot NAME")
            };
            let options = RobotOptions {
                dir: robots,
                offline,
                ..RobotOptions::default()
            };
            let mut sim = open_scenario(&scenario, &resolver(options))?;
            let plan = plan_render(
                t,
                frames.is_some(),
                fps,
                until,
                sim.scenario.duration,
                sim.engine.model.opt.timestep_s,
                &limits.limits(),
                |note| eprintln!("note: {note}"),
            );
            // a time or rate beyond what the scenario has is a flag value out of range: a usage error
            let plan = match plan {
                Ok(plan) => plan,
                Err(e) => {
                    eprintln!("error: {}", shown(&e));
                    return Ok(Outcome::Usage);
                }
            };
            // the output is checked before anything is simulated or drawn
            let frames_dir = frames.as_deref().map(OutputDir::open).transpose()?;
            if let Some(out) = &out {
                check_writable_file(out)?;
            }
            let drawn = draw_meshes(&sim.engine.model, meshes.as_deref(), offline);
            let gpu = Offscreen::new()?;
            let mut scene = gpu.scene(&sim.engine.model, drawn.meshes.as_deref())?;
            scene.tint_limits = !no_overlays;
            let mut view = OverlayState::new(&sim);
            view.enabled = !no_overlays;
            view.ellipsoids = ellipsoids.map(|e| e.0).unwrap_or_default();
            // Baxter's presets are made for it; any other model is framed whole from the preset's direction
            let camera = match ModelRef::of(&sim.scenario.model) {
                ModelRef::Baxter => OrbitCamera::preset(camera),
                _ => {
                    let (model, meshes) = (&sim.engine.model, drawn.meshes.as_deref());
                    let points = DrawList::model_points(model, &sim.engine.data, meshes);
                    OrbitCamera::framing(&points, camera, size.0 as f32 / size.1.max(1) as f32)
                }
            };
            let mut r = Renderer {
                gpu: &gpu,
                scene: &mut scene,
                view: &mut view,
                camera: &camera,
                frame: empty_frame(size),
            };
            match (plan, frames_dir, out) {
                (RenderPlan::Frames { fps, count, .. }, Some(dir), _) => {
                    render_frames(&mut r, &mut sim, dir, fps, count)
                }
                (RenderPlan::Still { t_s }, None, Some(out)) => render_still(&mut r, &mut sim, t_s, &out),
                _ => anyhow::bail!("render needs --out FILE or --frames DIR"),
            }
        }
        Command::Probe {
            scenario,
            arm,
            force,
            torque,
            at,
            settle_limit,
            json,
        } => {
            let mut sim = open_scenario(&scenario, &resolver(RobotOptions::default()))?;
            let spec = ProbeSpec {
                arm,
                force_world_n: force.into(),
                torque_world_n_m: torque.map(Into::into),
                hold_at_s: at,
                settle: SettleCriterion {
                    time_limit_s: settle_limit,
                    ..SettleCriterion::default()
                },
            };
            match probe::probe(&mut sim, &spec) {
                Ok(report) if json => println!("{}", serde_json::to_string_pretty(&report)?),
                Ok(report) => print!("{}", shown(&report.text())),
                Err(e @ ProbeError::Diverged { .. }) => {
                    eprintln!("error: {}", shown(&e.to_string()));
                    return Ok(Outcome::Diverged);
                }
                Err(e) if e.is_flag_value() => {
                    eprintln!("error: {}", shown(&e.to_string()));
                    return Ok(Outcome::Usage);
                }
                Err(e) => return Err(e.into()),
            }
            Ok(Outcome::Completed)
        }
        Command::Bench { model, steps, rounds } => {
            let loaded = load_model_arg(model.as_deref(), &LoadOptions::default())?;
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
            Ok(Outcome::Completed)
        }
        Command::Sweep(args) => run_sweep(args),
        Command::SweepMerge { shards, out } => {
            let outcome = impedance_lab::sweep::merge::merge_to_dir(&shards, &out)?;
            print_sweep_outcome(&outcome, &out, None);
            Ok(Outcome::Completed)
        }
    }
}

/// `sweep`: the scenario and its model as loaded, the grid checked against them, the points run in parallel
/// into `--out`; diverged points are results (exit 0).
fn run_sweep(args: impedance_lab::cli::SweepArgs) -> anyhow::Result<Outcome> {
    use impedance_lab::sweep::Sweep;
    use std::io::IsTerminal;
    let base = sweep_base(&args.scenario)?;
    let sweep = Sweep::prepare(base, args.vary, args.metric, args.duration, &args.limits.limits())?;
    let points = match args.shard {
        Some(s) => s.indices(sweep.spec.grid.len()).count(),
        None => sweep.spec.grid.len(),
    };
    let bar = if args.quiet || !std::io::stdout().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        progress_bar(points as u64, &shown(&sweep.base.scenario.name))
    };
    let start = std::time::Instant::now();
    let outcome = impedance_lab::sweep::run_to_dir(&sweep, &args.out, args.shard, args.jobs.map(usize::from), &|| {
        bar.inc(1)
    })?;
    bar.finish_and_clear();
    print_sweep_outcome(&outcome, &args.out, Some(start.elapsed().as_secs_f64()));
    Ok(Outcome::Completed)
}

fn print_sweep_outcome(outcome: &impedance_lab::sweep::SweepOutcome, out: &Path, elapsed_s: Option<f64>) {
    let rate = elapsed_s
        .filter(|&s| s > 0.0)
        .map(|s| format!(" in {s:.1} s ({:.1} points/s)", outcome.points as f64 / s))
        .unwrap_or_default();
    println!(
        "{} points, {} diverged{rate} → {}",
        outcome.points,
        outcome.diverged,
        out.join("sweep.csv").display()
    );
}

/// What every sweep point starts from: the scenario (a file, or a preset by name), its text (hashed into
/// `sweep.json`) and its model as loaded, before any arm is set up on it.
fn sweep_base(arg: &str) -> anyhow::Result<impedance_lab::sweep::SweepBase> {
    let path = Path::new(arg);
    let (text, file, base_dir) = if path.symlink_metadata().is_ok() {
        let text = read_text_capped(path, FileKind::Scenario)?;
        (
            text,
            arg.to_string(),
            path.parent().unwrap_or(Path::new(".")).to_path_buf(),
        )
    } else {
        let wanted = arg.strip_suffix(".toml").unwrap_or(arg);
        let Some((name, text)) = PRESETS
            .iter()
            .chain(ROBOT_PRESETS)
            .find(|(f, _)| f.strip_suffix(".toml") == Some(wanted))
        else {
            // the same message as `run` gives
            return Err(open_scenario(arg, &resolver(RobotOptions::default()))
                .err()
                .unwrap_or_else(|| anyhow::anyhow!("{}: not a scenario", shown(arg))));
        };
        (text.to_string(), format!("assets/scenarios/{name}"), PathBuf::from("."))
    };
    let scenario = Scenario::from_toml(&text, &file)?;
    let model = resolver(RobotOptions::default()).model(&scenario, &file, &base_dir)?;
    Ok(impedance_lab::sweep::SweepBase::new(scenario, &file, &text, model))
}

/// The MJCF file named on the command line, or the embedded Baxter model when none is (so the command works
/// outside the repository).
fn load_model_arg(model: Option<&Path>, opts: &LoadOptions) -> anyhow::Result<Loaded> {
    Ok(match model {
        Some(path) => load_file(path, opts)?,
        None => load_str(
            BAXTER_XML,
            "assets/baxter/baxter.xml (embedded)",
            Path::new("assets/baxter"),
            opts,
        )?,
    })
}

/// Whether `path` can be written, found before any work: a temporary file beside it is created and removed.
fn check_writable_file(path: &Path) -> anyhow::Result<()> {
    let probe = impedance_lab::files::partial_path(path);
    std::fs::File::create(&probe).with_context(|| format!("{}: cannot write here", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The interactive app in a window; without a display (or when the window cannot be made) say how to run
/// headless and run the scenario headless into `impedance-lab-out/<name>/` instead.
fn run_app(
    scenario: &str,
    meshes: Option<PathBuf>,
    robot_options: RobotOptions,
    limits: &RunLimits,
) -> anyhow::Result<Outcome> {
    let offline = robot_options.offline;
    let models = resolver(robot_options.clone());
    let sim = open_scenario(scenario, &models)?;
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
        // the scenario's own robot with its meshes, drawn from the first frame; the picker loads the others
        let preloaded = match ModelRef::of(&sim.scenario.model) {
            ModelRef::Robot(robot) => {
                vec![impedance_lab::app::robots::load_robot_with(&models, robot).map_err(anyhow::Error::msg)?]
            }
            ModelRef::Baxter | ModelRef::File(_) => Vec::new(),
        };
        let provider = impedance_lab::app::robots::NativeRobots { options: robot_options };
        let result = eframe::run_native(
            "Impedance Lab",
            options,
            Box::new(move |cc| {
                impedance_lab::app::setup_context(&cc.egui_ctx);
                let loader: impedance_lab::app::MeshLoader = Box::new(NativeBaxterMeshes {
                    cli_dir: meshes,
                    offline,
                    progress: None,
                });
                Ok(Box::new(impedance_lab::app::ImpedanceLabApp::new_with_robots(
                    cc.wgpu_render_state.as_ref(),
                    first,
                    Some(loader),
                    Box::new(provider),
                    preloaded,
                )))
            }),
        );
        match result {
            Ok(()) => return Ok(Outcome::Completed),
            Err(e) => format!("the window could not be created ({e})"),
        }
    } else {
        "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)".to_string()
    };
    // the directory is named after the scenario, reduced to one safe path component
    let out = PathBuf::from("impedance-lab-out").join(safe_component(&sim.scenario.name));
    eprintln!(
        "impedance-lab: {why}, so the interactive app cannot start.\n\
         Headless use: `impedance-lab run {name} --out {out}` (one scenario), `impedance-lab figures --out figures` \
         (every preset), `impedance-lab render {name} --t 1.0 --out frame.png` (a picture).\n\
         Running `impedance-lab run {name} --out {out}` now.",
        name = shown(scenario),
        out = out.display()
    );
    let mut sim = sim;
    let bar = progress_bar(sim.total_steps() as u64, &shown(&sim.scenario.name));
    let summary = run_into(&mut sim, &out, None, limits, &bar)?;
    bar.finish_and_clear();
    Ok(report(&summary, &out))
}

/// The model's meshes as drawn ([`draw_meshes_for`]: its own files, or for Baxter the report's meshes found or
/// downloaded into the cache with a progress bar unless `offline`), with one line in the log when primitives are
/// drawn (and why) or something was downloaded.
fn draw_meshes(model: &Model, cli: Option<&Path>, offline: bool) -> DrawMeshes {
    let bar = indicatif::ProgressBar::hidden();
    let shown_bar = bar.clone();
    let baxter = NativeBaxterMeshes {
        cli_dir: cli.map(Path::to_path_buf),
        offline,
        progress: Some(Box::new(move |done, total, _path| {
            show_download(&shown_bar, "meshes", done, total)
        })),
    };
    let drawn = draw_meshes_for(model, ModelFiles::Disk, &baxter);
    bar.finish_and_clear();
    if let Some(note) = drawn.note() {
        eprintln!("note: {}", shown(&note));
    }
    drawn
}

/// `render --robot`: the robot's folder found or downloaded (a progress bar while downloading), its model at its
/// first keyframe (else qpos0) with its meshes, framed whole from the `camera` preset's direction, into `out`.
/// Baxter is the embedded model with the report's meshes ([`draw_meshes`]).
fn render_robot(
    robot: RobotId,
    options: &RobotOptions,
    meshes_cli: Option<&Path>,
    size: (u32, u32),
    camera: impedance_lab::render::CameraPreset,
    visibility: &GeomVisibility,
    out: &Path,
) -> anyhow::Result<Outcome> {
    check_writable_file(out)?;
    let scene = if robot == RobotId::Baxter {
        let model = load_model_arg(None, &LoadOptions::default())?.model;
        let meshes = draw_meshes(&model, meshes_cli, options.offline).meshes;
        RobotScene::posed(model, meshes, None)
    } else {
        let path = resolver(options.clone()).robot_scene(robot)?;
        let scene = RobotScene::load(&path).with_context(|| format!("loading {}", path.display()))?;
        if let Some(note) = &scene.note {
            eprintln!("note: {note}");
        }
        scene
    };
    let gpu = Offscreen::new()?;
    let mut renderer = gpu.scene_with(&scene.model, scene.meshes.as_deref(), visibility)?;
    renderer.tint_limits = false;
    let view = scene.camera(camera, size.0 as f32 / size.1.max(1) as f32);
    let frame = gpu.render(&mut renderer, &scene.model, &scene.data, &view, size)?;
    frame.save_png(out)?;
    println!(
        "{robot} → {} ({}×{}{})",
        out.display(),
        size.0,
        size.1,
        if frame.primitive_fallback {
            ", primitive geoms (no meshes)"
        } else {
            ""
        }
    );
    Ok(Outcome::Completed)
}

/// What one frame is drawn with.
struct Renderer<'a> {
    gpu: &'a Offscreen,
    scene: &'a mut SceneRenderer,
    view: &'a mut OverlayState,
    camera: &'a OrbitCamera,
    frame: Frame,
}

impl Renderer<'_> {
    /// Geom poses at the simulation's current state, this view's overlays, one frame read back into `frame`.
    fn draw(&mut self, sim: &mut Simulation) -> anyhow::Result<()> {
        self.view.prepare(sim);
        let size = (self.frame.width, self.frame.height);
        let overlays = self.view.build(sim, self.camera, size.1 as f32);
        self.scene.set_overlays(&self.gpu.device, &self.gpu.queue, overlays);
        self.gpu.render_into(
            self.scene,
            &sim.engine.model,
            &sim.engine.data,
            self.camera,
            size,
            Some(&mut self.frame.rgba),
        )?;
        self.frame.primitive_fallback = self.scene.primitive_fallback();
        Ok(())
    }

    /// Step until simulated time `t_s` (or a divergence), feeding the overlays' trails.
    fn advance(&mut self, sim: &mut Simulation, t_s: f64) {
        let h = sim.engine.model.opt.timestep_s;
        while sim.time() < t_s - 0.5 * h && sim.divergence.is_none() {
            sim.step();
            self.view.observe(sim);
        }
    }

    fn size_note(&self) -> String {
        format!(
            "{}×{}{}",
            self.frame.width,
            self.frame.height,
            if self.frame.primitive_fallback {
                ", primitive geoms (no meshes)"
            } else {
                ""
            }
        )
    }
}

fn empty_frame((width, height): (u32, u32)) -> Frame {
    Frame {
        width,
        height,
        rgba: Vec::new(),
        primitive_fallback: false,
    }
}

/// Whether the simulation ran to its end or diverged.
fn outcome_of(sim: &Simulation) -> Outcome {
    if sim.divergence.is_some() {
        Outcome::Diverged
    } else {
        Outcome::Completed
    }
}

/// One frame at simulated time `t_s` into `out` (written under a temporary name, then renamed).
fn render_still(r: &mut Renderer, sim: &mut Simulation, t_s: f64, out: &Path) -> anyhow::Result<Outcome> {
    r.advance(sim, t_s);
    if let Some(d) = &sim.divergence {
        eprintln!(
            "note: the run diverged at t = {:.3} s ({}); rendering its last state",
            Num(d.time_s),
            shown(&d.to_string())
        );
    }
    r.draw(sim)?;
    r.frame.save_png(out)?;
    println!(
        "{} at t = {:.3} s → {} ({})",
        shown(&sim.scenario.name),
        Num(sim.time()),
        out.display(),
        r.size_note()
    );
    if !r.view.ellipsoids.is_empty() {
        for line in ellipsoid_legend(sim, &r.view.ellipsoid_readout, &r.view.ellipsoids) {
            println!("  {}", shown(&line));
        }
    }
    Ok(outcome_of(sim))
}

/// `count` frames as `dir/frame_NNNNN.png`, one every 1/`fps` simulated seconds (frame k at the first step at or
/// after k/fps), each written whole; a divergence ends the sequence with the last state rendered and reported.
fn render_frames(
    r: &mut Renderer,
    sim: &mut Simulation,
    mut dir: OutputDir,
    fps: f64,
    count: u64,
) -> anyhow::Result<Outcome> {
    let bar = progress_bar(count, &format!("{} frames", shown(&sim.scenario.name)));
    let mut written = 0;
    for k in 0..count {
        r.advance(sim, k as f64 / fps);
        r.draw(sim)?;
        let name = format!("frame_{k:05}.png");
        r.frame.save_png(&dir.path().join(&name))?;
        dir.record_written(&name);
        written += 1;
        bar.inc(1);
        if sim.divergence.is_some() {
            break;
        }
    }
    bar.finish_and_clear();
    let path = dir.path().to_path_buf();
    dir.finish()?;
    if let Some(d) = &sim.divergence {
        eprintln!(
            "note: the run diverged at t = {:.3} s ({}); the sequence stops there",
            Num(d.time_s),
            shown(&d.to_string())
        );
    }
    println!(
        "{}: {written} frames at {} fps up to t = {:.3} s → {}/frame_*.png ({})",
        shown(&sim.scenario.name),
        Num(fps),
        Num(sim.time()),
        path.display(),
        r.size_note()
    );
    Ok(outcome_of(sim))
}

/// A download's progress on `bar` (hidden until files are actually fetched; shown again for each new download of
/// another length): `done` of `total` files of `what`.
fn show_download(bar: &indicatif::ProgressBar, what: &str, done: usize, total: usize) {
    if done < total && (bar.is_hidden() || bar.length() != Some(total as u64)) {
        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        bar.set_length(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} {wide_msg}") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
    }
    bar.set_position(done as u64);
}

/// The one model resolver of a command ([`ModelResolver`]) with `options`: a progress bar while a robot's files
/// download and a note of what was downloaded.
fn resolver(options: RobotOptions) -> ModelResolver {
    let bar = indicatif::ProgressBar::hidden();
    let done_bar = bar.clone();
    ModelResolver::new(options).with_progress(
        Box::new(move |robot, done, total| show_download(&bar, robot.name(), done, total)),
        Box::new(move |robot, report, path| {
            done_bar.finish_and_clear();
            eprintln!(
                "note: downloaded {} files ({:.1} MB) of {robot} into {}",
                report.downloaded.len(),
                report.bytes as f64 / 1e6,
                path.parent().unwrap_or(Path::new(".")).display()
            );
        }),
    )
}

/// A scenario file, or a preset by name, on the model it names ([`ModelResolver::simulation`]); its warnings (an
/// `initial_q` outside a joint's range) are printed to stderr.
fn open_scenario(arg: &str, models: &ModelResolver) -> anyhow::Result<Simulation> {
    let path = Path::new(arg);
    // anything that is there is read as a file (a device or directory is then refused by name, a dangling or
    // looping link by what the system says of it)
    let (scenario, file, base) = if path.symlink_metadata().is_ok() {
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        (Scenario::from_file(path)?, arg.to_string(), base)
    } else if let Some(scenario) = Scenario::preset(arg) {
        let file = format!("assets/scenarios/{}.toml", scenario.name);
        (scenario, file, PathBuf::from("."))
    } else {
        let names: Vec<&str> = PRESETS
            .iter()
            .chain(ROBOT_PRESETS)
            .map(|(f, _)| f.trim_end_matches(".toml"))
            .collect();
        anyhow::bail!(
            "{}: no such scenario file, and not a preset ({})",
            shown(arg),
            names.join(", ")
        )
    };
    let sim = models.simulation(scenario, &file, &base)?;
    for w in &sim.warnings {
        eprintln!("{}", shown(&w.to_string()));
    }
    Ok(sim)
}

fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Run and write the outputs (checked against `limits` first, rows streamed to disk); the run's own divergence
/// is a result, not an error.
fn run_into(
    sim: &mut Simulation,
    out: &Path,
    every: Option<u64>,
    limits: &RunLimits,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Summary> {
    let every = sim.record_every(every.map(|e| e as usize));
    let (summary, _files) = run_to_dir(sim, out, every, limits, |done| bar.set_position(done as u64))?;
    Ok(summary)
}

/// The run's result as a few lines, times to the millisecond.
fn report(summary: &Summary, out: &Path) -> Outcome {
    let name = shown(&summary.scenario);
    let outcome = match &summary.unstable {
        Some(d) => {
            println!(
                "{name}: DIVERGED at t = {:.3} s — {}; rows up to then are kept",
                Num(d.time_s),
                shown(&d.to_string())
            );
            Outcome::Diverged
        }
        None => {
            println!(
                "{name}: completed {:.3} s ({} steps)",
                Num(summary.simulated_s),
                summary.steps
            );
            Outcome::Completed
        }
    };
    for (arm, a) in &summary.arms {
        let mut line = format!(
            "  {}: max |τ| {:.3} N·m, min det(Λ⁻¹) {:.3e}",
            shown(arm),
            Num(a.max_abs_torque_nm),
            a.min_det_lambda_inv
        );
        if let Some(e) = a.task_error {
            line.push_str(&format!(
                ", task error RMS {:.4} m / max {:.4} m",
                Num(e.rms),
                Num(e.max)
            ));
        }
        if let Some(e) = a.final_joint_error_rad {
            line.push_str(&format!(", final joint error {e:.2e} rad"));
        }
        println!("{line}");
    }
    if let Some(first) = summary.not_finite.first() {
        println!(
            "  note: {} summary values are not finite and are null in summary.json (its not_finite says why), e.g. {}",
            summary.not_finite.len(),
            shown(first)
        );
    }
    println!("  outputs in {}", out.display());
    outcome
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
        Num(m.opt.timestep_s),
        m.opt.integrator,
        Num(m.opt.gravity_m_per_s2.x),
        Num(m.opt.gravity_m_per_s2.y),
        Num(m.opt.gravity_m_per_s2.z)
    );
    let _ = writeln!(s, "joints ({}):", m.joints.len());
    for j in &m.joints {
        let kind = j.kind.name();
        let range = match j.range {
            Some((lo, hi)) => format!("[{}, {}]", Num(lo), Num(hi)),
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
            b.name,
            Num(b.inertial.mass_kg)
        );
    }
    let _ = writeln!(s, "sites ({}):", m.sites.len());
    for st in &m.sites {
        let _ = writeln!(s, "  {:<28} body {}", st.name, m.bodies[st.body].name);
    }
    let _ = writeln!(s, "tendons ({}):", m.tendons.len());
    for t in &m.tendons {
        let joints: Vec<String> = t
            .joints
            .iter()
            .map(|tj| format!("{} × {}", Num(tj.coef), m.joints[tj.joint].name))
            .collect();
        let range = match t.range {
            Some((lo, hi)) => format!("range [{}, {}]", Num(lo), Num(hi)),
            None => "unlimited".into(),
        };
        let _ = writeln!(
            s,
            "  {:<28} fixed    {} {range}, stiffness {}, damping {}",
            t.name,
            joints.join(" + "),
            Num(t.stiffness),
            Num(t.damping)
        );
    }
    let _ = writeln!(s, "equality constraints ({}):", m.equalities.len());
    for e in &m.equalities {
        use impedance_lab::model::EqualityKind as K;
        let body = |b: &usize| m.bodies[*b].name.as_str();
        let site = |x: &usize| m.sites[*x].name.as_str();
        let (kind, what) = match &e.kind {
            K::Connect { body1, body2, .. } => ("connect", format!("body {} to {}", body(body1), body(body2))),
            K::ConnectSites { site1, site2 } => ("connect", format!("site {} to {}", site(site1), site(site2))),
            K::Weld { body1, body2, .. } => ("weld", format!("body {} to {}", body(body1), body(body2))),
            K::WeldSites { site1, site2, .. } => ("weld", format!("site {} to {}", site(site1), site(site2))),
            K::Joint { joint1, joint2, .. } => (
                "joint",
                match joint2 {
                    Some(j2) => format!("{} to {}", m.joints[*joint1].name, m.joints[*j2].name),
                    None => format!("{} fixed", m.joints[*joint1].name),
                },
            ),
            K::Tendon { tendon1, tendon2, .. } => (
                "tendon",
                match tendon2 {
                    Some(t2) => format!("{} to {}", m.tendons[*tendon1].name, m.tendons[*t2].name),
                    None => format!("{} fixed", m.tendons[*tendon1].name),
                },
            ),
        };
        let name = if e.name.is_empty() {
            "(unnamed)"
        } else {
            e.name.as_str()
        };
        let active = if e.active { "" } else { " (inactive)" };
        let _ = writeln!(s, "  {name:<28} {kind:<8} {what}{active}");
    }
    let _ = writeln!(s, "actuators ({}):", m.actuators.len());
    for a in &m.actuators {
        let range = match a.ctrlrange {
            Some((lo, hi)) => format!("ctrlrange [{}, {}]", Num(lo), Num(hi)),
            None => "unlimited".into(),
        };
        let kind = match a.kind {
            impedance_lab::model::ActuatorKind::Motor => "motor",
            impedance_lab::model::ActuatorKind::Position => "position",
            impedance_lab::model::ActuatorKind::Velocity => "velocity",
            impedance_lab::model::ActuatorKind::General => "general",
        };
        let force = match a.forcerange {
            Some((lo, hi)) => format!(" forcerange [{}, {}]", Num(lo), Num(hi)),
            None => String::new(),
        };
        let _ = writeln!(
            s,
            "  {:<28} {kind:<8} on {:<24} gear {} {range}{force}",
            a.name,
            match a.transmission {
                impedance_lab::model::Transmission::Joint(j) => format!("joint {}", m.joints[j].name),
                impedance_lab::model::Transmission::Tendon(t) => format!("tendon {}", m.tendons[t].name),
            },
            Num(a.gear)
        );
    }
    s
}
