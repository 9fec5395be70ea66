//! The interactive app (eframe): the 3-D view in the central panel, the controls in a side panel, live plots
//! at the bottom. One [`ImpedanceLabApp`] serves the desktop and the browser shell, so this module does
//! no filesystem access except behind `cfg(not(target_arch = "wasm32"))` and uses egui's frame time, not
//! `std::time`.
//!
//! - [`clock`]: real time → fixed 1 kHz steps (speed, pause, single step, no spiral of death);
//! - [`history`]: the plots' bounded ring of recorder rows, CSV export;
//! - [`viewport`]: the renderer drawing into the view's texture;
//! - [`gizmo`]: dragging the virtual target p0;
//! - a ghost: `runs[1]`, a copy of the main run that keeps its settings ([`ImpedanceLabApp::start_ghost`]);
//! - [`controls`], [`plots`]: the panels;
//! - [`share`]: the view as a URL fragment (the browser's shareable link);
//! - [`files`]: scenario files in (open, drop, upload), CSV and PNG out (files or downloads);
//! - [`robots`]: the robot picker's source (the shell's [`robots::RobotProvider`]): every panel, plot and gizmo
//!   is generated from the loaded scenario and model (its arms, joint names, terms), and the camera frames a
//!   robot's model when it is loaded.

pub mod clock;
pub mod controls;
pub mod ellipsoids;
pub mod files;
pub mod formula;
pub mod gizmo;
pub mod history;
pub mod plots;
pub mod probe;
pub mod robots;
pub mod share;
pub mod viewport;

use crate::analysis::PerEllipsoid;
use crate::control::TermKind;
use crate::meshes::TriangleMesh;
use crate::numbers::Num;
use crate::render::{CameraPreset, OrbitCamera, OverlayState};
use crate::robots::RobotId;
use crate::simulation::Simulation;
use crate::trajectory::PointSample;
use clock::Clock;
use gizmo::{PointerInput, Projection, TranslateGizmo};
use history::{DEFAULT_CAPACITY_ROWS, History, RECORD_INTERVAL_S};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// The scenario both shells open with when none is named: the desktop's `impedance-lab [app]`, the browser's page
/// whose fragment names none (and its `?bench`).
pub const DEFAULT_SCENARIO: &str = "fig3";

/// The shell's way to the report's Baxter meshes (the desktop: found or downloaded, [`crate::meshes::NativeBaxterMeshes`];
/// the browser: fetched with the page). Every other model's meshes are its own files
/// ([`crate::meshes::draw_meshes_for`]); without a loader Baxter is drawn with its primitives.
pub type MeshLoader = Box<dyn crate::meshes::BaxterMeshes>;

/// What the app draws Baxter with when its shell gave no [`MeshLoader`] (tests): the primitives.
const NO_BAXTER_MESHES: crate::meshes::NoBaxterMeshes =
    crate::meshes::NoBaxterMeshes("this shell has none of the report's meshes");

/// Where a model loaded by path has its own files: on disk natively, nowhere in the browser (it loads no path).
const OWN_FILES: crate::meshes::ModelFiles<'static> = if cfg!(target_arch = "wasm32") {
    crate::meshes::ModelFiles::Nowhere
} else {
    crate::meshes::ModelFiles::Disk
};

/// Ctrl+drag on a link: the spring's constants (as MuJoCo `simulate`'s mouse perturbation, without its scaling
/// by the body's mass).
pub const PERTURB_STIFFNESS_N_PER_M: f64 = 300.0;
pub const PERTURB_DAMPING_N_S_PER_M: f64 = 20.0;
/// A link is picked within this distance (points) of one of its geoms' centres.
pub const PERTURB_PICK_RADIUS_PT: f32 = 30.0;

/// A Ctrl+drag in progress: the pulled body, its anchor, the plane (through the anchor, facing the camera) in
/// which the pointer moves the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerturbDrag {
    pub body: usize,
    pub anchor_body_m: nalgebra::Vector3<f64>,
    pub plane_point_world_m: nalgebra::Vector3<f64>,
}

/// What to do once a requested robot has arrived.
#[derive(Debug, Clone, PartialEq)]
pub enum AfterLoad {
    /// Open the robot's default scenario ([`robots::default_scenario`]).
    DefaultScenario,
    /// Open this preset.
    Scenario(String),
    /// Apply this URL fragment ([`ImpedanceLabApp::apply_fragment`]).
    Fragment(String),
    /// Open this scenario file (its `model` names the robot).
    File(files::Incoming),
}

/// A robot asked of the provider and not delivered yet.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingRobot {
    pub robot: RobotId,
    pub then: AfterLoad,
}

/// One running simulation with what it needs for reset and plots.
pub struct SimSlot {
    pub sim: Simulation,
    /// The state right after loading: Reset restores it (gains, terms and trajectories included).
    pub initial: Simulation,
    pub history: History,
    /// Trails and the per-frame overlay instances of this run's view.
    pub overlays: OverlayState,
    /// The impedance probe pushing one of this run's arms, while it does ([`probe`]).
    pub probe: Option<probe::ProbeRun>,
    record_every: u64,
}

impl SimSlot {
    pub fn new(sim: Simulation) -> SimSlot {
        let h = sim.engine.model.opt.timestep_s;
        SimSlot {
            history: History::new(&sim, DEFAULT_CAPACITY_ROWS),
            overlays: OverlayState::new(&sim),
            probe: None,
            initial: sim.clone(),
            record_every: ((RECORD_INTERVAL_S / h).round() as u64).max(1),
            sim,
        }
    }

    pub fn reset(&mut self) {
        self.sim = self.initial.clone();
        self.history.clear();
        self.overlays.reset();
        self.probe = None;
    }

    /// Run up to `steps` steps (fewer once diverged), recording a history row every [`RECORD_INTERVAL_S`].
    pub fn advance(&mut self, steps: usize) {
        let h = self.sim.engine.model.opt.timestep_s;
        for _ in 0..steps {
            if self.sim.divergence.is_some() {
                break;
            }
            self.sim.control();
            let k = (self.sim.time() / h).round() as u64;
            if k.is_multiple_of(self.record_every) {
                self.history.push(&self.sim);
                self.overlays.observe(&self.sim);
                if let Some(p) = &mut self.probe {
                    p.observe(&self.sim);
                }
            }
            self.sim.integrate();
        }
    }
}

