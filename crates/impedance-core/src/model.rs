//! The immutable description of a kinematic tree (Pinocchio's `Model`): bodies, joints, geoms, sites, actuators,
//! sensors and simulation options, all compiled from MJCF by [`crate::mjcf`]. Everything the dynamics need per step
//! lives in [`crate::dynamics::Data`]; nothing here changes while a simulation runs.
//!
//! Frames and units follow MuJoCo: every pose is given in the parent body's frame, lengths in metres, angles in
//! radians, masses in kilograms. Body 0 is the world.

use nalgebra::{UnitQuaternion, Vector3};
use std::path::PathBuf;

mod finish;
mod sensor;
pub(crate) mod work;
pub use finish::{
    DenseSizes, DofPaths, LocalFrames, LumpedInertial, MAX_DENSE_ENTRIES, RestPoses, TreeConstants, check_dense_sizes,
};
pub use sensor::{FrameObject, Sensor, SensorData, SensorKind, SensorStage};

/// Index of the world body.
pub const WORLD: usize = 0;

/// Numerical integrator, as MuJoCo's `option/@integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler with implicit joint damping (MuJoCo's `Euler`).
    Euler,
    /// Classic 4th-order Runge-Kutta (MuJoCo's `RK4`).
    Rk4,
    /// Euler implicit in the velocity derivatives of joint damping and actuator forces, without the Coriolis
    /// derivatives (MuJoCo's `implicitfast`; its `implicit` loads as this with a warning).
    ImplicitFast,
}

/// Global simulation options (`<option>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub timestep_s: f64,
    pub gravity_m_per_s2: Vector3<f64>,
    pub integrator: Integrator,
    /// `<flag contact="disable"/>` turns collision detection and the contact rows off.
    pub contact_enabled: bool,
    /// The contact parameters of `<option>` and its flags (`cone`, `impratio`, `o_*`, `override`,
    /// `filterparent`, the convex-collision settings).
    pub contact: ContactOptions,
    /// `<flag limit="disable"/>` turns joint-limit constraints off.
    pub limit_enabled: bool,
    /// `<flag frictionloss="disable"/>` turns the joints' and tendons' friction-loss rows off.
    pub frictionloss_enabled: bool,
    /// `<flag sensor="disable"/>` turns the sensors off: `sensordata` is left as it is (MuJoCo's
    /// `mjDSBL_SENSOR`).
    pub sensor_enabled: bool,
    /// Fluid viscosity (`<option viscosity>`, Pa·s): the viscous terms of MuJoCo's inertia-box fluid model
    /// (`dynamics::fluid`). 0 by default.
    pub viscosity: f64,
    /// Fluid density (`<option density>`, kg/m³): the quadratic drag terms of the inertia-box fluid model
    /// (`dynamics::fluid`). 0 by default.
    pub density_kg_per_m3: f64,
    /// Velocity of the fluid (`<option wind>`, m/s, world frame). Zero by default.
    pub wind_m_per_s: Vector3<f64>,
    /// The global magnetic field a magnetometer reads (`<option magnetic>`, world frame; MuJoCo's default
    /// (0, −0.5, 0)).
    pub magnetic: Vector3<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            timestep_s: 0.002,
            gravity_m_per_s2: Vector3::new(0.0, 0.0, -9.81),
            integrator: Integrator::Euler,
            contact_enabled: true,
            contact: ContactOptions::default(),
            limit_enabled: true,
            frictionloss_enabled: true,
            sensor_enabled: true,
            viscosity: 0.0,
            density_kg_per_m3: 0.0,
            wind_m_per_s: Vector3::zeros(),
            magnetic: Vector3::new(0.0, -0.5, 0.0),
        }
    }
}

/// Friction cone of the contact rows (`option/@cone`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cone {
    /// MuJoCo's default: 2 (condim − 1) rows per contact, each force ≥ 0 along an edge of the pyramid.
    #[default]
    Pyramidal,
    /// condim rows per contact, the force inside the elliptic cone (needs the primal solver).
    Elliptic,
}

