//! The end-effector ellipsoids (`analysis::ellipsoids`) equal their definitions: on a planar 2-link arm on a
//! vertical slide, the closed forms of J, J Jᵀ (Yoshikawa's w = l₁ l₂ |sin q₂|), Λ and K_x (joint term alone:
//! J⁻ᵀ K_q J⁻¹; position term alone: K_p); on Baxter's 7-DoF arms, a direct dense computation with the full
//! mass matrix (also with the joint term in the null space, where K_x = K_p and B_x = B_p exactly); at the
//! straight-arm singularity the manipulability and inertia ellipsoids are refused, and
//! near it their axes go to 0 and ∞ at the rates the closed forms give.

use impedance_core::analysis::{ArmEllipsoids, EllipsoidKind, Refusal};
use impedance_core::control::{Arm, ArmController, TermKind};
use impedance_core::dynamics::{Engine, jacobian_site};
use impedance_core::mjcf::{LoadOptions, load_str};
use impedance_core::sim::Simulator;
use impedance_core::simulation::Simulation;
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::path::Path;

const L1: f64 = 0.5;
const L2: f64 = 0.4;
const R1: f64 = 0.2;
const R2: f64 = 0.15;
const M0: f64 = 2.0;
const M1: f64 = 3.0;
const M2: f64 = 1.5;
const I1: f64 = 0.05;
const I2: f64 = 0.02;
const DAMP1: f64 = 0.3;

/// A slide along z carrying a planar 2-link arm in the xy-plane (hinges about z), the site at the second
/// link's tip: M = blockdiag(M0 + M1 + M2, the textbook 2-link M), J = blockdiag(1, the 2-link J) after
/// reordering.
fn planar_xml() -> String {
    format!(
        r#"<mujoco model="planar2">
  <option gravity="0 0 0" timestep="0.001"/>
  <worldbody>
    <body name="lift">
      <joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{M0}" diaginertia="0.01 0.01 0.01"/>
      <body name="link1">
        <joint name="q1" type="hinge" axis="0 0 1" damping="{DAMP1}"/>
        <inertial pos="{R1} 0 0" mass="{M1}" diaginertia="0.001 {I1} {I1}"/>
        <body name="link2" pos="{L1} 0 0">
          <joint name="q2" type="hinge" axis="0 0 1"/>
          <inertial pos="{R2} 0 0" mass="{M2}" diaginertia="0.001 {I2} {I2}"/>
          <site name="tip" pos="{L2} 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="z"/>
    <motor joint="q1"/>
    <motor joint="q2"/>
  </actuator>
</mujoco>"#
    )
}

struct Planar {
    engine: Engine,
    controller: ArmController,
}

fn planar(q1: f64, q2: f64) -> Planar {
    let model = load_str(&planar_xml(), "planar2.xml", Path::new("."), &LoadOptions::default())
        .expect("the planar model loads")
        .model;
    let arm = Arm::from_site(&model, "arm", "tip").expect("an arm");
    let controller = ArmController::new(arm, &model);
    let mut engine = Engine::new(model);
    engine.set_state(0.0, &[0.1, q1, q2], &[0.0; 3]);
    engine.step1();
    Planar { engine, controller }
}

/// The closed forms: J (columns z, q1, q2) and M.
fn closed_form(q1: f64, q2: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let (s1, c1, s12, c12, c2) = (q1.sin(), q1.cos(), (q1 + q2).sin(), (q1 + q2).cos(), q2.cos());
    let j = Matrix3::new(
        0.0,
        -L1 * s1 - L2 * s12,
        -L2 * s12,
        0.0,
        L1 * c1 + L2 * c12,
        L2 * c12,
        1.0,
        0.0,
        0.0,
    );
    let m11 = I1 + I2 + M1 * R1 * R1 + M2 * (L1 * L1 + R2 * R2 + 2.0 * L1 * R2 * c2);
    let m12 = I2 + M2 * (R2 * R2 + L1 * R2 * c2);
    let m22 = I2 + M2 * R2 * R2;
    let m = Matrix3::new(M0 + M1 + M2, 0.0, 0.0, 0.0, m11, m12, 0.0, m12, m22);
    (j, m)
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, rel: f64) -> bool {
    (a - b).norm() <= rel * b.norm()
}