/// The interactive laboratory.
pub struct ImpedanceLabApp {
    /// The simulations shown; [0] is the main one (a "ghost" comparison run can be pushed later).
    pub runs: Vec<SimSlot>,
    pub clock: Clock,
    /// The arm whose target the gizmo drags and whose curves the plots show.
    pub selected_arm: usize,
    pub camera: OrbitCamera,
    /// One translate gizmo per arm (used by the arms with a point target), by arm index.
    pub gizmos: Vec<TranslateGizmo>,
    /// The Ctrl+drag perturbation in progress.
    pub perturb: Option<PerturbDrag>,
    /// Turns the selected arm's R_d when it has an orientation term (R_d stays where it is dropped).
    pub rotate_gizmo: gizmo::RotateGizmo,
    /// On releasing the gizmo: true resumes the trajectory, false holds the target where it was dropped.
    pub resume_on_release: bool,
    /// The formula panel (right side) for the selected arm.
    pub show_formulas: bool,
    /// Which end-effector ellipsoids the view draws at every arm ([`ellipsoids`]); kept across scenarios.
    pub ellipsoids: PerEllipsoid<bool>,
    /// What the impedance probe applies (kept across scenarios); the probe itself is the main run's.
    pub probe_settings: probe::ProbeSettings,
    /// The probe's arrow tip is being dragged.
    probe_aiming: bool,
    pub plot_state: plots::PlotState,
    pub arm_ui: Vec<controls::ArmUi>,
    /// The last status or error line (shown in the side panel).
    pub message: Option<String>,
    /// Where "Export CSV" and "Screenshot PNG" go (a directory on the desktop, downloads in the browser).
    pub exporter: files::Exporter,
    /// Scenario files that arrived (dropped, uploaded) and load on the next frame.
    pub inbox: files::Inbox,
    /// Where the 3-D view was drawn last frame (egui points): for tests that aim at the gizmo.
    pub last_view_rect: Option<egui::Rect>,
    /// A robot asked for and not delivered yet (the panel says so; the current run goes on).
    pub pending_robot: Option<PendingRobot>,
    /// Where the provider's deliveries arrive.
    pub robot_inbox: robots::RobotInbox,
    robot_provider: Box<dyn robots::RobotProvider>,
    /// The robots delivered so far: their models and meshes.
    loaded_robots: BTreeMap<RobotId, robots::LoadedRobot>,
    /// The user's own robot ("Load robot…"): the scenario model label it runs under, and its drawn meshes.
    user_robot: Option<(String, Option<Vec<TriangleMesh>>)>,
    /// The loaded model's drawn points at its start (world, m): the camera presets frame them. `None` for
    /// Baxter, whose presets are made for it.
    framing_points: Option<Vec<[f32; 3]>>,
    /// Frame the model on the next drawn frame (the view's aspect is known then).
    frame_pending: bool,
    /// egui's context, once a frame ran: deliveries ask it for a frame.
    ctx: Option<egui::Context>,
    render_state: Option<egui_wgpu::RenderState>,
    view: Option<viewport::SceneView>,
    view_error: Option<String>,
    /// Why the model is drawn with its primitives (what is missing), when it is.
    pub mesh_note: Option<String>,
    meshes: Option<MeshLoader>,
    scenario_choice: String,
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    open_path: String,
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    was_diverged: bool,
    /// [`setup_context`] ran (on the first frame, unless the shell ran it at creation).
    context_set: bool,
    /// Simulated seconds per wall-clock second over the last frames (exponential average, time constant ~1 s).
    real_time_factor: f64,
    /// Frames per second over the last frames (the same average).
    pub frame_rate_hz: f64,
}

impl ImpedanceLabApp {
    /// The app on a simulation. `render_state` is eframe's (or a test's) wgpu state; without it the view says
    /// so instead of drawing. Nothing here needs eframe's `CreationContext`.
    pub fn new(
        render_state: Option<&egui_wgpu::RenderState>,
        sim: Simulation,
        meshes: Option<MeshLoader>,
    ) -> ImpedanceLabApp {
        let none = robots::Unavailable("this app has no robot source (only Baxter's presets)".into());
        Self::new_with_robots(render_state, sim, meshes, Box::new(none), Vec::new())
    }

    /// [`Self::new`] with the shell's robot source and the robots it has loaded already (the one `sim` runs
    /// on, when it is a built-in robot: its meshes are drawn from the first frame).
    pub fn new_with_robots(
        render_state: Option<&egui_wgpu::RenderState>,
        sim: Simulation,
        meshes: Option<MeshLoader>,
        provider: Box<dyn robots::RobotProvider>,
        loaded: Vec<robots::LoadedRobot>,
    ) -> ImpedanceLabApp {
        let mut app = ImpedanceLabApp {
            scenario_choice: sim.scenario.name.clone(),
            runs: Vec::new(),
            clock: Clock::default(),
            selected_arm: 0,
            camera: OrbitCamera::preset(CameraPreset::Default),
            gizmos: Vec::new(),
            rotate_gizmo: gizmo::RotateGizmo::default(),
            perturb: None,
            pending_robot: None,
            robot_inbox: robots::RobotInbox::default(),
            robot_provider: provider,
            loaded_robots: loaded.into_iter().map(|l| (l.robot, l)).collect(),
            user_robot: None,
            framing_points: None,
            frame_pending: false,
            ctx: None,
            resume_on_release: false,
            show_formulas: false,
            ellipsoids: PerEllipsoid::from_fn(|_| false),
            probe_settings: probe::ProbeSettings::default(),
            probe_aiming: false,
            plot_state: plots::PlotState::default(),
            arm_ui: Vec::new(),
            message: None,
            last_view_rect: None,
            exporter: files::Exporter::default(),
            inbox: files::Inbox::default(),
            render_state: render_state.cloned(),
            view: None,
            view_error: None,
            mesh_note: None,
            meshes,
            open_path: String::new(),
            screenshot: Arc::new(Mutex::new(None)),
            was_diverged: false,
            context_set: false,
            real_time_factor: 0.0,
            frame_rate_hz: 0.0,
        };
        app.load(sim);
        app
    }

    /// The app with the shell's robot source (the picker asks it for the Menagerie robots).
    pub fn with_robots(mut self, provider: Box<dyn robots::RobotProvider>) -> Self {
        self.robot_provider = provider;
        self
    }

    /// The built-in robot the main run is on (`None`: a model file).
    pub fn robot(&self) -> Option<RobotId> {
        robots::robot_of(&self.runs[0].sim.scenario)
    }

    /// A robot delivered earlier, if any.
    pub fn loaded_robot(&self, robot: RobotId) -> Option<&robots::LoadedRobot> {
        self.loaded_robots.get(&robot)
    }

    /// The picker: open `robot`'s default scenario, asking the provider for the robot first unless it is
    /// Baxter (embedded) or already delivered.
    pub fn pick_robot(&mut self, robot: RobotId) {
        self.request_robot(robot, AfterLoad::DefaultScenario);
    }

    /// Does `then` now when `robot` is at hand, else asks the provider and does it on delivery.
    pub fn request_robot(&mut self, robot: RobotId, then: AfterLoad) {
        if robot == RobotId::Baxter || self.loaded_robots.contains_key(&robot) {
            self.pending_robot = None;
            self.after_load(robot, then);
            return;
        }
        self.pending_robot = Some(PendingRobot { robot, then });
        self.message = Some(format!("loading {}…", robots::display_name(robot)));
        self.ask_provider(robot);
        // a provider that answers at once (tests, a cache) is taken now
        self.receive_robots();
    }

    /// Asks the provider for `robot`; the answer arrives in [`Self::robot_inbox`].
    fn ask_provider(&self, robot: RobotId) {
        let delivery = robots::RobotDelivery::new(robot, self.robot_inbox.clone(), self.ctx.clone());
        self.robot_provider.request(robot, delivery);
    }

    /// Keeps a delivered robot (a later delivery of the same robot replaces it).
    fn store_robot(&mut self, loaded: robots::LoadedRobot) {
        self.loaded_robots.insert(loaded.robot, loaded);
    }

    /// Takes what the provider delivered: stores the models, carries out the pending request, reports errors
    /// (the current run goes on).
    pub fn receive_robots(&mut self) {
        for (robot, result) in self.robot_inbox.take() {
            let pending = self.pending_robot.as_ref().is_some_and(|p| p.robot == robot);
            match result {
                Ok(loaded) => {
                    self.store_robot(loaded);
                    if pending && let Some(p) = self.pending_robot.take() {
                        self.message = None;
                        self.after_load(robot, p.then);
                    }
                }
                Err(e) => {
                    if pending {
                        self.pending_robot = None;
                    }
                    self.message = Some(format!("{} not loaded: {e}", robots::display_name(robot)));
                }
            }
        }
    }

