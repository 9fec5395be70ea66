//! Each controller term on the real Baxter model does what its equation promises: the impedance springs are minus
//! the gradient of their potentials and the dampers −B(velocity error) through J; OSC makes the site accelerate
//! as commanded; det(J M⁻¹ Jᵀ) collapses as the arm straightens; bad names and gains are refused; `compute`
//! does not allocate.

use impedance_lab::Model;
use impedance_lab::control::{
    Arm, ArmController, ControlError, OscInverse, PerTerm, Targets, TermKind, axis_angle, check_spd, check_spd3,
    orientation_error,
};
use impedance_lab::dynamics::{self, Data, Engine};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::sim::Simulator;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

/// The report's Fig. 3 right-arm posture, right_s0 … right_w2.
const FIG3_RIGHT: [f64; 7] = [-0.511, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017];

fn model() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/baxter/baxter.xml");
    load_file(&path, &LoadOptions::default()).expect("Baxter loads").model
}

/// An engine at the Fig. 3 right-arm posture with velocity `qvel` (zero if None), after `step1`.
fn engine_at(model: Model, arm: &Arm, posture: &[f64; 7], qvel: Option<&[f64]>) -> Engine {
    let mut engine = Engine::new(model);
    let mut qpos = engine.model.qpos0();
    for (k, &a) in arm.qpos.iter().enumerate() {
        qpos[a] = posture[k];
    }
    let zero = vec![0.0; engine.model.nv];
    engine.set_state(0.0, &qpos, qvel.unwrap_or(&zero));
    engine.step1();
    engine
}

fn spd3(seed: u64, scale: f64) -> Matrix3<f64> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let a = Matrix3::from_fn(|_, _| rng.f64() - 0.5);
    (a * a.transpose() + Matrix3::identity()) * scale
}

fn spd(n: usize, seed: u64, scale: f64) -> DMatrix<f64> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let a = DMatrix::from_fn(n, n, |_, _| rng.f64() - 0.5);
    (&a * a.transpose() + DMatrix::identity(n, n)) * scale
}

fn rot(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle).matrix()
}

/// Site pose after re-running forward kinematics with arm joint `k` moved by `dq`.
fn site_pose_moved(model: &Model, data: &Data, arm: &Arm, k: usize, dq: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let mut d = data.clone();
    d.qpos[arm.qpos[k]] += dq;
    dynamics::forward_kinematics(model, &mut d);
    (d.site_xpos[arm.site], d.site_xmat[arm.site])
}

fn targets<'a>(q0: &'a [f64], qd0: &'a [f64]) -> Targets<'a> {
    Targets {
        q0,
        qd0,
        p0: Vector3::zeros(),
        v0: Vector3::zeros(),
        a0: Vector3::zeros(),
        r_d: Matrix3::identity(),
    }
}

fn only(ctl: &mut ArmController, term: TermKind) {
    ctl.enabled = PerTerm::default();
    ctl.set_enabled(term, true);
}

