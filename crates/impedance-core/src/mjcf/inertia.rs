//! Mass properties: principal axes of a symmetric inertia, primitive geom inertias (MuJoCo's formulas with
//! uniform density) and the combination of several geoms into one body inertial.

use crate::model::{GeomKind, Inertial};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Principal moments (descending, as MuJoCo's `mju_eig3`) and the rotation whose columns are the principal axes.
/// `None` when the matrix has a clearly negative eigenvalue.
pub(crate) fn principal(m: &Matrix3<f64>) -> Option<(Vector3<f64>, UnitQuaternion<f64>)> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    // Scale to unit size first so that neither the symmetrisation nor the iteration overflows.
    let scale = m.amax();
    if scale == 0.0 {
        return Some((Vector3::zeros(), UnitQuaternion::identity()));
    }
    let sym = (m / scale + m.transpose() / scale) * 0.5;
    let mut eig = nalgebra::SymmetricEigen::try_new(sym, f64::EPSILON, 10_000)?;
    eig.eigenvalues *= scale;
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let scale = eig.eigenvalues.abs().max().max(f64::MIN_POSITIVE);
    let mut vals = Vector3::zeros();
    let mut cols = [Vector3::zeros(); 3];
    for (k, &i) in idx.iter().enumerate() {
        let v = eig.eigenvalues[i];
        if v < -1e-12 * scale || !v.is_finite() {
            return None;
        }
        vals[k] = v.max(0.0);
        cols[k] = eig.eigenvectors.column(i).into_owned();
    }
    let mut r = Matrix3::from_columns(&cols);
    if r.determinant() < 0.0 {
        r.set_column(2, &(-cols[2]));
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Some((vals, q))
}

/// Volume of a primitive geom (0 for planes and meshes, whose volume is unknown here).
pub(crate) fn volume(kind: GeomKind, s: &[f64; 3]) -> f64 {
    use std::f64::consts::PI;
    match kind {
        GeomKind::Sphere => 4.0 / 3.0 * PI * s[0].powi(3),
        GeomKind::Capsule => PI * s[0] * s[0] * 2.0 * s[1] + 4.0 / 3.0 * PI * s[0].powi(3),
        GeomKind::Cylinder => PI * s[0] * s[0] * 2.0 * s[1],
        GeomKind::Box => 8.0 * s[0] * s[1] * s[2],
        GeomKind::Ellipsoid => 4.0 / 3.0 * PI * s[0] * s[1] * s[2],
        GeomKind::Plane | GeomKind::Mesh => 0.0,
    }
}

/// Principal inertia about the geom's centre, in the geom frame, for a solid of uniform `density`.
/// Returns (mass, diagonal inertia).
pub(crate) fn geom_inertia(kind: GeomKind, s: &[f64; 3], density: f64) -> (f64, Vector3<f64>) {
    use std::f64::consts::PI;
    let mass = density * volume(kind, s);
    let i = match kind {
        GeomKind::Sphere => {
            let v = 0.4 * mass * s[0] * s[0];
            Vector3::new(v, v, v)
        }
        GeomKind::Capsule => {
            let (r, h) = (s[0], 2.0 * s[1]);
            let mc = density * PI * r * r * h;
            let ms = density * 4.0 / 3.0 * PI * r * r * r;
            let ixx = mc * (3.0 * r * r + h * h) / 12.0 + ms * (0.4 * r * r + h * h / 4.0 + 3.0 * h * r / 8.0);
            Vector3::new(ixx, ixx, mc * r * r / 2.0 + ms * 0.4 * r * r)
        }
        GeomKind::Cylinder => {
            let (r, h) = (s[0], 2.0 * s[1]);
            let ixx = mass * (3.0 * r * r + h * h) / 12.0;
            Vector3::new(ixx, ixx, mass * r * r / 2.0)
        }
        GeomKind::Box => {
            let (a, b, c) = (s[0], s[1], s[2]);
            Vector3::new(
                mass * (b * b + c * c) / 3.0,
                mass * (a * a + c * c) / 3.0,
                mass * (a * a + b * b) / 3.0,
            )
        }
        GeomKind::Ellipsoid => {
            let (a, b, c) = (s[0], s[1], s[2]);
            Vector3::new(
                mass * (b * b + c * c) / 5.0,
                mass * (a * a + c * c) / 5.0,
                mass * (a * a + b * b) / 5.0,
            )
        }
        GeomKind::Plane | GeomKind::Mesh => Vector3::zeros(),
    };
    (mass, i)
}

/// One contribution to a body's mass: mass, centre and principal frame in the body frame, principal moments.
pub(crate) struct Part {
    pub mass: f64,
    pub pos: Vector3<f64>,
    pub quat: UnitQuaternion<f64>,
    pub diag: Vector3<f64>,
}

/// Combine parts into one inertial about the common centre of mass (parallel-axis theorem), principal axes.
/// `None` when the numbers overflow.
pub(crate) fn combine(parts: &[Part]) -> Option<Inertial> {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    if !mass.is_finite() {
        return None;
    }
    if mass <= 0.0 {
        return Some(Inertial::zero());
    }
    let com = parts.iter().fold(Vector3::zeros(), |acc, p| acc + p.pos * p.mass) / mass;
    let mut i = Matrix3::zeros();
    for p in parts {
        let r = p.quat.to_rotation_matrix().into_inner();
        i += r * Matrix3::from_diagonal(&p.diag) * r.transpose();
        let d = p.pos - com;
        i += p.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose());
    }
    if !com.iter().all(|x| x.is_finite()) {
        return None;
    }
    let (diag, quat) = principal(&i)?;
    Some(Inertial {
        mass_kg: mass,
        com_body: com,
        principal_quat_body: quat,
        principal_inertia_kg_m2: diag,
    })
}
