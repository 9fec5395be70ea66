//! The immutable description of a kinematic tree (Pinocchio's `Model`): bodies, joints, geoms, sites, actuators
//! and simulation options, all compiled from MJCF by [`crate::mjcf`]. Everything the dynamics need per step lives
//! in [`crate::dynamics::Data`]; nothing here changes while a simulation runs.
//!
//! Frames and units follow MuJoCo: every pose is given in the parent body's frame, lengths in metres, angles in
//! radians, masses in kilograms. Body 0 is the world.

use nalgebra::{UnitQuaternion, Vector3};
use std::path::PathBuf;

/// Index of the world body.
pub const WORLD: usize = 0;

/// Numerical integrator, as MuJoCo's `option/@integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler with implicit joint damping (MuJoCo's `Euler`).
    Euler,
    /// Classic 4th-order Runge-Kutta (MuJoCo's `RK4`).
    Rk4,
}

/// Global simulation options (`<option>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub timestep_s: f64,
    pub gravity_m_per_s2: Vector3<f64>,
    pub integrator: Integrator,
    /// `<flag contact="disable"/>` turns this off. Contacts are not simulated by this engine; a model that
    /// enables them gets a loader warning.
    pub contact_enabled: bool,
    /// `<flag limit="disable"/>` turns joint-limit constraints off.
    pub limit_enabled: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            timestep_s: 0.002,
            gravity_m_per_s2: Vector3::new(0.0, 0.0, -9.81),
            integrator: Integrator::Euler,
            contact_enabled: true,
            limit_enabled: true,
        }
    }
}

/// Mass properties of a body in its own frame: mass, centre of mass and principal inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    pub mass_kg: f64,
    /// Centre of mass in the body frame.
    pub com_body: Vector3<f64>,
    /// Orientation of the principal axes in the body frame.
    pub principal_quat_body: UnitQuaternion<f64>,
    /// Principal moments of inertia about the centre of mass (kg·m²).
    pub principal_inertia_kg_m2: Vector3<f64>,
}

impl Inertial {
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            com_body: Vector3::zeros(),
            principal_quat_body: UnitQuaternion::identity(),
            principal_inertia_kg_m2: Vector3::zeros(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    /// Parent body index; the world's parent is itself (0).
    pub parent: usize,
    /// Pose of the body frame in the parent frame (before its joints move it).
    pub pos_parent: Vector3<f64>,
    pub quat_parent: UnitQuaternion<f64>,
    pub inertial: Inertial,
    /// Joints of this body, as indices into [`Model::joints`] (consecutive).
    pub joints: std::ops::Range<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` through `pos` (1 DoF).
    Hinge,
    /// Translation along `axis` (1 DoF).
    Slide,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub body: usize,
    /// Joint anchor in the body frame.
    pub pos_body: Vector3<f64>,
    /// Unit joint axis in the body frame.
    pub axis_body: Vector3<f64>,
    /// `Some((lower, upper))` when the joint is limited.
    pub range: Option<(f64, f64)>,
    pub damping: f64,
    pub armature: f64,
    pub stiffness: f64,
    pub springref: f64,
    /// Reference position (`ref`): the value of qpos at which the body is at its authored pose.
    pub qpos_ref: f64,
    /// Index into qpos (nq); equal to `dof` for hinge/slide-only models.
    pub qpos_adr: usize,
    /// Index into qvel (nv).
    pub dof: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomKind {
    Plane,
    Sphere,
    Capsule,
    Ellipsoid,
    Cylinder,
    Box,
    Mesh,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    pub name: Option<String>,
    pub body: usize,
    pub kind: GeomKind,
    /// MuJoCo's geom `size` (half-sizes / radius / half-length), after `fromto` is resolved.
    pub size: [f64; 3],
    pub pos_body: Vector3<f64>,
    pub quat_body: UnitQuaternion<f64>,
    pub rgba: [f32; 4],
    /// Index into [`Model::meshes`] for mesh geoms.
    pub mesh: Option<usize>,
    pub material: Option<usize>,
    pub group: i32,
    pub contype: i32,
    pub conaffinity: i32,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub name: String,
    pub body: usize,
    pub pos_body: Vector3<f64>,
    pub quat_body: UnitQuaternion<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    pub name: String,
    /// The joint it drives.
    pub joint: usize,
    pub gear: f64,
    /// `Some((lo, hi))` when the control is clamped.
    pub ctrlrange: Option<(f64, f64)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub name: String,
    /// File path relative to the model's mesh directory, as written in the MJCF (`torso/base_link.STL`).
    pub file: PathBuf,
    pub scale: Vector3<f64>,
    /// `refpos` / `refquat`: the file's frame is moved by these before scaling (MuJoCo's mesh compiler).
    pub refpos: Vector3<f64>,
    pub refquat: UnitQuaternion<f64>,
    /// MuJoCo's `mesh_pos` / `mesh_quat`: the mesh's inertial frame (centre of volume, principal axes) in the
    /// transformed, scaled file frame; identity when the file was not read. Mesh geoms' poses
    /// ([`Geom::pos_body`], [`Geom::quat_body`]) include this frame, as MuJoCo's `geom_pos` / `geom_quat` do, so
    /// a file vertex is drawn at the geom pose times [`Mesh::vertex_in_geom_frame`].
    pub frame_pos: Vector3<f64>,
    pub frame_quat: UnitQuaternion<f64>,
    /// Whether the loader read the file (when not, the frame is the identity and geoms keep the authored pose).
    pub read: bool,
}

impl Mesh {
    /// A vertex of the mesh file in the frame of a geom that uses this mesh (MuJoCo's processed vertex):
    /// `frame_quat⁻¹ · (scale ⊙ (refquat⁻¹ · (v − refpos)) − frame_pos)`.
    pub fn vertex_in_geom_frame(&self, v_file: Vector3<f64>) -> Vector3<f64> {
        let scaled = (self.refquat.inverse() * (v_file - self.refpos)).component_mul(&self.scale);
        self.frame_quat.inverse() * (scaled - self.frame_pos)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    pub rgba: [f32; 4],
}

/// A compiled kinematic tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub opt: Options,
    /// Topologically ordered: a body's parent always has a smaller index. `bodies[0]` is the world.
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub geoms: Vec<Geom>,
    pub sites: Vec<Site>,
    pub actuators: Vec<Actuator>,
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    /// Directory the mesh files are resolved against (compiler `meshdir` relative to the model file).
    pub mesh_dir: PathBuf,
    /// Number of position coordinates.
    pub nq: usize,
    /// Number of degrees of freedom.
    pub nv: usize,
    /// Parent DoF of each DoF in the tree (`None` at a root), MuJoCo's `dof_parentid`; the sparsity pattern of M.
    pub dof_parent: Vec<Option<usize>>,
    /// Body that each DoF moves.
    pub dof_body: Vec<usize>,
    /// Diagonal of M⁻¹ at qpos0 per DoF, MuJoCo's `dof_invweight0`, used to scale constraint impedance.
    pub dof_invweight0: Vec<f64>,
}

impl Model {
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    pub fn site_id(&self, name: &str) -> Option<usize> {
        self.sites.iter().position(|s| s.name == name)
    }
    pub fn actuator_id(&self, name: &str) -> Option<usize> {
        self.actuators.iter().position(|a| a.name == name)
    }
    /// Number of actuators (controls).
    pub fn nu(&self) -> usize {
        self.actuators.len()
    }
    /// Joint positions at which every body sits at its authored pose (`qpos0`).
    pub fn qpos0(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            q[j.qpos_adr] = j.qpos_ref;
        }
        q
    }
}
