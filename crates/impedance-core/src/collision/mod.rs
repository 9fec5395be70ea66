//! Collision detection (issue 20, first step): what MuJoCo's `mj_collision` produces for a pair of geoms — zero or
//! more [`Contact`]s, each a signed distance, a world point midway between the surfaces and the normal from the
//! first geom to the second — computed by the narrow-phase colliders of one family per file, as MuJoCo splits
//! them (`engine_collision_primitive.c`, …):
//!
//! - [`primitive`]: plane–sphere, plane–capsule, plane–box, sphere–sphere, sphere–capsule, capsule–capsule.
//!
//! Not yet here (the next steps): the broad phase (bounding volumes, `contype`/`conaffinity`, the
//! parent–child filter, `<exclude>`/`<pair>`), the convex colliders (GJK/EPA for meshes, ellipsoids, cylinders,
//! boxes against each other), the contact rows in the constraint stage and the sensors. Nothing in the step calls
//! this module yet: the engine still runs without contacts, as before.

pub mod driver;
pub mod primitive;

use nalgebra::{Matrix3, Vector3};

/// The most contacts one pair of geoms yields (MuJoCo's `mjMAXCONPAIR`).
pub const MAX_CONTACTS_PER_PAIR: usize = 50;

/// One contact between geom 1 and geom 2, in world coordinates, as MuJoCo's `mjContact` holds it before the
/// contact parameters are mixed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Signed distance between the surfaces (m): negative when they penetrate, up to the pair's margin.
    pub dist_m: f64,
    /// The point midway between the two surfaces along the normal (m).
    pub pos_m: Vector3<f64>,
    /// Unit normal, pointing from geom 1 towards geom 2.
    pub normal: Vector3<f64>,
    /// A direction the contact frame's first tangent is aligned with (a capsule's axis), or zero when the frame
    /// is built from the normal alone.
    pub tangent_hint: Vector3<f64>,
}

/// A geom's world pose and MuJoCo's `geom_size` (radius, half-length, … by type), what a collider reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomPose {
    pub pos_m: Vector3<f64>,
    /// Rotation, geom frame to world (columns are the geom's axes; a capsule's axis and a plane's normal are the
    /// third column).
    pub rot: Matrix3<f64>,
    pub size: Vector3<f64>,
}

impl GeomPose {
    /// The geom's local z axis in world coordinates.
    pub fn axis_z(&self) -> Vector3<f64> {
        self.rot.column(2).into_owned()
    }
}

/// Where colliders write their contacts: a fixed capacity set once, so detection allocates nothing per step.
#[derive(Debug, Clone)]
pub struct ContactBuffer {
    contacts: Vec<Contact>,
    capacity: usize,
    dropped: usize,
}

impl ContactBuffer {
    /// A buffer for at most `capacity` contacts.
    pub fn with_capacity(capacity: usize) -> Self {
        ContactBuffer {
            contacts: Vec::with_capacity(capacity),
            capacity,
            dropped: 0,
        }
    }

    /// Adds a contact; `false` (nothing added, [`Self::dropped`] counts it) when the buffer is full.
    pub fn push(&mut self, c: Contact) -> bool {
        if self.contacts.len() >= self.capacity {
            self.dropped += 1;
            return false;
        }
        self.contacts.push(c);
        true
    }

    /// Aligns the last contact's frame with `hint` (a capsule's axis).
    pub(crate) fn last_mut_hint(&mut self, hint: Vector3<f64>) {
        if let Some(c) = self.contacts.last_mut() {
            c.tangent_hint = hint;
        }
    }

    /// Empties the buffer for the next step (the dropped count too).
    pub fn clear(&mut self) {
        self.contacts.clear();
        self.dropped = 0;
    }

    /// Contacts found that did not fit since the last [`Self::clear`]: a step that drops any must stop and say so.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    pub fn as_slice(&self) -> &[Contact] {
        &self.contacts
    }

    pub fn len(&self) -> usize {
        self.contacts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.contacts.is_empty()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }
}
