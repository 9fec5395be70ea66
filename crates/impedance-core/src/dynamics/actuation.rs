//! Actuators and gravity compensation (MuJoCo's `mj_transmission`, `mj_fwdActuation` in `engine_forward.c` /
//! `engine_core_smooth.c`, `mj_gravcomp` in `engine_passive.c`), and the actuator part of the velocity derivative
//! the implicit integrator uses (`mjd_actuator_vel` in `engine_derivative.c`).
//!
//! Transmissions: a joint transmission has length gear·q and the constant moment row gear·e_dof, so no moment
//! matrix is stored; a tendon transmission has length gear·ten_length and moment row gear·ten_moment (the
//! tendon's, computed in the position stage by `tendon.rs`).

use super::Data;
use crate::Model;
use crate::model::{Actuator, BiasKind, GainKind, Transmission};

/// Actuator lengths (MuJoCo's `mj_transmission`): gear · q for a joint transmission. Position stage.
pub fn actuator_lengths(model: &Model, data: &mut Data) {
    for (a, act) in model.actuators.iter().enumerate() {
        data.actuator_length[a] = match act.transmission {
            Transmission::Joint(j) => act.gear * data.qpos[model.joints[j].qpos_adr],
            Transmission::Tendon(t) => act.gear * data.ten_length[t],
        };
    }
}

/// Actuator velocities (MuJoCo's `mj_fwdVelocity`): moment · q̇ = gear · q̇ for a joint transmission. Velocity
/// stage.
pub fn actuator_velocities(model: &Model, data: &mut Data) {
    for (a, act) in model.actuators.iter().enumerate() {
        data.actuator_velocity[a] = match act.transmission {
            Transmission::Joint(j) => act.gear * data.qvel[model.joints[j].dof],
            Transmission::Tendon(t) => act.gear * data.ten_velocity[t],
        };
    }
}

/// The control an actuator acts on: `ctrl` clamped to `ctrlrange` when limited (MuJoCo's `clampctrl`).
#[inline]
pub fn clamped_ctrl(act: &Actuator, ctrl: f64) -> f64 {
    match act.ctrlrange {
        Some((lo, hi)) => ctrl.clamp(lo, hi),
        None => ctrl,
    }
}

/// Scalar actuator force (MuJoCo's `mj_fwdActuation`, "Actuation model" in the docs): gain · u + bias with
/// gain = gainprm[0] (+ gainprm[1]·length + gainprm[2]·velocity when affine), bias = biasprm[0] +
/// biasprm[1]·length + biasprm[2]·velocity when affine, u the clamped control; clamped to `forcerange` when
/// limited.
#[inline]
pub fn actuator_force(act: &Actuator, ctrl: f64, length: f64, velocity: f64) -> f64 {
    let u = clamped_ctrl(act, ctrl);
    let (g, b) = (&act.gainprm, &act.biasprm);
    let gain = match act.gain {
        GainKind::Fixed => g[0],
        GainKind::Affine => g[0] + g[1] * length + g[2] * velocity,
    };
    let bias = match act.bias {
        BiasKind::None => 0.0,
        BiasKind::Affine => b[0] + b[1] * length + b[2] * velocity,
    };
    let force = gain * u + bias;
    match act.forcerange {
        Some((lo, hi)) => force.clamp(lo, hi),
        None => force,
    }
}

/// ∂force/∂velocity of an actuator's affine terms at control `ctrl`: biasprm[2] + gainprm[2] · u (u clamped).
#[inline]
fn force_velocity_derivative(act: &Actuator, ctrl: f64) -> f64 {
    let mut d = 0.0;
    if act.bias == BiasKind::Affine {
        d += act.biasprm[2];
    }
    if act.gain == GainKind::Affine {
        d += act.gainprm[2] * clamped_ctrl(act, ctrl);
    }
    d
}

