//! Fluid forces of MuJoCo's inertia-box model, viscous part (MuJoCo documentation, "Computation → Fluid forces",
//! `engine_passive.c` `mj_inertiaBoxFluidModel`): each body with mass moves in a fluid of viscosity β as the box
//! with its principal inertia, of mean size d = (b_x + b_y + b_z)/3 with b_x = √(6 (I_y + I_z − I_x)/m) …; it
//! feels the Stokes drag f = −3π β d v at its centre of mass and the torque g = −π β d³ ω. (The density terms,
//! quadratic in the velocity, are not modelled: `<option density>` warns.)

use super::Data;
use super::spatial::Force;
use crate::Model;

/// Add the viscous fluid forces of every moving body to `qfrc_passive` (velocity stage, after the bias forces,
/// whose velocity pass fills `cvel`). Nothing to do when the model's viscosity is 0.
pub fn fluid_forces(model: &Model, data: &mut Data) {
    let beta = model.opt.viscosity;
    if beta <= 0.0 {
        return;
    }
    for k in 0..data.moving.len() {
        let b = data.moving[k];
        let inertial = &model.bodies[b].inertial;
        let mass = inertial.mass_kg;
        if mass < 1e-15 {
            continue;
        }
        let i = &inertial.principal_inertia_kg_m2;
        let side = |a: f64, b: f64, c: f64| ((b + c - a).max(1e-15) / mass * 6.0).sqrt();
        let diam = (side(i.x, i.y, i.z) + side(i.y, i.x, i.z) + side(i.z, i.x, i.y)) / 3.0;
        // the body moves with the body that has its DoFs
        let v = data.cvel[data.owner[b]];
        let com = data.xipos[b];
        let force = v.point_velocity(&com) * (-3.0 * std::f64::consts::PI * diam * beta);
        let torque = v.ang * (-std::f64::consts::PI * diam * diam * diam * beta);
        // as a spatial force about the world origin: (torque + com × force, force)
        let f = Force {
            ang: torque + com.cross(&force),
            lin: force,
        };
        let Some(last) = data.body_last_dof[b] else { continue };
        for &d in data.paths.path(last) {
            data.qfrc_passive[d] += data.cdof[d].dot(&f);
        }
    }
}
