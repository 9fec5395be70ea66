//! Contact rows of the constraint stage (MuJoCo 4.0.1 `engine_core_constraint.c`: `mj_instantiateContact`, the
//! contact cases of `mj_diagApprox` and `mj_makeImpedance`), after the equality, friction-loss and limit rows.
//!
//! A contact between geoms on bodies b₁ and b₂ at world point p with frame rows (n, t₁, t₂) has the relative
//! Jacobian ΔJ = J_b₂(p) − J_b₁(p) (translational and rotational, 3 × nv each) seen in the contact frame:
//! J₀ = n·ΔJ_p, J₁ = t₁·ΔJ_p, J₂ = t₂·ΔJ_p, J₃ = n·ΔJ_r (torsion), J₄ = t₁·ΔJ_r, J₅ = t₂·ΔJ_r (rolling).
//! - condim 1: one row J₀, force ≥ 0 (`mjCNSTR_CONTACT_FRICTIONLESS`).
//! - pyramidal cone (condim 3, 4, 6): for k = 1 … condim − 1 the pair of pyramid edges J₀ ± μ_k J_k, each force
//!   ≥ 0 (`mjCNSTR_CONTACT_PYRAMIDAL`); μ = (sliding, sliding, torsional, rolling, rolling).
//!
//! Every row's residual is the contact distance, and its reference acceleration uses distance − `includemargin`.
//! One impedance d per contact from that distance; the regulariser of condim 1 is
//! R = (1 − d)/d · (invweight₀ᵗʳᵃⁿ(b₁) + (b₂)), and a pyramid's rows share R_py = 2 μ₁² R₀ / impratio with
//! R₀ = (1 − d)/d · (1 + μ₁²) tran (MuJoCo's "friction impedance matching the elliptic model").
//!
//! - elliptic cone: the condim rows J₀ … J_{condim−1} themselves (`mjCNSTR_CONTACT_ELLIPTIC`), residual the
//!   distance on the normal row and 0 on the others; R₀ = (1 − d)/d · tran, R₁ = R₀ / impratio,
//!   R_j μ_j² = R₁ μ₁², the regularised cone's μ = μ₁ √(R₁/R₀), no stiffness on the frictional rows (their
//!   damping from `solreffriction` when set); the forces lie in the cone, found by [`super::newton`].

use super::Data;
use super::constraint::{ConstraintRows, RowKind, clamp_solimp, impedance, reference_gains};
use crate::Model;
use crate::collision::driver::ContactPoint;
use crate::model::Cone;
use crate::model::DofPaths;

/// MuJoCo's `mjMINVAL`.
const MIN_VAL: f64 = 1e-15;

/// Number of rows contact `c` makes: 1 for condim 1, condim in an elliptic cone, else 2 (condim − 1).
pub fn contact_rows(c: &ContactPoint, cone: Cone) -> usize {
    let dim = c.condim.dim();
    match cone {
        _ if dim == 1 => 1,
        Cone::Elliptic => dim,
        Cone::Pyramidal => 2 * (dim - 1),
    }
}

