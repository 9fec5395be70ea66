//! Joint limits as MuJoCo's soft constraints (MuJoCo documentation, "Computation → Constraint model" and
//! "Solver parameters"), with the default `solref = (0.02, 1)`, `solimp = (0.9, 0.95, 0.001, 0.5, 2)`, margin 0.
//!
//! Each violated limit becomes a row with Jacobian ±e_dof, distance `pos` (< 0 when violated) and velocity
//! `vel`. MuJoCo's convex problem is: minimise over q̈
//!   ½ (q̈ − q̈₀)ᵀ M (q̈ − q̈₀) + Σ_rows ½ D (J q̈ − a_ref)²  over the rows with J q̈ − a_ref < 0,
//! whose optimum has forces f = −D (J q̈ − a_ref) ≥ 0 on the active rows. With A = J M⁻¹ Jᵀ and R = 1/D this is
//! the linear complementarity problem f ≥ 0, y = (A + R) f + (J q̈₀ − a_ref) ≥ 0, fᵀy = 0, with A + R symmetric
//! positive definite. We solve it exactly by principal pivoting (Murty's least-index rule, finite for such
//! matrices), the same minimiser MuJoCo's Newton solver converges to.

use super::Data;
use super::factor::{finish_solve_ltdl, half_solve_unit, pivot};
use crate::Model;

/// MuJoCo's `mjMINVAL`, `mjMINIMP`, `mjMAXIMP`.
const MIN_VAL: f64 = 1e-15;
const MIN_IMP: f64 = 0.0001;
const MAX_IMP: f64 = 0.9999;

/// Default constraint solver reference: time constant (s) and damping ratio.
pub const SOLREF: [f64; 2] = [0.02, 1.0];
/// Default constraint impedance: d0, d_width, width, midpoint, power.
pub const SOLIMP: [f64; 5] = [0.9, 0.95, 0.001, 0.5, 2.0];

/// Constraint rows of the current state, preallocated for every limited joint's two sides.
#[derive(Debug, Clone)]
pub struct LimitRows {
    /// Number of rows in use.
    pub n: usize,
    pub joint: Vec<usize>,
    pub dof: Vec<usize>,
    /// +1 for a lower limit, −1 for an upper one: the row's Jacobian is `sign · e_dof`.
    pub sign: Vec<f64>,
    /// Signed distance to the limit (negative inside the violation) and its rate.
    pub pos: Vec<f64>,
    pub vel: Vec<f64>,
    /// Impedance, regulariser R and reference acceleration of each row.
    pub imp: Vec<f64>,
    pub r: Vec<f64>,
    pub aref: Vec<f64>,
    /// Constraint force of each row (≥ 0).
    pub force: Vec<f64>,
    /// False when the pivoting stopped at its iteration cap (only possible through round-off on a nearly
    /// singular problem); the forces are then the last iterate's.
    pub converged: bool,
    // solver scratch: half-solves L⁻ᵀ Jᵀ of each row (nv each)
    half: Vec<f64>,
    a_plus_r: Vec<f64>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
    active: Vec<bool>,
    idx: Vec<usize>,
}

impl LimitRows {
    pub fn new(model: &Model) -> Self {
        let cap = 2 * model.joints.iter().filter(|j| j.range.is_some()).count();
        let nv = model.nv;
        Self {
            n: 0,
            joint: vec![0; cap],
            dof: vec![0; cap],
            sign: vec![0.0; cap],
            pos: vec![0.0; cap],
            vel: vec![0.0; cap],
            imp: vec![0.0; cap],
            r: vec![0.0; cap],
            aref: vec![0.0; cap],
            force: vec![0.0; cap],
            converged: true,
            half: vec![0.0; cap * nv],
            a_plus_r: vec![0.0; cap * cap],
            chol: vec![0.0; cap * cap],
            rhs: vec![0.0; cap],
            active: vec![false; cap],
            idx: vec![0; cap],
        }
    }
}

/// The impedance d(r) of a row at distance `pos` (MuJoCo's sigmoid of `solimp`): d0 + y(|pos|/width)(dw − d0).
pub fn impedance(pos: f64, solimp: &[f64; 5]) -> f64 {
    let d0 = solimp[0].clamp(MIN_IMP, MAX_IMP);
    let dw = solimp[1].clamp(MIN_IMP, MAX_IMP);
    let (width, mid, power) = (solimp[2], solimp[3], solimp[4]);
    if d0 == dw || width <= MIN_VAL {
        return 0.5 * (d0 + dw);
    }
    let x = (pos.abs() / width).min(1.0);
    if x >= 1.0 {
        return dw;
    }
    let y = if power == 1.0 {
        x
    } else if x <= mid {
        x.powf(power) / mid.powf(power - 1.0)
    } else {
        1.0 - (1.0 - x).powf(power) / (1.0 - mid).powf(power - 1.0)
    };
    d0 + y * (dw - d0)
}

