//! The one step that finishes a [`Model`]: [`Model::finish`] computes every constant derived from the
//! kinematic tree — the DoF chains (`dof_parent`, `dof_body`), the [`TreeConstants`] every [`Data`] copies
//! (body chains, moving bodies and their owners, the DoF paths that are M's sparsity pattern, constant local
//! rotations, welded bodies' lumped inertials, joint damping, gravity compensation, free bodies, the rest poses
//! at qpos0), and then the constants that need dynamics ([`crate::dynamics::set_constants`]: `dof_invweight0`,
//! `body_invweight0`, tendon `length0` / `invweight0` and default spring lengths). The MJCF compiler calls it
//! once at the end; so does any other code that builds a `Model`, and code that edits one (adds a site, changes
//! a joint's damping) calls it again — it is idempotent. [`Data::new`] then only allocates and copies.

use crate::Model;
use crate::dynamics::Data;
use crate::model::JointKind;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Constants of a model's tree that every [`Data`] holds a copy of (the same names as [`Data`]'s fields).
/// Computed by [`Model::finish`]; the default (empty) one is what a `Model` has before it is finished.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TreeConstants {
    /// Last DoF of each body's kinematic chain (its own last DoF, else its nearest ancestor's).
    pub body_last_dof: Vec<Option<usize>>,
    /// Bodies that some joint moves, in tree order.
    pub moving: Vec<usize>,
    /// Moving bodies with DoFs of their own.
    pub dof_bodies: Vec<usize>,
    /// For a moving body: the body with DoFs it moves with (itself if it has DoFs); 0 for a static body.
    pub owner: Vec<usize>,
    /// For a body with DoFs: the owner of its parent, 0 at a root.
    pub owner_parent: Vec<usize>,
    /// Each DoF's path to the root: the sparsity pattern of M, its factor and the Jacobians.
    pub paths: DofPaths,
    /// Constant local rotation matrices and the welded bodies' lumped inertials.
    pub local: LocalFrames,
    /// Joint damping per DoF, and whether any is non-zero.
    pub dof_damping: Vec<f64>,
    pub has_damping: bool,
    /// Moving bodies with a non-zero `gravcomp` (and mass), and whether some joint takes its gravity
    /// compensation as an actuator force.
    pub gravcomp_bodies: Vec<usize>,
    pub has_actgravcomp: bool,
    /// Free joints whose body has no children (MuJoCo's `mj_isFreeBody`).
    pub standalone_free: Vec<usize>,
    /// Every body and joint placed at qpos0 (the static bodies keep these poses in every [`Data`]).
    pub rest: RestPoses,
}

/// Poses of every body (frame and centre of mass) and joint (anchor and axis) in the world at qpos0.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RestPoses {
    pub xpos: Vec<Vector3<f64>>,
    pub xmat: Vec<Matrix3<f64>>,
    pub xipos: Vec<Vector3<f64>>,
    pub xanchor: Vec<Vector3<f64>>,
    pub xaxis: Vec<Vector3<f64>>,
}

impl Model {
    /// Compute every constant derived from the tree (see the module doc), in this order: the DoF chains, the
    /// [`TreeConstants`] (the lumped inertials from the rest poses), then [`crate::dynamics::set_constants`].
    /// Idempotent: call it again after editing the model.
    pub fn finish(&mut self) {
        let (dof_parent, dof_body) = dof_chains(self);
        self.dof_parent = dof_parent;
        self.dof_body = dof_body;
        self.tree = TreeConstants::compute(self);
        crate::dynamics::set_constants(self);
    }
}

/// Most entries (f64) any one of a [`Data`]'s dense or tree-packed arrays may hold: 2²³ = 8,388,608, 64 MiB per
/// array. The mass matrix, its factor and the implicit step's matrix are each packed along the DoF paths (nM
/// entries, [`DofPaths::packed_len`]), so a wide tree of independent bodies stays small (nM = nv) while a chain
/// of depth d holds d(d+1)/2; the constraint rows are dense (rows × nv Jacobians, rows × rows solver matrices),
/// and so are the tendons' moment arms (ntendon × nv). With about eight such arrays a [`Data`] stays under about
/// half a GiB at the limit; models beyond it are refused by the loader ([`check_dense_sizes`]).
pub const MAX_DENSE_ENTRIES: usize = 1 << 23;

