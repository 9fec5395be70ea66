//! Ellipsoids at an arm's end effector: what its controller and its body make of a push, a velocity and an
//! acceleration of the hand in each direction, at the current posture.
//!
//! Each is a symmetric 3×3 matrix A in the world frame, drawn as the ellipsoid with A's eigenvectors as principal
//! axes and one *semi-axis value* per axis, in the quantity's own unit ([`Quantity::unit`]):
//!
//! | kind | matrix | semi-axis value | unit | source |
//! | --- | --- | --- | --- | --- |
//! | commanded stiffness | K_p, the position term's gain (Eq. 3) | eigenvalue | N/m | the scenario |
//! | commanded damping | B_p (Eq. 3) | eigenvalue | N·s/m | the scenario |
//! | stiffness | K_x = (J K_eff⁻¹ Jᵀ)⁻¹ | eigenvalue | N/m | Mussa-Ivaldi & Hogan 1991; Salisbury 1980 |
//! | damping | B_x = (J B_eff⁻¹ Jᵀ)⁻¹ | eigenvalue | N·s/m | the same map applied to damping |
//! | manipulability | J Jᵀ | √eigenvalue = singular value of J | m/s per rad/s | Yoshikawa 1985 |
//! | inertia | Λ = (J M⁻¹ Jᵀ)⁻¹ | eigenvalue | kg | Khatib 1987 |
//!
//! So a stiffness ellipsoid's semi-axis along a principal direction u is the force per metre the hand resists a
//! displacement along u with (the displacement under a unit force along u is its reciprocal, in m/N); the
//! manipulability ellipsoid is {J q̇ : ‖q̇‖ ≤ 1}, the hand velocities that unit joint speeds reach; the inertia
//! ellipsoid's semi-axis is the mass the hand feels when pushed along u. Near the straight-arm singularity
//! (the report's Fig. 7) J loses rank along the arm: the manipulability axis there → 0 and the inertia axis → ∞.
//!
//! J is the site's 3×n position Jacobian on the arm's own joints (the columns the controllers use) for K_x,
//! B_x and J Jᵀ. Λ uses the site's full 3×nv Jacobian and the full mass matrix M of the model (armature
//! included), through its sparse factor ([`crate::control::osc::lambda_inv`]): the mass felt with every other
//! joint free, as the operational space term sees it.
//!
//! **The effective stiffness of the whole controller.** The superposition (Eq. 5) linearised at the posture,
//! with the targets held and the springs at rest, gives the joint-space stiffness (−∂τ/∂q)
//!
//! K_eff = K_q + diag(k_joint) + J_pᵀ K_p J_p + k_θ J_ωᵀ J_ω (+ J_pᵀ sym(Λ K_o) J_p with the OSC term),
//!
//! ([`joint_space_gain`]; k_joint the model's passive joint springs, J_ω the site's angular Jacobian on the arm's
//! joints). A static force F at the site moves the joints by δq with K_eff δq = J_pᵀ F, so the hand by
//! δx = J_p K_eff⁻¹ J_pᵀ F: the compliance C_x = J_p K_eff⁻¹ J_pᵀ and K_x = C_x⁻¹ ([`cartesian_compliance`]).
//! With the joint term alone K_x = (J K_q⁻¹ Jᵀ)⁻¹; with the position term alone on a non-redundant arm
//! K_x = K_p. What each term contributes:
//!
//! - *joint* (Eq. 2): K_q, exactly (τ is linear in q). With the joint term in the null space
//!   ([`crate::control::null_space`]): Nᵀ K_q, the projection's linearisation with (∂Nᵀ/∂q) τ_joint left out
//!   (it vanishes where the posture spring rests). Nᵀ K_q is not symmetric, so neither is K_eff
//!   ([`general_compliance`] solves it). Since J M⁻¹ Nᵀ = 0, multiplying K_eff δq = J_pᵀ F by J M⁻¹ leaves
//!   K_p J_p δq = F: with the position term as the task (and no passive springs) K_x = K_p exactly — the
//!   posture spring no longer stiffens the hand, which `crates/impedance-core/tests/probe.rs` measures.
//! - *position* (Eq. 3): J_pᵀ K_p J_p, exact when the spring is at rest (p = p₀); a stretched spring adds the
//!   geometric term (∂J_pᵀ/∂q) K_p (p₀ − p), of relative size |p₀ − p| / (the arm's length scale), left out.
//! - *orientation* (Eq. 4): k_θ J_ωᵀ J_ω, its small-angle stiffness (the rotation vector θε changes by −J_ω δq
//!   to first order); at θ ≠ 0 the left Jacobian of SO(3) and a geometric term differ from it by O(θ). It
//!   changes how the hand gives way to a pure force at the site whenever that force also turns the hand: by
//!   the Woodbury identity, adding k_θ J_ωᵀ J_ω to K changes C_x by
//!   −J_p K⁻¹ J_ωᵀ (I/k_θ + J_ω K⁻¹ J_ωᵀ)⁻¹ J_ω K⁻¹ J_pᵀ, which vanishes only if J_ω K⁻¹ J_pᵀ = 0 — only if
//!   the joint motion a force causes without the orientation spring does not rotate the site (or k_θ = 0). On a
//!   7-DoF arm it does in general, so the term is included.
//! - *operational space* (Eq. 8): the force Λ K_o (p₀ − p) gives J_pᵀ Λ K_o J_p; its symmetric part is used
//!   (exact for an isotropic K_o, as in every preset; an anisotropic K_o that does not commute with Λ makes the
//!   true stiffness non-symmetric). Its bias cancellation is treated as exact (no stiffness).
//! - *gravity*: compensating g(q) exactly at every q cancels gravity's stiffness −∂g/∂q too: it adds nothing.
//!   Uncompensated gravity would add −∂g/∂q, which is not included: [`ArmMatrices::gravity_uncompensated`]
//!   says when that is the case.
//!
//! The damping is the same with B_q, the model's joint damping, B_p, b_θ and sym(Λ B_o) — exact for the
//! velocity terms (ṗ = J_p q̇, ω = J_ω q̇). Joint limits, contacts and actuator force limits are left out.
//!
//! A redundant arm with no joint term has no stiffness in its null space: K_eff is singular there. Those
//! directions do not move the site, so C_x = J K_eff⁺ Jᵀ (pseudo-inverse) is still the compliance; where a
//! direction without stiffness does move the site, the compliance is unbounded and the ellipsoid is refused.
//!
//! Sources: J. K. Salisbury, "Active stiffness control of a manipulator in Cartesian coordinates", IEEE CDC
//! 1980 (K_q = Jᵀ K_x J); F. A. Mussa-Ivaldi, N. Hogan, "Integrable solutions of kinematic redundancy via
//! impedance control", IJRR 10(5), 1991 (C_x = J K_q⁻¹ Jᵀ for a redundant arm); T. Yoshikawa, "Manipulability
//! of robotic mechanisms", IJRR 4(2), 1985 (the velocity ellipsoid J Jᵀ); O. Khatib, "A unified approach for
//! motion and force control of robot manipulators: the operational space formulation", IEEE J. Robotics and
//! Automation RA-3(1), 1987 (Λ = (J A⁻¹ Jᵀ)⁻¹).
//!
//! Nothing is drawn when a matrix is not finite or not positive definite: a [`Refusal`] says which and why.

