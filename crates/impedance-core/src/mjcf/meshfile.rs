//! Reading mesh files for the loader's mass properties: STL (binary and ASCII) and Wavefront OBJ, from bytes
//! (so it runs in wasm), into single-precision vertices and triangles as MuJoCo 4.0.1 holds them
//! (`user_mesh.cc`: `LoadSTL`, `LoadOBJ` through tinyobjloader, both `float`).
//!
//! - Binary STL: 80-byte header, triangle count, 50 bytes per triangle (normal, three vertices, attribute);
//!   the file size must match the count exactly (as MuJoCo). A file that starts with `solid` and does not match
//!   the binary size is read as ASCII STL (`facet … outer loop, vertex x y z ×3, endloop, endfacet`), which
//!   MuJoCo itself does not read. Identical vertices are merged (MuJoCo's `ProcessVertices`), which matters only
//!   to the face-orientation check of `inertia="exact"`.
//! - OBJ: `v` lines (x y z; a 4th `w` or vertex colours ignored) and `f` lines (`i`, `i/t`, `i//n`, `i/t/n`;
//!   1-based, negative = relative to the vertices read so far); polygons are fan-triangulated (a quad as MuJoCo
//!   splits it: (0,1,2), (0,2,3)); texture coordinates, normals, materials, smoothing groups, lines and points
//!   are ignored. As MuJoCo (which takes tinyobjloader's first shape only), faces after a second `o`/`g`
//!   section that follows faces are ignored.
//! - Limits: at most [`MAX_VERTICES`] vertices and [`MAX_FACES`] triangles; every coordinate finite and within
//!   2^30 (MuJoCo's bound); at least 4 distinct vertices and one triangle. Errors name the line (OBJ, ASCII STL).

use std::collections::HashMap;

/// Most vertices read from one mesh file.
pub(crate) const MAX_VERTICES: usize = 2_000_000;
/// Most triangles read from one mesh file.
pub(crate) const MAX_FACES: usize = 2_000_000;

/// Vertices and triangles (indices into `vertices`) of a mesh file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MeshData {
    pub vertices: Vec<[f32; 3]>,
    pub faces: Vec<[u32; 3]>,
}

/// Parse a mesh file by its extension (`stl` or `obj`, any case). The error says what is wrong (and on which
/// line); the caller adds the file name.
pub(crate) fn parse(bytes: &[u8], extension: &str) -> Result<MeshData, String> {
    let data = match extension.to_ascii_lowercase().as_str() {
        "stl" => parse_stl(bytes)?,
        "obj" => parse_obj(bytes)?,
        other => return Err(format!("unknown mesh file type '.{other}' (STL and OBJ are read)")),
    };
    check(&data)?;
    Ok(data)
}

fn check(d: &MeshData) -> Result<(), String> {
    if d.faces.is_empty() {
        return Err("the mesh has no triangles".into());
    }
    let distinct: std::collections::HashSet<[u32; 3]> = d
        .vertices
        .iter()
        .map(|v| [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()])
        .collect();
    if distinct.len() < 4 {
        return Err(format!(
            "the mesh has {} distinct vertices, at least 4 are required (MuJoCo)",
            distinct.len()
        ));
    }
    let n = d.vertices.len();
    for (i, f) in d.faces.iter().enumerate() {
        if let Some(k) = f.iter().find(|k| **k as usize >= n) {
            return Err(format!(
                "triangle {i} uses vertex {} but the file has {n} vertices",
                *k as u64 + 1
            ));
        }
    }
    Ok(())
}

/// A vertex coordinate as MuJoCo accepts it: finite and within 2^30 (the rule for every mesh file the lab reads,
/// drawn meshes included).
pub fn coord_ok(v: f32) -> bool {
    v.is_finite() && f64::from(v).abs() <= f64::from(1u32 << 30)
}