    fn after_load(&mut self, robot: RobotId, then: AfterLoad) {
        let name = match then {
            AfterLoad::Fragment(f) => {
                let problems = self.apply_fragment(&f);
                if !problems.is_empty() {
                    self.message = Some(format!("URL: {}", problems.join("; ")));
                }
                return;
            }
            AfterLoad::File(file) => {
                self.open_incoming(file);
                return;
            }
            AfterLoad::Scenario(name) => name,
            AfterLoad::DefaultScenario => match robots::default_scenario(robot) {
                Some(name) => name,
                None => {
                    self.message = Some(format!(
                        "{} is loaded, but has no preset scenario yet: open a scenario file with model = \"{robot}\"",
                        robots::display_name(robot)
                    ));
                    return;
                }
            },
        };
        if let Err(e) = self.open_preset(&name) {
            self.message = Some(e);
        }
    }

    /// The simulation of a preset (Baxter's or a built-in robot's), if its robot is at hand: `Ok(None)` when it
    /// must be asked for first.
    pub fn preset_simulation(&self, name: &str) -> Result<Option<Simulation>, String> {
        let scenario = crate::scenario::Scenario::preset(name).ok_or_else(|| format!("`{name}`: no such preset"))?;
        let file = format!("assets/scenarios/{}.toml", scenario.name);
        match robots::robot_of(&scenario) {
            Some(RobotId::Baxter) => Simulation::preset(name)
                .map(Some)
                .ok_or_else(|| format!("{name}: the preset does not load")),
            Some(robot) => match self.loaded_robots.get(&robot) {
                Some(loaded) => Simulation::with_model(scenario, &file, loaded.model.clone())
                    .map(Some)
                    .map_err(|e| e.to_string()),
                None => Ok(None),
            },
            None => Err(format!(
                "{name}: model = \"{}\" is not a built-in robot",
                scenario.model
            )),
        }
    }

    /// Opens a preset, asking for its robot first when it is not at hand (then it opens on delivery).
    pub fn open_preset(&mut self, name: &str) -> Result<(), String> {
        match self.preset_simulation(name)? {
            Some(sim) => {
                self.load(sim);
                Ok(())
            }
            None => {
                let robot = crate::scenario::Scenario::preset(name)
                    .as_ref()
                    .and_then(robots::robot_of)
                    .ok_or_else(|| format!("`{name}`: no robot"))?;
                self.request_robot(robot, AfterLoad::Scenario(name.to_string()));
                Ok(())
            }
        }
    }

    /// Replace the main simulation (a new scenario): rebuild the view for its model.
    pub fn load(&mut self, sim: Simulation) {
        let was_baxter = self.runs.first().is_some_and(|r| r.sim.scenario.model == "baxter");
        self.scenario_choice = sim.scenario.name.clone();
        self.arm_ui = sim
            .arms
            .iter()
            .map(|arm| {
                let g = &arm.controller.gains;
                let d3 = |m: &nalgebra::Matrix3<f64>| nalgebra::DMatrix::from_fn(3, 3, |i, j| m[(i, j)]);
                let mut ui = controls::ArmUi::default();
                ui.per_axis[TermKind::Joint] =
                    !controls::is_scalar(&g.joint.stiffness) || !controls::is_scalar(&g.joint.damping);
                ui.per_axis[TermKind::Position] =
                    !controls::is_scalar(&d3(&g.position.stiffness)) || !controls::is_scalar(&d3(&g.position.damping));
                ui.per_axis[TermKind::OperationalSpace] =
                    !controls::is_scalar(&d3(&g.osc.stiffness)) || !controls::is_scalar(&d3(&g.osc.damping));
                ui
            })
            .collect();
        self.selected_arm = 0;
        self.gizmos = vec![TranslateGizmo::default(); sim.arms.len()];
        self.rotate_gizmo = gizmo::RotateGizmo::default();
        self.perturb = None;
        self.view = None;
        self.view_error = None;
        // a built-in robot's meshes came with it; Baxter's and a model file's from the shell's loader
        let robot_meshes = robots::robot_of(&sim.scenario)
            .and_then(|r| self.loaded_robots.get(&r))
            .map(|l| l.meshes.as_deref())
            .or_else(|| {
                self.user_robot
                    .as_ref()
                    .filter(|(label, _)| *label == sim.scenario.model)
                    .map(|(_, m)| m.as_deref())
            });
        let loaded_meshes = match robot_meshes {
            // a delivered robot's meshes were resolved with it; without them the view's label says so
            Some(_) => {
                self.mesh_note = None;
                None
            }
            None => {
                let drawn = crate::meshes::draw_meshes_for(&sim.engine.model, OWN_FILES, self.baxter_meshes());
                self.mesh_note = drawn.meshes.is_none().then(|| drawn.source.to_string());
                drawn.meshes
            }
        };
        let meshes = robot_meshes.unwrap_or(loaded_meshes.as_deref());
        if let Some(rs) = &self.render_state {
            match viewport::SceneView::new(rs, &sim.engine.model, meshes) {
                Ok(v) => self.view = Some(v),
                Err(e) => self.view_error = Some(format!("3-D view unavailable: {e}")),
            }
        } else {
            self.view_error = Some("3-D view unavailable: no wgpu render state".into());
        }
        // the camera: Baxter's presets on Baxter (kept while its scenarios change), else framing the model
        if sim.scenario.model == "baxter" {
            self.framing_points = None;
            self.frame_pending = false;
            if !was_baxter {
                self.camera = OrbitCamera::preset(CameraPreset::Default);
            }
        } else {
            self.framing_points = Some(crate::render::scene::DrawList::model_points(
                &sim.engine.model,
                &sim.engine.data,
                meshes,
            ));
            self.frame_pending = true;
        }
        // a new scenario: no ghost (it compared settings of the old one)
        self.runs.clear();
        self.runs.push(SimSlot::new(sim));
        self.was_diverged = false;
    }

    /// The shell's Baxter meshes, or none ([`NO_BAXTER_MESHES`]).
    fn baxter_meshes(&self) -> &dyn crate::meshes::BaxterMeshes {
        self.meshes.as_deref().unwrap_or(&NO_BAXTER_MESHES)
    }

    /// Whether the 3-D view draws the collision primitives because meshes are missing ([`Self::mesh_note`] says
    /// which); `None` without a view.
    pub fn primitives_drawn(&self) -> Option<bool> {
        self.view.as_ref().map(|v| v.primitive_fallback())
    }

    pub fn main_sim(&self) -> &Simulation {
        &self.runs[0].sim
    }

    /// The comparison run, if any.
    pub fn ghost_sim(&self) -> Option<&Simulation> {
        self.runs.get(1).map(|g| &g.sim)
    }

    /// Starts a ghost: a copy of the main run as it is now (state, gains, terms, targets), stepping beside it;
    /// what is changed afterwards changes the main run only, so the two show what the change does. Replaces an
    /// earlier ghost.
    pub fn start_ghost(&mut self) {
        let mut ghost = SimSlot::new(self.runs[0].sim.clone());
        ghost.history = self.runs[0].history.clone();
        self.runs.truncate(1);
        self.runs.push(ghost);
    }

    pub fn remove_ghost(&mut self) {
        self.runs.truncate(1);
    }

    /// Back to the scenario's start: the main run as loaded; a ghost from the same start, keeping its settings.
    pub fn reset(&mut self) {
        let (main, ghosts) = self.runs.split_at_mut(1);
        main[0].reset();
        for ghost in ghosts {
            let mut sim = main[0].initial.clone();
            copy_settings(&ghost.sim, &mut sim);
            *ghost = SimSlot::new(sim);
        }
        self.gizmos = vec![TranslateGizmo::default(); self.runs[0].sim.arms.len()];
        self.rotate_gizmo = gizmo::RotateGizmo::default();
        self.perturb = None;
        self.was_diverged = false;
        self.message = None;
    }

