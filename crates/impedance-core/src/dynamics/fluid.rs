//! Fluid forces of MuJoCo's inertia-box model (MuJoCo documentation, "Computation → Fluid forces → Inertia-based
//! model"; `engine_passive.c` `mj_inertiaBoxFluidModel`, and its velocity derivative `engine_derivative.c`
//! `mjd_inertiaBoxFluid`). Each body with mass moves as the box of its principal inertia, with full side lengths
//! b_x = √(6 (I_y + I_z − I_x)/m) …, in a fluid of viscosity β and density ρ that moves with the wind w. In the
//! body's inertial (principal) frame, with ω its angular velocity and v the velocity of its centre of mass minus
//! the wind, it feels
//! - viscous (Stokes) terms of the mean size d = (b_x + b_y + b_z)/3: f = −3π β d v, g = −π β d³ ω;
//! - quadratic drag: f_x = −½ ρ b_y b_z |v_x| v_x …, g_x = −ρ b_x (b_y⁴ + b_z⁴)/64 · |ω_x| ω_x ….
//!
//! The force and torque act at the centre of mass. MuJoCo's ellipsoid model (`fluidshape="ellipsoid"`) is
//! refused by the loader.

use super::Data;
use super::spatial::{Force, Motion};
use crate::Model;
use nalgebra::{Matrix3, Vector3};

/// MuJoCo's mjMINVAL.
const MINVAL: f64 = 1e-15;

/// The full side lengths (m) of the box with a body's principal inertia (MuJoCo `mj_inertiaBoxFluidModel`:
/// b_x = √(max(mjMINVAL, I_y + I_z − I_x) / m · 6), and so on).
fn inertia_box_m(inertia_kg_m2: &Vector3<f64>, mass_kg: f64) -> [f64; 3] {
    let i = inertia_kg_m2;
    let side = |a: f64, b: f64, c: f64| ((b + c - a).max(MINVAL) / mass_kg * 6.0).sqrt();
    [side(i.x, i.y, i.z), side(i.y, i.x, i.z), side(i.z, i.x, i.y)]
}

/// The body's inertial frame in world axes (MuJoCo `ximat` = `xmat` · `body_iquat`).
fn inertial_frame(model: &Model, data: &Data, b: usize) -> Matrix3<f64> {
    data.xmat[b]
        * model.bodies[b]
            .inertial
            .principal_quat_body
            .to_rotation_matrix()
            .into_inner()
}

/// Angular velocity and the centre of mass's velocity relative to the wind, both in the inertial frame `r`
/// (MuJoCo `mj_objectVelocity(…, mjOBJ_BODY, …, flg_local=1)` minus the wind rotated into that frame).
fn local_velocity(model: &Model, data: &Data, b: usize, r: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // the body moves with the body that has its DoFs
    let v = data.cvel[data.owner[b]];
    let lin = v.point_velocity(&data.xipos[b]) - model.opt.wind_m_per_s;
    (r.transpose() * v.ang, r.transpose() * lin)
}

/// Torque and force (inertial frame) of the inertia-box model for local angular velocity `w` and relative
/// linear velocity `v` (module docs; MuJoCo `mj_inertiaBoxFluidModel`).
fn box_wrench_local(
    viscosity: f64,
    density: f64,
    bx: &[f64; 3],
    w: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let mut torque = Vector3::zeros();
    let mut force = Vector3::zeros();
    if viscosity > 0.0 {
        let diam = (bx[0] + bx[1] + bx[2]) / 3.0;
        torque = w * (-std::f64::consts::PI * diam * diam * diam * viscosity);
        force = v * (-3.0 * std::f64::consts::PI * diam * viscosity);
    }
    if density > 0.0 {
        let p4 = |x: f64| x * x * x * x;
        force.x -= 0.5 * density * bx[1] * bx[2] * v.x.abs() * v.x;
        force.y -= 0.5 * density * bx[0] * bx[2] * v.y.abs() * v.y;
        force.z -= 0.5 * density * bx[0] * bx[1] * v.z.abs() * v.z;
        torque.x -= density * bx[0] * (p4(bx[1]) + p4(bx[2])) * w.x.abs() * w.x / 64.0;
        torque.y -= density * bx[1] * (p4(bx[0]) + p4(bx[2])) * w.y.abs() * w.y / 64.0;
        torque.z -= density * bx[2] * (p4(bx[0]) + p4(bx[1])) * w.z.abs() * w.z / 64.0;
    }
    (torque, force)
}

