//! The impedance probe in the app (issue 13 §3): a known force or torque at an arm's end effector — a step, a
//! constant or a slow sine — instead of Ctrl+drag's spring, its direction set by an arrow handle in the 3-D view (or an axis
//! button), its magnitude by a slider; and a readout of what the hand did against the theory, the same as
//! `impedance-lab probe` reports headless ([`crate::simulation::probe`]).
//!
//! On start the probe takes the arm's state as its reference: the hand's position p_start and the 1-DoF model
//! along the force's unit direction u at that posture ([`one_dof`]: k = 1/(uᵀ C_x u), b, m = 1/(uᵀ Λ⁻¹ u), ζ, ω_n,
//! from [`crate::analysis::ellipsoids`]). From then on the readout compares
//!
//! - the displacement Δx = p − p_start with the static prediction C_x F (m), and along u;
//! - the measured stiffness along u, |F| / (u · Δx), with k (meaningful once the hand has settled: the readout
//!   says whether it has);
//! - for a step: the overshoot of u · Δx over its settled value, and the damping ratio from it
//!   ([`step_metrics`]), with the 1-DoF model's overshoot and ζ.
//!
//! A torque (the "twist" kind) is read the same way in rotation: the hand's rotation θ (the rotation vector of
//! R R_startᵀ) against the 6-D compliance's [J_p; J_ω] K_eff⁻¹ [J_p; J_ω]ᵀ τ
//! ([`crate::simulation::probe::torque_prediction`]) and the rotational stiffness about u, τ / (u · θ); its step
//! reports the measured overshoot (the 1-DoF model is translational: no predicted ζ for a twist).
//!
//! Changing the settings while a probe runs (a slider dragged, the arrow aimed) keeps the reference: the state
//! from which the probe started and the analysis there, so the displacement and the stiffness stay those of the
//! whole force from the unloaded posture (a step restarts its clock; its metrics describe a step from rest only
//! when it started from rest).
//!
//! A link carries a running probe: `#probe=<arm>&probe.force_n=…` ([`super::share`]).
//!
//! The targets are not held: on a moving trajectory Δx contains the trajectory's motion as well (the headless
//! probe holds them; in the app the probe is for watching the arm give way, so the trajectory goes on).

use crate::analysis::{ArmEllipsoids, ArmMatrices};
use crate::control::axis_angle;
use crate::numbers::Num;
use crate::simulation::probe::{
    OneDof, StepMetrics, one_dof, overshoot_of_damping_ratio, step_metrics, torque_prediction,
};
use crate::simulation::{ArmId, ExternalWrench, Simulation, WrenchProfile};
use nalgebra::{Matrix3, Vector3};

/// The sliders' ranges: up to the pushes (N) and twists (N·m) a person gives a 7-DoF arm's hand.
pub const MAX_PROBE_FORCE_N: f64 = 200.0;
pub const MAX_PROBE_TORQUE_N_M: f64 = 20.0;
/// The sine's frequency range (Hz).
pub const PROBE_FREQUENCY_HZ: std::ops::RangeInclusive<f64> = 0.05..=5.0;
/// The step response kept for its metrics: samples of (t − t_start, u · Δx), at most this many (a minute at the
/// app's 10 ms recording interval; older samples are not needed for the first peak).
pub const MAX_PROBE_SAMPLES: usize = 6000;
/// The hand counts as settled when u · Δx stayed within this fraction of its value (or within
/// [`SETTLED_FLOOR_M`]) over the last [`SETTLED_SAMPLES`] recorded samples (0.3 s at the app's 10 ms interval):
/// a peak's momentary standstill is not a settled hand.
pub const SETTLED_FRACTION: f64 = 0.005;
pub const SETTLED_FLOOR_M: f64 = 1e-5;
pub const SETTLED_SAMPLES: usize = 30;
/// The arrow's colour (matching the overlays' palette: a push, red-orange).
pub const PROBE_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 80, 40);

/// How the force varies in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProbeProfile {
    /// Off until started, then on: the step response.
    #[default]
    Step,
    /// On whenever the probe is (no step analysis).
    Constant,
    /// F sin(2π f (t − t_start)): a slow sine for a quasi-static sweep.
    Sine,
}