use crate::Model;
use crate::control::null_space::NullSpaceScratch;
use crate::control::{ArmController, TermKind, osc, project_null_space};
use crate::dynamics::{Data, jacobian_site};
use nalgebra::{DMatrix, Matrix3, SymmetricEigen, Vector3};

/// A matrix is positive definite here when its smallest eigenvalue exceeds this fraction of its largest: beyond
/// a condition number of 10¹² a backward-stable eigensolver (absolute error ≈ ε‖A‖, ε = 2.2·10⁻¹⁶) leaves the
/// smallest eigenvalue with fewer than four significant digits, so its axis would be noise.
pub const PD_RELATIVE_TOLERANCE: f64 = 1e-12;
/// Symmetry to this fraction of the largest entry (the rounding of products such as J K⁻¹ Jᵀ).
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;
/// A joint-space gain's eigenvalue below this fraction of its largest is a direction without gain (the
/// pseudo-inverse drops it; see [`cartesian_compliance`]).
pub const NULL_GAIN_TOLERANCE: f64 = 1e-10;

/// What an ellipsoid's semi-axis values measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Force per displacement.
    Stiffness,
    /// Force per velocity.
    Damping,
    /// Hand velocity per joint speed.
    Velocity,
    /// Mass felt by the hand.
    Mass,
}

impl Quantity {
    /// The unit of a semi-axis value.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Stiffness => "N/m",
            Quantity::Damping => "N·s/m",
            Quantity::Velocity => "m/s per rad/s",
            Quantity::Mass => "kg",
        }
    }
}

/// The ellipsoids of [`crate::analysis::ellipsoids`] (module docs: definitions and sources).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EllipsoidKind {
    /// K_p of the position term.
    CommandedStiffness,
    /// B_p of the position term.
    CommandedDamping,
    /// K_x of the whole controller.
    Stiffness,
    /// B_x of the whole controller.
    Damping,
    /// J Jᵀ.
    Manipulability,
    /// Λ = (J M⁻¹ Jᵀ)⁻¹.
    Inertia,
}

impl EllipsoidKind {
    pub const ALL: [EllipsoidKind; 6] = [
        EllipsoidKind::CommandedStiffness,
        EllipsoidKind::CommandedDamping,
        EllipsoidKind::Stiffness,
        EllipsoidKind::Damping,
        EllipsoidKind::Manipulability,
        EllipsoidKind::Inertia,
    ];

    /// The name used on the command line (`--ellipsoids stiffness,inertia`) and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            EllipsoidKind::CommandedStiffness => "commanded_stiffness",
            EllipsoidKind::CommandedDamping => "commanded_damping",
            EllipsoidKind::Stiffness => "stiffness",
            EllipsoidKind::Damping => "damping",
            EllipsoidKind::Manipulability => "manipulability",
            EllipsoidKind::Inertia => "inertia",
        }
    }

    /// The kind of a name ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<EllipsoidKind> {
        EllipsoidKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Its matrix, in words, for a legend.
    pub fn label(self) -> &'static str {
        match self {
            EllipsoidKind::CommandedStiffness => "commanded stiffness K_p",
            EllipsoidKind::CommandedDamping => "commanded damping B_p",
            EllipsoidKind::Stiffness => "stiffness K_x = (J K_eff⁻¹ Jᵀ)⁻¹",
            EllipsoidKind::Damping => "damping B_x = (J B_eff⁻¹ Jᵀ)⁻¹",
            EllipsoidKind::Manipulability => "manipulability J Jᵀ (velocity)",
            EllipsoidKind::Inertia => "inertia Λ = (J M⁻¹ Jᵀ)⁻¹",
        }
    }

    pub fn quantity(self) -> Quantity {
        match self {
            EllipsoidKind::CommandedStiffness | EllipsoidKind::Stiffness => Quantity::Stiffness,
            EllipsoidKind::CommandedDamping | EllipsoidKind::Damping => Quantity::Damping,
            EllipsoidKind::Manipulability => Quantity::Velocity,
            EllipsoidKind::Inertia => Quantity::Mass,
        }
    }
}

