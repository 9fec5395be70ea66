//! MuJoCo 4.0.1 backend (feature `mujoco`): a safe owner of one `mjModel`/`mjData` pair implementing
//! [`Simulator`], the reference our engine ([`crate::dynamics`]) is cross-checked against.
//!
//! Loading goes through MuJoCo's model specification (`mj_parseXML` → optional `meshdir` override →
//! `mj_compile`), so the XML file is read in place (its includes and relative paths resolve as MuJoCo does) and
//! the mesh directory can still point elsewhere (`shared/assets/baxter/meshes`).
//!
//! All `unsafe` is in this file and [`ffi`]; each block states why it is sound. The invariants it relies on:
//! `model` and `data` are non-null, were made by `mj_compile`/`mj_makeData` for each other, are owned only by
//! this value and are freed once in [`Drop`]; every array read is one MuJoCo allocated with the model's sizes.

mod ffi;

use crate::sim::Simulator;
use std::ffi::{CStr, CString, c_char, c_int};
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

/// MuJoCo's error buffer size (its own examples use 1000).
const ERROR_LEN: usize = 1000;

#[derive(Debug, thiserror::Error)]
pub enum MujocoError {
    /// Parsing or compiling the model failed; `message` is MuJoCo's error string.
    #[error("MuJoCo cannot load {path}: {message}")]
    Load { path: PathBuf, message: String },
    #[error("path contains a NUL byte: {0}")]
    NulInPath(PathBuf),
    #[error("cannot resolve mesh directory {path}: {source}")]
    MeshDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("mj_makeData failed for {0}")]
    MakeData(PathBuf),
    /// The linked library is not the version the bindings were generated from.
    #[error("libmujoco reports version {library}, the headers used for the bindings are {headers}")]
    Version { library: i32, headers: u32 },
}

/// A joint as MuJoCo compiled it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    pub name: String,
    /// `mjtJoint`: 0 free, 1 ball, 2 slide, 3 hinge.
    pub kind: i32,
    pub qpos_adr: usize,
    pub dof_adr: usize,
    /// `Some((lower, upper))` when the joint is limited (`jnt_limited`, `jnt_range`).
    pub range: Option<(f64, f64)>,
}

/// One contact as MuJoCo produced it (`mjContact`, the fields the cross-checks compare).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactInfo {
    pub dist: f64,
    pub pos: [f64; 3],
    /// Normal (geom 0 → geom 1) then the two tangents, row by row.
    pub frame: [f64; 9],
    pub includemargin: f64,
    pub friction: [f64; 5],
    pub solref: [f64; 2],
    pub solreffriction: [f64; 2],
    pub solimp: [f64; 5],
    pub mu: f64,
    pub dim: usize,
    pub geom: [usize; 2],
    pub exclude: i32,
    /// First row in `efc_*`, −1 when the contact made no rows.
    pub efc_address: i32,
}

/// What one of MuJoCo's narrow-phase collision functions wrote for a contact (`mjPreContact`), before the
/// driver completes the frame and the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreContact {
    pub dist: f64,
    pub pos: [f64; 3],
    /// Geom 1 → geom 2.
    pub normal: [f64; 3],
    /// The collider's first tangent (zero when it leaves the frame to `mju_makeFrame`).
    pub tangent: [f64; 3],
}

/// One MuJoCo model with its data. Not `Sync` (MuJoCo's `mjData` has scratch memory); `Send` because the pair
/// is owned exclusively and MuJoCo keeps no thread-local or global state tied to it.
pub struct MujocoSim {
    model: *mut ffi::mjModel,
    data: *mut ffi::mjData,
}

// SAFETY: `model`/`data` are heap allocations owned only by this value (no aliasing handles exist); MuJoCo
// functions on a model/data pair have no thread affinity, so moving the owner to another thread is sound.
unsafe impl Send for MujocoSim {}

/// Version of the linked library, e.g. `"4.0.1"`.
pub fn version_string() -> String {
    // SAFETY: mj_versionString returns a pointer to a static NUL-terminated string.
    unsafe { CStr::from_ptr(ffi::mj_versionString()) }
        .to_string_lossy()
        .into_owned()
}

fn c_path(path: &Path) -> Result<CString, MujocoError> {
    CString::new(path.as_os_str().as_bytes()).map_err(|_| MujocoError::NulInPath(path.to_path_buf()))
}

/// `mjtGeom::mjGEOM_MESH` (mujoco.h; the enum is not in the bindgen allowlist).
const MJ_GEOM_MESH: c_int = 7;

fn error_string(buf: &[c_char]) -> String {
    let bytes: Vec<u8> = buf.iter().take_while(|&&c| c != 0).map(|&c| c as u8).collect();
    String::from_utf8_lossy(&bytes).trim().to_string()
}

impl MujocoSim {
    /// Load an MJCF file; `mesh_dir` overrides the compiler's `meshdir` (made absolute against the current
    /// directory when relative). The data is reset and `mj_forward` has run, so poses and M are valid.
    pub fn load(xml_path: &Path, mesh_dir: Option<&Path>) -> Result<Self, MujocoError> {
        // SAFETY: mj_version has no preconditions.
        let library = unsafe { ffi::mj_version() };
        if u32::try_from(library).ok() != Some(ffi::mjVERSION_HEADER) {
            return Err(MujocoError::Version {
                library,
                headers: ffi::mjVERSION_HEADER,
            });
        }
        let load_err = |message: String| MujocoError::Load {
            path: xml_path.to_path_buf(),
            message,
        };
        let c_xml = c_path(xml_path)?;
        let c_mesh = match mesh_dir {
            Some(dir) => {
                let abs = std::path::absolute(dir).map_err(|source| MujocoError::MeshDir {
                    path: dir.to_path_buf(),
                    source,
                })?;
                Some(c_path(&abs)?)
            }
            None => None,
        };
        let mut err = [0 as c_char; ERROR_LEN];
        // SAFETY: c_xml is NUL-terminated; a null VFS is allowed; err is writable for ERROR_LEN bytes.
        let spec = unsafe { ffi::mj_parseXML(c_xml.as_ptr(), std::ptr::null(), err.as_mut_ptr(), ERROR_LEN as c_int) };
        if spec.is_null() {
            return Err(load_err(error_string(&err)));
        }
        // SAFETY: spec is a valid mjSpec from mj_parseXML, deleted once below; its `compiler.meshdir` is the
        // mjString that mjs_setString expects, and c_mesh is NUL-terminated (MuJoCo copies it).
        let model = unsafe {
            if let Some(dir) = &c_mesh {
                ffi::mjs_setString((*spec).compiler.meshdir, dir.as_ptr());
            }
            let model = ffi::mj_compile(spec, std::ptr::null());
            let message = if model.is_null() {
                let e = ffi::mjs_getError(spec);
                if e.is_null() {
                    String::from("mj_compile failed")
                } else {
                    CStr::from_ptr(e).to_string_lossy().into_owned()
                }
            } else {
                String::new()
            };
            ffi::mj_deleteSpec(spec);
            if model.is_null() {
                return Err(load_err(message));
            }
            model
        };
        // SAFETY: model is a valid compiled model.
        let data = unsafe { ffi::mj_makeData(model) };
        if data.is_null() {
            // SAFETY: model is valid and not used afterwards.
            unsafe { ffi::mj_deleteModel(model) };
            return Err(MujocoError::MakeData(xml_path.to_path_buf()));
        }
        let mut sim = Self { model, data };
        sim.reset();
        Ok(sim)
    }