fn parse_stl(bytes: &[u8]) -> Result<MeshData, String> {
    if bytes.is_empty() {
        return Err("the STL file is empty".into());
    }
    let binary_count = (bytes.len() >= 84).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    let binary_ok = binary_count.is_some_and(|n| 84 + 50 * n as u64 == bytes.len() as u64);
    if !binary_ok {
        let head = bytes
            .iter()
            .skip_while(|b| b.is_ascii_whitespace())
            .take(5)
            .copied()
            .collect::<Vec<u8>>();
        if head == b"solid" {
            return parse_stl_ascii(bytes);
        }
        return Err(match binary_count {
            None => format!(
                "{} bytes is too short for a binary STL file (84-byte header)",
                bytes.len()
            ),
            Some(n) => format!(
                "binary STL file with {n} triangles must have {} bytes, it has {} (truncated or not an STL file)",
                84 + 50 * n as u64,
                bytes.len()
            ),
        });
    }
    let n = binary_count.unwrap_or(0) as usize;
    if n == 0 {
        return Err("the STL file has no triangles".into());
    }
    if n > MAX_FACES {
        return Err(format!("{n} triangles is more than a mesh may have ({MAX_FACES})"));
    }
    let mut b = Dedup::default();
    for i in 0..n {
        let t = &bytes[84 + 50 * i..84 + 50 * (i + 1)];
        let mut f = [0u32; 3];
        for (j, fj) in f.iter_mut().enumerate() {
            let mut v = [0f32; 3];
            for (k, vk) in v.iter_mut().enumerate() {
                let o = 12 * (j + 1) + 4 * k;
                *vk = f32::from_le_bytes([t[o], t[o + 1], t[o + 2], t[o + 3]]);
            }
            if !v.iter().all(|x| coord_ok(*x)) {
                return Err(format!("triangle {i}: vertex {v:?} is not finite or exceeds 2^30"));
            }
            *fj = b.add(v)?;
        }
        b.faces.push(f);
    }
    Ok(b.finish())
}

/// Vertices merged when bit-identical (MuJoCo's `ProcessVertices` for STL).
#[derive(Default)]
struct Dedup {
    index: HashMap<[u32; 3], u32>,
    vertices: Vec<[f32; 3]>,
    faces: Vec<[u32; 3]>,
}

impl Dedup {
    fn add(&mut self, v: [f32; 3]) -> Result<u32, String> {
        let key = [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()];
        if let Some(i) = self.index.get(&key) {
            return Ok(*i);
        }
        if self.vertices.len() >= MAX_VERTICES {
            return Err(format!("more than {MAX_VERTICES} vertices"));
        }
        let i = self.vertices.len() as u32;
        self.vertices.push(v);
        self.index.insert(key, i);
        Ok(i)
    }
    fn finish(self) -> MeshData {
        MeshData {
            vertices: self.vertices,
            faces: self.faces,
        }
    }
}

fn text(bytes: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
        format!("line {line}: not UTF-8 text")
    })
}

fn floats3(toks: &mut std::str::SplitAsciiWhitespace<'_>, line: usize) -> Result<[f32; 3], String> {
    let mut v = [0f32; 3];
    for x in &mut v {
        let tok = toks
            .next()
            .ok_or_else(|| format!("line {line}: expected 3 coordinates"))?;
        let d: f64 = tok
            .parse()
            .map_err(|_| format!("line {line}: '{tok}' is not a number"))?;
        *x = d as f32;
        if !coord_ok(*x) {
            return Err(format!("line {line}: coordinate '{tok}' is not finite or exceeds 2^30"));
        }
    }
    Ok(v)
}

fn parse_stl_ascii(bytes: &[u8]) -> Result<MeshData, String> {
    let s = text(bytes)?;
    let mut b = Dedup::default();
    let mut pending: Vec<u32> = Vec::with_capacity(3);
    let mut in_facet = false;
    for (i, raw) in s.lines().enumerate() {
        let line = i + 1;
        let mut toks = raw.split_ascii_whitespace();
        match toks.next() {
            Some("facet") => {
                if in_facet {
                    return Err(format!("line {line}: 'facet' inside a facet"));
                }
                in_facet = true;
                pending.clear();
            }
            Some("vertex") => {
                if !in_facet {
                    return Err(format!("line {line}: 'vertex' outside a facet"));
                }
                if pending.len() == 3 {
                    return Err(format!("line {line}: a facet has more than 3 vertices"));
                }
                let v = floats3(&mut toks, line)?;
                pending.push(b.add(v)?);
            }
            Some("endfacet") => {
                if !in_facet || pending.len() != 3 {
                    return Err(format!("line {line}: a facet needs exactly 3 vertices"));
                }
                if b.faces.len() >= MAX_FACES {
                    return Err(format!("more than {MAX_FACES} triangles"));
                }
                b.faces.push([pending[0], pending[1], pending[2]]);
                in_facet = false;
            }
            Some("solid" | "endsolid" | "outer" | "endloop") | None => {}
            Some(tok) => return Err(format!("line {line}: unexpected '{tok}' in an ASCII STL file")),
        }
    }
    if in_facet {
        return Err("the ASCII STL file ends inside a facet".into());
    }
    Ok(b.finish())
}