#[test]
fn planar_arm_matches_the_closed_forms() {
    for (q1, q2) in [(0.3, 1.1), (-0.7, 2.0), (1.2, -0.6)] {
        let mut p = planar(q1, q2);
        let (j, m) = closed_form(q1, q2);
        let (model, data) = (&p.engine.model, &p.engine.data);
        // the engine's Jacobian and M are the closed forms (1e-12: rounding of sin/cos products)
        let mut jacp = vec![0.0; 9];
        let mut jacr = vec![0.0; 9];
        jacobian_site(model, data, model.site_id("tip").unwrap(), &mut jacp, &mut jacr);
        assert!(close(&Matrix3::from_row_slice(&jacp), &j, 1e-12));
        let mut dense = vec![0.0; 9];
        data.mass_matrix(&mut dense);
        assert!(close(&Matrix3::from_row_slice(&dense), &m, 1e-12));

        // joint term alone: K_x = J⁻ᵀ K_q J⁻¹ (J square, invertible); position term alone: K_x = K_p
        let k_q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![400.0, 60.0, 25.0]));
        let b_q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![20.0, 4.0, 2.0]));
        p.controller.gains.joint.stiffness = k_q.clone();
        p.controller.gains.joint.damping = b_q.clone();
        p.controller.set_enabled(TermKind::Joint, true);
        let mut e = ArmEllipsoids::new(&p.controller, model);
        let mats = e.compute(model, data, &p.controller);
        let j_inv = j.try_inverse().unwrap();
        let kq3 = Matrix3::from_diagonal(&Vector3::new(400.0, 60.0, 25.0));
        // the model's joint damping on q1 adds to B_q
        let bq3 = Matrix3::from_diagonal(&Vector3::new(20.0, 4.0 + DAMP1, 2.0));
        // 1e-10: a 3×3 Cholesky solve and the closed-form inverse, condition ≲ 10³
        assert!(close(
            &mats.stiffness_n_per_m().unwrap(),
            &(j_inv.transpose() * kq3 * j_inv),
            1e-10
        ));
        assert!(close(
            &mats.damping_n_s_per_m().unwrap(),
            &(j_inv.transpose() * bq3 * j_inv),
            1e-10
        ));
        // Λ = J⁻ᵀ M J⁻¹; J Jᵀ; Yoshikawa's w = √det(J Jᵀ) = l₁ l₂ |sin q₂| (times 1 for the slide)
        assert!(close(
            &mats.inertia_kg().unwrap(),
            &(j_inv.transpose() * m * j_inv),
            1e-10
        ));
        assert!(close(&mats.manipulability, &(j * j.transpose()), 1e-12));
        let ell = mats.ellipsoids();
        let man = ell.manipulability.as_ref().unwrap();
        let w: f64 = man.semi_axes.iter().product();
        assert!((w - L1 * L2 * q2.sin().abs()).abs() < 1e-12, "w {w}");
        assert_eq!(man.unit(), "m/s per rad/s");
        assert!(matches!(
            ell.commanded_stiffness,
            Err(Refusal::TermOff { term: "position", .. })
        ));

        p.controller.set_enabled(TermKind::Joint, false);
        let k_p = Matrix3::new(300.0, 40.0, 0.0, 40.0, 200.0, 10.0, 0.0, 10.0, 100.0);
        p.controller.gains.position.stiffness = k_p;
        p.controller.gains.position.damping = Matrix3::from_diagonal_element(15.0);
        p.controller.set_enabled(TermKind::Position, true);
        let mats = e.compute(model, data, &p.controller);
        // position alone on a non-redundant arm: K_x = K_p (1e-10, as above); B_x = B_p + the q1 damping seen
        // through J⁻ᵀ
        assert!(close(&mats.stiffness_n_per_m().unwrap(), &k_p, 1e-10));
        let bx = Matrix3::from_diagonal_element(15.0)
            + j_inv.transpose() * Matrix3::from_diagonal(&Vector3::new(0.0, DAMP1, 0.0)) * j_inv;
        assert!(close(&mats.damping_n_s_per_m().unwrap(), &bx, 1e-10));
        let cs = mats.ellipsoids().commanded_stiffness.unwrap();
        assert!((cs.matrix() - k_p).norm() < 1e-10 * k_p.norm());
        assert!((cs.centre_world_m - data.site_xpos[model.site_id("tip").unwrap()]).norm() < 1e-15);
    }
}

