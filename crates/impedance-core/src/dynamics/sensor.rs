//! Sensors and the contact outputs (MuJoCo 4.0.1 `engine_sensor.c`, `mj_rnePostConstraint` of
//! `engine_core_smooth.c`, `mj_contactForce` of `engine_support.c`), one stage per MuJoCo stage:
//! [`sensor_position`] after the position stage, [`sensor_velocity`] after the velocity stage and
//! [`sensor_acceleration`] after the constraint stage, each writing its sensors' values into
//! [`Data::sensordata`] at their MuJoCo addresses and clamping them to `cutoff` (noise is metadata only, as in
//! MuJoCo 4.0.1's `mj_forward`); `<flag sensor="disable"/>` leaves `sensordata` alone. Nothing here allocates.
//!
//! - [`contact_force`]: a contact's force and torque in its frame (normal, tangents) from its rows' forces: a
//!   frictionless contact's one row; an elliptic contact's condim rows as they are; a pyramid's normal force is
//!   the sum of its edge forces and its k-th frictional component (f₊ − f₋) μ_k.
//! - [`rne_post_constraint`]: the bodies' accelerations with the constrained q̈, the external wrench of the
//!   contacts, of connect/weld constraints and of spatial tendons on each body ([`Data::cfrc_ext`], MuJoCo's
//!   layout: torque about the subtree centre of mass of the body's root, then force, world axes), and the
//!   interaction wrench each body's subtree receives from its parent (what `force` and `torque` sensors read, in
//!   the site frame).
//! - frame, site-velocity and acceleration sensors from the bodies' `cvel` and (after [`rne_post_constraint`])
//!   `cacc`: a point's velocity is v_O + ω × p, its acceleration a_O + α × p + ω × ṗ (MuJoCo's
//!   `mj_objectVelocity`, `mj_objectAcceleration`); quaternions compose the bodies' `xquat` as MuJoCo does.
//! - `touch`: the normal forces of the contacts of the site's body whose point lies in the site's volume, or
//!   whose normal ray from the point (pointing into the site's body) enters it (`mju_rayGeom`).
//!
//! Our spatial vectors are about the world origin (spatial.rs), MuJoCo's about a subtree centre of mass: the
//! physics is the same and outputs are converted where they leave.

use super::Data;
use super::constraint::RowKind;
use super::kinematics::{geom_kinematics, quat_to_mat};
use super::spatial::{Force, Inertia, Motion, mul_quat};
use crate::Model;
use crate::model::{EqualityKind, FrameObject, GeomKind, SensorData, SensorKind, SensorStage, WORLD};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// MuJoCo's `mjMINVAL`.
const MIN_VAL: f64 = 1e-15;

/// The first constraint row of contact `ci`, `None` when it has none (excluded, or no DoFs).
pub fn contact_row(data: &Data, ci: usize) -> Option<usize> {
    let rows = &data.efc;
    rows.kind[..rows.n].iter().position(|k| *k == RowKind::Contact(ci))
}

/// Force (normal, tangent 1, tangent 2) and torque (torsional, rolling ×2) of contact `ci` in its contact frame,
/// as MuJoCo's `mj_contactForce`: zero for a contact without rows.
pub fn contact_force(data: &Data, ci: usize) -> [f64; 6] {
    match contact_row(data, ci) {
        Some(r) => decode_contact(data, ci, r),
        None => [0.0; 6],
    }
}

/// [`contact_force`] of contact `ci` whose rows start at `r`.
fn decode_contact(data: &Data, ci: usize, r: usize) -> [f64; 6] {
    let c = &data.collisions.contacts()[ci];
    let f = &data.efc.force;
    let dim = c.condim.dim();
    let mut out = [0.0; 6];
    if dim == 1 {
        out[0] = f[r];
        return out;
    }
    // an elliptic contact's rows are its frame's components
    if data.efc.elliptic[r] {
        out[..dim].copy_from_slice(&f[r..r + dim]);
        return out;
    }
    for k in 0..2 * (dim - 1) {
        out[0] += f[r + k];
    }
    for k in 0..dim - 1 {
        out[k + 1] = (f[r + 2 * k] - f[r + 2 * k + 1]) * c.friction[k];
    }
    out
}

