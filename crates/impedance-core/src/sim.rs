//! The simulation interface shared by our engine ([`crate::dynamics::Engine`]) and the optional MuJoCo backend
//! (`impedance_lab::mujoco::MujocoSim`, feature `mujoco` of the app crate), so tests and benchmarks drive both the same way.
//!
//! Conventions (MuJoCo's): matrices are row-major `&[f64]`; a site/body Jacobian is 3×nv (linear, `jacp`) and
//! 3×nv (angular, `jacr`) in the world frame; rotation matrices are 3×3 row-major (`xmat`).
//! A step is split as in MuJoCo: [`Simulator::step1`] computes everything that depends on position and velocity
//! (kinematics, M, bias); the caller then sets controls from that state; [`Simulator::step2`] applies actuation,
//! solves for accelerations with constraints and integrates.

pub trait Simulator {
    fn nq(&self) -> usize;
    fn nv(&self) -> usize;
    fn nu(&self) -> usize;
    /// Simulated time in seconds.
    fn time(&self) -> f64;
    fn qpos(&self) -> &[f64];
    fn qvel(&self) -> &[f64];
    /// Set the state (and time), then recompute position- and velocity-dependent quantities (as `mj_forward`).
    fn set_state(&mut self, time: f64, qpos: &[f64], qvel: &[f64]);
    fn set_ctrl(&mut self, ctrl: &[f64]);
    /// Position/velocity stages: kinematics, Jacobians, mass matrix, bias forces (`mj_step1`).
    fn step1(&mut self);
    /// Actuation, acceleration, constraints, integration (`mj_step2`). With the RK4 integrator our engine runs
    /// RK4 here too, where MuJoCo's `mj_step2` falls back to Euler; the report's model uses Euler.
    fn step2(&mut self);
    /// `step1` then `step2` with the controls already set.
    fn step(&mut self) {
        self.step1();
        self.step2();
    }
    /// Body frame pose in the world: position and row-major rotation matrix.
    fn body_pose(&self, body: usize) -> ([f64; 3], [f64; 9]);
    fn site_pose(&self, site: usize) -> ([f64; 3], [f64; 9]);
    /// World-frame site Jacobian (`mj_jacSite`): `jacp` and `jacr` are 3×nv row-major.
    fn site_jacobian(&self, site: usize, jacp: &mut [f64], jacr: &mut [f64]);
    /// Dense joint-space mass matrix, nv×nv row-major.
    fn mass_matrix(&self, out: &mut [f64]);
    /// Coriolis, centrifugal and gravity forces (`qfrc_bias`), length nv.
    fn bias(&self) -> &[f64];
    /// Passive joint forces: springs and dampers (`qfrc_passive`), length nv.
    fn passive(&self) -> &[f64];
    /// Acceleration computed by the last `step2`/`forward`, length nv.
    fn qacc(&self) -> &[f64];
}
