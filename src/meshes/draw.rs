//! From bytes to what the renderer draws, once for both shells: each file checked against its entry of the
//! SHA-256 list ([`MeshEntry::verify`]), parsed with its model mesh's scale ([`load_stl`]) and simplified for
//! drawing ([`cluster_simplify`] at [`DRAW_CELL_M`]). The shells only move bytes: the desktop reads a directory
//! ([`super::load_draw_meshes`]), the browser fetches the files and hands them to [`MeshFiles::verified`].

use super::{DRAW_CELL_M, MeshEntry, MeshError, TriangleMesh, cluster_simplify, load_stl};
use crate::Model;
use sha2::{Digest, Sha256};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

/// Lowercase hex of a digest, as the SHA-256 list writes hashes.
pub(super) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The SHA-256 of `bytes`, lowercase hex.
pub(super) fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

impl MeshEntry {
    /// Ok when `actual` (a SHA-256, lowercase hex) is this entry's hash, else [`MeshError::HashMismatch`] naming
    /// the file.
    pub(super) fn check_sha256(&self, actual: String) -> Result<(), MeshError> {
        if actual == self.sha256 {
            return Ok(());
        }
        Err(MeshError::HashMismatch {
            file: self.path.clone(),
            expected: self.sha256.clone(),
            actual,
        })
    }

    /// Ok when `bytes` hash to this entry's SHA-256, else [`MeshError::HashMismatch`] naming the file.
    pub fn verify(&self, bytes: &[u8]) -> Result<(), MeshError> {
        self.check_sha256(sha256_hex(bytes))
    }
}

/// A model mesh's file as the SHA-256 list writes paths ([`MeshEntry::path`]): `/`-separated, without a leading
/// `./`.
pub(super) fn list_path(file: &Path) -> String {
    let path = file.to_string_lossy().replace('\\', "/");
    match path.strip_prefix("./") {
        Some(rest) => rest.to_string(),
        None => path,
    }
}

/// Every mesh of `model`, in model order, parsed with its scale from the bytes `read` gives for its file (with
/// the name that errors use for it). The first failure, reading or parsing, is the error.
pub(super) fn parse_model_meshes<'a>(
    model: &Model,
    mut read: impl FnMut(&Path) -> Result<(Cow<'a, [u8]>, String), MeshError>,
) -> Result<Vec<TriangleMesh>, MeshError> {
    model
        .meshes
        .iter()
        .map(|mesh| {
            let (bytes, name) = read(&mesh.file)?;
            let s = mesh.scale;
            let scale = [s.x as f32, s.y as f32, s.z as f32];
            let obj = mesh.file.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
            let mut m = if obj {
                load_obj(&bytes, scale, &name)?
            } else {
                load_stl(&bytes, scale, &name)?
            };
            to_geom_frame(mesh, &mut m);
            Ok(m)
        })
        .collect()
}

/// Parses a Wavefront OBJ with the loader's own reader ([`crate::mjcf::read_mesh_triangles`]: the vertices and
/// triangles MuJoCo reads) and scales it per axis, flat-shaded like [`load_stl`] (one vertex triple per triangle
/// with the face normal; the winding flipped under a mirroring scale). `name` is only for errors.
pub(super) fn load_obj(bytes: &[u8], scale: [f32; 3], name: &str) -> Result<TriangleMesh, MeshError> {
    let err = |reason: String| MeshError::Obj {
        name: name.to_string(),
        reason,
    };
    if !scale.iter().all(|s| s.is_finite()) {
        return Err(err(format!("scale {scale:?} is not finite")));
    }
    let (vertices, faces) = crate::mjcf::read_mesh_triangles(bytes, "obj").map_err(err)?;
    let flip = scale.iter().filter(|s| **s < 0.0).count() % 2 == 1;
    let mut mesh = TriangleMesh {
        positions: Vec::with_capacity(3 * faces.len()),
        normals: Vec::with_capacity(3 * faces.len()),
        indices: Vec::with_capacity(3 * faces.len()),
    };
    for f in &faces {
        let p = |k: u32| {
            let v = vertices[k as usize];
            [v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]]
        };
        let mut v = [p(f[0]), p(f[1]), p(f[2])];
        if flip {
            v.swap(1, 2);
        }
        let n = super::stl::face_normal(&v).unwrap_or([0.0; 3]);
        let base = u32::try_from(mesh.positions.len()).map_err(|_| err("more than 2³² vertices".into()))?;
        mesh.positions.extend_from_slice(&v);
        mesh.normals.extend_from_slice(&[n; 3]);
        mesh.indices.extend_from_slice(&[base, base + 1, base + 2]);
    }
    Ok(mesh)
}

