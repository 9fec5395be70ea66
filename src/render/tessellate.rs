//! Unit meshes of MuJoCo's primitive geoms, tessellated once and scaled per instance by the geom `size`.
//!
//! Every vertex carries `cap`: the vertex shader places it at `position · scale.xyz + (0, 0, cap · scale.w)`.
//! That lets one unit capsule (two hemispheres of radius 1, `cap` = ±1) serve every radius and half-length
//! without distorting its ends; for the other primitives `cap` is 0.
//!
//! | kind | unit mesh | instance scale (x, y, z; w) |
//! | --- | --- | --- |
//! | sphere | radius 1 | (r, r, r; 0) |
//! | ellipsoid | radius 1 | (a, b, c; 0) |
//! | capsule | hemispheres of radius 1 at z = 0, shifted by `cap` | (r, r, r; half-length) |
//! | cylinder | radius 1, z ∈ [−1, 1], capped | (r, r, half-length; 0) |
//! | box | [−1, 1]³, flat faces | (half-sizes; 0) |
//! | plane | [−1, 1]² at z = 0, facing +z | (half-extents, 1; 0) |

use crate::meshes::TriangleMesh;

/// Vertex of a unit mesh: position, normal, capsule shift.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub cap: f32,
}

/// The primitives drawn from unit meshes (MuJoCo's geom types other than mesh).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Primitive {
    Plane,
    Sphere,
    Capsule,
    Cylinder,
    Box,
}

impl Primitive {
    pub const ALL: [Primitive; 5] = [Self::Plane, Self::Sphere, Self::Capsule, Self::Cylinder, Self::Box];
}

/// Indexed triangles, counter-clockwise seen from outside.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UnitMesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl UnitMesh {
    fn push(&mut self, position: [f32; 3], normal: [f32; 3], cap: f32) -> u32 {
        self.vertices.push(Vertex { position, normal, cap });
        (self.vertices.len() - 1) as u32
    }

    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.indices.extend_from_slice(&[a, b, c, a, c, d]);
    }

    /// A caller's mesh for drawing flat-shaded (the shader takes each triangle's normal from screen-space
    /// derivatives, see `params.y` in shaders/scene.wgsl): corners at bit-identical positions are welded into one
    /// vertex, so a closed STL surface runs ~6× fewer vertices through the vertex shader than one vertex per
    /// corner. Triangles with an out-of-range index are dropped.
    pub fn welded_from_mesh_data(mesh: &TriangleMesh) -> Self {
        let n = mesh.positions.len();
        let mut index_of: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::new();
        let mut out = UnitMesh::default();
        let mut remap = vec![0u32; n];
        for (i, p) in mesh.positions.iter().enumerate() {
            let key = p.map(f32::to_bits);
            remap[i] = *index_of.entry(key).or_insert_with(|| {
                out.vertices.push(Vertex {
                    position: *p,
                    normal: mesh.normals.get(i).copied().unwrap_or([0.0, 0.0, 1.0]),
                    cap: 0.0,
                });
                (out.vertices.len() - 1) as u32
            });
        }
        out.indices = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| (i as usize) < n))
            .flatten()
            .map(|&i| remap[i as usize])
            .collect();
        out
    }

    /// A caller's mesh (for mesh geoms), drawn with `cap` 0.
    pub fn from_mesh_data(mesh: &TriangleMesh) -> Self {
        let n = mesh.positions.len();
        let vertices = (0..n)
            .map(|i| Vertex {
                position: mesh.positions[i],
                normal: mesh.normals.get(i).copied().unwrap_or([0.0, 0.0, 1.0]),
                cap: 0.0,
            })
            .collect();
        let indices = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| (i as usize) < n))
            .flatten()
            .copied()
            .collect();
        Self { vertices, indices }
    }
}

/// Segments around the axis of round primitives and rings from pole to pole.
pub const SEGMENTS: u32 = 48;
pub const RINGS: u32 = 24;

pub fn unit_mesh(kind: Primitive) -> UnitMesh {
    match kind {
        Primitive::Plane => plane(),
        Primitive::Sphere => sphere(SEGMENTS, RINGS, false),
        Primitive::Capsule => sphere(SEGMENTS, RINGS, true),
        Primitive::Cylinder => cylinder(SEGMENTS),
        Primitive::Box => cube(),
    }
}

