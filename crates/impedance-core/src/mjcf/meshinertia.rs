//! A mesh's mass properties and inertial frame as MuJoCo 4.0.1's compiler computes them (`user_mesh.cc`,
//! `mjCMesh::Process`, `ComputeFaceCentroid`, `ComputeVolume`, `ComputeSurfaceArea`, `ComputeInertia`,
//! `ApplyTransformations`, `Rotate`; `user_util.cc` `mjuu_eig3`), in the same order of operations so that the
//! numbers agree to round-off:
//! 1. vertices (single precision in the file) are widened to double; a negative scale determinant flips every
//!    triangle's orientation;
//! 2. `refpos` is subtracted, the vertices rotated by the inverse of `refquat`, then scaled per axis;
//! 3. the area-weighted centroid of the triangles (`facecen`) is the apex of one pyramid per triangle: volume
//!    (`legacy`: |volume| per pyramid; `exact`: signed) or, for `shell`, area, and the centre of mass;
//! 4. the second moments about the centre of mass (volume / 20 or area / 12 weights) give the inertia, whose
//!    Jacobi eigen-decomposition (eigenvalues descending; [`eig3`], stopped at 1e-7 relative) gives the mesh
//!    frame's orientation;
//! 5. the vertices' bounds in that frame (centre of mass at the origin, principal axes along x, y, z).
//!
//! MuJoCo's geom then sits at `geom pose * (pos, quat)`, takes `density * volume` (or its `mass`) and the
//! inertia of the box with half-sizes `boxsz` of that mass.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// MuJoCo's mjMINVAL.
const MINVAL: f64 = 1e-15;
/// MuJoCo's mjEPS.
const EPS: f64 = 1e-14;
/// MuJoCo's `kEigTOL`: [`eig3`]'s smallest off-diagonal tolerance, relative to the matrix's largest element.
const EIG_TOL: f64 = 4e-15;
/// MuJoCo's `kEigEPS`: [`eig3`]'s smallest eigenvalue swap threshold, relative to the matrix's largest element.
const EIG_SWAP: f64 = 1e-12;
/// The `reltol` of MuJoCo 4.0.1's `mjCMesh::Process` for the mesh inertia's [`eig3`] (the vertices are single
/// precision, so the tensor is known to about 1e-7).
pub(crate) const MESH_EIG_RELTOL: f64 = 1e-7;

/// `mesh/@inertia` (MuJoCo 4.0.1's default is `legacy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum MeshInertia {
    Legacy,
    Exact,
    Shell,
    /// The convex hull of the vertices ([`crate::geometry::hull`]), integrated as `exact`.
    Convex,
}

/// The compiled mesh: volume (or area, for `shell`), inertial frame in the mesh file's (transformed) frame,
/// principal moments per unit density, equivalent inertia box and the vertices in the inertial frame.
#[derive(Debug, Clone)]
pub(crate) struct Processed {
    /// Volume (m³), or surface area (m²) for `shell`: MuJoCo's `GetVolumeRef`.
    pub volume: f64,
    pub pos: Vector3<f64>,
    /// (w, x, y, z) as MuJoCo computes it.
    pub quat: [f64; 4],
    /// Half-sizes of the box with the same (unit-density) inertia.
    pub boxsz: [f64; 3],
    /// Axis-aligned bounds (min x y z, max x y z) of the vertices in the inertial frame.
    pub aamm: [f64; 6],
    /// The mesh as MuJoCo collides it (its processed vertices in the inertial frame, hull graph and polygons), or
    /// why MuJoCo cannot make its hull (degenerate vertices; an error only for a mesh that collides).
    pub hull: Result<std::sync::Arc<crate::geometry::hull::ConvexHull>, String>,
}

impl Processed {
    pub fn unit_quat(&self) -> UnitQuaternion<f64> {
        let q = self.quat;
        UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3]))
    }
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(b: &[f64; 3], c: &[f64; 3]) -> [f64; 3] {
    [
        b[1] * c[2] - b[2] * c[1],
        b[2] * c[0] - b[0] * c[2],
        b[0] * c[1] - b[1] * c[0],
    ]
}