impl ProbeProfile {
    pub const ALL: [ProbeProfile; 3] = [ProbeProfile::Step, ProbeProfile::Constant, ProbeProfile::Sine];

    pub fn label(self) -> &'static str {
        match self {
            ProbeProfile::Step => "step",
            ProbeProfile::Constant => "constant",
            ProbeProfile::Sine => "sine",
        }
    }

    /// The profile of a [`ProbeProfile::label`] (the URL fragment's `probe.profile`).
    pub fn from_name(name: &str) -> Option<ProbeProfile> {
        ProbeProfile::ALL.into_iter().find(|p| p.label() == name)
    }
}

/// A force at the site or a torque about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProbeKind {
    #[default]
    Push,
    Twist,
}

impl ProbeKind {
    pub const ALL: [ProbeKind; 2] = [ProbeKind::Push, ProbeKind::Twist];

    /// The kind of a [`ProbeKind::verb`] (the URL fragment's `probe.kind`).
    pub fn from_name(name: &str) -> Option<ProbeKind> {
        ProbeKind::ALL.into_iter().find(|k| k.verb() == name)
    }

    pub fn label(self) -> &'static str {
        match self {
            ProbeKind::Push => "push (force)",
            ProbeKind::Twist => "twist (torque)",
        }
    }

    /// The verb of the switch's label ("probe: push the right hand").
    pub fn verb(self) -> &'static str {
        match self {
            ProbeKind::Push => "push",
            ProbeKind::Twist => "twist",
        }
    }
}

/// What the probe applies (the side panel edits it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeSettings {
    pub kind: ProbeKind,
    pub profile: ProbeProfile,
    /// |F| of a push (N).
    pub magnitude_n: f64,
    /// |τ| of a twist (N·m).
    pub torque_n_m: f64,
    /// Unit vector (world frame): set by the arrow handle or an axis button.
    pub direction_world: Vector3<f64>,
    pub frequency_hz: f64,
}

impl Default for ProbeSettings {
    fn default() -> Self {
        ProbeSettings {
            kind: ProbeKind::Push,
            profile: ProbeProfile::Step,
            magnitude_n: 10.0,
            torque_n_m: 1.0,
            direction_world: Vector3::new(0.0, 0.0, -1.0),
            frequency_hz: 0.2,
        }
    }
}

impl ProbeSettings {
    /// The force of a push (zero for a twist).
    pub fn force_world_n(&self) -> Vector3<f64> {
        match self.kind {
            ProbeKind::Push => self.direction_world * self.magnitude_n,
            ProbeKind::Twist => Vector3::zeros(),
        }
    }

    /// The torque of a twist (zero for a push).
    pub fn torque_world_n_m(&self) -> Vector3<f64> {
        match self.kind {
            ProbeKind::Push => Vector3::zeros(),
            ProbeKind::Twist => self.direction_world * self.torque_n_m,
        }
    }

    fn profile_at(&self, start_s: f64) -> WrenchProfile {
        match self.profile {
            ProbeProfile::Step => WrenchProfile::Step { start_s },
            ProbeProfile::Constant => WrenchProfile::Constant,
            ProbeProfile::Sine => WrenchProfile::Sine {
                start_s,
                frequency_hz: self.frequency_hz,
            },
        }
    }
}

/// The arm's state when the probe started and the analysis there: what every later setting is read against.
#[derive(Debug, Clone)]
pub struct ProbeReference {
    pub hand_world_m: Vector3<f64>,
    pub rotation: Matrix3<f64>,
    /// K_eff and the Jacobians there (for a twist's 6-D compliance).
    analysis: ArmEllipsoids,
    /// C_x, B_x⁻¹ and Λ⁻¹ there (for the 1-DoF model along any u).
    matrices: ArmMatrices,
}