    /// Advance every run by the steps this frame's wall time asks for.
    pub fn advance(&mut self, frame_dt_s: f64) {
        let h = self.runs[0].sim.engine.model.opt.timestep_s;
        let steps = self.clock.steps_for_frame(frame_dt_s, h);
        let t_before = self.runs[0].sim.time();
        for run in &mut self.runs {
            run.advance(steps);
        }
        if frame_dt_s > 0.0 && frame_dt_s.is_finite() {
            let factor = (self.runs[0].sim.time() - t_before) / frame_dt_s;
            let a = (frame_dt_s / 1.0).min(1.0);
            self.real_time_factor += a * (factor - self.real_time_factor);
            // (seeded by the first frame, so the display does not start from 0)
            let rate = 1.0 / frame_dt_s;
            self.frame_rate_hz = if self.frame_rate_hz > 0.0 {
                self.frame_rate_hz + a * (rate - self.frame_rate_hz)
            } else {
                rate
            };
        }
        if self.show_formulas && self.runs[0].sim.divergence.is_none() {
            // the panel reads one state: the controllers at the current time (idempotent, no integration)
            self.runs[0].sim.control();
        }
        let diverged = self.runs[0].sim.divergence.is_some();
        if diverged && !self.was_diverged {
            self.clock.paused = true;
        }
        self.was_diverged = diverged;
    }

    /// Once per frame: keys and stepping. egui may run the UI more than once in a frame (a discarded first
    /// pass while layouts settle); this runs only in the first pass, so a frame never steps or toggles twice.
    pub fn logic(&mut self, ctx: &egui::Context) {
        if ctx.current_pass_index() > 0 {
            return;
        }
        if !self.context_set {
            setup_context(ctx);
            self.context_set = true;
        }
        if self.ctx.is_none() {
            self.ctx = Some(ctx.clone());
        }
        self.receive_robots();
        if !ctx.egui_wants_keyboard_input() {
            let (space, right, back) = ctx.input(|i| {
                (
                    i.key_pressed(egui::Key::Space),
                    i.key_pressed(egui::Key::ArrowRight),
                    i.key_pressed(egui::Key::Backspace),
                )
            });
            if space {
                self.clock.toggle_pause();
            }
            if right {
                self.clock.single_step();
            }
            if back {
                self.reset();
            }
        }
        // scenario files dropped on the window or uploaded: the last one that loads wins
        for file in ctx.input_mut(|i| std::mem::take(&mut i.raw.dropped_files)) {
            files::receive_dropped(file, &self.inbox, ctx);
        }
        for file in self.inbox.take() {
            self.open_incoming(file);
        }
        for robot in self.inbox.take_robots() {
            self.open_robot(robot);
        }
        // the measured frame time while repainting continuously; a prediction after an idle gap (paused)
        let dt = ctx.input(|i| i.stable_dt) as f64;
        self.advance(dt);
        self.save_pending_screenshot();
    }

    /// One frame of the whole UI: [`Self::logic`], then the panels.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.logic(&ctx);

