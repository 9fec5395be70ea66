//! The browser shell (wasm32 only): a wasm-bindgen [`WebHandle`] that `web/index.html` starts on its canvas, as
//! egui_demo_app does, running the same [`ImpedanceLabApp`] as the desktop.
//!
//! - Meshes: fetched from the page's own origin (`meshes/<path>`, relative URLs) for every entry of the committed
//!   list ([`meshes::manifest`]), each checked against its SHA-256, parsed with [`meshes::load_stl`] and simplified
//!   for drawing ([`meshes::cluster_simplify`]); if the build
//!   has none (`meshes/MESHES.sha256` empty or absent) or one fails, the collision primitives are drawn and the side
//!   panel says why.
//! - The URL fragment carries the scenario, the term switches and the gains ([`crate::app::share`]): read at start
//!   and whenever `location.hash` changes, written back (`history.replaceState`) when the user changes them.
//! - `?bench[=STEPS]` first times the engine and the full simulation step, measured as `impedance-lab bench`
//!   measures natively ([`crate::throughput`]: warm-up, then the best of [`DEFAULT_ROUNDS`] rounds), printing
//!   steps/s to the console.
//! - `window.__impedanceLab` tells the page (and the end-to-end test) what happened: `firstFrameMs` (from
//!   navigation start), `timings`, `meshes`, `problems`, `bench`, and with `?e2e` also per-frame `hash`, `gains`,
//!   `message` (the side panel's status line), the screen rectangles of the gain sliders and the centres of
//!   the file buttons ([`E2E_BUTTONS`]; points), so the test can drag a real slider and click a real button.

use crate::Model;
use crate::app::{ImpedanceLabApp, MeshLoader};
use crate::control::TermKind;
use crate::dynamics::Engine;
use crate::meshes;
use crate::sim::Simulator;
use crate::simulation::Simulation;
use crate::throughput::{DEFAULT_ROUNDS, DEFAULT_STEPS, WARM_UP_S, time_steps};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;

/// The scenario shown when the fragment names none (the desktop's default too).
pub const DEFAULT_SCENARIO: &str = "fig3";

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
        let e2e = param("e2e").is_some();
        let bench = param("bench").map(|v| bench(&v));
        if let Some(b) = &bench {
            log::info!("{}", b.line);
        }
        let mesh_bytes = fetch_meshes().await;
        let mesh_note = match &mesh_bytes {
            Ok(files) if files.is_empty() => "this build has no meshes: drawing collision primitives".to_string(),
            Ok(files) => format!("meshes: {} files loaded", files.len()),
            Err(e) => format!("meshes unavailable ({e}): drawing collision primitives"),
        };
        let meshes_ms = now_ms();
        log::info!("{mesh_note} ({:.0} ms)", meshes_ms - start_ms);
        let loader: Option<MeshLoader> = match mesh_bytes {
            Ok(files) if !files.is_empty() => Some(Box::new(move |model: &Model| model_meshes(model, &files))),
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
                    let mut app = ImpedanceLabApp::new(cc.wgpu_render_state.as_ref(), sim, loader);
                    let timings = serde_json::json!({
                        "startMs": start_ms,
                        "meshesMs": meshes_ms,
                        "appMs": now_ms(),
                    });
                    let problems = app.apply_fragment(&hash);
                    app.message = Some(if problems.is_empty() {
                        mesh_note.clone()
                    } else {
                        format!("URL: {}", problems.join("; "))
                    });
                    let locator = e2e.then(|| {
                        let locator = LabelLocator::default();
                        cc.egui_ctx.add_plugin(locator.clone());
                        locator
                    });
                    Ok(Box::new(WebApp {
                        app,
                        last_hash: hash,
                        problems,
                        mesh_note,
                        bench: bench_json,
                        timings,
                        locator,
                        first_frame_done: false,
                    }))
                }),
            )
            .await
    }

    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// Whether the app has panicked (the page then shows the message instead of the canvas).
    pub fn has_panicked(&self) -> bool {
        self.runner.panic_summary().is_some()
    }

    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }
}

/// Milliseconds since navigation start (0 without `performance`).
fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

fn js_error(e: JsValue) -> String {
    e.as_string()
        .or_else(|| js_sys::JSON::stringify(&e).ok().and_then(|s| s.as_string()))
        .unwrap_or_else(|| "unknown JavaScript error".into())
}