/// A probe in progress: where it started and what the theory predicts there.
#[derive(Debug, Clone)]
pub struct ProbeRun {
    pub arm: ArmId,
    pub settings: ProbeSettings,
    /// When the current settings took effect (a step's start).
    pub start_s: f64,
    pub reference: ProbeReference,
    /// A twist's (rotation, displacement) under the full torque from the 6-D compliance, when bounded.
    pub twist_prediction: Option<(Vector3<f64>, Vector3<f64>)>,
    /// C_x at the start posture (m/N), when bounded.
    pub compliance_m_per_n: Option<Matrix3<f64>>,
    /// The 1-DoF model along u at the start posture.
    pub model: OneDof,
    /// (t − start, u · Δx) since the start, at most [`MAX_PROBE_SAMPLES`].
    samples_t: Vec<f64>,
    samples_x: Vec<f64>,
    /// The last [`SETTLED_SAMPLES`] values of u · Δx (a ring), for the settle test.
    recent: std::collections::VecDeque<f64>,
}

/// What the readout shows (module docs); `None` where there is nothing to compare.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeReadout {
    pub kind: ProbeKind,
    /// The force applied now, s(t) F (N), and the torque, s(t) τ (N·m).
    pub force_now_n: Vector3<f64>,
    pub torque_now_n_m: Vector3<f64>,
    /// The hand's rotation since the start (rotation vector, world, rad), the 6-D compliance's prediction
    /// for the torque now, and the rotational stiffness about u, measured and predicted (N·m/rad).
    pub rotation_rad: Vector3<f64>,
    pub predicted_rotation_rad: Option<Vector3<f64>>,
    pub measured_rotational_stiffness_n_m_per_rad: Option<f64>,
    pub predicted_rotational_stiffness_n_m_per_rad: Option<f64>,
    pub displacement_m: Vector3<f64>,
    pub along_m: f64,
    /// C_x s(t) F and its component along u.
    pub predicted_displacement_m: Option<Vector3<f64>>,
    pub predicted_along_m: Option<f64>,
    /// |s(t) F| / (u · Δx) and k.
    pub measured_stiffness_n_per_m: Option<f64>,
    pub predicted_stiffness_n_per_m: Option<f64>,
    pub settled: bool,
    /// The step response so far (step profile only, once the hand has settled).
    pub step: Option<StepMetrics>,
    pub predicted_overshoot: Option<f64>,
    pub predicted_zeta: Option<f64>,
    pub predicted_omega_n_rad_per_s: Option<f64>,
}

impl ProbeRun {
    /// Start a probe on `arm` with `settings` now: its wrench goes into `sim.external_wrench`, the reference state
    /// and the prediction are taken (after [`Simulation::control`], so kinematics and M's factor are current).
    /// `None` for an arm that does not exist or a force that is not finite.
    pub fn start(sim: &mut Simulation, arm: ArmId, settings: ProbeSettings) -> Option<ProbeRun> {
        if arm.0 >= sim.arms.len() {
            return None;
        }
        sim.control();
        let controller = &sim.arms[arm.0].controller;
        let site = controller.arm.site;
        let mut analysis = ArmEllipsoids::new(controller, &sim.engine.model);
        let matrices = analysis.compute(&sim.engine.model, &sim.engine.data, controller);
        let reference = ProbeReference {
            hand_world_m: sim.engine.data.site_xpos[site],
            rotation: sim.engine.data.site_xmat[site],
            analysis,
            matrices,
        };
        ProbeRun::with_reference(sim, arm, settings, reference)
    }

    /// The same probe with new settings from now, read against the same reference (module docs).
    pub fn retune(&self, sim: &mut Simulation, settings: ProbeSettings) -> Option<ProbeRun> {
        ProbeRun::with_reference(sim, self.arm, settings, self.reference.clone())
    }

    fn with_reference(
        sim: &mut Simulation,
        arm: ArmId,
        settings: ProbeSettings,
        reference: ProbeReference,
    ) -> Option<ProbeRun> {
        let (f, tau) = (settings.force_world_n(), settings.torque_world_n_m());
        if !f.iter().chain(tau.iter()).all(|v| v.is_finite()) {
            return None;
        }
        let site = sim.arms.get(arm.0)?.controller.arm.site;
        let start_s = sim.time();
        let m = &reference.matrices;
        let compliance = m.compliance_m_per_n.ok();
        let mobility = m.mobility_m_per_n_s.ok();
        let model = one_dof(
            &settings.direction_world,
            compliance.as_ref(),
            mobility.as_ref(),
            &m.lambda_inv_per_kg,
        );
        let twist_prediction = (settings.kind == ProbeKind::Twist)
            .then(|| torque_prediction(&reference.analysis, &tau))
            .flatten();
        sim.external_wrench = Some(ExternalWrench {
            site,
            force_world_n: f,
            torque_world_n_m: tau,
            profile: settings.profile_at(start_s),
        });
        Some(ProbeRun {
            arm,
            settings,
            start_s,
            reference,
            twist_prediction,
            compliance_m_per_n: compliance,
            model,
            samples_t: Vec::new(),
            samples_x: Vec::new(),
            recent: std::collections::VecDeque::with_capacity(SETTLED_SAMPLES),
        })
    }

