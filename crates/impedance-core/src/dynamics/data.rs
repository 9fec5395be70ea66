//! Preallocated per-simulation buffers (Pinocchio's `Data`, MuJoCo's `mjData`). Everything a step writes lives
//! here, sized once from the [`Model`]; no step allocates.

use super::constraint::LimitRows;
use super::spatial::{Force, Inertia, Motion};
use crate::Model;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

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
    pub limits: LimitRows,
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
    /// Scratch vectors (nv) for solves and integrators.
    pub(crate) scratch: [Vec<f64>; 2],
    pub(crate) rk4: super::integrate::Rk4Scratch,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let (nq, nv, nu, nb) = (model.nq, model.nv, model.nu(), model.bodies.len());
        let nj = model.joints.len();
        let mut body_last_dof = vec![None; nb];
        for b in 1..nb {
            let own = model.bodies[b]
                .joints
                .clone()
                .filter_map(|j| model.joints.get(j).map(|jt| jt.dofs().end - 1))
                .max();
            body_last_dof[b] = own.or(body_last_dof[model.bodies[b].parent]);
        }
        let topo = Topology::new(model, &body_last_dof);
        let mut dof_damping = vec![0.0; nv];
        for jnt in &model.joints {
            dof_damping[jnt.dofs()].fill(jnt.damping);
        }
        let has_damping = dof_damping.iter().any(|&d| d > 0.0);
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
            qm: vec![0.0; topo.paths.packed_len()],
            qld: vec![0.0; topo.paths.packed_len()],
            qh: vec![0.0; topo.paths.packed_len()],
            instability: None,
            limits: LimitRows::new(model),
            ten_length: vec![0.0; model.tendons.len()],
            ten_velocity: vec![0.0; model.tendons.len()],
            ten_moment: vec![0.0; model.tendons.len() * nv],
            tendon_jac: if model.tendons.iter().any(|t| !t.sites.is_empty()) {
                [vec![0.0; 3 * nv], vec![0.0; 3 * nv], vec![0.0; 3 * nv]]
            } else {
                [Vec::new(), Vec::new(), Vec::new()]
            },
            body_last_dof: body_last_dof.clone(),
            moving: topo.moving,
            dof_bodies: topo.dof_bodies,
            owner: topo.owner,
            owner_parent: topo.owner_parent,
            paths: topo.paths,
            local: LocalFrames::new(model),
            dof_damping,
            has_damping,
            gravcomp_bodies: (1..nb)
                .filter(|&b| {
                    let body = &model.bodies[b];
                    body_last_dof[b].is_some() && body.gravcomp != 0.0 && body.inertial.mass_kg != 0.0
                })
                .collect(),
            has_actgravcomp: model.joints.iter().any(|j| j.actgravcomp),
            standalone_free: model
                .joints
                .iter()
                .enumerate()
                .filter(|(_, j)| {
                    j.kind == crate::model::JointKind::Free && !model.bodies.iter().any(|c| c.parent == j.body)
                })
                .map(|(i, _)| i)
                .collect(),
            scratch: [vec![0.0; nv], vec![0.0; nv]],
            rk4: super::integrate::Rk4Scratch::new(nq, nv),
        };
        super::kinematics::static_kinematics(model, &mut data);
        data.local.lumped = LumpedInertial::lump_welded(model, &data);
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

/// Constants of the model's local frames, converted once from its quaternions.
#[derive(Debug, Clone)]
pub struct LocalFrames {
    /// Body frame orientation in its parent, and whether it differs from the identity.
    pub body_mat: Vec<Matrix3<f64>>,
    pub body_rotated: Vec<bool>,
    /// Inertia about the centre of mass in body axes, R_i diag(I) R_iᵀ.
    pub body_inertia: Vec<Matrix3<f64>>,
    pub geom_mat: Vec<Matrix3<f64>>,
    pub site_mat: Vec<Matrix3<f64>>,
    /// Whether a geom's or site's orientation in its body differs from the identity (else its axes are the body's).
    pub geom_rotated: Vec<bool>,
    pub site_rotated: Vec<bool>,
    /// Mass properties of each body with DoFs together with the bodies welded to it, in its own frame.
    pub lumped: Vec<LumpedInertial>,
    /// Whether a joint's anchor is off the body origin, and whether its axis is the body's z axis.
    pub joint_offset: Vec<bool>,
    pub joint_z_axis: Vec<bool>,
}