/// MuJoCo's default geom and pair friction: sliding, torsional, rolling (`geom/@friction`).
pub const FRICTION: [f64; 3] = [1.0, 0.005, 0.0001];

/// The contact settings of `<option>` (MuJoCo 4.0.1's names and defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactOptions {
    /// `cone`: pyramidal (default) or elliptic.
    pub cone: Cone,
    /// `impratio`: ratio of frictional to normal impedance (elliptic cones; default 1).
    pub impratio: f64,
    /// `<flag filterparent>` (default on): a body does not collide with its parent (bodies welded to the world
    /// excepted, as MuJoCo's `filterBodyPair`).
    pub filterparent_enabled: bool,
    /// `<flag override>` (default off): every contact takes `o_margin`, `o_solref`, `o_solimp`, `o_friction`.
    pub override_enabled: bool,
    /// `o_margin` (m), `o_solref`, `o_solimp`, `o_friction` (5: sliding ×2, torsional, rolling ×2).
    pub o_margin_m: f64,
    pub o_solref: [f64; 2],
    pub o_solimp: [f64; 5],
    pub o_friction: [f64; 5],
    /// `<flag multiccd>`: several contacts per convex pair (MuJoCo's multi-point convex collision). On by default
    /// in MuJoCo 4.0.1, where it is a disable flag (`mjDSBL_MULTICCD`): `multiccd="disable"` turns it off.
    pub multiccd_enabled: bool,
    /// `ccd_iterations` (default 35) and `ccd_tolerance` (default 1e-6, m) of the convex collider (MuJoCo 4.0.1's
    /// `mj_defaultOption`).
    pub ccd_iterations: usize,
    pub ccd_tolerance: f64,
    /// Contacts a simulation keeps per step (not a MuJoCo option; a scenario may set it): `None` for
    /// [`crate::collision::driver::contact_capacity`]'s default.
    pub capacity: Option<usize>,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions {
            cone: Cone::Pyramidal,
            impratio: 1.0,
            filterparent_enabled: true,
            override_enabled: false,
            o_margin_m: 0.0,
            o_solref: [0.02, 1.0],
            o_solimp: [0.9, 0.95, 0.001, 0.5, 2.0],
            o_friction: [1.0, 1.0, 0.005, 0.0001, 0.0001],
            multiccd_enabled: true,
            ccd_iterations: 35,
            ccd_tolerance: 1e-6,
            capacity: None,
        }
    }
}

/// Dimensionality of a contact (`condim`): 1 frictionless, 3 sliding friction, 4 + torsional, 6 + rolling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum Condim {
    One,
    #[default]
    Three,
    Four,
    Six,
}

impl Condim {
    /// The number of rows of an elliptic contact (1, 3, 4 or 6).
    pub const fn dim(self) -> usize {
        match self {
            Condim::One => 1,
            Condim::Three => 3,
            Condim::Four => 4,
            Condim::Six => 6,
        }
    }

    /// `condim` from its MJCF value; `None` for anything but 1, 3, 4, 6.
    pub const fn from_dim(d: i64) -> Option<Condim> {
        match d {
            1 => Some(Condim::One),
            3 => Some(Condim::Three),
            4 => Some(Condim::Four),
            6 => Some(Condim::Six),
            _ => None,
        }
    }
}

/// A geom's contact parameters (MuJoCo's `geom_condim`, `geom_friction`, `geom_solmix`, `geom_solref`,
/// `geom_solimp`, `geom_margin`, `geom_gap`, `geom_priority`), mixed per pair by the collision driver.
#[derive(Debug, Clone, PartialEq)]
pub struct GeomContact {
    pub condim: Condim,
    /// Sliding, torsional, rolling.
    pub friction: [f64; 3],
    pub solmix: f64,
    pub solref: [f64; 2],
    pub solimp: [f64; 5],
    /// Distance (m) within which contacts are detected; `gap` (m) is subtracted from it in the rows.
    pub margin_m: f64,
    pub gap_m: f64,
    /// The geom of higher priority alone sets a pair's parameters.
    pub priority: i32,
}

