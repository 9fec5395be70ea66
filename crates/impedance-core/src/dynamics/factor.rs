//! Sparse LᵀDL factorisation of the mass matrix along the kinematic tree (Featherstone RBDA §6.5, "LTDL";
//! MuJoCo's `mj_factorM` / `mj_solveM`). M(i, j) ≠ 0 only when j is on DoF i's path to the root (or i on j's),
//! and the factor has the same pattern: the two arms of Baxter never touch each other's entries, and the cost is
//! O(Σ depth²) instead of O(nv³).
//!
//! The factor is stored packed by rows along the paths: row i holds L(i, path(i)[m]) at `adr(i) + m`, with D(i)
//! at m = 0. Since an ancestor's path is the tail of its descendant's, every update of the elimination is a
//! contiguous `row_i -= a · row_k[n..]`.

use super::data::DofPaths;

/// Smallest pivot D(k) kept (MuJoCo's `mjMINVAL`).
pub const MIN_PIVOT: f64 = 1e-15;

/// Factor the packed symmetric `m` (as [`super::crba`] writes it), plus `diag_add` on its diagonal, into the
/// packed `ld` (both of length `DofPaths::packed_len`).
pub fn factor_ltdl(paths: &DofPaths, m: &[f64], diag_add: Option<&[f64]>, ld: &mut [f64]) {
    let nv = paths.nv();
    ld.copy_from_slice(m);
    if let Some(d) = diag_add {
        for (i, di) in d.iter().enumerate().take(nv) {
            ld[paths.row(i).start] += di;
        }
    }
    factor_ltdl_in_place(paths, ld);
}

/// Factor the packed symmetric matrix held in `ld` in place (as [`factor_ltdl`] after its copy).
pub fn factor_ltdl_in_place(paths: &DofPaths, ld: &mut [f64]) {
    let nv = paths.nv();
    crate::model::work::tick(paths.packed_len());
    let (adr, flat) = (paths.adr(), paths.flat());
    for k in (1..nv).rev() {
        let (start, end) = (adr[k], adr[k + 1]);
        let len = end - start;
        let path_k = &flat[start..end];
        // every row i on k's path comes before row k
        let (head, tail) = ld.split_at_mut(start);
        let row_k = &mut tail[..len];
        // a vanishing pivot (a massless direction the loader let through) is clamped as MuJoCo's mj_factorM does
        row_k[0] = row_k[0].max(MIN_PIVOT);
        let dkk = row_k[0];
        for n in 1..len {
            let a = row_k[n] / dkk;
            // i's path is the rest of k's: its row has len − n entries
            let s = adr[path_k[n]];
            let (row_i, rest) = (&mut head[s..s + (len - n)], &row_k[n..]);
            for m in 0..row_i.len() {
                row_i[m] -= a * rest[m];
            }
            row_k[n] = a;
        }
    }
    // DoF 0 has no ancestors, so the loop above never took it as k: clamp its (now final) pivot here
    if nv > 0 {
        ld[0] = ld[0].max(MIN_PIVOT);
    }
}

/// Solve (LᵀDL) x = b in place (`x` holds b on entry).
pub fn solve_ltdl(paths: &DofPaths, ld: &[f64], x: &mut [f64]) {
    half_solve_ltdl(paths, ld, x);
    finish_solve_ltdl(paths, ld, x);
}

/// The first half of a solve, y = L⁻ᵀ b in place: then bᵀ M⁻¹ c = Σ_k y_b(k) y_c(k) / D(k), so a product like
/// J M⁻¹ Jᵀ needs one half-solve per row of J instead of a full solve per column. Zero entries of b cost nothing.
pub fn half_solve_ltdl(paths: &DofPaths, ld: &[f64], x: &mut [f64]) {
    half_solve_ltdl_upto(paths, ld, x, paths.nv().saturating_sub(1));
}

