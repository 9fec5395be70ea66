//! Sparse LᵀDL factorisation of the mass matrix along the kinematic tree (Featherstone RBDA §6.5, "LTDL";
//! MuJoCo's `mj_factorM` / `mj_solveM`). M(i, j) ≠ 0 only when j is an ancestor DoF of i (or i of j), and the
//! factor has the same pattern: the two arms of Baxter never touch each other's entries, and the cost is
//! O(Σ depth²) instead of O(nv³).

use crate::Model;

/// Factor the nv×nv row-major symmetric `m` (+ `diag_add` on its diagonal) into `ld` in place of its lower
/// triangle: `ld(i, j)` for ancestors j of i holds L(i, j), `ld(i, i)` holds D(i). Upper entries are untouched.
pub fn factor_ltdl(model: &Model, m: &[f64], diag_add: Option<&[f64]>, ld: &mut [f64]) {
    let nv = model.nv;
    // copy the sparse lower part
    for i in 0..nv {
        let mut j = Some(i);
        while let Some(jj) = j {
            ld[i * nv + jj] = m[i * nv + jj];
            j = model.dof_parent[jj];
        }
        if let Some(d) = diag_add {
            ld[i * nv + i] += d[i];
        }
    }
    for k in (0..nv).rev() {
        let dkk = ld[k * nv + k];
        let mut i = model.dof_parent[k];
        while let Some(ii) = i {
            let a = ld[k * nv + ii] / dkk;
            let mut j = Some(ii);
            while let Some(jj) = j {
                ld[ii * nv + jj] -= a * ld[k * nv + jj];
                j = model.dof_parent[jj];
            }
            ld[k * nv + ii] = a;
            i = model.dof_parent[ii];
        }
    }
}

/// Solve (LᵀDL) x = b in place (`x` holds b on entry).
pub fn solve_ltdl(model: &Model, ld: &[f64], x: &mut [f64]) {
    let nv = model.nv;
    // Lᵀ y = b
    for i in (0..nv).rev() {
        let mut j = model.dof_parent[i];
        while let Some(jj) = j {
            x[jj] -= ld[i * nv + jj] * x[i];
            j = model.dof_parent[jj];
        }
    }
    // D z = y
    for (i, xi) in x.iter_mut().enumerate().take(nv) {
        *xi /= ld[i * nv + i];
    }
    // L x = z
    for i in 0..nv {
        let mut j = model.dof_parent[i];
        while let Some(jj) = j {
            x[i] -= ld[i * nv + jj] * x[jj];
            j = model.dof_parent[jj];
        }
    }
}