impl std::fmt::Display for EllipsoidKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per ellipsoid kind, indexed by [`EllipsoidKind`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerEllipsoid<T> {
    pub commanded_stiffness: T,
    pub commanded_damping: T,
    pub stiffness: T,
    pub damping: T,
    pub manipulability: T,
    pub inertia: T,
}

impl<T> PerEllipsoid<T> {
    pub fn from_fn(mut f: impl FnMut(EllipsoidKind) -> T) -> Self {
        PerEllipsoid {
            commanded_stiffness: f(EllipsoidKind::CommandedStiffness),
            commanded_damping: f(EllipsoidKind::CommandedDamping),
            stiffness: f(EllipsoidKind::Stiffness),
            damping: f(EllipsoidKind::Damping),
            manipulability: f(EllipsoidKind::Manipulability),
            inertia: f(EllipsoidKind::Inertia),
        }
    }

    /// (kind, value) in [`EllipsoidKind::ALL`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = (EllipsoidKind, &T)> {
        EllipsoidKind::ALL.into_iter().map(move |k| (k, &self[k]))
    }
}

impl<T> std::ops::Index<EllipsoidKind> for PerEllipsoid<T> {
    type Output = T;
    fn index(&self, kind: EllipsoidKind) -> &T {
        match kind {
            EllipsoidKind::CommandedStiffness => &self.commanded_stiffness,
            EllipsoidKind::CommandedDamping => &self.commanded_damping,
            EllipsoidKind::Stiffness => &self.stiffness,
            EllipsoidKind::Damping => &self.damping,
            EllipsoidKind::Manipulability => &self.manipulability,
            EllipsoidKind::Inertia => &self.inertia,
        }
    }
}

impl<T> std::ops::IndexMut<EllipsoidKind> for PerEllipsoid<T> {
    fn index_mut(&mut self, kind: EllipsoidKind) -> &mut T {
        match kind {
            EllipsoidKind::CommandedStiffness => &mut self.commanded_stiffness,
            EllipsoidKind::CommandedDamping => &mut self.commanded_damping,
            EllipsoidKind::Stiffness => &mut self.stiffness,
            EllipsoidKind::Damping => &mut self.damping,
            EllipsoidKind::Manipulability => &mut self.manipulability,
            EllipsoidKind::Inertia => &mut self.inertia,
        }
    }
}

/// Why an ellipsoid is not drawn.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Refusal {
    #[error("{kind}: the {term} term is off")]
    TermOff { kind: EllipsoidKind, term: &'static str },
    #[error("{matrix}: entry ({i}, {j}) is {value}, not finite")]
    NotFinite {
        matrix: &'static str,
        i: usize,
        j: usize,
        value: f64,
    },
    #[error("{matrix}: not symmetric, ({i}, {j}) = {a} but ({j}, {i}) = {b}")]
    NotSymmetric {
        matrix: &'static str,
        i: usize,
        j: usize,
        a: f64,
        b: f64,
    },
    #[error(
        "{matrix}: not positive definite (eigenvalues from {min_eigenvalue:e} to {max_eigenvalue:e}; a ratio \
         below 1e-12 counts as singular)"
    )]
    NotPositiveDefinite {
        matrix: &'static str,
        min_eigenvalue: f64,
        max_eigenvalue: f64,
    },
    #[error("{matrix}: a joint motion without gain moves the end effector (the Cartesian compliance is unbounded)")]
    Unbounded { matrix: &'static str },
}

/// An ellipsoid at the end effector: centre, principal axes (unit vectors, world frame, right-handed, the
/// largest semi-axis value first) and the semi-axis value along each, in [`Self::unit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    pub kind: EllipsoidKind,
    pub centre_world_m: Vector3<f64>,
    pub axes_world: [Vector3<f64>; 3],
    pub semi_axes: [f64; 3],
}

