//! STL parsing from bytes (both targets: no file system here).
//!
//! Parsing is `stl_io`'s (binary and ASCII), with one correction: `stl_io` decides "ASCII" from a leading
//! `solid `, but many binary STLs (7 of the report's 18, e.g. `head/H0.STL`) start their 80-byte header with exactly
//! that. So a file whose length is exactly `84 + 50·n` for the `n` in its header is binary, whatever the header
//! says, and so is one whose first 512 bytes are not all text; only the rest of the files starting with `solid `
//! are ASCII. A binary file shorter than its triangle count needs is refused before parsing (so a random count
//! never drives an allocation), and a binary header starting with `solid ` is blanked (in a copy) before `stl_io`
//! sees it.

use super::MeshError;

/// An indexed triangle mesh ready for a vertex buffer.
///
/// **Flat-shaded**: every triangle has its own three vertices, all carrying the triangle's unit normal, computed
/// from the (scaled) positions, not taken from the file (STL normals are often zero or stale, and would be wrong
/// under non-uniform scale). The report's meshes are decimated CAD parts with hard edges, where averaged normals
/// would smear the creases. A degenerate (zero-area) triangle gets the file's normal if that is usable, else zero.
/// `indices` is therefore `0..3·triangles`, kept so the renderer can draw every mesh the same indexed way.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<[f32; 3]>,
    /// Per vertex, unit length (zero for degenerate triangles), see the type's doc.
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
}

impl TriangleMesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds `(min, max)` of the positions; both zero for an empty mesh.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        if self.positions.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

/// Parses an STL (binary or ASCII) and scales it per axis (MJCF's `<mesh scale>`); `name` is only for errors.
/// A scale with an odd number of negative components mirrors the mesh, so the winding is flipped to keep
/// triangles counter-clockwise seen from outside. Errors (never panics) on truncated or corrupt data, non-finite
/// coordinates or beyond 2^30 ([`crate::mjcf::mesh_coordinate_ok`], the loader's rule), a non-finite scale, or a file without triangles.
pub fn load_stl(bytes: &[u8], scale: [f32; 3], name: &str) -> Result<TriangleMesh, MeshError> {
    let err = |reason: String| MeshError::Stl {
        name: name.to_string(),
        reason,
    };
    if !scale.iter().all(|s| s.is_finite()) {
        return Err(err(format!("scale {scale:?} is not finite")));
    }
    let solid = bytes.starts_with(b"solid ");
    let binary_count = (bytes.len() >= 84).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    let exact_binary = binary_count.is_some_and(|n| bytes.len() as u64 == 84 + 50 * n as u64);
    let text = |b: &u8| b.is_ascii_graphic() || b.is_ascii_whitespace();
    let ascii = solid && !exact_binary && bytes.iter().take(512).all(text);

    let blanked;
    let input: &[u8] = if ascii {
        bytes
    } else {
        let Some(n) = binary_count else {
            return Err(err(format!(
                "truncated: {} bytes, a binary STL needs at least 84",
                bytes.len()
            )));
        };
        let need = 84 + 50 * n as u64;
        if (bytes.len() as u64) < need {
            return Err(err(format!(
                "truncated binary STL: the header says {n} triangles ({need} bytes), the file has {} bytes",
                bytes.len()
            )));
        }
        if solid {
            let mut copy = bytes.to_vec();
            copy[..6].fill(0);
            blanked = copy;
            &blanked
        } else {
            bytes
        }
    };

    let mut cursor = std::io::Cursor::new(input);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| err(format!("not an STL: {e}")))?;
    let flip = scale.iter().filter(|s| **s < 0.0).count() % 2 == 1;
    let mut mesh = TriangleMesh::default();
    for (i, tri) in reader.enumerate() {
        let tri = tri.map_err(|e| err(format!("triangle {i}: {e}")))?;
        // the loader's (and MuJoCo's) rule for the same file: every coordinate finite and within 2^30, so a file
        // that `info` refuses is refused here too, naming the triangle, rather than drawn as nothing
        if let Some(c) = tri
            .vertices
            .iter()
            .flat_map(|p| [p[0], p[1], p[2]])
            .find(|c| !crate::mjcf::mesh_coordinate_ok(*c))
        {
            return Err(err(format!(
                "triangle {i}: vertex coordinate {c:e} is not finite or exceeds 2^30"
            )));
        }
        let mut v = tri
            .vertices
            .map(|p| [p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]]);
        if !v.iter().flatten().all(|c| c.is_finite()) {
            return Err(err(format!(
                "triangle {i}: non-finite vertex coordinate {:?}",
                tri.vertices
            )));
        }
        if flip {
            v.swap(1, 2);
        }
        let n = face_normal(&v)
            .or_else(|| unit([tri.normal[0], tri.normal[1], tri.normal[2]]))
            .unwrap_or([0.0; 3]);
        let base = u32::try_from(mesh.positions.len()).map_err(|_| err("more than 2³² vertices".into()))?;
        mesh.positions.extend_from_slice(&v);
        mesh.normals.extend_from_slice(&[n; 3]);
        mesh.indices.extend_from_slice(&[base, base + 1, base + 2]);
    }
    if mesh.indices.is_empty() {
        return Err(err("no triangles".into()));
    }
    Ok(mesh)
}

pub(super) fn face_normal(v: &[[f32; 3]; 3]) -> Option<[f32; 3]> {
    let a = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
    let b = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
    unit([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])
}

fn unit(n: [f32; 3]) -> Option<[f32; 3]> {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    (len.is_finite() && len > 0.0).then(|| [n[0] / len, n[1] / len, n[2] / len])
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n\
                         endfacet\nendsolid t\n";

    #[test]
    fn ascii_triangle_flat_normal_and_mirror() {
        let m = load_stl(ASCII.as_bytes(), [1.0; 3], "t.stl").unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.normals, vec![[0.0, 0.0, 1.0]; 3]);
        assert_eq!(m.indices, vec![0, 1, 2]);
        assert_eq!(m.bounds(), ([0.0; 3], [1.0, 1.0, 0.0]));
        // Mirrored in x: winding flipped, so the normal still points to +z (outside stays outside).
        let m = load_stl(ASCII.as_bytes(), [-2.0, 1.0, 1.0], "t.stl").unwrap();
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
        assert_eq!(m.bounds(), ([-2.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    }

    #[test]
    fn binary_with_solid_header_and_errors() {
        let mut b = b"solid looks-ascii".to_vec();
        b.resize(80, b' ');
        b.extend_from_slice(&1u32.to_le_bytes());
        for f in [0.0f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0] {
            b.extend_from_slice(&f.to_le_bytes());
        }
        b.extend_from_slice(&[0, 0]);
        let m = load_stl(&b, [1.0; 3], "b.stl").unwrap();
        assert_eq!(m.normals[0], [-1.0, 0.0, 0.0]);
        let e = load_stl(&b[..b.len() - 1], [1.0; 3], "b.stl").unwrap_err().to_string();
        assert!(e.contains("b.stl"), "{e}");
        b[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(load_stl(&b, [1.0; 3], "b.stl").is_err());
        assert!(load_stl(&[], [1.0; 3], "e.stl").is_err());
        assert!(load_stl(b"solid x\nendsolid x\n", [1.0; 3], "e.stl").is_err());
    }
}
