//! Seeded random states in MuJoCo's qpos/qvel layout for the cross-checks: limited hinges and slides inside
//! their range, unlimited ones within ±π, unit quaternions uniform on the sphere for ball and free joints, free
//! positions within ±1 m, velocities within ±`vel_max`.
#![allow(dead_code)]
#![cfg(feature = "mujoco")]

use impedance_lab::mujoco::JointInfo;

/// MuJoCo's `mjtJoint` values.
pub const FREE: i32 = 0;
pub const BALL: i32 = 1;

/// A uniformly random unit quaternion (w, x, y, z): a normalised 4-D Gaussian.
pub fn unit_quaternion(rng: &mut fastrand::Rng) -> [f64; 4] {
    loop {
        // Box-Muller pairs
        let mut q = [0.0; 4];
        for pair in q.chunks_mut(2) {
            let (u1, u2) = (rng.f64().max(1e-300), rng.f64());
            let r = (-2.0 * u1.ln()).sqrt();
            pair[0] = r * (std::f64::consts::TAU * u2).cos();
            pair[1] = r * (std::f64::consts::TAU * u2).sin();
        }
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 1e-6 {
            return q.map(|x| x / n);
        }
    }
}

/// One random state for a model with these joints.
pub fn random_state(
    joints: &[JointInfo],
    nq: usize,
    nv: usize,
    vel_max: f64,
    rng: &mut fastrand::Rng,
) -> (Vec<f64>, Vec<f64>) {
    let mut qpos = vec![0.0; nq];
    for j in joints {
        let a = j.qpos_adr;
        match j.kind {
            FREE => {
                for x in &mut qpos[a..a + 3] {
                    *x = rng.f64() * 2.0 - 1.0;
                }
                qpos[a + 3..a + 7].copy_from_slice(&unit_quaternion(rng));
            }
            BALL => qpos[a..a + 4].copy_from_slice(&unit_quaternion(rng)),
            _ => {
                let (lo, hi) = j.range.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
                qpos[a] = lo + (hi - lo) * rng.f64();
            }
        }
    }
    let qvel = (0..nv).map(|_| (rng.f64() * 2.0 - 1.0) * vel_max).collect();
    (qpos, qvel)
}
