//! `<asset>`: meshes (their files read and compiled on first use, absent files reported per body) and materials.

use super::{Builder, MeshSpec};
use crate::mjcf::error::MjcfError;
use crate::mjcf::meshinertia::MeshInertia;
use crate::mjcf::orientation as ori;
use crate::mjcf::parse::{Elem, Node, at, check_attrs};
use crate::model::{Material, Mesh, WORLD};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::PathBuf;

impl<'a, 'c> Builder<'a, 'c> {
    pub(super) fn assets(&mut self, n: Node<'a>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "mesh" => {
                    check_attrs(self.ctx, ch, "mesh");
                    let e = Elem::new(ch, "mesh", self.class_of(ch, None)?);
                    let Some(file) = e.get("file") else {
                        return Err(self
                            .ctx
                            .unsupported_node(ch, "a mesh without 'file' (inline vertex data)"));
                    };
                    let mut path = PathBuf::from(file.value);
                    if self.comp.strippath
                        && let Some(f) = path.file_name()
                    {
                        path = PathBuf::from(f);
                    }
                    let name_attr = e.own("name");
                    let name = match name_attr {
                        Some(a) => a.value.to_string(),
                        None => path
                            .file_stem()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_default(),
                    };
                    crate::model::work::tick(1);
                    if self.index.meshes.contains_key(&name) {
                        let at = name_attr.unwrap_or(file);
                        return Err(self.ctx.bad(&at, format!("duplicate mesh name '{name}'")));
                    }
                    let scale = self.vec3_or(&e, "scale", [1.0; 3])?;
                    let refpos = self.vec3_or(&e, "refpos", [0.0; 3])?;
                    let refquat = match e.get("refquat") {
                        Some(a) => {
                            let v = self.ctx.floats(&a, 4, 4)?;
                            if ori::from_quat([v[0], v[1], v[2], v[3]]).is_none() {
                                return Err(self.ctx.bad(&a, "zero quaternion"));
                            }
                            [v[0], v[1], v[2], v[3]]
                        }
                        None => [1.0, 0.0, 0.0, 0.0],
                    };
                    let mode = match e.get("inertia") {
                        Some(a) => match self.ctx.keyword(&a, &["legacy", "exact", "shell", "convex"])? {
                            0 => MeshInertia::Legacy,
                            1 => MeshInertia::Exact,
                            2 => MeshInertia::Shell,
                            _ => MeshInertia::Convex,
                        },
                        // MuJoCo 4.0.1's default (mjsMesh.inertia = mjMESH_INERTIA_LEGACY).
                        None => MeshInertia::Legacy,
                    };
                    self.mesh_specs.push(MeshSpec {
                        mode,
                        refpos: [refpos.x, refpos.y, refpos.z],
                        refquat,
                        file_attr: file,
                    });
                    self.mesh_proc.push(None);
                    self.index.meshes.insert(name.clone(), self.meshes.len());
                    self.meshes.push(Mesh {
                        name,
                        file: path,
                        scale,
                        refpos,
                        refquat: UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                            refquat[0], refquat[1], refquat[2], refquat[3],
                        )),
                        frame_pos: Vector3::zeros(),
                        frame_quat: UnitQuaternion::identity(),
                        read: false,
                        hull: None,
                    });
                }
                "material" => {
                    check_attrs(self.ctx, ch, "material");
                    let e = Elem::new(ch, "material", self.class_of(ch, None)?);
                    let Some(na) = e.own("name") else {
                        return Err(self.ctx.invalid_node(ch, "a material needs a 'name'"));
                    };
                    crate::model::work::tick(1);
                    if self.index.materials.contains_key(na.value) {
                        return Err(self.ctx.bad(&na, format!("duplicate material name '{}'", na.value)));
                    }
                    let rgba = self.rgba(&e, [1.0; 4])?;
                    // visual only, kept for a renderer: MuJoCo's defaults 0.5 and 0.5
                    let unit = |name: &str| -> Result<f32, MjcfError> {
                        let v = self.nonneg(&e, name, 0.5)?;
                        match e.get(name) {
                            Some(a) if v > 1.0 => Err(self.ctx.bad(&a, "must be between 0 and 1")),
                            _ => Ok(v as f32),
                        }
                    };
                    let (specular, shininess) = (unit("specular")?, unit("shininess")?);
                    let texture = e.get("texture").map(|a| a.value.to_string());
                    self.index.materials.insert(na.value.to_string(), self.materials.len());
                    self.materials.push(Material {
                        name: na.value.to_string(),
                        rgba,
                        specular,
                        shininess,
                        texture,
                    });
                }
                // Textures only matter to a renderer, which reads them itself.
                "texture" => {}
                tag @ ("hfield" | "skin" | "model" | "plugin") => {
                    self.ctx
                        .warn(at(ch), format!("asset <{tag}> is not supported, ignored"));
                }
                tag => self
                    .ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <asset>, ignored")),
            }
        }
        Ok(())
    }

    /// Mesh `idx` compiled as MuJoCo compiles it (read on first use): `None` when its file is absent. A file that
    /// is there but unreadable or malformed, or a mesh MuJoCo refuses, is an error at the `<mesh>`'s `file`.
    pub(super) fn mesh_processed(
        &mut self,
        idx: usize,
    ) -> Result<Option<std::rc::Rc<crate::mjcf::meshinertia::Processed>>, MjcfError> {
        if let Some(Some(done)) = self.mesh_proc.get(idx) {
            return Ok(done.clone());
        }
        let (Some(spec), Some(mesh)) = (self.mesh_specs.get(idx), self.meshes.get(idx)) else {
            return Ok(None);
        };
        let (file_attr, mode) = (spec.file_attr, spec.mode);
        let (refpos, refquat) = (spec.refpos, spec.refquat);
        let path = self.mesh_dir.join(&mesh.file);
        let shown = self.files.shown(&path);
        let bytes = match self.files.read_mesh(&path) {
            Ok(Some(b)) => b,
            Ok(None) => {
                if let Some(p) = self.mesh_proc.get_mut(idx) {
                    *p = Some(None);
                }
                return Ok(None);
            }
            Err(e) => return Err(self.ctx.bad(&file_attr, format!("mesh file: {e}"))),
        };
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        let data = crate::mjcf::meshfile::parse(&bytes, &ext)
            .map_err(|m| self.ctx.bad(&file_attr, format!("{shown}: {m}")))?;
        let s = mesh.scale;
        let p = crate::mjcf::meshinertia::process(&data, [s.x, s.y, s.z], refpos, refquat, mode)
            .map_err(|m| self.ctx.bad(&file_attr, format!("mesh '{}' ({shown}): {m}", mesh.name)))?;
        let p = std::rc::Rc::new(p);
        if let Some(slot) = self.mesh_proc.get_mut(idx) {
            *slot = Some(Some(p.clone()));
        }
        Ok(Some(p))
    }

    /// A body taking its inertia from geoms whose mesh files are absent: refused when the body moves (its mass
    /// would be wrong), a warning when it is static.
    pub(super) fn report_missing_meshes(&mut self, body: usize, missing: &[usize]) {
        let mut moves = false;
        let mut b = body;
        while b != WORLD {
            moves |= !self.bodies[b].joints.is_empty();
            b = self.bodies[b].parent;
        }
        let name = match self.bodies[body].name.as_str() {
            "" => format!("#{body}"),
            n => format!("'{n}'"),
        };
        let files: Vec<String> = missing
            .iter()
            .filter_map(|m| self.meshes.get(*m))
            .map(|m| self.files.shown(&self.mesh_dir.join(&m.file)))
            .collect();
        let at = self.body_at.get(body).copied().unwrap_or(0);
        if moves {
            let e = self.ctx.invalid(
                at,
                "body",
                None,
                format!(
                    "body {name} moves and takes its inertia from mesh geoms whose files are absent: {} (give the \
                     mesh directory, or an <inertial>)",
                    files.join(", ")
                ),
            );
            self.refuse(e);
        } else {
            self.ctx.warn(
                at,
                format!(
                    "static body {name} takes its inertia from mesh geoms whose files are absent ({}): their mass \
                     is left out",
                    files.join(", ")
                ),
            );
        }
    }
}
