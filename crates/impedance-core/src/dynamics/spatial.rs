//! Spatial (6-D) vectors in Featherstone's Plücker notation, all expressed in the world frame about the world
//! origin ("ground coordinates", RBDA §2). A motion vector is (ω, v_O): angular velocity and the velocity of the
//! body-fixed point that is momentarily at the world origin; a force vector is (n_O, f): moment about the origin
//! and force. Working in one frame makes every transform the identity, so the recursions below are additions.

use nalgebra::{Matrix3, Vector3};

/// Spatial motion vector (ω, v_O).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

/// Spatial force vector (n_O, f).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    pub ang: Vector3<f64>,
    pub lin: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
        Self { ang, lin }
    }

    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    #[inline]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    /// Motion cross product `self ×ₘ m` (RBDA eq. 2.31): the rate of change of `m` moving with velocity `self`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f` (RBDA eq. 2.32).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Pairing of a motion and a force (power): mᵀ f.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    /// Classical linear velocity of the world point `p` moving with this spatial velocity: v_O + ω × p.
    #[inline]
    pub fn point_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.lin + self.ang.cross(p)
    }
}

impl Force {
    pub const ZERO: Force = Force {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline]
    pub fn add_assign(&mut self, o: &Force) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

/// Spatial inertia about the world origin: mass m, first moment h = m·c and rotational inertia Ī about the origin
/// (Ī = I_c + m ⌊c⌋× ⌊c⌋×ᵀ, RBDA eq. 2.63). Sums of bodies' inertias (composite inertias) stay in this form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub rot: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Inertia {
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        rot: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A rigid body of mass `mass` with centre of mass `com_world` and inertia `inertia_com_world` about its
    /// centre of mass, both in world axes.
    pub fn from_body(mass: f64, com_world: &Vector3<f64>, inertia_com_world: &Matrix3<f64>) -> Self {
        let c = com_world;
        // m [c]×[c]×ᵀ = m (|c|² I − c cᵀ)
        let parallel = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        Inertia {
            mass,
            h: c * mass,
            rot: inertia_com_world + parallel,
        }
    }

    #[inline]
    pub fn add_assign(&mut self, o: &Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }

    /// Momentum I·m of a body moving with spatial velocity `m`: (Ī ω + h × v_O, m v_O − h × ω).
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            ang: self.rot * m.ang + self.h.cross(&m.lin),
            lin: m.lin * self.mass - self.h.cross(&m.ang),
        }
    }
}

/// Skew-symmetric matrix ⌊v⌋× with ⌊v⌋× w = v × w.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Hamilton product of quaternions (w, x, y, z), MuJoCo's `mju_mulQuat`.
#[inline]
pub fn mul_quat(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
