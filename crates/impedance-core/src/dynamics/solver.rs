//! The constraint solver (MuJoCo `engine_solver.c`): the forces of the rows built by [`super::constraint`] and
//! [`super::contact`], and the constrained acceleration.
//!
//! MuJoCo's convex problem is: minimise over q̈
//!   ½ (q̈ − q̈₀)ᵀ M (q̈ − q̈₀) + Σ_rows s_r(J_r q̈ − a_ref,r)
//! with s = ½ D x² on equality rows, on limit and contact rows while x < 0 (else 0), and on friction-loss rows
//! while |x| < R F (beyond, the linear Huber branch F |x| − ½ R F²; MuJoCo's `mj_constraintUpdate`). Its optimum
//! has forces f = −D (J q̈ − a_ref) clipped to each row's bounds: free on equality rows, ≥ 0 on limit rows and on
//! the frictionless and pyramidal contact rows, and in [−F, F] on friction rows. With A = J M⁻¹ Jᵀ and R = 1/D the
//! forces are the minimiser of the dual, the strictly convex box-constrained quadratic program
//!   min_f ½ fᵀ (A + R) f + fᵀ (J q̈₀ − a_ref)   subject to   lo_r ≤ f_r ≤ hi_r,
//! whose gradient y = (A + R) f + (J q̈₀ − a_ref) is J q̈ − a_ref + R f. [`solve_constraints`] solves it exactly
//! with the primal active-set method for bound constraints (Nocedal & Wright, *Numerical Optimization*, 2nd ed.,
//! Algorithm 16.3): finitely many steps, each a dense Cholesky solve on the rows off their bounds — the same
//! minimiser MuJoCo's Newton solver converges to (and its PGS and CG solvers, to their tolerance).

use super::Data;
use super::constraint::{Bound, ConstraintRows, MIN_VAL};
use super::factor::{finish_solve_ltdl, half_solve_ltdl_upto, pivot};
use crate::Model;

/// Constraint stage: solve for the row forces given `qacc_smooth` and the factor of M in `data.qld`, then
/// set `qfrc_constraint` = Jᵀ f and `qacc`.
pub fn solve_constraints(model: &Model, data: &mut Data) {
    let nv = model.nv;
    data.qfrc_constraint.fill(0.0);
    data.qacc.copy_from_slice(&data.qacc_smooth);
    let n = data.efc.n;
    if n == 0 {
        return;
    }
    let rows = &mut data.efc;
    let paths = &data.paths;
    // y_r = L⁻ᵀ J_rᵀ for each row; then A = J M⁻¹ Jᵀ = Yᵀ D⁻¹ Y
    // a row's half-solve is zero beyond its last non-zero Jacobian entry (descendants come after a DoF) and
    // outside its span (first..last + 1 of its non-zeros): the products below skip zeros, so summing over the
    // overlap of two spans alone adds the same terms in the same order
    for r in 0..n {
        let y = &mut rows.half[r * nv..(r + 1) * nv];
        y.copy_from_slice(&rows.jac[r * nv..(r + 1) * nv]);
        rows.span[r] = match y.iter().rposition(|&v| v != 0.0) {
            Some(last) => {
                half_solve_ltdl_upto(paths, &data.qld, y, last);
                (y.iter().position(|&v| v != 0.0).unwrap_or(last), last + 1)
            }
            None => (0, 0),
        };
    }
    for r in 0..n {
        for s in 0..=r {
            let mut a_rs = 0.0;
            let (first, end) = (rows.span[r].0.max(rows.span[s].0), rows.span[r].1.min(rows.span[s].1));
            for k in first..end {
                let (yr, ys) = (rows.half[r * nv + k], rows.half[s * nv + k]);
                if yr != 0.0 && ys != 0.0 {
                    a_rs += yr * ys / pivot(paths, &data.qld, k);
                }
            }
            rows.a_plus_r[r * n + s] = a_rs;
            rows.a_plus_r[s * n + r] = a_rs;
        }
        rows.a_plus_r[r * n + r] += rows.r[r];
        // y at f = 0: J q̈₀ − a_ref
        let jq: f64 = rows.jac[r * nv..(r + 1) * nv]
            .iter()
            .zip(&data.qacc_smooth)
            .map(|(j, a)| j * a)
            .sum();
        rows.rhs[r] = jq - rows.aref[r];
    }
    active_set(rows, n);
    // q̈ = q̈₀ + M⁻¹ Jᵀ f, one second half-solve for all rows: M⁻¹ Jᵀ f = L⁻¹ D⁻¹ (Σ_r f_r y_r)
    let dq = &mut data.scratch[0];
    dq.fill(0.0);
    for r in 0..n {
        let f = rows.force[r];
        let (jac, half) = (&rows.jac[r * nv..(r + 1) * nv], &rows.half[r * nv..(r + 1) * nv]);
        for ((q, d), (j, y)) in data
            .qfrc_constraint
            .iter_mut()
            .zip(dq.iter_mut())
            .zip(jac.iter().zip(half))
        {
            *q += j * f;
            *d += f * y;
        }
    }
    finish_solve_ltdl(paths, &data.qld, dq);
    for (a, d) in data.qacc.iter_mut().zip(dq.iter()) {
        *a += d;
    }
}

