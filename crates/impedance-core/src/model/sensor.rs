//! Sensors (`<sensor>`), MuJoCo 4.0.1's layout: each sensor writes `dim` numbers at `adr` into
//! [`crate::dynamics::Data::sensordata`] (MuJoCo's `sensor_adr`, `sensor_dim`, `nsensordata`), computed by
//! `dynamics/sensor.rs` at the stage MuJoCo computes it (position, velocity or acceleration/force).
//!
//! `noise` is metadata only, as in MuJoCo 4.0.1 (`mj_forward` adds none); `cutoff` > 0 clamps a real-valued
//! sensor to ±cutoff and a positive one (touch) to ≤ cutoff (a quaternion sensor with a cutoff is refused by
//! the loader, as MuJoCo's compiler refuses it).
//!
//! A sensor type this engine does not compute ([`SensorKind::Unsupported`]) keeps its place and its MuJoCo
//! dimension, so the addresses of the others are MuJoCo's; its values are NaN (the loader warns).

/// An object with a frame, for frame sensors (MuJoCo's `objtype` / `reftype`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrameObject {
    /// `body`: the body's inertial frame (centre of mass, principal axes; MuJoCo's `xipos`, `ximat`).
    Body(usize),
    /// `xbody`: the body's own frame (`xpos`, `xmat`).
    XBody(usize),
    Geom(usize),
    Site(usize),
}

impl FrameObject {
    /// MuJoCo's name of the object type (`objtype` attribute).
    pub const fn type_name(self) -> &'static str {
        match self {
            FrameObject::Body(_) => "body",
            FrameObject::XBody(_) => "xbody",
            FrameObject::Geom(_) => "geom",
            FrameObject::Site(_) => "site",
        }
    }
}

/// What a sensor measures and on which object.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SensorKind {
    /// Sum of the normal forces of the contacts of the site's body whose point lies in the site's volume (or
    /// whose normal ray from the point enters it), MuJoCo's `touch` (dim 1, positive).
    Touch {
        site: usize,
    },
    /// Force and torque between the site's body (with its subtree) and its parent, in the site frame, from the
    /// post-constraint Newton-Euler pass (MuJoCo's `force`, `torque`, dim 3).
    Force {
        site: usize,
    },
    Torque {
        site: usize,
    },
    /// Position (dim 3), orientation quaternion (dim 4) and linear velocity (dim 3) of a frame, in the world or in
    /// the `reference` frame.
    FramePos {
        object: FrameObject,
        reference: Option<FrameObject>,
    },
    FrameQuat {
        object: FrameObject,
        reference: Option<FrameObject>,
    },
    FrameLinVel {
        object: FrameObject,
        reference: Option<FrameObject>,
    },
    /// qpos and qvel of a hinge or slide joint (dim 1).
    JointPos {
        joint: usize,
    },
    JointVel {
        joint: usize,
    },
    /// The scalar force of an actuator (`actuator_force`, dim 1).
    ActuatorFrc {
        actuator: usize,
    },
    /// Angular velocity, linear velocity and linear acceleration (gravity as an upward acceleration) of a site, in
    /// the site frame (MuJoCo's `gyro`, `velocimeter`, `accelerometer`, dim 3).
    /// The global magnetic field in the site frame (`magnetometer`, dim 3).
    Magnetometer {
        site: usize,
    },
    Gyro {
        site: usize,
    },
    Velocimeter {
        site: usize,
    },
    Accelerometer {
        site: usize,
    },
    /// Axis `axis` (0 x, 1 y, 2 z) of a frame, in the world or the reference frame (`framexaxis` … , dim 3).
    FrameAxis {
        object: FrameObject,
        reference: Option<FrameObject>,
        axis: usize,
    },
    /// Angular velocity of a frame, in the world or relative to the reference frame in its axes (dim 3).
    FrameAngVel {
        object: FrameObject,
        reference: Option<FrameObject>,
    },
    /// Linear and angular acceleration of a frame in the world (`framelinacc`, `frameangacc`, dim 3).
    FrameLinAcc {
        object: FrameObject,
    },
    FrameAngAcc {
        object: FrameObject,
    },
    /// Linear velocity of a body's subtree's centre of mass and the subtree's angular momentum about it
    /// (MuJoCo's `subtreelinvel`, `subtreeangmom`, `mj_subtreeVel`, dim 3).
    SubtreeLinVel {
        body: usize,
    },
    SubtreeAngMom {
        body: usize,
    },
    /// Centre of mass of a body's subtree (dim 3).
    SubtreeCom {
        body: usize,
    },
    /// A ball joint's quaternion (normalised, dim 4) and angular velocity (dim 3).
    BallQuat {
        joint: usize,
    },
    BallAngVel {
        joint: usize,
    },
    /// Residual, velocity and force of the first limit row of a joint or tendon (0 when none is active, dim 1).
    JointLimitPos {
        joint: usize,
    },
    JointLimitVel {
        joint: usize,
    },
    JointLimitFrc {
        joint: usize,
    },
    TendonLimitPos {
        tendon: usize,
    },
    TendonLimitVel {
        tendon: usize,
    },
    TendonLimitFrc {
        tendon: usize,
    },
    /// Tendon length and velocity, actuator length and velocity (dim 1).
    TendonPos {
        tendon: usize,
    },
    TendonVel {
        tendon: usize,
    },
    ActuatorPos {
        actuator: usize,
    },
    ActuatorVel {
        actuator: usize,
    },
    /// The actuators' generalised force on a hinge or slide joint (`qfrc_actuator`, dim 1).
    JointActuatorFrc {
        joint: usize,
    },
    /// Simulated time (dim 1).
    Clock,
    /// A MuJoCo sensor type this engine does not compute (`tag` is its element name): its `dim` numbers are NaN.
    Unsupported {
        tag: String,
    },
}