/// Position stage: one row per violated side of each limited joint (`dist < margin`, margin 0).
pub fn instantiate_limits(model: &Model, data: &mut Data) {
    let rows = &mut data.limits;
    rows.n = 0;
    if !model.opt.limit_enabled {
        return;
    }
    for (j, jnt) in model.joints.iter().enumerate() {
        let Some((lo, hi)) = jnt.range else { continue };
        let q = data.qpos[jnt.qpos_adr];
        for (sign, dist) in [(1.0, q - lo), (-1.0, hi - q)] {
            if dist < 0.0 {
                let k = rows.n;
                rows.joint[k] = j;
                rows.dof[k] = jnt.dof;
                rows.sign[k] = sign;
                rows.pos[k] = dist;
                rows.n += 1;
            }
        }
    }
}

/// Velocity stage: row velocities, impedance, regulariser and reference acceleration
/// a_ref = −b·vel − k·d·pos with b = 2/(d_w τ), k = 1/(d_w² τ² ζ²) (MuJoCo's `mj_makeImpedance`).
pub fn reference_limits(model: &Model, data: &mut Data) {
    let timeconst = SOLREF[0].max(2.0 * model.opt.timestep_s);
    let dampratio = SOLREF[1];
    let dmax = SOLIMP[1].clamp(MIN_IMP, MAX_IMP);
    let b = 2.0 / (dmax * timeconst);
    let k = 1.0 / (dmax * dmax * timeconst * timeconst * dampratio * dampratio);
    let rows = &mut data.limits;
    for r in 0..rows.n {
        let dof = rows.dof[r];
        rows.vel[r] = rows.sign[r] * data.qvel[dof];
        let imp = impedance(rows.pos[r], &SOLIMP).clamp(MIN_IMP, MAX_IMP);
        rows.imp[r] = imp;
        rows.r[r] = ((1.0 - imp) * model.dof_invweight0[dof] / imp).max(MIN_VAL);
        rows.aref[r] = -b * rows.vel[r] - k * imp * rows.pos[r];
    }
}

/// Constraint stage: solve for the limit forces given `qacc_smooth` and the factor of M in `data.qld`, then
/// set `qfrc_constraint` and `qacc`.
pub fn solve_limits(model: &Model, data: &mut Data) {
    let nv = model.nv;
    data.qfrc_constraint.fill(0.0);
    data.qacc.copy_from_slice(&data.qacc_smooth);
    let n = data.limits.n;
    if n == 0 {
        return;
    }
    let rows = &mut data.limits;
    let paths = &data.paths;
    // y_r = L⁻ᵀ J_rᵀ for each row (non-zero only on its DoF's path); then A = J M⁻¹ Jᵀ = Yᵀ D⁻¹ Y
    for r in 0..n {
        let y = &mut rows.half[r * nv..(r + 1) * nv];
        y.fill(0.0);
        half_solve_unit(paths, &data.qld, rows.dof[r], rows.sign[r], y);
    }
    for r in 0..n {
        for s in 0..=r {
            let mut a_rs = 0.0;
            for &k in paths.path(rows.dof[r]) {
                a_rs += rows.half[r * nv + k] * rows.half[s * nv + k] / pivot(paths, &data.qld, k);
            }
            rows.a_plus_r[r * n + s] = a_rs;
            rows.a_plus_r[s * n + r] = a_rs;
        }
        rows.a_plus_r[r * n + r] += rows.r[r];
        // y at f = 0: J q̈₀ − a_ref
        rows.rhs[r] = rows.sign[r] * data.qacc_smooth[rows.dof[r]] - rows.aref[r];
        rows.active[r] = rows.rhs[r] < 0.0;
    }
    // principal pivoting with the least-index rule
    let max_pivots = 64 * n + 64;
    rows.converged = false;
    for _ in 0..max_pivots {
        solve_active(rows, n);
        let mut violated = None;
        for r in 0..n {
            let bad = if rows.active[r] {
                rows.force[r] < 0.0
            } else {
                let y: f64 = rows.rhs[r] + (0..n).map(|s| rows.a_plus_r[r * n + s] * rows.force[s]).sum::<f64>();
                y < 0.0
            };
            if bad {
                violated = Some(r);
                break;
            }
        }
        match violated {
            Some(r) => rows.active[r] = !rows.active[r],
            None => {
                rows.converged = true;
                break;
            }
        }
    }
    // q̈ = q̈₀ + M⁻¹ Jᵀ f, one second half-solve for all rows: M⁻¹ Jᵀ f = L⁻¹ D⁻¹ (Σ_r f_r y_r)
    let dq = &mut data.scratch[0];
    dq.fill(0.0);
    for r in 0..n {
        let f = rows.force[r];
        data.qfrc_constraint[rows.dof[r]] += rows.sign[r] * f;
        for (d, y) in dq.iter_mut().zip(&rows.half[r * nv..(r + 1) * nv]) {
            *d += f * y;
        }
    }
    finish_solve_ltdl(paths, &data.qld, dq);
    for (a, d) in data.qacc.iter_mut().zip(dq.iter()) {
        *a += d;
    }
}

