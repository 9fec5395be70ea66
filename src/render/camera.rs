//! Orbit camera: the eye sits on a sphere of radius `distance` about `target`, at azimuth `yaw` (from +x towards
//! +y) and elevation `pitch` (from the xy plane towards +z, world z up as in MuJoCo). Pure math, no GPU.

use nalgebra::{Matrix4, Point3, Vector3};

/// Pitch stays strictly inside (−90°, 90°) so the view's up vector (+z) is never parallel to the view direction.
pub const MAX_PITCH_RAD: f32 = 89.0 * std::f32::consts::PI / 180.0;
pub const MIN_DISTANCE_M: f32 = 0.05;
pub const MAX_DISTANCE_M: f32 = 100.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    pub target: Vector3<f32>,
    /// Azimuth of the eye about the target, radians: 0 puts the eye on +x (in front of Baxter), π/2 on +y.
    pub yaw_rad: f32,
    /// Elevation of the eye above the target, radians.
    pub pitch_rad: f32,
    pub distance_m: f32,
    /// Vertical field of view, radians.
    pub fov_y_rad: f32,
    pub near_m: f32,
    pub far_m: f32,
}

/// Named views of Baxter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraPreset {
    /// Three-quarter view from the robot's front-left, above.
    Default,
    /// From the front (+x), slightly above.
    Front,
    /// From straight above (+z), the robot's front at the bottom of the image.
    Top,
    /// From the robot's right (−y).
    Side,
}

impl CameraPreset {
    pub const ALL: [CameraPreset; 4] = [Self::Default, Self::Front, Self::Top, Self::Side];

    pub fn name(self) -> &'static str {
        match self {
            Self::Default => "default",
            Self::Front => "front",
            Self::Top => "top",
            Self::Side => "side",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self::preset(CameraPreset::Default)
    }
}

impl OrbitCamera {
    /// Baxter's working volume: in front of the torso, about shoulder height.
    pub const BAXTER_TARGET: [f32; 3] = [0.4, 0.0, 0.1];
    /// The middle of the whole robot, pedestal included, a little in front of it.
    pub const BAXTER_LOW_TARGET: [f32; 3] = [0.25, 0.0, -0.1];