/// Actuation stage (MuJoCo's `mj_fwdActuation`): actuator forces, qfrc_actuator = momentᵀ · force, plus the
/// gravity compensation of joints with `actuatorgravcomp`, then each joint's total clamped to its
/// `actuatorfrcrange`.
pub fn actuation(model: &Model, data: &mut Data) {
    data.qfrc_actuator.fill(0.0);
    for (a, act) in model.actuators.iter().enumerate() {
        let f = actuator_force(act, data.ctrl[a], data.actuator_length[a], data.actuator_velocity[a]);
        data.actuator_force[a] = f;
        match act.transmission {
            Transmission::Joint(j) => data.qfrc_actuator[model.joints[j].dof] += act.gear * f,
            Transmission::Tendon(t) => {
                let nv = model.nv;
                for (q, m) in data
                    .qfrc_actuator
                    .iter_mut()
                    .zip(&data.ten_moment[t * nv..(t + 1) * nv])
                {
                    *q += act.gear * m * f;
                }
            }
        }
    }
    if data.has_actgravcomp {
        for jnt in model.joints.iter().filter(|j| j.actgravcomp) {
            for d in jnt.dofs() {
                data.qfrc_actuator[d] += data.qfrc_gravcomp[d];
            }
        }
    }
    for jnt in &model.joints {
        if let Some((lo, hi)) = jnt.actfrcrange {
            data.qfrc_actuator[jnt.dof] = data.qfrc_actuator[jnt.dof].clamp(lo, hi);
        }
    }
}

/// Gravity compensation (MuJoCo's `mj_gravcomp`, `engine_passive.c`): qfrc_gravcomp = Σ_b J_b(xipos_b)ᵀ
/// (−gravcomp_b · m_b · g) over the bodies with gravcomp, each body's own mass at its own centre of mass; added
/// to `qfrc_passive` except on joints with `actuatorgravcomp` (those go to `qfrc_actuator` in [`actuation`]).
/// Velocity stage, after the joint springs and dampers.
pub fn gravcomp_forces(model: &Model, data: &mut Data) {
    if data.gravcomp_bodies.is_empty() {
        return;
    }
    data.qfrc_gravcomp.fill(0.0);
    let g = model.opt.gravity_m_per_s2;
    if g == nalgebra::Vector3::zeros() {
        return;
    }
    for &b in &data.gravcomp_bodies {
        let body = &model.bodies[b];
        let force_world = -g * (body.gravcomp * body.inertial.mass_kg);
        let Some(last) = data.body_last_dof[b] else { continue };
        let point = data.xipos[b];
        for &i in data.paths.path(last) {
            data.qfrc_gravcomp[i] += data.cdof[i].point_velocity(&point).dot(&force_world);
        }
    }
    for jnt in &model.joints {
        if !jnt.actgravcomp {
            for d in jnt.dofs() {
                data.qfrc_passive[d] += data.qfrc_gravcomp[d];
            }
        }
    }
}

/// Diagonal of −∂(qfrc_passive + qfrc_actuator)/∂q̇ per DoF, MuJoCo's −qDeriv of `implicitfast`
/// (`mjd_passive_vel` + `mjd_actuator_vel`): joint damping plus, per actuator, −gear² · (biasprm[2] +
/// gainprm[2] · u) of its affine terms (u the clamped control). As MuJoCo 4.0, an actuator whose force is clamped
/// by its `forcerange`, or whose joint's total is clamped by `actuatorfrcrange`, contributes nothing. A joint
/// transmission's moment row has one entry, so the derivative is diagonal and keeps M's sparsity. Tendon
/// transmissions and tendon dampers couple DoFs: [`add_tendon_damping_derivative`].
pub fn damping_derivative(model: &Model, data: &Data, out: &mut [f64]) {
    out[..model.nv].copy_from_slice(&data.dof_damping);
    for (a, act) in model.actuators.iter().enumerate() {
        if let Some((lo, hi)) = act.forcerange {
            let f = data.actuator_force[a];
            if f <= lo || f >= hi {
                continue;
            }
        }
        let Transmission::Joint(j) = act.transmission else {
            continue;
        };
        let jnt = &model.joints[j];
        if let Some((lo, hi)) = jnt.actfrcrange {
            let f = data.qfrc_actuator[jnt.dof];
            if f <= lo || f >= hi {
                continue;
            }
        }
        let dforce_dvel = force_velocity_derivative(act, data.ctrl[a]);
        out[jnt.dof] -= act.gear * act.gear * dforce_dvel;
    }
}