#[test]
fn straight_arm_singularity_refuses_and_its_axes_go_to_zero_and_infinity() {
    // exactly straight: J Jᵀ and J M⁻¹ Jᵀ are singular along the arm
    let mut p = planar(0.4, 0.0);
    p.controller.gains.joint.stiffness = DMatrix::identity(3, 3) * 50.0;
    p.controller.gains.joint.damping = DMatrix::identity(3, 3) * 5.0;
    p.controller.set_enabled(TermKind::Joint, true);
    let (model, data) = (&p.engine.model, &p.engine.data);
    let mut e = ArmEllipsoids::new(&p.controller, model);
    let ell = e.compute(model, data, &p.controller).ellipsoids();
    assert!(
        matches!(
            ell.manipulability,
            Err(Refusal::NotPositiveDefinite { matrix: "J Jᵀ", .. })
        ),
        "{:?}",
        ell.manipulability
    );
    assert!(matches!(
        ell.inertia,
        Err(Refusal::NotPositiveDefinite {
            matrix: "J M⁻¹ Jᵀ", ..
        })
    ));
    // the joint springs cannot be compressed along a straight arm: the compliance is singular, K_x refused
    assert!(matches!(
        ell.stiffness,
        Err(Refusal::NotPositiveDefinite {
            matrix: "J K_eff⁻¹ Jᵀ",
            ..
        })
    ));
    let message = ell.inertia.unwrap_err().to_string();
    assert!(message.starts_with("J M⁻¹ Jᵀ: not positive definite"), "{message}");

    // near it: the smallest manipulability axis ∝ sin q₂ → 0, the largest inertia axis ∝ 1/sin² q₂ → ∞,
    // along the arm (x direction at q₁ = 0)
    let mut last: Option<(f64, f64)> = None;
    for q2 in [1e-2, 1e-3, 1e-4] {
        let p = planar(0.0, q2);
        let (model, data) = (&p.engine.model, &p.engine.data);
        let mut e = ArmEllipsoids::new(&p.controller, model);
        let ell = e.compute(model, data, &p.controller).ellipsoids();
        let man = ell.manipulability.unwrap();
        let lam = ell.inertia.unwrap();
        let (_, m) = closed_form(0.0, q2);
        // the product of the axes is exact: w = l₁ l₂ sin q₂ and det Λ = det M / det(J)². Tolerance 1e-5: the
        // smallest eigenvalue of J Jᵀ (~ sin² q₂ ≈ 10⁻⁸ of the largest at q₂ = 10⁻⁴) carries the eigensolver's
        // absolute error ε‖J Jᵀ‖, i.e. ~ 2·10⁻⁸ relative; 1e-5 leaves room for the QR iteration's few ε
        let w: f64 = man.semi_axes.iter().product();
        assert!(
            (w / (L1 * L2 * q2.sin()) - 1.0).abs() < 1e-5,
            "w {w} vs {} at q₂ = {q2}",
            L1 * L2 * q2.sin()
        );
        let det_lam: f64 = lam.semi_axes.iter().product();
        let want = m.determinant() / (L1 * L2 * q2.sin()).powi(2);
        // 1e-5: Λ's largest value comes from the smallest eigenvalue of J M⁻¹ Jᵀ (condition up to ~10⁹), as above
        assert!(
            (det_lam / want - 1.0).abs() < 1e-5,
            "det Λ {det_lam} vs {want} at q₂ = {q2}"
        );
        assert!(
            lam.axes_world[0].x.abs() > 1.0 - 1e-3,
            "the heavy axis is along the arm"
        );
        assert!(man.axes_world[2].x.abs() > 1.0 - 1e-3, "the slow axis is along the arm");
        if let Some((small, big)) = last {
            // tenfold closer: the small axis 10× smaller, the big one 100× bigger (to 1 %)
            assert!((small / man.semi_axes[2] - 10.0).abs() < 0.1);
            assert!((lam.semi_axes[0] / big - 100.0).abs() < 1.0);
        }
        last = Some((man.semi_axes[2], lam.semi_axes[0]));
    }
}