impl Ellipsoid {
    pub fn unit(&self) -> &'static str {
        self.kind.quantity().unit()
    }

    /// Σ sᵢ aᵢ aᵢᵀ: the matrix the semi-axes belong to (A itself; for manipulability (J Jᵀ)^½).
    pub fn matrix(&self) -> Matrix3<f64> {
        (0..3).fold(Matrix3::zeros(), |m, i| {
            m + self.axes_world[i] * self.axes_world[i].transpose() * self.semi_axes[i]
        })
    }

    /// Eigenvalues λ (descending) and eigenvectors of a symmetric positive definite `a`, mapped to semi-axis
    /// values by `value` (which must keep their order or reverse it; the result is sorted, largest first).
    fn build(
        kind: EllipsoidKind,
        centre_world_m: Vector3<f64>,
        matrix: &'static str,
        a: &Matrix3<f64>,
        value: impl Fn(f64) -> f64,
    ) -> Result<Ellipsoid, Refusal> {
        let (eig, axes) = spd_eigen(matrix, a)?;
        let mut order = [0, 1, 2];
        let values = eig.map(value);
        order.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
        let (a0, a1) = (axes[order[0]], axes[order[1]]);
        Ok(Ellipsoid {
            kind,
            centre_world_m,
            axes_world: [a0, a1, a0.cross(&a1)],
            semi_axes: order.map(|i| values[i]),
        })
    }

    /// The ellipsoid of a symmetric positive definite matrix A: semi-axis values = A's eigenvalues (K_p, B_p).
    pub fn of_matrix(
        kind: EllipsoidKind,
        centre_world_m: Vector3<f64>,
        matrix: &'static str,
        a: &Matrix3<f64>,
    ) -> Result<Ellipsoid, Refusal> {
        Ellipsoid::build(kind, centre_world_m, matrix, a, |l| l)
    }

    /// The ellipsoid of A from A⁻¹ (K_x from C_x, Λ from J M⁻¹ Jᵀ): semi-axis values = 1 / A⁻¹'s eigenvalues,
    /// computed without forming A (accurate as A⁻¹ nears singularity, where A's values grow without bound).
    pub fn of_inverse(
        kind: EllipsoidKind,
        centre_world_m: Vector3<f64>,
        matrix: &'static str,
        a_inv: &Matrix3<f64>,
    ) -> Result<Ellipsoid, Refusal> {
        Ellipsoid::build(kind, centre_world_m, matrix, a_inv, |l| 1.0 / l)
    }

    /// The ellipsoid {J q̇ : ‖q̇‖ ≤ 1} of a Gram matrix G = J Jᵀ: semi-axis values = √(G's eigenvalues), the
    /// singular values of J (Yoshikawa 1985).
    pub fn of_gram(
        kind: EllipsoidKind,
        centre_world_m: Vector3<f64>,
        matrix: &'static str,
        g: &Matrix3<f64>,
    ) -> Result<Ellipsoid, Refusal> {
        Ellipsoid::build(kind, centre_world_m, matrix, g, f64::sqrt)
    }
}

/// Eigenvalues (descending) and unit eigenvectors of a symmetric positive definite 3×3 matrix: finite, symmetric
/// to [`SYMMETRY_TOLERANCE`] of its largest entry, smallest eigenvalue above [`PD_RELATIVE_TOLERANCE`] of the
/// largest. The eigendecomposition is of the symmetric part (nalgebra's symmetric QR iteration).
pub fn spd_eigen(matrix: &'static str, a: &Matrix3<f64>) -> Result<([f64; 3], [Vector3<f64>; 3]), Refusal> {
    for i in 0..3 {
        for j in 0..3 {
            if !a[(i, j)].is_finite() {
                return Err(Refusal::NotFinite {
                    matrix,
                    i,
                    j,
                    value: a[(i, j)],
                });
            }
        }
    }
    let scale = a.amax();
    for i in 0..3 {
        for j in i + 1..3 {
            let (x, y) = (a[(i, j)], a[(j, i)]);
            if (x - y).abs() > SYMMETRY_TOLERANCE * scale {
                return Err(Refusal::NotSymmetric {
                    matrix,
                    i,
                    j,
                    a: x,
                    b: y,
                });
            }
        }
    }
    let eig = SymmetricEigen::new((a + a.transpose()) * 0.5);
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let values = order.map(|i| eig.eigenvalues[i]);
    let (max, min) = (values[0], values[2]);
    if !(max > 0.0 && min > PD_RELATIVE_TOLERANCE * max) {
        return Err(Refusal::NotPositiveDefinite {
            matrix,
            min_eigenvalue: min,
            max_eigenvalue: max,
        });
    }
    let axes = order.map(|i| Vector3::from(eig.eigenvectors.column(i)).normalize());
    Ok((values, axes))
}

/// The linearised joint-space gain of the superposition (Eq. 5; module docs): into the n×n `out`,
///
/// G = joint + diag(passive) + J_pᵀ task_position J_p + task_rotation · J_ωᵀ J_ω,
///
/// with J_p, J_ω the site's 3×n position and angular Jacobians on the arm's joints. For stiffness: K_q, the
/// model's joint springs, K_p (+ sym(Λ K_o)), k_θ; for damping: B_q, the model's joint damping, B_p
/// (+ sym(Λ B_o)), b_θ. A term that is off passes `None`. Nothing allocates.
pub fn joint_space_gain(
    joint: Option<&DMatrix<f64>>,
    passive: &[f64],
    jp: &DMatrix<f64>,
    task_position: Option<&Matrix3<f64>>,
    jr: &DMatrix<f64>,
    task_rotation: Option<f64>,
    out: &mut DMatrix<f64>,
) {
    let n = out.nrows();
    match joint {
        Some(k) => out.copy_from(k),
        None => out.fill(0.0),
    }
    for (i, &p) in passive.iter().enumerate().take(n) {
        out[(i, i)] += p;
    }
    if let Some(t) = task_position {
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for r in 0..3 {
                    for c in 0..3 {
                        s += jp[(r, i)] * t[(r, c)] * jp[(c, j)];
                    }
                }
                out[(i, j)] += s;
            }
        }
    }
    if let Some(k) = task_rotation {
        for i in 0..n {
            for j in 0..n {
                out[(i, j)] += k * (0..3).map(|r| jr[(r, i)] * jr[(r, j)]).sum::<f64>();
            }
        }
    }
}

