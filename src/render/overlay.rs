//! What a person needs to read the controller, drawn over the robot: per arm the virtual target p0 (a sphere),
//! the actual end-effector point, the spring between them, the frames R_c and R_d as axis triads, the path ahead
//! and a fading trail of the path behind; links whose joint is near a limit are tinted (see [`limit_proximity`]);
//! on request the end-effector ellipsoids ([`OverlayState::ellipsoids`]: stiffness, damping, manipulability,
//! inertia), each scaled to a fixed pixel size with its values in a legend ([`ellipsoid_legend`]).
//!
//! Everything is sized in pixels (points by radius, lines by width, triads by a world length clamped to a pixel
//! range), so it stays readable at any zoom. The CPU side here builds plain instance lists; the GPU side
//! ([`OverlayPipelines`], `shaders/overlay.wgsl`) expands them into screen-space quads. Parts hidden behind the
//! robot are drawn faintly ([`HIDDEN_ALPHA`]) instead of vanishing.

use super::camera::OrbitCamera;
use crate::Model;
use crate::analysis::{ArmEllipsoids, Ellipsoid, EllipsoidKind, PerEllipsoid, Refusal};
use crate::control::TermKind;
use crate::dynamics;
use crate::simulation::Simulation;
use nalgebra::{Matrix3, Vector3};
use std::collections::VecDeque;

/// Opacity factor for overlay parts behind scene geometry.
pub const HIDDEN_ALPHA: f64 = 0.3;
/// Virtual target sphere radius, actual end-effector point radius (pixels).
pub const TARGET_RADIUS_PX: f32 = 7.0;
pub const ACTUAL_RADIUS_PX: f32 = 4.5;
pub const SPRING_WIDTH_PX: f32 = 2.5;
pub const PATH_WIDTH_PX: f32 = 2.0;
pub const TRAIL_WIDTH_PX: f32 = 2.5;
/// Axis triads: the world length, clamped so each axis spans this many pixels at least / at most.
pub const TRIAD_LENGTH_M: f32 = 0.12;
pub const TRIAD_MIN_PX: f32 = 40.0;
pub const TRIAD_MAX_PX: f32 = 110.0;
/// How far ahead the path preview reaches (s), and its number of samples.
pub const PATH_HORIZON_S: f64 = 2.0;
pub const PATH_SAMPLES: usize = 80;
/// A joint within this fraction of its range from a limit starts to tint its link (full tint at the limit).
pub const LIMIT_MARGIN_FRACTION: f64 = 0.05;
/// Colour a link takes at its joint's limit (sRGB-like, as MJCF rgba; violet, since Baxter's links are red and grey), and
/// how much of it.
pub const LIMIT_TINT_RGB: [f32; 3] = [0.85, 0.2, 1.0];
pub const LIMIT_TINT_MAX: f32 = 0.8;

/// Colours (sRGB-like rgba, as MJCF).
pub const TARGET_COLOR: [f32; 4] = [1.0, 0.78, 0.1, 1.0];
pub const ACTUAL_COLOR: [f32; 4] = [0.95, 0.95, 0.98, 1.0];
pub const SPRING_COLOR: [f32; 4] = [1.0, 0.55, 0.15, 1.0];
pub const PATH_COLOR: [f32; 4] = [1.0, 0.78, 0.1, 0.75];
pub const TRAIL_COLOR: [f32; 4] = [0.35, 0.85, 1.0, 0.9];
/// Axis colours x, y, z: the actual frame R_c saturated, the desired R_d pale.
pub const AXIS_COLORS: [[f32; 4]; 3] = [[0.95, 0.2, 0.2, 1.0], [0.25, 0.85, 0.25, 1.0], [0.25, 0.45, 1.0, 1.0]];
pub const AXIS_COLORS_DESIRED: [[f32; 4]; 3] = [[1.0, 0.65, 0.65, 0.85], [0.7, 1.0, 0.7, 0.85], [0.7, 0.8, 1.0, 0.85]];