        egui::Panel::left("controls")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_panel(ui));
            });
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(240.0)
            .show(ui, |ui| {
                let run = &self.runs[0];
                let ghost = self.runs.get(1).map(|g| &g.history);
                plots::plots(
                    ui,
                    &mut self.plot_state,
                    &run.sim,
                    &run.history,
                    ghost,
                    self.selected_arm,
                );
            });
        if self.show_formulas
            && let Some(arm) = (self.selected_arm < self.runs[0].sim.arms.len()).then_some(self.selected_arm)
        {
            let formulas = formula::arm_formulas(&self.runs[0].sim, crate::simulation::ArmId(arm));
            egui::Panel::right("formulas")
                .resizable(true)
                .default_size(360.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| formula::formula_panel_ui(ui, &formulas));
                });
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_panel(ui));
        if !self.clock.paused {
            ctx.request_repaint();
        }
    }

    fn controls_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Impedance Lab");
        if let Some(robot) = robot_picker_ui(ui, self.robot(), self.pending_robot.as_ref().map(|p| p.robot)) {
            self.pick_robot(robot);
        }
        if let Some(p) = &self.pending_robot {
            ui.colored_label(
                egui::Color32::LIGHT_YELLOW,
                format!("loading {}… (the current run goes on)", robots::display_name(p.robot)),
            );
        }
        ui.horizontal(|ui| {
            let mut choice = self.scenario_choice.clone();
            let robot = self.robot();
            egui::ComboBox::from_label("scenario")
                .selected_text(choice.clone())
                .show_ui(ui, |ui| {
                    for name in robot.map(robots::presets_of).unwrap_or_default() {
                        ui.selectable_value(&mut choice, name.clone(), name);
                    }
                });
            if choice != self.scenario_choice {
                self.scenario_choice = choice.clone();
                if let Err(e) = self.open_preset(&choice) {
                    self.message = Some(e);
                    self.scenario_choice = self.runs[0].sim.scenario.name.clone();
                }
            }
        });
        #[cfg(not(target_arch = "wasm32"))]
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.open_path).hint_text("scenario.toml"));
            if ui.button("Open file").clicked() {
                if self.open_path.trim().is_empty() {
                    self.message = Some("Open file: type a scenario's (or a robot's .xml/.zip) path first".into());
                } else {
                    let path = std::path::Path::new(self.open_path.trim());
                    if files::is_robot_file(self.open_path.trim()) {
                        self.open_robot(files::IncomingRobot::read(path));
                    } else {
                        self.open_incoming(files::Incoming::read(path));
                    }
                }
            }
        });
        #[cfg(target_arch = "wasm32")]
        ui.horizontal(|ui| {
            if ui.button("Upload scenario…").clicked()
                && let Err(e) = files::pick_scenario(self.inbox.clone(), ui.ctx().clone())
            {
                self.message = Some(format!("upload: {e}"));
            }
        });
        // a robot (its MJCF, or its folder as a .zip) opens under a generated playground: `open_robot`
        #[cfg(not(target_arch = "wasm32"))]
        ui.weak("or drop a scenario .toml or a robot .xml/.zip");
        #[cfg(target_arch = "wasm32")]
        ui.weak("or drop a scenario .toml, or a robot: its folder, its files, a .zip or an .xml");
        #[cfg(target_arch = "wasm32")]
        ui.horizontal(|ui| {
            if ui.button("Load robot folder…").clicked()
                && let Err(e) = files::pick_robot_folder(self.inbox.clone(), ui.ctx().clone())
            {
                self.message = Some(format!("load robot: {e}"));
            }
            if ui.button("Load robot .zip/files…").clicked()
                && let Err(e) = files::pick_robot_files(self.inbox.clone(), ui.ctx().clone())
            {
                self.message = Some(format!("load robot: {e}"));
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Reset").clicked() {
                self.reset();
            }
            let label = if self.clock.paused { "Play" } else { "Pause" };
            if ui.button(label).clicked() {
                self.clock.toggle_pause();
            }
            if ui.button("Step").clicked() {
                self.clock.single_step();
            }
        });
        let mut speed = self.clock.speed;
        if ui
            .add(
                egui::Slider::new(&mut speed, clock::MIN_SPEED..=clock::MAX_SPEED)
                    .logarithmic(true)
                    .prefix("×")
                    .text("speed"),
            )
            .changed()
        {
            self.clock.set_speed(speed);
        }
        ui.label(format!(
            "t = {:.3} s{}",
            self.runs[0].sim.time(),
            if self.clock.paused {
                " (paused)".to_string()
            } else {
                format!(
                    ", ×{:.2} real time, {:.0} fps",
                    self.real_time_factor, self.frame_rate_hz
                )
            }
        ));
        self.ghost_controls(ui);
        ui.label("keys: Space pause, Right arrow step, Backspace reset");
        ui.label("view: drag orbit, right/middle-drag pan, wheel zoom, Ctrl+drag pull a link");
        ui.separator();
        let names: Vec<String> = self.runs[0].sim.arms.iter().map(|a| a.name().to_string()).collect();
        ui.horizontal(|ui| {
            ui.label("gizmo arm");
            for (i, n) in names.iter().enumerate() {
                ui.radio_value(&mut self.selected_arm, i, n.as_str());
            }
        });
        ui.checkbox(&mut self.resume_on_release, "resume trajectory on release");
        ui.checkbox(&mut self.show_formulas, "formula panel")
            .on_hover_text("each term's equation with the selected arm's numbers now (right side)");
        self.probe_panel(ui);
        if let Some(arm) = self.runs[0].sim.arms.get_mut(self.selected_arm)
            && arm.point_override.is_some()
            && ui.button("release held target").clicked()
        {
            arm.point_override = None;
        }
        for (i, name) in names.iter().enumerate() {
            ui.separator();
            ui.strong(format!("{name} arm"));
            controls::arm_controls(ui, &mut self.runs[0].sim, i, &mut self.arm_ui[i], &mut self.message);
        }
        ui.separator();
        ui.horizontal(|ui| {
            if ui.button("Export CSV").clicked() {
                self.message = Some(self.export_csv());
            }
            if ui.button("Screenshot PNG").clicked() {
                let slot = self.screenshot.clone();
                ui.ctx().request_screenshot(move |image| {
                    if let Ok(mut s) = slot.lock() {
                        *s = Some(image);
                    }
                });
            }
        });
        if let Some(m) = &self.message {
            ui.label(m.as_str());
        }
    }

    /// The probe's controls and, while it pushes, its readout.
    fn probe_panel(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        let run = &self.runs[0];
        let arm = run.probe.as_ref().map_or(self.selected_arm, |p| p.arm.0);
        let Some(name) = run.sim.arms.get(arm).map(|a| a.name().to_string()) else {
            return;
        };
        if let Some(intent) = probe::probe_ui(ui, &mut self.probe_settings, run.probe.is_some(), &name) {
            self.apply_probe(intent);
        }
        let run = &self.runs[0];
        if let Some(r) = run.probe.as_ref().and_then(|p| p.readout(&run.sim)) {
            for line in probe::readout_lines(&r) {
                ui.label(egui::RichText::new(line).small());
            }
        }
    }

    /// Start, restart or stop the probe on the main run (the selected arm, or the arm it already pushes).
    pub fn apply_probe(&mut self, intent: probe::ProbeIntent) {
        match intent {
            probe::ProbeIntent::Start(settings) => {
                // a running probe keeps its arm and its reference (probe.rs module docs)
                let arm = self.runs[0]
                    .probe
                    .as_ref()
                    .map_or(crate::simulation::ArmId(self.selected_arm), |p| p.arm);
                self.set_probe(Some(arm), settings);
            }
            probe::ProbeIntent::Stop => self.set_probe(None, self.probe_settings),
        }
    }

    /// The main run's probe: on `arm` with `settings` — retuned when it already pushes that arm (same
    /// reference), else started now — or, with no arm, none. The settings become the panel's.
    pub(crate) fn set_probe(&mut self, arm: Option<crate::simulation::ArmId>, settings: probe::ProbeSettings) {
        self.probe_settings = settings;
        let run = &mut self.runs[0];
        run.probe = match (arm, run.probe.take()) {
            (Some(arm), Some(p)) if p.arm == arm => p.retune(&mut run.sim, settings),
            (Some(arm), _) => probe::ProbeRun::start(&mut run.sim, arm, settings),
            (None, _) => None,
        };
        if run.probe.is_none() {
            run.sim.external_wrench = None;
        }
    }

    /// The probe's arrow at its hand, along its force; dragging the tip (in the plane through the hand facing
    /// the camera) aims it. Returns whether it took the pointer.
    fn probe_arrow(&mut self, ui: &egui::Ui, rect: egui::Rect, proj: &Projection, painter: &egui::Painter) -> bool {
        let Some(run_probe) = &self.runs[0].probe else {
            self.probe_aiming = false;
            return false;
        };
        let sim = &self.runs[0].sim;
        let Some(arm) = sim.arms.get(run_probe.arm.0) else {
            return false;
        };
        let hand = sim.engine.data.site_xpos[arm.controller.arm.site];
        let u = self.probe_settings.direction_world;
        let length = 1.5 * TranslateGizmo::handle_length_m(&self.camera);
        let (Some(a), Some(b)) = (proj.to_screen(&hand), proj.to_screen(&(hand + u * length))) else {
            return false;
        };
        let (pos, pressed, down) = ui.input(|i| {
            (
                i.pointer
                    .latest_pos()
                    .filter(|p| rect.contains(*p) || self.probe_aiming),
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
            )
        });
        let hot = pos.is_some_and(|p| p.distance(b) < probe::HANDLE_RADIUS_PX + 4.0);
        if pressed && hot {
            self.probe_aiming = true;
        }
        let mut busy = self.probe_aiming;
        if self.probe_aiming {
            if !down {
                self.probe_aiming = false;
            } else if let Some(p) = pos {
                let (o, d) = proj.ray(p);
                let normal = self.camera.eye_direction().cast::<f64>();
                if let Some(tip) = gizmo::ray_plane(&o, &d, &hand, &normal)
                    && let Some(aim) = (tip - hand).try_normalize(1e-9)
                    && (aim - u).norm() > 1e-6
                {
                    let mut settings = self.probe_settings;
                    settings.direction_world = aim;
                    self.apply_probe(probe::ProbeIntent::Start(settings));
                }
            }
            busy = true;
        }
        probe::paint_arrow(painter, a, b, hot || self.probe_aiming);
        busy
    }

    /// "Ghost from here" / "Remove ghost", and how far the two end-effectors are apart.
    fn ghost_controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| match self.runs.len() {
            1 => {
                if ui
                    .button("Ghost from here")
                    .on_hover_text(
                        "copy the run as it is now into a translucent ghost that keeps these settings; \
                         then change gains or terms and compare (plots: dashed)",
                    )
                    .clicked()
                {
                    self.start_ghost();
                }
            }
            _ => {
                if ui.button("Remove ghost").clicked() {
                    self.remove_ghost();
                    return;
                }
                let (main, ghost) = (&self.runs[0].sim, &self.runs[1].sim);
                if let (Some(a), Some(b)) = (main.arms.get(self.selected_arm), ghost.arms.get(self.selected_arm)) {
                    let gap_mm = 1e3 * (a.controller.diagnostics.p - b.controller.diagnostics.p).norm();
                    if gap_mm.is_finite() {
                        ui.label(format!("{} hand vs ghost: {:.1} mm", a.name(), Num(gap_mm)));
                    }
                }
            }
        });
    }

    /// Loads a scenario file that arrived (opened by path, dropped, uploaded); what went wrong, naming the file
    /// and the line or field, goes to the message line and the current run continues.
    /// A user's robot ("Load robot…"): its model loaded, its meshes drawn where they parse (else primitives), and
    /// a generated playground on its arms ([`crate::scenario::playground`]); the status line says what was found.
    pub fn open_robot(&mut self, robot: files::IncomingRobot) {
        match user_robot_simulation(robot, self.baxter_meshes()) {
            Ok((sim, meshes, note)) => {
                self.user_robot = Some((sim.scenario.model.clone(), meshes));
                self.load(sim);
                self.message = Some(note);
            }
            Err(e) => self.message = Some(e),
        }
    }

    pub fn open_incoming(&mut self, file: files::Incoming) {
        // a scenario on a built-in robot that is not at hand: ask for it, open the file on delivery
        let robot = file
            .text
            .as_deref()
            .ok()
            .and_then(|t| crate::scenario::Scenario::from_toml(t, &file.name).ok())
            .as_ref()
            .and_then(robots::robot_of)
            .filter(|r| *r != RobotId::Baxter && !self.loaded_robots.contains_key(r));
        if let Some(robot) = robot {
            self.request_robot(robot, AfterLoad::File(file));
            return;
        }
        match simulation_from_file(&file, &self.loaded_robots) {
            Ok(sim) => {
                // what the file's checks accepted with a warning (a joint started outside its range) is said too
                let warnings: Vec<String> = sim.warnings.iter().map(|w| w.to_string()).collect();
                self.load(sim);
                self.message = Some(if warnings.is_empty() {
                    format!("opened {}", file.name)
                } else {
                    format!("opened {}; {}", file.name, warnings.join("; "))
                });
            }
            Err(e) => self.message = Some(e),
        }
    }

    /// Exports' file names: the scenario and the simulated time, e.g. `impedance-lab-fig3-t1.250.csv`.
    fn export_name(&self, extension: &str) -> String {
        let sim = &self.runs[0].sim;
        format!("impedance-lab-{}-t{:.3}.{extension}", sim.scenario.name, sim.time())
    }

    /// The recorded window as `trajectory.csv`-style CSV (a file in the export directory on the desktop, a
    /// download in the browser); returns the status line.
    pub fn export_csv(&self) -> String {
        let run = &self.runs[0];
        let mut bytes = Vec::new();
        if let Err(e) = run.history.write_csv(&mut bytes) {
            return format!("CSV: {e}");
        }
        let name = self.export_name("csv");
        match self.exporter.save(&name, "text/csv", &bytes) {
            Ok(status) => format!("CSV ({} rows) {status}", run.history.len()),
            Err(e) => format!("CSV: {e}"),
        }
    }

    fn save_pending_screenshot(&mut self) {
        let image = self.screenshot.lock().ok().and_then(|mut s| s.take());
        if let Some(image) = image {
            let name = self.export_name("png");
            self.message = Some(match self.exporter.save_png(&name, &image) {
                Ok(status) => format!("screenshot {status}"),
                Err(e) => format!("screenshot: {e}"),
            });
        }
    }

    fn view_panel(&mut self, ui: &mut egui::Ui) {
        let rect = ui.max_rect();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.last_view_rect = Some(rect);
        if self.frame_pending {
            self.frame_pending = false;
            self.camera = self.preset_camera(CameraPreset::Default, rect);
        }
        let ppp = ui.ctx().pixels_per_point();
        let size_px = (
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        );
        self.runs[0].overlays.ellipsoids = ellipsoids::shown_kinds(&self.ellipsoids);
        for run in &mut self.runs {
            run.overlays.prepare(&mut run.sim);
        }
        if let (Some(view), Some(rs)) = (&mut self.view, &self.render_state) {
            let (main, ghosts) = self.runs.split_at_mut(1);
            let run = &mut main[0];
            let overlays = run.overlays.build(&run.sim, &self.camera, size_px.1 as f32);
            let shown = viewport::Shown {
                model: &run.sim.engine.model,
                data: &run.sim.engine.data,
                ghost: ghosts.first().map(|g| &g.sim.engine.data),
            };
            view.render(rs, shown, &self.camera, size_px, overlays);
        }
        let painter = ui.painter_at(rect);
        match self.view.as_ref().and_then(|v| v.texture()) {
            Some(id) => {
                painter.image(
                    id,
                    rect,
                    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                    egui::Color32::WHITE,
                );
            }
            None => {
                painter.rect_filled(rect, 0.0, egui::Color32::from_gray(40));
            }
        }

        // the gizmos: a translate gizmo on every arm's target p0 (a drag selects that arm), rotating R_d on the
        // selected arm with an orientation term; then the camera with what the gizmos did not take
        let mut gizmo_busy = self.perturb_link(ui, rect, &painter);
        if !gizmo_busy && let Some(proj) = Projection::new(&self.camera, rect) {
            gizmo_busy |= self.probe_arrow(ui, rect, &proj, &painter);
            if !gizmo_busy {
                gizmo_busy |= self.arm_gizmos(ui, rect, &proj, &painter);
            }
        }
        if !gizmo_busy {
            let delta = response.drag_delta();
            if response.dragged_by(egui::PointerButton::Primary) {
                self.camera.orbit(-delta.x * 0.01, delta.y * 0.01);
            } else if response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
            {
                let h = rect.height().max(1.0);
                self.camera.pan(-delta.x / h, delta.y / h);
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom((-scroll * 0.002).exp());
            }
        }

        // overlays: camera presets, notes, the divergence banner
        let top = egui::Rect::from_min_size(rect.min + egui::vec2(8.0, 8.0), egui::vec2(rect.width() - 16.0, 200.0));
        let mut overlay = ui.new_child(egui::UiBuilder::new().max_rect(top));
        overlay.horizontal(|ui| {
            ui.label("camera");
            for preset in CameraPreset::ALL {
                if ui.button(preset.name()).clicked() {
                    self.camera = self.preset_camera(preset, rect);
                }
            }
            ui.separator();
            ui.checkbox(&mut self.runs[0].overlays.enabled, "overlays")
                .on_hover_text("target p0, actual point, spring, R_c / R_d frames, path ahead, trail");
            if let Some(view) = &mut self.view {
                ui.checkbox(&mut view.tint_limits, "limit tint")
                    .on_hover_text("links turn violet as their joint nears a limit");
            }
        });
        overlay.horizontal(|ui| ellipsoids::switches_ui(ui, &mut self.ellipsoids));
        self.ellipsoid_legend(ui, rect);
        if let Some(e) = &self.view_error {
            overlay.colored_label(egui::Color32::YELLOW, e.as_str());
        } else if self.view.as_ref().is_some_and(|v| v.primitive_fallback()) {
            let why = self
                .mesh_note
                .as_deref()
                .unwrap_or("no meshes: drawing collision primitives");
            overlay.label(egui::RichText::new(why).color(egui::Color32::LIGHT_YELLOW));
        }
        if let Some(d) = &self.runs[0].sim.divergence {
            egui::Frame::new()
                .fill(egui::Color32::from_rgb(170, 20, 20))
                .inner_margin(6.0)
                .show(&mut overlay, |ui| {
                    ui.colored_label(
                        egui::Color32::WHITE,
                        format!("Diverged at t = {:.3} s: {d}. Press Reset (Backspace).", Num(d.time_s)),
                    );
                });
        }
        if ui.input(|i| !i.raw.hovered_files.is_empty()) {
            egui::Frame::new()
                .fill(egui::Color32::from_rgba_unmultiplied(20, 60, 120, 220))
                .inner_margin(6.0)
                .show(&mut overlay, |ui| {
                    ui.colored_label(
                        egui::Color32::WHITE,
                        "Drop a scenario .toml, or a robot (.xml, .zip, its folder or files), to open it",
                    );
                });
        }
    }
}

