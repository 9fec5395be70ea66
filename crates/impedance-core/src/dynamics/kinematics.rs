//! Forward kinematics: world poses of bodies, joints, geoms and sites, plus each DoF's motion subspace and each
//! body's spatial inertia (MuJoCo's `mj_kinematics` + `mj_comPos`).

use super::Data;
use super::spatial::skew;
use super::spatial::{Inertia, Motion};
use crate::Model;
use crate::model::JointKind;
use nalgebra::{Matrix3, Vector3};

/// Forward kinematics at `data.qpos`: bodies, geoms and sites, motion subspaces and spatial inertias.
pub fn forward_kinematics(model: &Model, data: &mut Data) {
    body_kinematics(model, data);
    site_kinematics(model, data);
    geom_kinematics(model, data);
}

/// The part of forward kinematics the dynamics need (everything but geoms, which only drawing and contacts use).
///
/// Only bodies that some joint moves are visited: the others (world, torso, mounts) were placed once by
/// `static_kinematics` when the [`Data`] was made.
pub fn body_kinematics(model: &Model, data: &mut Data) {
    normalize_quaternions(model, &mut data.qpos);
    for k in 0..data.moving.len() {
        place_body(model, data, data.moving[k]);
    }
    com_pos(model, data);
}

/// Place every body, moving or not (done once per [`Data`]).
pub(crate) fn static_kinematics(model: &Model, data: &mut Data) {
    data.xpos[0].fill(0.0);
    data.xmat[0] = Matrix3::identity();
    data.xipos[0].fill(0.0);
    for b in 1..model.bodies.len() {
        place_body(model, data, b);
    }
}

/// Frame of body `b` from its parent's and its joints (Featherstone RBDA §4.1): placed relative to the parent,
/// then each joint in order — a hinge rotates the frame about its axis through the anchor, a slide translates
/// it along the axis. Rotations compose as matrices; a hinge about the body's z axis (the usual case, and every
/// Baxter joint) rotates two columns instead of multiplying a matrix.
///
/// A free joint sets the frame from qpos alone (position and quaternion in the world; the body is a child of the
/// world and its authored pose is only its `qpos0`); a ball joint rotates the frame by its quaternion about the
/// anchor (MuJoCo `engine_core_smooth.c` `mj_kinematics`).
#[inline]
fn place_body(model: &Model, data: &mut Data, b: usize) {
    let body = &model.bodies[b];
    if let Some(j) = body.joints.clone().next()
        && model.joints[j].kind == JointKind::Free
    {
        let a = model.joints[j].qpos_adr;
        let q = &data.qpos[a..a + 7];
        let xpos = Vector3::new(q[0], q[1], q[2]);
        let xmat = quat_to_mat(&[q[3], q[4], q[5], q[6]]);
        data.xanchor[j] = xpos;
        data.xaxis[j] = Vector3::z();
        data.xpos[b] = xpos;
        data.xmat[b] = xmat;
        data.xipos[b] = xpos + xmat * body.inertial.com_body;
        return;
    }
    let p = body.parent;
    let mut xpos = data.xpos[p] + data.xmat[p] * body.pos_parent;
    let mut xmat = if data.local.body_rotated[b] {
        data.xmat[p] * data.local.body_mat[b]
    } else {
        data.xmat[p]
    };
    for j in body.joints.clone() {
        let jnt = &model.joints[j];
        let offset = data.local.joint_offset[j];
        let z_axis = data.local.joint_z_axis[j];
        let xanchor = if offset { xpos + xmat * jnt.pos_body } else { xpos };
        let xaxis = if z_axis {
            xmat.column(2).clone_owned()
        } else {
            xmat * jnt.axis_body
        };
        let a = jnt.qpos_adr;
        let dq = data.qpos[a] - jnt.qpos_ref;
        match jnt.kind {
            JointKind::Hinge => {
                rotate_about_local_axis(&mut xmat, &jnt.axis_body, z_axis, dq);
                if offset {
                    // keep the anchor fixed: the frame rotates about the axis through it
                    xpos = xanchor - xmat * jnt.pos_body;
                }
            }
            JointKind::Slide => xpos += xaxis * dq,
            JointKind::Ball => {
                let q = &data.qpos[a..a + 4];
                xmat *= quat_to_mat(&[q[0], q[1], q[2], q[3]]);
                xpos = xanchor - xmat * jnt.pos_body;
            }
            // a free joint is its body's only joint, handled above
            JointKind::Free => {}
        }
        data.xanchor[j] = xanchor;
        data.xaxis[j] = xaxis;
    }
    data.xpos[b] = xpos;
    data.xmat[b] = xmat;
    data.xipos[b] = xpos + xmat * body.inertial.com_body;
}

/// Rotation matrix of a unit quaternion (w, x, y, z) (MuJoCo's `mju_quat2Mat`).
#[inline]
pub fn quat_to_mat(q: &[f64; 4]) -> Matrix3<f64> {
    let [w, x, y, z] = *q;
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let (xy, zw, xz, yw, yz, xw) = (x * y, z * w, x * z, y * w, y * z, x * w);
    Matrix3::new(
        ww + xx - yy - zz,
        2.0 * (xy - zw),
        2.0 * (xz + yw),
        2.0 * (xy + zw),
        ww - xx + yy - zz,
        2.0 * (yz - xw),
        2.0 * (xz - yw),
        2.0 * (yz + xw),
        ww - xx - yy + zz,
    )
}