/// End-effector ellipsoids ([`crate::analysis::ellipsoids`]): each drawn as its three principal ellipses, scaled
/// so that its largest semi-axis spans this many pixels (its values and units go in a legend: quantities of
/// different units share no scale), with this many segments per ellipse and this line width.
pub const ELLIPSOID_LARGEST_PX: f32 = 90.0;
pub const ELLIPSOID_SEGMENTS: usize = 48;
pub const ELLIPSOID_WIDTH_PX: f32 = 2.0;

/// The colour of each ellipsoid kind (commanded ones paler than the effective ones of the same quantity).
pub fn ellipsoid_color(kind: EllipsoidKind) -> [f32; 4] {
    match kind {
        EllipsoidKind::CommandedStiffness => [0.6, 0.9, 1.0, 0.8],
        EllipsoidKind::Stiffness => [0.1, 0.75, 1.0, 1.0],
        EllipsoidKind::CommandedDamping => [0.7, 1.0, 0.7, 0.8],
        EllipsoidKind::Damping => [0.2, 0.9, 0.3, 1.0],
        EllipsoidKind::Manipulability => [1.0, 0.3, 0.85, 1.0],
        EllipsoidKind::Inertia => [1.0, 0.6, 0.1, 1.0],
    }
}

/// A screen-facing disc shaded as a sphere, as `PointIn` in shaders/overlay.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlayPoint {
    /// xyz: centre (world, m); w: radius (pixels).
    pub center: [f32; 4],
    pub color: [f32; 4],
}

/// A line segment of constant pixel width, colour interpolated from `a` to `b`, as `SegmentIn` in the shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlaySegment {
    /// xyz: start (world, m); w: width (pixels).
    pub a: [f32; 4],
    /// xyz: end (world, m).
    pub b: [f32; 4],
    pub color_a: [f32; 4],
    pub color_b: [f32; 4],
}

/// One frame's overlay instances. Cleared and refilled each frame; the vectors keep their capacity, so a steady
/// scene allocates nothing. Non-finite positions are skipped: nothing NaN is ever drawn.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlays {
    pub points: Vec<OverlayPoint>,
    pub segments: Vec<OverlaySegment>,
}

fn finite(p: &Vector3<f64>) -> bool {
    p.iter().all(|v| v.is_finite())
}

fn xyzw(p: &Vector3<f64>, w: f32) -> [f32; 4] {
    [p.x as f32, p.y as f32, p.z as f32, w]
}

impl Overlays {
    pub fn clear(&mut self) {
        self.points.clear();
        self.segments.clear();
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty() && self.segments.is_empty()
    }

    pub fn point(&mut self, p_world: &Vector3<f64>, radius_px: f32, color: [f32; 4]) {
        if finite(p_world) {
            self.points.push(OverlayPoint {
                center: xyzw(p_world, radius_px),
                color,
            });
        }
    }

    pub fn segment(
        &mut self,
        a_world: &Vector3<f64>,
        b_world: &Vector3<f64>,
        width_px: f32,
        color_a: [f32; 4],
        color_b: [f32; 4],
    ) {
        if finite(a_world) && finite(b_world) {
            self.segments.push(OverlaySegment {
                a: xyzw(a_world, width_px),
                b: xyzw(b_world, 0.0),
                color_a,
                color_b,
            });
        }
    }

