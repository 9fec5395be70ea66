//! Where the app's robots come from: the shell gives the app a [`RobotProvider`]; picking a robot (the side
//! panel's picker, or `robot=` in the URL fragment) asks it for the robot's model and meshes, and the provider
//! hands the result back through a [`RobotDelivery`] from any thread (a background thread on the desktop, a
//! future in the browser). The app takes what arrived at the start of its next frame ([`RobotInbox::take`]), so a
//! slow download never stops the running simulation.
//!
//! - [`NativeRobots`] (desktop): [`crate::robots::ModelResolver`] (`--robots DIR`, `IMPEDANCE_LAB_ROBOTS`, the
//!   cache, the pinned download unless offline), the MJCF loader and the drawn meshes, on a background thread;
//! - [`Unavailable`]: every request fails with a fixed reason (a shell without robots).
//!
//! Baxter is embedded and never requested: the app builds its presets itself.

use crate::Model;
use crate::meshes::TriangleMesh;
use crate::robots::RobotId;
use crate::scenario::{PRESETS, ROBOT_PRESETS, Scenario};
use std::sync::{Arc, Mutex};

/// A robot's model, ready for [`crate::simulation::Simulation::with_model`], and its meshes as drawn (`None`:
/// the collision primitives are drawn).
#[derive(Clone)]
pub struct LoadedRobot {
    pub robot: RobotId,
    pub model: Model,
    pub meshes: Option<Vec<TriangleMesh>>,
}

/// What arrived from the provider: the robot asked for and its model, or why not.
pub type Arrival = (RobotId, Result<LoadedRobot, String>);

/// The app's side of the deliveries: a list the provider's threads push into and the app drains once per frame.
#[derive(Clone, Default)]
pub struct RobotInbox(Arc<Mutex<Vec<Arrival>>>);

impl RobotInbox {
    /// Everything that arrived since the last call, oldest first.
    pub fn take(&self) -> Vec<Arrival> {
        self.0.lock().map(|mut a| std::mem::take(&mut *a)).unwrap_or_default()
    }
}

/// One request's way back to the app: [`RobotDelivery::deliver`] may be called from any thread, once.
#[derive(Clone)]
pub struct RobotDelivery {
    robot: RobotId,
    inbox: RobotInbox,
    ctx: Option<egui::Context>,
}

impl RobotDelivery {
    pub fn new(robot: RobotId, inbox: RobotInbox, ctx: Option<egui::Context>) -> Self {
        RobotDelivery { robot, inbox, ctx }
    }

    /// The robot this delivery is for.
    pub fn robot(&self) -> RobotId {
        self.robot
    }

    /// Hands the result to the app and asks egui for a frame (the app may be paused and idle).
    pub fn deliver(self, result: Result<LoadedRobot, String>) {
        if let Ok(mut a) = self.inbox.0.lock() {
            a.push((self.robot, result));
        }
        if let Some(ctx) = &self.ctx {
            ctx.request_repaint();
        }
    }
}

/// A shell's source of robots (see the module doc).
pub trait RobotProvider {
    /// Starts getting `robot`'s model; the result goes to `deliver`, now or later, from any thread.
    fn request(&self, robot: RobotId, deliver: RobotDelivery);
}

/// Every request fails with `self.0` (a shell that has no robots yet).
pub struct Unavailable(pub String);

impl RobotProvider for Unavailable {
    fn request(&self, _robot: RobotId, deliver: RobotDelivery) {
        deliver.deliver(Err(self.0.clone()));
    }
}

/// The desktop's robots: found or downloaded by [`crate::robots::ModelResolver`] with `options`, loaded and
/// their meshes read on a background thread.
#[cfg(not(target_arch = "wasm32"))]
#[derive(Debug, Clone, Default)]
pub struct NativeRobots {
    pub options: crate::robots::RobotOptions,
}

#[cfg(not(target_arch = "wasm32"))]
impl RobotProvider for NativeRobots {
    fn request(&self, robot: RobotId, deliver: RobotDelivery) {
        let options = self.options.clone();
        let spawned = std::thread::Builder::new().name(format!("robot-{robot}")).spawn({
            let deliver = deliver.clone();
            move || deliver.deliver(load_robot(robot, &options))
        });
        if let Err(e) = spawned {
            deliver.deliver(Err(format!("{robot}: no thread to load it on ({e})")));
        }
    }
}

/// A built-in robot's model and drawn meshes, as `render --robot` draws it: its `scene.xml` from a
/// [`crate::robots::ModelResolver`] with `options`, the MJCF loader, [`crate::meshes::draw_meshes_for`] from the
/// model's mesh directory (`None` when they do not load: the primitives are drawn). Blocking (it may download);
/// Baxter is embedded and not loaded here.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_robot(robot: RobotId, options: &crate::robots::RobotOptions) -> Result<LoadedRobot, String> {
    load_robot_with(&crate::robots::ModelResolver::new(options.clone()), robot)
}

/// [`load_robot`] through a command's own `resolver`, so a robot it obtained already is not looked for again.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_robot_with(resolver: &crate::robots::ModelResolver, robot: RobotId) -> Result<LoadedRobot, String> {
    if robot == RobotId::Baxter {
        return Err("baxter: embedded, not loaded from a folder".into());
    }
    let path = resolver.robot_scene(robot).map_err(|e| e.to_string())?;
    let model = crate::mjcf::load_file(&path, &crate::mjcf::LoadOptions::default())
        .map_err(|e| format!("{robot}: {}: {e}", path.display()))?
        .model;
    let meshes = crate::meshes::draw_meshes_for(
        &model,
        crate::meshes::ModelFiles::Disk,
        &crate::meshes::NoBaxterMeshes("a Menagerie robot has no Baxter meshes"),
    )
    .meshes;
    Ok(LoadedRobot { robot, model, meshes })
}

/// The presets of `robot`, by name: Baxter's are [`PRESETS`], another robot's the [`ROBOT_PRESETS`] whose `model`
/// names it.
pub fn presets_of(robot: RobotId) -> Vec<String> {
    let name = |file: &str| file.trim_end_matches(".toml").to_string();
    if robot == RobotId::Baxter {
        return PRESETS.iter().map(|(f, _)| name(f)).collect();
    }
    ROBOT_PRESETS
        .iter()
        .filter(|(f, text)| Scenario::from_toml(text, f).is_ok_and(|s| s.model == robot.name()))
        .map(|(f, _)| name(f))
        .collect()
}

/// The scenario a robot opens with when picked: Baxter's [`super::DEFAULT_SCENARIO`], else its
/// `<robot>_playground` preset if there is one.
pub fn default_scenario(robot: RobotId) -> Option<String> {
    if robot == RobotId::Baxter {
        return Some(super::DEFAULT_SCENARIO.to_string());
    }
    let wanted = format!("{}_playground", robot.name());
    presets_of(robot).into_iter().find(|p| *p == wanted)
}

/// The robot a scenario runs on: `model = "baxter"` or a built-in robot's name; `None` for a model file.
pub fn robot_of(scenario: &Scenario) -> Option<RobotId> {
    RobotId::from_name(&scenario.model)
}

/// The picker's label of a robot.
pub fn display_name(robot: RobotId) -> &'static str {
    match robot {
        RobotId::Baxter => "Baxter",
        RobotId::Panda => "Panda",
        RobotId::Iiwa14 => "iiwa 14",
        RobotId::Xarm7 => "xArm7",
        RobotId::Gen3 => "Gen3",
        RobotId::Aloha => "ALOHA",
    }
}