/// K_eff, C_x, B_x and Λ of an arm by dense linear algebra from the definitions (module docs), for comparison.
fn dense(sim: &Simulation, a: usize) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let (model, data) = (&sim.engine.model, &sim.engine.data);
    let c = &sim.arms[a].controller;
    let nv = model.nv;
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    jacobian_site(model, data, c.arm.site, &mut jacp, &mut jacr);
    let full = DMatrix::from_row_slice(3, nv, &jacp);
    let n = c.arm.n();
    let jp = DMatrix::from_fn(3, n, |r, k| jacp[r * nv + c.arm.dofs[k]]);
    let jr = DMatrix::from_fn(3, n, |r, k| jacr[r * nv + c.arm.dofs[k]]);
    let mut m = vec![0.0; nv * nv];
    data.mass_matrix(&mut m);
    let m = DMatrix::from_row_slice(nv, nv, &m);
    let lambda_inv = &full * m.clone().try_inverse().unwrap() * full.transpose();
    let g = &c.gains;
    let on = |t| c.is_enabled(t);
    let passive = |k: bool| {
        DMatrix::from_fn(n, n, |i, j| {
            let jt = &model.joints[c.arm.joints[i]];
            if i == j {
                if k { jt.stiffness } else { jt.damping }
            } else {
                0.0
            }
        })
    };
    // the joint term as applied: Nᵀ = I − Jᵀ Λ J M⁻¹ on the arm's DoFs when projected into the null space, with
    // J the task's rows (position with the position term, rotation with the orientation term) over all DoFs
    let m_inv = m.clone().try_inverse().unwrap();
    let task_rows: Vec<&[f64]> = [(on(TermKind::Position), &jacp), (on(TermKind::Orientation), &jacr)]
        .into_iter()
        .filter(|(on, _)| *on)
        .flat_map(|(_, jac)| jac.chunks(nv))
        .collect();
    let projector = if c.joint_projection.is_null_space() && !task_rows.is_empty() {
        let j = DMatrix::from_fn(task_rows.len(), nv, |r, k| task_rows[r][k]);
        let lambda = (&j * &m_inv * j.transpose()).try_inverse().unwrap();
        let full_nt = DMatrix::identity(nv, nv) - j.transpose() * lambda * &j * &m_inv;
        DMatrix::from_fn(n, n, |r, k| full_nt[(c.arm.dofs[r], c.arm.dofs[k])])
    } else {
        DMatrix::identity(n, n)
    };
    let term = |joint: &DMatrix<f64>, pos: &Matrix3<f64>, rot: f64, k: bool| {
        let mut out = passive(k);
        if on(TermKind::Joint) {
            out += &projector * joint;
        }
        if on(TermKind::Position) {
            let pos = DMatrix::from_fn(3, 3, |r, c| pos[(r, c)]);
            out += jp.transpose() * pos * &jp;
        }
        if on(TermKind::Orientation) {
            out += jr.transpose() * &jr * rot;
        }
        out
    };
    let k_eff = term(&g.joint.stiffness, &g.position.stiffness, g.orientation.stiffness, true);
    let b_eff = term(&g.joint.damping, &g.position.damping, g.orientation.damping, false);
    let to3 = |d: DMatrix<f64>| Matrix3::from_fn(|r, c| d[(r, c)]);
    let kx = to3(&jp * k_eff.try_inverse().unwrap() * jp.transpose())
        .try_inverse()
        .unwrap();
    let bx = to3(&jp * b_eff.try_inverse().unwrap() * jp.transpose())
        .try_inverse()
        .unwrap();
    (kx, bx, to3(lambda_inv).try_inverse().unwrap())
}

