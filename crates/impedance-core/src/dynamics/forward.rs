//! The simulation step as named stages, in MuJoCo's order (`engine_forward.c`):
//! position → velocity → actuation → acceleration → constraint → integrate.

use super::Data;
use super::actuation::{actuation, actuator_lengths, actuator_velocities, gravcomp_forces};
use super::constraint::{instantiate_constraints, reference_constraints};
use super::contact::instantiate_contacts;
use super::crba::crba;
use super::factor::{factor_ltdl, solve_ltdl};
use super::fluid::fluid_forces;
use super::integrate::{euler, implicit_fast, rk4};
use super::kinematics::{body_kinematics, geom_kinematics, site_kinematics};
use super::rnea::{bias_forces, passive_forces};
use super::sensor::{sensor_acceleration, sensor_position, sensor_velocity};
use super::solver::solve_constraints;
use super::tendon::{tendon_kinematics, tendon_passive_forces, tendon_velocities};
use crate::Model;
use crate::model::Integrator;

/// Position stage: body and site kinematics, tendon lengths and moment arms, mass matrix and its factor,
/// collision detection (geom frames, then [`crate::collision::driver`]), the equality rows, which joint and
/// tendon limits are violated, and the contact rows. (A model that cannot collide skips the geom frames: only
/// drawing needs them, [`super::geom_kinematics`].)
pub fn fwd_position(model: &Model, data: &mut Data) {
    body_kinematics(model, data);
    site_kinematics(model, data);
    tendon_kinematics(model, data);
    crba(model, data);
    factor_ltdl(&data.paths, &data.qm, None, &mut data.qld);
    actuator_lengths(model, data);
    if data.collisions.capacity() > 0 {
        geom_kinematics(model, data);
        data.collisions.detect(model, &data.geom_xpos, &data.geom_xmat);
    }
    instantiate_constraints(model, data);
    instantiate_contacts(model, data);
}

/// Velocity stage: tendon and actuator velocities, Coriolis/centrifugal/gravity bias, passive spring-dampers of
/// joints and tendons, gravity compensation, constraint reference accelerations.
pub fn fwd_velocity(model: &Model, data: &mut Data) {
    tendon_velocities(model, data);
    actuator_velocities(model, data);
    bias_forces(model, data);
    passive_forces(model, data);
    tendon_passive_forces(model, data);
    fluid_forces(model, data);
    gravcomp_forces(model, data);
    reference_constraints(model, data);
}

/// Actuation stage: actuator forces gain · ctrl + bias (control and force clamped to their ranges) and their
/// generalised forces (see [`super::actuation`]).
pub fn fwd_actuation(model: &Model, data: &mut Data) {
    actuation(model, data);
}

/// Acceleration stage: smooth forces and the unconstrained acceleration q̈₀ = M⁻¹ qfrc_smooth.
pub fn fwd_acceleration(model: &Model, data: &mut Data) {
    for i in 0..model.nv {
        data.qfrc_smooth[i] = data.qfrc_passive[i] - data.qfrc_bias[i] + data.qfrc_applied[i] + data.qfrc_actuator[i];
    }
    data.qacc_smooth.copy_from_slice(&data.qfrc_smooth);
    solve_ltdl(&data.paths, &data.qld, &mut data.qacc_smooth);
}

/// Constraint stage: equality and limit forces and the constrained acceleration, then the check that it is sane.
pub fn fwd_constraint(model: &Model, data: &mut Data) {
    // the exact dual active-set solver for a step without contacts (a few limit, equality and friction rows:
    // its dense rows × rows problem is small); the primal Newton solver, MuJoCo's default, for a step with
    // contact rows (many rows, few of them coupled; and an elliptic cone is not a bound)
    let n = data.efc.n;
    let contacts = data.efc.kind[..n]
        .iter()
        .any(|k| matches!(k, super::constraint::RowKind::Contact(_)));
    if contacts || n > data.efc.dual_capacity() {
        super::newton::solve_newton(model, data);
    } else {
        solve_constraints(model, data);
    }
    check_acceleration(data);
}

/// MuJoCo's `mjWARN_BADQACC` threshold: an acceleration beyond this (or NaN/Inf) means the run has diverged.
pub const MAX_QACC: f64 = 1e10;

