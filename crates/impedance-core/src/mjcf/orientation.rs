//! Frame orientation from MJCF's alternative specifiers (`quat`, `axisangle`, `euler`, `xyaxes`, `zaxis`),
//! following MuJoCo's compiler: quaternions are (w x y z) and normalised; `axisangle` and `euler` angles are in
//! the compiler's angle unit; `euler` follows `eulerseq` (lower case: axes that move with the frame, applied by
//! post-multiplication; upper case: fixed parent axes, pre-multiplication); `xyaxes` orthonormalises y against x
//! and takes z = x × y; `zaxis` is the minimal rotation taking (0,0,1) onto the given direction.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// Below this norm a direction or quaternion counts as zero (MuJoCo's mjEPS scale).
pub(crate) const MIN_NORM: f64 = 1e-10;

/// Unit vector along `v`, or `None` when `v` is (nearly) zero; scaled first so huge components do not overflow.
pub(crate) fn unit(v: Vector3<f64>) -> Option<Vector3<f64>> {
    let m = v.amax();
    if !m.is_finite() || m == 0.0 {
        return None;
    }
    let s = v / m;
    if v.norm() < MIN_NORM {
        return None;
    }
    Some(s / s.norm())
}

pub(crate) fn from_quat(v: [f64; 4]) -> Option<UnitQuaternion<f64>> {
    let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let q = Quaternion::new(v[0], v[1], v[2], v[3]);
    if !m.is_finite() || m == 0.0 || q.norm() < MIN_NORM {
        return None;
    }
    Some(UnitQuaternion::new_normalize(q / m))
}

pub(crate) fn from_axis_angle(axis: [f64; 3], angle_rad: f64) -> Option<UnitQuaternion<f64>> {
    let a = unit(Vector3::from(axis))?;
    let (s, c) = (angle_rad / 2.0).sin_cos();
    Some(UnitQuaternion::new_normalize(Quaternion::new(
        c,
        a.x * s,
        a.y * s,
        a.z * s,
    )))
}

/// `seq` must be 3 characters from xyzXYZ (checked by the caller).
pub(crate) fn from_euler(angles_rad: [f64; 3], seq: &[u8; 3]) -> UnitQuaternion<f64> {
    let mut q = UnitQuaternion::identity();
    for (angle, &c) in angles_rad.iter().zip(seq.iter()) {
        let axis = match c.to_ascii_lowercase() {
            b'x' => Vector3::x_axis(),
            b'y' => Vector3::y_axis(),
            _ => Vector3::z_axis(),
        };
        let r = UnitQuaternion::from_axis_angle(&axis, *angle);
        q = if c.is_ascii_lowercase() { q * r } else { r * q };
    }
    q
}

pub(crate) fn from_xyaxes(v: [f64; 6]) -> Option<UnitQuaternion<f64>> {
    let x = unit(Vector3::new(v[0], v[1], v[2]))?;
    let y = unit(Vector3::new(v[3], v[4], v[5]))?;
    // Orthogonalise y against x (on unit vectors, so the tolerance is relative).
    let y = unit(y - x * x.dot(&y))?;
    let z = x.cross(&y);
    let m = Matrix3::from_columns(&[x, y, z]);
    Some(UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        m,
    )))
}

pub(crate) fn from_zaxis(v: [f64; 3]) -> Option<UnitQuaternion<f64>> {
    let z = unit(Vector3::from(v))?;
    let axis = Vector3::z().cross(&z);
    let s = axis.norm();
    let axis = if s < MIN_NORM { Vector3::x() } else { axis / s };
    let ang = s.atan2(z.z);
    let (sh, ch) = (ang / 2.0).sin_cos();
    Some(UnitQuaternion::new_normalize(Quaternion::new(
        ch,
        axis.x * sh,
        axis.y * sh,
        axis.z * sh,
    )))
}
