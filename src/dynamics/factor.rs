//! Sparse LᵀDL factorisation of the mass matrix along the kinematic tree (Featherstone RBDA §6.5, "LTDL";
//! MuJoCo's `mj_factorM` / `mj_solveM`). M(i, j) ≠ 0 only when j is on DoF i's path to the root (or i on j's),
//! and the factor has the same pattern: the two arms of Baxter never touch each other's entries, and the cost is
//! O(Σ depth²) instead of O(nv³).

use super::data::DofPaths;

/// Factor the nv×nv row-major symmetric `m` (+ `diag_add` on its diagonal) into `ld` in place of its lower
/// triangle: `ld(i, j)` for ancestors j of i holds L(i, j), `ld(i, i)` holds D(i). Other entries are untouched.
pub fn factor_ltdl(paths: &DofPaths, m: &[f64], diag_add: Option<&[f64]>, ld: &mut [f64]) {
    let nv = paths.nv();
    for i in 0..nv {
        for &j in paths.path(i) {
            ld[i * nv + j] = m[i * nv + j];
        }
        if let Some(d) = diag_add {
            ld[i * nv + i] += d[i];
        }
    }
    for k in (0..nv).rev() {
        let path = paths.path(k);
        let dkk = ld[k * nv + k];
        for (n, &i) in path.iter().enumerate().skip(1) {
            let a = ld[k * nv + i] / dkk;
            // i's own path is the rest of k's
            for &j in &path[n..] {
                ld[i * nv + j] -= a * ld[k * nv + j];
            }
            ld[k * nv + i] = a;
        }
    }
}

/// Solve (LᵀDL) x = b in place (`x` holds b on entry).
pub fn solve_ltdl(paths: &DofPaths, ld: &[f64], x: &mut [f64]) {
    let nv = paths.nv();
    // Lᵀ y = b
    for i in (0..nv).rev() {
        let xi = x[i];
        for &j in &paths.path(i)[1..] {
            x[j] -= ld[i * nv + j] * xi;
        }
    }
    // D z = y
    for (i, xi) in x.iter_mut().enumerate().take(nv) {
        *xi /= ld[i * nv + i];
    }
    // L x = z
    for i in 0..nv {
        let mut s = x[i];
        for &j in &paths.path(i)[1..] {
            s -= ld[i * nv + j] * x[j];
        }
        x[i] = s;
    }
}