/// The Cartesian compliance of a joint-space gain G (n×n; symmetric positive semi-definite, or not symmetric at
/// all when the joint term is projected into the null space: [`general_compliance`]) seen through the
/// rows×n Jacobian J: C = J G⁻¹ Jᵀ into `out` (rows×rows) — the hand's displacement per unit force for a
/// stiffness (Mussa-Ivaldi & Hogan 1991), its velocity per unit force for a damping. `matrix` names G in a
/// refusal.
///
/// A well-conditioned G (Cholesky pivots above [`NULL_GAIN_TOLERANCE`] of its largest diagonal entry) is
/// solved through its Cholesky factor in the preallocated `factor` (n×n) and `solved` (n×rows): nothing
/// allocates. Otherwise G has directions without gain (a redundant arm with no joint term): C = J G⁺ Jᵀ
/// through G's eigendecomposition (this path allocates), refused as [`Refusal::Unbounded`] when one of those
/// directions moves the site (‖J v‖ above 10⁻⁸ of ‖J‖).
pub fn cartesian_compliance(
    matrix: &'static str,
    g: &DMatrix<f64>,
    j: &DMatrix<f64>,
    factor: &mut DMatrix<f64>,
    solved: &mut DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> Result<(), Refusal> {
    let n = g.nrows();
    for c in 0..n {
        for r in 0..n {
            if !g[(r, c)].is_finite() {
                return Err(Refusal::NotFinite {
                    matrix,
                    i: r,
                    j: c,
                    value: g[(r, c)],
                });
            }
        }
    }
    let scale = (0..n).map(|i| g[(i, i)]).fold(0.0, f64::max);
    if scale <= 0.0 {
        return Err(Refusal::Unbounded { matrix });
    }
    let largest = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let asymmetric = (0..n).any(|r| (0..r).any(|c| (g[(r, c)] - g[(c, r)]).abs() > SYMMETRY_TOLERANCE * largest));
    if asymmetric {
        return general_compliance(matrix, g, j, scale, factor, solved, out);
    }
    factor.copy_from(g);
    if cholesky_in_place(factor, NULL_GAIN_TOLERANCE * scale) {
        // solved = G⁻¹ Jᵀ by forward and back substitution with the factor L (G = L Lᵀ)
        let rows = j.nrows();
        for c in 0..rows {
            for i in 0..n {
                let mut s = j[(c, i)];
                for k in 0..i {
                    s -= factor[(i, k)] * solved[(k, c)];
                }
                solved[(i, c)] = s / factor[(i, i)];
            }
            for i in (0..n).rev() {
                let mut s = solved[(i, c)];
                for k in i + 1..n {
                    s -= factor[(k, i)] * solved[(k, c)];
                }
                solved[(i, c)] = s / factor[(i, i)];
            }
        }
        for r in 0..rows {
            for c in 0..rows {
                out[(r, c)] = (0..n).map(|k| j[(r, k)] * solved[(k, c)]).sum();
            }
        }
        return Ok(());
    }
    let eig = SymmetricEigen::new((g + g.transpose()) * 0.5);
    let max = eig.eigenvalues.max();
    let j_norm = j.norm();
    out.fill(0.0);
    for (k, &kappa) in eig.eigenvalues.iter().enumerate() {
        let jv = j * eig.eigenvectors.column(k);
        if kappa > NULL_GAIN_TOLERANCE * max {
            *out += &jv * jv.transpose() / kappa;
        } else if jv.norm() > 1e-8 * j_norm {
            return Err(Refusal::Unbounded { matrix });
        }
    }
    Ok(())
}

/// C = J G⁻¹ Jᵀ for a G that is not symmetric (the joint term projected into the null space, Nᵀ K_q: module
/// docs): Gaussian elimination with partial pivoting on [G | Jᵀ] in `factor` and `solved`, allocating nothing;
/// a pivot at or below [`NULL_GAIN_TOLERANCE`] of `scale` is a direction without gain, refused as
/// [`Refusal::Unbounded`] (no pseudo-inverse here). The result need not be symmetric: [`spd_eigen`] refuses it
/// when it is not (the hand's stiffness is then not that of a potential).
fn general_compliance(
    matrix: &'static str,
    g: &DMatrix<f64>,
    j: &DMatrix<f64>,
    scale: f64,
    factor: &mut DMatrix<f64>,
    solved: &mut DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> Result<(), Refusal> {
    let (n, rows) = (g.nrows(), j.nrows());
    factor.copy_from(g);
    for i in 0..n {
        for c in 0..rows {
            solved[(i, c)] = j[(c, i)];
        }
    }
    for col in 0..n {
        let pivot_row = (col..n)
            .max_by(|&a, &b| factor[(a, col)].abs().total_cmp(&factor[(b, col)].abs()))
            .unwrap_or(col);
        let p = factor[(pivot_row, col)];
        if p.is_nan() || p.abs() <= NULL_GAIN_TOLERANCE * scale {
            return Err(Refusal::Unbounded { matrix });
        }
        if pivot_row != col {
            factor.swap_rows(pivot_row, col);
            solved.swap_rows(pivot_row, col);
        }
        for r in col + 1..n {
            let f = factor[(r, col)] / p;
            if f != 0.0 {
                for k in col..n {
                    factor[(r, k)] -= f * factor[(col, k)];
                }
                for c in 0..rows {
                    solved[(r, c)] -= f * solved[(col, c)];
                }
            }
        }
    }
    for c in 0..rows {
        for i in (0..n).rev() {
            let mut s = solved[(i, c)];
            for k in i + 1..n {
                s -= factor[(i, k)] * solved[(k, c)];
            }
            solved[(i, c)] = s / factor[(i, i)];
        }
    }
    for r in 0..rows {
        for c in 0..rows {
            out[(r, c)] = (0..n).map(|k| j[(r, k)] * solved[(k, c)]).sum();
        }
    }
    Ok(())
}

/// Cholesky factor G = L Lᵀ in place (the lower triangle of `a` becomes L), false when a pivot L_ii² falls to
/// `min_pivot` or below.
fn cholesky_in_place(a: &mut DMatrix<f64>, min_pivot: f64) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= min_pivot {
            return false;
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    true
}

/// Yoshikawa's (1985) manipulability matrix J Jᵀ of a 3×n Jacobian: its ellipsoid {J q̇ : ‖q̇‖ ≤ 1} has the
/// singular values of J as semi-axes, and √det(J Jᵀ) is his manipulability measure w.
pub fn manipulability(j: &DMatrix<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| (0..j.ncols()).map(|k| j[(r, k)] * j[(c, k)]).sum())
}

/// An arm's matrices at one posture, from which the ellipsoids are built (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmMatrices {
    /// The end-effector site.
    pub site_world_m: Vector3<f64>,
    /// K_p, B_p when the position term is on.
    pub commanded_stiffness_n_per_m: Option<Matrix3<f64>>,
    pub commanded_damping_n_s_per_m: Option<Matrix3<f64>>,
    /// C_x = J K_eff⁻¹ Jᵀ (m/N), K_x = C_x⁻¹.
    pub compliance_m_per_n: Result<Matrix3<f64>, Refusal>,
    /// J B_eff⁻¹ Jᵀ (m/(N·s)), B_x = its inverse.
    pub mobility_m_per_n_s: Result<Matrix3<f64>, Refusal>,
    /// J Jᵀ (m²/rad², on the arm's joints).
    pub manipulability: Matrix3<f64>,
    /// Λ⁻¹ = J M⁻¹ Jᵀ (1/kg, all DoFs).
    pub lambda_inv_per_kg: Matrix3<f64>,
    /// The model has gravity that no term compensates: K_x leaves out its stiffness −∂g/∂q.
    pub gravity_uncompensated: bool,
}

