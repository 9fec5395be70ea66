//! Preallocated per-simulation buffers (Pinocchio's `Data`, MuJoCo's `mjData`). Everything a step writes lives
//! here, sized once from the [`Model`]; no step allocates.

use super::constraint::ConstraintRows;
use super::spatial::{Force, Inertia, Motion};
use crate::Model;
pub use crate::model::{DofPaths, LocalFrames, TreeConstants};
use nalgebra::{Matrix3, Vector3};

#[derive(Debug, Clone)]
pub struct Data {
    /// Simulated time (s).
    pub time: f64,
    /// Joint positions (nq).
    pub qpos: Vec<f64>,
    /// Joint velocities (nv).
    pub qvel: Vec<f64>,
    /// Joint accelerations from the last forward dynamics (nv).
    pub qacc: Vec<f64>,
    /// Actuator controls (nu), torques for motors (times gear).
    pub ctrl: Vec<f64>,
    /// Generalised forces applied directly by the user (nv).
    pub qfrc_applied: Vec<f64>,
    /// Generalised forces of the actuators (nv).
    pub qfrc_actuator: Vec<f64>,
    /// Joint springs and dampers (nv).
    pub qfrc_passive: Vec<f64>,
    /// Coriolis, centrifugal and gravity forces: RNEA(q, q̇, 0) (nv).
    pub qfrc_bias: Vec<f64>,
    /// Everything but constraints: passive − bias + applied + actuator (nv).
    pub qfrc_smooth: Vec<f64>,
    /// Acceleration without constraints: M⁻¹ qfrc_smooth (nv).
    pub qacc_smooth: Vec<f64>,
    /// Joint-limit forces from the constraint solver (nv).
    pub qfrc_constraint: Vec<f64>,
    /// Actuator lengths (gear · q), velocities (gear · q̇) and scalar forces (nu), MuJoCo's `actuator_length`,
    /// `actuator_velocity`, `actuator_force`.
    pub actuator_length: Vec<f64>,
    pub actuator_velocity: Vec<f64>,
    pub actuator_force: Vec<f64>,
    /// Gravity compensation forces of the bodies with `gravcomp` (nv), MuJoCo's `qfrc_gravcomp`; part of
    /// `qfrc_passive` (or of `qfrc_actuator` on joints with `actuatorgravcomp`).
    pub qfrc_gravcomp: Vec<f64>,

    /// Body frames in the world (per body).
    pub xpos: Vec<Vector3<f64>>,
    pub xmat: Vec<Matrix3<f64>>,
    /// Body centre of mass in the world (per body).
    pub xipos: Vec<Vector3<f64>>,
    /// Joint anchor and axis in the world (per joint).
    pub xanchor: Vec<Vector3<f64>>,
    pub xaxis: Vec<Vector3<f64>>,
    /// Geom and site frames in the world.
    pub geom_xpos: Vec<Vector3<f64>>,
    pub geom_xmat: Vec<Matrix3<f64>>,
    pub site_xpos: Vec<Vector3<f64>>,
    pub site_xmat: Vec<Matrix3<f64>>,

    /// Motion subspace of each DoF: the spatial velocity of its body per unit q̇ (world frame, about the origin).
    pub cdof: Vec<Motion>,
    /// Its time derivative at the current velocity, ḋ = v ×ₘ cdof.
    pub cdof_dot: Vec<Motion>,
    /// Spatial inertia (world frame, about the origin) of each body with DoFs, the bodies welded to it included.
    pub cinert: Vec<Inertia>,
    /// Composite inertia of each body's subtree (CRBA).
    pub crb: Vec<Inertia>,
    /// Spatial velocity of each body.
    pub cvel: Vec<Motion>,
    /// Velocity-product spatial acceleration of each body (q̈ = 0, no gravity): what J̇q̇ is made of.
    pub cacc_vp: Vec<Motion>,
    /// RNEA scratch: spatial accelerations and forces per body.
    pub(crate) rnea_acc: Vec<Motion>,
    pub(crate) rnea_frc: Vec<Force>,

    /// Joint-space mass matrix M(q), packed along the DoF paths like `qld` (only the entries the tree can make
    /// non-zero); [`Data::mass_matrix`] expands it to a dense matrix.
    pub qm: Vec<f64>,
    /// Sparse LᵀDL factor of M, packed along the DoF paths (see factor.rs): valid from `step1` to the next one.
    pub qld: Vec<f64>,
    /// Packed factor of M + h·diag(damping), the implicit-damping Euler step's matrix (MuJoCo's `qH`).
    pub qh: Vec<f64>,