    fn m(&self) -> &ffi::mjModel {
        // SAFETY: non-null, valid for self's lifetime (module invariant); mutated only through &mut self.
        unsafe { &*self.model }
    }

    fn d(&self) -> &ffi::mjData {
        // SAFETY: as for m().
        unsafe { &*self.data }
    }

    /// A MuJoCo array of `len` numbers as a slice borrowed from `self`.
    fn slice<T>(&self, ptr: *const T, len: usize) -> &[T] {
        if len == 0 {
            return &[];
        }
        // SAFETY: callers pass a model/data array pointer with its documented length (module invariant); the
        // memory lives as long as self and is not written while the shared borrow lasts.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    fn slice_mut<T>(&mut self, ptr: *mut T, len: usize) -> &mut [T] {
        if len == 0 {
            return &mut [];
        }
        // SAFETY: as slice(); the exclusive borrow of self makes this the only access.
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }

    /// Reset to `qpos0`, zero velocity and time (`mj_resetData`), then `mj_forward`.
    pub fn reset(&mut self) {
        // SAFETY: valid model/data pair (module invariant).
        unsafe {
            ffi::mj_resetData(self.model, self.data);
            ffi::mj_forward(self.model, self.data);
        }
    }

    /// Recompute everything from the current state without integrating (`mj_forward`).
    pub fn forward(&mut self) {
        // SAFETY: valid model/data pair.
        unsafe { ffi::mj_forward(self.model, self.data) }
    }

    fn name2id(&self, kind: ffi::mjtObj, name: &str) -> Option<usize> {
        let name = CString::new(name).ok()?;
        // SAFETY: valid model; name is NUL-terminated.
        let id = unsafe { ffi::mj_name2id(self.model, kind as c_int, name.as_ptr()) };
        usize::try_from(id).ok()
    }

