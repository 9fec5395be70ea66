//! 3-D gizmos for the virtual target: [`TranslateGizmo`], three axis arrows at p0 (pressing on one and dragging
//! moves p0 along that world axis so that the grabbed point stays under the pointer: the closest point of the
//! pointer's ray to the axis line), and [`RotateGizmo`], three rings about p0 (dragging one turns R_d about that
//! world axis by the angle the pointer sweeps in the ring's plane).
//!
//! Why our own and not `transform-gizmo-egui`: its 0.10 release builds on egui 0.36 and 0.11 needs rustc 1.96
//! (this project is on egui 0.37 and rustc 1.95), and the core `transform-gizmo` 0.10 also requires rustc 1.96
//! (0.9 pulls a second copy of epaint 0.34). The translate case is a small piece of projective geometry, kept
//! here free of egui's input so that tests drive it with synthetic pointer states.

use crate::render::OrbitCamera;
use nalgebra::{Matrix3, Matrix4, Rotation3, Unit, Vector3, Vector4};

/// Pointer distance (points) within which an axis handle is grabbed.
pub const PICK_RADIUS_PT: f32 = 10.0;
/// Handle length as a fraction of the camera's distance to its target (constant on-screen size under zoom).
pub const HANDLE_FRACTION: f64 = 0.08;

pub const AXIS_COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 60, 60),
    egui::Color32::from_rgb(60, 200, 60),
    egui::Color32::from_rgb(70, 110, 240),
];

/// World ↔ screen for one camera and viewport rectangle (egui points, y down).
#[derive(Debug, Clone, Copy)]
pub struct Projection {
    view_proj: Matrix4<f64>,
    inverse: Matrix4<f64>,
    rect: egui::Rect,
}

impl Projection {
    pub fn new(camera: &OrbitCamera, rect: egui::Rect) -> Option<Projection> {
        let aspect = rect.width() / rect.height().max(1.0);
        let view_proj: Matrix4<f64> = camera.view_proj(aspect).cast();
        let inverse = view_proj.try_inverse()?;
        Some(Projection {
            view_proj,
            inverse,
            rect,
        })
    }

    /// The screen position of a world point, or None behind the eye.
    pub fn to_screen(&self, p_world: &Vector3<f64>) -> Option<egui::Pos2> {
        let c = self.view_proj * p_world.push(1.0);
        if c.w <= 1e-9 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        Some(egui::pos2(
            self.rect.left() + ((x + 1.0) * 0.5) as f32 * self.rect.width(),
            self.rect.top() + ((1.0 - y) * 0.5) as f32 * self.rect.height(),
        ))
    }

    /// The ray (origin on the near plane, unit direction, world frame) through a screen position.
    pub fn ray(&self, pos: egui::Pos2) -> (Vector3<f64>, Vector3<f64>) {
        let x = ((pos.x - self.rect.left()) / self.rect.width()) as f64 * 2.0 - 1.0;
        let y = 1.0 - ((pos.y - self.rect.top()) / self.rect.height()) as f64 * 2.0;
        let unproject = |z: f64| {
            let h = self.inverse * Vector4::new(x, y, z, 1.0);
            h.xyz() / h.w
        };
        let (near, far) = (unproject(0.0), unproject(1.0));
        (near, (far - near).normalize())
    }
}

/// The pointer as the gizmo needs it (synthetic in tests, from egui in the app).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointerInput {
    pub pos: Option<egui::Pos2>,
    /// The primary button went down this frame.
    pub pressed: bool,
    /// The primary button is held.
    pub down: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Drag {
    axis: usize,
    p_start_world: Vector3<f64>,
    s_grab_m: f64,
}

/// What one frame of interaction gave.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GizmoOutput {
    /// The axis under the pointer (or being dragged).
    pub hot_axis: Option<usize>,
    /// A drag is in progress (the view's camera should not move).
    pub dragging: bool,
    /// Where p0 is now, while dragging.
    pub p_world: Option<Vector3<f64>>,
    /// The drag ended this frame.
    pub released: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct TranslateGizmo {
    drag: Option<Drag>,
}