/// Position stage: the rows of every detected contact that is not excluded (MuJoCo `mj_instantiateContact`),
/// appended after the limit rows. Contacts beyond the row storage (never, with the capacity the rows were sized
/// for) are left out.
pub fn instantiate_contacts(model: &Model, data: &mut Data) {
    if data.collisions.contacts().is_empty() || model.nv == 0 {
        return;
    }
    let nv = model.nv;
    // the Jacobians read `data` while the rows are written: borrow the rows out (the placeholder allocates
    // nothing)
    let mut rows = std::mem::replace(&mut data.efc, ConstraintRows::empty());
    for (ci, c) in data.collisions.contacts().iter().enumerate() {
        if c.excluded {
            continue;
        }
        let cone = model.opt.contact.cone;
        let n = contact_rows(c, cone);
        if rows.n + n > rows.kind.len() {
            break;
        }
        let (b1, b2) = (model.geoms[c.geom[0]].body, model.geoms[c.geom[1]].body);
        let (x1, x2) = exclusive_paths(&data.paths, &data.body_last_dof, b1, b2);
        let dim = c.condim.dim();
        // J_k[i] in the contact frame for k < dim: the column of MuJoCo's mj_jacDifPair (body 2's point Jacobian
        // minus body 1's at the contact point) projected on the frame's axes, the linear part on the normal and
        // tangents, the angular part on the torsional and rolling axes
        let frame_rows = |i: usize, sign: f64| -> [f64; 6] {
            let cd = &data.cdof[i];
            let lin = cd.point_velocity(&c.pos_m) * sign;
            let ang = cd.ang * sign;
            let mut out = [0.0; 6];
            for (k, o) in out.iter_mut().enumerate().take(dim) {
                let (axis, d) = if k < 3 { (k, &lin) } else { (k - 3, &ang) };
                *o = (0..3).map(|r| c.frame[(axis, r)] * d[r]).sum::<f64>();
            }
            out
        };
        let dofs = x1.iter().map(|&i| (i, -1.0)).chain(x2.iter().map(|&i| (i, 1.0)));
        if dim == 1 {
            let k = rows.push(nv, RowKind::Contact(ci), c.dist_m);
            for (i, sign) in dofs.clone() {
                rows.jac[k * nv + i] = frame_rows(i, sign)[0];
            }
            continue;
        }
        let first = rows.n;
        if cone == Cone::Elliptic {
            for kdim in 0..dim {
                let k = rows.push(nv, RowKind::Contact(ci), if kdim == 0 { c.dist_m } else { 0.0 });
                rows.elliptic[k] = true;
                rows.friction[k] = c.friction;
            }
            for (i, sign) in dofs.clone() {
                let f = frame_rows(i, sign);
                for (kdim, v) in f.iter().enumerate().take(dim) {
                    rows.jac[(first + kdim) * nv + i] = *v;
                }
            }
            continue;
        }
        for _ in 1..dim {
            rows.push(nv, RowKind::Contact(ci), c.dist_m);
            rows.push(nv, RowKind::Contact(ci), c.dist_m);
        }
        for (i, sign) in dofs.clone() {
            let f = frame_rows(i, sign);
            for kdim in 1..dim {
                let mu = c.friction[kdim - 1];
                let (kp, km) = (first + 2 * (kdim - 1), first + 2 * (kdim - 1) + 1);
                rows.jac[kp * nv + i] = f[0] + mu * f[kdim];
                rows.jac[km * nv + i] = f[0] - mu * f[kdim];
            }
        }
    }
    data.efc = rows;
}

/// The DoFs that move one of two bodies but not the other: each body's path to the root without the common
/// ancestors' DoFs (a suffix of both paths). A common DoF moves both bodies' points alike, so its column of a
/// contact's Jacobian (the difference of the two) is zero, as MuJoCo's `mj_jacDifPair` finds it.
pub(crate) fn exclusive_paths<'a>(
    paths: &'a DofPaths,
    body_last_dof: &[Option<usize>],
    b1: usize,
    b2: usize,
) -> (&'a [usize], &'a [usize]) {
    let path = |b: usize| body_last_dof[b].map_or(&[][..], |d| paths.path(d));
    let (p1, p2) = (path(b1), path(b2));
    let common = p1.iter().rev().zip(p2.iter().rev()).take_while(|(a, b)| a == b).count();
    (&p1[..p1.len() - common], &p2[..p2.len() - common])
}