/// [`half_solve_ltdl`] for a right-hand side that is zero beyond DoF `last` (a DoF's descendants come after
/// it, so y = L⁻ᵀ b is zero there too): the same operations, without visiting the DoFs after `last`.
pub fn half_solve_ltdl_upto(paths: &DofPaths, ld: &[f64], x: &mut [f64], last: usize) {
    crate::model::work::tick(paths.nv());
    let (adr, flat) = (paths.adr(), paths.flat());
    for i in (1..=last.min(paths.nv().saturating_sub(1))).rev() {
        let xi = x[i];
        if xi != 0.0 {
            let (s, e) = (adr[i] + 1, adr[i + 1]);
            for (l, &j) in ld[s..e].iter().zip(&flat[s..e]) {
                x[j] -= l * xi;
            }
        }
    }
}

/// [`half_solve_ltdl_upto`] of three right-hand sides at once, `x` holding them one after the other (nv each):
/// each gets exactly the operations of its own half-solve, in the same order (a zero entry skips its update as
/// there), with each row of the factor read once for all three.
pub fn half_solve3_ltdl_upto(paths: &DofPaths, ld: &[f64], x: &mut [f64], last: usize) {
    let nv = paths.nv();
    crate::model::work::tick(3 * nv);
    let (adr, flat) = (paths.adr(), paths.flat());
    let (x0, rest) = x.split_at_mut(nv);
    let (x1, x2) = rest.split_at_mut(nv);
    let x2 = &mut x2[..nv];
    for i in (1..=last.min(nv.saturating_sub(1))).rev() {
        let (a, b, c) = (x0[i], x1[i], x2[i]);
        let (s, e) = (adr[i] + 1, adr[i + 1]);
        let (row, path) = (&ld[s..e], &flat[s..e]);
        if a != 0.0 && b != 0.0 && c != 0.0 {
            for (l, &j) in row.iter().zip(path) {
                x0[j] -= l * a;
                x1[j] -= l * b;
                x2[j] -= l * c;
            }
        } else {
            for (y, v) in [(&mut *x0, a), (&mut *x1, b), (&mut *x2, c)] {
                if v != 0.0 {
                    for (l, &j) in row.iter().zip(path) {
                        y[j] -= l * v;
                    }
                }
            }
        }
    }
}

/// The first half of a solve for a right-hand side `scale · e_dof`: y = L⁻ᵀ (scale · e_dof), which is non-zero only
/// on the DoF's path. `y` must be zero on entry (it is left zero off the path). With these half-solves,
/// (M⁻¹)(i, j) = Σ_k y_i(k) y_j(k) / D(k) costs a walk along two paths instead of a solve.
pub fn half_solve_unit(paths: &DofPaths, ld: &[f64], dof: usize, scale: f64, y: &mut [f64]) {
    y[dof] = scale;
    for &n in paths.path(dof) {
        let yn = y[n];
        for (l, &j) in ld[paths.row(n)].iter().zip(paths.path(n)).skip(1) {
            y[j] -= l * yn;
        }
    }
}

/// The second half of a solve: given y = L⁻ᵀ b in `x`, leave x = L⁻¹ D⁻¹ y = M⁻¹ b.
pub fn finish_solve_ltdl(paths: &DofPaths, ld: &[f64], x: &mut [f64]) {
    // D z = y, then L x = z
    crate::model::work::tick(paths.packed_len());
    let (adr, flat) = (paths.adr(), paths.flat());
    for i in 0..paths.nv() {
        let (start, end) = (adr[i], adr[i + 1]);
        let mut s = x[i] / ld[start];
        for (l, &j) in ld[start + 1..end].iter().zip(&flat[start + 1..end]) {
            s -= l * x[j];
        }
        x[i] = s;
    }
}

/// D(i), the pivot of DoF i in a packed factor.
#[inline]
pub fn pivot(paths: &DofPaths, ld: &[f64], i: usize) -> f64 {
    ld[paths.row(i).start]
}