/// Parameter s of the point on the line `p + s·u` closest to the ray `o + t·d` (None when nearly parallel).
fn closest_on_axis(p: &Vector3<f64>, u: &Vector3<f64>, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<f64> {
    let w = p - o;
    let (a, b, c) = (u.dot(u), u.dot(d), d.dot(d));
    let (dd, e) = (u.dot(&w), d.dot(&w));
    let den = a * c - b * b;
    (den.abs() > 1e-9 * a * c).then(|| (b * e - c * dd) / den)
}

fn distance_to_segment(q: egui::Pos2, a: egui::Pos2, b: egui::Pos2) -> f32 {
    let ab = b - a;
    let t = ((q - a).dot(ab) / ab.length_sq().max(1e-6)).clamp(0.0, 1.0);
    (a + t * ab - q).length()
}

impl TranslateGizmo {
    pub fn handle_length_m(camera: &OrbitCamera) -> f64 {
        HANDLE_FRACTION * camera.distance_m as f64
    }

    pub fn is_dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// The axis handle whose on-screen segment is nearest the pointer, within [`PICK_RADIUS_PT`].
    pub fn pick(proj: &Projection, p_world: &Vector3<f64>, length_m: f64, pos: egui::Pos2) -> Option<usize> {
        let origin = proj.to_screen(p_world)?;
        (0..3)
            .filter_map(|axis| {
                let tip = proj.to_screen(&(p_world + length_m * Vector3::ith(axis, 1.0)))?;
                let d = distance_to_segment(pos, origin, tip);
                (d <= PICK_RADIUS_PT).then_some((axis, d))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(axis, _)| axis)
    }

    /// One frame: start a drag on a handle when the button goes down over it, move p0 along the axis while held,
    /// end when released.
    pub fn update(
        &mut self,
        proj: &Projection,
        p_world: &Vector3<f64>,
        length_m: f64,
        input: PointerInput,
    ) -> GizmoOutput {
        let mut out = GizmoOutput::default();
        if let Some(drag) = self.drag {
            if !input.down {
                self.drag = None;
                out.released = true;
                return out;
            }
            out.hot_axis = Some(drag.axis);
            out.dragging = true;
            if let Some(pos) = input.pos {
                let u = Vector3::ith(drag.axis, 1.0);
                let (o, d) = proj.ray(pos);
                if let Some(s) = closest_on_axis(&drag.p_start_world, &u, &o, &d) {
                    let p = drag.p_start_world + (s - drag.s_grab_m) * u;
                    if p.iter().all(|x| x.is_finite()) {
                        out.p_world = Some(p);
                    }
                }
            }
            return out;
        }
        let Some(pos) = input.pos else { return out };
        out.hot_axis = Self::pick(proj, p_world, length_m, pos);
        if input.pressed
            && let Some(axis) = out.hot_axis
        {
            let u = Vector3::ith(axis, 1.0);
            let (o, d) = proj.ray(pos);
            if let Some(s) = closest_on_axis(p_world, &u, &o, &d) {
                self.drag = Some(Drag {
                    axis,
                    p_start_world: *p_world,
                    s_grab_m: s,
                });
                out.dragging = true;
                out.p_world = Some(*p_world);
            }
        }
        out
    }

    /// Draw the three arrows (the hot one thicker) with egui's painter.
    pub fn paint(
        painter: &egui::Painter,
        proj: &Projection,
        p_world: &Vector3<f64>,
        length_m: f64,
        hot: Option<usize>,
    ) {
        let Some(origin) = proj.to_screen(p_world) else { return };
        for (axis, color) in AXIS_COLORS.iter().enumerate() {
            let Some(tip) = proj.to_screen(&(p_world + length_m * Vector3::ith(axis, 1.0))) else {
                continue;
            };
            let width = if hot == Some(axis) { 5.0 } else { 3.0 };
            painter.line_segment([origin, tip], egui::Stroke::new(width, *color));
            painter.circle_filled(tip, width + 2.0, *color);
        }
        painter.circle_filled(origin, 4.0, egui::Color32::WHITE);
    }
}

/// Ring radius as a multiple of the arrows' length (outside them, so the two gizmos do not overlap).
pub const RING_FACTOR: f64 = 1.4;
const RING_SEGMENTS: usize = 64;

/// Where the ray `o + t·d` meets the plane through `c` with normal `n` (None when parallel or behind).
pub fn ray_plane(o: &Vector3<f64>, d: &Vector3<f64>, c: &Vector3<f64>, n: &Vector3<f64>) -> Option<Vector3<f64>> {
    let den = d.dot(n);
    if den.abs() < 1e-9 {
        return None;
    }
    let t = (c - o).dot(n) / den;
    (t > 0.0).then(|| o + t * d)
}

/// Two unit vectors spanning the plane ⊥ world axis `axis`.
fn plane_basis(axis: usize) -> (Vector3<f64>, Vector3<f64>) {
    (Vector3::ith((axis + 1) % 3, 1.0), Vector3::ith((axis + 2) % 3, 1.0))
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Turn {
    axis: usize,
    r_start: Matrix3<f64>,
    /// Unit vector from the centre to the grabbed point, in the ring's plane.
    v_grab: Vector3<f64>,
}

/// What one frame of the rotate gizmo gave.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RotateOutput {
    pub hot_axis: Option<usize>,
    pub dragging: bool,
    /// R_d now (world), while dragging.
    pub r_world: Option<Matrix3<f64>>,
    pub released: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct RotateGizmo {
    turn: Option<Turn>,
}

impl RotateGizmo {
    pub fn is_dragging(&self) -> bool {
        self.turn.is_some()
    }

    /// The ring of `axis` (radius `radius_m` about `center`) on screen, closed; points behind the eye left out.
    pub fn ring(proj: &Projection, center: &Vector3<f64>, radius_m: f64, axis: usize) -> Vec<egui::Pos2> {
        let (e1, e2) = plane_basis(axis);
        (0..=RING_SEGMENTS)
            .filter_map(|k| {
                let a = std::f64::consts::TAU * k as f64 / RING_SEGMENTS as f64;
                proj.to_screen(&(center + radius_m * (a.cos() * e1 + a.sin() * e2)))
            })
            .collect()
    }

    pub fn pick(proj: &Projection, center: &Vector3<f64>, radius_m: f64, pos: egui::Pos2) -> Option<usize> {
        (0..3)
            .filter_map(|axis| {
                let ring = Self::ring(proj, center, radius_m, axis);
                let d = ring
                    .windows(2)
                    .map(|w| distance_to_segment(pos, w[0], w[1]))
                    .fold(f32::INFINITY, f32::min);
                (d <= PICK_RADIUS_PT).then_some((axis, d))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(axis, _)| axis)
    }

    fn in_plane(proj: &Projection, center: &Vector3<f64>, axis: usize, pos: egui::Pos2) -> Option<Vector3<f64>> {
        let n = Vector3::ith(axis, 1.0);
        let (o, d) = proj.ray(pos);
        let v = ray_plane(&o, &d, center, &n)? - center;
        let v = v - v.dot(&n) * n;
        (v.norm() > 1e-9).then(|| v.normalize())
    }

    pub fn update(
        &mut self,
        proj: &Projection,
        center: &Vector3<f64>,
        r_current: &Matrix3<f64>,
        radius_m: f64,
        input: PointerInput,
    ) -> RotateOutput {
        let mut out = RotateOutput::default();
        if let Some(turn) = self.turn {
            if !input.down {
                self.turn = None;
                out.released = true;
                return out;
            }
            out.hot_axis = Some(turn.axis);
            out.dragging = true;
            if let Some(v) = input.pos.and_then(|pos| Self::in_plane(proj, center, turn.axis, pos)) {
                let n = Vector3::ith(turn.axis, 1.0);
                let angle = n.dot(&turn.v_grab.cross(&v)).atan2(turn.v_grab.dot(&v));
                let r = Rotation3::from_axis_angle(&Unit::new_unchecked(n), angle).into_inner() * turn.r_start;
                if r.iter().all(|x| x.is_finite()) {
                    out.r_world = Some(r);
                }
            }
            return out;
        }
        let Some(pos) = input.pos else { return out };
        out.hot_axis = Self::pick(proj, center, radius_m, pos);
        if input.pressed
            && let Some(axis) = out.hot_axis
            && let Some(v_grab) = Self::in_plane(proj, center, axis, pos)
        {
            self.turn = Some(Turn {
                axis,
                r_start: *r_current,
                v_grab,
            });
            out.dragging = true;
            out.r_world = Some(*r_current);
        }
        out
    }

    pub fn paint(painter: &egui::Painter, proj: &Projection, center: &Vector3<f64>, radius_m: f64, hot: Option<usize>) {
        for (axis, color) in AXIS_COLORS.iter().enumerate() {
            let width = if hot == Some(axis) { 4.0 } else { 2.0 };
            let ring = Self::ring(proj, center, radius_m, axis);
            painter.add(egui::Shape::line(
                ring,
                egui::Stroke::new(width, color.gamma_multiply(0.8)),
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::CameraPreset;

    #[test]
    fn turning_a_ring_rotates_r_d_about_its_axis_by_the_swept_angle() {
        let (proj, p, len) = setup();
        let radius = RING_FACTOR * len;
        let r_start = Rotation3::from_euler_angles(0.2, -0.4, 1.0).into_inner();
        for axis in 0..3 {
            let (e1, e2) = plane_basis(axis);
            let at = |a: f64| {
                proj.to_screen(&(p + radius * (a.cos() * e1 + a.sin() * e2)))
                    .expect("visible")
            };
            // grab the ring at an angle where it is not seen edge-on, sweep 0.3 rad
            let a0 = [0.5, 2.0, 3.5, 5.0]
                .into_iter()
                .find(|&a| RotateGizmo::pick(&proj, &p, radius, at(a)) == Some(axis))
                .expect("a grabbable point on the ring");
            let mut gizmo = RotateGizmo::default();
            let start = gizmo.update(
                &proj,
                &p,
                &r_start,
                radius,
                PointerInput {
                    pos: Some(at(a0)),
                    pressed: true,
                    down: true,
                },
            );
            assert!(start.dragging, "axis {axis}");
            let turned = gizmo.update(
                &proj,
                &p,
                &r_start,
                radius,
                PointerInput {
                    pos: Some(at(a0 + 0.3)),
                    pressed: false,
                    down: true,
                },
            );
            let r = turned.r_world.expect("dragging");
            let want =
                Rotation3::from_axis_angle(&Unit::new_unchecked(Vector3::ith(axis, 1.0)), 0.3).into_inner() * r_start;
            assert!((r - want).amax() < 1e-4, "axis {axis}: {r} vs {want}");
            assert!(gizmo.update(&proj, &p, &r, radius, PointerInput::default()).released);
        }
    }

    fn setup() -> (Projection, Vector3<f64>, f64) {
        let camera = OrbitCamera::preset(CameraPreset::Default);
        let rect = egui::Rect::from_min_size(egui::pos2(100.0, 50.0), egui::vec2(800.0, 600.0));
        let proj = Projection::new(&camera, rect).expect("invertible");
        (
            proj,
            Vector3::new(0.7, -0.3, 0.3),
            TranslateGizmo::handle_length_m(&camera),
        )
    }

    #[test]
    fn screen_and_ray_agree() {
        let (proj, p, _) = setup();
        let pos = proj.to_screen(&p).expect("in front");
        let (o, d) = proj.ray(pos);
        let off_ray = (p - o) - (p - o).dot(&d) * d;
        assert!(
            off_ray.norm() < 1e-4,
            "the ray through p's pixel passes p: {}",
            off_ray.norm()
        );
    }

    #[test]
    fn dragging_a_handle_moves_p0_along_its_axis_by_what_the_pointer_shows() {
        let (proj, p, len) = setup();
        for axis in 0..3 {
            let u = Vector3::ith(axis, 1.0);
            let grab_world = p + 0.6 * len * u;
            let grab = proj.to_screen(&grab_world).expect("visible");
            let mut gizmo = TranslateGizmo::default();
            let start = gizmo.update(
                &proj,
                &p,
                len,
                PointerInput {
                    pos: Some(grab),
                    pressed: true,
                    down: true,
                },
            );
            assert_eq!(start.hot_axis, Some(axis));
            assert!(start.dragging);
            // move the pointer to where the grabbed point would be 0.1 m further along the axis
            let to = proj.to_screen(&(grab_world + 0.1 * u)).expect("visible");
            let moved = gizmo.update(
                &proj,
                &p,
                len,
                PointerInput {
                    pos: Some(to),
                    pressed: false,
                    down: true,
                },
            );
            let p_new = moved.p_world.expect("dragging");
            // pixel positions are f32: a few µm of slack at ~3 m from the eye
            assert!((p_new - (p + 0.1 * u)).norm() < 1e-4, "axis {axis}: {p_new:?}");
            let end = gizmo.update(
                &proj,
                &p_new,
                len,
                PointerInput {
                    pos: Some(to),
                    pressed: false,
                    down: false,
                },
            );
            assert!(end.released && !gizmo.is_dragging());
        }
    }

    #[test]
    fn a_press_away_from_the_handles_grabs_nothing() {
        let (proj, p, len) = setup();
        let origin = proj.to_screen(&p).expect("visible");
        let mut gizmo = TranslateGizmo::default();
        let out = gizmo.update(
            &proj,
            &p,
            len,
            PointerInput {
                pos: Some(origin + egui::vec2(-200.0, 150.0)),
                pressed: true,
                down: true,
            },
        );
        assert_eq!(out, GizmoOutput::default());
        assert!(!gizmo.is_dragging());
    }
}