impl Default for GeomContact {
    fn default() -> Self {
        GeomContact {
            condim: Condim::Three,
            friction: FRICTION,
            solmix: 1.0,
            solref: [0.02, 1.0],
            solimp: [0.9, 0.95, 0.001, 0.5, 2.0],
            margin_m: 0.0,
            gap_m: 0.0,
            priority: 0,
        }
    }
}

/// MuJoCo's body-pair signature (`pair_signature`, `exclude_signature`): `(body1 << 16) + body2` for the bodies
/// ordered `body1 <= body2`. Body ids fit in 16 bits: the loader refuses 65,534 bodies or more, as MuJoCo 4.0.1
/// does ("number of bodies plus flexes must be less than 65534", `user_model.cc`).
pub fn body_pair_signature(body1: usize, body2: usize) -> u32 {
    let (lo, hi) = if body1 <= body2 { (body1, body2) } else { (body2, body1) };
    ((lo as u32) << 16) + hi as u32
}

/// An explicit contact pair (`<contact><pair>`): geoms `geom1` and `geom2` collide with these parameters,
/// whatever their `contype`/`conaffinity` (MuJoCo's `pair_*`). As in MuJoCo 4.0.1, an attribute the pair (or its
/// `<default><pair>` class) does not set takes the pair default (`mjs_defaultPair`: condim 3, friction
/// 1 1 0.005 0.0001 0.0001, solref 0.02 1, solreffriction 0 0, solimp 0.9 0.95 0.001 0.5 2, margin and gap 0),
/// never the two geoms' parameters; the geoms are swapped when geom1's body has the larger id (`mjCPair::Compile`),
/// so the body of `geom1` is never after the body of `geom2`.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPair {
    pub name: String,
    pub geom1: usize,
    pub geom2: usize,
    pub condim: Condim,
    /// Sliding ×2, torsional, rolling ×2.
    pub friction: [f64; 5],
    pub solref: [f64; 2],
    /// Solver reference of the frictional rows (`solreffriction`; (0, 0) means "as `solref`").
    pub solreffriction: [f64; 2],
    pub solimp: [f64; 5],
    pub margin_m: f64,
    pub gap_m: f64,
}