impl ArmMatrices {
    /// K_x = C_x⁻¹ when C_x is positive definite.
    pub fn stiffness_n_per_m(&self) -> Result<Matrix3<f64>, Refusal> {
        let c = self.compliance_m_per_n?;
        spd_eigen("J K_eff⁻¹ Jᵀ", &c)?;
        c.try_inverse().ok_or(Refusal::NotPositiveDefinite {
            matrix: "J K_eff⁻¹ Jᵀ",
            min_eigenvalue: 0.0,
            max_eigenvalue: c.amax(),
        })
    }

    /// B_x = (J B_eff⁻¹ Jᵀ)⁻¹ when positive definite.
    pub fn damping_n_s_per_m(&self) -> Result<Matrix3<f64>, Refusal> {
        let c = self.mobility_m_per_n_s?;
        spd_eigen("J B_eff⁻¹ Jᵀ", &c)?;
        c.try_inverse().ok_or(Refusal::NotPositiveDefinite {
            matrix: "J B_eff⁻¹ Jᵀ",
            min_eigenvalue: 0.0,
            max_eigenvalue: c.amax(),
        })
    }

    /// Λ = (J M⁻¹ Jᵀ)⁻¹ when J M⁻¹ Jᵀ is positive definite (not at a singularity).
    pub fn inertia_kg(&self) -> Result<Matrix3<f64>, Refusal> {
        spd_eigen("J M⁻¹ Jᵀ", &self.lambda_inv_per_kg)?;
        self.lambda_inv_per_kg
            .try_inverse()
            .ok_or(Refusal::NotPositiveDefinite {
                matrix: "J M⁻¹ Jᵀ",
                min_eigenvalue: 0.0,
                max_eigenvalue: self.lambda_inv_per_kg.amax(),
            })
    }

    /// Every ellipsoid, or why it is not drawn.
    pub fn ellipsoids(&self) -> PerEllipsoid<Result<Ellipsoid, Refusal>> {
        let at = self.site_world_m;
        PerEllipsoid::from_fn(|kind| match kind {
            EllipsoidKind::CommandedStiffness => match &self.commanded_stiffness_n_per_m {
                Some(k) => Ellipsoid::of_matrix(kind, at, "K_p", k),
                None => Err(Refusal::TermOff { kind, term: "position" }),
            },
            EllipsoidKind::CommandedDamping => match &self.commanded_damping_n_s_per_m {
                Some(b) => Ellipsoid::of_matrix(kind, at, "B_p", b),
                None => Err(Refusal::TermOff { kind, term: "position" }),
            },
            EllipsoidKind::Stiffness => self
                .compliance_m_per_n
                .and_then(|c| Ellipsoid::of_inverse(kind, at, "J K_eff⁻¹ Jᵀ", &c)),
            EllipsoidKind::Damping => self
                .mobility_m_per_n_s
                .and_then(|c| Ellipsoid::of_inverse(kind, at, "J B_eff⁻¹ Jᵀ", &c)),
            EllipsoidKind::Manipulability => Ellipsoid::of_gram(kind, at, "J Jᵀ", &self.manipulability),
            EllipsoidKind::Inertia => Ellipsoid::of_inverse(kind, at, "J M⁻¹ Jᵀ", &self.lambda_inv_per_kg),
        })
    }
}

/// The ellipsoids of one arm, computed per frame into preallocated buffers (sized at [`Self::new`] for the
/// arm's n joints and the model's nv DoFs).
#[derive(Debug, Clone)]
pub struct ArmEllipsoids {
    jacp: Vec<f64>,
    jacr: Vec<f64>,
    scratch: Vec<f64>,
    /// The site's position and angular Jacobians on the arm's joints (3×n).
    jp: DMatrix<f64>,
    jr: DMatrix<f64>,
    /// K_eff, B_eff (n×n) and the solver's buffers.
    k_eff: DMatrix<f64>,
    b_eff: DMatrix<f64>,
    factor: DMatrix<f64>,
    solved: DMatrix<f64>,
    out: DMatrix<f64>,
    passive_k: Vec<f64>,
    passive_b: Vec<f64>,
    /// Nᵀ K_q and Nᵀ B_q (n×n) when the joint term is projected into the null space, one column at a time
    /// through `column`.
    projected_k: DMatrix<f64>,
    projected_b: DMatrix<f64>,
    column: Vec<f64>,
    null_space: NullSpaceScratch,
}