/// Dense site Jacobians (3×nv) through the `Simulator` interface, independent of the controller's own.
fn dense_jacobians(engine: &Engine, site: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let nv = engine.model.nv;
    let (mut jp, mut jr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    engine.site_jacobian(site, &mut jp, &mut jr);
    (DMatrix::from_row_slice(3, nv, &jp), DMatrix::from_row_slice(3, nv, &jr))
}

#[test]
fn spring_terms_are_minus_the_gradient_of_their_potentials() {
    let model = model();
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let engine = engine_at(model.clone(), &arm, &FIG3_RIGHT, None);
    let (model, data) = (&engine.model, &engine.data);
    let mut ctl = ArmController::new(arm.clone(), model);
    let n = 7;
    let q0: Vec<f64> = FIG3_RIGHT
        .iter()
        .enumerate()
        .map(|(i, q)| q + 0.1 * (i as f64 - 3.0))
        .collect();
    let zero = vec![0.0; n];
    let p_now = data.site_xpos[arm.site];
    let r_now = data.site_xmat[arm.site];
    let mut t = targets(&q0, &zero);
    t.p0 = p_now + Vector3::new(0.05, -0.08, 0.03);
    t.r_d = r_now * rot([0.3, -0.5, 0.8], 0.9);
    ctl.gains.joint.stiffness = spd(n, 1, 30.0);
    ctl.gains.joint.damping = spd(n, 2, 5.0);
    ctl.gains.position.stiffness = spd3(3, 400.0);
    ctl.gains.position.damping = spd3(4, 10.0);
    ctl.gains.orientation.stiffness = 7.0;
    ctl.gains.orientation.damping = 3.0;
    let kq = ctl.gains.joint.stiffness.clone();
    let kp = ctl.gains.position.stiffness;
    let k_theta = ctl.gains.orientation.stiffness;
    let v_joint = |q: &[f64]| {
        let e = DVector::from_fn(n, |i, _| q0[i] - q[i]);
        0.5 * (e.transpose() * &kq * &e)[(0, 0)]
    };
    let v_position = |p: &Vector3<f64>| 0.5 * ((t.p0 - p).transpose() * kp * (t.p0 - p))[(0, 0)];
    let v_orientation = |r: &Matrix3<f64>| 0.5 * k_theta * axis_angle(&(r.transpose() * t.r_d)).0.powi(2);
    let h = 1e-6;
    for term in [TermKind::Joint, TermKind::Position, TermKind::Orientation] {
        only(&mut ctl, term);
        ctl.validate().expect("gains valid");
        ctl.compute(model, data, &t);
        for k in 0..n {
            let grad = match term {
                TermKind::Joint => {
                    let (mut qp, mut qm) = (FIG3_RIGHT.to_vec(), FIG3_RIGHT.to_vec());
                    qp[k] += h;
                    qm[k] -= h;
                    (v_joint(&qp) - v_joint(&qm)) / (2.0 * h)
                }
                TermKind::Position => {
                    let (pp, _) = site_pose_moved(model, data, &arm, k, h);
                    let (pm, _) = site_pose_moved(model, data, &arm, k, -h);
                    (v_position(&pp) - v_position(&pm)) / (2.0 * h)
                }
                _ => {
                    let (_, rp) = site_pose_moved(model, data, &arm, k, h);
                    let (_, rm) = site_pose_moved(model, data, &arm, k, -h);
                    (v_orientation(&rp) - v_orientation(&rm)) / (2.0 * h)
                }
            };
            let tau = ctl.term(term)[k];
            assert!(
                (tau + grad).abs() < 1e-6 * (1.0 + grad.abs()),
                "{} joint {k}: τ {tau} vs −∂V/∂q {}",
                term.name(),
                -grad
            );
            assert_eq!(ctl.tau[k], tau, "only {} is on", term.name());
        }
        for other in TermKind::ALL.iter().filter(|&&o| o != term) {
            assert!(ctl.term(*other).iter().all(|&x| x == 0.0));
        }
    }
    // θ is large enough here that the gradient of k_θ(1 − cos θ) (a factor sin θ / θ smaller) would fail
    assert!(axis_angle(&(r_now.transpose() * t.r_d)).0 > 0.5);
}

#[test]
fn damper_terms_are_minus_b_times_the_velocity_error_through_j() {
    let model = model();
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let nv = model.nv;
    let mut rng = fastrand::Rng::with_seed(9);
    let qvel: Vec<f64> = (0..nv).map(|_| rng.f64() * 2.0 - 1.0).collect();
    let engine = engine_at(model, &arm, &FIG3_RIGHT, Some(&qvel));
    let (model, data) = (&engine.model, &engine.data);
    let (jp, jr) = dense_jacobians(&engine, arm.site);
    let qd = DVector::from_column_slice(&qvel);
    let n = 7;
    let mut ctl = ArmController::new(arm.clone(), model);
    let qd0: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64).sin()).collect();
    let mut t = targets(&FIG3_RIGHT, &qd0);
    t.p0 = data.site_xpos[arm.site];
    t.r_d = data.site_xmat[arm.site];
    t.v0 = Vector3::new(0.1, -0.2, 0.05);
    let bq = spd(n, 5, 4.0);
    let bp = spd3(6, 8.0);
    let b_theta = 2.5;
    ctl.gains.joint.damping = bq.clone();
    ctl.gains.position.damping = bp;
    ctl.gains.orientation.damping = b_theta;
    // K = 0 (and p, R on target): only the dampers act
    ctl.enabled = PerTerm {
        joint: true,
        position: true,
        orientation: true,
        ..PerTerm::default()
    };
    ctl.compute(model, data, &t);
    let qd_arm = DVector::from_fn(n, |k, _| qvel[arm.dofs[k]]);
    let joint = -(&bq * (qd_arm - DVector::from_column_slice(&qd0)));
    let pdot = &jp * &qd;
    let f = -(bp * (Vector3::new(pdot[0], pdot[1], pdot[2]) - t.v0));
    let omega = &jr * &qd;
    let m = -(Vector3::new(omega[0], omega[1], omega[2]) * b_theta);
    for k in 0..n {
        let d = arm.dofs[k];
        let position = jp[(0, d)] * f[0] + jp[(1, d)] * f[1] + jp[(2, d)] * f[2];
        let orientation = jr[(0, d)] * m[0] + jr[(1, d)] * m[1] + jr[(2, d)] * m[2];
        for (term, want) in [
            (TermKind::Joint, joint[k]),
            (TermKind::Position, position),
            (TermKind::Orientation, orientation),
        ] {
            let got = ctl.term(term)[k];
            assert!(
                (got - want).abs() < 1e-12 * (1.0 + want.abs()),
                "{} {k}: {got} vs {want}",
                term.name()
            );
        }
        let sum = joint[k] + position + orientation;
        assert!((ctl.tau[k] - sum).abs() < 1e-12 * (1.0 + sum.abs()), "sum {k}");
    }
    assert!((ctl.diagnostics.v - Vector3::new(pdot[0], pdot[1], pdot[2])).norm() < 1e-13);
    assert!(ctl.diagnostics.theta.abs() < 1e-12 && ctl.diagnostics.ori_err < 1e-12);
}

