//! STL loading of the report's meshes (`../shared/assets/baxter/meshes/`), checked against an independent reading:
//! the triangle count straight from the binary header (80 bytes, then a u32 little-endian count) and the bounds
//! from our own loop over the raw little-endian floats (50 bytes per triangle: normal, three vertices,
//! attribute), not through `stl_io` or `load_stl`. Then corrupt input: truncated files and random bytes must give
//! errors naming the file, never panics.

use impedance_lab::meshes::{MeshError, load_stl, manifest};

const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

fn read(path: &str) -> Vec<u8> {
    std::fs::read(format!("{MESHES}/{path}")).unwrap_or_else(|e| panic!("{MESHES}/{path}: {e}"))
}

/// Independent reading of a binary STL: (triangle count, min, max).
fn raw_binary(bytes: &[u8]) -> (usize, [f32; 3], [f32; 3]) {
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "the report's meshes are all binary STL");
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for t in 0..n {
        for v in 0..3 {
            for k in 0..3 {
                let x = f(84 + 50 * t + 12 + 12 * v + 4 * k);
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
    }
    (n, lo, hi)
}

#[test]
fn every_report_mesh_loads_with_header_count_and_raw_bounds() {
    let entries = manifest();
    assert_eq!(entries.len(), 18);
    for e in &entries {
        let bytes = read(&e.path);
        let (n, lo, hi) = raw_binary(&bytes);
        let m = load_stl(&bytes, [1.0; 3], &e.path).unwrap_or_else(|err| panic!("{err}"));
        assert_eq!(m.triangle_count(), n, "{}", e.path);
        assert_eq!(
            (m.positions.len(), m.normals.len(), m.indices.len()),
            (3 * n, 3 * n, 3 * n),
            "{}",
            e.path
        );
        assert!(
            m.indices.iter().enumerate().all(|(i, &ix)| ix as usize == i),
            "{}",
            e.path
        );
        assert_eq!(m.bounds(), (lo, hi), "{}", e.path);
        for nrm in &m.normals {
            let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
            assert!(len == 0.0 || (len - 1.0).abs() < 1e-5, "{}: normal {nrm:?}", e.path);
        }
        // MJCF-style scale: bounds scale per axis (exactly, for a power of two).
        let s = load_stl(&bytes, [0.5, 2.0, 0.25], &e.path).unwrap();
        assert_eq!(
            s.bounds(),
            (
                [lo[0] * 0.5, lo[1] * 2.0, lo[2] * 0.25],
                [hi[0] * 0.5, hi[1] * 2.0, hi[2] * 0.25]
            )
        );
    }
}

#[test]
fn truncated_meshes_are_errors_naming_the_file() {
    for path in ["head/H0.STL", "base/PEDESTAL.STL", "wrist/W2.STL"] {
        let bytes = read(path);
        for cut in [0, 10, 80, 83, 84 + 25, bytes.len() / 2, bytes.len() - 1] {
            match load_stl(&bytes[..cut], [1.0; 3], path) {
                Err(e @ MeshError::Stl { .. }) => assert!(e.to_string().contains(path), "{e}"),
                other => panic!("{path} cut at {cut}: expected an STL error, got {other:?}"),
            }
        }
    }
}

#[test]
fn random_bytes_are_errors_never_panics() {
    let mut rng = fastrand::Rng::with_seed(0x57_1e);
    for i in 0..500 {
        let len = rng.usize(0..4000);
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.u8(..)).collect();
        if i % 3 == 0 {
            // Look like ASCII STL, then garbage.
            bytes.splice(0..0, b"solid junk\nfacet normal 0 0 1\n".iter().copied());
        }
        let r = load_stl(&bytes, [1.0; 3], "random.stl");
        assert!(
            matches!(&r, Err(MeshError::Stl { name, .. }) if name == "random.stl"),
            "case {i}: {r:?}"
        );
    }
    // A real mesh with random bytes written over its triangles: loads or errors, never panics, never non-finite.
    let good = read("lower_elbow/E1.STL");
    for _ in 0..50 {
        let mut bytes = good.clone();
        for _ in 0..200 {
            let at = rng.usize(84..bytes.len());
            bytes[at] = rng.u8(..);
        }
        if let Ok(m) = load_stl(&bytes, [1.0; 3], "E1.STL") {
            assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
        }
    }
}

/// One binary STL triangle with these vertices.
fn binary_stl(v: [[f32; 3]; 3]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 12]);
    for p in v {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b.extend_from_slice(&[0u8; 2]);
    b
}

#[test]
fn coordinates_the_loader_refuses_are_refused_for_drawing_too() {
    // 3e38 is finite in f32, beyond the loader's (and MuJoCo's) 2^30: `info` refuses the file, so must drawing,
    // instead of drawing nothing
    let huge = binary_stl([[0.0, 0.0, 0.0], [3e38, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let e = load_stl(&huge, [1.0; 3], "huge.stl").expect_err("3e38 is refused");
    let text = e.to_string();
    assert!(
        text.contains("huge.stl") && text.contains("triangle 0") && text.contains("3e38"),
        "{text}"
    );
    assert!(text.len() < 200, "a short number: {text}");
    // the largest accepted coordinate still loads
    let edge = binary_stl([[0.0, 0.0, 0.0], [(1u32 << 30) as f32, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    assert_eq!(
        load_stl(&edge, [1.0; 3], "edge.stl")
            .expect("2^30 loads")
            .triangle_count(),
        1
    );
}
