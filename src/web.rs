//! The browser shell (wasm32 only): a wasm-bindgen [`WebHandle`] that `web/index.html` starts on its canvas, as
//! egui_demo_app does, running the same [`ImpedanceLabApp`] as the desktop.
//!
//! - Meshes: fetched from the page's own origin (`meshes/<path>`, relative URLs) for every entry of the committed
//!   list ([`meshes::manifest`]); verifying, parsing and simplifying them is the library's
//!   ([`meshes::MeshFiles`], as natively). If the build has none (`meshes/MESHES.sha256` empty or absent) or one
//!   fails, the collision primitives are drawn and the side panel says why.
//! - The text font (Ubuntu Light): fetched from `fonts/Ubuntu-Light.ttf` and checked against its SHA-256 before the
//!   app starts ([`crate::app::set_text_font`]): the `.wasm` does not embed it.
//! - Robots: the built-in Menagerie robots' files that `web/build.sh` put beside the page, fetched when the robot
//!   is picked or named in the fragment (`#robot=panda`), inflated, verified and loaded from memory
//!   ([`robots`]).
//! - A user's robot: a `.zip`, a folder or several files, picked or dropped on the page ([`upload`]).
//! - The URL fragment carries the scenario, the term switches and the gains ([`crate::app::share`]): read at start
//!   and whenever `location.hash` changes, written back (`history.replaceState`) when the user changes them.
//! - `?bench[=STEPS]` first times the engine and the full simulation step, measured as `impedance-lab bench`
//!   measures natively ([`crate::throughput`]: warm-up, then the best of [`DEFAULT_ROUNDS`] rounds), printing
//!   steps/s to the console.
//! - `window.__impedanceLab` tells the page (and the end-to-end test) what happened: `firstFrameMs` (from
//!   navigation start), `timings`, `meshes`, `problems`, `bench`, `hash`, `scenario`, `timeS`. Built with the
//!   feature `e2e-probe` (`web/e2e.sh` does), `?e2e` publishes it every frame with what the test needs to drive
//!   the real widgets (`probe`); the shipped build has no probe.

use crate::app::{DEFAULT_SCENARIO, ImpedanceLabApp, MeshLoader};
use crate::dynamics::Engine;
use crate::meshes::{self, MeshFiles};
use crate::sim::Simulator;
use crate::simulation::Simulation;
use crate::throughput::{DEFAULT_ROUNDS, DEFAULT_STEPS, WARM_UP_S, time_steps};
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;

mod inflate;
#[cfg(feature = "e2e-probe")]
mod probe;
mod robots;
pub(crate) mod upload;

/// The handle `index.html` holds: `new WebHandle()`, `await handle.start(canvas)`, `handle.destroy()`.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs the console logger and eframe's panic hook.
    #[allow(clippy::new_without_default)]
    #[wasm_bindgen(constructor)]
    pub fn new() -> WebHandle {
        // a second WebHandle on the same page finds the logger installed: nothing to do then
        let _ = eframe::WebLogger::init(log::LevelFilter::Info);
        WebHandle {
            runner: eframe::WebRunner::new(),
        }
    }

    /// Fetches the meshes, reads the URL, runs `?bench` if asked, then starts the app on `canvas`.
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let window = web_sys::window().ok_or_else(|| JsValue::from_str("no window"))?;
        let start_ms = now_ms();
        let search = window.location().search().unwrap_or_default();
        let params = web_sys::UrlSearchParams::new_with_str(&search).ok();
        let param = |name: &str| params.as_ref().and_then(|p| p.get(name));
        #[cfg(feature = "e2e-probe")]
        let e2e = param("e2e").is_some();
        let bench = param("bench").map(|v| bench(&v));
        robots::set_bench_steps(param("bench").map(|v| bench_steps(&v)));
        if let Some(b) = &bench {
            log::info!("{}", b.line);
        }
        // the text font is fetched, not embedded (362 kB the .wasm does not carry), and checked
        let font = fetch_wait(fetch_start(FONT_URL).map_err(js_str)?, FONT_URL)
            .await
            .map_err(js_str)?;
        crate::app::set_text_font(font).map_err(js_str)?;
        let mesh_files = fetch_meshes().await;
        let mesh_note = match &mesh_files {
            Ok(files) if files.is_empty() => "this build has no meshes: drawing collision primitives".to_string(),
            Ok(files) => format!("meshes: {} files loaded", files.len()),
            Err(e) => format!("meshes unavailable ({e}): drawing collision primitives"),
        };
        let meshes_ms = now_ms();
        log::info!("{mesh_note} ({:.0} ms)", meshes_ms - start_ms);
        let loader: Option<MeshLoader> = match mesh_files {
            Ok(files) if !files.is_empty() => Some(Box::new(files)),
            _ => None,
        };
        let sim = Simulation::preset(DEFAULT_SCENARIO)
            .ok_or_else(|| JsValue::from_str("the default scenario does not load"))?;
        let hash = window.location().hash().unwrap_or_default();
        let bench_json = bench.map(|b| b.json);
        self.runner
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(move |cc| {
                    crate::app::setup_context(&cc.egui_ctx);
                    let robots = robots::WebRobots;
                    let mut app = ImpedanceLabApp::new_with_robots(
                        cc.wgpu_render_state.as_ref(),
                        sim,
                        loader,
                        Box::new(robots),
                        Vec::new(),
                    );
                    let timings = serde_json::json!({
                        "startMs": start_ms,
                        "meshesMs": meshes_ms,
                        "appMs": now_ms(),
                    });
                    upload::install_drop_listener(app.inbox.clone(), cc.egui_ctx.clone());
                    let problems = app.apply_fragment(&hash);
                    app.message = Some(if problems.is_empty() {
                        mesh_note.clone()
                    } else {
                        format!("URL: {}", problems.join("; "))
                    });
                    Ok(Box::new(WebApp {
                        app,
                        last_written: hash.clone(),
                        last_hash: hash,
                        problems,
                        mesh_note,
                        bench: bench_json,
                        timings,
                        #[cfg(feature = "e2e-probe")]
                        probe: e2e.then(|| probe::Probe::install(&cc.egui_ctx)),
                        first_frame_done: false,
                    }))
                }),
            )
            .await
    }

    /// Stops the app and releases the canvas.
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// Whether the app has panicked (the page then shows the message instead of the canvas).
    pub fn has_panicked(&self) -> bool {
        self.runner.panic_summary().is_some()
    }

    /// The panic's message, if the app has panicked.
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }
}