    /// A polyline through `points`; `alpha(i, n)` scales the opacity at vertex i of n (e.g. a fade).
    pub fn polyline<'a>(
        &mut self,
        points: impl IntoIterator<Item = &'a Vector3<f64>>,
        n: usize,
        width_px: f32,
        color: [f32; 4],
        alpha: impl Fn(usize, usize) -> f32,
    ) {
        let faded = |i: usize| {
            let mut c = color;
            c[3] *= alpha(i, n).clamp(0.0, 1.0);
            c
        };
        let mut prev: Option<(usize, &Vector3<f64>)> = None;
        for (i, p) in points.into_iter().enumerate() {
            if let Some((j, q)) = prev {
                self.segment(q, p, width_px, faded(j), faded(i));
            }
            prev = Some((i, p));
        }
    }

    /// Axes of the frame `r_world` (columns x, y, z) at `origin`, each `length_m` long.
    pub fn triad(
        &mut self,
        origin: &Vector3<f64>,
        r_world: &Matrix3<f64>,
        length_m: f64,
        width_px: f32,
        colors: [[f32; 4]; 3],
    ) {
        for (axis, color) in colors.into_iter().enumerate() {
            let tip = origin + length_m * r_world.column(axis);
            self.segment(origin, &tip, width_px, color, color);
        }
    }
}

impl Overlays {
    /// The wireframe of an ellipsoid: its three principal ellipses, scaled so that its largest semi-axis is
    /// `largest_m` long in the world (the others in proportion). Non-finite or non-positive values draw nothing.
    pub fn ellipsoid(&mut self, e: &Ellipsoid, largest_m: f64, width_px: f32, color: [f32; 4]) {
        let big = e.semi_axes[0];
        if !(big.is_finite() && big > 0.0 && largest_m.is_finite() && largest_m > 0.0) {
            return;
        }
        let r = e.semi_axes.map(|s| s / big * largest_m);
        let c = e.centre_world_m;
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let at = |k: usize| {
                let phi = std::f64::consts::TAU * k as f64 / ELLIPSOID_SEGMENTS as f64;
                c + e.axes_world[i] * (r[i] * phi.cos()) + e.axes_world[j] * (r[j] * phi.sin())
            };
            for k in 0..ELLIPSOID_SEGMENTS {
                self.segment(&at(k), &at(k + 1), width_px, color, color);
            }
        }
    }
}

/// The last positions of an end effector, oldest first, at most `capacity` of them (a ring buffer: no growth).
#[derive(Debug, Clone, PartialEq)]
pub struct Trail {
    points: VecDeque<Vector3<f64>>,
    capacity: usize,
    /// A new point is kept only this far (m) from the last one, so a resting arm does not fill the trail.
    pub min_spacing_m: f64,
}

impl Trail {
    /// Two seconds of a 1 kHz run sampled every ~10 ms, by default.
    pub const DEFAULT_CAPACITY: usize = 240;

    pub fn new(capacity: usize) -> Self {
        Self {
            points: VecDeque::with_capacity(capacity),
            capacity: capacity.max(1),
            min_spacing_m: 2e-3,
        }
    }

    pub fn push(&mut self, p_world: &Vector3<f64>) {
        if !finite(p_world) {
            return;
        }
        if self
            .points
            .back()
            .is_some_and(|last| (last - p_world).norm() < self.min_spacing_m)
        {
            return;
        }
        if self.points.len() == self.capacity {
            self.points.pop_front();
        }
        self.points.push_back(*p_world);
    }

