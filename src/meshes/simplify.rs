//! Vertex-clustering simplification (Rossignac & Borrel 1993): snap every vertex to a cubic grid of cell size
//! `cell_m`, replace each occupied cell by the mean of its vertices, and keep the triangles whose three corners
//! land in three different cells (once each). The error is bounded by the cell diagonal, and the result is
//! flat-shaded again like [`super::load_stl`]'s output.
//!
//! Why: the report's CAD meshes spend most of their triangles on details far below a pixel — the four gripper
//! fingers alone carry 235 k of the ~390 k triangles Baxter draws — and a software rasteriser (lavapipe, llvmpipe,
//! SwiftShader in the browser) pays for each one every frame. A kept crate (`meshopt`) would mean a C++ build on
//! every target, wasm included; this is 60 lines of Rust.

use super::TriangleMesh;
use std::collections::HashMap;

/// The drawing default: 1.5 mm, under half a pixel at the default camera in a 1280×720 frame (≈ 3.4 mm/pixel at
/// the robot) and under a pixel at twice that zoom.
pub const DRAW_CELL_M: f32 = 1.5e-3;

/// `mesh` simplified on a grid of `cell_m` (see the module doc). A non-positive or non-finite cell returns the mesh
/// unchanged; a mesh that would lose every triangle (smaller than a cell) is returned unchanged too.
pub fn cluster_simplify(mesh: &TriangleMesh, cell_m: f32) -> TriangleMesh {
    if !(cell_m.is_finite() && cell_m > 0.0) || mesh.indices.is_empty() {
        return mesh.clone();
    }
    let key = |p: &[f32; 3]| p.map(|v| (v / cell_m).floor() as i64);
    // Cell → (representative index, position sum, vertex count).
    let mut cells: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<([f64; 3], u32)> = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let id = *cells.entry(key(p)).or_insert_with(|| {
                sums.push(([0.0; 3], 0));
                (sums.len() - 1) as u32
            });
            let (sum, n) = &mut sums[id as usize];
            for k in 0..3 {
                sum[k] += p[k] as f64;
            }
            *n += 1;
            id
        })
        .collect();
    let centres: Vec<[f32; 3]> = sums.iter().map(|(s, n)| s.map(|v| (v / *n as f64) as f32)).collect();
    let mut seen = std::collections::HashSet::new();
    let mut out = TriangleMesh::default();
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| remap[tri[k] as usize]);
        if a == b || b == c || a == c {
            continue;
        }
        // The same cell triple in the same winding is one triangle; rotate so the smallest id leads.
        let rotated = if a < b && a < c {
            [a, b, c]
        } else if b < c {
            [b, c, a]
        } else {
            [c, a, b]
        };
        if !seen.insert(rotated) {
            continue;
        }
        let [pa, pb, pc] = [a, b, c].map(|i| centres[i as usize]);
        let u = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let v = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len.is_nan() || len <= 0.0 {
            continue;
        }
        let n = n.map(|x| x / len);
        let base = out.positions.len() as u32;
        out.positions.extend([pa, pb, pc]);
        out.normals.extend([n; 3]);
        out.indices.extend([base, base + 1, base + 2]);
    }
    if out.indices.is_empty() { mesh.clone() } else { out }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit-ish grid of `n`×`n` quads in the z = 0 plane, side `side_m`, normals +z.
    fn plate(n: usize, side_m: f32) -> TriangleMesh {
        let mut m = TriangleMesh::default();
        let h = side_m / n as f32;
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (i as f32 * h, j as f32 * h);
                for tri in [
                    [[x, y], [x + h, y], [x + h, y + h]],
                    [[x, y], [x + h, y + h], [x, y + h]],
                ] {
                    let base = m.positions.len() as u32;
                    for [px, py] in tri {
                        m.positions.push([px, py, 0.0]);
                        m.normals.push([0.0, 0.0, 1.0]);
                    }
                    m.indices.extend([base, base + 1, base + 2]);
                }
            }
        }
        m
    }

    #[test]
    fn a_fine_plate_becomes_coarse_keeps_its_bounds_within_a_cell_and_its_normals() {
        let fine = plate(100, 0.1); // 20 000 triangles of 1 mm
        let coarse = cluster_simplify(&fine, 0.01);
        assert!(coarse.triangle_count() <= 2 * 11 * 11, "{}", coarse.triangle_count());
        assert!(coarse.triangle_count() >= 2 * 9 * 9, "{}", coarse.triangle_count());
        let ((lo0, hi0), (lo1, hi1)) = (fine.bounds(), coarse.bounds());
        for k in 0..2 {
            assert!((lo0[k] - lo1[k]).abs() <= 0.01 && (hi0[k] - hi1[k]).abs() <= 0.01);
        }
        assert!(coarse.normals.iter().all(|n| (n[2] - 1.0).abs() < 1e-5), "winding kept");
        assert_eq!(coarse.indices, (0..coarse.positions.len() as u32).collect::<Vec<_>>());
    }

    #[test]
    fn bad_cells_and_tiny_meshes_come_back_unchanged() {
        let m = plate(2, 0.001);
        assert_eq!(cluster_simplify(&m, 0.0), m);
        assert_eq!(cluster_simplify(&m, f32::NAN), m);
        assert_eq!(
            cluster_simplify(&m, 1.0),
            m,
            "everything in one cell: keep the original"
        );
    }
}