/// The sizes of a model's dense and tree-packed per-[`Data`] arrays, computed from the bodies, joints, tendons
/// and equalities alone (before [`Model::finish`]) in O(bodies + joints + tendons + equalities).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DenseSizes {
    /// MuJoCo's `nM`: entries of the packed mass matrix, Σ over DoFs of the length of the DoF's path to the root.
    pub nm: usize,
    /// Most constraint rows ([`crate::dynamics::ConstraintRows::capacity`]).
    pub rows: usize,
    pub nv: usize,
    pub ntendon: usize,
}

impl DenseSizes {
    /// Compute them for `model`: each body's DoF depth is its parent's plus its own DoFs (bodies come after
    /// their parents), and its k-th DoF's path has (parent's depth + k) entries.
    pub fn of(model: &Model) -> Self {
        let nb = model.bodies.len();
        let mut depth = vec![0usize; nb];
        let mut nm = 0usize;
        for b in 1..nb {
            let body = &model.bodies[b];
            let own: usize = model
                .joints
                .get(body.joints.clone())
                .map_or(0, |js| js.iter().map(|j| j.kind.nv()).sum());
            let base = depth.get(body.parent).copied().unwrap_or(0);
            // Σ_{k=1..own} (base + k)
            nm = nm.saturating_add(own.saturating_mul(base).saturating_add(own * (own + 1) / 2));
            depth[b] = base + own;
        }
        crate::model::work::tick(nb);
        DenseSizes {
            nm,
            rows: crate::dynamics::ConstraintRows::capacity(model),
            nv: model.nv,
            ntendon: model.tendons.len(),
        }
    }
}

/// Refuse a model whose [`Data`] would need an array of more than [`MAX_DENSE_ENTRIES`] entries, naming the
/// quantity: `nM` (the packed mass matrix), constraint rows × nv, rows × rows, or ntendon × nv. The message says
/// which, its size and the limit.
pub fn check_dense_sizes(model: &Model) -> Result<(), String> {
    let s = DenseSizes::of(model);
    let max = MAX_DENSE_ENTRIES;
    let too = |what: String, value: usize| {
        format!(
            "{what} = {value} exceeds this engine's limit of {max} entries per array (64 MiB): the model is too \
             large (nv = {}, {} bodies)",
            s.nv,
            model.bodies.len()
        )
    };
    if s.nm > max {
        return Err(too(
            "nM (the mass matrix's entries along the DoF paths, Σ over DoFs of their depth)".into(),
            s.nm,
        ));
    }
    let rows_nv = s.rows.saturating_mul(s.nv);
    if rows_nv > max {
        return Err(too(
            format!(
                "constraint rows × nv ({} limit/equality/friction rows × {} DoFs)",
                s.rows, s.nv
            ),
            rows_nv,
        ));
    }
    let rows_sq = s.rows.saturating_mul(s.rows);
    if rows_sq > max {
        return Err(too(format!("constraint rows² ({} rows)", s.rows), rows_sq));
    }
    let tendon_nv = s.ntendon.saturating_mul(s.nv);
    if tendon_nv > max {
        return Err(too(
            format!("ntendon × nv ({} tendons × {} DoFs)", s.ntendon, s.nv),
            tendon_nv,
        ));
    }
    Ok(())
}

/// Each DoF's parent DoF (the previous DoF of its body, else the last DoF of the nearest ancestor with DoFs;
/// MuJoCo's `dof_parentid`) and the body it moves.
fn dof_chains(model: &Model) -> (Vec<Option<usize>>, Vec<usize>) {
    let nv = model.nv;
    let mut dof_parent = vec![None; nv];
    let mut dof_body = vec![0; nv];
    let mut last_dof: Vec<Option<usize>> = vec![None; model.bodies.len()];
    for (i, body) in model.bodies.iter().enumerate() {
        let mut prev = if i == crate::model::WORLD {
            None
        } else {
            last_dof[body.parent]
        };
        for j in body.joints.clone() {
            for d in model.joints[j].dofs() {
                dof_parent[d] = prev;
                dof_body[d] = i;
                prev = Some(d);
            }
        }
        last_dof[i] = prev;
    }
    crate::model::work::tick(model.bodies.len() + nv);
    (dof_parent, dof_body)
}