fn fetch_start(url: &str) -> Result<js_sys::Promise, String> {
    Ok(web_sys::window().ok_or("no window")?.fetch_with_str(url))
}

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

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Every mesh of the committed list, verified, by path; empty when the build has none (its
/// `meshes/MESHES.sha256` is empty: `web/build.sh` writes it so, which avoids 404s for a build without meshes).
async fn fetch_meshes() -> Result<HashMap<String, Vec<u8>>, String> {
    let listing = fetch_wait(fetch_start("meshes/MESHES.sha256")?, "meshes/MESHES.sha256").await?;
    let listed = meshes::parse_manifest(&String::from_utf8_lossy(&listing)).map_err(|e| e.to_string())?;
    if listed.is_empty() {
        return Ok(HashMap::new());
    }
    // all requests go out at once, then are awaited in order
    let manifest = meshes::manifest();
    let mut pending = Vec::with_capacity(manifest.len());
    for entry in manifest {
        let url = format!("meshes/{}", entry.path);
        pending.push((fetch_start(&url)?, url, entry));
    }
    let mut files = HashMap::new();
    for (promise, url, entry) in pending {
        let bytes = fetch_wait(promise, &url).await?;
        let actual = hex(&Sha256::digest(&bytes));
        if actual != entry.sha256 {
            return Err(format!("{url}: SHA-256 {actual}, expected {}", entry.sha256));
        }
        files.insert(entry.path, bytes);
    }
    Ok(files)
}

/// The model's meshes from the fetched files, in model order; None (primitives) if one is missing or malformed.
fn model_meshes(model: &Model, files: &HashMap<String, Vec<u8>>) -> Option<Vec<meshes::TriangleMesh>> {
    model
        .meshes
        .iter()
        .map(|mesh| {
            let path = mesh.file.to_string_lossy().replace('\\', "/");
            let path = path.strip_prefix("./").unwrap_or(&path).to_string();
            let bytes = files.get(&path).or_else(|| {
                log::warn!("mesh {path} is not in the fetched list");
                None
            })?;
            let s = mesh.scale;
            match meshes::load_stl(bytes, [s.x as f32, s.y as f32, s.z as f32], &path) {
                // simplified for drawing, as natively (`meshes::load_draw_meshes`): SwiftShader is a CPU rasteriser
                Ok(m) => Some(meshes::cluster_simplify(&m, meshes::DRAW_CELL_M)),
                Err(e) => {
                    log::warn!("{e}");
                    None
                }
            }
        })
        .collect()
}

struct BenchResult {
    line: String,
    json: serde_json::Value,
}

/// `?bench=STEPS`: the bare engine on the default scenario's model (what `impedance-lab bench` times natively),
/// then the whole simulation step (controllers included).
fn bench(steps_text: &str) -> BenchResult {
    let steps = steps_text
        .parse::<u64>()
        .ok()
        .filter(|&n| n > 0)
        .unwrap_or(DEFAULT_STEPS);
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

/// The buttons whose centres `?e2e` publishes.
pub const E2E_BUTTONS: [&str; 3] = ["Upload scenario…", "Export CSV", "Screenshot PNG"];

/// A gain slider's label text as it appears on screen (`right joint K`), or a button of [`E2E_BUTTONS`], and
/// where egui painted it (points).
#[derive(Clone, Default)]
struct LabelLocator {
    labels: Arc<Mutex<Vec<(String, egui::Rect, bool)>>>,
}

impl LabelLocator {
    fn collect(shape: &egui::Shape, clip: egui::Rect, out: &mut Vec<(String, egui::Rect, bool)>) {
        match shape {
            egui::Shape::Vec(shapes) => {
                for s in shapes {
                    Self::collect(s, clip, out);
                }
            }
            egui::Shape::Text(t) => {
                let text = t.galley.text();
                if text.ends_with(" K") || text.ends_with(" B") || E2E_BUTTONS.contains(&text) {
                    let rect = egui::Rect::from_min_size(t.pos, t.galley.size());
                    out.push((text.to_string(), rect, clip.contains_rect(rect)));
                }
            }
            _ => {}
        }
    }
}

impl egui::Plugin for LabelLocator {
    fn debug_name(&self) -> &'static str {
        "impedance_lab::web::LabelLocator"
    }

    fn output_hook(&mut self, _ctx: &egui::Context, output: &mut egui::FullOutput) {
        let mut found = Vec::new();
        for clipped in &output.shapes {
            Self::collect(&clipped.shape, clipped.clip_rect, &mut found);
        }
        if let Ok(mut labels) = self.labels.lock() {
            *labels = found;
        }
    }
}

/// The app plus the browser's side: the URL fragment and `window.__impedanceLab`.
struct WebApp {
    app: ImpedanceLabApp,
    /// The fragment last read or written (with `#`, as `location.hash` gives it).
    last_hash: String,
    problems: Vec<String>,
    mesh_note: String,
    bench: Option<serde_json::Value>,
    /// When (ms from navigation start) `start` ran, the meshes were ready and the app was built.
    timings: serde_json::Value,
    /// With `?e2e`: the gain sliders' labels, for the test.
    locator: Option<LabelLocator>,
    first_frame_done: bool,
}

impl WebApp {
    fn sync_fragment(&mut self) {
        let Some(window) = web_sys::window() else { return };
        let location = window.location();
        let hash = location.hash().unwrap_or_default();
        if hash != self.last_hash {
            self.problems = self.app.apply_fragment(&hash);
            self.app.message = (!self.problems.is_empty()).then(|| format!("URL: {}", self.problems.join("; ")));
            self.last_hash = hash;
        }
        let wanted = format!("#{}", self.app.fragment());
        if wanted != self.last_hash
            && let Ok(history) = window.history()
            && history
                .replace_state_with_url(&JsValue::NULL, "", Some(&wanted))
                .is_ok()
        {
            self.last_hash = wanted;
        }
    }

    /// The gain sliders: each label's row, the slider being the leftmost widget of that row (points).
    fn sliders(&self, ctx: &egui::Context) -> Vec<serde_json::Value> {
        let Some(locator) = &self.locator else {
            return Vec::new();
        };
        let labels = locator.labels.lock().map(|l| l.clone()).unwrap_or_default();
        let widgets: Vec<egui::Rect> = ctx.viewport(|v| {
            v.prev_pass
                .widgets
                .layers()
                .flat_map(|(_, rects)| rects.iter().map(|w| w.rect))
                .filter(|r| r.height() < 40.0 && r.width() > 30.0)
                .collect()
        });
        labels
            .iter()
            .filter(|(text, _, _)| !E2E_BUTTONS.contains(&text.as_str()))
            .filter_map(|(text, label, visible)| {
                let slider = widgets
                    .iter()
                    .filter(|r| (r.center().y - label.center().y).abs() < 4.0 && r.max.x <= label.min.x + 1.0)
                    .min_by(|a, b| a.min.x.total_cmp(&b.min.x))?;
                Some(serde_json::json!({
                    "label": text,
                    "visible": visible,
                    "x0": slider.min.x, "x1": slider.max.x, "y": slider.center().y,
                }))
            })
            .collect()
    }

    /// The file buttons' label centres (points): clicking there clicks the button.
    fn buttons(&self) -> serde_json::Map<String, serde_json::Value> {
        let Some(locator) = &self.locator else {
            return serde_json::Map::new();
        };
        let labels = locator.labels.lock().map(|l| l.clone()).unwrap_or_default();
        labels
            .iter()
            .filter(|(text, _, _)| E2E_BUTTONS.contains(&text.as_str()))
            .map(|(text, rect, visible)| {
                let c = rect.center();
                (
                    text.clone(),
                    serde_json::json!({ "x": c.x, "y": c.y, "visible": visible }),
                )
            })
            .collect()
    }

    fn gains(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut gains = serde_json::Map::new();
        for arm in &self.app.main_sim().arms {
            let g = &arm.controller.gains;
            for term in TermKind::ALL {
                let (k, b) = match term {
                    TermKind::Joint => (mean_diag(&g.joint.stiffness), mean_diag(&g.joint.damping)),
                    TermKind::Position => (g.position.stiffness.trace() / 3.0, g.position.damping.trace() / 3.0),
                    TermKind::Orientation => (g.orientation.stiffness, g.orientation.damping),
                    TermKind::OperationalSpace => (g.osc.stiffness.trace() / 3.0, g.osc.damping.trace() / 3.0),
                };
                let name = format!("{}.{}", arm.name(), term.name());
                gains.insert(format!("{name}.k"), k.into());
                gains.insert(format!("{name}.b"), b.into());
                gains.insert(format!("{name}.on"), arm.controller.is_enabled(term).into());
            }
        }
        gains
    }

    fn publish(&mut self, ctx: &egui::Context) {
        let first = !self.first_frame_done;
        if !first && self.locator.is_none() {
            return;
        }
        let Some(window) = web_sys::window() else { return };
        let mut state = serde_json::json!({
            "meshes": self.mesh_note,
            "problems": self.problems,
            "bench": self.bench,
            "timings": self.timings,
            "hash": self.last_hash,
            "scenario": self.app.main_sim().scenario.name,
            "timeS": self.app.main_sim().time(),
            "cssPerPoint": ctx.zoom_factor(),
        });
        if self.locator.is_some() {
            state["gains"] = self.gains().into();
            state["sliders"] = self.sliders(ctx).into();
            state["buttons"] = self.buttons().into();
            state["message"] = self.app.message.clone().into();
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

fn mean_diag(m: &nalgebra::DMatrix<f64>) -> f64 {
    m.trace() / m.nrows().max(1) as f64
}

impl eframe::App for WebApp {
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