/// The stage after which a sensor is computed (MuJoCo's `sensor_needstage`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum SensorStage {
    Position,
    Velocity,
    Acceleration,
}

impl SensorKind {
    /// MuJoCo's element name of the sensor type.
    pub fn tag(&self) -> &str {
        match self {
            SensorKind::Touch { .. } => "touch",
            SensorKind::Force { .. } => "force",
            SensorKind::Torque { .. } => "torque",
            SensorKind::FramePos { .. } => "framepos",
            SensorKind::FrameQuat { .. } => "framequat",
            SensorKind::FrameLinVel { .. } => "framelinvel",
            SensorKind::JointPos { .. } => "jointpos",
            SensorKind::JointVel { .. } => "jointvel",
            SensorKind::ActuatorFrc { .. } => "actuatorfrc",
            SensorKind::Gyro { .. } => "gyro",
            SensorKind::Magnetometer { .. } => "magnetometer",
            SensorKind::Velocimeter { .. } => "velocimeter",
            SensorKind::Accelerometer { .. } => "accelerometer",
            SensorKind::FrameAxis { axis, .. } => ["framexaxis", "frameyaxis", "framezaxis"][(*axis).min(2)],
            SensorKind::FrameAngVel { .. } => "frameangvel",
            SensorKind::FrameLinAcc { .. } => "framelinacc",
            SensorKind::FrameAngAcc { .. } => "frameangacc",
            SensorKind::SubtreeCom { .. } => "subtreecom",
            SensorKind::SubtreeLinVel { .. } => "subtreelinvel",
            SensorKind::SubtreeAngMom { .. } => "subtreeangmom",
            SensorKind::BallQuat { .. } => "ballquat",
            SensorKind::BallAngVel { .. } => "ballangvel",
            SensorKind::JointLimitPos { .. } => "jointlimitpos",
            SensorKind::JointLimitVel { .. } => "jointlimitvel",
            SensorKind::JointLimitFrc { .. } => "jointlimitfrc",
            SensorKind::TendonLimitPos { .. } => "tendonlimitpos",
            SensorKind::TendonLimitVel { .. } => "tendonlimitvel",
            SensorKind::TendonLimitFrc { .. } => "tendonlimitfrc",
            SensorKind::TendonPos { .. } => "tendonpos",
            SensorKind::TendonVel { .. } => "tendonvel",
            SensorKind::ActuatorPos { .. } => "actuatorpos",
            SensorKind::ActuatorVel { .. } => "actuatorvel",
            SensorKind::JointActuatorFrc { .. } => "jointactuatorfrc",
            SensorKind::Clock => "clock",
            SensorKind::Unsupported { tag } => tag,
        }
    }