fn parse_obj(bytes: &[u8]) -> Result<MeshData, String> {
    let s = text(bytes)?;
    let mut vertices: Vec<[f32; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    // After a new `o`/`g` section that follows faces, MuJoCo's reader is in its second shape: ignore faces.
    let mut first_shape_done = false;
    let mut poly: Vec<u32> = Vec::new();
    for (i, raw) in s.lines().enumerate() {
        let line = i + 1;
        let mut toks = raw.split_ascii_whitespace();
        match toks.next() {
            Some("v") => {
                if vertices.len() >= MAX_VERTICES {
                    return Err(format!("line {line}: more than {MAX_VERTICES} vertices"));
                }
                vertices.push(floats3(&mut toks, line)?);
            }
            Some("o" | "g") if !faces.is_empty() => first_shape_done = true,
            Some("f") => {
                poly.clear();
                for tok in toks {
                    let first = tok.split('/').next().unwrap_or("");
                    let k: i64 = first
                        .parse()
                        .map_err(|_| format!("line {line}: '{tok}' is not a vertex index"))?;
                    let n = vertices.len() as i64;
                    let idx = match k {
                        0 => return Err(format!("line {line}: vertex index 0 (OBJ indices start at 1)")),
                        k if k > 0 => k - 1,
                        k => n + k,
                    };
                    if idx < 0 || idx >= MAX_VERTICES as i64 {
                        return Err(format!(
                            "line {line}: vertex index {k} is out of range ({n} vertices read)"
                        ));
                    }
                    poly.push(idx as u32);
                }
                if poly.len() < 3 {
                    return Err(format!("line {line}: a face needs at least 3 vertices"));
                }
                if first_shape_done {
                    continue;
                }
                for k in 1..poly.len() - 1 {
                    if faces.len() >= MAX_FACES {
                        return Err(format!("line {line}: more than {MAX_FACES} triangles"));
                    }
                    faces.push([poly[0], poly[k], poly[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let n = vertices.len();
    if let Some(f) = faces.iter().find(|f| f.iter().any(|k| *k as usize >= n)) {
        let k = f.iter().find(|k| **k as usize >= n).copied().unwrap_or(0);
        return Err(format!(
            "a face uses vertex {} but the file has {n} vertices",
            k as u64 + 1
        ));
    }
    Ok(MeshData { vertices, faces })
}

#[cfg(test)]
mod tests {

    /// Not a test: writes the points MuJoCo's qhull (and our hull builder) receives for the mesh file
    /// `$QHULL_MESH` (its vertices as read, widened to double) to `$QHULL_OUT`, in the format of
    /// scripts/qhull-trace (the count, then each point's three f64 bit patterns in hex).
    #[test]
    #[ignore]
    fn qhull_input_dump() {
        let (Ok(mesh), Ok(out)) = (std::env::var("QHULL_MESH"), std::env::var("QHULL_OUT")) else {
            panic!("set QHULL_MESH (a mesh file) and QHULL_OUT (the points file to write)");
        };
        let bytes = std::fs::read(&mesh).expect("reads the mesh file");
        let ext = mesh.rsplit('.').next().unwrap_or_default();
        let data = parse(&bytes, ext).expect("parses the mesh file");
        let mut txt = format!("{}\n", data.vertices.len());
        for v in &data.vertices {
            let [x, y, z] = v.map(|c| f64::from(c).to_bits());
            txt += &format!("{x:016x} {y:016x} {z:016x}\n");
        }
        std::fs::write(&out, txt).expect("writes the points");
    }

    use super::*;

    fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for x in v {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    const TET: [[[f32; 3]; 3]; 4] = [
        [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]],
        [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        [[0., 0., 0.], [0., 0., 1.], [0., 1., 0.]],
        [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
    ];

    #[test]
    fn binary_and_ascii_stl_and_obj_give_the_same_tetrahedron() {
        let b = parse(&binary_stl(&TET), "STL").unwrap();
        assert_eq!(b.vertices.len(), 4, "shared vertices merged");
        assert_eq!(b.faces.len(), 4);
        let mut ascii = String::from("solid t\n");
        for t in TET {
            ascii.push_str("facet normal 0 0 0\n outer loop\n");
            for v in t {
                ascii.push_str(&format!("  vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            ascii.push_str(" endloop\nendfacet\n");
        }
        ascii.push_str("endsolid t\n");
        assert_eq!(parse(ascii.as_bytes(), "stl").unwrap(), b);
        let obj = "# tet\nv 0 0 0\nv 0 1 0\nv 1 0 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\nusemtl x\ns off\n\
                   f 1/1/1 2/1/1 3/1/1\nf -4//1 -2//1 -1//1\nf 1 4 2\nf 3 2 4\n";
        let o = parse(obj.as_bytes(), "obj").unwrap();
        assert_eq!(o.vertices, b.vertices);
        assert_eq!(o.faces, b.faces);
        // A quad is split as MuJoCo splits it; faces of a second group are ignored.
        let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\ng a\nf 1 2 3 4\nf 1 2 5\ng b\nf 2 3 5\n";
        assert_eq!(
            parse(quad.as_bytes(), "obj").unwrap().faces,
            [[0, 1, 2], [0, 2, 3], [0, 1, 4]]
        );
    }

    #[test]
    fn stl_vertices_merge_when_bit_identical_so_signed_zeros_stay_apart() {
        // The tetrahedron with its origin written as 0, -0 and mixed signed zeros in three triangles: MuJoCo 4.0.1
        // compiles it with mesh_vertnum 6 (checked with its C library), not 4.
        let mut t = TET;
        t[1][0] = [-0.0, 0.0, -0.0];
        t[2][0] = [0.0, -0.0, 0.0];
        let d = parse(&binary_stl(&t), "stl").unwrap();
        assert_eq!(d.vertices.len(), 6);
        assert_eq!(d.faces, [[0, 1, 2], [3, 2, 4], [5, 4, 1], [2, 1, 4]]);
    }

    #[test]
    fn malformed_meshes_are_refused_with_the_reason() {
        let mut b = binary_stl(&TET);
        b.truncate(b.len() - 7);
        let e = parse(&b, "stl").unwrap_err();
        assert!(e.contains("must have 284 bytes, it has 277"), "{e}");
        assert!(parse(&[], "stl").unwrap_err().contains("empty"));
        assert!(parse(&binary_stl(&[]), "stl").unwrap_err().contains("no triangles"));
        let e = parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n", "obj").unwrap_err();
        assert!(e.contains("uses vertex 9 but the file has 4 vertices"), "{e}");
        let e = parse(b"v 0 0 0\nv 1 0 nan\n", "obj").unwrap_err();
        assert!(e.starts_with("line 2:"), "{e}");
        let e = parse(b"v 0 0 0\nv 1 x 0\n", "obj").unwrap_err();
        assert!(e.contains("line 2: 'x' is not a number"), "{e}");
        let e = parse(b"v 0 0 0\nv 1 0 0\nf 1 -5 2\n", "obj").unwrap_err();
        assert!(e.contains("line 3: vertex index -5 is out of range"), "{e}");
        assert!(parse(b"v 0 0 0\n", "obj").unwrap_err().contains("no triangles"));
        let e = parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj").unwrap_err();
        assert!(e.contains("3 distinct vertices"), "{e}");
        let e = parse(
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n",
            "stl",
        )
        .unwrap_err();
        assert!(e.contains("line 6: a facet needs exactly 3 vertices"), "{e}");
        assert!(parse(b"xyz", "ply").unwrap_err().contains("unknown mesh file type"));
    }

    #[test]
    fn random_and_mutated_files_never_panic() {
        let mut rng = fastrand::Rng::with_seed(11);
        let stl = binary_stl(&TET);
        let obj = b"v 0 0 0\nv 0 1 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n".to_vec();
        for i in 0..3000 {
            let mut b = if i % 3 == 0 {
                stl.clone()
            } else if i % 3 == 1 {
                obj.clone()
            } else {
                Vec::new()
            };
            if b.is_empty() {
                b = (0..rng.usize(0..400)).map(|_| rng.u8(..)).collect();
            } else {
                for _ in 0..rng.usize(1..6) {
                    let k = rng.usize(..b.len());
                    b[k] = rng.u8(..);
                }
            }
            for ext in ["stl", "obj"] {
                if let Ok(d) = parse(&b, ext) {
                    for scale in [[1.0, 1.0, 1.0], [1e-3, -1.0, 2.0], [1e300, 1e300, 1e300]] {
                        for mode in [
                            super::super::meshinertia::MeshInertia::Legacy,
                            super::super::meshinertia::MeshInertia::Exact,
                            super::super::meshinertia::MeshInertia::Shell,
                        ] {
                            let _ = super::super::meshinertia::process(
                                &d,
                                scale,
                                [0.1, 0.0, 0.0],
                                [0.0, 1.0, 0.0, 0.0],
                                mode,
                            );
                        }
                    }
                }
            }
        }
    }
}
