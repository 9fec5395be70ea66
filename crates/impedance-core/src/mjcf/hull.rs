//! The 3-D convex hull of a mesh's vertices, for `<mesh inertia="convex">` (MuJoCo 4.0.1 computes it with qhull
//! in `user_mesh.cc` `mjCMesh::MakeGraph` and integrates volume and inertia over the hull's triangles,
//! `ComputeVolume` / `ComputeInertia`). Quickhull (Barber, Dobkin, Huhdanpaa 1996): an initial tetrahedron of
//! extreme points, then repeatedly the farthest outside point of a face, the connected set of faces it sees,
//! their horizon, and a fan of new faces from the point to the horizon; the outside points of the removed faces
//! go to the new faces or, when inside, are dropped.
//!
//! Written here rather than taken from a crate: the hull is a few hundred lines, and the browser build has
//! almost no room left under its size budget for a general geometry crate.
//!
//! Robustness: a point counts as outside a face only beyond a distance tolerance ε (a few hundred ulps of the
//! points' extent, like qhull's), so duplicate and nearly coplanar points never make faces; the visible set grows
//! only through shared edges from the face that owns the point, so the horizon is the boundary of one connected
//! region. Each step makes one point a hull vertex and forgets it, so the loop ends after at most n steps.
//! Degenerate inputs are errors with MuJoCo's messages: fewer than 4 distinct points, all on one line, or all in
//! one plane.

use std::collections::HashMap;