    pub fn preset(preset: CameraPreset) -> Self {
        // Front and side views aim lower, so the pedestal (down to z = −0.96) is in the frame too.
        let (yaw_deg, pitch_deg, distance_m, target) = match preset {
            CameraPreset::Default => (35.0_f32, 22.0_f32, 3.4_f32, Self::BAXTER_TARGET),
            CameraPreset::Front => (0.0, 8.0, 3.6, Self::BAXTER_LOW_TARGET),
            CameraPreset::Top => (0.0, 89.0, 3.6, Self::BAXTER_TARGET),
            CameraPreset::Side => (-90.0, 8.0, 3.6, Self::BAXTER_LOW_TARGET),
        };
        Self {
            target: Vector3::from(target),
            yaw_rad: yaw_deg.to_radians(),
            pitch_rad: pitch_deg.to_radians().clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD),
            distance_m,
            fov_y_rad: 40f32.to_radians(),
            near_m: 0.05,
            far_m: 50.0,
        }
    }

    /// The view of `preset`'s direction (its yaw and pitch) that frames `points` (e.g. a model's drawn geoms,
    /// [`super::scene::DrawList::world_points`]) in an image of `aspect` (width / height): aimed at the centre
    /// of their bounding box, just far enough that every point lies inside the field of view with a 6 % margin
    /// on each side (each point's offset along the view's right and up axes against the half-angles, plus its
    /// depth towards the eye). `preset` itself when there are no finite points.
    pub fn framing(points: &[[f32; 3]], preset: CameraPreset, aspect: f32) -> Self {
        let mut camera = Self::preset(preset);
        let finite: Vec<Vector3<f32>> = points
            .iter()
            .map(|p| Vector3::from(*p))
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .collect();
        if finite.is_empty() {
            return camera;
        }
        let (mut lo, mut hi) = (finite[0], finite[0]);
        for p in &finite {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let centre = 0.5 * (lo + hi);
        camera.target = centre;
        let back = camera.eye_direction();
        let (right, up) = camera.right_up();
        let tan_y = (0.5 * camera.fov_y_rad).tan() / 1.12;
        let tan_x = tan_y * aspect.max(1e-3);
        let mut distance = MIN_DISTANCE_M;
        for p in &finite {
            let c = p - centre;
            let depth = c.dot(&back);
            distance = distance
                .max(c.dot(&right).abs() / tan_x + depth)
                .max(c.dot(&up).abs() / tan_y + depth);
        }
        camera.distance_m = distance.clamp(MIN_DISTANCE_M, MAX_DISTANCE_M);
        camera.near_m = (0.02 * camera.distance_m).clamp(0.005, 0.05);
        camera
    }

    /// Unit vector from the target towards the eye.
    pub fn eye_direction(&self) -> Vector3<f32> {
        let (sp, cp) = self.pitch_rad.sin_cos();
        let (sy, cy) = self.yaw_rad.sin_cos();
        Vector3::new(cp * cy, cp * sy, sp)
    }

    pub fn eye(&self) -> Vector3<f32> {
        self.target + self.distance_m * self.eye_direction()
    }

    /// Camera right and up unit vectors in the world (right-handed: right × up = towards the eye).
    pub fn right_up(&self) -> (Vector3<f32>, Vector3<f32>) {
        let back = self.eye_direction();
        let right = Vector3::z().cross(&back).normalize();
        let up = back.cross(&right);
        (right, up)
    }

    /// Rotate about the target by the given angles; pitch is clamped short of the poles.
    pub fn orbit(&mut self, d_yaw_rad: f32, d_pitch_rad: f32) {
        self.yaw_rad = (self.yaw_rad + d_yaw_rad).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + d_pitch_rad).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Move target and eye together in the image plane, by fractions of the visible height at the target (so a
    /// drag across the whole viewport height moves the scene by one viewport).
    pub fn pan(&mut self, dx_frac: f32, dy_frac: f32) {
        let (right, up) = self.right_up();
        let visible_h = 2.0 * self.distance_m * (0.5 * self.fov_y_rad).tan();
        self.target += visible_h * (dx_frac * right + dy_frac * up);
    }

    /// Multiply the distance by `factor` (< 1 comes closer), within [`MIN_DISTANCE_M`], [`MAX_DISTANCE_M`].
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m = (self.distance_m * factor).clamp(MIN_DISTANCE_M, MAX_DISTANCE_M);
        }
    }

    pub fn view(&self) -> Matrix4<f32> {
        Matrix4::look_at_rh(&Point3::from(self.eye()), &Point3::from(self.target), &Vector3::z())
    }

    /// Right-handed perspective onto wgpu's clip space (depth 0 at `near`, 1 at `far`).
    pub fn projection(&self, aspect: f32) -> Matrix4<f32> {
        let f = 1.0 / (0.5 * self.fov_y_rad).tan();
        let (n, fa) = (self.near_m, self.far_m);
        let mut m = Matrix4::zeros();
        m[(0, 0)] = f / aspect;
        m[(1, 1)] = f;
        m[(2, 2)] = fa / (n - fa);
        m[(2, 3)] = n * fa / (n - fa);
        m[(3, 2)] = -1.0;
        m
    }

    /// World → clip space for a viewport of the given width / height.
    pub fn view_proj(&self, aspect: f32) -> Matrix4<f32> {
        self.projection(aspect) * self.view()
    }

    /// Pixel coordinates (x right, y down, origin top-left) of a world point in a `width`×`height` image, or
    /// `None` behind the eye.
    pub fn project(&self, p: Vector3<f32>, (width, height): (u32, u32)) -> Option<(f32, f32)> {
        let c = self.view_proj(width as f32 / height as f32) * p.push(1.0);
        if c.w <= 0.0 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        Some(((x + 1.0) * 0.5 * width as f32, (1.0 - y) * 0.5 * height as f32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clip(cam: &OrbitCamera, p: Vector3<f32>) -> nalgebra::Vector4<f32> {
        cam.view_proj(16.0 / 9.0) * p.push(1.0)
    }

    #[test]
    fn target_projects_to_the_centre_at_the_eye_distance() {
        for preset in CameraPreset::ALL {
            let cam = OrbitCamera::preset(preset);
            assert!(((cam.eye() - cam.target).norm() - cam.distance_m).abs() < 1e-5);
            let c = clip(&cam, cam.target);
            assert!(
                (c.x / c.w).abs() < 1e-5 && (c.y / c.w).abs() < 1e-5,
                "{preset:?}: {c:?}"
            );
            let z = c.z / c.w;
            assert!(z > 0.0 && z < 1.0, "{preset:?}: depth {z}");
        }
    }

    #[test]
    fn depth_is_zero_at_near_and_one_at_far() {
        let cam = OrbitCamera::default();
        let forward = -cam.eye_direction();
        let near = clip(&cam, cam.eye() + cam.near_m * forward);
        let far = clip(&cam, cam.eye() + cam.far_m * forward);
        assert!((near.z / near.w).abs() < 1e-4, "{}", near.z / near.w);
        assert!((far.z / far.w - 1.0).abs() < 1e-4, "{}", far.z / far.w);
    }

    #[test]
    fn presets_look_from_where_they_say() {
        let d = |p| OrbitCamera::preset(p).eye_direction();
        let default = d(CameraPreset::Default);
        assert!(
            default.x > 0.5 && default.y > 0.2 && default.z > 0.2,
            "front-left-above: {default:?}"
        );
        assert!(d(CameraPreset::Front).x > 0.95);
        assert!(d(CameraPreset::Top).z > 0.99);
        assert!(d(CameraPreset::Side).y < -0.95);
        assert_eq!(CameraPreset::from_name("side"), Some(CameraPreset::Side));
        assert_eq!(CameraPreset::from_name("nope"), None);
    }

    #[test]
    fn world_up_is_image_up_and_left_arm_is_on_the_right_from_the_front() {
        let cam = OrbitCamera::preset(CameraPreset::Front);
        let size = (480, 270);
        let (_, y_low) = cam.project(cam.target, size).unwrap();
        let (_, y_high) = cam.project(cam.target + Vector3::z() * 0.3, size).unwrap();
        assert!(y_high < y_low, "higher points are nearer the top row");
        // Facing Baxter, its left (+y) is on the viewer's right.
        let (x_left_arm, _) = cam.project(cam.target + Vector3::y() * 0.3, size).unwrap();
        assert!(x_left_arm > 240.0);
        assert!(
            cam.project(cam.eye() + cam.eye_direction(), size).is_none(),
            "behind the eye"
        );
    }

    #[test]
    fn orbit_clamps_pitch_and_keeps_the_target() {
        let mut cam = OrbitCamera::default();
        let target = cam.target;
        cam.orbit(0.3, 10.0);
        assert_eq!(cam.pitch_rad, MAX_PITCH_RAD);
        cam.orbit(0.0, -20.0);
        assert_eq!(cam.pitch_rad, -MAX_PITCH_RAD);
        assert_eq!(cam.target, target);
        assert!(cam.view_proj(1.0).iter().all(|v| v.is_finite()));
    }

    #[test]
    fn pan_moves_target_in_the_image_plane_and_zoom_scales_distance() {
        let mut cam = OrbitCamera::default();
        let (t0, dir) = (cam.target, cam.eye_direction());
        cam.pan(0.25, -0.1);
        let moved = cam.target - t0;
        assert!(moved.norm() > 0.1);
        assert!(moved.dot(&dir).abs() < 1e-5, "pan stays in the image plane");
        assert!(
            (cam.eye_direction() - dir).norm() < 1e-6,
            "pan keeps the view direction"
        );
        // Panning right by a quarter of the visible height moves the old target left in the image.
        let (x, _) = cam.project(t0, (480, 270)).unwrap();
        assert!(x < 240.0);
        let d = cam.distance_m;
        cam.zoom(0.5);
        assert!((cam.distance_m - 0.5 * d).abs() < 1e-6);
        cam.zoom(1e-9);
        assert_eq!(cam.distance_m, MIN_DISTANCE_M);
        cam.zoom(f32::NAN);
        assert_eq!(cam.distance_m, MIN_DISTANCE_M);
    }
}