/// Milliseconds since navigation start (0 without `performance`).
fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

/// A JavaScript error as text.
fn js_error(e: JsValue) -> String {
    e.as_string()
        .or_else(|| js_sys::JSON::stringify(&e).ok().and_then(|s| s.as_string()))
        .unwrap_or_else(|| "unknown JavaScript error".into())
}

fn js_str(e: String) -> JsValue {
    JsValue::from_str(&e)
}

/// Where `web/build.sh` puts the text font (relative to the page).
const FONT_URL: &str = "fonts/Ubuntu-Light.ttf";

/// Starts fetching `url` (relative to the page).
fn fetch_start(url: &str) -> Result<js_sys::Promise, String> {
    Ok(web_sys::window().ok_or("no window")?.fetch_with_str(url))
}

/// The body of a fetch started by [`fetch_start`]; an HTTP error status is an error.
async fn fetch_wait(promise: js_sys::Promise, url: &str) -> Result<Vec<u8>, String> {
    let response: web_sys::Response = JsFuture::from(promise)
        .await
        .map_err(|e| format!("{url}: {}", js_error(e)))?
        .dyn_into()
        .map_err(|_| format!("{url}: not a Response"))?;
    if !response.ok() {
        return Err(format!("{url}: HTTP {}", response.status()));
    }
    let buffer = JsFuture::from(response.array_buffer().map_err(js_error)?)
        .await
        .map_err(|e| format!("{url}: {}", js_error(e)))?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// Every mesh of the committed list, fetched and verified ([`MeshFiles::verified`]); none when the build has none
/// (its `meshes/MESHES.sha256` is empty: `web/build.sh` writes it so, which avoids 404s for a build without meshes).
async fn fetch_meshes() -> Result<MeshFiles, String> {
    let listing = fetch_wait(fetch_start("meshes/MESHES.sha256")?, "meshes/MESHES.sha256").await?;
    let listed = meshes::parse_manifest(&String::from_utf8_lossy(&listing)).map_err(|e| e.to_string())?;
    if listed.is_empty() {
        return Ok(MeshFiles::default());
    }
    // all requests go out at once, then are awaited in order
    let manifest = meshes::manifest();
    let mut pending = Vec::with_capacity(manifest.len());
    for entry in manifest {
        let url = format!("meshes/{}", entry.path);
        pending.push((fetch_start(&url)?, url, entry));
    }
    let mut fetched = Vec::with_capacity(pending.len());
    for (promise, url, entry) in pending {
        fetched.push((entry, fetch_wait(promise, &url).await?));
    }
    MeshFiles::verified(fetched).map_err(|e| e.to_string())
}

/// What `?bench` measured: the console line and the figures for `window.__impedanceLab.bench`.
struct BenchResult {
    line: String,
    json: serde_json::Value,
}

/// The steps of `?bench=STEPS` ([`DEFAULT_STEPS`] when absent or not a positive number).
fn bench_steps(steps_text: &str) -> u64 {
    steps_text
        .parse::<u64>()
        .ok()
        .filter(|&n| n > 0)
        .unwrap_or(DEFAULT_STEPS)
}

/// `?bench=STEPS`: the bare engine on the default scenario's model (what `impedance-lab bench` times natively),
/// then the whole simulation step (controllers included).
fn bench(steps_text: &str) -> BenchResult {
    let steps = bench_steps(steps_text);
    let Some(sim) = Simulation::preset(DEFAULT_SCENARIO) else {
        return BenchResult {
            line: "bench: the default scenario does not load".into(),
            json: serde_json::json!({ "error": "the default scenario does not load" }),
        };
    };
    let now = || now_ms() / 1000.0;
    let engine = time_steps(
        || Engine::new(sim.engine.model.clone()),
        |e| e.step(),
        steps,
        DEFAULT_ROUNDS,
        WARM_UP_S,
        now,
    );
    let full = time_steps(|| sim.clone(), |s| s.step(), steps, DEFAULT_ROUNDS, WARM_UP_S, now);
    BenchResult {
        line: format!(
            "bench: engine: {}; with the controllers ({DEFAULT_SCENARIO}): {}",
            engine.line(),
            full.line()
        ),
        json: serde_json::json!({
            "steps": steps,
            "rounds": DEFAULT_ROUNDS,
            "engineStepsPerS": engine.best_steps_per_s,
            "engineMedianStepsPerS": engine.median_steps_per_s,
            "simulationStepsPerS": full.best_steps_per_s,
            "simulationMedianStepsPerS": full.median_steps_per_s,
        }),
    }
}

/// The app plus the browser's side: the URL fragment and `window.__impedanceLab`.
struct WebApp {
    app: ImpedanceLabApp,
    /// The fragment last read or written (with `#`, as `location.hash` gives it).
    last_hash: String,
    /// The fragment last written (as [`ImpedanceLabApp::fragment`] gives it; the browser may then report it
    /// percent-encoded, e.g. a robot folder's name with a space, in `last_hash`).
    last_written: String,
    problems: Vec<String>,
    mesh_note: String,
    bench: Option<serde_json::Value>,
    /// When (ms from navigation start) `start` ran, the meshes were ready and the app was built.
    timings: serde_json::Value,
    /// With `?e2e`: what the end-to-end test reads off the screen.
    #[cfg(feature = "e2e-probe")]
    probe: Option<probe::Probe>,
    first_frame_done: bool,
}

impl WebApp {
    /// Applies a fragment the user changed, and writes the app's state back into the URL.
    fn sync_fragment(&mut self) {
        let Some(window) = web_sys::window() else { return };
        let location = window.location();
        let hash = location.hash().unwrap_or_default();
        let changed = hash != self.last_hash;
        if changed {
            self.problems = self.app.apply_fragment(&hash);
            self.app.message = (!self.problems.is_empty()).then(|| format!("URL: {}", self.problems.join("; ")));
            self.last_hash = hash;
        }
        let wanted = format!("#{}", self.app.fragment());
        if (changed || wanted != self.last_written)
            && wanted != self.last_hash
            && let Ok(history) = window.history()
            && history
                .replace_state_with_url(&JsValue::NULL, "", Some(&wanted))
                .is_ok()
        {
            // as the browser now reports it, so that it is not read back as a change
            self.last_hash = location.hash().unwrap_or_else(|_| wanted.clone());
            self.last_written = wanted;
        }
    }

    /// Sets `window.__impedanceLab`: after the first frame, and every frame while the end-to-end test's probe is on.
    fn publish(&mut self, ctx: &egui::Context) {
        let first = !self.first_frame_done;
        #[cfg(feature = "e2e-probe")]
        let probing = self.probe.is_some();
        #[cfg(not(feature = "e2e-probe"))]
        let probing = false;
        if !first && !probing {
            return;
        }
        let Some(window) = web_sys::window() else { return };
        let mut state = serde_json::json!({
            "meshes": self.mesh_note,
            "problems": self.problems,
            "bench": self.bench,
            "robotBench": robots::robot_bench(),
            "timings": self.timings,
            "hash": self.last_hash,
            "scenario": self.app.main_sim().scenario.name,
            "timeS": self.app.main_sim().time(),
            "cssPerPoint": ctx.zoom_factor(),
            // (the test waits for new frames before it trusts a widget's position)
            "frame": ctx.cumulative_frame_nr(),
        });
        #[cfg(feature = "e2e-probe")]
        if let Some(probe) = &self.probe {
            probe.report(&mut state, &self.app, ctx);
        }
        let old = js_sys::Reflect::get(&window, &JsValue::from_str("__impedanceLab")).ok();
        let first_ms = old
            .as_ref()
            .and_then(|o| js_sys::Reflect::get(o, &JsValue::from_str("firstFrameMs")).ok())
            .and_then(|v| v.as_f64())
            .or_else(|| window.performance().map(|p| p.now()));
        state["firstFrameMs"] = first_ms.into();
        if let Ok(value) = js_sys::JSON::parse(&state.to_string()) {
            let _ = js_sys::Reflect::set(&window, &JsValue::from_str("__impedanceLab"), &value);
        }
        self.first_frame_done = true;
    }
}

impl eframe::App for WebApp {
    /// One frame: the fragment, the app, the page's state.
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.sync_fragment();
        self.app.show(ui);
        self.sync_fragment();
        let ctx = ui.ctx().clone();
        self.publish(&ctx);
        // paused, the app asks for no frames: keep watching the fragment (and the test's object) anyway
        ctx.request_repaint_after(std::time::Duration::from_millis(250));
    }
}