#[test]
fn baxter_arms_match_a_dense_computation() {
    // fig4: position + joint; fig6: joint + position + orientation (the orientation spring's k_θ J_ωᵀ J_ω)
    for preset in ["fig4", "fig6"] {
        let mut sim = Simulation::preset(preset).expect("a preset");
        for _ in 0..200 {
            sim.step();
        }
        sim.control();
        for a in 0..sim.arms.len() {
            let (kx, bx, lam) = dense(&sim, a);
            let c = &sim.arms[a].controller;
            let mut e = ArmEllipsoids::new(c, &sim.engine.model);
            let mats = e.compute(&sim.engine.model, &sim.engine.data, c);
            // 1e-9: the sparse LᵀDL factor and a Cholesky solve against dense LU inverses, condition ≲ 10⁵
            assert!(close(&mats.stiffness_n_per_m().unwrap(), &kx, 1e-9), "{preset} K_x");
            assert!(close(&mats.damping_n_s_per_m().unwrap(), &bx, 1e-9), "{preset} B_x");
            assert!(close(&mats.inertia_kg().unwrap(), &lam, 1e-9), "{preset} Λ");
            let ell = mats.ellipsoids();
            for kind in EllipsoidKind::ALL {
                let e = ell[kind].as_ref().unwrap_or_else(|r| panic!("{preset} {kind}: {r}"));
                assert!(e.semi_axes.iter().all(|s| s.is_finite() && *s > 0.0));
            }
        }
    }
}

#[test]
fn a_joint_term_in_the_null_space_leaves_k_x_and_b_x_equal_to_k_p_and_b_p() {
    // fig8_null_space: position (K_p = 60 I, B_p = 10 I) + the joint term through Nᵀ. J M⁻¹ Nᵀ = 0, so the
    // posture spring adds nothing the hand feels: K_x = K_p, B_x = B_p exactly (ellipsoids.rs module docs),
    // where fig8's plain joint term stiffens the hand beyond K_p
    for (preset, projected) in [("fig8_null_space", true), ("fig8", false)] {
        let mut sim = Simulation::preset(preset).expect("a preset");
        for _ in 0..300 {
            sim.step();
        }
        sim.control();
        for a in 0..sim.arms.len() {
            let c = &sim.arms[a].controller;
            assert_eq!(c.joint_projection.is_null_space(), projected, "{preset}");
            let mut e = ArmEllipsoids::new(c, &sim.engine.model);
            let mats = e.compute(&sim.engine.model, &sim.engine.data, c);
            let (kx, bx) = (mats.stiffness_n_per_m().unwrap(), mats.damping_n_s_per_m().unwrap());
            // against the dense definitions (Nᵀ from the dense M⁻¹; LU both ways, condition ≲ 10⁵): 1e-9
            let (dense_kx, dense_bx, _) = dense(&sim, a);
            assert!(close(&kx, &dense_kx, 1e-9), "{preset} K_x {kx} vs dense {dense_kx}");
            assert!(close(&bx, &dense_bx, 1e-9), "{preset} B_x {bx} vs dense {dense_bx}");
            let (k_p, b_p) = (
                Matrix3::from_diagonal_element(60.0),
                Matrix3::from_diagonal_element(10.0),
            );
            if projected {
                // 1e-9: the identity holds to rounding (Λ's inverse and back, condition ≲ 10⁵)
                assert!(close(&kx, &k_p, 1e-9), "{preset} K_x {kx}");
                assert!(close(&bx, &b_p, 1e-9), "{preset} B_x {bx}");
                let ell = mats.ellipsoids();
                assert!(ell.stiffness.is_ok() && ell.damping.is_ok());
            } else {
                // the plain joint term (5 N·m/rad on every joint) stiffens the hand: K_x − K_p is positive
                // definite and not small
                let extra = (kx - k_p).symmetric_eigenvalues();
                assert!(extra.min() > 0.1, "{preset}: K_x − K_p eigenvalues {extra}");
            }
        }
    }
}

#[test]
fn a_redundant_arm_without_a_joint_term_has_k_x_equal_to_k_p() {
    // fig3: position impedance alone on a 7-DoF arm: K_eff = J_pᵀ K_p J_p is singular in the null space, which
    // does not move the site; the pseudo-inverse gives K_x = K_p = 500 I
    let mut sim = Simulation::preset("fig3").expect("fig3");
    sim.control();
    let c = &sim.arms[0].controller;
    let mut e = ArmEllipsoids::new(c, &sim.engine.model);
    let mats = e.compute(&sim.engine.model, &sim.engine.data, c);
    let kx = mats.stiffness_n_per_m().expect("K_x");
    // 1e-8: the eigendecomposition of a rank-3 7×7 of entries ~ 500 N/m·m²
    assert!(close(&kx, &Matrix3::from_diagonal_element(500.0), 1e-8), "{kx}");
    assert!(mats.ellipsoids().stiffness.is_ok());
}