    /// Record the hand's displacement along u now (call after each recorded step; bounded).
    pub fn observe(&mut self, sim: &Simulation) {
        let Some(arm) = sim.arms.get(self.arm.0) else { return };
        let site = arm.controller.arm.site;
        let u = self.settings.direction_world;
        let along = match self.settings.kind {
            ProbeKind::Push => u.dot(&(sim.engine.data.site_xpos[site] - self.reference.hand_world_m)),
            ProbeKind::Twist => u.dot(&self.rotation_since_start(&sim.engine.data.site_xmat[site])),
        };
        if !along.is_finite() {
            return;
        }
        if self.recent.len() == SETTLED_SAMPLES {
            self.recent.pop_front();
        }
        self.recent.push_back(along);
        if self.samples_t.len() < MAX_PROBE_SAMPLES {
            self.samples_t.push(sim.time() - self.start_s);
            self.samples_x.push(along);
        }
    }

    /// The rotation vector of R R_startᵀ (world frame, rad).
    fn rotation_since_start(&self, r_world: &Matrix3<f64>) -> Vector3<f64> {
        let (theta, axis) = axis_angle(&(r_world * self.reference.rotation.transpose()));
        axis * theta
    }

    /// Whether the hand has settled (see [`SETTLED_FRACTION`]).
    pub fn settled(&self) -> bool {
        let (lo, hi) = self
            .recent
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        self.recent.len() == SETTLED_SAMPLES
            && hi - lo <= (SETTLED_FRACTION * hi.abs().max(lo.abs())).max(SETTLED_FLOOR_M)
    }

    /// The readout at `sim`'s current state.
    pub fn readout(&self, sim: &Simulation) -> Option<ProbeReadout> {
        let arm = sim.arms.get(self.arm.0)?;
        let u = self.settings.direction_world;
        let s = self.settings.profile_at(self.start_s).scale(sim.time());
        let force_now_n = self.settings.force_world_n() * s;
        let torque_now_n_m = self.settings.torque_world_n_m() * s;
        let site = arm.controller.arm.site;
        let displacement_m = sim.engine.data.site_xpos[site] - self.reference.hand_world_m;
        let rotation_rad = self.rotation_since_start(&sim.engine.data.site_xmat[site]);
        let along_m = u.dot(&displacement_m);
        let settled = self.settings.profile != ProbeProfile::Sine && self.settled();
        let ratio = |load: f64, moved: f64| (moved.abs() > 1e-9 && load.abs() > 1e-9).then(|| load / moved);
        let twist = self.settings.kind == ProbeKind::Twist;
        // what the step analysis reads: u · Δx for a push, u · θ for a twist
        let along_probe = if twist { u.dot(&rotation_rad) } else { along_m };
        let step =
            (self.settings.profile == ProbeProfile::Step && settled && along_probe > 0.0 && self.samples_t.len() > 2)
                .then(|| step_metrics(&self.samples_t, &self.samples_x, along_probe));
        let predicted_displacement_m = if twist {
            self.twist_prediction.map(|(_, d)| d * s)
        } else {
            self.compliance_m_per_n.map(|c| c * force_now_n)
        };
        let predicted_rotation_rad = self.twist_prediction.map(|(r, _)| r * s);
        let translational = !twist;
        Some(ProbeReadout {
            kind: self.settings.kind,
            force_now_n,
            torque_now_n_m,
            displacement_m,
            along_m,
            predicted_displacement_m,
            predicted_along_m: predicted_displacement_m.map(|d| u.dot(&d)),
            measured_stiffness_n_per_m: ratio(force_now_n.dot(&u), along_m),
            predicted_stiffness_n_per_m: self.model.k_n_per_m.filter(|_| translational),
            rotation_rad,
            predicted_rotation_rad,
            measured_rotational_stiffness_n_m_per_rad: ratio(torque_now_n_m.dot(&u), u.dot(&rotation_rad)),
            predicted_rotational_stiffness_n_m_per_rad: predicted_rotation_rad
                .and_then(|r| ratio(torque_now_n_m.dot(&u), u.dot(&r))),
            settled,
            step,
            predicted_overshoot: self
                .model
                .zeta
                .filter(|_| translational)
                .map(overshoot_of_damping_ratio),
            predicted_zeta: self.model.zeta.filter(|_| translational),
            predicted_omega_n_rad_per_s: self.model.omega_n_rad_per_s.filter(|_| translational),
        })
    }
}