    fn id2name(&self, kind: ffi::mjtObj, id: usize) -> Option<String> {
        // SAFETY: valid model; MuJoCo checks the id range and returns null for unknown/unnamed objects, else a
        // NUL-terminated string inside the model's name buffer.
        let ptr = unsafe { ffi::mj_id2name(self.model, kind as c_int, c_int::try_from(id).ok()?) };
        if ptr.is_null() {
            return None;
        }
        // SAFETY: non-null, NUL-terminated, lives as long as the model.
        Some(unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
    }

    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.name2id(ffi::mjtObj_mjOBJ_BODY, name)
    }
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.name2id(ffi::mjtObj_mjOBJ_JOINT, name)
    }
    pub fn site_id(&self, name: &str) -> Option<usize> {
        self.name2id(ffi::mjtObj_mjOBJ_SITE, name)
    }
    pub fn actuator_id(&self, name: &str) -> Option<usize> {
        self.name2id(ffi::mjtObj_mjOBJ_ACTUATOR, name)
    }
    pub fn body_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_BODY, id)
    }
    pub fn site_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_SITE, id)
    }
    pub fn actuator_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_ACTUATOR, id)
    }

    /// Index into qpos of the named joint.
    pub fn joint_qpos_adr(&self, name: &str) -> Option<usize> {
        self.joint_id(name).map(|j| self.joint(j).qpos_adr)
    }
    /// Index into qvel of the named joint.
    pub fn joint_dof_adr(&self, name: &str) -> Option<usize> {
        self.joint_id(name).map(|j| self.joint(j).dof_adr)
    }

    /// Joint `id` (panics when out of range).
    pub fn joint(&self, id: usize) -> JointInfo {
        assert!(id < self.njnt(), "joint {id} out of range (njnt = {})", self.njnt());
        let m = self.m();
        let n = self.njnt();
        let limited = self.slice(m.jnt_limited, n)[id];
        let range = self.slice(m.jnt_range, 2 * n);
        JointInfo {
            name: self.id2name(ffi::mjtObj_mjOBJ_JOINT, id).unwrap_or_default(),
            kind: self.slice(m.jnt_type, n)[id],
            qpos_adr: self.slice(m.jnt_qposadr, n)[id] as usize,
            dof_adr: self.slice(m.jnt_dofadr, n)[id] as usize,
            range: limited.then(|| (range[2 * id], range[2 * id + 1])),
        }
    }

    /// All joints in model order.
    pub fn joints(&self) -> Vec<JointInfo> {
        (0..self.njnt()).map(|j| self.joint(j)).collect()
    }

    pub fn model_nbody(&self) -> usize {
        self.m().nbody as usize
    }
    pub fn njnt(&self) -> usize {
        self.m().njnt as usize
    }
    pub fn nsite(&self) -> usize {
        self.m().nsite as usize
    }
    /// `opt.timestep` in seconds.
    pub fn timestep(&self) -> f64 {
        self.m().opt.timestep
    }
    /// Set the integrator's timestep (`opt.timestep`, s).
    pub fn set_timestep(&mut self, h: f64) {
        // SAFETY: valid model, exclusively borrowed; a plain option field read at each step.
        unsafe { (*self.model).opt.timestep = h }
    }
    /// Number of detected contacts after the last forward/step.
    pub fn ncon(&self) -> usize {
        self.d().ncon as usize
    }
    /// The contacts of the last forward/step (`d->contact[0..ncon]`), copied.
    pub fn contacts(&self) -> Vec<ContactInfo> {
        self.slice(self.d().contact, self.ncon())
            .iter()
            .map(|c| ContactInfo {
                dist: c.dist,
                pos: c.pos,
                frame: c.frame,
                includemargin: c.includemargin,
                friction: c.friction,
                solref: c.solref,
                solreffriction: c.solreffriction,
                solimp: c.solimp,
                mu: c.mu,
                dim: c.dim as usize,
                geom: [c.geom[0] as usize, c.geom[1] as usize],
                exclude: c.exclude,
                efc_address: c.efc_address,
            })
            .collect()
    }
    /// World positions of the geoms (`geom_xpos`), 3 per geom.
    pub fn geom_xpos(&self) -> &[f64] {
        self.slice(self.d().geom_xpos, 3 * self.ngeom())
    }
    /// World orientations of the geoms (`geom_xmat`, row-major), 9 per geom.
    pub fn geom_xmat(&self) -> &[f64] {
        self.slice(self.d().geom_xmat, 9 * self.ngeom())
    }
    /// The geoms' bounding-sphere radii (`geom_rbound`; 0 for planes) and local boxes (`geom_aabb`: centre,
    /// half-sizes; 6 per geom).
    pub fn geom_rbound(&self) -> &[f64] {
        self.slice(self.m().geom_rbound, self.ngeom())
    }
    pub fn geom_aabb(&self) -> &[f64] {
        self.slice(self.m().geom_aabb, 6 * self.ngeom())
    }
    /// Name of geom `id`, if named.
    pub fn geom_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_GEOM, id)
    }
    /// Constraint rows' Jacobian (`efc_J`, dense nefc × nv when MuJoCo uses the dense layout, `None` when it is
    /// sparse).
    pub fn efc_j_dense(&self) -> Option<&[f64]> {
        // mjJAC_DENSE = 0, mjJAC_SPARSE = 1, mjJAC_AUTO = 2 (dense below 60 DoFs).
        let jac = self.m().opt.jacobian;
        let dense = jac == 0 || (jac == 2 && self.nv() < 60);
        dense.then(|| self.slice(self.d().efc_J, self.nefc() * self.nv()))
    }
    /// Sensor outputs (`sensordata`), length nsensordata.
    pub fn sensordata(&self) -> &[f64] {
        self.slice(self.d().sensordata, self.m().nsensordata as usize)
    }
    /// External (contact) wrench on each body about its subtree's centre of mass (`cfrc_ext`): torque then force,
    /// 6 per body.
    pub fn cfrc_ext(&self) -> &[f64] {
        self.slice(self.d().cfrc_ext, 6 * self.model_nbody())
    }
    /// Number of sensors and the length of `sensordata` (`nsensor`, `nsensordata`).
    pub fn nsensor(&self) -> usize {
        self.m().nsensor as usize
    }
    pub fn nsensordata(&self) -> usize {
        self.m().nsensordata as usize
    }
    /// Per sensor: its `mjtSensor` type, `sensor_adr`, `sensor_dim` and `sensor_objid`.
    pub fn sensor_type(&self) -> &[i32] {
        self.slice(self.m().sensor_type, self.nsensor())
    }
    pub fn sensor_adr(&self) -> &[i32] {
        self.slice(self.m().sensor_adr, self.nsensor())
    }
    pub fn sensor_dim(&self) -> &[i32] {
        self.slice(self.m().sensor_dim, self.nsensor())
    }
    pub fn sensor_objid(&self) -> &[i32] {
        self.slice(self.m().sensor_objid, self.nsensor())
    }
    /// Force and torque of contact `i` in its contact frame (`mj_contactForce`).
    pub fn contact_force(&self, i: usize) -> [f64; 6] {
        assert!(i < self.ncon(), "contact {i} of {}", self.ncon());
        let mut out = [0.0; 6];
        // SAFETY: valid model/data pair; i < ncon; out holds the 6 numbers MuJoCo writes. mj_contactForce reads
        // d only (its mjData pointer is const).
        unsafe { ffi::mj_contactForce(self.model, self.data, i as c_int, out.as_mut_ptr()) };
        out
    }
    /// Run `mj_rnePostConstraint` (fills `cacc`, `cfrc_int`, `cfrc_ext`; `mj_forward` runs it only for the
    /// sensors that need it).
    pub fn rne_post_constraint(&mut self) {
        // SAFETY: valid model/data pair, exclusively borrowed.
        unsafe { ffi::mj_rnePostConstraint(self.model, self.data) }
    }
    /// Number of active constraint rows (joint limits, contacts, ...) after the last forward/step.
    pub fn nefc(&self) -> usize {
        self.d().nefc as usize
    }
    /// Constraint forces in joint space (`qfrc_constraint`), length nv.
    pub fn qfrc_constraint(&self) -> &[f64] {
        self.slice(self.d().qfrc_constraint, self.nv())
    }
    /// Constraint forces per row (`efc_force`), length nefc.
    pub fn efc_force(&self) -> &[f64] {
        self.slice(self.d().efc_force, self.nefc())
    }
    /// Constraint residual per row (`efc_pos`), length nefc.
    pub fn efc_pos(&self) -> &[f64] {
        self.slice(self.d().efc_pos, self.nefc())
    }
    /// Regulariser per row (`efc_R`), length nefc.
    pub fn efc_r(&self) -> &[f64] {
        self.slice(self.d().efc_R, self.nefc())
    }
    /// Reference acceleration per row (`efc_aref`), length nefc.
    pub fn efc_aref(&self) -> &[f64] {
        self.slice(self.d().efc_aref, self.nefc())
    }
    /// Constraint type per row (`efc_type`, `mjtConstraint`: 0 equality, 3 joint limit, 4 tendon limit, ...).
    pub fn efc_type(&self) -> &[i32] {
        self.slice(self.d().efc_type, self.nefc())
    }
    /// Number of equality-constraint rows (`ne`) of the last forward/step.
    pub fn ne(&self) -> usize {
        self.d().ne as usize
    }
    /// Number of tendons and equality constraints.
    pub fn ntendon(&self) -> usize {
        self.m().ntendon as usize
    }
    /// The first keyframe's qpos (`key_qpos`, length nq), when the model has a keyframe.
    pub fn first_key_qpos(&self) -> Option<Vec<f64>> {
        let (nkey, nq) = (self.m().nkey as usize, self.m().nq as usize);
        (nkey > 0).then(|| self.slice(self.m().key_qpos, nkey * nq)[..nq].to_vec())
    }
    /// The world positions (`geom_xpos + geom_xmat · v`) of the vertices that the triangles of mesh geom `g`
    /// use (`mesh_vert` / `mesh_face` of its `geom_dataid`): the mesh as MuJoCo draws it. `None` for a geom that
    /// is not a mesh.
    pub fn mesh_geom_world_vertices(&self, g: usize) -> Option<Vec<[f64; 3]>> {
        let m = self.m();
        let ng = self.ngeom();
        if g >= ng || self.slice(m.geom_type, ng)[g] != MJ_GEOM_MESH {
            return None;
        }
        let mesh = usize::try_from(self.slice(m.geom_dataid, ng)[g]).ok()?;
        let nmesh = m.nmesh as usize;
        let (vadr, fadr) = (
            self.slice(m.mesh_vertadr, nmesh)[mesh] as usize,
            self.slice(m.mesh_faceadr, nmesh)[mesh] as usize,
        );
        let nf = self.slice(m.mesh_facenum, nmesh)[mesh] as usize;
        let verts = self.slice(m.mesh_vert, 3 * m.nmeshvert as usize);
        let faces = &self.slice(m.mesh_face, 3 * m.nmeshface as usize)[3 * fadr..3 * (fadr + nf)];
        let pos = &self.slice(self.d().geom_xpos, 3 * ng)[3 * g..3 * g + 3];
        let mat = &self.slice(self.d().geom_xmat, 9 * ng)[9 * g..9 * g + 9];
        let mut used: Vec<usize> = faces.iter().map(|&k| vadr + k as usize).collect();
        used.sort_unstable();
        used.dedup();
        Some(
            used.into_iter()
                .map(|k| {
                    let v = [0, 1, 2].map(|c| f64::from(verts[3 * k + c]));
                    [0, 1, 2].map(|r| pos[r] + (0..3).map(|c| mat[3 * r + c] * v[c]).sum::<f64>())
                })
                .collect(),
        )
    }
    pub fn neq(&self) -> usize {
        self.m().neq as usize
    }
    /// Tendon lengths (`ten_length`) and velocities (`ten_velocity`), length ntendon.
    pub fn ten_length(&self) -> &[f64] {
        self.slice(self.d().ten_length, self.ntendon())
    }
    pub fn ten_velocity(&self) -> &[f64] {
        self.slice(self.d().ten_velocity, self.ntendon())
    }
    /// Dense moment-arm matrix (`ten_J`, sparse in MuJoCo) into `out`, ntendon × nv row-major.
    pub fn ten_moment(&self, out: &mut [f64]) {
        let (nt, nv) = (self.ntendon(), self.nv());
        assert!(out.len() >= nt * nv, "tendon moment buffer must hold ntendon×nv");
        out[..nt * nv].fill(0.0);
        let m = self.m();
        let rownnz = self.slice(m.ten_J_rownnz, nt);
        let rowadr = self.slice(m.ten_J_rowadr, nt);
        let nnz = self.m().nJten as usize;
        let colind = self.slice(m.ten_J_colind, nnz);
        let vals = self.slice(self.d().ten_J, nnz);
        for t in 0..nt {
            let adr = rowadr[t] as usize;
            for k in adr..adr + rownnz[t] as usize {
                out[t * nv + colind[k] as usize] = vals[k];
            }
        }
    }
    /// Model constants of `mj_setConst`: `tendon_length0`, `tendon_invweight0` (ntendon), `body_invweight0`
    /// (nbody × 2), `dof_invweight0` (nv), and `tendon_lengthspring` (ntendon × 2).
    pub fn tendon_length0(&self) -> &[f64] {
        self.slice(self.m().tendon_length0, self.ntendon())
    }
    pub fn tendon_invweight0(&self) -> &[f64] {
        self.slice(self.m().tendon_invweight0, self.ntendon())
    }
    pub fn body_invweight0(&self) -> &[f64] {
        self.slice(self.m().body_invweight0, 2 * self.model_nbody())
    }
    pub fn dof_invweight0(&self) -> &[f64] {
        self.slice(self.m().dof_invweight0, self.nv())
    }
    pub fn tendon_lengthspring(&self) -> &[f64] {
        self.slice(self.m().tendon_lengthspring, 2 * self.ntendon())
    }
    /// Equality data (`eq_data`), neq × 12 (mjNEQDATA).
    pub fn eq_data(&self) -> &[f64] {
        self.slice(self.m().eq_data, 12 * self.neq())
    }
    /// `mjDSBL_FRICTIONLOSS`, `mjDSBL_CONTACT`, `mjDSBL_ACTUATION` (MuJoCo's `mjtDisableBit`, mjtype.h).
    pub const DISABLE_FRICTIONLOSS: i32 = 1 << 2;
    pub const DISABLE_CONTACT: i32 = 1 << 4;
    pub const DISABLE_ACTUATION: i32 = 1 << 11;

    /// Set bits of `opt.disableflags` (see the `DISABLE_*` constants).
    pub fn disable(&mut self, bits: i32) {
        // SAFETY: valid model, exclusively borrowed; a plain option field read at each step.
        unsafe { (*self.model).opt.disableflags |= bits }
    }
    /// Replace `opt.disableflags` (every bit; `mjDSBL_MULTICCD` is `1 << 19`).
    pub fn set_disableflags(&mut self, bits: i32) {
        // SAFETY: as for disable().
        unsafe { (*self.model).opt.disableflags = bits }
    }
    /// MuJoCo's own narrow-phase collision function for geoms `g1`, `g2` (`mjCOLLISIONFUNC[type1][type2]`, which
    /// wants `g1`'s type not above `g2`'s) with `margin`, at the state of the last `forward()`: its contacts before
    /// the broad phase (bounding spheres, boxes) could reject the pair and before the driver sets them up. `None`
    /// for an unknown geom, a pair in the wrong order or one MuJoCo has no function for.
    pub fn narrow_phase(&mut self, g1: usize, g2: usize, margin: f64) -> Option<Vec<PreContact>> {
        let n = self.ngeom();
        if g1 >= n || g2 >= n {
            return None;
        }
        let types = self.geom_type();
        let (t1, t2) = (usize::try_from(types[g1]).ok()?, usize::try_from(types[g2]).ok()?);
        if t1 > t2 {
            return None;
        }
        // SAFETY: mjCOLLISIONFUNC is MuJoCo's constant table of function pointers, read by value; the bounds are
        // checked by `get`.
        let func = unsafe { *std::ptr::addr_of!(ffi::mjCOLLISIONFUNC) }
            .get(t1)?
            .get(t2)
            .copied()
            .flatten()?;
        const MAXCONPAIR: usize = 50;
        let empty = ffi::mjPreContact {
            dist: 0.0,
            pos: [0.0; 3],
            normal: [0.0; 3],
            tangent: [0.0; 3],
        };
        let mut con = [empty; MAXCONPAIR];
        // SAFETY: model and data are live and consistent; the function writes at most mjMAXCONPAIR contacts into
        // `con` and uses the data's own stack for scratch.
        let k = unsafe { func(self.model, self.data, con.as_mut_ptr(), g1 as i32, g2 as i32, margin) };
        let k = usize::try_from(k).unwrap_or(0).min(MAXCONPAIR);
        Some(
            con[..k]
                .iter()
                .map(|c| PreContact {
                    dist: c.dist,
                    pos: c.pos,
                    normal: c.normal,
                    tangent: c.tangent,
                })
                .collect(),
        )
    }
    /// Set geom `g`'s contact margin (`geom_margin`, m); ignored for an unknown geom.
    pub fn set_geom_margin(&mut self, g: usize, margin: f64) {
        let n = self.ngeom();
        let ptr = self.m().geom_margin;
        if let Some(x) = self.slice_mut(ptr, n).get_mut(g) {
            *x = margin;
        }
    }
    /// Use MuJoCo's semi-implicit Euler integrator (`mjINT_EULER`) whatever the file asked for.
    pub fn use_euler(&mut self) {
        // SAFETY: as for disable().
        unsafe { (*self.model).opt.integrator = 0 }
    }
    /// Use MuJoCo's 4th-order Runge-Kutta integrator (`mjINT_RK4`).
    pub fn use_rk4(&mut self) {
        // SAFETY: as for disable().
        unsafe { (*self.model).opt.integrator = 1 }
    }
    /// Turn actuator `a` into a torque motor as [`crate::model::Actuator::as_torque_motor`] does: gain fixed 1
    /// (`mjGAIN_FIXED`), no bias (`mjBIAS_NONE`), control unlimited; gear, transmission and force range kept.
    pub fn make_torque_motor(&mut self, a: usize) {
        assert!(a < self.nu(), "actuator {a} of {}", self.nu());
        const NPRM: usize = 10; // mjNGAIN = mjNBIAS = 10
        // SAFETY: valid model, exclusively borrowed, a < nu so every index is inside its array (nu × NPRM
        // parameters, nu types and flags); plain numbers read at each step.
        unsafe {
            let m = &mut *self.model;
            *m.actuator_gaintype.add(a) = 0;
            *m.actuator_biastype.add(a) = 0;
            for k in 0..NPRM {
                *m.actuator_gainprm.add(a * NPRM + k) = if k == 0 { 1.0 } else { 0.0 };
                *m.actuator_biasprm.add(a * NPRM + k) = 0.0;
            }
            *m.actuator_ctrllimited.add(a) = false;
        }
    }
    /// Generalised applied forces (`qfrc_applied`), length nv, writable.
    pub fn qfrc_applied_mut(&mut self) -> &mut [f64] {
        let (p, nv) = (self.d().qfrc_applied, self.nv());
        self.slice_mut(p, nv)
    }
    /// The constraint solver's stopping rule (`opt.tolerance`, `opt.iterations`; also the line search's
    /// `opt.ls_tolerance`, `opt.ls_iterations`): tiny tolerances and many iterations make MuJoCo return the exact
    /// minimiser of its convex problem.
    pub fn set_solver_tolerance(&mut self, tolerance: f64, iterations: i32) {
        // SAFETY: valid model, exclusively borrowed; these option fields are plain numbers read at each step.
        unsafe {
            (*self.model).opt.tolerance = tolerance;
            (*self.model).opt.iterations = iterations;
            (*self.model).opt.ls_tolerance = tolerance;
            (*self.model).opt.ls_iterations = iterations;
        }
    }
    /// Current controls, length nu.
    pub fn ctrl(&self) -> &[f64] {
        self.slice(self.d().ctrl, self.nu())
    }
    /// Number of actuator force outputs (`nout`; nu for single-output actuators).
    pub fn nout(&self) -> usize {
        self.m().nout as usize
    }
    /// Compiled actuator parameters, row-major per actuator: `actuator_gainprm` and `actuator_biasprm` (nu × 10,
    /// mjNGAIN = mjNBIAS = 10), `actuator_ctrlrange` and `actuator_forcerange` (nu × 2), the limited flags (nu),
    /// `actuator_gaintype` / `actuator_biastype` / `actuator_dyntype` (nu) and the first gear component per output.
    pub fn actuator_params(&self) -> ActuatorParams {
        let (nu, m) = (self.nu(), self.m());
        let flags = |p: *const bool| self.slice(p, nu).to_vec();
        ActuatorParams {
            gainprm: self.slice(m.actuator_gainprm, 10 * nu).to_vec(),
            biasprm: self.slice(m.actuator_biasprm, 10 * nu).to_vec(),
            ctrlrange: self.slice(m.actuator_ctrlrange, 2 * nu).to_vec(),
            forcerange: self.slice(m.actuator_forcerange, 2 * nu).to_vec(),
            ctrllimited: flags(m.actuator_ctrllimited),
            forcelimited: flags(m.actuator_forcelimited),
            gaintype: self.slice(m.actuator_gaintype, nu).to_vec(),
            biastype: self.slice(m.actuator_biastype, nu).to_vec(),
            dyntype: self.slice(m.actuator_dyntype, nu).to_vec(),
            gear0: self
                .slice(m.actuator_gear, 6 * self.nout())
                .iter()
                .step_by(6)
                .copied()
                .collect(),
        }
    }
    /// Actuator lengths (`actuator_length`), one per force output.
    pub fn actuator_length(&self) -> &[f64] {
        self.slice(self.d().actuator_length, self.nout())
    }
    /// Actuator velocities (`actuator_velocity`), one per force output.
    pub fn actuator_velocity(&self) -> &[f64] {
        self.slice(self.d().actuator_velocity, self.nout())
    }
    /// Actuator forces in actuation space (`actuator_force`), one per force output.
    pub fn actuator_force(&self) -> &[f64] {
        self.slice(self.d().actuator_force, self.nout())
    }
    /// Actuator forces in joint space (`qfrc_actuator`), length nv.
    pub fn qfrc_actuator(&self) -> &[f64] {
        self.slice(self.d().qfrc_actuator, self.nv())
    }
    /// How many times MuJoCo found a NaN, infinite or huge acceleration (`warning[mjWARN_BADQACC].number`; it then
    /// resets the state, as `mj_checkAcc` does).
    pub fn bad_qacc_warnings(&self) -> i32 {
        // mjWARN_BADQACC is 5 in mjtype.h's mjtWarning of 4.0.1
        self.d().warning[5].number
    }
    /// Gravity compensation forces (`qfrc_gravcomp`), length nv.
    pub fn qfrc_gravcomp(&self) -> &[f64] {
        self.slice(self.d().qfrc_gravcomp, self.nv())
    }
    /// World-frame Jacobian of the body frame origin (`mj_jacBody`): 3×nv each, row-major.
    pub fn body_jacobian(&self, body: usize, jacp: &mut [f64], jacr: &mut [f64]) {
        assert!(body < self.model_nbody(), "body {body} out of range");
        let nv = self.nv();
        assert!(
            jacp.len() >= 3 * nv && jacr.len() >= 3 * nv,
            "Jacobian buffers must hold 3×nv"
        );
        // SAFETY: valid model/data; buffers hold 3×nv numbers; body id checked.
        unsafe {
            ffi::mj_jacBody(
                self.model,
                self.data,
                jacp.as_mut_ptr(),
                jacr.as_mut_ptr(),
                body as c_int,
            )
        }
    }
}