impl ImpedanceLabApp {
    /// The ellipsoids' legend at the view's bottom left, while some are shown (and the overlays are on).
    fn ellipsoid_legend(&self, ui: &egui::Ui, rect: egui::Rect) {
        let run = &self.runs[0];
        let kinds = &run.overlays.ellipsoids;
        if kinds.is_empty() || !run.overlays.enabled || self.view.is_none() {
            return;
        }
        let lines = ellipsoids::legend_lines(&run.sim, &run.overlays.ellipsoid_readout, kinds);
        egui::Area::new(egui::Id::unique("ellipsoid legend"))
            .pivot(egui::Align2::LEFT_BOTTOM)
            .fixed_pos(rect.left_bottom() + egui::vec2(8.0, -8.0))
            .constrain_to(rect)
            .show(ui.ctx(), |ui| ellipsoids::legend_ui(ui, &lines));
    }

    /// A camera preset's direction: Baxter's own view, or framing the loaded model in `rect`.
    fn preset_camera(&self, preset: CameraPreset, rect: egui::Rect) -> OrbitCamera {
        match &self.framing_points {
            Some(points) => OrbitCamera::framing(points, preset, rect.width() / rect.height().max(1.0)),
            None => OrbitCamera::preset(preset),
        }
    }

    /// Every arm's translate gizmo (the one dragged, then the selected arm's, then the others take the pointer
    /// in that order) and the selected arm's rotate gizmo; returns whether they took the pointer.
    fn arm_gizmos(&mut self, ui: &egui::Ui, rect: egui::Rect, proj: &Projection, painter: &egui::Painter) -> bool {
        let arms = &mut self.runs[0].sim.arms;
        self.gizmos.resize_with(arms.len(), TranslateGizmo::default);
        let length = TranslateGizmo::handle_length_m(&self.camera);
        let dragging = self.gizmos.iter().any(|g| g.is_dragging()) || self.rotate_gizmo.is_dragging();
        let input = ui.input(|i| PointerInput {
            pos: i.pointer.latest_pos().filter(|p| rect.contains(*p) || dragging),
            pressed: i.pointer.primary_pressed(),
            down: i.pointer.primary_down(),
        });
        let finite = |p: &nalgebra::Vector3<f64>| p.iter().all(|x| x.is_finite());
        let mut order: Vec<usize> = (0..arms.len()).collect();
        order.sort_by_key(|&i| (!self.gizmos[i].is_dragging(), i != self.selected_arm));
        let mut busy = false;
        // the pointer is taken by the first gizmo that is dragged or hovered
        let mut taken = self.rotate_gizmo.is_dragging();
        let mut hot = vec![None; arms.len()];
        for i in order {
            let arm = &mut arms[i];
            if !arm.has_point_target() || !finite(&arm.p0.p) || (taken && !self.gizmos[i].is_dragging()) {
                continue;
            }
            let out = self.gizmos[i].update(proj, &arm.p0.p, length, input);
            if let Some(p) = out.p_world {
                let held = PointSample::at_rest(p);
                arm.point_override = Some(held);
                arm.p0 = held;
            }
            if out.released && self.resume_on_release {
                arm.point_override = None;
            }
            if out.dragging {
                self.selected_arm = i;
            }
            busy |= out.dragging || out.released;
            taken |= out.dragging || out.released || out.hot_axis.is_some();
            hot[i] = out.hot_axis;
        }
        if let Some(arm) = arms.get_mut(self.selected_arm) {
            let center = if arm.has_point_target() {
                arm.p0.p
            } else {
                arm.controller.diagnostics.p
            };
            if finite(&center) && arm.has(TermKind::Orientation) {
                let radius = gizmo::RING_FACTOR * length;
                let mut ring_hot = None;
                if !self.gizmos.iter().any(|g| g.is_dragging()) && (!taken || self.rotate_gizmo.is_dragging()) {
                    let out = self.rotate_gizmo.update(proj, &center, &arm.r_d, radius, input);
                    if let Some(r) = out.r_world {
                        arm.r_d = r;
                    }
                    busy |= out.dragging || out.released;
                    ring_hot = out.hot_axis;
                }
                gizmo::RotateGizmo::paint(painter, proj, &center, radius, ring_hot);
            }
        }
        for (arm, hot) in arms.iter().zip(hot) {
            if arm.has_point_target() && finite(&arm.p0.p) {
                TranslateGizmo::paint(painter, proj, &arm.p0.p, length, hot);
            }
        }
        busy
    }