    /// Set by the first step whose acceleration is NaN, infinite or beyond [`super::MAX_QACC`].
    pub instability: Option<super::Instability>,
    /// Constraint rows of the current state: equality, joint-limit and tendon-limit rows.
    pub efc: ConstraintRows,
    /// The contacts of the current state and the collision driver's scratch (empty when the model cannot
    /// collide).
    pub collisions: crate::collision::driver::Collisions,
    /// Scratch of the primal Newton solver (sized for models with an elliptic cone; empty otherwise).
    pub newton: super::newton::NewtonScratch,
    /// Tendon lengths (m) and velocities (m/s) after the position / velocity stages (MuJoCo's `ten_length`,
    /// `ten_velocity`), and their moment-arm rows ∂L/∂q, ntendon × nv row-major (MuJoCo's dense `ten_J`).
    pub ten_length: Vec<f64>,
    pub ten_velocity: Vec<f64>,
    pub ten_moment: Vec<f64>,
    /// Site Jacobian scratch of the spatial tendons (3 × nv each).
    pub(crate) tendon_jac: [Vec<f64>; 3],

    /// Last DoF of each body's kinematic chain (its own last DoF, else its nearest ancestor's): where a
    /// Jacobian's DoF walk starts.
    pub body_last_dof: Vec<Option<usize>>,
    /// Bodies that some joint moves, in tree order; the rest keep the poses placed when this `Data` was made.
    pub moving: Vec<usize>,
    /// Moving bodies with DoFs of their own (the others are welded to an ancestor that has DoFs).
    pub dof_bodies: Vec<usize>,
    /// For a moving body: the body with DoFs it moves with (itself if it has DoFs); 0 for a static body.
    pub owner: Vec<usize>,
    /// For a body with DoFs: the owner of its parent (the next body with DoFs towards the root), 0 at a root.
    pub owner_parent: Vec<usize>,
    /// Each DoF's path to the root: the sparsity pattern of M, its factor and the Jacobians.
    pub paths: DofPaths,
    /// Constant local rotation matrices, converted once from the model's quaternions.
    pub local: LocalFrames,
    /// Joint damping per DoF, and whether any is non-zero (then Euler treats damping implicitly).
    pub dof_damping: Vec<f64>,
    pub has_damping: bool,
    /// Moving bodies with a non-zero `gravcomp`, and whether some joint takes its gravity compensation as an
    /// actuator force.
    pub gravcomp_bodies: Vec<usize>,
    pub has_actgravcomp: bool,
    /// Free joints whose body has no children (MuJoCo's `mj_isFreeBody`): `implicitfast` solves their 6×6
    /// block with the gyroscopic derivative ([`super::integrate::implicit_fast`]).
    pub standalone_free: Vec<usize>,
    /// Sensor values (MuJoCo's `sensordata`, `nsensordata` long; see [`super::sensor`]).
    pub sensordata: Vec<f64>,
    /// Per body, from [`super::sensor::rne_post_constraint`] (computed by the acceleration-stage sensors when a
    /// force or torque sensor needs them, else on request): the external wrench of contacts, connect/weld
    /// constraints and spatial tendons in MuJoCo's layout (`cfrc_ext`: torque about the subtree centre of mass of
    /// the body's root, then force, world axes), the wrench the body's subtree receives from its parent
    /// (`cfrc_int`, about the world origin), the body's acceleration with gravity as an upward acceleration of the
    /// world (`cacc`, about the world origin) and each subtree's centre of mass (`subtree_com`).
    pub cfrc_ext: Vec<[f64; 6]>,
    pub cfrc_int: Vec<Force>,
    pub cacc: Vec<Motion>,
    pub subtree_com: Vec<Vector3<f64>>,
    /// Per body, from [`super::sensor::subtree_velocity`] (computed by the velocity-stage sensors that need them):
    /// the velocity of its subtree's centre of mass and the subtree's angular momentum about it (MuJoCo's
    /// `subtree_linvel`, `subtree_angmom`).
    pub subtree_linvel: Vec<Vector3<f64>>,
    pub subtree_angmom: Vec<Vector3<f64>>,
    pub(crate) body_vel: Vec<Motion>,
    pub(crate) cfrc_ext_o: Vec<Force>,
    pub(crate) subtree_mass: Vec<f64>,
    pub(crate) ten_force: Vec<f64>,
    /// The top-level ancestor of each body (a child of the world; the world for itself), MuJoCo's `body_rootid`.
    pub body_root: Vec<usize>,
    /// Scratch vectors (nv) for solves and integrators.
    pub(crate) scratch: [Vec<f64>; 2],
    pub(crate) rk4: super::integrate::Rk4Scratch,
}