/// Forces of the active rows from (A + R)_AA f_A = −rhs_A (dense Cholesky of the small active block); zero on
/// the inactive rows.
fn solve_active(rows: &mut LimitRows, n: usize) {
    let mut m = 0;
    for r in 0..n {
        rows.force[r] = 0.0;
        if rows.active[r] {
            rows.idx[m] = r;
            m += 1;
        }
    }
    let (chol, idx) = (&mut rows.chol, &rows.idx);
    for a in 0..m {
        for b in 0..=a {
            let mut s = rows.a_plus_r[idx[a] * n + idx[b]];
            for c in 0..b {
                s -= chol[a * m + c] * chol[b * m + c];
            }
            chol[a * m + b] = if a == b {
                s.max(MIN_VAL).sqrt()
            } else {
                s / chol[b * m + b]
            };
        }
    }
    // forward then backward substitution, into force[idx[..]]
    for a in 0..m {
        let mut s = -rows.rhs[idx[a]];
        for c in 0..a {
            s -= chol[a * m + c] * rows.force[idx[c]];
        }
        rows.force[idx[a]] = s / chol[a * m + a];
    }
    for a in (0..m).rev() {
        let mut s = rows.force[idx[a]];
        for c in a + 1..m {
            s -= chol[c * m + a] * rows.force[idx[c]];
        }
        rows.force[idx[a]] = s / chol[a * m + a];
    }
}

#[cfg(test)]
mod tests {
    //! The limit forces solve MuJoCo's convex problem: f ≥ 0; on rows with force, f = −D (J q̈ − a_ref); on rows
    //! without, J q̈ − a_ref ≥ 0; and M (q̈ − q̈₀) = Jᵀ f.
    use super::*;
    use crate::dynamics::{forward, testmodel::tree_model};

    #[test]
    fn limit_forces_satisfy_the_optimality_conditions() {
        let model = tree_model();
        let nv = model.nv;
        let mut rng = fastrand::Rng::with_seed(4);
        let mut rows_seen = 0;
        for _ in 0..200 {
            let mut data = Data::new(&model);
            for i in 0..nv {
                // ranges are ±1: push about a quarter of the joints past a limit
                data.qpos[i] = (rng.f64() * 2.0 - 1.0) * 1.3;
                data.qvel[i] = rng.f64() * 4.0 - 2.0;
                data.qfrc_applied[i] = rng.f64() * 20.0 - 10.0;
            }
            forward(&model, &mut data);
            let rows = &data.limits;
            rows_seen += rows.n;
            let mut m = vec![0.0; nv * nv];
            data.mass_matrix(&mut m);
            for r in 0..rows.n {
                let f = rows.force[r];
                let jar = rows.sign[r] * data.qacc[rows.dof[r]] - rows.aref[r];
                assert!(f >= 0.0, "negative force {f}");
                if f > 0.0 {
                    assert!(
                        (f + jar / rows.r[r]).abs() <= 1e-9 * f.max(1.0),
                        "active row: f {f}, −D·jar {}",
                        -jar / rows.r[r]
                    );
                } else {
                    assert!(jar >= -1e-9, "inactive row with J q̈ − a_ref = {jar}");
                }
            }
            for i in 0..nv {
                let lhs: f64 = (0..nv)
                    .map(|j| m[i * nv + j] * (data.qacc[j] - data.qacc_smooth[j]))
                    .sum();
                assert!((lhs - data.qfrc_constraint[i]).abs() < 1e-9, "M(q̈ − q̈₀) ≠ Jᵀf at {i}");
            }
        }
        assert!(rows_seen > 200, "the test should exercise many rows, saw {rows_seen}");
    }

    #[test]
    fn impedance_follows_the_solimp_sigmoid() {
        // at the surface d0, past the width dwidth, at the midpoint half-way, monotone in between
        assert!((impedance(0.0, &SOLIMP) - 0.9).abs() < 1e-15);
        assert!((impedance(-0.002, &SOLIMP) - 0.95).abs() < 1e-15);
        assert!((impedance(-0.0005, &SOLIMP) - 0.925).abs() < 1e-15);
        let mut last = 0.0;
        for k in 0..=100 {
            let d = impedance(-0.001 * k as f64 / 100.0, &SOLIMP);
            assert!(d >= last);
            last = d;
        }
    }
}