/// A body pair that never collides (`<contact><exclude>`), ordered `body1 <= body2` (MuJoCo keeps only the
/// signature, [`body_pair_signature`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactExclude {
    pub name: String,
    pub body1: usize,
    pub body2: usize,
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
    /// Gravity compensation as a fraction of the body's weight (MuJoCo's `body/@gravcomp`): an upward force
    /// −gravcomp·m·g at the body's centre of mass, a passive force.
    pub gravcomp: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` through `pos` (1 DoF).
    Hinge,
    /// Translation along `axis` (1 DoF).
    Slide,
    /// Rotation about `pos` (3 DoFs): a unit quaternion (w, x, y, z) in qpos, the body's angular velocity in its
    /// own frame in qvel (MuJoCo's `mjJNT_BALL`).
    Ball,
    /// Free flight of a top-level body (6 DoFs): world position and unit quaternion in qpos (7 numbers), the
    /// linear velocity in world axes then the angular velocity in body axes in qvel (MuJoCo's `mjJNT_FREE`).
    Free,
}

impl JointKind {
    /// Number of position coordinates (MuJoCo's `nq` per joint type).
    pub const fn nq(self) -> usize {
        match self {
            JointKind::Hinge | JointKind::Slide => 1,
            JointKind::Ball => 4,
            JointKind::Free => 7,
        }
    }

    /// Number of degrees of freedom.
    pub const fn nv(self) -> usize {
        match self {
            JointKind::Hinge | JointKind::Slide => 1,
            JointKind::Ball => 3,
            JointKind::Free => 6,
        }
    }

    /// MuJoCo's name of the type (`type` attribute, `inspect --json`).
    pub const fn name(self) -> &'static str {
        match self {
            JointKind::Hinge => "hinge",
            JointKind::Slide => "slide",
            JointKind::Ball => "ball",
            JointKind::Free => "free",
        }
    }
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
    /// `Some((lower, upper))` when the joint is limited; for a ball joint (0, largest rotation angle in rad).
    pub range: Option<(f64, f64)>,
    pub damping: f64,
    pub armature: f64,
    pub stiffness: f64,
    pub springref: f64,
    /// Reference position (`ref`): the value of qpos at which the body is at its authored pose.
    pub qpos_ref: f64,
    /// First index into qpos (nq); equal to `dof` for hinge/slide-only models.
    pub qpos_adr: usize,
    /// First index into qvel (nv): the joint's DoFs are [`Joint::dofs`].
    pub dof: usize,
    /// `Some((lower, upper))` when the total actuator force on this joint is clamped (`actuatorfrcrange`).
    pub actfrcrange: Option<(f64, f64)>,
    /// Gravity compensation on this joint's DoF goes to `qfrc_actuator` instead of `qfrc_passive`
    /// (`actuatorgravcomp`).
    pub actgravcomp: bool,
    /// Solver reference and impedance of the limit rows (`solreflimit`, `solimplimit`).
    pub solref_limit: [f64; 2],
    pub solimp_limit: [f64; 5],
    /// Dry friction (`frictionloss`, N·m or N) on each of the joint's DoFs: one friction-loss constraint row per
    /// DoF when > 0, with its own solver reference and impedance (`solreffriction`, `solimpfriction`).
    pub frictionloss: f64,
    pub solref_friction: [f64; 2],
    pub solimp_friction: [f64; 5],
}

impl Joint {
    /// The joint's DoFs (indices into qvel).
    pub fn dofs(&self) -> std::ops::Range<usize> {
        self.dof..self.dof + self.kind.nv()
    }

    /// The joint's position coordinates (indices into qpos).
    pub fn qpos_range(&self) -> std::ops::Range<usize> {
        self.qpos_adr..self.qpos_adr + self.kind.nq()
    }
}

/// Geom types, in MuJoCo's `mjtGeom` order (without `hfield` and `sdf`): a pair's colliders take the lower type
/// first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum GeomKind {
    Plane,
    Sphere,
    Capsule,
    Ellipsoid,
    Cylinder,
    Box,
    Mesh,
}

impl GeomKind {
    /// MuJoCo's name of the type (`geom/@type`).
    pub const fn name(self) -> &'static str {
        match self {
            GeomKind::Plane => "plane",
            GeomKind::Sphere => "sphere",
            GeomKind::Capsule => "capsule",
            GeomKind::Ellipsoid => "ellipsoid",
            GeomKind::Cylinder => "cylinder",
            GeomKind::Box => "box",
            GeomKind::Mesh => "mesh",
        }
    }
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
    /// Contact parameters.
    pub contact: GeomContact,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub name: String,
    pub body: usize,
    pub pos_body: Vector3<f64>,
    pub quat_body: UnitQuaternion<f64>,
    /// Shape of the site's volume (sphere, capsule, ellipsoid, cylinder or box; `type`) and its MuJoCo `size`:
    /// what a touch sensor's zone is.
    pub kind: GeomKind,
    pub size: [f64; 3],
}

/// MuJoCo's default site size (`site/@size`).
pub const SITE_SIZE: [f64; 3] = [0.005, 0.005, 0.005];

impl Site {
    /// A point site: a sphere of MuJoCo's default size.
    pub fn point(name: impl Into<String>, body: usize, pos_body: Vector3<f64>, quat_body: UnitQuaternion<f64>) -> Self {
        Site {
            name: name.into(),
            body,
            pos_body,
            quat_body,
            kind: GeomKind::Sphere,
            size: SITE_SIZE,
        }
    }
}

/// What an actuator acts on (MuJoCo's `actuator_trntype` / `actuator_trnid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transmission {
    /// A hinge or slide joint: length = gear · q, moment = gear on the joint's DoF.
    Joint(usize),
    /// A tendon (index into the model's tendons): length = gear · tendon length, moment = gear · tendon moment.
    Tendon(usize),
}