    /// The stage that computes it.
    pub fn stage(&self) -> SensorStage {
        match self {
            SensorKind::FramePos { .. }
            | SensorKind::FrameQuat { .. }
            | SensorKind::JointPos { .. }
            | SensorKind::FrameAxis { .. }
            | SensorKind::SubtreeCom { .. }
            | SensorKind::BallQuat { .. }
            | SensorKind::JointLimitPos { .. }
            | SensorKind::TendonLimitPos { .. }
            | SensorKind::TendonPos { .. }
            | SensorKind::ActuatorPos { .. }
            | SensorKind::Magnetometer { .. }
            | SensorKind::Clock => SensorStage::Position,
            SensorKind::FrameLinVel { .. }
            | SensorKind::JointVel { .. }
            | SensorKind::Gyro { .. }
            | SensorKind::Velocimeter { .. }
            | SensorKind::FrameAngVel { .. }
            | SensorKind::BallAngVel { .. }
            | SensorKind::JointLimitVel { .. }
            | SensorKind::TendonLimitVel { .. }
            | SensorKind::TendonVel { .. }
            | SensorKind::ActuatorVel { .. }
            | SensorKind::SubtreeLinVel { .. }
            | SensorKind::SubtreeAngMom { .. } => SensorStage::Velocity,
            SensorKind::Touch { .. }
            | SensorKind::Force { .. }
            | SensorKind::Torque { .. }
            | SensorKind::ActuatorFrc { .. }
            | SensorKind::Accelerometer { .. }
            | SensorKind::FrameLinAcc { .. }
            | SensorKind::FrameAngAcc { .. }
            | SensorKind::JointLimitFrc { .. }
            | SensorKind::TendonLimitFrc { .. }
            | SensorKind::JointActuatorFrc { .. }
            | SensorKind::Unsupported { .. } => SensorStage::Acceleration,
        }
    }
}

/// How cutoff treats a sensor's values (MuJoCo's `sensor_datatype`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorData {
    /// Clamped to ±cutoff.
    Real,
    /// Clamped to ≤ cutoff (touch).
    Positive,
    /// Not clamped (quaternions, and axes: a cutoff on either is refused by the loader).
    Quaternion,
}

/// One `<sensor>` child.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// May be empty.
    pub name: String,
    pub kind: SensorKind,
    /// Standard deviation of the noise a sensor would have (metadata: nothing adds it).
    pub noise: f64,
    /// > 0: the values are clamped (see [`SensorData`]); 0: no clamp.
    pub cutoff: f64,
    /// First index into `sensordata` and number of values (MuJoCo's `sensor_adr`, `sensor_dim`).
    pub adr: usize,
    pub dim: usize,
}

impl Sensor {
    /// How cutoff applies to its values.
    pub fn datatype(&self) -> SensorData {
        match self.kind {
            SensorKind::Touch { .. } => SensorData::Positive,
            SensorKind::FrameQuat { .. } | SensorKind::BallQuat { .. } | SensorKind::FrameAxis { .. } => {
                SensorData::Quaternion
            }
            _ => SensorData::Real,
        }
    }

    /// Its number of values (MuJoCo's `sensor_dim`) for a computed type; `None` for [`SensorKind::Unsupported`].
    pub fn dim_of(kind: &SensorKind) -> Option<usize> {
        Some(match kind {
            SensorKind::FrameQuat { .. } | SensorKind::BallQuat { .. } => 4,
            SensorKind::Touch { .. }
            | SensorKind::JointPos { .. }
            | SensorKind::JointVel { .. }
            | SensorKind::ActuatorFrc { .. }
            | SensorKind::JointLimitPos { .. }
            | SensorKind::JointLimitVel { .. }
            | SensorKind::JointLimitFrc { .. }
            | SensorKind::TendonLimitPos { .. }
            | SensorKind::TendonLimitVel { .. }
            | SensorKind::TendonLimitFrc { .. }
            | SensorKind::TendonPos { .. }
            | SensorKind::TendonVel { .. }
            | SensorKind::ActuatorPos { .. }
            | SensorKind::ActuatorVel { .. }
            | SensorKind::JointActuatorFrc { .. }
            | SensorKind::Clock => 1,
            SensorKind::Unsupported { .. } => return None,
            _ => 3,
        })
    }

    /// Its values' indices into `sensordata`.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.adr..self.adr + self.dim
    }
}