/// Add `scale` · (−∂(qfrc_passive + qfrc_actuator)/∂q̇) of the tendons to the packed matrix `packed` (M's
/// pattern, as `crba` writes it): c · Jᵀ J for each tendon with damping b (c = b, MuJoCo `mjd_passive_vel`) and
/// each actuator on a tendon (c = −gear² · ∂force/∂velocity of its affine terms, none while its force is clamped,
/// `mjd_actuator_vel`), J the tendon's moment row. As MuJoCo's `implicitfast`, which gathers its derivative into
/// M's sparsity, only the entries (i, j) with j on i's path to the root are kept: two fingers on sibling
/// branches keep their own diagonal terms and lose the coupling.
pub fn add_tendon_damping_derivative(model: &Model, data: &Data, scale: f64, packed: &mut [f64]) {
    let nv = model.nv;
    let mut add = |t: usize, c: f64| {
        if c == 0.0 {
            return;
        }
        let jac = &data.ten_moment[t * nv..(t + 1) * nv];
        for (i, &ji) in jac.iter().enumerate() {
            if ji == 0.0 {
                continue;
            }
            let row = data.paths.row(i);
            for (p, &j) in packed[row].iter_mut().zip(data.paths.path(i)) {
                *p += scale * c * ji * jac[j];
            }
        }
    };
    for (t, tendon) in model.tendons.iter().enumerate() {
        add(t, tendon.damping);
    }
    for (a, act) in model.actuators.iter().enumerate() {
        let Transmission::Tendon(t) = act.transmission else {
            continue;
        };
        if let Some((lo, hi)) = act.forcerange {
            let f = data.actuator_force[a];
            if f <= lo || f >= hi {
                continue;
            }
        }
        let dforce_dvel = force_velocity_derivative(act, data.ctrl[a]);
        add(t, -act.gear * act.gear * dforce_dvel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{Engine, forward};
    use crate::mjcf::{LoadOptions, load_str};
    use crate::sim::Simulator;
    use std::path::Path;

    fn model(xml: &str) -> Model {
        load_str(xml, "t.xml", Path::new("."), &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .model
    }

    /// A light pendulum under a stiff velocity servo (h·kv/I ≈ 3.9): explicit kv in Euler blows up, implicitfast
    /// damps it (MuJoCo's reason for implicitfast).
    const SERVO: &str = r#"<mujoco><option timestep="0.01" integrator="{i}"/><worldbody><body>
        <joint name="j" axis="0 1 0"/><geom size=".1" mass="1" pos="0.5 0 0"/></body></worldbody>
        <actuator><velocity joint="j" kv="100"/></actuator></mujoco>"#;

    #[test]
    fn implicitfast_is_implicit_in_the_servo_damping() {
        let run = |integrator: &str| {
            let mut e = Engine::new(model(&SERVO.replace("{i}", integrator)));
            e.set_state(0.0, &[0.0], &[1.0]);
            for _ in 0..50 {
                e.step();
            }
            e.qvel()[0].abs()
        };
        assert!(run("Euler") > 1e3, "Euler should blow up");
        assert!(run("implicitfast") < 1.0, "implicitfast should damp");
    }

    /// Force = gain·u + bias with the control and force clamps, and momentᵀ·force on the DoF; a saturated
    /// actuator contributes no velocity derivative.
    #[test]
    fn forces_clamp_and_saturated_actuators_drop_out_of_the_derivative() {
        let m = model(
            r#"<mujoco><worldbody><body><joint name="j" axis="0 1 0" damping="0.5"/>
            <geom size=".1" mass="1" pos="0.5 0 0"/></body></worldbody><actuator>
            <position joint="j" kp="10" kv="2" gear="2" ctrlrange="-1 1" forcerange="-3 3"/>
            <general joint="j" gaintype="affine" gainprm="1 0 -4" ctrlrange="0 2"/></actuator></mujoco>"#,
        );
        let mut d = Data::new(&m);
        d.qpos[0] = 0.1;
        d.qvel[0] = 0.2;
        d.ctrl.copy_from_slice(&[5.0, 3.0]);
        forward(&m, &mut d);
        // position: length 0.2, velocity 0.4, u = 1 → 10 − 2 − 0.8 = 7.2, clamped to 3
        assert_eq!(d.actuator_length[0], 0.2);
        assert_eq!(d.actuator_force[0], 3.0);
        // general: u = 2, gain 1 − 4 · 0.2 = 0.2 → 0.4
        assert!((d.actuator_force[1] - 0.4).abs() < 1e-15);
        assert!((d.qfrc_actuator[0] - (2.0 * 3.0 + 0.4)).abs() < 1e-15);
        let mut diag = vec![0.0; 1];
        damping_derivative(&m, &d, &mut diag);
        // joint damping 0.5, the saturated servo nothing, the general −(−4 · 2)
        assert!((diag[0] - (0.5 + 8.0)).abs() < 1e-15, "{diag:?}");
    }
}