/// A diverged run: when, and what went wrong first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instability {
    pub time: f64,
    pub cause: InstabilityCause,
}

/// What stopped a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InstabilityCause {
    /// A DoF's acceleration is NaN, infinite or beyond [`MAX_QACC`]; `bad_ctrl` is the first actuator whose
    /// control was NaN or infinite, if any (MuJoCo's `mjWARN_BADCTRL`).
    Acceleration {
        dof: usize,
        qacc: f64,
        bad_ctrl: Option<usize>,
    },
    /// The collision stage found more contacts than the simulation keeps (`dropped` beyond `capacity`; MuJoCo's
    /// `mjWARN_CONTACTFULL`): the run stops rather than go on with contacts missing.
    ContactCapacity { found: usize, capacity: usize },
}

impl std::fmt::Display for Instability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.cause {
            InstabilityCause::Acceleration { dof, qacc, bad_ctrl } => {
                write!(
                    f,
                    "simulation diverged at t = {:.4} s: acceleration of DoF {dof} is {qacc:e}",
                    self.time
                )?;
                if let Some(a) = bad_ctrl {
                    write!(f, " (control of actuator {a} is not finite)")?;
                }
                Ok(())
            }
            InstabilityCause::ContactCapacity { found, capacity } => write!(
                f,
                "simulation stopped at t = {:.4} s: {found} contacts found, more than the capacity of {capacity} \
                 (raise the scenario's contact_capacity)",
                self.time
            ),
        }
    }
}

/// Record the first instability (kept until [`Data::clear_instability`]); the state is left as it is, so the
/// caller can stop and keep what it recorded.
fn check_acceleration(data: &mut Data) {
    if data.instability.is_some() {
        return;
    }
    let dropped = data.collisions.dropped();
    if dropped > 0 {
        let capacity = data.collisions.capacity();
        data.instability = Some(Instability {
            time: data.time,
            cause: InstabilityCause::ContactCapacity {
                found: capacity + dropped,
                capacity,
            },
        });
        return;
    }
    if let Some((dof, &qacc)) = data
        .qacc
        .iter()
        .enumerate()
        .find(|(_, a)| !a.is_finite() || a.abs() > MAX_QACC)
    {
        let bad_ctrl = data.ctrl.iter().position(|u| !u.is_finite());
        data.instability = Some(Instability {
            time: data.time,
            cause: InstabilityCause::Acceleration { dof, qacc, bad_ctrl },
        });
    }
}

/// Forward dynamics at the current state and controls (`mj_forward`), with each stage's sensors after it.
pub fn forward(model: &Model, data: &mut Data) {
    fwd_position(model, data);
    sensor_position(model, data);
    fwd_velocity(model, data);
    sensor_velocity(model, data);
    fwd_actuation(model, data);
    fwd_acceleration(model, data);
    fwd_constraint(model, data);
    sensor_acceleration(model, data);
}

/// [`forward`] without the sensors (MuJoCo's `mj_forwardSkip` with `skipsensor`): the Runge-Kutta stages.
pub(crate) fn forward_skip_sensors(model: &Model, data: &mut Data) {
    fwd_position(model, data);
    fwd_velocity(model, data);
    fwd_actuation(model, data);
    fwd_acceleration(model, data);
    fwd_constraint(model, data);
}

/// `mj_step1`: everything that depends on position and velocity, so a controller can read M, J and bias (and
/// the position and velocity sensors).
pub fn step1(model: &Model, data: &mut Data) {
    fwd_position(model, data);
    sensor_position(model, data);
    fwd_velocity(model, data);
    sensor_velocity(model, data);
}

/// `mj_step2`: actuation, acceleration, constraints and the acceleration sensors, then integrate one timestep.
pub fn step2(model: &Model, data: &mut Data) {
    fwd_actuation(model, data);
    fwd_acceleration(model, data);
    fwd_constraint(model, data);
    sensor_acceleration(model, data);
    integrate(model, data);
}

/// One full step (`mj_step`).
pub fn step(model: &Model, data: &mut Data) {
    forward(model, data);
    integrate(model, data);
}

fn integrate(model: &Model, data: &mut Data) {
    match model.opt.integrator {
        Integrator::Euler => euler(model, data),
        Integrator::Rk4 => rk4(model, data),
        Integrator::ImplicitFast => implicit_fast(model, data),
    }
}