/// MuJoCo `user_mesh.cc` `triangle`: area, unit normal and centre of a triangle (area 0 below mjMINVAL).
fn triangle(v1: &[f64; 3], v2: &[f64; 3], v3: &[f64; 3]) -> (f64, [f64; 3], [f64; 3]) {
    let center = [
        (v1[0] + v2[0] + v3[0]) / 3.0,
        (v1[1] + v2[1] + v3[1]) / 3.0,
        (v1[2] + v2[2] + v3[2]) / 3.0,
    ];
    let mut n = cross(&sub(v2, v1), &sub(v3, v1));
    let len = dot(&n, &n).sqrt();
    if len < MINVAL {
        return (0.0, n, center);
    }
    n = [n[0] / len, n[1] / len, n[2] / len];
    (0.5 * len, n, center)
}

/// MuJoCo `mjuu_normvec`: normalise (unless already unit within mjEPS), return the previous length.
fn normvec(v: &mut [f64]) -> f64 {
    let nrm2: f64 = v.iter().map(|x| x * x).sum();
    if nrm2 < EPS {
        return 0.0;
    }
    let nrm = nrm2.sqrt();
    if (nrm - 1.0).abs() > EPS {
        for x in v.iter_mut() {
            *x /= nrm;
        }
    }
    nrm
}