    /// Ctrl+drag on a link pulls it with a spring-damper ([`crate::simulation::Perturbation`]); returns whether
    /// the pointer is taken by it this frame.
    fn perturb_link(&mut self, ui: &egui::Ui, rect: egui::Rect, painter: &egui::Painter) -> bool {
        let Some(proj) = Projection::new(&self.camera, rect) else {
            return false;
        };
        let (pos, pressed, down, ctrl) = ui.input(|i| {
            // Ctrl as held now, or as the press itself carried it
            let ctrl_press = i.events.iter().any(|e| {
                matches!(e, egui::Event::PointerButton { button: egui::PointerButton::Primary, pressed: true, modifiers, .. } if modifiers.ctrl)
            });
            (
                i.pointer.latest_pos(),
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
                i.modifiers.ctrl || ctrl_press,
            )
        });
        let sim = &mut self.runs[0].sim;
        let (model, data) = (&sim.engine.model, &sim.engine.data);
        if self.perturb.is_none() {
            let Some(pos) = pos.filter(|p| pressed && ctrl && rect.contains(*p)) else {
                return false;
            };
            let picked = model
                .geoms
                .iter()
                .enumerate()
                .filter(|(_, g)| g.body != 0)
                .filter_map(|(i, g)| {
                    let p = data.geom_xpos[i];
                    let d = (proj.to_screen(&p)? - pos).length();
                    (d <= PERTURB_PICK_RADIUS_PT).then_some((g.body, p, d))
                })
                .min_by(|a, b| a.2.total_cmp(&b.2));
            let Some((body, p_world, _)) = picked else { return false };
            self.perturb = Some(PerturbDrag {
                body,
                anchor_body_m: data.xmat[body].transpose() * (p_world - data.xpos[body]),
                plane_point_world_m: p_world,
            });
        }
        let Some(drag) = self.perturb else { return false };
        if !down {
            self.perturb = None;
            sim.perturbation = None;
            return true;
        }
        let normal = self.camera.eye_direction().cast::<f64>();
        let target = pos
            .and_then(|pos| {
                let (o, d) = proj.ray(pos);
                gizmo::ray_plane(&o, &d, &drag.plane_point_world_m, &normal)
            })
            .or(sim.perturbation.map(|p| p.target_world_m))
            .unwrap_or(drag.plane_point_world_m);
        let pert = crate::simulation::Perturbation {
            body: drag.body,
            anchor_body_m: drag.anchor_body_m,
            target_world_m: target,
            stiffness_n_per_m: PERTURB_STIFFNESS_N_PER_M,
            damping_n_s_per_m: PERTURB_DAMPING_N_S_PER_M,
        };
        sim.perturbation = Some(pert);
        let anchor = pert.anchor_world(&sim.engine.data);
        if let (Some(a), Some(t)) = (proj.to_screen(&anchor), proj.to_screen(&target)) {
            let orange = egui::Color32::from_rgb(255, 150, 30);
            painter.line_segment([a, t], egui::Stroke::new(2.0, orange));
            painter.circle_filled(t, 4.0, orange);
        }
        true
    }
}

/// The robot picker: a combo of the built-in robots showing the current one (or the one loading); returns the
/// robot picked this frame, if another.
fn robot_picker_ui(ui: &mut egui::Ui, current: Option<RobotId>, loading: Option<RobotId>) -> Option<RobotId> {
    let shown = loading.or(current);
    let mut choice = shown;
    let text = match (loading, current) {
        (Some(r), _) => format!("{} (loading…)", robots::display_name(r)),
        (None, Some(r)) => robots::display_name(r).to_string(),
        (None, None) => "model file".to_string(),
    };
    egui::ComboBox::from_label("robot")
        .selected_text(text)
        .show_ui(ui, |ui| {
            for robot in RobotId::ALL {
                ui.selectable_value(&mut choice, Some(robot), robots::display_name(robot));
            }
        });
    choice.filter(|c| Some(*c) != shown)
}