/// −∂(torque, force)/∂(ω, v) of [`box_wrench_local`], diagonal in the inertial frame (MuJoCo
/// `mjd_inertiaBoxFluid`: π β d³, 3π β d, and 2 × the quadratic coefficients × |velocity|); rows ω_x, ω_y,
/// ω_z, v_x, v_y, v_z. Each entry is non-negative.
fn box_damping_local(viscosity: f64, density: f64, bx: &[f64; 3], w: &Vector3<f64>, v: &Vector3<f64>) -> [f64; 6] {
    let mut c = [0.0; 6];
    if viscosity > 0.0 {
        let diam = (bx[0] + bx[1] + bx[2]) / 3.0;
        let ang = std::f64::consts::PI * diam * diam * diam * viscosity;
        let lin = 3.0 * std::f64::consts::PI * diam * viscosity;
        c = [ang, ang, ang, lin, lin, lin];
    }
    if density > 0.0 {
        let p4 = |x: f64| x * x * x * x;
        c[0] += density * bx[0] * (p4(bx[1]) + p4(bx[2])) / 64.0 * 2.0 * w.x.abs();
        c[1] += density * bx[1] * (p4(bx[0]) + p4(bx[2])) / 64.0 * 2.0 * w.y.abs();
        c[2] += density * bx[2] * (p4(bx[0]) + p4(bx[1])) / 64.0 * 2.0 * w.z.abs();
        c[3] += 0.5 * density * bx[1] * bx[2] * 2.0 * v.x.abs();
        c[4] += 0.5 * density * bx[0] * bx[2] * 2.0 * v.y.abs();
        c[5] += 0.5 * density * bx[0] * bx[1] * 2.0 * v.z.abs();
    }
    c
}

/// Whether the model has fluid forces (MuJoCo `mj_passive`: viscosity or density positive).
pub(crate) fn has_fluid(model: &Model) -> bool {
    model.opt.viscosity > 0.0 || model.opt.density_kg_per_m3 > 0.0
}

/// Add the inertia-box fluid forces of every moving body to `qfrc_passive` (velocity stage, after the bias
/// forces, whose velocity pass fills `cvel`; MuJoCo `mj_fluid` → `mj_inertiaBoxFluidModel`, applied at the
/// centre of mass as `mj_applyFT`). Nothing to do when viscosity and density are 0.
pub fn fluid_forces(model: &Model, data: &mut Data) {
    if !has_fluid(model) {
        return;
    }
    let (beta, rho) = (model.opt.viscosity, model.opt.density_kg_per_m3);
    for k in 0..data.moving.len() {
        let b = data.moving[k];
        let inertial = &model.bodies[b].inertial;
        if inertial.mass_kg < MINVAL {
            continue;
        }
        let bx = inertia_box_m(&inertial.principal_inertia_kg_m2, inertial.mass_kg);
        let r = inertial_frame(model, data, b);
        let (w, v) = local_velocity(model, data, b, &r);
        let (torque, force) = box_wrench_local(beta, rho, &bx, &w, &v);
        let (torque, force) = (r * torque, r * force);
        let com = data.xipos[b];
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

/// Column of DoF `d` of a body's Jacobian at its centre of mass `com`, in the inertial frame `r`: (rotation,
/// translation) rows, MuJoCo's `mj_jacBodyCom` rotated by `ximat`ᵀ.
fn local_jacobian_column(cdof: &Motion, com: &Vector3<f64>, r: &Matrix3<f64>) -> [f64; 6] {
    let a = r.transpose() * cdof.ang;
    let l = r.transpose() * cdof.point_velocity(com);
    [a.x, a.y, a.z, l.x, l.y, l.z]
}

/// Visit −∂qfrc_fluid/∂q̇ = Σ_bodies Jᵀ C J (C = [`box_damping_local`], J the body's Jacobian at its centre of
/// mass in its inertial frame; MuJoCo `mjd_passive_vel` → `mjd_inertiaBoxFluid`, which implicitfast includes):
/// `add(i, n, j, value)` for each DoF `i` and each `j`, the `n`-th DoF on its path to the root (j ≤ i; the
/// matrix is symmetric; `n` indexes the packed row of `i`). With `only` set, just that body's terms.
pub(crate) fn fluid_damping_derivative(
    model: &Model,
    data: &Data,
    only: Option<usize>,
    mut add: impl FnMut(usize, usize, usize, f64),
) {
    if !has_fluid(model) {
        return;
    }
    let (beta, rho) = (model.opt.viscosity, model.opt.density_kg_per_m3);
    for &b in &data.moving {
        if only.is_some_and(|o| o != b) {
            continue;
        }
        let inertial = &model.bodies[b].inertial;
        if inertial.mass_kg < MINVAL {
            continue;
        }
        let Some(last) = data.body_last_dof[b] else { continue };
        let bx = inertia_box_m(&inertial.principal_inertia_kg_m2, inertial.mass_kg);
        let r = inertial_frame(model, data, b);
        let (w, v) = local_velocity(model, data, b, &r);
        let c = box_damping_local(beta, rho, &bx, &w, &v);
        let com = data.xipos[b];
        for &i in data.paths.path(last) {
            let ji = local_jacobian_column(&data.cdof[i], &com, &r);
            for (n, &j) in data.paths.path(i).iter().enumerate() {
                let jj = local_jacobian_column(&data.cdof[j], &com, &r);
                let value: f64 = (0..6).map(|k| c[k] * ji[k] * jj[k]).sum();
                add(i, n, j, value);
            }
        }
    }
}
