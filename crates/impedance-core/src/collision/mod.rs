//! Collision detection (issue 20): what MuJoCo 4.0.1's `mj_collision` produces for a pair of geoms — zero or
//! more [`Contact`]s, each a signed distance, a world point midway between the surfaces and the normal from the
//! first geom to the second, with MuJoCo's contact frame ([`Contact::frame`]) — computed by the narrow-phase
//! colliders of one family per file, as MuJoCo splits them, behind one dispatch ([`narrow::collide`], MuJoCo's
//! `mjCOLLISIONFUNC` table):
//!
//! - [`primitive`] (`engine_collision_primitive.c`): plane–sphere, plane–capsule, plane–cylinder, plane–box,
//!   sphere–sphere, sphere–capsule, sphere–cylinder, capsule–capsule;
//! - [`boxes`] (`engine_collision_box.c`): sphere–box, capsule–box, box–box;
//! - [`convex`] (`engine_collision_convex.c`): plane–ellipsoid and plane–mesh, and every other pair
//!   (ellipsoids, cylinders, meshes, boxes against round geoms) through MuJoCo's native GJK/EPA and its
//!   multi-contact clipping in [`gjk`] (`engine_collision_gjk.c`); meshes collide as their convex hull
//!   ([`crate::geometry::hull::ConvexHull`]).
//!
//! Which pairs are tested, with which margins and parameters, in which order: [`driver`] (MuJoCo's
//! `engine_collision_driver.c`), called by the step's position stage.

pub mod boxes;
pub mod convex;
pub mod driver;
pub mod gjk;
pub mod narrow;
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

impl Contact {
    /// The contact frame as MuJoCo stores it (`mjContact.frame`, row-major 3×3: the normal, then two tangents),
    /// completed from the normal and the collider's [`Self::tangent_hint`] as MuJoCo 4.0.1's `mj_setContact`
    /// does with `mju_makeFrame`: the normal renormalised (by the reciprocal of its length, x if shorter than
    /// 1e-15), the first tangent the hint — or, when the hint is shorter than 0.5, (0, 1, 0) if the normal's y
    /// component is within (−0.5, 0.5), else (0, 0, 1) — made orthogonal to the normal and normalised, the
    /// second tangent normal × first.
    pub fn frame(&self) -> [f64; 9] {
        use gjk::{cross3, dot3, normalize3};
        let mut x = [self.normal.x, self.normal.y, self.normal.z];
        normalize3(&mut x);
        let mut y = [self.tangent_hint.x, self.tangent_hint.y, self.tangent_hint.z];
        if dot3(&y, &y) < 0.25 {
            y = if x[1] < 0.5 && x[1] > -0.5 {
                [0.0, 1.0, 0.0]
            } else {
                [0.0, 0.0, 1.0]
            };
        }
        let d = dot3(&x, &y);
        let tmp = [x[0] * d, x[1] * d, x[2] * d];
        y = [y[0] - tmp[0], y[1] - tmp[1], y[2] - tmp[2]];
        normalize3(&mut y);
        let z = cross3(&x, &y);
        [x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]]
    }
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

    /// Reverses the last contact's normal (a collider that computed it for the swapped pair).
    pub(crate) fn last_mut_normal_flip(&mut self) {
        if let Some(c) = self.contacts.last_mut() {
            c.normal = -c.normal;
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
