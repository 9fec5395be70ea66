//! The built-in robots in the browser: `web/build.sh` puts each robot's files (its committed SHA-256 list's
//! MJCFs and meshes, gzip-compressed, `robots/<folder>/<path>.gz`) beside the page, and lists the robots present
//! in `robots/ROBOTS`. Here they are fetched (all requests at once), inflated by the browser's own
//! `DecompressionStream` (no inflater in the `.wasm`) through a size cap, each checked against the committed list
//! ([`crate::meshes::MeshEntry::verify`]), and loaded from memory ([`crate::mjcf::load_memory`]) with the meshes
//! drawn from the same bytes.

use crate::app::robots::{LoadedRobot, RobotDelivery, RobotProvider};
use crate::files::{MemoryFiles, kind_of};
use crate::robots::RobotId;
use crate::sim::Simulator;
use wasm_bindgen::JsValue;

/// Every file of `robot`'s list, fetched, inflated and verified: (list path, bytes), in list order.
pub async fn fetch_robot_files(robot: RobotId) -> Result<Vec<(String, Vec<u8>)>, String> {
    let folder = robot
        .menagerie_folder()
        .ok_or_else(|| format!("{robot} is built into the page"))?;
    let entries = robot.manifest();
    let mut pending = Vec::with_capacity(entries.len());
    for entry in entries {
        let url = format!("robots/{folder}/{}.gz", entry.path);
        // the promise starts the request now; awaiting them in order lets them all run at once; each is held to
        // the cap MemoryFiles holds its kind of file to
        let cap_bytes = kind_of(&entry.path).limit_bytes() as f64;
        let future = fetch_gunzip_owned(url.clone(), cap_bytes);
        pending.push((future, url, entry));
    }
    let mut files = Vec::with_capacity(pending.len());
    for (future, url, entry) in pending {
        let value = future.await.map_err(|e| format!("{url}: {}", super::js_error(e)))?;
        let bytes = js_sys::Uint8Array::new(&value).to_vec();
        entry.verify(&bytes).map_err(|e| e.to_string())?;
        files.push((entry.path, bytes));
    }
    Ok(files)
}

/// [`super::inflate::fetch_gunzip`] as a future that owns its URL and has already started.
fn fetch_gunzip_owned(url: String, max_bytes: f64) -> impl std::future::Future<Output = Result<JsValue, JsValue>> {
    let promise =
        wasm_bindgen_futures::future_to_promise(async move { super::inflate::fetch_gunzip(&url, max_bytes).await });
    wasm_bindgen_futures::JsFuture::from(promise)
}

/// `robot` loaded from the page's copy of its files: [`crate::mjcf::load_memory`] on its `scene.xml`, the meshes
/// drawn from the same bytes ([`crate::meshes::draw_meshes_in`]; `None` when they do not parse: primitives).
pub async fn load_robot(robot: RobotId) -> Result<LoadedRobot, String> {
    let fetched = fetch_robot_files(robot).await.map_err(|e| {
        format!("{robot}: {e} (this page's build may not carry it: web/build.sh copies the robots it finds)")
    })?;
    let mut files = MemoryFiles::new();
    for (path, bytes) in fetched {
        files.insert(&path, bytes).map_err(|e| format!("{robot}: {e}"))?;
    }
    let model = crate::mjcf::load_memory(&files, robot.scene_file(), &crate::mjcf::LoadOptions::default())
        .map_err(|e| format!("{robot}: {e}"))?
        .model;
    let drawn = crate::meshes::draw_meshes_for(
        &model,
        crate::meshes::ModelFiles::Memory(&files),
        &crate::meshes::NoBaxterMeshes("a Menagerie robot has no Baxter meshes"),
    );
    if let Some(note) = drawn.note() {
        log::warn!("{robot}: {note}");
    }
    let meshes = drawn.meshes;
    Ok(LoadedRobot { robot, model, meshes })
}

thread_local! {
    /// `?bench=STEPS`: time each robot once it has loaded.
    static BENCH_STEPS: std::cell::Cell<Option<u64>> = const { std::cell::Cell::new(None) };
    /// The last robot's timings (for `window.__impedanceLab.robotBench`).
    static ROBOT_BENCH: std::cell::RefCell<Option<serde_json::Value>> = const { std::cell::RefCell::new(None) };
}

/// With `Some(steps)` (the page's `?bench`), every robot is timed when it has loaded ([`bench_robot`]).
pub fn set_bench_steps(steps: Option<u64>) {
    BENCH_STEPS.with(|b| b.set(steps));
}

/// The last robot's timings, if `?bench` asked for them.
pub fn robot_bench() -> Option<serde_json::Value> {
    ROBOT_BENCH.with(|b| b.borrow().clone())
}

/// The robot's bare engine and its default scenario's whole step (controllers included), timed as `?bench` times
/// Baxter ([`crate::throughput::time_steps`]), logged and kept for [`robot_bench`]. The engine figure compares
/// with `impedance-lab bench <robot's scene.xml>` natively.
fn bench_robot(loaded: &LoadedRobot, steps: u64) {
    use crate::throughput::{DEFAULT_ROUNDS, WARM_UP_S, time_steps};
    let now = || super::now_ms() / 1000.0;
    let model = loaded.model.clone();
    let engine = time_steps(
        || crate::dynamics::Engine::new(model.clone()),
        |e| e.step(),
        steps,
        DEFAULT_ROUNDS,
        WARM_UP_S,
        now,
    );
    let scenario =
        crate::app::robots::default_scenario(loaded.robot).and_then(|name| crate::scenario::Scenario::preset(&name));
    let full = scenario
        .and_then(|s| crate::simulation::Simulation::with_model(s, "bench", loaded.model.clone()).ok())
        .map(|sim| time_steps(|| sim.clone(), |s| s.step(), steps, DEFAULT_ROUNDS, WARM_UP_S, now));
    let robot = loaded.robot;
    log::info!(
        "bench ({robot}): engine: {}; with the controllers: {}",
        engine.line(),
        full.as_ref().map_or_else(|| "no preset".into(), |f| f.line())
    );
    let json = serde_json::json!({
        "robot": robot.name(),
        "steps": steps,
        "engineStepsPerS": engine.best_steps_per_s,
        "simulationStepsPerS": full.as_ref().map(|f| f.best_steps_per_s),
    });
    ROBOT_BENCH.with(|b| *b.borrow_mut() = Some(json));
}

/// The browser's robots: each request fetches and loads the robot in a future ([`load_robot`]).
pub struct WebRobots;

impl RobotProvider for WebRobots {
    fn request(&self, robot: RobotId, deliver: RobotDelivery) {
        wasm_bindgen_futures::spawn_local(async move {
            let started_ms = super::now_ms();
            let result = load_robot(robot).await;
            if let Ok(loaded) = &result {
                log::info!("{robot}: loaded in {:.0} ms", super::now_ms() - started_ms);
                if let Some(steps) = BENCH_STEPS.with(|b| b.get()) {
                    bench_robot(loaded, steps);
                }
            }
            deliver.deliver(result);
        });
    }
}