/// The app's fonts: egui's Ubuntu Light for all text (monospace included) and egui's icon font. egui's default
/// set adds Hack for monospace, which the app does not use: leaving it out keeps 309 kB out of the browser's
/// `.wasm` (the wasm build has no `default_fonts`). The kittest harness panics on a glyph these fonts lack, so
/// the tests that drive the app check that they cover its text.
pub fn font_definitions() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "Ubuntu-Light".into(),
        Arc::new(egui::FontData::from_static(text_font())),
    );
    // as egui's own definitions tweak it
    let icons = egui::FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(egui::FontTweak {
        scale: 0.90,
        ..Default::default()
    });
    fonts.font_data.insert("egui-icons".into(), Arc::new(icons));
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .insert(family, vec!["Ubuntu-Light".into(), "egui-icons".into()]);
    }
    fonts
}

/// The SHA-256 of the text font, Ubuntu Light as `epaint_default_fonts` 0.37 ships it: the browser checks the copy
/// it fetched against it.
pub const TEXT_FONT_SHA256: &str = "80307b8da7649aa4ee4d484b232140e3ce1ec0ca093073d3c53c8f5a5ced7a70";

/// The text font's bytes (Ubuntu Light, 362 kB): natively embedded from `epaint_default_fonts`; in the browser the
/// copy the shell fetched from the page's origin (`fonts/Ubuntu-Light.ttf`, put there by `web/build.sh`) and
/// installed with [`set_text_font`] before the app starts, so the `.wasm` does not carry it.
#[cfg(not(target_arch = "wasm32"))]
fn text_font() -> &'static [u8] {
    epaint_default_fonts::UBUNTU_LIGHT
}

#[cfg(target_arch = "wasm32")]
static TEXT_FONT: std::sync::OnceLock<&'static [u8]> = std::sync::OnceLock::new();

#[cfg(target_arch = "wasm32")]
fn text_font() -> &'static [u8] {
    TEXT_FONT
        .get()
        .copied()
        .expect("the web shell installs the text font before the app starts")
}

/// Install the fetched text font (browser): its SHA-256 must be [`TEXT_FONT_SHA256`]. Kept for the page's
/// lifetime; a second call keeps the first font.
#[cfg(target_arch = "wasm32")]
pub fn set_text_font(bytes: Vec<u8>) -> Result<(), String> {
    use sha2::{Digest, Sha256};
    let digest: String = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
    if digest != TEXT_FONT_SHA256 {
        return Err(format!(
            "fonts/Ubuntu-Light.ttf: SHA-256 {digest}, expected {TEXT_FONT_SHA256} (rebuild with web/build.sh)"
        ));
    }
    let _ = TEXT_FONT.set(Box::leak(bytes.into_boxed_slice()));
    Ok(())
}

/// What the app needs of its egui context: [`font_definitions`] and the dark theme (the labels drawn over the 3-D
/// view are light on dark; a browser in light mode would make them unreadable). The shells call it at creation
/// so the first frame has the fonts; the app calls it on its first frame in any case.
pub fn setup_context(ctx: &egui::Context) {
    ctx.set_fonts(font_definitions());
    ctx.set_theme(egui::Theme::Dark);
}

/// What makes a run's settings (per arm: the switches, the gains, the trajectories, a held target) copied from
/// one simulation of a scenario onto another of the same scenario.
fn copy_settings(from: &Simulation, onto: &mut Simulation) {
    for (a, b) in from.arms.iter().zip(onto.arms.iter_mut()) {
        b.controller.enabled = a.controller.enabled;
        b.controller.gains = a.controller.gains.clone();
        b.controller.joint_projection = a.controller.joint_projection;
        b.joint_target = a.joint_target.clone();
        b.point_target = a.point_target.clone();
        b.r_d = a.r_d;
        b.point_override = a.point_override;
    }
}

/// The simulation of a scenario file that arrived, or why not (naming the file, and the line or field).
/// A built-in robot's scenario runs on its delivered model (`loaded`).
/// The model of a user's robot, its drawn meshes and a playground on it, with the status line's note.
fn user_robot_simulation(
    robot: files::IncomingRobot,
    baxter: &dyn crate::meshes::BaxterMeshes,
) -> Result<(Simulation, Option<Vec<TriangleMesh>>, String), String> {
    let name = robot.name;
    let source = robot.source?;
    let opts = crate::mjcf::LoadOptions::default();
    let (label, model, meshes, mut notes) = match source {
        #[cfg(not(target_arch = "wasm32"))]
        files::RobotSource::Disk(path) => {
            let model = crate::mjcf::load_file(&path, &opts).map_err(|e| e.to_string())?.model;
            let drawn = crate::meshes::draw_meshes_for(&model, crate::meshes::ModelFiles::Disk, baxter);
            let notes: Vec<String> = drawn.note().into_iter().collect();
            (name, model, drawn.meshes, notes)
        }
        #[cfg(target_arch = "wasm32")]
        files::RobotSource::Disk(_) => return Err(format!("{name}: no files on disk in the browser")),
        files::RobotSource::Memory(set) => {
            let candidates = set.model_candidates();
            let Some(main) = candidates.first() else {
                return Err(format!(
                    "{name}: no MJCF model in it (an .xml file whose root is <mujoco> that no other file includes)"
                ));
            };
            let model = crate::mjcf::load_memory(&set, main, &opts)
                .map_err(|e| e.to_string())?
                .model;
            let drawn = crate::meshes::draw_meshes_for(&model, crate::meshes::ModelFiles::Memory(&set), baxter);
            let mut notes = Vec::new();
            if candidates.len() > 1 {
                notes.push(format!("also models: {}", candidates[1..].join(", ")));
            }
            notes.extend(drawn.note());
            (format!("{name}/{main}"), model, drawn.meshes, notes)
        }
    };
    let scenario = crate::scenario::playground::playground_for(&model, &label).map_err(|e| e.to_string())?;
    let arms: Vec<String> = scenario
        .arms
        .iter()
        .map(|(arm, spec)| format!("{arm} ({} joints)", spec.joints.as_ref().map_or(0, Vec::len)))
        .collect();
    notes.insert(
        0,
        format!("opened {label}: arms {} under a generated playground", arms.join(", ")),
    );
    let sim = Simulation::with_model(scenario, &label, model).map_err(|e| e.to_string())?;
    Ok((sim, meshes, notes.join("; ")))
}

fn simulation_from_file(
    file: &files::Incoming,
    loaded: &BTreeMap<RobotId, robots::LoadedRobot>,
) -> Result<Simulation, String> {
    let text = file.text.as_deref().map_err(|e| e.to_string())?;
    let scenario = crate::scenario::Scenario::from_toml(text, &file.name).map_err(|e| e.to_string())?;
    if let Some(l) = robots::robot_of(&scenario).and_then(|r| loaded.get(&r)) {
        let model = l.model.clone();
        return Simulation::with_model(scenario, &file.name, model).map_err(|e| e.to_string());
    }
    if cfg!(target_arch = "wasm32") && scenario.model != "baxter" {
        return Err(format!(
            "{}: model = \"{}\": the browser has only the embedded Baxter model and the built-in robots (model = \"baxter\", \"panda\", …)",
            file.name, scenario.model
        ));
    }
    let base = file.dir.clone().unwrap_or_else(|| std::path::PathBuf::from("."));
    Simulation::new(scenario, &file.name, &base).map_err(|e| e.to_string())
}

impl eframe::App for ImpedanceLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}
