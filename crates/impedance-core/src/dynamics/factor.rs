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
    for k in (1..nv).rev() {
        let path_k = paths.path(k);
        // every row i on k's path comes before row k
        let (head, tail) = ld.split_at_mut(paths.row(k).start);
        let row_k = &mut tail[..path_k.len()];
        // a vanishing pivot (a massless direction the loader let through) is clamped as MuJoCo's mj_factorM does
        row_k[0] = row_k[0].max(MIN_PIVOT);
        let dkk = row_k[0];
        for (n, &i) in path_k.iter().enumerate().skip(1) {
            let a = row_k[n] / dkk;
            // i's path is the rest of k's
            for (x, y) in head[paths.row(i)].iter_mut().zip(&row_k[n..]) {
                *x -= a * y;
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
    crate::model::work::tick(paths.nv());
    for i in (1..paths.nv()).rev() {
        let xi = x[i];
        if xi != 0.0 {
            let (row, path) = (&ld[paths.row(i)], paths.path(i));
            for m in 1..path.len() {
                x[path[m]] -= row[m] * xi;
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
    for i in 0..paths.nv() {
        let (row, path) = (&ld[paths.row(i)], paths.path(i));
        let mut s = x[i] / row[0];
        for m in 1..path.len() {
            s -= row[m] * x[path[m]];
        }
        x[i] = s;
    }
}

/// D(i), the pivot of DoF i in a packed factor.
#[inline]
pub fn pivot(paths: &DofPaths, ld: &[f64], i: usize) -> f64 {
    ld[paths.row(i).start]
}