impl LocalFrames {
    fn new(model: &Model) -> Self {
        let mat = |q: &UnitQuaternion<f64>| *q.to_rotation_matrix().matrix();
        Self {
            body_mat: model.bodies.iter().map(|b| mat(&b.quat_parent)).collect(),
            body_rotated: model
                .bodies
                .iter()
                .map(|b| b.quat_parent != UnitQuaternion::identity())
                .collect(),
            body_inertia: model
                .bodies
                .iter()
                .map(|b| {
                    let r = mat(&b.inertial.principal_quat_body);
                    r * Matrix3::from_diagonal(&b.inertial.principal_inertia_kg_m2) * r.transpose()
                })
                .collect(),
            geom_mat: model.geoms.iter().map(|g| mat(&g.quat_body)).collect(),
            site_mat: model.sites.iter().map(|s| mat(&s.quat_body)).collect(),
            geom_rotated: model
                .geoms
                .iter()
                .map(|g| g.quat_body != UnitQuaternion::identity())
                .collect(),
            site_rotated: model
                .sites
                .iter()
                .map(|s| s.quat_body != UnitQuaternion::identity())
                .collect(),
            lumped: Vec::new(),
            joint_offset: model.joints.iter().map(|j| j.pos_body != Vector3::zeros()).collect(),
            joint_z_axis: model.joints.iter().map(|j| j.axis_body == Vector3::z()).collect(),
        }
    }
}

/// Which bodies move and how DoFs chain, derived once from the model.
struct Topology {
    moving: Vec<usize>,
    dof_bodies: Vec<usize>,
    owner: Vec<usize>,
    owner_parent: Vec<usize>,
    paths: DofPaths,
}

/// DoF i's path to the root, i first, as one flat list: `path(i)` = i, parent(i), …, its root DoF.
#[derive(Debug, Clone)]
pub struct DofPaths {
    path: Vec<usize>,
    adr: Vec<usize>,
}

impl DofPaths {
    /// Number of DoFs.
    #[inline]
    pub fn nv(&self) -> usize {
        self.adr.len() - 1
    }

    #[inline]
    pub fn path(&self, i: usize) -> &[usize] {
        &self.path[self.adr[i]..self.adr[i + 1]]
    }

    /// Where row i of a packed factor lives (one entry per DoF of `path(i)`).
    #[inline]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.adr[i]..self.adr[i + 1]
    }

    /// Length of a packed factor.
    pub fn packed_len(&self) -> usize {
        self.path.len()
    }
}

impl Topology {
    fn new(model: &Model, body_last_dof: &[Option<usize>]) -> Self {
        let nb = model.bodies.len();
        let moving: Vec<usize> = (1..nb).filter(|&b| body_last_dof[b].is_some()).collect();
        let has_dofs = |b: usize| !model.bodies[b].joints.is_empty();
        let mut owner = vec![0; nb];
        let mut owner_parent = vec![0; nb];
        for &b in &moving {
            let p = model.bodies[b].parent;
            owner[b] = if has_dofs(b) { b } else { owner[p] };
            if has_dofs(b) {
                owner_parent[b] = owner[p];
            }
        }
        let mut dof_path = Vec::new();
        let mut dof_path_adr = vec![0];
        for i in 0..model.nv {
            let mut d = Some(i);
            while let Some(dd) = d {
                dof_path.push(dd);
                d = model.dof_parent[dd];
            }
            dof_path_adr.push(dof_path.len());
        }
        Self {
            dof_bodies: moving.iter().copied().filter(|&b| has_dofs(b)).collect(),
            moving,
            owner,
            owner_parent,
            paths: DofPaths {
                path: dof_path,
                adr: dof_path_adr,
            },
        }
    }
}

/// Mass, centre of mass and inertia about it, in a body's frame, of a body and everything welded to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedInertial {
    pub mass_kg: f64,
    pub com_body: Vector3<f64>,
    pub inertia_com_body: Matrix3<f64>,
}

impl LumpedInertial {
    /// Lump every moving body into its owner, using the relative poses of a placed `data` (they are constant:
    /// welded bodies do not move relative to their owner).
    fn lump_welded(model: &Model, data: &Data) -> Vec<LumpedInertial> {
        let nb = model.bodies.len();
        let zero = LumpedInertial {
            mass_kg: 0.0,
            com_body: Vector3::zeros(),
            inertia_com_body: Matrix3::zeros(),
        };
        let mut lumped = vec![zero; nb];
        // members of each owner, in its frame: (mass, centre, inertia about that centre)
        let member = |o: usize, b: usize| {
            let (ro, po) = (&data.xmat[o], &data.xpos[o]);
            let r_ob = ro.transpose() * data.xmat[b];
            let inertial = &model.bodies[b].inertial;
            let c = ro.transpose() * (data.xipos[b] - po);
            (
                inertial.mass_kg,
                c,
                r_ob * data.local.body_inertia[b] * r_ob.transpose(),
            )
        };
        for &o in &data.dof_bodies {
            let members: Vec<usize> = data.moving.iter().copied().filter(|&b| data.owner[b] == o).collect();
            let mass: f64 = members.iter().map(|&b| model.bodies[b].inertial.mass_kg).sum();
            let mut com = Vector3::zeros();
            if mass > 0.0 {
                for &b in &members {
                    let (m, c, _) = member(o, b);
                    com += c * m;
                }
                com /= mass;
            }
            let mut inertia = Matrix3::zeros();
            for &b in &members {
                let (m, c, i) = member(o, b);
                let d = c - com;
                inertia += i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
            }
            lumped[o] = LumpedInertial {
                mass_kg: mass,
                com_body: com,
                inertia_com_body: inertia,
            };
        }
        lumped
    }
}