/// Each body's top-level ancestor, in one pass (a parent precedes its children).
fn body_roots(model: &Model) -> Vec<usize> {
    let mut root = vec![0; model.bodies.len()];
    for b in 1..model.bodies.len() {
        let p = model.bodies[b].parent;
        root[b] = if p == 0 { b } else { root[p] };
    }
    root
}

impl Data {
    /// Buffers for `model`, at qpos0 and at rest, with the static bodies placed: allocates and copies the
    /// model's [`TreeConstants`] (computed by [`Model::finish`]). A model edited after it was finished so that
    /// its constants no longer fit (a site or body added) gets them computed here; debug builds check that a
    /// model's constants are those of its current tree (else call [`Model::finish`] again after editing it).
    pub fn new(model: &Model) -> Self {
        if model.tree.fits(model) {
            debug_assert!(
                model.tree == TreeConstants::compute(model),
                "model '{}' was edited after Model::finish: call finish() again",
                model.name
            );
            Data::with_tree(model, &model.tree)
        } else {
            Data::with_tree(model, &TreeConstants::compute(model))
        }
    }

    /// Buffers for `model` holding copies of `tree`, the bodies and joints at `tree.rest` (left at the origin
    /// when `tree` has no rest poses yet, as while [`TreeConstants::compute`] places them).
    pub(crate) fn with_tree(model: &Model, tree: &TreeConstants) -> Self {
        let (nq, nv, nu, nb) = (model.nq, model.nv, model.nu(), model.bodies.len());
        let nj = model.joints.len();
        let mut data = Data {
            time: 0.0,
            qpos: model.qpos0(),
            qvel: vec![0.0; nv],
            qacc: vec![0.0; nv],
            ctrl: vec![0.0; nu],
            qfrc_applied: vec![0.0; nv],
            qfrc_actuator: vec![0.0; nv],
            qfrc_passive: vec![0.0; nv],
            qfrc_bias: vec![0.0; nv],
            qfrc_smooth: vec![0.0; nv],
            qacc_smooth: vec![0.0; nv],
            qfrc_constraint: vec![0.0; nv],
            actuator_length: vec![0.0; nu],
            actuator_velocity: vec![0.0; nu],
            actuator_force: vec![0.0; nu],
            qfrc_gravcomp: vec![0.0; nv],
            xpos: vec![Vector3::zeros(); nb],
            xmat: vec![Matrix3::identity(); nb],
            xipos: vec![Vector3::zeros(); nb],
            xanchor: vec![Vector3::zeros(); nj],
            xaxis: vec![Vector3::zeros(); nj],
            geom_xpos: vec![Vector3::zeros(); model.geoms.len()],
            geom_xmat: vec![Matrix3::identity(); model.geoms.len()],
            site_xpos: vec![Vector3::zeros(); model.sites.len()],
            site_xmat: vec![Matrix3::identity(); model.sites.len()],
            cdof: vec![Motion::ZERO; nv],
            cdof_dot: vec![Motion::ZERO; nv],
            cinert: vec![Inertia::ZERO; nb],
            crb: vec![Inertia::ZERO; nb],
            cvel: vec![Motion::ZERO; nb],
            cacc_vp: vec![Motion::ZERO; nb],
            rnea_acc: vec![Motion::ZERO; nb],
            rnea_frc: vec![Force::ZERO; nb],
            qm: vec![0.0; tree.paths.packed_len()],
            qld: vec![0.0; tree.paths.packed_len()],
            qh: vec![0.0; tree.paths.packed_len()],
            instability: None,
            efc: ConstraintRows::new(model),
            newton: if crate::collision::driver::can_collide(model) {
                super::newton::NewtonScratch::new(nv, ConstraintRows::capacity(model))
            } else {
                Default::default()
            },
            collisions: crate::collision::driver::Collisions::new(
                model,
                crate::collision::driver::contact_capacity(model),
            ),
            ten_length: vec![0.0; model.tendons.len()],
            ten_velocity: vec![0.0; model.tendons.len()],
            ten_moment: vec![0.0; model.tendons.len() * nv],
            tendon_jac: if model.tendons.iter().any(|t| !t.sites.is_empty()) {
                [vec![0.0; 3 * nv], vec![0.0; 3 * nv], vec![0.0; 3 * nv]]
            } else {
                [Vec::new(), Vec::new(), Vec::new()]
            },
            body_last_dof: tree.body_last_dof.clone(),
            moving: tree.moving.clone(),
            dof_bodies: tree.dof_bodies.clone(),
            owner: tree.owner.clone(),
            owner_parent: tree.owner_parent.clone(),
            paths: tree.paths.clone(),
            local: tree.local.clone(),
            dof_damping: tree.dof_damping.clone(),
            has_damping: tree.has_damping,
            gravcomp_bodies: tree.gravcomp_bodies.clone(),
            has_actgravcomp: tree.has_actgravcomp,
            standalone_free: tree.standalone_free.clone(),
            sensordata: vec![0.0; model.nsensordata],
            cfrc_ext: vec![[0.0; 6]; nb],
            cfrc_int: vec![Force::ZERO; nb],
            cacc: vec![Motion::ZERO; nb],
            subtree_com: vec![Vector3::zeros(); nb],
            subtree_linvel: vec![Vector3::zeros(); nb],
            subtree_angmom: vec![Vector3::zeros(); nb],
            body_vel: vec![Motion::ZERO; nb],
            cfrc_ext_o: vec![Force::ZERO; nb],
            subtree_mass: vec![0.0; nb],
            ten_force: vec![0.0; model.tendons.len()],
            body_root: body_roots(model),
            scratch: [vec![0.0; nv], vec![0.0; nv]],
            rk4: super::integrate::Rk4Scratch::new(nq, nv),
        };
        let rest = &tree.rest;
        if rest.xpos.len() == nb && rest.xanchor.len() == nj {
            data.xpos.copy_from_slice(&rest.xpos);
            data.xmat.copy_from_slice(&rest.xmat);
            data.xipos.copy_from_slice(&rest.xipos);
            data.xanchor.copy_from_slice(&rest.xanchor);
            data.xaxis.copy_from_slice(&rest.xaxis);
        }
        data
    }