/// What the probe's panel asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProbeIntent {
    /// Start (or restart, with new settings) the probe on the selected arm.
    Start(ProbeSettings),
    Stop,
}

/// The probe's controls: on/off, the profile, the magnitude, the direction's axis buttons and the sine's
/// frequency; `running` says whether a probe is on. Returns what to do (applied by the app in one place).
pub fn probe_ui(ui: &mut egui::Ui, settings: &mut ProbeSettings, running: bool, arm_name: &str) -> Option<ProbeIntent> {
    let before = *settings;
    let mut on = running;
    ui.checkbox(&mut on, format!("probe: {} the {arm_name} hand", settings.kind.verb()))
        .on_hover_text("a known force or torque at the end effector; drag the arrow's tip in the view to aim it");
    ui.horizontal(|ui| {
        for kind in [ProbeKind::Push, ProbeKind::Twist] {
            ui.radio_value(&mut settings.kind, kind, kind.label());
        }
    });
    ui.horizontal(|ui| {
        for profile in ProbeProfile::ALL {
            ui.radio_value(&mut settings.profile, profile, profile.label());
        }
    });
    match settings.kind {
        ProbeKind::Push => ui.add(
            egui::Slider::new(&mut settings.magnitude_n, 0.0..=MAX_PROBE_FORCE_N)
                .text("probe |F| (N)")
                .max_decimals(1),
        ),
        ProbeKind::Twist => ui.add(
            egui::Slider::new(&mut settings.torque_n_m, 0.0..=MAX_PROBE_TORQUE_N_M)
                .text("probe |τ| (N·m)")
                .max_decimals(2),
        ),
    };
    ui.horizontal(|ui| {
        ui.label("direction");
        for (label, v) in [
            ("+x", Vector3::x()),
            ("−x", -Vector3::x()),
            ("+y", Vector3::y()),
            ("−y", -Vector3::y()),
            ("+z", Vector3::z()),
            ("−z", -Vector3::z()),
        ] {
            if ui.small_button(label).clicked() {
                settings.direction_world = v;
            }
        }
    });
    let d = settings.direction_world;
    ui.weak(format!("u = ({:+.2}, {:+.2}, {:+.2})", d.x, d.y, d.z));
    if settings.profile == ProbeProfile::Sine {
        ui.add(
            egui::Slider::new(&mut settings.frequency_hz, PROBE_FREQUENCY_HZ)
                .logarithmic(true)
                .text("sine (Hz)"),
        );
    }
    if on != running {
        return Some(if on {
            ProbeIntent::Start(*settings)
        } else {
            ProbeIntent::Stop
        });
    }
    (running && *settings != before).then_some(ProbeIntent::Start(*settings))
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or("—".into(), f)
}