/// The element an actuator was written with (MuJoCo's `mjtActuator`, for display; the dynamics use the gain and
/// bias below).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorKind {
    Motor,
    Position,
    Velocity,
    General,
}

/// Gain of the force generator (MuJoCo's `mjtGain`, the two types this engine has).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainKind {
    /// gain = gainprm[0].
    Fixed,
    /// gain = gainprm[0] + gainprm[1]·length + gainprm[2]·velocity.
    Affine,
}

/// Bias of the force generator (MuJoCo's `mjtBias`, the two types this engine has).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BiasKind {
    /// bias = 0.
    None,
    /// bias = biasprm[0] + biasprm[1]·length + biasprm[2]·velocity.
    Affine,
}

/// Number of gain and bias parameters (MuJoCo's `mjNGAIN`, `mjNBIAS`).
pub const NPRM: usize = 10;

/// An actuator without internal dynamics (MuJoCo's `dyntype="none"`): force = gain · ctrl + bias, the control
/// clamped to `ctrlrange` first and the force to `forcerange` after. A motor has gain 1 and bias 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    pub name: String,
    /// First component of `gear` (the only one for hinge and slide joints and tendons).
    pub gear: f64,
    /// `Some((lo, hi))` when the control is clamped.
    pub ctrlrange: Option<(f64, f64)>,
    pub kind: ActuatorKind,
    pub transmission: Transmission,
    pub gain: GainKind,
    pub gainprm: [f64; NPRM],
    pub bias: BiasKind,
    pub biasprm: [f64; NPRM],
    /// `Some((lo, hi))` when the force is clamped.
    pub forcerange: Option<(f64, f64)>,
}

impl Actuator {
    /// A motor on `joint`: gain 1, bias 0 (MuJoCo's `<motor>`).
    pub fn motor(name: impl Into<String>, joint: usize, gear: f64, ctrlrange: Option<(f64, f64)>) -> Self {
        let mut gainprm = [0.0; NPRM];
        gainprm[0] = 1.0;
        Self {
            name: name.into(),
            gear,
            ctrlrange,
            kind: ActuatorKind::Motor,
            transmission: Transmission::Joint(joint),
            gain: GainKind::Fixed,
            gainprm,
            bias: BiasKind::None,
            biasprm: [0.0; NPRM],
            forcerange: None,
        }
    }

    /// The same actuator as a torque motor (gain 1, no bias, unlimited control; gear, transmission and force range
    /// kept): ctrl = τ / gear gives the generalised force τ, clamped to the force range. A scenario's arm drives
    /// its joints' servos this way, so that a servo's own spring and damper do not fight the arm's controller.
    pub fn as_torque_motor(&self) -> Actuator {
        let mut gainprm = [0.0; NPRM];
        gainprm[0] = 1.0;
        Actuator {
            name: self.name.clone(),
            gear: self.gear,
            ctrlrange: None,
            kind: ActuatorKind::Motor,
            transmission: self.transmission,
            gain: GainKind::Fixed,
            gainprm,
            bias: BiasKind::None,
            biasprm: [0.0; NPRM],
            forcerange: self.forcerange,
        }
    }