/// Normalise every ball and free joint's quaternion in `qpos` in place; a vanishing one becomes the identity
/// (MuJoCo's `mj_normalizeQuat`, which `mj_kinematics` calls first).
pub fn normalize_quaternions(model: &Model, qpos: &mut [f64]) {
    for jnt in &model.joints {
        let a = match jnt.kind {
            JointKind::Ball => jnt.qpos_adr,
            JointKind::Free => jnt.qpos_adr + 3,
            JointKind::Hinge | JointKind::Slide => continue,
        };
        normalize4(&mut qpos[a..a + 4]);
    }
}

/// `q ← q / |q|`, or the identity when |q| < 1e-15 (MuJoCo's `mju_normalize4`).
#[inline]
pub fn normalize4(q: &mut [f64]) {
    let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if norm < 1e-15 {
        q.copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
    } else if (norm - 1.0).abs() > 1e-15 {
        for x in q.iter_mut() {
            *x /= norm;
        }
    }
}

/// `xmat ← xmat · R(axis, angle)` with R from Rodrigues' formula, R = c I + s [a]× + (1 − c) a aᵀ.
#[inline]
fn rotate_about_local_axis(xmat: &mut Matrix3<f64>, axis: &Vector3<f64>, z_axis: bool, angle: f64) {
    let (s, c) = angle.sin_cos();
    if z_axis {
        let (c0, c1) = (xmat.column(0).clone_owned(), xmat.column(1).clone_owned());
        xmat.set_column(0, &(c0 * c + c1 * s));
        xmat.set_column(1, &(c1 * c - c0 * s));
    } else {
        let r = Matrix3::identity() * c + skew(axis) * s + axis * axis.transpose() * (1.0 - c);
        *xmat *= r;
    }
}

/// Site frames in the world, from their bodies' frames (a site not rotated in its body copies the body's axes).
pub fn site_kinematics(model: &Model, data: &mut Data) {
    for (s, site) in model.sites.iter().enumerate() {
        let b = site.body;
        data.site_xpos[s] = data.xpos[b] + data.xmat[b] * site.pos_body;
        data.site_xmat[s] = if data.local.site_rotated[s] {
            data.xmat[b] * data.local.site_mat[s]
        } else {
            data.xmat[b]
        };
    }
}

/// Geom frames in the world, from their bodies' frames (for drawing; the step does not need them).
pub fn geom_kinematics(model: &Model, data: &mut Data) {
    for (g, geom) in model.geoms.iter().enumerate() {
        let b = geom.body;
        data.geom_xpos[g] = data.xpos[b] + data.xmat[b] * geom.pos_body;
        data.geom_xmat[g] = if data.local.geom_rotated[g] {
            data.xmat[b] * data.local.geom_mat[g]
        } else {
            data.xmat[b]
        };
    }
}

/// Motion subspaces and spatial inertias in the world frame (MuJoCo's `mj_comPos`, here about the world origin).
///
/// A hinge with world axis a through anchor r has cdof = (a, r × a); a slide along a has cdof = (0, a).
/// Bodies welded to their parent (no joints) move with it, so their mass properties were lumped once into the
/// nearest body that has DoFs ([`crate::model::LumpedInertial`]): only bodies with DoFs get an inertia here, and
/// the recursions of CRBA and RNEA visit only them.
///
/// A ball joint's three DoFs rotate about the body's own axes (the columns of its final `xmat`) through the
/// anchor; a free joint's first three translate along the world axes and its last three rotate about the body's
/// axes through its origin (MuJoCo `mj_comPos`).
fn com_pos(model: &Model, data: &mut Data) {
    for (j, jnt) in model.joints.iter().enumerate() {
        let (a, r, d) = (data.xaxis[j], data.xanchor[j], jnt.dof);
        match jnt.kind {
            JointKind::Hinge => data.cdof[d] = Motion::new(a, r.cross(&a)),
            JointKind::Slide => data.cdof[d] = Motion::new(Vector3::zeros(), a),
            JointKind::Ball | JointKind::Free => {
                let rot = if jnt.kind == JointKind::Free {
                    for k in 0..3 {
                        let mut e = Vector3::zeros();
                        e[k] = 1.0;
                        data.cdof[d + k] = Motion::new(Vector3::zeros(), e);
                    }
                    d + 3
                } else {
                    d
                };
                let xmat = data.xmat[jnt.body];
                for k in 0..3 {
                    let axis = xmat.column(k).clone_owned();
                    data.cdof[rot + k] = Motion::new(axis, r.cross(&axis));
                }
            }
        }
    }
    for k in 0..data.dof_bodies.len() {
        let b = data.dof_bodies[k];
        let lumped = &data.local.lumped[b];
        let r = &data.xmat[b];
        let com_world = data.xpos[b] + r * lumped.com_body;
        let i_com = r * lumped.inertia_com_body * r.transpose();
        data.cinert[b] = Inertia::from_body(lumped.mass_kg, &com_world, &i_com);
    }
}