/// Velocity stage for the rows of contact `ci` starting at row `r`: velocities J q̇, the contact's impedance,
/// the regularisers and reference accelerations (see the module doc). Returns the number of rows.
pub fn reference_contact(model: &Model, data: &mut Data, r: usize, ci: usize) -> usize {
    let nv = model.nv;
    let c = data.collisions.contacts()[ci];
    let cone = model.opt.contact.cone;
    let n = contact_rows(&c, cone);
    let (b1, b2) = (model.geoms[c.geom[0]].body, model.geoms[c.geom[1]].body);
    let (w1, w2) = (model.body_invweight0[b1], model.body_invweight0[b2]);
    let tran = w1[0] + w2[0];
    let solimp = clamp_solimp(&c.solimp);
    let depth = c.dist_m - c.includemargin_m;
    let imp = impedance(depth, &solimp);
    let h = model.opt.timestep_s;
    let (k, b) = reference_gains(&c.solref, solimp[1], h);
    let impratio = model.opt.contact.impratio.max(MIN_VAL);
    // J q̇ over the row's non-zero columns
    let (x1, x2) = exclusive_paths(&data.paths, &data.body_last_dof, b1, b2);
    let dofs = x1.iter().chain(x2);
    let rows = &mut data.efc;
    for row in r..r + n {
        let j = &rows.jac[row * nv..(row + 1) * nv];
        rows.vel[row] = dofs.clone().map(|&i| j[i] * data.qvel[i]).sum();
        rows.imp[row] = imp;
    }
    if n == 1 {
        rows.r[r] = ((1.0 - imp) * tran / imp).max(MIN_VAL);
        rows.aref[r] = -b * rows.vel[r] - k * imp * depth;
    } else if cone == Cone::Pyramidal {
        let mu1 = c.friction[0];
        let r0 = ((1.0 - imp) * (tran + mu1 * mu1 * tran) / imp).max(MIN_VAL);
        let r1 = r0 / impratio;
        let mu = mu1 * (r1 / r0).sqrt();
        for row in r..r + n {
            rows.r[row] = 2.0 * mu * mu * r0;
            rows.aref[row] = -b * rows.vel[row] - k * imp * depth;
        }
    } else {
        // elliptic: R₀ from the normal's diagApprox, R₁ = R₀ / impratio, R_j μ_j² = R₁ μ₁² (MuJoCo
        // `mj_makeImpedance`); the frictional rows have no stiffness and use `solreffriction` when it is set
        let r0 = ((1.0 - imp) * tran / imp).max(MIN_VAL);
        let r1 = r0 / impratio;
        let f = &c.friction;
        rows.r[r] = r0;
        rows.r[r + 1] = r1;
        for j in 1..n - 1 {
            rows.r[r + j + 1] = r1 * f[0] * f[0] / (f[j] * f[j]);
        }
        let mu = f[0] * (r1 / r0).sqrt();
        let sf = c.solreffriction;
        let fric_ref = if (sf[0] != 0.0 || sf[1] != 0.0) && !((sf[0] > 0.0) ^ (sf[1] > 0.0)) {
            sf
        } else {
            c.solref
        };
        let (_, b_fric) = reference_gains(&fric_ref, solimp[1], h);
        rows.aref[r] = -b * rows.vel[r] - k * imp * depth;
        for row in r..r + n {
            rows.mu[row] = mu;
            if row > r {
                rows.aref[row] = -b_fric * rows.vel[row];
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use crate::dynamics::{Data, InstabilityCause, step};
    use crate::mjcf::{LoadOptions, load_str};

    const TWO_BALLS: &str = r#"<mujoco>
      <worldbody>
        <geom type="plane" size="0 0 1"/>
        <body pos="0 0 0.09"><freejoint/><geom type="sphere" size="0.1" mass="1"/></body>
        <body pos="0.5 0 0.09"><freejoint/><geom type="sphere" size="0.1" mass="1"/></body>
      </worldbody>
    </mujoco>"#;

    #[test]
    fn a_sphere_pressed_into_the_floor_is_pushed_out_and_rows_hold_it() {
        let model = load_str(
            TWO_BALLS,
            "two_balls.xml",
            std::path::Path::new("."),
            &LoadOptions::default(),
        )
        .expect("loads")
        .model;
        let mut data = Data::new(&model);
        for _ in 0..500 {
            step(&model, &mut data);
        }
        assert_eq!(data.instability, None);
        // two contacts (one per ball), four pyramid rows each, the normal force carrying the weight
        assert_eq!(data.collisions.contacts().len(), 2);
        assert_eq!(data.efc.n, 8);
        let normal: f64 = data.efc.force[..4].iter().sum();
        assert!((normal - 9.81).abs() < 0.05, "normal force {normal} N for a 1 kg ball");
        let z = data.qpos[2];
        assert!(z > 0.09 && z < 0.1, "resting height {z}");
    }

    #[test]
    fn more_contacts_than_the_capacity_stop_the_run_with_a_report() {
        let mut model = load_str(
            TWO_BALLS,
            "two_balls.xml",
            std::path::Path::new("."),
            &LoadOptions::default(),
        )
        .expect("loads")
        .model;
        model.opt.contact.capacity = Some(1);
        let mut data = Data::new(&model);
        step(&model, &mut data);
        let bad = data.instability.expect("the overflow is reported");
        assert_eq!(bad.cause, InstabilityCause::ContactCapacity { found: 2, capacity: 1 });
        assert!(
            bad.to_string()
                .contains("2 contacts found, more than the capacity of 1"),
            "{bad}"
        );
    }
}