    /// The joint it drives, for a joint transmission.
    pub fn joint(&self) -> Option<usize> {
        match self.transmission {
            Transmission::Joint(j) => Some(j),
            Transmission::Tendon(_) => None,
        }
    }
}

/// One joint of a fixed tendon: length += coef · q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonJoint {
    pub joint: usize,
    pub coef: f64,
}

/// A fixed tendon (`<tendon><fixed>`): a linear combination of joint positions (MuJoCo `mjTNDN_FIXED`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tendon {
    pub name: String,
    /// A fixed tendon's joints (empty for a spatial tendon).
    pub joints: Vec<TendonJoint>,
    /// A spatial tendon's path: the sites it runs through in order, straight between them (empty for a fixed
    /// tendon).
    pub sites: Vec<usize>,
    /// `Some((lower, upper))` when the tendon is limited (m).
    pub range: Option<(f64, f64)>,
    pub solref_limit: [f64; 2],
    pub solimp_limit: [f64; 5],
    /// Dry friction on the tendon (`frictionloss`, N): one friction-loss row when > 0 (`solreffriction`,
    /// `solimpfriction`).
    pub frictionloss: f64,
    pub solref_friction: [f64; 2],
    pub solimp_friction: [f64; 5],
    /// Spring stiffness (N/m), damping (N·s/m) and the spring's rest length deadband `[lower, upper]` (m).
    pub stiffness: f64,
    pub damping: f64,
    pub springlength: (f64, f64),
    /// Length at qpos0 (MuJoCo's `tendon_length0`) and J M⁻¹ Jᵀ there (`tendon_invweight0`), set at load.
    pub length0: f64,
    pub invweight0: f64,
}

/// What an equality constraint ties together (MuJoCo's `mjtEq` with `eq_data`).
#[derive(Debug, Clone, PartialEq)]
pub enum EqualityKind {
    /// Point `anchor1` of body1 (body frame) coincides with point `anchor2` of body2 (body frame; computed at
    /// load from qpos0 as MuJoCo does).
    Connect {
        body1: usize,
        body2: usize,
        anchor1: Vector3<f64>,
        anchor2: Vector3<f64>,
    },
    /// Connect by two sites' origins.
    ConnectSites { site1: usize, site2: usize },
    /// Body2's point `anchor2` (its frame) coincides with body1's point `anchor1` (its frame), and body2's frame
    /// is body1's rotated by `relquat` (MuJoCo's `eq_data` 0..3, 3..6, 6..10), rotation rows × `torquescale`.
    Weld {
        body1: usize,
        body2: usize,
        anchor1: Vector3<f64>,
        anchor2: Vector3<f64>,
        relquat: [f64; 4],
        torquescale: f64,
    },
    /// Weld by two sites' frames.
    WeldSites {
        site1: usize,
        site2: usize,
        torquescale: f64,
    },
    /// q1 − q1₀ = Σ polycoef[k] (q2 − q2₀)^k (joint2 absent: q1 − q1₀ = polycoef[0]).
    Joint {
        joint1: usize,
        joint2: Option<usize>,
        polycoef: [f64; 5],
    },
    /// The same with tendon lengths and their lengths at qpos0.
    Tendon {
        tendon1: usize,
        tendon2: Option<usize>,
        polycoef: [f64; 5],
    },
}

/// An equality constraint (`<equality>`): soft bilateral rows with their own solver parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Equality {
    pub name: String,
    pub kind: EqualityKind,
    pub active: bool,
    pub solref: [f64; 2],
    pub solimp: [f64; 5],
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
    /// The mesh as it collides (MuJoCo collides a mesh as the convex hull of its vertices): the processed
    /// vertices in the geom frame, the hull graph and the polygons, made when the file was read
    /// ([`crate::geometry::hull::ConvexHull`]); `None` when the file was not read or its vertices have no 3-D
    /// hull (which the loader refuses for a mesh a colliding geom uses, as MuJoCo does).
    pub hull: Option<std::sync::Arc<crate::geometry::hull::ConvexHull>>,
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
    /// Visual only (for a renderer): MuJoCo's `specular` (0..1, default 0.5) and `shininess` (0..1, default 0.5).
    pub specular: f32,
    pub shininess: f32,
    /// Visual only: the name of the material's `texture`, if any (textures themselves are not loaded).
    pub texture: Option<String>,
}