    pub fn clear(&mut self) {
        self.points.clear();
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn iter(&self) -> impl Iterator<Item = &Vector3<f64>> {
        self.points.iter()
    }
}

impl Default for Trail {
    fn default() -> Self {
        Self::new(Self::DEFAULT_CAPACITY)
    }
}

/// World length of a triad axis at `p_world`: [`TRIAD_LENGTH_M`] clamped to [[`TRIAD_MIN_PX`], [`TRIAD_MAX_PX`]]
/// pixels of a viewport `viewport_h_px` high.
pub fn triad_length_m(camera: &OrbitCamera, p_world: &Vector3<f64>, viewport_h_px: f32) -> f64 {
    let m_per_px = metres_per_pixel(camera, p_world, viewport_h_px);
    TRIAD_LENGTH_M.clamp(TRIAD_MIN_PX * m_per_px, TRIAD_MAX_PX * m_per_px) as f64
}

/// The world length one pixel spans at the depth of `p_world`, in a viewport `viewport_h_px` high (the
/// perspective camera's 2 d tan(fov/2) / height).
pub fn metres_per_pixel(camera: &OrbitCamera, p_world: &Vector3<f64>, viewport_h_px: f32) -> f32 {
    let p = p_world.cast::<f32>();
    let depth_m = (p - camera.eye()).dot(&-camera.eye_direction()).max(camera.near_m);
    2.0 * depth_m * (0.5 * camera.fov_y_rad).tan() / viewport_h_px.max(1.0)
}

/// One line per arm and shown ellipsoid: its semi-axis values with their unit and axes, or why it is not
/// drawn (a legend for the headless renderer; the app shows the same on hover).
pub fn ellipsoid_legend(
    sim: &Simulation,
    readout: &[PerEllipsoid<Result<Ellipsoid, Refusal>>],
    kinds: &[EllipsoidKind],
) -> Vec<String> {
    let mut lines = Vec::new();
    for (arm, per) in sim.arms.iter().zip(readout) {
        for &kind in kinds {
            let line = match &per[kind] {
                Ok(e) => {
                    let axes: Vec<String> = (0..3)
                        .map(|i| {
                            let a = e.axes_world[i];
                            format!("{:.4e} along ({:+.3}, {:+.3}, {:+.3})", e.semi_axes[i], a.x, a.y, a.z)
                        })
                        .collect();
                    format!("{} {} ({}): {}", arm.name(), kind.label(), e.unit(), axes.join("; "))
                }
                Err(why) => format!("{} {}: not drawn: {why}", arm.name(), kind.label()),
            };
            lines.push(line);
        }
    }
    lines
}

/// How close each body's actuated joints are to a limit: 0 when every such joint of the body is farther than
/// [`LIMIT_MARGIN_FRACTION`] of its range from both ends, rising linearly to 1 at a limit (or past it). Joints
/// without an actuator are left out: Baxter's passive gripper fingers rest on their limits by design. `out` is
/// indexed by body and resized to the model's bodies.
pub fn limit_proximity(model: &Model, qpos: &[f64], out: &mut Vec<f32>) {
    out.clear();
    out.resize(model.bodies.len(), 0.0);
    for actuator in &model.actuators {
        let Some(joint) = actuator.joint().and_then(|j| model.joints.get(j)) else {
            continue;
        };
        let (Some((lo, hi)), Some(&q)) = (joint.range, qpos.get(joint.qpos_adr)) else {
            continue;
        };
        let margin = LIMIT_MARGIN_FRACTION * (hi - lo);
        if margin.is_nan() || margin <= 0.0 || !q.is_finite() {
            continue;
        }
        let gap = (q - lo).min(hi - q);
        let closeness = (1.0f64 - gap / margin).clamp(0.0, 1.0) as f32;
        if let Some(slot) = out.get_mut(joint.body) {
            *slot = slot.max(closeness);
        }
    }
}

/// `rgba` tinted towards [`LIMIT_TINT_RGB`] by `closeness` (0..1).
pub fn tint(rgba: [f32; 4], closeness: f32) -> [f32; 4] {
    let k = LIMIT_TINT_MAX * closeness.clamp(0.0, 1.0);
    [
        rgba[0] + k * (LIMIT_TINT_RGB[0] - rgba[0]),
        rgba[1] + k * (LIMIT_TINT_RGB[1] - rgba[1]),
        rgba[2] + k * (LIMIT_TINT_RGB[2] - rgba[2]),
        rgba[3],
    ]
}

/// What each arm shows, from its active terms: with a point target (position impedance or operational space
/// control) p0, the actual point, the spring and the path ahead; with orientation impedance R_c and R_d (both at
/// the end effector, so they can be compared); the trail whenever one is given. `trails` is indexed like
/// `sim.arms` (missing entries draw no trail); `path_scratch` is reused for the path samples.
pub fn simulation_overlays(
    sim: &Simulation,
    trails: &[Trail],
    camera: &OrbitCamera,
    viewport_h_px: f32,
    path_scratch: &mut Vec<Vector3<f64>>,
    out: &mut Overlays,
) {
    out.clear();
    let t = sim.time();
    for (i, arm) in sim.arms.iter().enumerate() {
        let ctl = &arm.controller;
        let p_actual = sim.engine.data.site_xpos[ctl.arm.site];
        let r_actual = sim.engine.data.site_xmat[ctl.arm.site];
        if let Some(trail) = trails.get(i) {
            out.polyline(trail.iter(), trail.len(), TRAIL_WIDTH_PX, TRAIL_COLOR, |k, n| {
                (k + 1) as f32 / n.max(1) as f32
            });
        }
        let point = ctl.is_enabled(TermKind::Position) || ctl.is_enabled(TermKind::OperationalSpace);
        if point {
            arm.point_target.preview(t, PATH_HORIZON_S, PATH_SAMPLES, path_scratch);
            out.polyline(
                path_scratch.iter(),
                path_scratch.len(),
                PATH_WIDTH_PX,
                PATH_COLOR,
                |k, n| 1.0 - 0.8 * k as f32 / n.max(1) as f32,
            );
            out.segment(&p_actual, &arm.p0.p, SPRING_WIDTH_PX, SPRING_COLOR, SPRING_COLOR);
        }
        if ctl.is_enabled(TermKind::Orientation) {
            let length_m = triad_length_m(camera, &p_actual, viewport_h_px);
            out.triad(&p_actual, &arm.r_d, 1.25 * length_m, 2.0, AXIS_COLORS_DESIRED);
            out.triad(&p_actual, &r_actual, length_m, 3.5, AXIS_COLORS);
        }
        if point {
            out.point(&arm.p0.p, TARGET_RADIUS_PX, TARGET_COLOR);
            out.point(&p_actual, ACTUAL_RADIUS_PX, ACTUAL_COLOR);
        }
    }
}

/// The overlays of one view of a running simulation: a trail per arm fed by [`OverlayState::observe`] (call it
/// after every step, or as often as convenient), and the frame's instances built by [`OverlayState::build`].
#[derive(Debug, Clone)]
pub struct OverlayState {
    /// Draw the overlays at all (the limit tint is the scene's [`super::SceneRenderer::tint_limits`]).
    pub enabled: bool,
    pub trails: Vec<Trail>,
    /// The end-effector ellipsoids to draw at every arm (none by default). They need the mass matrix's factor
    /// at the drawn state (`step1` or `fwd_position`).
    pub ellipsoids: Vec<EllipsoidKind>,
    /// Each arm's ellipsoids (or why not) at the last [`Self::build`] that drew some, for a legend.
    pub ellipsoid_readout: Vec<PerEllipsoid<Result<Ellipsoid, Refusal>>>,
    analysis: Vec<ArmEllipsoids>,
    overlays: Overlays,
    path: Vec<Vector3<f64>>,
}

impl OverlayState {
    pub fn new(sim: &Simulation) -> Self {
        Self {
            enabled: true,
            trails: vec![Trail::default(); sim.arms.len()],
            ellipsoids: Vec::new(),
            ellipsoid_readout: Vec::new(),
            analysis: sim
                .arms
                .iter()
                .map(|a| ArmEllipsoids::new(&a.controller, &sim.engine.model))
                .collect(),
            overlays: Overlays::default(),
            path: Vec::with_capacity(PATH_SAMPLES),
        }
    }

