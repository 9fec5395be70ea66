//! Forward kinematics: world poses of bodies, joints, geoms and sites, plus each DoF's motion subspace and each
//! body's spatial inertia (MuJoCo's `mj_kinematics` + `mj_comPos`).

use super::Data;
use super::spatial::{Inertia, Motion};
use crate::Model;
use crate::model::JointKind;
use nalgebra::{Unit, UnitQuaternion};

/// Forward kinematics at `data.qpos`: bodies, geoms and sites, motion subspaces and spatial inertias.
pub fn forward_kinematics(model: &Model, data: &mut Data) {
    body_kinematics(model, data);
    site_kinematics(model, data);
    geom_kinematics(model, data);
}

/// The part of forward kinematics the dynamics need (everything but geoms, which only drawing and contacts use).
///
/// Only bodies that some joint moves are visited: the others (world, torso, mounts) were placed once by
/// [`static_kinematics`] when the [`Data`] was made.
pub fn body_kinematics(model: &Model, data: &mut Data) {
    for k in 0..data.moving.len() {
        place_body(model, data, data.moving[k]);
    }
    com_pos(model, data);
}

/// Place every body, moving or not (done once per [`Data`]), and their spatial inertias.
pub(crate) fn static_kinematics(model: &Model, data: &mut Data) {
    data.xpos[0].fill(0.0);
    data.xquat[0] = UnitQuaternion::identity();
    data.xmat[0] = nalgebra::Matrix3::identity();
    data.xipos[0].fill(0.0);
    data.ximat[0] = nalgebra::Matrix3::identity();
    for b in 1..model.bodies.len() {
        place_body(model, data, b);
        set_inertia(model, data, b);
    }
}

/// Frame of body `b` from its parent's and its joints (Featherstone RBDA §4.1): placed relative to the parent,
/// then each joint in order — a hinge rotates the frame about its world axis through the anchor, a slide
/// translates it along the axis.
#[inline]
fn place_body(model: &Model, data: &mut Data, b: usize) {
    {
        let body = &model.bodies[b];
        let p = body.parent;
        let mut xpos = data.xpos[p] + data.xmat[p] * body.pos_parent;
        let mut xquat = data.xquat[p] * body.quat_parent;
        for j in body.joints.clone() {
            let jnt = &model.joints[j];
            let xanchor = xquat * jnt.pos_body + xpos;
            let xaxis = xquat * jnt.axis_body;
            let dq = data.qpos[jnt.qpos_adr] - jnt.qpos_ref;
            match jnt.kind {
                JointKind::Hinge => {
                    let local = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(jnt.axis_body), dq);
                    xquat *= local;
                    // keep the anchor fixed: the frame rotates about the axis through it
                    xpos = xanchor - xquat * jnt.pos_body;
                }
                JointKind::Slide => xpos += xaxis * dq,
            }
            data.xanchor[j] = xanchor;
            data.xaxis[j] = xaxis;
        }
        xquat.renormalize();
        let xmat = *xquat.to_rotation_matrix().matrix();
        data.xpos[b] = xpos;
        data.xquat[b] = xquat;
        data.xmat[b] = xmat;
        data.xipos[b] = xpos + xmat * body.inertial.com_body;
        data.ximat[b] = xmat * data.local.body_imat[b];
    }
}

/// Site frames in the world, from their bodies' frames.
pub fn site_kinematics(model: &Model, data: &mut Data) {
    for (s, site) in model.sites.iter().enumerate() {
        let b = site.body;
        data.site_xpos[s] = data.xpos[b] + data.xmat[b] * site.pos_body;
        data.site_xmat[s] = data.xmat[b] * data.local.site_mat[s];
    }
}

/// Geom frames in the world, from their bodies' frames (for drawing; the step does not need them).
pub fn geom_kinematics(model: &Model, data: &mut Data) {
    for (g, geom) in model.geoms.iter().enumerate() {
        let b = geom.body;
        data.geom_xpos[g] = data.xpos[b] + data.xmat[b] * geom.pos_body;
        data.geom_xmat[g] = data.xmat[b] * data.local.geom_mat[g];
    }
}

/// Motion subspaces and spatial inertias in the world frame (MuJoCo's `mj_comPos`, here about the world origin).
///
/// A hinge with world axis a through anchor r has cdof = (a, r × a); a slide along a has cdof = (0, a).
fn com_pos(model: &Model, data: &mut Data) {
    for (j, jnt) in model.joints.iter().enumerate() {
        let (a, r) = (data.xaxis[j], data.xanchor[j]);
        data.cdof[jnt.dof] = match jnt.kind {
            JointKind::Hinge => Motion::new(a, r.cross(&a)),
            JointKind::Slide => Motion::new(nalgebra::Vector3::zeros(), a),
        };
    }
    for k in 0..data.moving.len() {
        set_inertia(model, data, data.moving[k]);
    }
}

/// Spatial inertia of body `b` about the world origin from its mass, centre and principal frame.
#[inline]
fn set_inertia(model: &Model, data: &mut Data, b: usize) {
    let inertial = &model.bodies[b].inertial;
    let r = &data.ximat[b];
    let i_com = r * nalgebra::Matrix3::from_diagonal(&inertial.principal_inertia_kg_m2) * r.transpose();
    data.cinert[b] = Inertia::from_body(inertial.mass_kg, &data.xipos[b], &i_com);
}