/// MuJoCo `mjuu_quat2mat` (row-major).
fn quat2mat(q: &[f64; 4]) -> [f64; 9] {
    if q == &[1.0, 0.0, 0.0, 0.0] {
        return [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    }
    let (q00, q01, q02, q03) = (q[0] * q[0], q[0] * q[1], q[0] * q[2], q[0] * q[3]);
    let (q11, q12, q13) = (q[1] * q[1], q[1] * q[2], q[1] * q[3]);
    let (q22, q23, q33) = (q[2] * q[2], q[2] * q[3], q[3] * q[3]);
    [
        q00 + q11 - q22 - q33,
        2.0 * (q12 - q03),
        2.0 * (q13 + q02),
        2.0 * (q12 + q03),
        q00 - q11 + q22 - q33,
        2.0 * (q23 - q01),
        2.0 * (q13 - q02),
        2.0 * (q23 + q01),
        q00 - q11 - q22 + q33,
    ]
}

/// MuJoCo `mjuu_mulquat` (normalised product).
fn mulquat(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let mut t = [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ];
    normvec(&mut t);
    t
}

fn mulmat(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    r
}

/// MuJoCo 4.0.1 `user_util.cc` `mjuu_eig3`: Jacobi eigen-decomposition of a symmetric 3×3 matrix by quaternion
/// rotations from the identity (each rotation built from the tangent of the half angle), eigenvalues then sorted
/// descending by quarter turns. Returns (eigenvalues, quat). Both thresholds are relative to the largest
/// |element| of `mat` (`scale`), so that the result does not depend on the matrix's units: the iteration stops
/// once the largest off-diagonal element is at most `scale · max(reltol, 4e-15)` (`kEigTOL`) — what is left is
/// dropped, the eigenvalues are the diagonal then — and two eigenvalues are swapped only when they differ by more
/// than `scale · max(reltol, 1e-12)` (`kEigEPS`). The mesh compiler passes `reltol` = 1e-7
/// ([`MESH_EIG_RELTOL`]): a mesh tensor whose off-diagonal part is at most 1e-7 of its largest element keeps the
/// file's axes (its off-diagonal part dropped), a larger one is diagonalised.
///
/// An absolute stopping rule (off-diagonal below 2e-15, as this port had) is wrong both ways: a small mesh (a
/// hand's link, with a unit-density inertia of 1e-10) stopped with its off-diagonal part undiagonalised, up to
/// 2e-12 kg·m² at density 1000, and a large one was diagonalised where MuJoCo keeps its axes
/// (`tests/data/meshes_inertia`, `tests_mesh.rs`).
pub(crate) fn eig3(mat: &[f64; 9], reltol: f64) -> ([f64; 3], [f64; 4]) {
    let scale = mat.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = scale * reltol.max(EIG_TOL);
    let mut quat = [1.0, 0.0, 0.0, 0.0];
    let mut eigval = [0.0; 3];
    for _ in 0..500 {
        let v = quat2mat(&quat);
        let vt = [v[0], v[3], v[6], v[1], v[4], v[7], v[2], v[5], v[8]];
        let d = mulmat(&mulmat(&vt, mat), &v);
        eigval = [d[0], d[4], d[8]];
        let (rk, ck, rotk) = if d[1].abs() > d[2].abs() && d[1].abs() > d[5].abs() {
            (0, 1, 2)
        } else if d[2].abs() > d[5].abs() {
            (0, 2, 1)
        } else {
            (1, 2, 0)
        };
        if d[3 * rk + ck].abs() <= tol {
            break;
        }
        let tau = (d[4 * ck] - d[4 * rk]) / (2.0 * d[3 * rk + ck]);
        let t = if tau >= 0.0 {
            1.0 / (tau + (1.0 + tau * tau).sqrt())
        } else {
            -1.0 / (-tau + (1.0 + tau * tau).sqrt())
        };
        let h = t / (1.0 + (1.0 + t * t).sqrt());
        let mut tmp = [0.0; 4];
        tmp[0] = 1.0 / (1.0 + h * h).sqrt();
        tmp[rotk + 1] = if rotk == 1 { h } else { -h } * tmp[0];
        quat = mulquat(&quat, &tmp);
        normvec(&mut quat);
    }
    let eps = scale * reltol.max(EIG_SWAP);
    for j in 0..3 {
        let j1 = j % 2;
        if eigval[j1] + eps < eigval[j1 + 1] {
            eigval.swap(j1, j1 + 1);
            // MuJoCo's literal (not exactly 1/sqrt(2)), kept for identical round-off.
            #[allow(clippy::approx_constant)]
            let mut tmp = [0.707106781186548, 0.0, 0.0, 0.0];
            tmp[(j1 + 2) % 3 + 1] = tmp[0];
            quat = mulquat(&quat, &tmp);
            normvec(&mut quat);
        }
    }
    (eigval, quat)
}

/// Everything of MuJoCo's `mjCMesh::Process` that the dynamics need (module docs). `scale` may be negative
/// (a mirrored mesh). Errors are MuJoCo's (too small area or volume, bad eigenvalues, inconsistent faces for
/// `exact`).
pub(crate) fn process(
    data: &super::meshfile::MeshData,
    scale: [f64; 3],
    refpos: [f64; 3],
    refquat: [f64; 4],
    mode: MeshInertia,
) -> Result<Processed, String> {
    let righthand = scale[0] * scale[1] * scale[2] > 0.0;
    let faces: Vec<[usize; 3]> = data
        .faces
        .iter()
        .map(|f| {
            let f = [f[0] as usize, f[1] as usize, f[2] as usize];
            if righthand { f } else { [f[0], f[2], f[1]] }
        })
        .collect();
    let mut vert: Vec<[f64; 3]> = data
        .vertices
        .iter()
        .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
        .collect();
    // MuJoCo makes the hull (`MakeGraph`, qhull) of the vertices as read, before any transformation; its own
    // degeneracy tests come first.
    let order =
        crate::geometry::hull::mujoco_degeneracy(&vert).and_then(|()| crate::geometry::hull::qhull_order(&vert));
    let file_vert = vert.clone();

    if mode == MeshInertia::Exact {
        // Half-edges of the non-degenerate triangles: a repeated one means inconsistent orientation.
        let mut he: Vec<(usize, usize)> = Vec::with_capacity(3 * faces.len());
        for f in &faces {
            if triangle(&vert[f[0]], &vert[f[1]], &vert[f[2]]).0 > MINVAL.sqrt() {
                he.extend([(f[0], f[1]), (f[1], f[2]), (f[2], f[0])]);
            }
        }
        he.sort_unstable();
        if let Some(w) = he.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!(
                "faces have inconsistent orientation (MuJoCo refuses this for inertia=\"exact\"): check the \
                 faces containing vertices {} and {}",
                w[0].0 + 1,
                w[0].1 + 1
            ));
        }
    }

    // ApplyTransformations.
    if refpos != [0.0; 3] {
        for v in &mut vert {
            *v = sub(v, &refpos);
        }
    }
    if refquat != [1.0, 0.0, 0.0, 0.0] {
        let mut q = refquat;
        normvec(&mut q);
        let m = quat2mat(&q);
        for v in &mut vert {
            // mjuu_mulvecmatT: res = mat' * vec.
            let x = *v;
            *v = [
                m[0] * x[0] + m[3] * x[1] + m[6] * x[2],
                m[1] * x[0] + m[4] * x[1] + m[7] * x[2],
                m[2] * x[0] + m[5] * x[1] + m[8] * x[2],
            ];
        }
    }
    if scale != [1.0; 3] {
        for v in &mut vert {
            *v = [v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]];
        }
    }

    // MuJoCo's `ComputeVolume` / `ComputeInertia` take the hull's triangles in convex mode (the face centroid
    // stays that of the mesh's own faces).
    let hull: Vec<[usize; 3]>;
    let body_faces: &[[usize; 3]] = if mode == MeshInertia::Convex {
        let q = order.as_ref().map_err(|e| e.clone())?;
        hull = q
            .faces
            .iter()
            .map(|f| {
                let f = [f[0] as usize, f[1] as usize, f[2] as usize];
                if righthand { f } else { [f[0], f[2], f[1]] }
            })
            .collect();
        &hull
    } else {
        &faces
    };

    // ComputeFaceCentroid.
    let mut facecen = [0.0; 3];
    let mut total_area = 0.0;
    for f in &faces {
        let (area, _, c) = triangle(&vert[f[0]], &vert[f[1]], &vert[f[2]]);
        for k in 0..3 {
            facecen[k] += area * c[k];
        }
        total_area += area;
    }
    if total_area >= MINVAL {
        for x in &mut facecen {
            *x /= total_area;
        }
    } else {
        return Err("mesh surface area is too small (MuJoCo refuses it)".into());
    }

    // ComputeVolume / ComputeSurfaceArea: centre of mass.
    let mut com = [0.0; 3];
    let mut total = 0.0;
    for f in body_faces {
        let (area, n, c) = triangle(&vert[f[0]], &vert[f[1]], &vert[f[2]]);
        let w = match mode {
            MeshInertia::Shell => area,
            _ => {
                let vol = dot(&sub(&c, &facecen), &n) * area / 3.0;
                if mode == MeshInertia::Legacy { vol.abs() } else { vol }
            }
        };
        total += w;
        for k in 0..3 {
            com[k] += w * (c[k] * 3.0 / 4.0 + facecen[k] / 4.0);
        }
    }
    if total >= MINVAL {
        for x in &mut com {
            *x /= total;
        }
    } else {
        return Err(match mode {
            MeshInertia::Shell => "mesh surface area is too small (MuJoCo refuses it)".into(),
            _ if total < 0.0 => "mesh volume is negative (misoriented triangles; MuJoCo refuses it)".into(),
            _ => "mesh volume is too small (MuJoCo refuses it; inertia=\"shell\" may fit)".into(),
        });
    }

    // ComputeInertia about the centre of mass.
    let centered: Vec<[f64; 3]> = vert.iter().map(|v| sub(v, &com)).collect();
    const K: [[usize; 2]; 6] = [[0, 0], [1, 1], [2, 2], [0, 1], [0, 2], [1, 2]];
    let c_div = if mode == MeshInertia::Shell { 12.0 } else { 20.0 };
    let mut p = [0.0; 6];
    let mut volume = 0.0;
    for f in body_faces {
        let (d, e, ff) = (&centered[f[0]], &centered[f[1]], &centered[f[2]]);
        let (area, n, c) = triangle(d, e, ff);
        let mut w = match mode {
            MeshInertia::Shell => area,
            _ => dot(&c, &n) * area / 3.0,
        };
        if mode == MeshInertia::Legacy {
            w = w.abs();
        }
        volume += w;
        for (j, k) in K.iter().enumerate() {
            let (a, b) = (k[0], k[1]);
            p[j] += w / c_div
                * (2.0 * (d[a] * d[b] + e[a] * e[b] + ff[a] * ff[b])
                    + d[a] * e[b]
                    + d[b] * e[a]
                    + d[a] * ff[b]
                    + d[b] * ff[a]
                    + e[a] * ff[b]
                    + e[b] * ff[a]);
        }
    }
    let inert = [p[1] + p[2], p[0] + p[2], p[0] + p[1], -p[3], -p[4], -p[5]];
    let full = [
        inert[0], inert[3], inert[4], inert[3], inert[1], inert[5], inert[4], inert[5], inert[2],
    ];
    let (ev, quat) = eig3(&full, MESH_EIG_RELTOL);
    if ev[2] <= 0.0 || !ev.iter().all(|x| x.is_finite()) {
        return Err("an eigenvalue of the mesh inertia is not positive (MuJoCo refuses it)".into());
    }
    let (atol, rtol) = (1e-9, 1e-6);
    if ev[0] + ev[1] < ev[2] * (1.0 - rtol) - atol
        || ev[0] + ev[2] < ev[1] * (1.0 - rtol) - atol
        || ev[1] + ev[2] < ev[0] * (1.0 - rtol) - atol
    {
        return Err("the eigenvalues of the mesh inertia violate A + B >= C (MuJoCo refuses it)".into());
    }
    let boxsz = [
        0.5 * (6.0 * (ev[1] + ev[2] - ev[0]) / volume).sqrt(),
        0.5 * (6.0 * (ev[0] + ev[2] - ev[1]) / volume).sqrt(),
        0.5 * (6.0 * (ev[0] + ev[1] - ev[2]) / volume).sqrt(),
    ];

    // Into the inertial frame (Rotate: by the conjugate quaternion).
    let m = quat2mat(&[quat[0], -quat[1], -quat[2], -quat[3]]);
    let mut aamm = [1e10, 1e10, 1e10, -1e10, -1e10, -1e10];
    let mut processed = Vec::with_capacity(centered.len());
    for x in &centered {
        {
            let r = [
                m[0] * x[0] + m[1] * x[1] + m[2] * x[2],
                m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
                m[6] * x[0] + m[7] * x[1] + m[8] * x[2],
            ];
            for k in 0..3 {
                aamm[k] = f64::min(aamm[k], r[k]);
                aamm[k + 3] = f64::max(aamm[k + 3], r[k]);
            }
            processed.push(r);
        }
    }
    let hull = order.and_then(|q| {
        crate::geometry::hull::ConvexHull::from_order(&file_vert, &processed, righthand, q).map(std::sync::Arc::new)
    });
    Ok(Processed {
        volume,
        pos: Vector3::from(com),
        quat,
        boxsz,
        aamm,
        hull,
    })
}