fn plane() -> UnitMesh {
    let mut m = UnitMesh::default();
    let n = [0.0, 0.0, 1.0];
    let v: Vec<u32> = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
        .iter()
        .map(|&[x, y]| m.push([x, y, 0.0], n, 0.0))
        .collect();
    m.quad(v[0], v[1], v[2], v[3]);
    m
}

/// Unit sphere from latitude rings; with `capsule`, an equator ring is doubled and the upper half gets `cap` +1,
/// the lower −1, so the shader can pull the hemispheres apart into a capsule (the gap becomes its side).
fn sphere(segments: u32, rings: u32, capsule: bool) -> UnitMesh {
    let mut m = UnitMesh::default();
    let rings = rings + rings % 2; // even: a ring on the equator
    let mut ring_starts = Vec::new();
    for r in 0..=rings {
        let polar = std::f32::consts::PI * r as f32 / rings as f32;
        let caps: &[f32] = if !capsule {
            &[0.0]
        } else if 2 * r < rings {
            &[1.0]
        } else if 2 * r == rings {
            &[1.0, -1.0]
        } else {
            &[-1.0]
        };
        for &cap in caps {
            ring_starts.push(m.vertices.len() as u32);
            for s in 0..=segments {
                let az = std::f32::consts::TAU * s as f32 / segments as f32;
                let p = [polar.sin() * az.cos(), polar.sin() * az.sin(), polar.cos()];
                m.push(p, p, cap);
            }
        }
    }
    for w in ring_starts.windows(2) {
        let (a, b) = (w[0], w[1]);
        for s in 0..segments {
            // Ring a is above ring b; going around +z counter-clockwise.
            m.quad(b + s, b + s + 1, a + s + 1, a + s);
        }
    }
    // Drop the degenerate triangles at the poles (zero area: two vertices coincide).
    let v = &m.vertices;
    let keep: Vec<u32> = m
        .indices
        .chunks(3)
        .filter(|t| {
            let p = |i: u32| nalgebra::Vector3::from(v[i as usize].position);
            let caps_differ = t.iter().any(|&i| v[i as usize].cap != v[t[0] as usize].cap);
            (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0]))).norm() > 1e-9 || caps_differ
        })
        .flatten()
        .copied()
        .collect();
    m.indices = keep;
    m
}

fn cylinder(segments: u32) -> UnitMesh {
    let mut m = UnitMesh::default();
    let ring = |m: &mut UnitMesh, z: f32, radial_normal: bool| -> u32 {
        let start = m.vertices.len() as u32;
        for s in 0..=segments {
            let az = std::f32::consts::TAU * s as f32 / segments as f32;
            let (c, sn) = (az.cos(), az.sin());
            let n = if radial_normal {
                [c, sn, 0.0]
            } else {
                [0.0, 0.0, z.signum()]
            };
            m.push([c, sn, z], n, 0.0);
        }
        start
    };
    let (bottom, top) = (ring(&mut m, -1.0, true), ring(&mut m, 1.0, true));
    for s in 0..segments {
        m.quad(bottom + s, bottom + s + 1, top + s + 1, top + s);
    }
    for z in [-1.0f32, 1.0] {
        let rim = ring(&mut m, z, false);
        let centre = m.push([0.0, 0.0, z], [0.0, 0.0, z], 0.0);
        for s in 0..segments {
            if z > 0.0 {
                m.indices.extend_from_slice(&[centre, rim + s, rim + s + 1]);
            } else {
                m.indices.extend_from_slice(&[centre, rim + s + 1, rim + s]);
            }
        }
    }
    m
}