impl ArmEllipsoids {
    pub fn new(controller: &ArmController, model: &Model) -> Self {
        let (n, nv) = (controller.arm.n(), model.nv);
        let arm = &controller.arm;
        ArmEllipsoids {
            jacp: vec![0.0; 3 * nv],
            jacr: vec![0.0; 3 * nv],
            scratch: vec![0.0; 3 * nv],
            jp: DMatrix::zeros(3, n),
            jr: DMatrix::zeros(3, n),
            k_eff: DMatrix::zeros(n, n),
            b_eff: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
            solved: DMatrix::zeros(n, 3),
            out: DMatrix::zeros(3, 3),
            passive_k: arm.joints.iter().map(|&j| model.joints[j].stiffness).collect(),
            passive_b: arm.joints.iter().map(|&j| model.joints[j].damping).collect(),
            projected_k: DMatrix::zeros(n, n),
            projected_b: DMatrix::zeros(n, n),
            column: vec![0.0; n],
            null_space: NullSpaceScratch::new(nv),
        }
    }

    /// The joint-space stiffness K_eff and damping B_eff of the last [`Self::compute`] (n×n).
    pub fn joint_space(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.k_eff, &self.b_eff)
    }

    /// The site's 3×n position and angular Jacobians on the arm's joints of the last [`Self::compute`].
    pub fn jacobians(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.jp, &self.jr)
    }

    /// Every matrix of `controller`'s arm at `data` (after `step1`: kinematics and M's factor current), with
    /// the terms and gains the controller has now. Allocates nothing unless K_eff or B_eff is singular (see
    /// [`cartesian_compliance`]).
    pub fn compute(&mut self, model: &Model, data: &Data, controller: &ArmController) -> ArmMatrices {
        let arm = &controller.arm;
        let nv = model.nv;
        jacobian_site(model, data, arm.site, &mut self.jacp, &mut self.jacr);
        for (k, &d) in arm.dofs.iter().enumerate() {
            for r in 0..3 {
                self.jp[(r, k)] = self.jacp[r * nv + d];
                self.jr[(r, k)] = self.jacr[r * nv + d];
            }
        }
        let lambda_inv = osc::lambda_inv(data, &self.jacp, &mut self.scratch);
        let on = |t: TermKind| controller.is_enabled(t);
        let g = &controller.gains;
        // OSC's force Λ K_o (p₀ − p): its symmetric part (module docs)
        let osc_part = |gain: &Matrix3<f64>| {
            let lam = osc::lambda(&lambda_inv, g.osc.inverse);
            let m = lam * gain;
            (m + m.transpose()) * 0.5
        };
        let task = |position: &Matrix3<f64>, osc_gain: &Matrix3<f64>| {
            let mut t = Matrix3::zeros();
            let mut any = false;
            if on(TermKind::Position) {
                t += position;
                any = true;
            }
            if on(TermKind::OperationalSpace) {
                t += osc_part(osc_gain);
                any = true;
            }
            any.then_some(t)
        };
        let k_task = task(&g.position.stiffness, &g.osc.stiffness);
        let b_task = task(&g.position.damping, &g.osc.damping);
        // the joint term as the controller applies it: Nᵀ K_q, Nᵀ B_q when projected (module docs)
        let rows = controller.task_rows();
        let projected = on(TermKind::Joint) && controller.joint_projection.is_null_space() && !rows.is_empty();
        let (joint_k, joint_b) = if projected {
            for (gain, out) in [
                (&g.joint.stiffness, &mut self.projected_k),
                (&g.joint.damping, &mut self.projected_b),
            ] {
                for c in 0..gain.ncols() {
                    self.column.iter_mut().enumerate().for_each(|(r, v)| *v = gain[(r, c)]);
                    project_null_space(
                        data,
                        &self.jacp,
                        &self.jacr,
                        rows,
                        &arm.dofs,
                        &mut self.null_space,
                        &mut self.column,
                    );
                    self.column.iter().enumerate().for_each(|(r, &v)| out[(r, c)] = v);
                }
            }
            (Some(&self.projected_k), Some(&self.projected_b))
        } else {
            let joint = on(TermKind::Joint);
            (joint.then_some(&g.joint.stiffness), joint.then_some(&g.joint.damping))
        };
        joint_space_gain(
            joint_k,
            &self.passive_k,
            &self.jp,
            k_task.as_ref(),
            &self.jr,
            on(TermKind::Orientation).then_some(g.orientation.stiffness),
            &mut self.k_eff,
        );
        joint_space_gain(
            joint_b,
            &self.passive_b,
            &self.jp,
            b_task.as_ref(),
            &self.jr,
            on(TermKind::Orientation).then_some(g.orientation.damping),
            &mut self.b_eff,
        );
        let to3 = |m: &DMatrix<f64>| Matrix3::from_fn(|r, c| m[(r, c)]);
        let compliance = cartesian_compliance(
            "K_eff",
            &self.k_eff,
            &self.jp,
            &mut self.factor,
            &mut self.solved,
            &mut self.out,
        )
        .map(|()| to3(&self.out));
        let mobility = cartesian_compliance(
            "B_eff",
            &self.b_eff,
            &self.jp,
            &mut self.factor,
            &mut self.solved,
            &mut self.out,
        )
        .map(|()| to3(&self.out));
        let gravity_on = model.opt.gravity_m_per_s2.norm() > 0.0;
        ArmMatrices {
            site_world_m: data.site_xpos[arm.site],
            commanded_stiffness_n_per_m: on(TermKind::Position).then_some(g.position.stiffness),
            commanded_damping_n_s_per_m: on(TermKind::Position).then_some(g.position.damping),
            compliance_m_per_n: compliance,
            mobility_m_per_n_s: mobility,
            manipulability: manipulability(&self.jp),
            lambda_inv_per_kg: lambda_inv,
            gravity_uncompensated: gravity_on && !on(TermKind::Gravity) && !on(TermKind::OperationalSpace),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_units() {
        assert!(
            EllipsoidKind::ALL
                .iter()
                .all(|&k| EllipsoidKind::from_name(k.name()) == Some(k))
        );
        let p = PerEllipsoid::from_fn(|k| k.name());
        assert!(EllipsoidKind::ALL.iter().all(|&k| p[k] == k.name()));
        assert_eq!(EllipsoidKind::Inertia.quantity().unit(), "kg");
        assert_eq!(EllipsoidKind::Stiffness.quantity().unit(), "N/m");
        assert_eq!(EllipsoidKind::Manipulability.quantity().unit(), "m/s per rad/s");
    }

    #[test]
    fn ellipsoid_axes_are_the_eigenvectors_sorted_and_right_handed() {
        let a = Matrix3::new(300.0, 40.0, 0.0, 40.0, 200.0, 10.0, 0.0, 10.0, 100.0);
        let e = Ellipsoid::of_matrix(EllipsoidKind::CommandedStiffness, Vector3::zeros(), "K_p", &a).unwrap();
        assert!(e.semi_axes[0] >= e.semi_axes[1] && e.semi_axes[1] >= e.semi_axes[2]);
        for i in 0..3 {
            // A aᵢ = sᵢ aᵢ to rounding (1e-12 relative to the 300 N/m scale)
            assert!((a * e.axes_world[i] - e.axes_world[i] * e.semi_axes[i]).norm() < 1e-12 * 300.0);
        }
        assert!((e.axes_world[0].cross(&e.axes_world[1]) - e.axes_world[2]).norm() < 1e-14);
        assert!((e.matrix() - a).norm() < 1e-11);
        // from the inverse: the same axes, reciprocal values
        let inv = Ellipsoid::of_inverse(
            EllipsoidKind::Stiffness,
            Vector3::zeros(),
            "C",
            &a.try_inverse().unwrap(),
        )
        .unwrap();
        for i in 0..3 {
            assert!((inv.semi_axes[i] - e.semi_axes[i]).abs() < 1e-10 * 300.0);
        }
    }

    #[test]
    fn refusals_name_the_matrix() {
        let mut a = Matrix3::identity();
        a[(1, 1)] = f64::NAN;
        let e = Ellipsoid::of_matrix(EllipsoidKind::CommandedDamping, Vector3::zeros(), "B_p", &a).unwrap_err();
        assert_eq!(e.to_string(), "B_p: entry (1, 1) is NaN, not finite");
        let singular = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1e-13));
        assert!(matches!(
            Ellipsoid::of_gram(EllipsoidKind::Manipulability, Vector3::zeros(), "J Jᵀ", &singular),
            Err(Refusal::NotPositiveDefinite { matrix: "J Jᵀ", .. })
        ));
        let mut asym = Matrix3::identity();
        asym[(0, 2)] = 0.5;
        assert!(matches!(
            spd_eigen("K", &asym),
            Err(Refusal::NotSymmetric { i: 0, j: 2, .. })
        ));
    }

    #[test]
    fn compliance_of_a_singular_gain_is_the_pseudo_inverse_when_the_site_does_not_see_its_null_space() {
        // J (3×5) of full row rank; G = Jᵀ K J + 0 (no joint term): C = J G⁺ Jᵀ = K⁻¹ exactly
        let mut rng = fastrand::Rng::with_seed(11);
        let j = DMatrix::from_fn(3, 5, |_, _| rng.f64() - 0.5);
        let k = Matrix3::new(300.0, 40.0, 0.0, 40.0, 200.0, 10.0, 0.0, 10.0, 100.0);
        let jr = DMatrix::zeros(3, 5);
        let mut g = DMatrix::zeros(5, 5);
        joint_space_gain(None, &[0.0; 5], &j, Some(&k), &jr, None, &mut g);
        let (mut f, mut s, mut out) = (DMatrix::zeros(5, 5), DMatrix::zeros(5, 3), DMatrix::zeros(3, 3));
        cartesian_compliance("G", &g, &j, &mut f, &mut s, &mut out).unwrap();
        let c = Matrix3::from_fn(|r, c| out[(r, c)]);
        // 1e-9 relative: the eigendecomposition of a 5×5 of condition ~10³ on its range
        assert!((c * k - Matrix3::identity()).norm() < 1e-9, "{}", c * k);
        // a gain-free direction that moves the site: unbounded
        let mut g2 = DMatrix::identity(5, 5);
        g2[(0, 0)] = 0.0;
        assert_eq!(
            cartesian_compliance("G", &g2, &j, &mut f, &mut s, &mut out),
            Err(Refusal::Unbounded { matrix: "G" })
        );
    }
}