/// Move the (scaled) file vertices into the frame of the geoms that use the mesh: when the loader read the mesh,
/// mesh geoms' poses include the mesh's inertial frame (MuJoCo's `geom_pos`/`geom_quat`), so a vertex goes to
/// `frame_quat⁻¹ · (scale ⊙ v − scale ⊙ refpos − frame_pos)` (`refquat` is the identity in every Menagerie
/// model; otherwise [`crate::model::Mesh::vertex_in_geom_frame`] on the unscaled vertex). Normals rotate.
fn to_geom_frame(mesh: &crate::model::Mesh, m: &mut TriangleMesh) {
    if !mesh.read {
        return;
    }
    let inv = mesh.frame_quat.inverse();
    let off = mesh.refpos.component_mul(&mesh.scale) + mesh.frame_pos;
    let ref_identity = mesh.refquat.angle() == 0.0;
    for p in &mut m.positions {
        let v = nalgebra::Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let g = if ref_identity || mesh.scale.iter().any(|x| *x == 0.0) {
            inv * (v - off)
        } else {
            mesh.vertex_in_geom_frame(v.component_div(&mesh.scale))
        };
        *p = [g.x as f32, g.y as f32, g.z as f32];
    }
    let rot = (inv * mesh.refquat.inverse()).cast::<f32>();
    for n in &mut m.normals {
        let r = rot * nalgebra::Vector3::new(n[0], n[1], n[2]);
        *n = [r.x, r.y, r.z];
    }
}

/// Parsed meshes as drawn: each simplified on the [`DRAW_CELL_M`] grid (a software rasteriser pays for every
/// triangle, and most of the CAD meshes' triangles are far below a pixel).
pub(super) fn for_drawing(meshes: &[TriangleMesh]) -> Vec<TriangleMesh> {
    meshes.iter().map(|m| cluster_simplify(m, DRAW_CELL_M)).collect()
}

/// Mesh files in memory (what the browser fetched), by list path, every one verified against its entry of the
/// SHA-256 list: only [`MeshFiles::verified`] makes one with files.
#[derive(Clone, Debug, Default)]
pub struct MeshFiles {
    files: HashMap<String, Vec<u8>>,
}

impl MeshFiles {
    /// The files of `fetched` (list entries, each with the bytes obtained for it), each checked with
    /// [`MeshEntry::verify`]; the first mismatch is the error.
    pub fn verified(fetched: impl IntoIterator<Item = (MeshEntry, Vec<u8>)>) -> Result<Self, MeshError> {
        let mut files = HashMap::new();
        for (entry, bytes) in fetched {
            entry.verify(&bytes)?;
            files.insert(entry.path, bytes);
        }
        Ok(MeshFiles { files })
    }

    /// How many files there are.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether there are none (a build without meshes).
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// The model's meshes as drawn, in model order (what the renderer takes): each parsed with its scale from the
    /// file at its list path and simplified, as natively ([`super::load_draw_meshes`]). A file that is not here is
    /// [`MeshError::MissingFile`], a malformed one [`MeshError::Stl`], each naming the file.
    pub fn draw_meshes(&self, model: &Model) -> Result<Vec<TriangleMesh>, MeshError> {
        let parsed = parse_model_meshes(model, |file| {
            let path = list_path(file);
            match self.files.get(&path) {
                Some(bytes) => Ok((Cow::Borrowed(bytes.as_slice()), path)),
                None => Err(MeshError::MissingFile { file: path }),
            }
        })?;
        Ok(for_drawing(&parsed))
    }
}

/// The browser's Baxter meshes (fetched with the page) for [`super::draw_meshes_for`].
impl super::BaxterMeshes for MeshFiles {
    fn baxter_meshes(&self, model: &Model) -> Result<super::BaxterFound, String> {
        if self.is_empty() {
            return Err("this build has no meshes".into());
        }
        self.draw_meshes(model)
            .map(|meshes| super::BaxterFound {
                meshes,
                from: format!("the report's meshes ({} files)", self.len()),
                fetched: false,
            })
            .map_err(|e| e.to_string())
    }
}