fn cube() -> UnitMesh {
    let mut m = UnitMesh::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b;
                p
            };
            let ids: Vec<u32> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(a, b)| m.push(corner(a, b), n, 0.0))
                .collect();
            // u × v = +axis: counter-clockwise from outside on the + face, reversed on the − face.
            if sign > 0.0 {
                m.quad(ids[0], ids[1], ids[2], ids[3]);
            } else {
                m.quad(ids[0], ids[3], ids[2], ids[1]);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    #[test]
    fn welding_shares_identical_corners_and_keeps_the_triangles() {
        // Two triangles of a square, one vertex per corner as the STL loader emits them.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mesh = TriangleMesh {
            positions: p.to_vec(),
            normals: vec![[0.0, 0.0, 1.0]; 6],
            indices: (0..6).collect(),
        };
        let welded = UnitMesh::welded_from_mesh_data(&mesh);
        assert_eq!(welded.vertices.len(), 4);
        assert_eq!(welded.indices.len(), 6);
        for (k, &i) in welded.indices.iter().enumerate() {
            assert_eq!(
                welded.vertices[i as usize].position, p[k],
                "corner {k} keeps its position"
            );
        }
    }

    use super::*;
    use nalgebra::Vector3;

    /// Place vertices as the shader does for a given scale.
    fn placed(m: &UnitMesh, scale: [f32; 4]) -> Vec<Vector3<f32>> {
        m.vertices
            .iter()
            .map(|v| {
                let p = v.position;
                Vector3::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2] + v.cap * scale[3])
            })
            .collect()
    }

    /// Signed volume by the divergence theorem: positive iff the triangles wind counter-clockwise from outside.
    fn volume(m: &UnitMesh, scale: [f32; 4]) -> f32 {
        let p = placed(m, scale);
        m.indices
            .chunks(3)
            .map(|t| p[t[0] as usize].dot(&p[t[1] as usize].cross(&p[t[2] as usize])) / 6.0)
            .sum()
    }

    #[test]
    fn closed_primitives_have_the_volume_of_their_mujoco_size() {
        use std::f32::consts::PI;
        let rel = |a: f32, b: f32| ((a - b) / b).abs();
        let sphere = unit_mesh(Primitive::Sphere);
        assert!(rel(volume(&sphere, [0.2, 0.2, 0.2, 0.0]), 4.0 / 3.0 * PI * 0.008) < 0.01);
        assert!(rel(volume(&sphere, [0.1, 0.2, 0.3, 0.0]), 4.0 / 3.0 * PI * 0.006) < 0.01);
        let (r, h) = (0.165, 0.25);
        let capsule = volume(&unit_mesh(Primitive::Capsule), [r, r, r, h]);
        assert!(
            rel(capsule, PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r * r * r) < 0.01,
            "{capsule}"
        );
        let cylinder = volume(&unit_mesh(Primitive::Cylinder), [0.06, 0.06, 0.1361, 0.0]);
        assert!(rel(cylinder, PI * 0.06 * 0.06 * 2.0 * 0.1361) < 0.01);
        let cube = volume(&unit_mesh(Primitive::Box), [0.46, 0.425, 0.16, 0.0]);
        assert!(rel(cube, 8.0 * 0.46 * 0.425 * 0.16) < 1e-5);
    }

    #[test]
    fn normals_are_unit_and_point_outwards() {
        for kind in [
            Primitive::Sphere,
            Primitive::Capsule,
            Primitive::Cylinder,
            Primitive::Box,
        ] {
            let m = unit_mesh(kind);
            assert!(m.indices.len().is_multiple_of(3) && m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            for v in &m.vertices {
                let n = Vector3::from(v.normal);
                assert!((n.norm() - 1.0).abs() < 1e-5, "{kind:?}");
                // Outward: from the unit mesh's centre (a capsule hemisphere's own centre) towards the vertex.
                assert!(n.dot(&Vector3::from(v.position)) > 0.0, "{kind:?} {v:?}");
            }
        }
        let plane = unit_mesh(Primitive::Plane);
        assert_eq!(plane.indices.len(), 6);
        assert!(volume(&plane, [1.0, 1.0, 1.0, 0.0]).abs() < 1e-6);
    }

    #[test]
    fn capsule_spans_its_half_length_plus_radius() {
        let p = placed(&unit_mesh(Primitive::Capsule), [0.1, 0.1, 0.1, 0.3]);
        let zmax = p.iter().map(|v| v.z).fold(f32::MIN, f32::max);
        let zmin = p.iter().map(|v| v.z).fold(f32::MAX, f32::min);
        assert!((zmax - 0.4).abs() < 1e-6 && (zmin + 0.4).abs() < 1e-6);
    }

    #[test]
    fn mesh_data_drops_triangles_with_out_of_range_indices_and_partial_triangles() {
        let mesh = TriangleMesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2, 0, 9, 1, 2],
        };
        let m = UnitMesh::from_mesh_data(&mesh);
        assert_eq!(m.indices, vec![0, 1, 2]);
    }
}
