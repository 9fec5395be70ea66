//! The end-to-end test's probe (cargo feature `e2e-probe`, which `web/e2e.sh` builds; the normal `web/build.sh`
//! leaves it out of the shipped wasm): with `?e2e`, every frame's `window.__impedanceLab` also carries the gains,
//! the side panel's status line, the screen rectangles of the gain sliders, the centres of the file buttons and
//! two ellipsoid switches ([`E2E_BUTTONS`]; points) and the ellipsoids drawn, so that `web/e2e/run.mjs` can drag
//! a real slider and click a real button.

use crate::app::ImpedanceLabApp;
use crate::control::TermKind;
use std::sync::{Arc, Mutex};

/// The buttons whose centres the probe publishes.
pub const E2E_BUTTONS: [&str; 7] = [
    "Upload scenario…",
    "Export CSV",
    "Screenshot PNG",
    "Load robot folder…",
    "Load robot .zip/files…",
    // two of the view's ellipsoid switches (their labels: clicking one toggles it)
    "K_x",
    "Λ",
];

/// A label as painted: its text, its rectangle (points) and whether it is inside its clip rectangle (on screen).
type Label = (String, egui::Rect, bool);

/// A gain slider's label text as it appears on screen (`right joint K`), or a button of [`E2E_BUTTONS`], and
/// where egui painted it (points): an egui plugin that reads each frame's shapes.
#[derive(Clone, Default)]
pub struct Probe {
    labels: Arc<Mutex<Vec<Label>>>,
}

impl Probe {
    /// A probe installed on `ctx` (it sees every frame's output from now on).
    pub fn install(ctx: &egui::Context) -> Probe {
        let probe = Probe::default();
        ctx.add_plugin(probe.clone());
        probe
    }

    /// Adds `gains`, `sliders`, `buttons` and `message` (the status line) to the page's `state`.
    pub fn report(&self, state: &mut serde_json::Value, app: &ImpedanceLabApp, ctx: &egui::Context) {
        let labels = self.labels.lock().map(|l| l.clone()).unwrap_or_default();
        state["gains"] = gains(app).into();
        state["sliders"] = sliders(&labels, ctx).into();
        state["buttons"] = buttons(&labels).into();
        state["message"] = app.message.clone().into();
        state["ellipsoids"] = ellipsoids(app).into();
    }

    /// The labels of interest among `shape` (recursively), clipped by `clip`, appended to `out`.
    fn collect(shape: &egui::Shape, clip: egui::Rect, out: &mut Vec<Label>) {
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

impl egui::Plugin for Probe {
    /// The plugin's name in egui's debug output.
    fn debug_name(&self) -> &'static str {
        "impedance_lab::web::probe::Probe"
    }

    /// Keeps the frame's labels of interest.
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

/// The gain sliders: each label's row, the slider being the leftmost widget of that row (points).
fn sliders(labels: &[Label], ctx: &egui::Context) -> Vec<serde_json::Value> {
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
fn buttons(labels: &[Label]) -> serde_json::Map<String, serde_json::Value> {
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

/// The ellipsoids the view draws now: per arm and shown kind, its semi-axis values and unit, or why not.
fn ellipsoids(app: &ImpedanceLabApp) -> Vec<serde_json::Value> {
    let run = &app.runs[0];
    let mut out = Vec::new();
    for (arm, per) in app.main_sim().arms.iter().zip(&run.overlays.ellipsoid_readout) {
        for &kind in &run.overlays.ellipsoids {
            out.push(match &per[kind] {
                Ok(e) => serde_json::json!({
                    "arm": arm.name(), "kind": kind.name(), "semi_axes": e.semi_axes, "unit": e.unit(),
                }),
                Err(why) => serde_json::json!({ "arm": arm.name(), "kind": kind.name(), "refused": why.to_string() }),
            });
        }
    }
    out
}

/// Every arm's gains as `<arm>.<term>.k` / `.b` (the mean diagonal) and `.on`.
fn gains(app: &ImpedanceLabApp) -> serde_json::Map<String, serde_json::Value> {
    let mut gains = serde_json::Map::new();
    for arm in &app.main_sim().arms {
        let g = &arm.controller.gains;
        for term in TermKind::ALL {
            let name = format!("{}.{}", arm.name(), term.name());
            let (k, b) = match term {
                TermKind::Gravity => {
                    gains.insert(format!("{name}.on"), arm.controller.is_enabled(term).into());
                    continue;
                }
                TermKind::Joint => (mean_diag(&g.joint.stiffness), mean_diag(&g.joint.damping)),
                TermKind::Position => (g.position.stiffness.trace() / 3.0, g.position.damping.trace() / 3.0),
                TermKind::Orientation => (g.orientation.stiffness, g.orientation.damping),
                TermKind::OperationalSpace => (g.osc.stiffness.trace() / 3.0, g.osc.damping.trace() / 3.0),
            };
            gains.insert(format!("{name}.k"), k.into());
            gains.insert(format!("{name}.b"), b.into());
            gains.insert(format!("{name}.on"), arm.controller.is_enabled(term).into());
        }
    }
    gains
}

/// The mean of a square matrix's diagonal (0 for an empty one).
fn mean_diag(m: &nalgebra::DMatrix<f64>) -> f64 {
    m.trace() / m.nrows().max(1) as f64
}