/// A copy of MuJoCo's compiled actuator parameters (see [`MujocoSim::actuator_params`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorParams {
    pub gainprm: Vec<f64>,
    pub biasprm: Vec<f64>,
    pub ctrlrange: Vec<f64>,
    pub forcerange: Vec<f64>,
    pub ctrllimited: Vec<bool>,
    pub forcelimited: Vec<bool>,
    pub gaintype: Vec<i32>,
    pub biastype: Vec<i32>,
    pub dyntype: Vec<i32>,
    pub gear0: Vec<f64>,
}

impl Drop for MujocoSim {
    fn drop(&mut self) {
        // SAFETY: both were allocated by MuJoCo for this value and are freed exactly once; data before model.
        unsafe {
            ffi::mj_deleteData(self.data);
            ffi::mj_deleteModel(self.model);
        }
    }
}

impl Simulator for MujocoSim {
    fn nq(&self) -> usize {
        self.m().nq as usize
    }
    fn nv(&self) -> usize {
        self.m().nv as usize
    }
    fn nu(&self) -> usize {
        self.m().nu as usize
    }
    fn time(&self) -> f64 {
        self.d().time
    }
    fn qpos(&self) -> &[f64] {
        self.slice(self.d().qpos, self.nq())
    }
    fn qvel(&self) -> &[f64] {
        self.slice(self.d().qvel, self.nv())
    }
    fn set_state(&mut self, time: f64, qpos: &[f64], qvel: &[f64]) {
        let (nq, nv) = (self.nq(), self.nv());
        assert_eq!(qpos.len(), nq, "qpos length");
        assert_eq!(qvel.len(), nv, "qvel length");
        let (pq, pv) = (self.d().qpos, self.d().qvel);
        self.slice_mut(pq, nq).copy_from_slice(qpos);
        self.slice_mut(pv, nv).copy_from_slice(qvel);
        // SAFETY: exclusive access through &mut self; data is valid.
        unsafe { (*self.data).time = time };
        self.forward();
    }
    fn set_ctrl(&mut self, ctrl: &[f64]) {
        let nu = self.nu();
        assert_eq!(ctrl.len(), nu, "ctrl length");
        let p = self.d().ctrl;
        self.slice_mut(p, nu).copy_from_slice(ctrl);
    }
    fn step1(&mut self) {
        // SAFETY: valid model/data pair.
        unsafe { ffi::mj_step1(self.model, self.data) }
    }
    fn step2(&mut self) {
        // SAFETY: valid model/data pair.
        unsafe { ffi::mj_step2(self.model, self.data) }
    }
    fn step(&mut self) {
        // SAFETY: valid model/data pair.
        unsafe { ffi::mj_step(self.model, self.data) }
    }
    fn body_pose(&self, body: usize) -> ([f64; 3], [f64; 9]) {
        let n = self.model_nbody();
        assert!(body < n, "body {body} out of range (nbody = {n})");
        let pos = &self.slice(self.d().xpos, 3 * n)[3 * body..3 * body + 3];
        let mat = &self.slice(self.d().xmat, 9 * n)[9 * body..9 * body + 9];
        (pos.try_into().expect("3"), mat.try_into().expect("9"))
    }
    fn site_pose(&self, site: usize) -> ([f64; 3], [f64; 9]) {
        let n = self.nsite();
        assert!(site < n, "site {site} out of range (nsite = {n})");
        let pos = &self.slice(self.d().site_xpos, 3 * n)[3 * site..3 * site + 3];
        let mat = &self.slice(self.d().site_xmat, 9 * n)[9 * site..9 * site + 9];
        (pos.try_into().expect("3"), mat.try_into().expect("9"))
    }
    fn site_jacobian(&self, site: usize, jacp: &mut [f64], jacr: &mut [f64]) {
        assert!(site < self.nsite(), "site {site} out of range");
        let nv = self.nv();
        assert!(
            jacp.len() >= 3 * nv && jacr.len() >= 3 * nv,
            "Jacobian buffers must hold 3×nv"
        );
        // SAFETY: valid model/data; buffers hold 3×nv numbers; site id checked. mj_jacSite only reads m and d.
        unsafe {
            ffi::mj_jacSite(
                self.model,
                self.data,
                jacp.as_mut_ptr(),
                jacr.as_mut_ptr(),
                site as c_int,
            )
        }
    }
    fn mass_matrix(&self, out: &mut [f64]) {
        let nv = self.nv();
        assert!(out.len() >= nv * nv, "mass matrix buffer must hold nv×nv");
        // SAFETY: valid model/data; out holds nv×nv numbers. mj_fullM (4.0: takes mjData) only reads d's M.
        unsafe { ffi::mj_fullM(self.model, self.data, out.as_mut_ptr()) }
    }
    fn bias(&self) -> &[f64] {
        self.slice(self.d().qfrc_bias, self.nv())
    }
    fn passive(&self) -> &[f64] {
        self.slice(self.d().qfrc_passive, self.nv())
    }
    fn qacc(&self) -> &[f64] {
        self.slice(self.d().qacc, self.nv())
    }
}