/// MuJoCo `mjCGeom::Compile` / `SetInertia` for a mesh geom: mass `mass` (when given; 0 when the volume is at
/// most mjEPS) or `density · volume`, and the inertia of the box with half-sizes `boxsz` of that mass, about the
/// mesh's centre in its principal frame. Returns (mass, diagonal inertia).
pub(crate) fn geom_mass_inertia(p: &Processed, mass: Option<f64>, density: f64) -> (f64, Vector3<f64>) {
    let m = match mass {
        Some(m) if m != 0.0 && p.volume > EPS => m,
        Some(_) => 0.0,
        None => density * p.volume,
    };
    let b = p.boxsz;
    (
        m,
        Vector3::new(
            m * (b[1] * b[1] + b[2] * b[2]) / 3.0,
            m * (b[0] * b[0] + b[2] * b[2]) / 3.0,
            m * (b[0] * b[0] + b[1] * b[1]) / 3.0,
        ),
    )
}

/// MuJoCo `mjCMesh::FitGeom`: the size of a primitive fitted to the mesh, from the equivalent inertia box, or
/// (compiler `fitaabb`) from the vertices' bounding box (half-sizes h: sphere max h; capsule radius max(hx, hy),
/// half-length hz − radius; cylinder radius max(hx, hy), half-length hz; box and ellipsoid h — MuJoCo 4.0.1's
/// sizes, checked against its `geom_size`), times `fitscale`; and the offset of the primitive in the
/// mesh file's frame (the mesh position, plus the box centre rotated by the mesh frame for `fitaabb`, as MuJoCo
/// 4.0.1 places it: checked against its `geom_pos`).
/// Components a primitive does not use keep their authored value (scaled too, as MuJoCo).
pub(crate) fn fit(
    kind: crate::model::GeomKind,
    p: &Processed,
    fitaabb: bool,
    fitscale: f64,
    authored: [f64; 3],
) -> ([f64; 3], Vector3<f64>) {
    use crate::model::GeomKind as K;
    let mut s = authored;
    let mut pos = p.pos;
    if !fitaabb {
        let b = p.boxsz;
        match kind {
            K::Sphere => s[0] = (b[0] + b[1] + b[2]) / 3.0,
            K::Capsule => {
                s[0] = (b[0] + b[1]) / 2.0;
                s[1] = f64::max(0.0, b[2] - s[0] / 2.0);
            }
            K::Cylinder => {
                s[0] = (b[0] + b[1]) / 2.0;
                s[1] = b[2];
            }
            _ => s = b,
        }
    } else {
        let a = p.aamm;
        let cen = [(a[0] + a[3]) / 2.0, (a[1] + a[4]) / 2.0, (a[2] + a[5]) / 2.0];
        pos += p.unit_quat() * Vector3::from(cen);
        let h = [a[3] - cen[0], a[4] - cen[1], a[5] - cen[2]];
        match kind {
            K::Sphere => s[0] = h[0].max(h[1]).max(h[2]),
            K::Capsule => {
                s[0] = h[0].max(h[1]);
                s[1] = f64::max(0.0, h[2] - s[0]);
            }
            K::Cylinder => {
                s[0] = h[0].max(h[1]);
                s[1] = h[2];
            }
            _ => s = h,
        }
    }
    (s.map(|x| x * fitscale), pos)
}