    /// Bring `sim`'s state up to date for drawing it: its kinematics and, while ellipsoids are shown, M's
    /// factor (the inertia ellipsoid needs it at the drawn state). The next step recomputes both itself, so
    /// this changes nothing the simulation computes.
    pub fn prepare(&self, sim: &mut Simulation) {
        let (model, data) = (&sim.engine.model, &mut sim.engine.data);
        dynamics::forward_kinematics(model, data);
        if self.enabled && !self.ellipsoids.is_empty() {
            dynamics::crba(model, data);
            dynamics::factor_ltdl(&data.paths, &data.qm, None, &mut data.qld);
        }
    }

    /// Add each arm's end-effector position to its trail.
    pub fn observe(&mut self, sim: &Simulation) {
        for (trail, arm) in self.trails.iter_mut().zip(&sim.arms) {
            trail.push(&sim.engine.data.site_xpos[arm.controller.arm.site]);
        }
    }

    /// Forget the trails (after a reset).
    pub fn reset(&mut self) {
        self.trails.iter_mut().for_each(Trail::clear);
    }

    /// This frame's overlays (empty when disabled).
    pub fn build(&mut self, sim: &Simulation, camera: &OrbitCamera, viewport_h_px: f32) -> &Overlays {
        if self.enabled {
            simulation_overlays(
                sim,
                &self.trails,
                camera,
                viewport_h_px,
                &mut self.path,
                &mut self.overlays,
            );
            if !self.ellipsoids.is_empty() {
                self.ellipsoid_readout.clear();
                for (arm, analysis) in sim.arms.iter().zip(&mut self.analysis) {
                    let per = analysis
                        .compute(&sim.engine.model, &sim.engine.data, &arm.controller)
                        .ellipsoids();
                    for &kind in &self.ellipsoids {
                        if let Ok(e) = &per[kind] {
                            let largest_m = f64::from(
                                ELLIPSOID_LARGEST_PX * metres_per_pixel(camera, &e.centre_world_m, viewport_h_px),
                            );
                            self.overlays
                                .ellipsoid(e, largest_m, ELLIPSOID_WIDTH_PX, ellipsoid_color(kind));
                        }
                    }
                    self.ellipsoid_readout.push(per);
                }
            }
        } else {
            self.overlays.clear();
        }
        &self.overlays
    }
}

/// Per-instance layouts and the four overlay pipelines (points and segments, each drawn once where visible and
/// once, faintly, where hidden) for a render pass of the scene's colour format, depth and sample count.
pub struct OverlayPipelines {
    points_visible: wgpu::RenderPipeline,
    points_hidden: wgpu::RenderPipeline,
    segments_visible: wgpu::RenderPipeline,
    segments_hidden: wgpu::RenderPipeline,
    points: wgpu::Buffer,
    segments: wgpu::Buffer,
    point_capacity: usize,
    segment_capacity: usize,
    point_count: u32,
    segment_count: u32,
}

fn instance_buffer(device: &wgpu::Device, label: &str, bytes: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl OverlayPipelines {
    pub const INITIAL_CAPACITY: usize = 1024;

    pub fn new(
        device: &wgpu::Device,
        globals_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("overlay.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                super::scene::shader_source(include_str!("../../shaders/overlay.wgsl")).into(),
            ),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay"),
            bind_group_layouts: &[Some(globals_layout)],
            immediate_size: 0,
        });
        let point_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let segment_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4];
        let pipeline =
            |label: &str, vs: &str, fs: &str, stride: usize, attrs: &[wgpu::VertexAttribute], hidden: bool| {
                let constants = [
                    ("hidden_alpha", if hidden { HIDDEN_ALPHA } else { 1.0 }),
                    ("encode_srgb", super::scene::encode_srgb(color_format)),
                ];
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: stride as u64,
                            step_mode: wgpu::VertexStepMode::Instance,
                            attributes: attrs,
                        })],
                    },
                    primitive: wgpu::PrimitiveState {
                        topology: wgpu::PrimitiveTopology::TriangleList,
                        cull_mode: None,
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: depth_format,
                        depth_write_enabled: Some(false),
                        depth_compare: Some(if hidden {
                            wgpu::CompareFunction::Greater
                        } else {
                            wgpu::CompareFunction::LessEqual
                        }),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: wgpu::MultisampleState {
                        count: sample_count,
                        ..Default::default()
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some(fs),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            ..Default::default()
                        },
                        targets: &[Some(wgpu::ColorTargetState {
                            format: color_format,
                            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
        let ps = std::mem::size_of::<OverlayPoint>();
        let ss = std::mem::size_of::<OverlaySegment>();
        Self {
            points_visible: pipeline("overlay points", "vs_point", "fs_point", ps, &point_attrs, false),
            points_hidden: pipeline("overlay points hidden", "vs_point", "fs_point", ps, &point_attrs, true),
            segments_visible: pipeline(
                "overlay segments",
                "vs_segment",
                "fs_segment",
                ss,
                &segment_attrs,
                false,
            ),
            segments_hidden: pipeline(
                "overlay segments hidden",
                "vs_segment",
                "fs_segment",
                ss,
                &segment_attrs,
                true,
            ),
            points: instance_buffer(device, "overlay points", Self::INITIAL_CAPACITY * ps),
            segments: instance_buffer(device, "overlay segments", Self::INITIAL_CAPACITY * ss),
            point_capacity: Self::INITIAL_CAPACITY,
            segment_capacity: Self::INITIAL_CAPACITY,
            point_count: 0,
            segment_count: 0,
        }
    }

    /// Upload this frame's overlays; the buffers grow (to the next power of two) only when a frame needs more.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, overlays: &Overlays) {
        let (np, ns) = (overlays.points.len(), overlays.segments.len());
        if np > self.point_capacity {
            self.point_capacity = np.next_power_of_two();
            self.points = instance_buffer(
                device,
                "overlay points",
                self.point_capacity * std::mem::size_of::<OverlayPoint>(),
            );
        }
        if ns > self.segment_capacity {
            self.segment_capacity = ns.next_power_of_two();
            self.segments = instance_buffer(
                device,
                "overlay segments",
                self.segment_capacity * std::mem::size_of::<OverlaySegment>(),
            );
        }
        if np > 0 {
            queue.write_buffer(&self.points, 0, bytemuck::cast_slice(&overlays.points));
        }
        if ns > 0 {
            queue.write_buffer(&self.segments, 0, bytemuck::cast_slice(&overlays.segments));
        }
        self.point_count = np as u32;
        self.segment_count = ns as u32;
    }

    /// Draw after the scene (globals bound at group 0): hidden parts faintly, then visible parts, lines under points.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        for (pipelines, buffer, count) in [
            (
                [&self.segments_hidden, &self.segments_visible],
                &self.segments,
                self.segment_count,
            ),
            (
                [&self.points_hidden, &self.points_visible],
                &self.points,
                self.point_count,
            ),
        ] {
            if count == 0 {
                continue;
            }
            for pipeline in pipelines {
                pass.set_pipeline(pipeline);
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(0..6, 0..count);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_non_finite_is_kept() {
        let mut o = Overlays::default();
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        let p = Vector3::new(0.1, 0.2, 0.3);
        o.point(&nan, 3.0, TARGET_COLOR);
        o.segment(&p, &nan, 2.0, SPRING_COLOR, SPRING_COLOR);
        o.triad(&p, &Matrix3::from_element(f64::INFINITY), 0.1, 2.0, AXIS_COLORS);
        assert!(o.is_empty(), "{o:?}");
        o.point(&p, 3.0, TARGET_COLOR);
        assert_eq!(o.points.len(), 1);
        assert_eq!(o.points[0].center, [0.1, 0.2, 0.3, 3.0]);
    }

    #[test]
    fn polyline_fades_per_vertex() {
        let pts: Vec<Vector3<f64>> = (0..5).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
        let mut o = Overlays::default();
        o.polyline(pts.iter(), pts.len(), 2.0, [1.0, 1.0, 1.0, 0.8], |i, n| {
            i as f32 / (n - 1) as f32
        });
        assert_eq!(o.segments.len(), 4);
        assert_eq!(o.segments[0].color_a[3], 0.0);
        assert!((o.segments[3].color_b[3] - 0.8).abs() < 1e-6);
        assert!((o.segments[1].color_b[3] - 0.4).abs() < 1e-6);
        assert_eq!(o.segments[2].a[..3], [2.0, 0.0, 0.0]);
    }

    #[test]
    fn trail_is_a_bounded_ring_that_skips_tiny_moves() {
        let mut trail = Trail::new(4);
        for i in 0..10 {
            trail.push(&Vector3::new(0.01 * i as f64, 0.0, 0.0));
            trail.push(&Vector3::new(0.01 * i as f64 + 1e-4, 0.0, 0.0)); // under min_spacing_m: dropped
        }
        assert_eq!(trail.len(), 4);
        let xs: Vec<f64> = trail.iter().map(|p| p.x).collect();
        for (x, expect) in xs.iter().zip([0.06, 0.07, 0.08, 0.09]) {
            assert!((x - expect).abs() < 1e-12, "{xs:?}");
        }
        trail.push(&Vector3::new(f64::NAN, 0.0, 0.0));
        assert_eq!(trail.len(), 4);
    }

    #[test]
    fn triad_length_is_clamped_in_pixels() {
        let mut cam = OrbitCamera::default();
        let p = cam.target.cast::<f64>();
        let h = 720.0;
        cam.distance_m = 1.5; // 0.12 m ≈ 79 px here, inside [40, 110]
        let px = |cam: &OrbitCamera, len: f64| {
            let m_per_px = 2.0 * cam.distance_m as f64 * (0.5 * cam.fov_y_rad as f64).tan() / h as f64;
            len / m_per_px
        };
        assert!(
            (triad_length_m(&cam, &p, h) - TRIAD_LENGTH_M as f64).abs() < 1e-9,
            "default view: world length"
        );
        cam.distance_m = 60.0;
        assert!(
            (px(&cam, triad_length_m(&cam, &p, h)) - TRIAD_MIN_PX as f64).abs() < 1e-3,
            "far: min pixels"
        );
        cam.distance_m = 0.2;
        assert!(
            (px(&cam, triad_length_m(&cam, &p, h)) - TRIAD_MAX_PX as f64).abs() < 1e-3,
            "near: max pixels"
        );
    }

    #[test]
    fn tint_is_zero_away_from_limits_and_full_at_them() {
        let model = crate::mjcf::load_str(
            crate::scenario::BAXTER_XML,
            "baxter.xml",
            std::path::Path::new("assets/baxter"),
            &Default::default(),
        )
        .unwrap()
        .model;
        let mut qpos = vec![0.0; model.nq];
        let mut prox = Vec::new();
        let j = model.joints.iter().position(|j| j.name == "right_w1").unwrap();
        let joint = &model.joints[j];
        let (lo, hi) = joint.range.unwrap();
        qpos[joint.qpos_adr] = 0.5 * (lo + hi);
        limit_proximity(&model, &qpos, &mut prox);
        assert_eq!(prox[joint.body], 0.0);
        qpos[joint.qpos_adr] = hi;
        limit_proximity(&model, &qpos, &mut prox);
        assert_eq!(prox[joint.body], 1.0);
        qpos[joint.qpos_adr] = lo + 0.5 * LIMIT_MARGIN_FRACTION * (hi - lo);
        limit_proximity(&model, &qpos, &mut prox);
        assert!((prox[joint.body] - 0.5).abs() < 1e-6, "{}", prox[joint.body]);
        assert_eq!(tint([0.2, 0.4, 0.6, 0.5], 0.0), [0.2, 0.4, 0.6, 0.5]);
        let full = tint([0.2, 0.4, 0.6, 0.5], 1.0);
        assert!((full[0] - (0.2 + LIMIT_TINT_MAX * (LIMIT_TINT_RGB[0] - 0.2))).abs() < 1e-6 && full[3] == 0.5);
    }
}