/// A compiled kinematic tree.
/// A named state of the model (`<keyframe><key>`): time, qpos (nq), qvel (nv) and ctrl (nu).
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframe {
    /// The key's name (may be empty).
    pub name: String,
    pub time_s: f64,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
    pub ctrl: Vec<f64>,
}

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
    /// Explicit contact pairs, sorted as MuJoCo's compiler sorts them (by the bodies' signature
    /// [`body_pair_signature`], file order among equals: `pairs[i]` is MuJoCo's pair i), and excluded body pairs,
    /// sorted likewise.
    pub pairs: Vec<ContactPair>,
    pub excludes: Vec<ContactExclude>,
    /// Fixed tendons and equality constraints.
    pub tendons: Vec<Tendon>,
    pub equalities: Vec<Equality>,
    /// Named states (`<keyframe><key>`), in file order.
    pub keyframes: Vec<Keyframe>,
    /// Sensors in file order, and the length of `sensordata` they fill (MuJoCo's `nsensordata`).
    pub sensors: Vec<Sensor>,
    pub nsensordata: usize,
    /// MuJoCo's `body_invweight0`: mean translational and rotational diagonal of J M⁻¹ Jᵀ of each body's
    /// centre-of-mass Jacobian at qpos0 (0 for bodies welded to the world).
    pub body_invweight0: Vec<[f64; 2]>,
    /// The constants of the tree every [`crate::dynamics::Data`] copies, computed by [`Model::finish`] (empty
    /// before it).
    pub tree: TreeConstants,
}

impl Model {
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    pub fn keyframe_id(&self, name: &str) -> Option<usize> {
        self.keyframes.iter().position(|k| k.name == name)
    }
    pub fn site_id(&self, name: &str) -> Option<usize> {
        self.sites.iter().position(|s| s.name == name)
    }
    pub fn tendon_id(&self, name: &str) -> Option<usize> {
        self.tendons.iter().position(|t| t.name == name)
    }
    pub fn actuator_id(&self, name: &str) -> Option<usize> {
        self.actuators.iter().position(|a| a.name == name)
    }
    pub fn sensor_id(&self, name: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.name == name)
    }
    /// Number of actuators (controls).
    pub fn nu(&self) -> usize {
        self.actuators.len()
    }
    /// Joint positions at which every body sits at its authored pose (MuJoCo's `qpos0`): `ref` for hinges and
    /// slides, the identity quaternion for ball joints, the body's authored position and orientation for a free
    /// joint.
    pub fn qpos0(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            let a = j.qpos_adr;
            match j.kind {
                JointKind::Hinge | JointKind::Slide => q[a] = j.qpos_ref,
                JointKind::Ball => q[a] = 1.0,
                JointKind::Free => {
                    let body = &self.bodies[j.body];
                    let (p, r) = (&body.pos_parent, body.quat_parent.quaternion());
                    q[a..a + 7].copy_from_slice(&[p.x, p.y, p.z, r.w, r.i, r.j, r.k]);
                }
            }
        }
        q
    }

    /// Spring reference positions (MuJoCo's `qpos_spring`): `springref` for hinges and slides, `qpos0` for ball
    /// and free joints.
    pub fn qpos_spring(&self) -> Vec<f64> {
        let mut q = self.qpos0();
        for j in &self.joints {
            if matches!(j.kind, JointKind::Hinge | JointKind::Slide) {
                q[j.qpos_adr] = j.springref;
            }
        }
        q
    }
}