/// Position-stage sensors (after [`super::fwd_position`]): frame positions and orientations, joint positions.
pub fn sensor_position(model: &Model, data: &mut Data) {
    if model.sensors.is_empty() || !model.opt.sensor_enabled {
        return;
    }
    // geom frames are computed by the position stage only when the model can collide
    if data.collisions.capacity() == 0 && model.sensors.iter().any(uses_geom_frame) {
        geom_kinematics(model, data);
    }
    if model
        .sensors
        .iter()
        .any(|s| matches!(s.kind, SensorKind::SubtreeCom { .. }))
    {
        subtree_com(model, data);
    }
    for s in &model.sensors {
        if s.kind.stage() != SensorStage::Position {
            continue;
        }
        let mut v = [0.0; 4];
        match &s.kind {
            SensorKind::FramePos { object, reference } => {
                let (p, _) = frame_of(model, data, *object);
                let out = match reference {
                    None => p,
                    Some(r) => {
                        let (pr, rr) = frame_of(model, data, *r);
                        rr.transpose() * (p - pr)
                    }
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::FrameQuat { object, reference } => {
                let q = quat_of(model, data, *object);
                v = match reference {
                    None => q,
                    Some(r) => {
                        let qr = quat_of(model, data, *r);
                        mul_quat(&[qr[0], -qr[1], -qr[2], -qr[3]], &q)
                    }
                };
            }
            SensorKind::JointPos { joint } => v[0] = data.qpos[model.joints[*joint].qpos_adr],
            SensorKind::FrameAxis {
                object,
                reference,
                axis,
            } => {
                let (_, r) = frame_of(model, data, *object);
                let a = r.column(*axis).clone_owned();
                let out = match reference {
                    None => a,
                    Some(f) => frame_of(model, data, *f).1.transpose() * a,
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::SubtreeCom { body } => v[..3].copy_from_slice(data.subtree_com[*body].as_slice()),
            SensorKind::BallQuat { joint } => {
                let a = model.joints[*joint].qpos_adr;
                v.copy_from_slice(&data.qpos[a..a + 4]);
                super::kinematics::normalize4(&mut v);
            }
            SensorKind::JointLimitPos { joint } => {
                v[0] = first_row(data, RowKind::JointLimit(*joint)).map_or(0.0, |r| data.efc.pos[r])
            }
            SensorKind::TendonLimitPos { tendon } => {
                v[0] = first_row(data, RowKind::TendonLimit(*tendon)).map_or(0.0, |r| data.efc.pos[r])
            }
            SensorKind::TendonPos { tendon } => v[0] = data.ten_length[*tendon],
            SensorKind::ActuatorPos { actuator } => v[0] = data.actuator_length[*actuator],
            SensorKind::Clock => v[0] = data.time,
            SensorKind::Magnetometer { site } => {
                v[..3].copy_from_slice((data.site_xmat[*site].transpose() * model.opt.magnetic).as_slice())
            }
            _ => {}
        }
        write(data, s, &v);
    }
}

/// The first constraint row of `kind` (a joint's or tendon's first violated limit), if any.
fn first_row(data: &Data, kind: RowKind) -> Option<usize> {
    data.efc.kind[..data.efc.n].iter().position(|k| *k == kind)
}

/// Velocity-stage sensors (after [`super::fwd_velocity`]): frame linear velocities, joint velocities.
pub fn sensor_velocity(model: &Model, data: &mut Data) {
    if !model.opt.sensor_enabled {
        return;
    }
    if model.sensors.iter().any(|s| {
        matches!(
            s.kind,
            SensorKind::SubtreeLinVel { .. } | SensorKind::SubtreeAngMom { .. }
        )
    }) {
        subtree_velocity(model, data);
    }
    for s in &model.sensors {
        if s.kind.stage() != SensorStage::Velocity {
            continue;
        }
        let mut v = [0.0; 4];
        match &s.kind {
            SensorKind::FrameLinVel { object, reference } => {
                let (_, lin) = object_velocity(model, data, *object);
                let out = match reference {
                    None => lin,
                    Some(r) => {
                        let (p, _) = frame_of(model, data, *object);
                        let (pr, rr) = frame_of(model, data, *r);
                        let (wr, linr) = object_velocity(model, data, *r);
                        // relative velocity, corrected for the reference frame's rotation, in its axes
                        rr.transpose() * (lin - linr + (p - pr).cross(&wr))
                    }
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::JointVel { joint } => v[0] = data.qvel[model.joints[*joint].dof],
            SensorKind::Gyro { site } | SensorKind::Velocimeter { site } => {
                let (w, lin) = object_velocity(model, data, FrameObject::Site(*site));
                let rt = data.site_xmat[*site].transpose();
                let out = if matches!(s.kind, SensorKind::Gyro { .. }) {
                    rt * w
                } else {
                    rt * lin
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::FrameAngVel { object, reference } => {
                let (w, _) = object_velocity(model, data, *object);
                let out = match reference {
                    None => w,
                    Some(r) => {
                        let (wr, _) = object_velocity(model, data, *r);
                        frame_of(model, data, *r).1.transpose() * (w - wr)
                    }
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::BallAngVel { joint } => {
                let d = model.joints[*joint].dof;
                v[..3].copy_from_slice(&data.qvel[d..d + 3]);
            }
            SensorKind::JointLimitVel { joint } => {
                v[0] = first_row(data, RowKind::JointLimit(*joint)).map_or(0.0, |r| data.efc.vel[r])
            }
            SensorKind::TendonLimitVel { tendon } => {
                v[0] = first_row(data, RowKind::TendonLimit(*tendon)).map_or(0.0, |r| data.efc.vel[r])
            }
            SensorKind::TendonVel { tendon } => v[0] = data.ten_velocity[*tendon],
            SensorKind::SubtreeLinVel { body } => v[..3].copy_from_slice(data.subtree_linvel[*body].as_slice()),
            SensorKind::SubtreeAngMom { body } => v[..3].copy_from_slice(data.subtree_angmom[*body].as_slice()),
            SensorKind::ActuatorVel { actuator } => v[0] = data.actuator_velocity[*actuator],
            _ => {}
        }
        write(data, s, &v);
    }
}

/// Acceleration/force-stage sensors (after [`super::fwd_constraint`]): touch, force, torque, actuator forces
/// (and NaN for the types this engine does not compute). Runs [`rne_post_constraint`] first when a force or
/// torque sensor needs it.
pub fn sensor_acceleration(model: &Model, data: &mut Data) {
    if model.sensors.is_empty() || !model.opt.sensor_enabled {
        return;
    }
    if model.sensors.iter().any(|s| {
        matches!(
            s.kind,
            SensorKind::Force { .. }
                | SensorKind::Torque { .. }
                | SensorKind::Accelerometer { .. }
                | SensorKind::FrameLinAcc { .. }
                | SensorKind::FrameAngAcc { .. }
        )
    }) {
        rne_post_constraint(model, data);
    }
    for s in &model.sensors {
        if s.kind.stage() != SensorStage::Acceleration {
            continue;
        }
        let mut v = [0.0; 4];
        match &s.kind {
            SensorKind::Touch { site } => v[0] = touch(model, data, *site),
            SensorKind::Force { site } | SensorKind::Torque { site } => {
                let b = model.sites[*site].body;
                let f = &data.cfrc_int[b];
                let r = &data.site_xmat[*site];
                let out = if matches!(s.kind, SensorKind::Force { .. }) {
                    r.transpose() * f.lin
                } else {
                    // moment about the site's origin
                    r.transpose() * (f.ang - data.site_xpos[*site].cross(&f.lin))
                };
                v[..3].copy_from_slice(out.as_slice());
            }
            SensorKind::ActuatorFrc { actuator } => v[0] = data.actuator_force[*actuator],
            SensorKind::Accelerometer { site } => {
                let (_, lin) = object_acceleration(model, data, FrameObject::Site(*site));
                v[..3].copy_from_slice((data.site_xmat[*site].transpose() * lin).as_slice());
            }
            SensorKind::FrameLinAcc { object } => {
                v[..3].copy_from_slice(object_acceleration(model, data, *object).1.as_slice())
            }
            SensorKind::FrameAngAcc { object } => {
                v[..3].copy_from_slice(object_acceleration(model, data, *object).0.as_slice())
            }
            SensorKind::JointLimitFrc { joint } => {
                v[0] = first_row(data, RowKind::JointLimit(*joint)).map_or(0.0, |r| data.efc.force[r])
            }
            SensorKind::TendonLimitFrc { tendon } => {
                v[0] = first_row(data, RowKind::TendonLimit(*tendon)).map_or(0.0, |r| data.efc.force[r])
            }
            SensorKind::JointActuatorFrc { joint } => v[0] = data.qfrc_actuator[model.joints[*joint].dof],
            SensorKind::Unsupported { .. } => v = [f64::NAN; 4],
            _ => {}
        }
        if matches!(s.kind, SensorKind::Unsupported { .. }) {
            data.sensordata[s.range()].fill(f64::NAN);
        } else {
            write(data, s, &v);
        }
    }
}

/// Store a sensor's values, clamped to its cutoff (MuJoCo's `apply_cutoff`).
fn write(data: &mut Data, s: &crate::model::Sensor, v: &[f64; 4]) {
    let out = &mut data.sensordata[s.range()];
    out.copy_from_slice(&v[..s.dim]);
    if s.cutoff > 0.0 {
        match s.datatype() {
            SensorData::Real => out.iter_mut().for_each(|x| *x = x.clamp(-s.cutoff, s.cutoff)),
            SensorData::Positive => out.iter_mut().for_each(|x| *x = x.min(s.cutoff)),
            SensorData::Quaternion => {}
        }
    }
}

fn uses_geom_frame(s: &crate::model::Sensor) -> bool {
    match &s.kind {
        SensorKind::FramePos { object, reference }
        | SensorKind::FrameQuat { object, reference }
        | SensorKind::FrameLinVel { object, reference }
        | SensorKind::FrameAngVel { object, reference }
        | SensorKind::FrameAxis { object, reference, .. } => {
            matches!(object, FrameObject::Geom(_)) || matches!(reference, Some(FrameObject::Geom(_)))
        }
        SensorKind::FrameLinAcc { object } | SensorKind::FrameAngAcc { object } => {
            matches!(object, FrameObject::Geom(_))
        }
        _ => false,
    }
}

/// Position and orientation of a frame in the world (MuJoCo's `get_xpos_xmat`).
fn frame_of(model: &Model, data: &Data, o: FrameObject) -> (Vector3<f64>, Matrix3<f64>) {
    match o {
        FrameObject::XBody(b) => (data.xpos[b], data.xmat[b]),
        FrameObject::Body(b) => (data.xipos[b], data.xmat[b] * principal_axes(model, b)),
        FrameObject::Geom(g) => (data.geom_xpos[g], data.geom_xmat[g]),
        FrameObject::Site(s) => (data.site_xpos[s], data.site_xmat[s]),
    }
}

/// Rotation of body `b`'s principal axes in its frame.
fn principal_axes(model: &Model, b: usize) -> Matrix3<f64> {
    quat_to_mat(&quat_array(&model.bodies[b].inertial.principal_quat_body))
}

fn quat_array(q: &UnitQuaternion<f64>) -> [f64; 4] {
    let q = q.quaternion();
    [q.w, q.i, q.j, q.k]
}

/// World orientation quaternion of a frame (MuJoCo's `get_xquat`: the body's `xquat` composed with the
/// object's local quaternion).
fn quat_of(model: &Model, data: &Data, o: FrameObject) -> [f64; 4] {
    let (b, local) = match o {
        FrameObject::XBody(b) => return super::constraint::body_xquat(model, &data.qpos, b),
        FrameObject::Body(b) => (b, &model.bodies[b].inertial.principal_quat_body),
        FrameObject::Geom(g) => (model.geoms[g].body, &model.geoms[g].quat_body),
        FrameObject::Site(s) => (model.sites[s].body, &model.sites[s].quat_body),
    };
    mul_quat(&super::constraint::body_xquat(model, &data.qpos, b), &quat_array(local))
}

/// The body a frame moves with.
fn body_of(model: &Model, o: FrameObject) -> usize {
    match o {
        FrameObject::XBody(b) | FrameObject::Body(b) => b,
        FrameObject::Geom(g) => model.geoms[g].body,
        FrameObject::Site(s) => model.sites[s].body,
    }
}

/// Spatial velocity of body `b` (its owner's: a welded body moves with it, a static one is at rest).
fn body_velocity(data: &Data, b: usize) -> Motion {
    if b == WORLD {
        Motion::ZERO
    } else {
        data.cvel[data.owner[b]]
    }
}

/// Angular velocity and the linear velocity of a frame's origin, world axes (MuJoCo's `mj_objectVelocity`
/// without `flg_local`).
fn object_velocity(model: &Model, data: &Data, o: FrameObject) -> (Vector3<f64>, Vector3<f64>) {
    let v = body_velocity(data, body_of(model, o));
    let (p, _) = frame_of(model, data, o);
    (v.ang, v.point_velocity(&p))
}

/// Angular acceleration and the linear acceleration of a frame's origin, world axes (MuJoCo's
/// `mj_objectAcceleration` without `flg_local`: the body's `cacc` at the point plus ω × v, gravity as an upward
/// acceleration; needs [`rne_post_constraint`]).
fn object_acceleration(model: &Model, data: &Data, o: FrameObject) -> (Vector3<f64>, Vector3<f64>) {
    let b = body_of(model, o);
    let (p, _) = frame_of(model, data, o);
    let (a, v) = (data.cacc[b], body_velocity(data, b));
    (a.ang, a.point_velocity(&p) + v.ang.cross(&v.point_velocity(&p)))
}

/// The touch sensor of `site` (see the module doc).
fn touch(model: &Model, data: &Data, site: usize) -> f64 {
    let body = model.sites[site].body;
    let s = &model.sites[site];
    let mut total = 0.0;
    let rows = &data.efc;
    let mut last = usize::MAX;
    for r in 0..rows.n {
        let RowKind::Contact(ci) = rows.kind[r] else { continue };
        if ci == last {
            continue;
        }
        last = ci;
        let c = &data.collisions.contacts()[ci];
        let (b1, b2) = (model.geoms[c.geom[0]].body, model.geoms[c.geom[1]].body);
        if body != b1 && body != b2 {
            continue;
        }
        let f = decode_contact(data, ci, r);
        if f[0] <= 0.0 {
            continue;
        }
        let mut ray = normalize(c.frame.row(0).transpose() * f[0]);
        if body == b2 {
            ray = -ray;
        }
        if ray_hits(
            &data.site_xpos[site],
            &data.site_xmat[site],
            &s.size,
            s.kind,
            &c.pos_m,
            &ray,
        ) >= 0.0
        {
            total += f[0];
        }
    }
    total
}

/// `v / |v|`, or the x axis when |v| < 1e-15 (MuJoCo's `mju_normalize3`).
fn normalize(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n < MIN_VAL { Vector3::x() } else { v * (1.0 / n) }
}

/// Distance along the ray `pnt + x vec` (x ≥ 0) to the surface of a primitive shape at `pos`, `mat`, or −1 when
/// it misses (MuJoCo's `mju_rayGeom`; a point inside hits, at the exit).
pub fn ray_hits(
    pos: &Vector3<f64>,
    mat: &Matrix3<f64>,
    size: &[f64; 3],
    kind: GeomKind,
    pnt: &Vector3<f64>,
    vec: &Vector3<f64>,
) -> f64 {
    match kind {
        GeomKind::Sphere => ray_sphere(pos, size[0] * size[0], pnt, vec),
        GeomKind::Capsule => {
            let r = size[0] + size[1];
            if ray_sphere(pos, r * r, pnt, vec) < 0.0 {
                return -1.0;
            }
            let (lp, lv) = to_local(pos, mat, pnt, vec);
            let mut x = -1.0f64;
            let mut take = |sol: f64, ok: bool| {
                if sol >= 0.0 && ok && (x < 0.0 || sol < x) {
                    x = sol;
                }
            };
            // side
            let a = lv.x * lv.x + lv.y * lv.y;
            let b = lv.x * lp.x + lv.y * lp.y;
            let c = lp.x * lp.x + lp.y * lp.y - size[0] * size[0];
            let (sol, _) = quad(a, b, c);
            take(sol, sol >= 0.0 && (lp.z + sol * lv.z).abs() <= size[1]);
            // caps: the half spheres beyond the ends
            let a = lv.norm_squared();
            for side in [1.0, -1.0] {
                let d = Vector3::new(lp.x, lp.y, lp.z - side * size[1]);
                let (_, xx) = quad(a, lv.dot(&d), d.norm_squared() - size[0] * size[0]);
                for s in xx {
                    let z = lp.z + s * lv.z;
                    take(s, if side > 0.0 { z >= size[1] } else { z <= -size[1] });
                }
            }
            x
        }
        GeomKind::Ellipsoid => {
            let (lp, lv) = to_local(pos, mat, pnt, vec);
            let s = Vector3::new(
                1.0 / (size[0] * size[0]),
                1.0 / (size[1] * size[1]),
                1.0 / (size[2] * size[2]),
            );
            let a = s.x * lv.x * lv.x + s.y * lv.y * lv.y + s.z * lv.z * lv.z;
            let b = s.x * lv.x * lp.x + s.y * lv.y * lp.y + s.z * lv.z * lp.z;
            let c = s.x * lp.x * lp.x + s.y * lp.y * lp.y + s.z * lp.z * lp.z - 1.0;
            quad(a, b, c).0
        }
        GeomKind::Cylinder => {
            if ray_sphere(pos, size[0] * size[0] + size[1] * size[1], pnt, vec) < 0.0 {
                return -1.0;
            }
            let (lp, lv) = to_local(pos, mat, pnt, vec);
            let mut x = -1.0f64;
            if lv.z.abs() > MIN_VAL {
                for side in [-1.0, 1.0] {
                    let sol = (side * size[1] - lp.z) / lv.z;
                    if sol >= 0.0 {
                        let (p0, p1) = (lp.x + sol * lv.x, lp.y + sol * lv.y);
                        if p0 * p0 + p1 * p1 <= size[0] * size[0] && (x < 0.0 || sol < x) {
                            x = sol;
                        }
                    }
                }
            }
            let a = lv.x * lv.x + lv.y * lv.y;
            let b = lv.x * lp.x + lv.y * lp.y;
            let c = lp.x * lp.x + lp.y * lp.y - size[0] * size[0];
            let (sol, _) = quad(a, b, c);
            if sol >= 0.0 && (lp.z + sol * lv.z).abs() <= size[1] && (x < 0.0 || sol < x) {
                x = sol;
            }
            x
        }
        GeomKind::Box => {
            let r2 = size[0] * size[0] + size[1] * size[1] + size[2] * size[2];
            if ray_sphere(pos, r2, pnt, vec) < 0.0 {
                return -1.0;
            }
            let (lp, lv) = to_local(pos, mat, pnt, vec);
            const FACE: [[usize; 2]; 3] = [[1, 2], [0, 2], [0, 1]];
            let mut x = -1.0f64;
            for i in 0..3 {
                if lv[i].abs() <= MIN_VAL {
                    continue;
                }
                for side in [-1.0, 1.0] {
                    let sol = (side * size[i] - lp[i]) / lv[i];
                    if sol < 0.0 {
                        continue;
                    }
                    let [j, k] = FACE[i];
                    let (p0, p1) = (lp[j] + sol * lv[j], lp[k] + sol * lv[k]);
                    if p0.abs() <= size[j] && p1.abs() <= size[k] && (x < 0.0 || sol < x) {
                        x = sol;
                    }
                }
            }
            x
        }
        // sites are never planes or meshes
        GeomKind::Plane | GeomKind::Mesh => -1.0,
    }
}

/// The ray in the shape's frame.
fn to_local(
    pos: &Vector3<f64>,
    mat: &Matrix3<f64>,
    pnt: &Vector3<f64>,
    vec: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    (mat.transpose() * (pnt - pos), mat.transpose() * vec)
}

/// Ray against the sphere of squared radius `r2` at `pos`.
fn ray_sphere(pos: &Vector3<f64>, r2: f64, pnt: &Vector3<f64>, vec: &Vector3<f64>) -> f64 {
    let d = pnt - pos;
    quad(vec.norm_squared(), vec.dot(&d), d.norm_squared() - r2).0
}

/// Roots of a x² + 2 b x + c = 0: the smallest non-negative one (−1 when none) and both (−1, −1 when complex or
/// a ≈ 0), as MuJoCo's `ray_quad`.
fn quad(a: f64, b: f64, c: f64) -> (f64, [f64; 2]) {
    let det = b * b - a * c;
    if det < 0.0 || a < MIN_VAL {
        return (-1.0, [-1.0, -1.0]);
    }
    let det = det.sqrt();
    let xx = [(-b - det) / a, (-b + det) / a];
    let x = if xx[0] >= 0.0 {
        xx[0]
    } else if xx[1] >= 0.0 {
        xx[1]
    } else {
        -1.0
    };
    (x, xx)
}

/// MuJoCo's `mj_rnePostConstraint` at the current (constrained) state: per body its acceleration
/// ([`Data::cacc`]), the external wrench of contacts and connect/weld constraints ([`Data::cfrc_ext`] in
/// MuJoCo's layout, about [`Data::subtree_com`] of the body's root) and the wrench its subtree receives from its
/// parent ([`Data::cfrc_int`], about the world origin). Needs the constraint stage's forces and q̈.
pub fn rne_post_constraint(model: &Model, data: &mut Data) {
    let nb = model.bodies.len();
    subtree_com(model, data);
    // external wrenches, about the origin (taken out while the rows are read; the placeholder allocates nothing)
    let mut ext = std::mem::take(&mut data.cfrc_ext_o);
    ext.fill(Force::ZERO);
    // the total force along each tendon (constraint rows, actuators, spring-damper), for the spatial ones' paths
    let mut ten = std::mem::take(&mut data.ten_force);
    ten.fill(0.0);
    let mut limit_rows_seen = usize::MAX;
    let rows = &data.efc;
    let mut last = usize::MAX;
    let mut r = 0;
    while r < rows.n {
        match rows.kind[r] {
            RowKind::Contact(ci) if ci != last => {
                last = ci;
                let c = &data.collisions.contacts()[ci];
                let l = decode_contact(data, ci, r);
                let ft = c.frame.transpose();
                let f = ft * Vector3::new(l[0], l[1], l[2]);
                let t = ft * Vector3::new(l[3], l[4], l[5]);
                let w = Force {
                    ang: t + c.pos_m.cross(&f),
                    lin: f,
                };
                let (b1, b2) = (model.geoms[c.geom[0]].body, model.geoms[c.geom[1]].body);
                if b1 != WORLD {
                    let e = &mut ext[b1];
                    e.ang -= w.ang;
                    e.lin -= w.lin;
                }
                if b2 != WORLD {
                    ext[b2].add_assign(&w);
                }
                r += 1;
            }
            RowKind::Equality(i) => {
                let f = Vector3::new(rows.force[r], rows.force[r + 1], rows.force[r + 2]);
                let (b1, b2, p1, p2, weld) = match &model.equalities[i].kind {
                    EqualityKind::Connect {
                        body1,
                        body2,
                        anchor1,
                        anchor2,
                    } => (
                        *body1,
                        *body2,
                        point(data, *body1, anchor1),
                        point(data, *body2, anchor2),
                        false,
                    ),
                    EqualityKind::Weld {
                        body1,
                        body2,
                        anchor1,
                        anchor2,
                        ..
                    } => (
                        *body1,
                        *body2,
                        point(data, *body1, anchor1),
                        point(data, *body2, anchor2),
                        true,
                    ),
                    EqualityKind::ConnectSites { site1, site2 } => site_pair(model, data, *site1, *site2, false),
                    EqualityKind::WeldSites { site1, site2, .. } => site_pair(model, data, *site1, *site2, true),
                    EqualityKind::Tendon {
                        tendon1,
                        tendon2,
                        polycoef: p,
                    } => {
                        // the row's force along tendon 1, and along tendon 2 through the coupling's derivative
                        ten[*tendon1] += rows.force[r];
                        if let Some(t2) = tendon2 {
                            let x = data.ten_length[*t2] - model.tendons[*t2].length0;
                            let deriv = p[1] + 2.0 * p[2] * x + 3.0 * p[3] * x * x + 4.0 * p[4] * x * x * x;
                            ten[*t2] -= deriv * rows.force[r];
                        }
                        r += 1;
                        continue;
                    }
                    EqualityKind::Joint { .. } => {
                        r += 1;
                        continue;
                    }
                };
                // a weld's rotational rows are 0.5 ts · Im(q₂* ⊗ Δω ⊗ q₁) (constraint.rs): the world torque is their
                // adjoint applied to the rows' forces, 0.5 ts · Im(q₂ ⊗ f ⊗ q₁*)
                let t = match super::constraint::weld_frames(model, data, &model.equalities[i].kind) {
                    Some((q1, q2, ts)) if weld => {
                        let f = [0.0, rows.force[r + 3], rows.force[r + 4], rows.force[r + 5]];
                        let q = mul_quat(&mul_quat(&q2, &f), &[q1[0], -q1[1], -q1[2], -q1[3]]);
                        Vector3::new(q[1], q[2], q[3]) * (0.5 * ts)
                    }
                    _ => Vector3::zeros(),
                };
                if b1 != WORLD {
                    ext[b1].add_assign(&Force {
                        ang: t + p1.cross(&f),
                        lin: f,
                    });
                }
                if b2 != WORLD {
                    let e = &mut ext[b2];
                    e.ang -= t + p2.cross(&f);
                    e.lin -= f;
                }
                r += if weld { 6 } else { 3 };
            }
            RowKind::TendonFriction(t) => {
                ten[t] += rows.force[r];
                r += 1;
            }
            RowKind::TendonLimit(t) => {
                // the lower side's row (Jacobian +moment) comes first when both are violated
                let (lo, _) = model.tendons[t].range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                let lower = limit_rows_seen != t && data.ten_length[t] - lo < 0.0;
                limit_rows_seen = t;
                ten[t] += if lower { rows.force[r] } else { -rows.force[r] };
                r += 1;
            }
            _ => r += 1,
        }
    }
    for (a, act) in model.actuators.iter().enumerate() {
        if let crate::model::Transmission::Tendon(t) = act.transmission {
            ten[t] += data.actuator_force[a] * act.gear;
        }
    }
    for (t, tendon) in model.tendons.iter().enumerate() {
        if tendon.sites.is_empty() {
            continue;
        }
        let f = ten[t]
            + super::tendon::tendon_passive_force(
                tendon.stiffness,
                tendon.damping,
                tendon.springlength,
                data.ten_length[t],
                data.ten_velocity[t],
            );
        if f == 0.0 {
            continue;
        }
        // each straight segment between sites on different bodies pulls both ends towards each other
        for w in tendon.sites.windows(2) {
            let (s0, s1) = (w[0], w[1]);
            let (b0, b1) = (model.sites[s0].body, model.sites[s1].body);
            if b0 == b1 {
                continue;
            }
            let (p0, p1) = (data.site_xpos[s0], data.site_xpos[s1]);
            let d = p1 - p0;
            let n = d.norm();
            if n < MIN_VAL {
                continue;
            }
            let dir = d * (1.0 / n) * f;
            if b1 != WORLD {
                ext[b1].add_assign(&Force {
                    ang: p1.cross(&dir),
                    lin: dir,
                });
            }
            if b0 != WORLD {
                let e = &mut ext[b0];
                e.ang -= p0.cross(&dir);
                e.lin -= dir;
            }
        }
    }
    data.ten_force = ten;
    data.cfrc_ext_o = ext;
    // accelerations (gravity as an upward acceleration of the world) and the bodies' net wrenches, outward
    data.cacc[WORLD] = Motion::new(Vector3::zeros(), -model.opt.gravity_m_per_s2);
    data.cfrc_int[WORLD] = Force::ZERO;
    for b in 1..nb {
        let body = &model.bodies[b];
        let mut a = data.cacc[body.parent];
        for j in body.joints.clone() {
            for d in model.joints[j].dofs() {
                a = a.add(&data.cdof_dot[d].scale(data.qvel[d]));
            }
        }
        for j in body.joints.clone() {
            for d in model.joints[j].dofs() {
                a = a.add(&data.cdof[d].scale(data.qacc[d]));
            }
        }
        data.cacc[b] = a;
        let inertia = body_inertia(model, data, b);
        let v = body_velocity(data, b);
        let mut f = inertia.mul_motion(&a);
        f.add_assign(&v.cross_force(&inertia.mul_motion(&v)));
        let e = data.cfrc_ext_o[b];
        data.cfrc_int[b] = Force {
            ang: f.ang - e.ang,
            lin: f.lin - e.lin,
        };
    }
    for b in (1..nb).rev() {
        let child = data.cfrc_int[b];
        data.cfrc_int[model.bodies[b].parent].add_assign(&child);
    }
    // MuJoCo's layout of the external wrenches
    for b in 0..nb {
        let c = data.subtree_com[data.body_root[b]];
        let e = &data.cfrc_ext_o[b];
        let n = e.ang - c.cross(&e.lin);
        data.cfrc_ext[b] = [n.x, n.y, n.z, e.lin.x, e.lin.y, e.lin.z];
    }
}

/// World point of `local` on body `b`.
fn point(data: &Data, b: usize, local: &Vector3<f64>) -> Vector3<f64> {
    data.xpos[b] + data.xmat[b] * local
}

fn site_pair(
    model: &Model,
    data: &Data,
    s1: usize,
    s2: usize,
    weld: bool,
) -> (usize, usize, Vector3<f64>, Vector3<f64>, bool) {
    (
        model.sites[s1].body,
        model.sites[s2].body,
        data.site_xpos[s1],
        data.site_xpos[s2],
        weld,
    )
}

/// Body `b`'s own spatial inertia in the world (not lumped with the bodies welded to it).
fn body_inertia(model: &Model, data: &Data, b: usize) -> Inertia {
    let i = &model.bodies[b].inertial;
    let r = data.xmat[b] * principal_axes(model, b);
    let i_com = r * Matrix3::from_diagonal(&i.principal_inertia_kg_m2) * r.transpose();
    Inertia::from_body(i.mass_kg, &data.xipos[b], &i_com)
}

/// Centre of mass of each body's subtree (MuJoCo's `subtree_com`; a massless subtree's is its body's centre of
/// mass).
pub fn subtree_com(model: &Model, data: &mut Data) {
    let nb = model.bodies.len();
    for b in 0..nb {
        let m = model.bodies[b].inertial.mass_kg;
        data.subtree_com[b] = data.xipos[b] * m;
        data.subtree_mass[b] = m;
    }
    for b in (1..nb).rev() {
        let p = model.bodies[b].parent;
        let (c, m) = (data.subtree_com[b], data.subtree_mass[b]);
        data.subtree_com[p] += c;
        data.subtree_mass[p] += m;
    }
    for b in 0..nb {
        if data.subtree_mass[b] < MIN_VAL {
            data.subtree_com[b] = data.xipos[b];
        } else {
            data.subtree_com[b] /= data.subtree_mass[b];
        }
    }
}

/// Each subtree's centre-of-mass velocity and angular momentum about its centre of mass (MuJoCo's
/// `mj_subtreeVel`): the bodies' momenta summed towards the root, each subtree's angular momentum carrying its
/// bodies' spin, their motion relative to its centre of mass and its children's. Needs [`subtree_com`] at the
/// current positions and the velocity stage.
pub fn subtree_velocity(model: &Model, data: &mut Data) {
    let nb = model.bodies.len();
    for b in 0..nb {
        let i = &model.bodies[b].inertial;
        let v = body_velocity(data, b);
        let lin = v.point_velocity(&data.xipos[b]);
        data.body_vel[b] = Motion::new(v.ang, lin);
        data.subtree_linvel[b] = lin * i.mass_kg;
        let r = data.xmat[b] * principal_axes(model, b);
        data.subtree_angmom[b] = r * (r.transpose() * v.ang).component_mul(&i.principal_inertia_kg_m2);
    }
    for b in (0..nb).rev() {
        if b != WORLD {
            let l = data.subtree_linvel[b];
            data.subtree_linvel[model.bodies[b].parent] += l;
        }
        data.subtree_linvel[b] /= data.subtree_mass[b].max(MIN_VAL);
    }
    for b in (1..nb).rev() {
        let p = model.bodies[b].parent;
        let m = model.bodies[b].inertial.mass_kg;
        let own = (data.xipos[b] - data.subtree_com[b]).cross(&((data.body_vel[b].lin - data.subtree_linvel[b]) * m));
        data.subtree_angmom[b] += own;
        let l = data.subtree_angmom[b];
        data.subtree_angmom[p] += l;
        let rel = (data.subtree_com[b] - data.subtree_com[p])
            .cross(&((data.subtree_linvel[b] - data.subtree_linvel[p]) * data.subtree_mass[b]));
        data.subtree_angmom[p] += rel;
    }
}