/// Site acceleration J q̈ + J̇q̇ after applying the controller's torques, limits off.
fn site_acceleration(engine: &mut Engine, ctl: &ArmController) -> Vector3<f64> {
    let mut ctrl = vec![0.0; engine.model.nu()];
    ctl.apply(&mut ctrl);
    engine.set_ctrl(&ctrl);
    let (model, data) = (&engine.model, &mut engine.data);
    dynamics::fwd_actuation(model, data);
    dynamics::fwd_acceleration(model, data);
    dynamics::fwd_constraint(model, data);
    let (jp, _) = dense_jacobians(engine, ctl.arm.site);
    let qacc = &jp * DVector::from_column_slice(&engine.data.qacc);
    let (jdqd, _) = dynamics::site_jacdot_qdot(&engine.model, &engine.data, ctl.arm.site);
    Vector3::new(qacc[0], qacc[1], qacc[2]) + jdqd
}

#[test]
fn osc_gives_the_site_the_commanded_acceleration() {
    let mut model = model();
    model.opt.limit_enabled = false;
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let nv = model.nv;
    let mut rng = fastrand::Rng::with_seed(21);
    let moving: Vec<f64> = (0..nv).map(|_| rng.f64() * 2.0 - 1.0).collect();
    let zero7 = [0.0; 7];
    for qvel in [None, Some(&moving[..])] {
        let mut engine = engine_at(model.clone(), &arm, &FIG3_RIGHT, qvel);
        let mut ctl = ArmController::new(arm.clone(), &model);
        only(&mut ctl, TermKind::OperationalSpace);
        let mut t = targets(&FIG3_RIGHT, &zero7);
        t.a0 = Vector3::new(0.7, -1.3, 2.1);
        // K_o = B_o = 0: p̈ = p̈₀
        ctl.compute(&engine.model, &engine.data, &t);
        let acc = site_acceleration(&mut engine, &ctl);
        assert!(
            (acc - t.a0).norm() < 1e-8,
            "moving {}: p̈ {acc} vs {}",
            qvel.is_some(),
            t.a0
        );
        // with gains: p̈ = p̈₀ + K_o (p₀ − p) + B_o (ṗ₀ − ṗ)
        let mut engine = engine_at(model.clone(), &arm, &FIG3_RIGHT, qvel);
        ctl.gains.osc.stiffness = spd3(7, 50.0);
        ctl.gains.osc.damping = spd3(8, 7.0);
        ctl.validate().expect("gains valid");
        t.p0 = engine.data.site_xpos[arm.site] + Vector3::new(0.02, 0.01, -0.03);
        t.v0 = Vector3::new(0.1, 0.0, -0.1);
        ctl.compute(&engine.model, &engine.data, &t);
        let d = &ctl.diagnostics;
        let want = t.a0 + ctl.gains.osc.stiffness * (t.p0 - d.p) + ctl.gains.osc.damping * (t.v0 - d.v);
        let acc = site_acceleration(&mut engine, &ctl);
        assert!((acc - want).norm() < 1e-8 * want.norm(), "p̈ {acc} vs {want}");
        assert!(ctl.tau.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn det_lambda_inv_is_positive_and_collapses_as_the_arm_straightens() {
    let model = model();
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let zero7 = [0.0; 7];
    let t = targets(&FIG3_RIGHT, &zero7);
    let det_at = |posture: &[f64; 7]| {
        let engine = engine_at(model.clone(), &arm, posture, None);
        let mut ctl = ArmController::new(arm.clone(), &engine.model);
        ctl.compute(&engine.model, &engine.data, &t);
        ctl.diagnostics.det_lambda_inv
    };
    let regular = det_at(&FIG3_RIGHT);
    assert!(regular > 0.0, "det {regular}");
    // straighten: shoulder s1, elbow e1 and wrist w1 scaled towards 0. det falls monotonically to s = 0.1, by
    // ~600×; at s = 0 exactly the joint offsets of Baxter keep it a little above that minimum.
    let scaled = |s: f64| {
        let mut q = FIG3_RIGHT;
        for k in [1, 3, 5] {
            q[k] *= s;
        }
        det_at(&q)
    };
    let dets: Vec<f64> = [1.0, 0.75, 0.5, 0.25, 0.1].into_iter().map(scaled).collect();
    assert!(
        dets.windows(2).all(|w| w[1] < w[0]),
        "det should fall as the arm straightens: {dets:?}"
    );
    assert!(dets[4] < 2e-3 * regular, "nearly stretched: {dets:?}");
    let stretched = scaled(0.0);
    assert!(
        stretched > 0.0 && stretched < 2e-2 * regular,
        "stretched det {stretched} vs {regular}"
    );
    // Λ from the damped inverse stays finite where the exact one is huge
    let engine = engine_at(model.clone(), &arm, &[0.0; 7], None);
    let mut ctl = ArmController::new(arm.clone(), &engine.model);
    only(&mut ctl, TermKind::OperationalSpace);
    ctl.gains.osc.inverse = OscInverse::Damped { lambda: 0.1 };
    ctl.compute(&engine.model, &engine.data, &t);
    assert!(ctl.tau.iter().all(|x| x.is_finite()));
}

#[test]
fn arm_new_names_what_is_missing() {
    let model = model();
    let left = Arm::from_site(&model, "left", "left_ee").expect("left arm");
    assert_eq!(left.dofs.len(), 7);
    assert_eq!(
        model
            .joints
            .iter()
            .find(|j| j.dof == left.dofs[0])
            .map(|j| j.name.as_str()),
        Some("left_s0")
    );
    assert_eq!(model.actuators[left.actuators[6]].name, "motor_left_w2");
    match Arm::from_joints(&model, "middle", &["middle_s0".to_string()], "right_ee") {
        Err(e @ ControlError::MissingJoint { .. }) => assert!(e.to_string().contains("middle_s0"), "{e}"),
        other => panic!("expected a missing joint, got {other:?}"),
    }
    match Arm::from_site(&model, "right", "right_hand") {
        Err(e @ ControlError::MissingSite { .. }) => assert!(e.to_string().contains("right_hand"), "{e}"),
        other => panic!("expected a missing site, got {other:?}"),
    }
    let mut no_motor = model.clone();
    let w1 = model.joint_id("right_w1").expect("joint");
    no_motor.actuators.retain(|a| a.joint() != Some(w1));
    match Arm::from_site(&no_motor, "right", "right_ee") {
        Err(e @ ControlError::MissingMotor { .. }) => assert!(e.to_string().contains("right_w1"), "{e}"),
        other => panic!("expected a missing motor, got {other:?}"),
    }
}

#[test]
fn gain_checks_name_the_field_and_the_value() {
    let good = DMatrix::from_diagonal_element(7, 7, 50.0);
    check_spd("right.joint.stiffness", &good).expect("50 I is SPD");
    let mut skew = good.clone();
    skew[(0, 1)] = 1.0;
    let e = check_spd("right.joint.stiffness", &skew).unwrap_err();
    assert!(matches!(e, ControlError::NotSymmetric { i: 0, j: 1, .. }), "{e}");
    assert!(
        e.to_string().starts_with("right.joint.stiffness") && e.to_string().contains('1'),
        "{e}"
    );
    let mut indefinite = good.clone();
    indefinite[(3, 3)] = -2.0;
    let e = check_spd("right.joint.damping", &indefinite).unwrap_err();
    assert!(
        e.to_string().contains("right.joint.damping") && e.to_string().contains("-2"),
        "{e}"
    );
    let mut nan = good.clone();
    nan[(2, 4)] = f64::NAN;
    let e = check_spd("left.joint.stiffness", &nan).unwrap_err();
    assert!(
        e.to_string().contains("left.joint.stiffness") && e.to_string().contains("NaN"),
        "{e}"
    );
    let e = check_spd3("right.position.stiffness", &Matrix3::zeros()).unwrap_err();
    assert!(matches!(e, ControlError::NotPositiveDefinite { .. }), "{e}");

    // through the controller: only enabled terms are checked, and errors carry the arm's name
    let model = model();
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let mut ctl = ArmController::new(arm, &model);
    ctl.validate().expect("nothing enabled, nothing to check");
    ctl.set_enabled(TermKind::Orientation, true);
    ctl.gains.orientation.stiffness = 5.0;
    ctl.gains.orientation.damping = -1.0;
    let e = ctl.validate().unwrap_err();
    assert!(
        e.to_string().contains("right.orientation.damping") && e.to_string().contains("-1"),
        "{e}"
    );
    ctl.gains.orientation.damping = 7.0;
    ctl.validate().expect("k_θ = 5, b_θ = 7");
    ctl.set_enabled(TermKind::Joint, true);
    ctl.gains.joint.stiffness = DMatrix::identity(6, 6);
    let e = ctl.validate().unwrap_err();
    assert!(matches!(e, ControlError::WrongShape { n: 7, .. }) && e.to_string().contains("right.joint.stiffness"));
    ctl.set_enabled(TermKind::Joint, false);
    ctl.set_enabled(TermKind::OperationalSpace, true);
    ctl.gains.osc.stiffness = Matrix3::identity() * 50.0;
    ctl.gains.osc.damping = Matrix3::identity() * 7.0;
    ctl.gains.osc.inverse = OscInverse::Damped { lambda: 0.0 };
    let e = ctl.validate().unwrap_err();
    assert!(e.to_string().contains("right.osc.inverse.lambda"), "{e}");
}

#[test]
fn orientation_error_reported_is_frobenius() {
    let r = rot([0.0, 0.0, 1.0], 0.5);
    let want = (4.0 * (1.0 - 0.5f64.cos())).sqrt();
    assert!((orientation_error(&Matrix3::identity(), &r) - want).abs() < 1e-14);
}

// ---- no allocation in compute ------------------------------------------------------------------------------

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator unchanged; only counts calls (per thread, so parallel tests do not
// disturb each other).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn compute_and_apply_do_not_allocate() {
    let model = model();
    let arm = Arm::from_site(&model, "right", "right_ee").expect("right arm");
    let mut engine = engine_at(model, &arm, &FIG3_RIGHT, None);
    let mut ctl = ArmController::new(arm, &engine.model);
    ctl.enabled = PerTerm::from_fn(|t| t != TermKind::Gravity);
    ctl.gains.joint.stiffness = DMatrix::identity(7, 7) * 5.0;
    ctl.gains.joint.damping = DMatrix::identity(7, 7) * 7.0;
    ctl.gains.position.stiffness = Matrix3::identity() * 60.0;
    ctl.gains.position.damping = Matrix3::identity() * 10.0;
    ctl.gains.orientation.stiffness = 5.0;
    ctl.gains.orientation.damping = 7.0;
    ctl.gains.osc.stiffness = Matrix3::identity() * 50.0;
    ctl.gains.osc.damping = Matrix3::identity() * 7.0;
    ctl.gains.osc.inverse = OscInverse::Damped { lambda: 0.05 };
    let zero7 = [0.0; 7];
    let mut t = targets(&FIG3_RIGHT, &zero7);
    t.p0 = engine.data.site_xpos[ctl.arm.site];
    t.r_d = engine.data.site_xmat[ctl.arm.site];
    let mut ctrl = vec![0.0; engine.model.nu()];
    let before = ALLOCATIONS.with(Cell::get);
    for i in 0..500 {
        engine.step1();
        t.p0.y += 1e-4 * (i as f64).cos();
        ctl.compute(&engine.model, &engine.data, &t);
        ctrl.fill(0.0);
        ctl.apply(&mut ctrl);
        engine.set_ctrl(&ctrl);
        engine.step2();
    }
    let n = ALLOCATIONS.with(Cell::get) - before;
    assert_eq!(n, 0, "{n} heap allocations in 500 controlled steps");
    assert!(ctl.tau.iter().all(|x| x.is_finite()) && engine.data.instability.is_none());
}