/// The dual problem min ½ fᵀ H f + fᵀ rhs over lower ≤ f ≤ upper, H = A + R (in `a_plus_r`), by the primal
/// active-set method for bound constraints (Nocedal & Wright, Algorithm 16.3). It starts at the feasible f = 0
/// with the limit rows that need no force (rhs ≥ 0) held at their bound 0 and every other row free; each
/// iteration solves for the free rows with the held ones at their bounds and moves toward that solution until a
/// free row meets a bound (which it is then held at); at the free optimum it releases the held row whose
/// gradient y = H f + rhs points most into the box (y < 0 at a lower bound, y > 0 at an upper one), or stops when
/// none does — the Karush–Kuhn–Tucker point, which is unique since H is positive definite.
fn active_set(rows: &mut ConstraintRows, n: usize) {
    for r in 0..n {
        rows.force[r] = 0.0;
        let held = rows.lower[r] == 0.0 && rows.upper[r] == f64::INFINITY && rows.rhs[r] >= 0.0;
        rows.bound[r] = if held { Bound::Lower } else { Bound::Free };
    }
    let max_iterations = 64 * n + 64;
    rows.converged = false;
    for _ in 0..max_iterations {
        solve_free(rows, n);
        // the longest step α ≤ 1 along step that keeps every free row within its bounds
        let (mut alpha, mut blocking) = (1.0, None);
        for r in 0..n {
            if rows.bound[r] != Bound::Free {
                continue;
            }
            let (f, p) = (rows.force[r], rows.step[r]);
            let (limit, side) = if p < 0.0 {
                (rows.lower[r], Bound::Lower)
            } else if p > 0.0 {
                (rows.upper[r], Bound::Upper)
            } else {
                continue;
            };
            let to_bound = ((limit - f) / p).max(0.0);
            if to_bound < alpha {
                (alpha, blocking) = (to_bound, Some((r, side)));
            }
        }
        for r in 0..n {
            if rows.bound[r] == Bound::Free {
                rows.force[r] += alpha * rows.step[r];
            }
        }
        if let Some((r, side)) = blocking {
            rows.bound[r] = side;
            rows.force[r] = if side == Bound::Lower {
                rows.lower[r]
            } else {
                rows.upper[r]
            };
            continue;
        }
        // at the optimum over the free rows: release the held row whose multiplier has the wrong sign
        let mut release = None;
        let mut worst = 0.0;
        for r in 0..n {
            let into_box = match rows.bound[r] {
                Bound::Free => continue,
                Bound::Lower => -gradient(rows, n, r),
                Bound::Upper => gradient(rows, n, r),
            };
            if into_box > worst {
                (worst, release) = (into_box, Some(r));
            }
        }
        match release {
            Some(r) => rows.bound[r] = Bound::Free,
            None => {
                rows.converged = true;
                break;
            }
        }
    }
}

/// Row `r` of the dual's gradient H f + rhs.
fn gradient(rows: &ConstraintRows, n: usize, r: usize) -> f64 {
    rows.rhs[r] + (0..n).map(|s| rows.a_plus_r[r * n + s] * rows.force[s]).sum::<f64>()
}

/// The step to the minimiser over the free rows with the held rows at their current forces: step_F = t_F − f_F
/// with H_FF t_F = −(rhs_F + H_FB f_B), a dense Cholesky solve of the small free block; 0 on held rows.
fn solve_free(rows: &mut ConstraintRows, n: usize) {
    // right-hand side −(rhs_F + H_FB f_B): the solve gives the free rows' target forces, the step is then
    // target − f (solving for the targets, not the steps, keeps an all-free solve one plain solve)
    let mut m = 0;
    for r in 0..n {
        rows.step[r] = 0.0;
        if rows.bound[r] == Bound::Free {
            let held: f64 = (0..n)
                .filter(|&s| rows.bound[s] != Bound::Free)
                .map(|s| rows.a_plus_r[r * n + s] * rows.force[s])
                .sum();
            rows.step[r] = -(rows.rhs[r] + held);
            rows.idx[m] = r;
            m += 1;
        }
    }
    let (chol, idx, step) = (&mut rows.chol, &rows.idx, &mut rows.step);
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
    // forward then backward substitution in place
    for a in 0..m {
        let mut s = step[idx[a]];
        for c in 0..a {
            s -= chol[a * m + c] * step[idx[c]];
        }
        step[idx[a]] = s / chol[a * m + a];
    }
    for a in (0..m).rev() {
        let mut s = step[idx[a]];
        for c in a + 1..m {
            s -= chol[c * m + a] * step[idx[c]];
        }
        step[idx[a]] = s / chol[a * m + a];
    }
    for &r in &idx[..m] {
        step[r] -= rows.force[r];
    }
}