/// Compiled mass properties and geom frames (MuJoCo's `mjModel` arrays), for comparing a loader with MuJoCo's
/// compiler.
impl MujocoSim {
    /// `body_mass`, length nbody.
    pub fn body_mass(&self) -> &[f64] {
        self.slice(self.m().body_mass, self.model_nbody())
    }
    /// `body_ipos` (centre of mass in the body frame), 3 per body.
    pub fn body_ipos(&self) -> &[f64] {
        self.slice(self.m().body_ipos, 3 * self.model_nbody())
    }
    /// `body_iquat` (principal axes in the body frame, w x y z), 4 per body.
    pub fn body_iquat(&self) -> &[f64] {
        self.slice(self.m().body_iquat, 4 * self.model_nbody())
    }
    /// `body_inertia` (principal moments), 3 per body.
    pub fn body_inertia(&self) -> &[f64] {
        self.slice(self.m().body_inertia, 3 * self.model_nbody())
    }
    pub fn ngeom(&self) -> usize {
        self.m().ngeom as usize
    }
    /// `geom_bodyid`, length ngeom.
    pub fn geom_bodyid(&self) -> &[i32] {
        self.slice(self.m().geom_bodyid, self.ngeom())
    }
    /// `geom_type` (mjtGeom), length ngeom.
    pub fn geom_type(&self) -> &[i32] {
        self.slice(self.m().geom_type, self.ngeom())
    }
    /// `geom_pos` (in the body frame), 3 per geom.
    pub fn geom_pos(&self) -> &[f64] {
        self.slice(self.m().geom_pos, 3 * self.ngeom())
    }
    /// `geom_quat` (in the body frame, w x y z), 4 per geom.
    pub fn geom_quat(&self) -> &[f64] {
        self.slice(self.m().geom_quat, 4 * self.ngeom())
    }
    /// `geom_size`, 3 per geom.
    pub fn geom_size(&self) -> &[f64] {
        self.slice(self.m().geom_size, 3 * self.ngeom())
    }
    /// `geom_dataid` (the mesh of a mesh geom, else -1), length ngeom.
    pub fn geom_dataid(&self) -> &[i32] {
        self.slice(self.m().geom_dataid, self.ngeom())
    }
    pub fn nmesh(&self) -> usize {
        self.m().nmesh as usize
    }
    /// `mesh_quat` (the mesh's inertial frame in its file frame, w x y z), 4 per mesh.
    pub fn mesh_quat(&self) -> &[f64] {
        self.slice(self.m().mesh_quat, 4 * self.nmesh())
    }
    /// `mesh_pos` (the mesh's centre in its file frame), 3 per mesh.
    pub fn mesh_pos(&self) -> &[f64] {
        self.slice(self.m().mesh_pos, 3 * self.nmesh())
    }
    /// `opt.disableflags` (`mjtDisableBit`), `opt.ccd_iterations` and `opt.ccd_tolerance`.
    pub fn disableflags(&self) -> i32 {
        self.m().opt.disableflags
    }
    pub fn ccd_iterations(&self) -> usize {
        self.m().opt.ccd_iterations as usize
    }
    pub fn ccd_tolerance(&self) -> f64 {
        self.m().opt.ccd_tolerance
    }
    /// What MuJoCo collides of mesh `k`: its vertices (`mesh_vert`), hull graph (`mesh_graph` from
    /// `mesh_graphadr`, empty if none), hill-climb seeds (`mesh_extrema`), polygons (`mesh_polyvert`,
    /// `mesh_polynormal`) and the polygons through each vertex (`mesh_polymap`).
    pub fn mesh_collision(&self, k: usize) -> Option<MeshCollision> {
        let m = self.m();
        let nmesh = self.nmesh();
        if k >= nmesh {
            return None;
        }
        let at = |p: *const i32, n: usize, i: usize| self.slice(p, n)[i] as usize;
        let (vadr, vnum) = (at(m.mesh_vertadr, nmesh, k), at(m.mesh_vertnum, nmesh, k));
        let verts = self.slice(m.mesh_vert, 3 * m.nmeshvert as usize);
        let vert = (vadr..vadr + vnum)
            .map(|i| [verts[3 * i], verts[3 * i + 1], verts[3 * i + 2]])
            .collect();
        let all = self.slice(m.mesh_graph, m.nmeshgraph as usize);
        let graph = match usize::try_from(self.slice(m.mesh_graphadr, nmesh)[k]) {
            Ok(adr) => {
                let (nv, nf) = (all[adr] as usize, all[adr + 1] as usize);
                all[adr..adr + 2 + 3 * nv + 6 * nf].to_vec()
            }
            Err(_) => Vec::new(),
        };
        let mut extrema = [0; 27];
        extrema.copy_from_slice(&self.slice(m.mesh_extrema, 27 * nmesh)[27 * k..27 * k + 27]);
        let npoly = m.nmeshpoly as usize;
        let (padr, pnum) = (at(m.mesh_polyadr, nmesh, k), at(m.mesh_polynum, nmesh, k));
        let pv = self.slice(m.mesh_polyvert, m.nmeshpolyvert as usize);
        let pn = self.slice(m.mesh_polynormal, 3 * npoly);
        let mut polys = Vec::new();
        let mut polynormal = Vec::new();
        for i in padr..padr + pnum {
            let (a, n) = (at(m.mesh_polyvertadr, npoly, i), at(m.mesh_polyvertnum, npoly, i));
            polys.push(pv[a..a + n].to_vec());
            polynormal.push([pn[3 * i], pn[3 * i + 1], pn[3 * i + 2]]);
        }
        let nvert = m.nmeshvert as usize;
        let map = self.slice(m.mesh_polymap, m.nmeshpolymap as usize);
        let polymap = (vadr..vadr + vnum)
            .map(|i| {
                let (a, n) = (at(m.mesh_polymapadr, nvert, i), at(m.mesh_polymapnum, nvert, i));
                map[a..a + n].to_vec()
            })
            .collect();
        Some(MeshCollision {
            vert,
            graph,
            extrema,
            polys,
            polynormal,
            polymap,
        })
    }
}