/// The model's meshes as drawn, in model order, from files in memory (a robot the browser fetched, a folder the
/// user picked): each at [`Model::mesh_dir`]`/file` in `files` ([`crate::files::MemoryFiles::find`]: by name when
/// the folders were lost), as [`crate::mjcf::load_memory`] set it, parsed
/// with its scale and simplified as [`MeshFiles::draw_meshes`] does. A file not in the set is
/// [`MeshError::MissingFile`], naming it.
pub fn draw_meshes_in(model: &Model, files: &crate::files::MemoryFiles) -> Result<Vec<TriangleMesh>, MeshError> {
    let parsed = parse_model_meshes(model, |file| {
        let path = list_path(&model.mesh_dir.join(file));
        match files.find(&path) {
            Ok(Some(bytes)) => Ok((Cow::Borrowed(bytes), path)),
            _ => Err(MeshError::MissingFile { file: path }),
        }
    })?;
    Ok(for_drawing(&parsed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mjcf::{LoadOptions, load_str};

    /// One triangle, ASCII.
    const STL: &str = "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n\
                       endfacet\nendsolid t\n";

    /// A fixed body with one mesh geom, its file at `./parts/tri.STL` scaled by 2.
    fn model() -> Model {
        let xml = r#"<mujoco model="m">
            <asset><mesh name="tri" file="./parts/tri.STL" scale="2 2 2"/></asset>
            <worldbody><body name="b">
                <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
                <geom type="mesh" mesh="tri"/>
            </body></worldbody>
        </mujoco>"#;
        load_str(xml, "m.xml", Path::new("."), &LoadOptions::default())
            .expect("the test model loads")
            .model
    }

    /// The list entry for `parts/tri.STL` with `sha256`.
    fn entry(sha256: String) -> MeshEntry {
        MeshEntry {
            path: "parts/tri.STL".into(),
            sha256,
        }
    }

    #[test]
    fn meshes_in_memory_are_drawn_from_the_models_mesh_folder() {
        let xml = r#"<mujoco model="m"><compiler meshdir="assets"/>
            <asset><mesh name="tri" file="parts/tri.STL" scale="2 2 2"/></asset>
            <worldbody><body name="b">
                <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
                <geom type="mesh" mesh="tri"/>
            </body></worldbody>
        </mujoco>"#;
        // a tetrahedron (the loader reads the mesh, and MuJoCo wants at least 4 vertices)
        let facet = |a: &str, b: &str, c: &str| {
            format!("facet normal 0 0 0\nouter loop\nvertex {a}\nvertex {b}\nvertex {c}\nendloop\nendfacet\n")
        };
        let (o, x, y, z) = ("0 0 0", "1 0 0", "0 1 0", "0 0 1");
        let tet = format!(
            "solid t\n{}{}{}{}endsolid t\n",
            facet(o, y, x),
            facet(o, x, z),
            facet(o, z, y),
            facet(x, y, z)
        );
        let mut files = crate::files::MemoryFiles::new();
        files.insert("robot/scene.xml", xml.as_bytes().to_vec()).unwrap();
        files.insert("robot/assets/parts/tri.STL", tet.into_bytes()).unwrap();
        let model = crate::mjcf::load_memory(&files, "robot/scene.xml", &LoadOptions::default())
            .unwrap()
            .model;
        let meshes = draw_meshes_in(&model, &files).unwrap();
        assert_eq!(meshes.len(), 1);
        assert_eq!(meshes[0].triangle_count(), 4);
        let mut without = crate::files::MemoryFiles::new();
        without.insert("robot/scene.xml", xml.as_bytes().to_vec()).unwrap();
        let model = crate::mjcf::load_memory(&without, "robot/scene.xml", &LoadOptions::default())
            .unwrap()
            .model;
        match draw_meshes_in(&model, &without) {
            Err(MeshError::MissingFile { file }) => assert_eq!(file, "robot/assets/parts/tri.STL"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_wrong_hash_is_refused_naming_the_file() {
        let e = MeshFiles::verified([(entry("0".repeat(64)), STL.as_bytes().to_vec())]).unwrap_err();
        match e {
            MeshError::HashMismatch { file, expected, actual } => {
                assert_eq!(file, "parts/tri.STL");
                assert_eq!(expected, "0".repeat(64));
                assert_eq!(actual, sha256_hex(STL.as_bytes()));
            }
            other => panic!("{other}"),
        }
    }

    #[test]
    fn verified_files_become_the_models_scaled_meshes() {
        let files = MeshFiles::verified([(entry(sha256_hex(STL.as_bytes())), STL.as_bytes().to_vec())]).unwrap();
        assert_eq!(files.len(), 1);
        let meshes = files.draw_meshes(&model()).unwrap();
        assert_eq!(meshes.len(), 1);
        assert_eq!(meshes[0].triangle_count(), 1);
        assert_eq!(
            meshes[0].bounds(),
            ([0.0; 3], [2.0, 2.0, 0.0]),
            "scaled by the model's 2"
        );
    }

    #[test]
    fn a_missing_or_malformed_file_is_named() {
        let e = MeshFiles::default().draw_meshes(&model()).unwrap_err();
        assert!(
            matches!(&e, MeshError::MissingFile { file } if file == "parts/tri.STL"),
            "{e}"
        );
        let bad = b"solid t\nfacet".to_vec();
        let files = MeshFiles::verified([(entry(sha256_hex(&bad)), bad)]).unwrap();
        let e = files.draw_meshes(&model()).unwrap_err();
        assert!(
            matches!(&e, MeshError::Stl { name, .. } if name == "parts/tri.STL"),
            "{e}"
        );
    }
}