impl TreeConstants {
    /// The constants of `model`'s tree as it is now (its `dof_parent` included).
    pub fn compute(model: &Model) -> TreeConstants {
        let (nv, nb) = (model.nv, model.bodies.len());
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
        let mut tree = TreeConstants {
            gravcomp_bodies: (1..nb)
                .filter(|&b| {
                    let body = &model.bodies[b];
                    body_last_dof[b].is_some() && body.gravcomp != 0.0 && body.inertial.mass_kg != 0.0
                })
                .collect(),
            body_last_dof,
            moving: topo.moving,
            dof_bodies: topo.dof_bodies,
            owner: topo.owner,
            owner_parent: topo.owner_parent,
            paths: topo.paths,
            local: LocalFrames::new(model),
            dof_damping,
            has_damping,
            has_actgravcomp: model.joints.iter().any(|j| j.actgravcomp),
            standalone_free: standalone_free(model),
            rest: RestPoses::default(),
        };
        // Place every body at qpos0 in a Data holding these constants, then lump the welded bodies from it.
        let mut data = Data::with_tree(model, &tree);
        crate::dynamics::static_kinematics(model, &mut data);
        tree.local.lumped = LumpedInertial::lump_welded(model, &data);
        tree.rest = RestPoses {
            xpos: data.xpos,
            xmat: data.xmat,
            xipos: data.xipos,
            xanchor: data.xanchor,
            xaxis: data.xaxis,
        };
        tree
    }

    /// Whether these constants are sized for `model` (a model edited after [`Model::finish`] — a site or body
    /// added — is not; [`Data::new`] then computes them itself).
    pub fn fits(&self, model: &Model) -> bool {
        let nb = model.bodies.len();
        self.body_last_dof.len() == nb
            && self.owner.len() == nb
            && self.rest.xpos.len() == nb
            && self.local.lumped.len() == nb
            && self.paths.adr.len() == model.nv + 1
            && self.dof_damping.len() == model.nv
            && self.local.joint_offset.len() == model.joints.len()
            && self.rest.xanchor.len() == model.joints.len()
            && self.local.geom_mat.len() == model.geoms.len()
            && self.local.site_mat.len() == model.sites.len()
    }
}

/// Free joints whose body has no children (MuJoCo's `mj_isFreeBody`), from one count of each body's children:
/// O(bodies + joints).
fn standalone_free(model: &Model) -> Vec<usize> {
    let mut has_children = vec![false; model.bodies.len()];
    for body in model.bodies.iter().skip(1) {
        if let Some(p) = has_children.get_mut(body.parent) {
            *p = true;
        }
    }
    crate::model::work::tick(model.bodies.len() + model.joints.len());
    model
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.kind == JointKind::Free && !has_children.get(j.body).copied().unwrap_or(false))
        .map(|(i, _)| i)
        .collect()
}

/// Constants of the model's local frames, converted once from its quaternions.
#[derive(Debug, Clone, Default, PartialEq)]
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
#[derive(Debug, Clone, Default, PartialEq)]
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

    /// Where each row of a packed factor starts (nv + 1 entries, the last the packed length): row i is
    /// `adr()[i]..adr()[i + 1]`.
    #[inline]
    pub fn adr(&self) -> &[usize] {
        &self.adr
    }

    /// Every DoF's path, concatenated (`flat()[adr()[i]..adr()[i + 1]]` is `path(i)`).
    #[inline]
    pub fn flat(&self) -> &[usize] {
        &self.path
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
        crate::model::work::tick(nb + dof_path.len());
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
    /// welded bodies do not move relative to their owner). The members are grouped by owner once: O(bodies).
    fn lump_welded(model: &Model, data: &Data) -> Vec<LumpedInertial> {
        let nb = model.bodies.len();
        let zero = LumpedInertial {
            mass_kg: 0.0,
            com_body: Vector3::zeros(),
            inertia_com_body: Matrix3::zeros(),
        };
        let mut lumped = vec![zero; nb];
        // the members of each owner (its moving bodies, itself first), grouped in one pass over the moving bodies
        let mut members_of: Vec<Vec<usize>> = vec![Vec::new(); nb];
        for &b in &data.moving {
            members_of[data.owner[b]].push(b);
        }
        crate::model::work::tick(nb + data.moving.len());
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
            let members = &members_of[o];
            let mass: f64 = members.iter().map(|&b| model.bodies[b].inertial.mass_kg).sum();
            let mut com = Vector3::zeros();
            if mass > 0.0 {
                for &b in members {
                    let (m, c, _) = member(o, b);
                    com += c * m;
                }
                com /= mass;
            }
            let mut inertia = Matrix3::zeros();
            for &b in members {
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