/// The readout's lines, in the app's fonts' glyphs.
pub fn readout_lines(r: &ProbeReadout) -> Vec<String> {
    let mm = |v: f64| format!("{:.2} mm", Num(1e3 * v));
    if r.kind == ProbeKind::Twist {
        return twist_lines(r, mm);
    }
    let mut lines = vec![
        format!("F now {:.2} N", Num(r.force_now_n.norm())),
        format!(
            "along u: moved {} (predicted C_x F: {})",
            mm(r.along_m),
            opt(r.predicted_along_m, mm)
        ),
        format!(
            "stiffness along u: {} N/m measured, {} N/m predicted{}",
            opt(r.measured_stiffness_n_per_m, |k| format!("{:.1}", Num(k))),
            opt(r.predicted_stiffness_n_per_m, |k| format!("{:.1}", Num(k))),
            if r.settled { "" } else { " (settling)" }
        ),
    ];
    if let Some(step) = r.step {
        lines.push(format!(
            "step: overshoot {:.1} % (predicted {}), ζ {} (predicted {})",
            Num(100.0 * step.overshoot),
            opt(r.predicted_overshoot, |o| format!("{:.1} %", Num(100.0 * o))),
            opt(step.zeta_overshoot, |z| format!("{:.3}", Num(z))),
            opt(r.predicted_zeta, |z| format!("{:.3}", Num(z)))
        ));
        lines.push(format!(
            "ω_n {} rad/s (predicted {})",
            opt(step.omega_n, |w| format!("{:.2}", Num(w))),
            opt(r.predicted_omega_n_rad_per_s, |w| format!("{:.2}", Num(w)))
        ));
    } else {
        lines.push(format!(
            "predicted: ζ {}, ω_n {} rad/s",
            opt(r.predicted_zeta, |z| format!("{:.3}", Num(z))),
            opt(r.predicted_omega_n_rad_per_s, |w| format!("{:.2}", Num(w)))
        ));
    }
    lines
}

/// The arrow's tip handle (points).
pub const HANDLE_RADIUS_PX: f32 = 7.0;

/// The probe's arrow from the hand `a` to the tip `b` (screen points), an arrowhead and the tip's handle
/// (brighter while `hot`).
pub fn paint_arrow(painter: &egui::Painter, a: egui::Pos2, b: egui::Pos2, hot: bool) {
    let stroke = egui::Stroke::new(3.0, PROBE_COLOR);
    painter.line_segment([a, b], stroke);
    let dir = (b - a).normalized();
    if dir.x.is_finite() && dir.y.is_finite() {
        let side = egui::vec2(-dir.y, dir.x);
        let head = 12.0;
        let base = b - dir * head;
        painter.add(egui::Shape::convex_polygon(
            vec![b, base + side * head * 0.45, base - side * head * 0.45],
            PROBE_COLOR,
            egui::Stroke::NONE,
        ));
    }
    let fill = if hot {
        egui::Color32::WHITE
    } else {
        egui::Color32::from_rgba_unmultiplied(255, 80, 40, 90)
    };
    painter.circle(b, HANDLE_RADIUS_PX, fill, stroke);
}

/// A twist's readout lines (the push's are [`readout_lines`]).
fn twist_lines(r: &ProbeReadout, mm: impl Fn(f64) -> String) -> Vec<String> {
    let mrad = |v: f64| format!("{:.2} mrad", Num(1e3 * v));
    // the rotation about the torque's axis (u = τ / |τ| while it acts; the whole angle before)
    let about_u = |t: &Vector3<f64>| r.torque_now_n_m.try_normalize(1e-12).map_or(t.norm(), |u| u.dot(t));
    let mut lines = vec![
        format!("τ now {:.3} N·m", Num(r.torque_now_n_m.norm())),
        format!(
            "about u: turned {} (predicted {})",
            mrad(about_u(&r.rotation_rad)),
            opt(r.predicted_rotation_rad.as_ref().map(about_u), mrad)
        ),
        format!(
            "the hand moved {} (predicted {})",
            mm(r.displacement_m.norm()),
            opt(r.predicted_displacement_m.map(|d| d.norm()), mm)
        ),
        format!(
            "rotational stiffness about u: {} N·m/rad measured, {} predicted{}",
            opt(r.measured_rotational_stiffness_n_m_per_rad, |k| format!(
                "{:.2}",
                Num(k)
            )),
            opt(r.predicted_rotational_stiffness_n_m_per_rad, |k| format!(
                "{:.2}",
                Num(k)
            )),
            if r.settled { "" } else { " (settling)" }
        ),
    ];
    if let Some(step) = r.step {
        lines.push(format!(
            "step: overshoot {:.1} %, ζ {}",
            Num(100.0 * step.overshoot),
            opt(step.zeta_overshoot, |z| format!("{:.3}", Num(z)))
        ));
    }
    lines
}