/// One mesh as MuJoCo collides it ([`MujocoSim::mesh_collision`]); polygon and map entries are local to the
/// mesh (vertex ids within it, polygon ids within it).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshCollision {
    pub vert: Vec<[f32; 3]>,
    /// `numvert, numface, vert_edgeadr, vert_globalid, edge_localid, face_globalid`.
    pub graph: Vec<i32>,
    pub extrema: [i32; 27],
    pub polys: Vec<Vec<i32>>,
    pub polynormal: Vec<[f64; 3]>,
    pub polymap: Vec<Vec<i32>>,
}

/// Compiled contact parameters (MuJoCo's geom, pair, exclude and `opt` contact fields), for comparing a loader
/// with MuJoCo's compiler.
impl MujocoSim {
    /// `geom_condim`, length ngeom.
    pub fn geom_condim(&self) -> &[i32] {
        self.slice(self.m().geom_condim, self.ngeom())
    }
    /// `geom_friction` (sliding, torsional, rolling), 3 per geom.
    pub fn geom_friction(&self) -> &[f64] {
        self.slice(self.m().geom_friction, 3 * self.ngeom())
    }
    /// `geom_solmix`, length ngeom.
    pub fn geom_solmix(&self) -> &[f64] {
        self.slice(self.m().geom_solmix, self.ngeom())
    }
    /// `geom_solref`, 2 per geom.
    pub fn geom_solref(&self) -> &[f64] {
        self.slice(self.m().geom_solref, 2 * self.ngeom())
    }
    /// `geom_solimp`, 5 per geom.
    pub fn geom_solimp(&self) -> &[f64] {
        self.slice(self.m().geom_solimp, 5 * self.ngeom())
    }
    /// `geom_margin`, length ngeom.
    pub fn geom_margin(&self) -> &[f64] {
        self.slice(self.m().geom_margin, self.ngeom())
    }
    /// `geom_gap`, length ngeom.
    pub fn geom_gap(&self) -> &[f64] {
        self.slice(self.m().geom_gap, self.ngeom())
    }
    /// `geom_priority`, length ngeom.
    pub fn geom_priority(&self) -> &[i32] {
        self.slice(self.m().geom_priority, self.ngeom())
    }
    /// Number of explicit contact pairs (`npair`).
    pub fn npair(&self) -> usize {
        self.m().npair as usize
    }
    /// `pair_dim` (condim), length npair.
    pub fn pair_dim(&self) -> &[i32] {
        self.slice(self.m().pair_dim, self.npair())
    }
    /// `pair_geom1`, length npair.
    pub fn pair_geom1(&self) -> &[i32] {
        self.slice(self.m().pair_geom1, self.npair())
    }
    /// `pair_geom2`, length npair.
    pub fn pair_geom2(&self) -> &[i32] {
        self.slice(self.m().pair_geom2, self.npair())
    }
    /// `pair_signature` (`(body1 << 16) + body2`), length npair.
    pub fn pair_signature(&self) -> &[i32] {
        self.slice(self.m().pair_signature, self.npair())
    }
    /// `pair_solref`, 2 per pair.
    pub fn pair_solref(&self) -> &[f64] {
        self.slice(self.m().pair_solref, 2 * self.npair())
    }
    /// `pair_solreffriction`, 2 per pair.
    pub fn pair_solreffriction(&self) -> &[f64] {
        self.slice(self.m().pair_solreffriction, 2 * self.npair())
    }
    /// `pair_solimp`, 5 per pair.
    pub fn pair_solimp(&self) -> &[f64] {
        self.slice(self.m().pair_solimp, 5 * self.npair())
    }
    /// `pair_margin`, length npair.
    pub fn pair_margin(&self) -> &[f64] {
        self.slice(self.m().pair_margin, self.npair())
    }
    /// `pair_gap`, length npair.
    pub fn pair_gap(&self) -> &[f64] {
        self.slice(self.m().pair_gap, self.npair())
    }
    /// `pair_friction` (sliding ×2, torsional, rolling ×2), 5 per pair.
    pub fn pair_friction(&self) -> &[f64] {
        self.slice(self.m().pair_friction, 5 * self.npair())
    }
    /// The name of pair `id` (`None` when unnamed).
    pub fn pair_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_PAIR, id)
    }
    /// Number of excluded body pairs (`nexclude`).
    pub fn nexclude(&self) -> usize {
        self.m().nexclude as usize
    }
    /// `exclude_signature` (`(body1 << 16) + body2`), length nexclude.
    pub fn exclude_signature(&self) -> &[i32] {
        self.slice(self.m().exclude_signature, self.nexclude())
    }
    /// The name of exclude `id` (`None` when unnamed).
    pub fn exclude_name(&self, id: usize) -> Option<String> {
        self.id2name(ffi::mjtObj_mjOBJ_EXCLUDE, id)
    }
    /// `opt.cone` (`mjtCone`: 0 pyramidal, 1 elliptic).
    pub fn opt_cone(&self) -> i32 {
        self.m().opt.cone
    }
    /// `opt.impratio`.
    pub fn opt_impratio(&self) -> f64 {
        self.m().opt.impratio
    }
    /// `opt.o_margin`.
    pub fn opt_o_margin(&self) -> f64 {
        self.m().opt.o_margin
    }
    /// `opt.o_solref`.
    pub fn opt_o_solref(&self) -> [f64; 2] {
        self.m().opt.o_solref
    }
    /// `opt.o_solimp`.
    pub fn opt_o_solimp(&self) -> [f64; 5] {
        self.m().opt.o_solimp
    }
    /// `opt.o_friction`.
    pub fn opt_o_friction(&self) -> [f64; 5] {
        self.m().opt.o_friction
    }
    /// `opt.enableflags` (`mjtEnableBit`, see the `ENABLE_*` constants).
    pub fn opt_enableflags(&self) -> i32 {
        self.m().opt.enableflags
    }
    /// `opt.disableflags` (`mjtDisableBit`, see the `DISABLE_*` constants).
    pub fn opt_disableflags(&self) -> i32 {
        self.m().opt.disableflags
    }
    /// `opt.ccd_iterations`.
    pub fn opt_ccd_iterations(&self) -> i32 {
        self.m().opt.ccd_iterations
    }
    /// `opt.ccd_tolerance`.
    pub fn opt_ccd_tolerance(&self) -> f64 {
        self.m().opt.ccd_tolerance
    }
    /// `mjENBL_OVERRIDE` (MuJoCo 4.0.1's `mjtEnableBit`, mjmodel.h).
    pub const ENABLE_OVERRIDE: i32 = 1;
    /// `mjDSBL_FILTERPARENT`, `mjDSBL_NATIVECCD`, `mjDSBL_MULTICCD` (MuJoCo 4.0.1's `mjtDisableBit`).
    pub const DISABLE_FILTERPARENT: i32 = 1 << 10;
    pub const DISABLE_NATIVECCD: i32 = 1 << 17;
    pub const DISABLE_MULTICCD: i32 = 1 << 19;
}