/// A hull triangle: vertex indices (counter-clockwise seen from outside), unit outward normal, plane offset
/// (n · x = offset on the plane), and the points outside it.
struct Face {
    v: [usize; 3],
    n: [f64; 3],
    offset: f64,
    outside: Vec<usize>,
    alive: bool,
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The plane of triangle (a, b, c): unit normal along (b − a) × (c − a) and offset; a zero normal when the
/// triangle has no area.
fn plane(p: &[[f64; 3]], v: [usize; 3]) -> ([f64; 3], f64) {
    let n = cross(&sub(&p[v[1]], &p[v[0]]), &sub(&p[v[2]], &p[v[0]]));
    let len = norm(&n);
    if len == 0.0 {
        return ([0.0; 3], 0.0);
    }
    let n = [n[0] / len, n[1] / len, n[2] / len];
    (n, dot(&n, &p[v[0]]))
}

/// Distance of point `x` above a face's plane (positive outside).
fn above(f: &Face, x: &[f64; 3]) -> f64 {
    dot(&f.n, x) - f.offset
}

/// The triangles (vertex indices into `points`, outward counter-clockwise) of the convex hull of `points`.
/// Errors (MuJoCo's messages, `mesh 'NAME' has …` added by the caller) for fewer than 4 distinct points, collinear
/// or coplanar points, or non-finite coordinates.
pub(crate) fn convex_hull(points: &[[f64; 3]]) -> Result<Vec<[usize; 3]>, String> {
    if points.len() < 4 {
        return Err("at least 4 vertices are required".into());
    }
    if points.iter().any(|p| p.iter().any(|x| !x.is_finite())) {
        return Err("a vertex coordinate is not finite".into());
    }
    // Tolerance: relative to the largest coordinate magnitude (qhull's DISTround is about 3 · ε · max |x|).
    let maxabs = points
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let eps = 1e3 * f64::EPSILON * maxabs.max(f64::MIN_POSITIVE);

    // Initial simplex: the pair of extreme points along the axis with the largest spread, the point farthest
    // from their line, the point farthest from their plane.
    let mut lo = [0usize; 3];
    let mut hi = [0usize; 3];
    for (i, p) in points.iter().enumerate() {
        for k in 0..3 {
            if p[k] < points[lo[k]][k] {
                lo[k] = i;
            }
            if p[k] > points[hi[k]][k] {
                hi[k] = i;
            }
        }
    }
    let axis = (0..3)
        .max_by(|&a, &b| {
            let sa = points[hi[a]][a] - points[lo[a]][a];
            let sb = points[hi[b]][b] - points[lo[b]][b];
            sa.total_cmp(&sb)
        })
        .unwrap_or(0);
    let (i0, i1) = (lo[axis], hi[axis]);
    let collinear = || "collinear vertices, cannot compute convex hull. Consider using a thin capsule instead";
    if norm(&sub(&points[i1], &points[i0])) <= eps {
        return Err(collinear().into());
    }
    let dir = sub(&points[i1], &points[i0]);
    let (mut i2, mut best) = (i0, 0.0);
    for (i, p) in points.iter().enumerate() {
        let d = norm(&cross(&dir, &sub(p, &points[i0]))) / norm(&dir);
        if d > best {
            (i2, best) = (i, d);
        }
    }
    if best <= eps {
        return Err(collinear().into());
    }
    let (n0, off0) = plane(points, [i0, i1, i2]);
    let (mut i3, mut best) = (i0, 0.0);
    for (i, p) in points.iter().enumerate() {
        let d = (dot(&n0, p) - off0).abs();
        if d > best {
            (i3, best) = (i, d);
        }
    }
    if best <= eps {
        return Err(
            "coplanar vertices, cannot compute convex hull. Consider using a primitive geom type \
                    (plane or thin box) instead"
                .into(),
        );
    }
    // Orient the base away from the fourth point.
    let base = if dot(&n0, &points[i3]) - off0 > 0.0 {
        [i0, i2, i1]
    } else {
        [i0, i1, i2]
    };
    let mut faces: Vec<Face> = Vec::new();
    let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
    let add_face = |faces: &mut Vec<Face>, edges: &mut HashMap<(usize, usize), usize>, v: [usize; 3]| {
        let (n, offset) = plane(points, v);
        let id = faces.len();
        faces.push(Face {
            v,
            n,
            offset,
            outside: Vec::new(),
            alive: true,
        });
        for k in 0..3 {
            edges.insert((v[k], v[(k + 1) % 3]), id);
        }
        id
    };
    let [a, b, c] = base;
    for v in [[a, b, c], [a, i3, b], [b, i3, c], [c, i3, a]] {
        add_face(&mut faces, &mut edges, v);
    }
    // Outside sets of the first four faces.
    for (i, p) in points.iter().enumerate() {
        if let Some(f) = (0..4).find(|&f| above(&faces[f], p) > eps) {
            faces[f].outside.push(i);
        }
    }

    let mut visible: Vec<usize> = Vec::new();
    let mut horizon: Vec<(usize, usize)> = Vec::new();
    let mut orphans: Vec<usize> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut is_visible: Vec<bool> = vec![false; 4];
    let mut next = 0;
    loop {
        // A live face with outside points (in creation order: every face is visited once it has points).
        while next < faces.len() && (!faces[next].alive || faces[next].outside.is_empty()) {
            next += 1;
        }
        if next == faces.len() {
            // earlier faces may have been handed points after `next` passed them: rescan once
            match faces.iter().position(|f| f.alive && !f.outside.is_empty()) {
                Some(f) => next = f,
                None => break,
            }
        }
        let start = next;
        let apex = *faces[start]
            .outside
            .iter()
            .max_by(|&&x, &&y| above(&faces[start], &points[x]).total_cmp(&above(&faces[start], &points[y])))
            .unwrap_or(&faces[start].outside[0]);
        let p = points[apex];
        // The connected set of faces that see the apex, from `start` across shared edges.
        visible.clear();
        stack.clear();
        stack.push(start);
        is_visible[start] = true;
        while let Some(f) = stack.pop() {
            visible.push(f);
            let v = faces[f].v;
            for k in 0..3 {
                let (u, w) = (v[k], v[(k + 1) % 3]);
                let Some(&g) = edges.get(&(w, u)) else { continue };
                if !is_visible[g] && above(&faces[g], &p) > eps {
                    is_visible[g] = true;
                    stack.push(g);
                }
            }
        }
        // Horizon: edges of visible faces whose neighbour does not see the apex.
        horizon.clear();
        for &f in &visible {
            let v = faces[f].v;
            for k in 0..3 {
                let (u, w) = (v[k], v[(k + 1) % 3]);
                match edges.get(&(w, u)) {
                    Some(&g) if is_visible[g] => {}
                    _ => horizon.push((u, w)),
                }
            }
        }
        orphans.clear();
        for &f in &visible {
            faces[f].alive = false;
            let v = faces[f].v;
            for k in 0..3 {
                edges.remove(&(v[k], v[(k + 1) % 3]));
            }
            orphans.append(&mut faces[f].outside);
        }
        let first_new = faces.len();
        for &(u, w) in &horizon {
            add_face(&mut faces, &mut edges, [u, w, apex]);
            is_visible.push(false);
        }
        for &f in &visible {
            is_visible[f] = false;
        }
        for &o in &orphans {
            if o == apex {
                continue;
            }
            if let Some(f) = (first_new..faces.len()).find(|&f| above(&faces[f], &points[o]) > eps) {
                faces[f].outside.push(o);
            }
        }
    }
    Ok(faces.iter().filter(|f| f.alive).map(|f| f.v).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume of a closed triangle surface (divergence theorem).
    fn volume(p: &[[f64; 3]], faces: &[[usize; 3]]) -> f64 {
        faces
            .iter()
            .map(|f| dot(&p[f[0]], &cross(&p[f[1]], &p[f[2]])) / 6.0)
            .sum()
    }

    #[test]
    fn hull_of_a_cube_with_inner_and_duplicate_points() {
        let mut p = Vec::new();
        for i in 0..8 {
            p.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        p.push([0.5, 0.5, 0.5]);
        p.push([1.0, 1.0, 1.0]);
        p.push([0.5, 0.5, 1.0]); // on a face
        let f = convex_hull(&p).unwrap();
        assert!((volume(&p, &f) - 1.0).abs() < 1e-14, "{}", volume(&p, &f));
        // every edge is shared by exactly two faces, in opposite directions
        let mut e: Vec<(usize, usize)> = f
            .iter()
            .flat_map(|v| [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])])
            .collect();
        e.sort_unstable();
        assert!(e.windows(2).all(|w| w[0] != w[1]));
        for &(a, b) in &e {
            assert!(e.binary_search(&(b, a)).is_ok());
        }
        assert!(f.iter().all(|v| !v.contains(&8)));
    }

    #[test]
    fn hull_of_points_on_a_sphere() {
        // a deterministic spiral of points on the unit sphere
        let n = 2000;
        let p: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let t = i as f64 * 2.399_963_229_728_653;
                [r * t.cos(), r * t.sin(), z]
            })
            .collect();
        let f = convex_hull(&p).unwrap();
        let v = volume(&p, &f);
        assert!(v > 4.15 && v < 4.0 * std::f64::consts::PI / 3.0, "{v}");
        assert_eq!(f.len(), 2 * n - 4);
        // every point lies inside or on every face plane
        for t in &f {
            let (nrm, off) = plane(&p, *t);
            assert!(p.iter().all(|x| dot(&nrm, x) - off < 1e-12));
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let line: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        assert!(convex_hull(&line).unwrap_err().contains("collinear"));
        let same = vec![[1.0, 2.0, 3.0]; 6];
        assert!(convex_hull(&same).unwrap_err().contains("collinear"));
        let flat = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.3, 0.2, 0.0],
        ];
        assert!(convex_hull(&flat).unwrap_err().contains("coplanar"));
        assert!(convex_hull(&flat[..3]).unwrap_err().contains("at least 4"));
        let bad = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, f64::NAN]];
        assert!(convex_hull(&bad).is_err());
    }
}