    /// Forget a recorded instability (after a reset of the state).
    pub fn clear_instability(&mut self) {
        self.instability = None;
    }

    /// Dense M(q), nv×nv row-major (needs [`super::crba`] at the current state).
    pub fn mass_matrix(&self, out: &mut [f64]) {
        let nv = self.qvel.len();
        out[..nv * nv].fill(0.0);
        for i in 0..nv {
            for (m, &j) in self.qm[self.paths.row(i)].iter().zip(self.paths.path(i)) {
                out[i * nv + j] = *m;
                out[j * nv + i] = *m;
            }
        }
    }

    /// M(i, j) from the packed `qm` (needs [`super::crba`] at the current state): the entry of the later DoF's row
    /// at the earlier DoF, found by a binary search of that row's path (DoFs decrease along a path), 0 when
    /// neither DoF is on the other's path. O(log depth), so a block of M costs no dense nv×nv matrix.
    pub fn mass_entry(&self, i: usize, j: usize) -> f64 {
        let (row, col) = if i >= j { (i, j) } else { (j, i) };
        match self.paths.path(row).binary_search_by(|d| col.cmp(d)) {
            Ok(m) => self.qm[self.paths.row(row).start + m],
            Err(_) => 0.0,
        }
    }

    /// Moment-arm row of tendon `t` (nv): ∂L_t/∂q, valid after the position stage.
    pub fn tendon_moment(&self, t: usize) -> &[f64] {
        let nv = self.qvel.len();
        &self.ten_moment[t * nv..(t + 1) * nv]
    }

    /// Kinetic energy ½ q̇ᵀ M q̇ (needs [`super::crba`] at the current state).
    pub fn kinetic_energy(&self) -> f64 {
        let v = &self.qvel;
        let mut twice = 0.0;
        for i in 0..v.len() {
            let row = &self.qm[self.paths.row(i)];
            twice += row[0] * v[i] * v[i];
            for (m, &j) in row.iter().zip(self.paths.path(i)).skip(1) {
                twice += 2.0 * m * v[i] * v[j];
            }
        }
        0.5 * twice
    }
}
