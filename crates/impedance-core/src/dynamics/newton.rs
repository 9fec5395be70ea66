//! The primal Newton solver (MuJoCo 4.0.1 `engine_solver.c`, `mj_solNewton`, with `mj_constraintUpdate`'s cost
//! per row): minimise over q̈ the convex cost
//!   C(q̈) = ½ (q̈ − q̈₀)ᵀ M (q̈ − q̈₀) + Σ s(J q̈ − a_ref)
//! whose constraint terms s are, per row with D = 1/R and x = J_r q̈ − a_ref,r: ½ D x² on equality rows; on limit,
//! frictionless and pyramidal contact rows ½ D x² while x < 0, else 0; on friction-loss rows of bound F the Huber
//! function (½ D x² for |x| < R F, else F |x| − ½ R F²); and per elliptic contact of condim d, with
//! N = μ x₀ and u_j = μ_j x_j (j ≥ 1), T = |u|, in three zones: 0 when N ≥ μ T (the top: separating or sticking
//! inside the cone), ½ Σ D_j x_j² when μ N + T ≤ 0 (the bottom), else ½ D_m (N − μ T)² with
//! D_m = D₀ / (μ² (1 + μ²)) (the cone's side). The forces are f = −∂s/∂x.
//!
//! Each iteration: the gradient g = M q̈ − qfrc_smooth − Jᵀ f, the Hessian H = M + Jᵀ ∂²s J (with the cone's
//! d×d Hessian on the side zone), its Cholesky factor, the Newton direction −H⁻¹ g, and a line search along it
//! (a safeguarded 1-D Newton iteration on the convex, continuously differentiable C(q̈ + α d), stopped when
//! |φ'(α)| ≤ 1e-10 |φ'(0)|: φ is piecewise quadratic, so on one piece it lands at the zero up to round-off). It
//! starts from the better of q̈₀ and the previous step's q̈ (MuJoCo's warm start) and stops when the gradient is
//! at round-off (1e-14 of the forces it balances) or a step no longer moves q̈, so it returns the minimiser
//! MuJoCo's Newton solver approaches at tolerance 1e-15 (the two agree to ~1e-8 relative: MuJoCo's own stopping
//! rule).
//!
//! Sparsity: J is taken row by row over its non-zeros (a contact's rows over the DoFs of its two bodies' paths
//! to the root), and H is factored inside its envelope — row i from the first column any row or M couples to
//! DoF i — so that a scene of many free bodies costs what its couplings do, not nv³. The step is
//! allocation-free: the scratch is sized once ([`NewtonScratch::new`]).

use super::Data;
use super::constraint::{ConstraintRows, RowKind};
use crate::Model;

/// Most Newton iterations per solve (MuJoCo's default `iterations` is 100; the exact stopping rule below ends
/// much earlier).
pub const MAX_ITERATIONS: usize = 200;
/// Most iterations of one line search.
const MAX_LINE_ITERATIONS: usize = 60;
/// The line search stops once |φ'(α)| is below this fraction of |φ'(0)|.
const LINE_TOLERANCE: f64 = 1e-10;

/// Which rows' terms are quadratic at a point (their D enters the Hessian), and each elliptic contact on its
/// cone's side with its d × d cost Hessian in x (stored at the contact's first row).
#[derive(Debug, Clone, Default)]
struct Pattern {
    quadratic: Vec<bool>,
    cone_h: Vec<[f64; 36]>,
    cone_side: Vec<bool>,
}

/// Preallocated Newton scratch: dense nv × nv Hessian and its factor, nv vectors, per-row residuals.
#[derive(Debug, Clone, Default)]
pub struct NewtonScratch {
    mass: Vec<f64>,
    hess: Vec<f64>,
    qacc: Vec<f64>,
    grad: Vec<f64>,
    dir: Vec<f64>,
    mdir: Vec<f64>,
    ma: Vec<f64>,
    jar: Vec<f64>,
    jdir: Vec<f64>,
    trial: Vec<f64>,
    pattern: Pattern,
    /// Each row's non-zero Jacobian columns (CSR: `nz_col[nz_adr[r]..nz_adr[r + 1]]`, ascending), found once
    /// per solve: every product with J skips the zeros.
    nz_adr: Vec<usize>,
    nz_col: Vec<usize>,
    /// The rows' values at those columns.
    nz_val: Vec<f64>,
    /// The envelope of the Hessian's lower triangle: row i's first possibly non-zero column (M's along the
    /// DoF's path, and each row's that touches the DoF). The Cholesky factor stays inside it.
    first: Vec<usize>,
    /// The same for M alone (its row i is zero left of the first DoF of i's path).
    mfirst: Vec<usize>,
    /// Warm start: the last solve's acceleration (empty before the first).
    pub warm: Vec<f64>,
    /// The last solve's Newton iterations and line-search evaluations (MuJoCo's `solver_niter`).
    pub iterations: usize,
    pub line_evaluations: usize,
}

impl NewtonScratch {
    pub fn new(nv: usize, rows: usize) -> Self {
        NewtonScratch {
            mass: vec![0.0; nv * nv],
            hess: vec![0.0; nv * nv],
            qacc: vec![0.0; nv],
            grad: vec![0.0; nv],
            dir: vec![0.0; nv],
            mdir: vec![0.0; nv],
            ma: vec![0.0; nv],
            jar: vec![0.0; rows],
            jdir: vec![0.0; rows],
            trial: vec![0.0; rows],
            pattern: Pattern {
                quadratic: vec![false; rows],
                cone_h: vec![[0.0; 36]; rows],
                cone_side: vec![false; rows],
            },
            nz_adr: vec![0; rows + 1],
            nz_col: vec![0; rows * nv],
            nz_val: vec![0.0; rows * nv],
            first: vec![0; nv],
            mfirst: vec![0; nv],
            warm: Vec::with_capacity(nv),
            iterations: 0,
            line_evaluations: 0,
        }
    }
}

/// The condim of an elliptic contact group starting at row `r` (rows of one contact are consecutive).
fn group_len(rows: &ConstraintRows, r: usize) -> usize {
    let RowKind::Contact(c) = rows.kind[r] else { return 1 };
    let mut k = r + 1;
    while k < rows.n && rows.kind[k] == RowKind::Contact(c) {
        k += 1;
    }
    k - r
}

/// Whether the rows from `r` are an elliptic contact (more than one row per contact, not a pyramid).
fn is_elliptic(rows: &ConstraintRows, r: usize) -> bool {
    matches!(rows.kind[r], RowKind::Contact(_)) && rows.elliptic[r]
}

/// The constraint cost at residuals `x` (n rows), with the forces written to `force` when given and the
/// Hessian pattern recorded in `s` when `hessian` is set (MuJoCo `mj_constraintUpdate`).
fn constraint_cost(
    rows: &ConstraintRows,
    x: &[f64],
    mut force: Option<&mut [f64]>,
    s: &mut Pattern,
    hessian: bool,
) -> f64 {
    let n = rows.n;
    let mut cost = 0.0;
    let mut r = 0;
    while r < n {
        let d = 1.0 / rows.r[r];
        if is_elliptic(rows, r) {
            let dim = group_len(rows, r);
            let (mu, fr) = (rows.mu[r], &rows.friction[r]);
            let nrm = x[r] * mu;
            let mut u = [0.0; 6];
            for j in 1..dim {
                u[j] = x[r + j] * fr[j - 1];
            }
            let t = u[1..dim].iter().map(|v| v * v).sum::<f64>().sqrt();
            if hessian {
                s.cone_side[r] = false;
                for j in 0..dim {
                    s.quadratic[r + j] = false;
                }
            }
            if nrm >= mu * t || (t <= 0.0 && nrm >= 0.0) {
                if let Some(f) = force.as_deref_mut() {
                    f[r..r + dim].fill(0.0);
                }
            } else if mu * nrm + t <= 0.0 || (t <= 0.0 && nrm < 0.0) {
                for j in 0..dim {
                    let dj = 1.0 / rows.r[r + j];
                    cost += 0.5 * dj * x[r + j] * x[r + j];
                    if let Some(f) = force.as_deref_mut() {
                        f[r + j] = -dj * x[r + j];
                    }
                    if hessian {
                        s.quadratic[r + j] = true;
                    }
                }
            } else {
                let dm = d / (mu * mu * (1.0 + mu * mu));
                let nmt = nrm - mu * t;
                cost += 0.5 * dm * nmt * nmt;
                if let Some(f) = force.as_deref_mut() {
                    f[r] = -dm * nmt * mu;
                    for j in 1..dim {
                        f[r + j] = -f[r] / t * u[j] * fr[j - 1];
                    }
                }
                if hessian {
                    s.cone_side[r] = true;
                    let h = &mut s.cone_h[r];
                    let scale = |j: usize| if j == 0 { mu } else { fr[j - 1] };
                    h[0] = dm * mu * mu;
                    for j in 1..dim {
                        let v = -mu / t * u[j] * dm * scale(0) * scale(j);
                        h[j] = v;
                        h[j * dim] = v;
                        for k in 1..dim {
                            let diag = if j == k { mu * mu - mu * nrm / t } else { 0.0 };
                            h[j * dim + k] = (mu * nrm / (t * t * t) * u[j] * u[k] + diag) * dm * scale(j) * scale(k);
                        }
                    }
                }
            }
            r += dim;
            continue;
        }
        let xr = x[r];
        let (f, c, quad) = match rows.kind[r] {
            RowKind::Equality(_) => (-d * xr, 0.5 * d * xr * xr, true),
            RowKind::DofFriction(_) | RowKind::TendonFriction(_) => {
                let fl = rows.upper[r];
                let rf = rows.r[r] * fl;
                if xr <= -rf {
                    (fl, -fl * xr - 0.5 * rf * fl, false)
                } else if xr >= rf {
                    (-fl, fl * xr - 0.5 * rf * fl, false)
                } else {
                    (-d * xr, 0.5 * d * xr * xr, true)
                }
            }
            _ => {
                if xr < 0.0 {
                    (-d * xr, 0.5 * d * xr * xr, true)
                } else {
                    (0.0, 0.0, false)
                }
            }
        };
        cost += c;
        if let Some(fo) = force.as_deref_mut() {
            fo[r] = f;
        }
        if hessian {
            s.quadratic[r] = quad;
        }
        r += 1;
    }
    cost
}

/// Row `q` of the compressed Jacobian: its columns (ascending) and values.
fn sparse_row<'a>(s_adr: &[usize], s_col: &'a [usize], s_val: &'a [f64], q: usize) -> (&'a [usize], &'a [f64]) {
    let range = s_adr[q]..s_adr[q + 1];
    (&s_col[range.clone()], &s_val[range])
}

/// The lower triangle of H += w · a bᵀ for two compressed rows (columns ascending; H nv × nv, row-major).
fn add_outer(h: &mut [f64], nv: usize, w: f64, (ca, va): (&[usize], &[f64]), (cb, vb): (&[usize], &[f64])) {
    for (&i, &a) in ca.iter().zip(va) {
        let wa = w * a;
        let row = &mut h[i * nv..i * nv + i + 1];
        for (&k, &b) in cb.iter().zip(vb) {
            if k > i {
                break;
            }
            row[k] += wa * b;
        }
    }
}

/// The lower triangle of H += w · a aᵀ for one compressed row: entry p pairs with entries 0..=p.
fn add_square(h: &mut [f64], nv: usize, w: f64, (c, v): (&[usize], &[f64])) {
    for (p, (&i, &a)) in c.iter().zip(v).enumerate() {
        let wa = w * a;
        let row = &mut h[i * nv..i * nv + i + 1];
        for (&k, &b) in c[..=p].iter().zip(&v[..=p]) {
            row[k] += wa * b;
        }
    }
}

/// J_r · v for compressed row r.
fn row_dot(s_adr: &[usize], s_col: &[usize], s_val: &[f64], r: usize, v: &[f64]) -> f64 {
    let (c, j) = sparse_row(s_adr, s_col, s_val, r);
    c.iter().zip(j).map(|(&k, &a)| a * v[k]).sum()
}

/// x = J q̈ − a_ref for the first n rows.
fn residuals(rows: &ConstraintRows, (adr, col, val): (&[usize], &[usize], &[f64]), qacc: &[f64], x: &mut [f64]) {
    for (r, (xr, aref)) in x.iter_mut().zip(&rows.aref).enumerate().take(rows.n) {
        *xr = row_dot(adr, col, val, r, qacc) - aref;
    }
}

/// y = M v (symmetric M from its lower triangle, nv × nv row-major, zero left of `mfirst` in each row).
fn mul_mass(m: &[f64], mfirst: &[usize], v: &[f64], y: &mut [f64]) {
    let nv = v.len();
    y.fill(0.0);
    for i in 0..nv {
        let row = &m[i * nv..(i + 1) * nv];
        let mut yi = row[i] * v[i];
        for j in mfirst[i]..i {
            yi += row[j] * v[j];
            y[j] += row[j] * v[i];
        }
        y[i] += yi;
    }
}

/// In-place Cholesky of the SPD matrix `a` (nv × nv, lower triangle, zero left of `first` in each row: the
/// factor is too), pivots below 1e-15 raised to it; false when an entry is not finite.
fn cholesky(a: &mut [f64], nv: usize, first: &[usize]) -> bool {
    for i in 0..nv {
        let fi = first[i];
        for j in fi..i {
            let start = fi.max(first[j]);
            let mut v = a[i * nv + j];
            for k in start..j {
                v -= a[i * nv + k] * a[j * nv + k];
            }
            a[i * nv + j] = v / a[j * nv + j];
        }
        let mut d = a[i * nv + i];
        for k in fi..i {
            d -= a[i * nv + k] * a[i * nv + k];
        }
        if !d.is_finite() {
            return false;
        }
        // as MuJoCo's `mju_cholFactor` with mindiag mjMINVAL: a pivot lost to round-off is raised, not fatal
        a[i * nv + i] = d.max(1e-15).sqrt();
    }
    true
}

/// Solve L Lᵀ x = b in place (L from [`cholesky`], inside the envelope `first`).
fn cholesky_solve(l: &[f64], nv: usize, first: &[usize], x: &mut [f64]) {
    for i in 0..nv {
        let mut v = x[i];
        for k in first[i]..i {
            v -= l[i * nv + k] * x[k];
        }
        x[i] = v / l[i * nv + i];
    }
    for i in (0..nv).rev() {
        x[i] /= l[i * nv + i];
        let xi = x[i];
        for k in first[i]..i {
            x[k] -= l[i * nv + k] * xi;
        }
    }
}

/// The total cost at acceleration `qacc` (with `ma` = M qacc precomputed): the Gauss term
/// ½ (a − a₀)ᵀ M (a − a₀) = ½ aᵀ M a − aᵀ qfrc_smooth + const (M a₀ = qfrc_smooth; the constant dropped) plus
/// the constraints'.
fn total_cost(rows: &ConstraintRows, qfrc_smooth: &[f64], qacc: &[f64], ma: &[f64], x: &[f64], s: &mut Pattern) -> f64 {
    let gauss: f64 = qacc.iter().zip(ma).map(|(a, m)| 0.5 * a * m).sum::<f64>()
        - qacc.iter().zip(qfrc_smooth).map(|(a, f)| a * f).sum::<f64>();
    gauss + constraint_cost(rows, x, None, s, false)
}

/// Row `r`'s non-zero columns and the envelope of the Hessian (see [`NewtonScratch`]), for the current rows.
fn sparsity(model: &Model, data: &Data, s: &mut NewtonScratch, nv: usize) {
    let rows = &data.efc;
    let n = rows.n;
    let mut at = 0;
    for r in 0..n {
        s.nz_adr[r] = at;
        if let RowKind::Contact(ci) = rows.kind[r] {
            // a contact's rows share their columns: the DoFs that move one body but not the other (ascending;
            // a column there may still be zero)
            if r > 0 && rows.kind[r - 1] == rows.kind[r] {
                let (a, b) = (s.nz_adr[r - 1], s.nz_adr[r]);
                s.nz_col.copy_within(a..b, b);
                at = b + (b - a);
                continue;
            }
            let c = &data.collisions.contacts()[ci];
            let (b1, b2) = (model.geoms[c.geom[0]].body, model.geoms[c.geom[1]].body);
            let (p1, p2) = super::contact::exclusive_paths(&data.paths, &data.body_last_dof, b1, b2);
            let (mut i, mut j) = (p1.len(), p2.len());
            while i > 0 || j > 0 {
                let next = match (i > 0, j > 0) {
                    (true, true) if p1[i - 1] == p2[j - 1] => {
                        j -= 1;
                        i -= 1;
                        p1[i]
                    }
                    (true, true) if p1[i - 1] < p2[j - 1] => {
                        i -= 1;
                        p1[i]
                    }
                    (true, _) if j == 0 => {
                        i -= 1;
                        p1[i]
                    }
                    _ => {
                        j -= 1;
                        p2[j]
                    }
                };
                s.nz_col[at] = next;
                at += 1;
            }
            continue;
        }
        for (k, &v) in rows.jac[r * nv..(r + 1) * nv].iter().enumerate() {
            s.nz_col[at] = k;
            at += usize::from(v != 0.0);
        }
    }
    s.nz_adr[n] = at;
    for r in 0..n {
        let j = &rows.jac[r * nv..(r + 1) * nv];
        for p in s.nz_adr[r]..s.nz_adr[r + 1] {
            s.nz_val[p] = j[s.nz_col[p]];
        }
    }
    for i in 0..nv {
        // DoFs decrease along a path: its last is the tree's first
        s.mfirst[i] = data.paths.path(i).last().copied().unwrap_or(i).min(i);
        s.first[i] = s.mfirst[i];
    }
    // a row couples all its columns (an elliptic contact: all its rows' columns)
    let mut r = 0;
    while r < n {
        let dim = if is_elliptic(rows, r) { group_len(rows, r) } else { 1 };
        let lo = (r..r + dim)
            .filter(|&q| s.nz_adr[q] < s.nz_adr[q + 1])
            .map(|q| s.nz_col[s.nz_adr[q]])
            .min();
        if let Some(lo) = lo {
            for q in r..r + dim {
                for &i in &s.nz_col[s.nz_adr[q]..s.nz_adr[q + 1]] {
                    s.first[i] = s.first[i].min(lo);
                }
            }
        }
        r += dim;
    }
}

/// Constraint stage with the primal Newton method: `qacc`, the row forces and `qfrc_constraint`.
pub fn solve_newton(model: &Model, data: &mut Data) {
    let nv = model.nv;
    let n = data.efc.n;
    data.qfrc_constraint.fill(0.0);
    data.qacc.copy_from_slice(&data.qacc_smooth);
    if n == 0 || nv == 0 {
        return;
    }
    let mut s = std::mem::take(&mut data.newton);
    if s.mass.len() != nv * nv || s.jar.len() < n {
        s = NewtonScratch::new(nv, data.efc.kind.len().max(n));
    }
    sparsity(model, data, &mut s, nv);
    // M's lower triangle inside its envelope (the rest of `mass` is never written, so stays zero)
    for i in 0..nv {
        s.mass[i * nv + s.mfirst[i]..=i * nv + i].fill(0.0);
        for (m, &j) in data.qm[data.paths.row(i)].iter().zip(data.paths.path(i)) {
            s.mass[i * nv + j] = *m;
        }
    }
    let rows = &mut data.efc;
    let smooth = &data.qfrc_smooth[..];
    // start: the better of q̈₀ and the warm start
    s.qacc.copy_from_slice(&data.qacc_smooth);
    mul_mass(&s.mass, &s.mfirst, &s.qacc, &mut s.ma);
    residuals(rows, (&s.nz_adr, &s.nz_col, &s.nz_val), &s.qacc, &mut s.jar);
    let cost = total_cost(rows, smooth, &s.qacc, &s.ma, &s.jar, &mut s.pattern);
    if s.warm.len() == nv && s.warm.iter().all(|v| v.is_finite()) {
        let warm = std::mem::take(&mut s.warm);
        mul_mass(&s.mass, &s.mfirst, &warm, &mut s.mdir);
        residuals(rows, (&s.nz_adr, &s.nz_col, &s.nz_val), &warm, &mut s.trial);
        let trial = std::mem::take(&mut s.trial);
        let c = total_cost(rows, smooth, &warm, &s.mdir, &trial, &mut s.pattern);
        if c < cost {
            s.qacc.copy_from_slice(&warm);
            s.ma.copy_from_slice(&s.mdir);
            s.jar[..n].copy_from_slice(&trial[..n]);
        }
        s.trial = trial;
        s.warm = warm;
    }
    s.iterations = 0;
    s.line_evaluations = 0;
    let mut current = false;
    for _ in 0..MAX_ITERATIONS {
        s.iterations += 1;
        // forces, Hessian pattern, gradient
        let mut force = std::mem::take(&mut rows.force);
        constraint_cost(rows, &s.jar, Some(&mut force[..]), &mut s.pattern, true);
        // stop at round-off: the gradient below 1e-14 of the forces it balances
        let jtf = &mut s.dir;
        jtf.fill(0.0);
        for (r, &f) in force.iter().enumerate().take(n) {
            if f != 0.0 {
                let (c, j) = sparse_row(&s.nz_adr, &s.nz_col, &s.nz_val, r);
                for (&k, &a) in c.iter().zip(j) {
                    jtf[k] += a * f;
                }
            }
        }
        let mut gscale = 0.0f64;
        for (((g, &ma), &sm), &t) in s.grad.iter_mut().zip(&s.ma).zip(smooth).zip(jtf.iter()) {
            *g = ma - sm - t;
            gscale = gscale.max(ma.abs()).max(sm.abs()).max(t.abs());
        }
        rows.force = force;
        let gnorm = s.grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        if gnorm <= 1e-14 * gscale || gnorm == 0.0 {
            // the forces and Jᵀ f (in `dir`) are the final point's
            current = true;
            break;
        }
        // Hessian H = M + Jᵀ ∂²s J, inside the envelope
        for i in 0..nv {
            let row = i * nv;
            s.hess[row + s.first[i]..=row + i].copy_from_slice(&s.mass[row + s.first[i]..=row + i]);
        }
        let mut r = 0;
        while r < n {
            // an elliptic contact's rows as one: its cone Hessian on the cone's side, else its quadratic rows
            let dim = if is_elliptic(rows, r) { group_len(rows, r) } else { 1 };
            let row = |q: usize| sparse_row(&s.nz_adr, &s.nz_col, &s.nz_val, q);
            if dim > 1 && s.pattern.cone_side[r] {
                let h = &s.pattern.cone_h[r];
                for a in 0..dim {
                    for b in 0..dim {
                        let hab = h[a * dim + b];
                        if hab != 0.0 {
                            add_outer(&mut s.hess, nv, hab, row(r + a), row(r + b));
                        }
                    }
                }
            } else {
                for a in 0..dim {
                    if s.pattern.quadratic[r + a] {
                        let q = r + a;
                        add_square(&mut s.hess, nv, 1.0 / rows.r[q], row(q));
                    }
                }
            }
            r += dim;
        }
        if !cholesky(&mut s.hess, nv, &s.first) {
            break;
        }
        for i in 0..nv {
            s.dir[i] = -s.grad[i];
        }
        cholesky_solve(&s.hess, nv, &s.first, &mut s.dir);
        // exact line search on φ(α) = C(q̈ + α d)
        mul_mass(&s.mass, &s.mfirst, &s.dir, &mut s.mdir);
        for r in 0..n {
            s.jdir[r] = row_dot(&s.nz_adr, &s.nz_col, &s.nz_val, r, &s.dir);
        }
        let dmd: f64 = s.dir.iter().zip(&s.mdir).map(|(a, b)| a * b).sum();
        // φ'(α) and φ''(α) from the forces and Hessian pattern at q̈ + α d
        // φ'(α), φ''(α), and the sum of |terms| of φ' (its round-off scale)
        let slope = |alpha: f64, s: &mut NewtonScratch, rows: &mut ConstraintRows| -> (f64, f64, f64) {
            for r in 0..n {
                s.trial[r] = s.jar[r] + alpha * s.jdir[r];
            }
            let mut force = std::mem::take(&mut rows.force);
            let trial = std::mem::take(&mut s.trial);
            constraint_cost(rows, &trial, Some(&mut force[..]), &mut s.pattern, true);
            s.trial = trial;
            let (mut d1, mut scale) = (0.0f64, 0.0f64);
            for (((&ma, &md), &sm), &d) in s.ma.iter().zip(&s.mdir).zip(smooth).zip(&s.dir) {
                let t = (ma + alpha * md - sm) * d;
                d1 += t;
                scale += t.abs();
            }
            let mut d2 = dmd;
            let mut r = 0;
            while r < n {
                if is_elliptic(rows, r) {
                    let dim = group_len(rows, r);
                    for a in 0..dim {
                        let t = force[r + a] * s.jdir[r + a];
                        d1 -= t;
                        scale += t.abs();
                    }
                    if s.pattern.cone_side[r] {
                        let h = s.pattern.cone_h[r];
                        for a in 0..dim {
                            for b in 0..dim {
                                d2 += s.jdir[r + a] * h[a * dim + b] * s.jdir[r + b];
                            }
                        }
                    } else {
                        for a in 0..dim {
                            if s.pattern.quadratic[r + a] {
                                d2 += s.jdir[r + a] * s.jdir[r + a] / rows.r[r + a];
                            }
                        }
                    }
                    r += dim;
                    continue;
                }
                let t = force[r] * s.jdir[r];
                d1 -= t;
                scale += t.abs();
                if s.pattern.quadratic[r] {
                    d2 += s.jdir[r] * s.jdir[r] / rows.r[r];
                }
                r += 1;
            }
            rows.force = force;
            (d1, d2, scale)
        };
        // φ'(0) = gᵀ d (the gradient is the cost's at α = 0)
        let d0: f64 = s.grad.iter().zip(&s.dir).map(|(g, d)| g * d).sum();
        if d0 >= 0.0 {
            break;
        }
        let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
        let mut alpha = 1.0;
        for _ in 0..MAX_LINE_ITERATIONS {
            s.line_evaluations += 1;
            let (d1, d2, scale) = slope(alpha, &mut s, rows);
            // φ is piecewise quadratic on pyramids (smooth on a cone's side): on one piece the Newton step on φ'
            // lands at its zero up to round-off, and the outer iteration polishes what a looser stop leaves; a
            // slope within its own round-off is zero
            if d1.abs() <= LINE_TOLERANCE * d0.abs() || d1.abs() <= 1e-13 * scale {
                break;
            }
            if d1 < 0.0 {
                lo = alpha;
            } else {
                hi = alpha;
            }
            let mut next = if d2 > 0.0 { alpha - d1 / d2 } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = if hi.is_finite() { 0.5 * (lo + hi) } else { 2.0 * alpha };
            }
            if (next - alpha).abs() <= 1e-15 * alpha.abs().max(1e-300) {
                alpha = next;
                break;
            }
            alpha = next;
        }
        for i in 0..nv {
            s.qacc[i] += alpha * s.dir[i];
            s.ma[i] += alpha * s.mdir[i];
        }
        for r in 0..n {
            s.jar[r] += alpha * s.jdir[r];
        }
        // the cost's changes vanish under its round-off long before the gradient does: stop on the step instead,
        // once it no longer moves q̈
        let moved = s.dir.iter().fold(0.0f64, |m, d| m.max((alpha * d).abs()));
        let size = s.qacc.iter().fold(1.0f64, |m, a| m.max(a.abs()));
        if moved <= 1e-15 * size {
            break;
        }
    }
    if current {
        data.qfrc_constraint.copy_from_slice(&s.dir);
    } else {
        // final forces from the final point
        let mut force = std::mem::take(&mut rows.force);
        constraint_cost(rows, &s.jar, Some(&mut force[..]), &mut s.pattern, false);
        rows.force = force;
        for r in 0..n {
            let f = rows.force[r];
            if f != 0.0 {
                let (c, j) = sparse_row(&s.nz_adr, &s.nz_col, &s.nz_val, r);
                for (&k, &a) in c.iter().zip(j) {
                    data.qfrc_constraint[k] += a * f;
                }
            }
        }
    }
    data.qacc.copy_from_slice(&s.qacc);
    s.warm.clear();
    s.warm.extend_from_slice(&s.qacc);
    rows.converged = true;
    data.newton = s;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An SPD matrix coupling DoFs in blocks of 3 with each next block (a chain of free bodies), its envelope,
    /// and a right-hand side.
    fn banded(nv: usize, seed: u64) -> (Vec<f64>, Vec<usize>, Vec<f64>) {
        let mut rng = fastrand::Rng::with_seed(seed);
        let first: Vec<usize> = (0..nv).map(|i| (i / 3).saturating_sub(1) * 3).collect();
        let mut a = vec![0.0; nv * nv];
        for i in 0..nv {
            for j in first[i]..i {
                let v = rng.f64() - 0.5;
                a[i * nv + j] = v;
                a[j * nv + i] = v;
            }
            a[i * nv + i] = 8.0 + rng.f64();
        }
        let b = (0..nv).map(|_| rng.f64() - 0.5).collect();
        (a, first, b)
    }

    /// The envelope Cholesky solves H x = b as the dense one would (residual at round-off), and the symmetric
    /// envelope product is the dense product.
    #[test]
    fn envelope_cholesky_and_product_match_dense() {
        for (nv, seed) in [(3, 1), (12, 2), (30, 3)] {
            let (a, first, b) = banded(nv, seed);
            let mut l = a.clone();
            assert!(cholesky(&mut l, nv, &first));
            let mut x = b.clone();
            cholesky_solve(&l, nv, &first, &mut x);
            for i in 0..nv {
                let ax: f64 = (0..nv).map(|j| a[i * nv + j] * x[j]).sum();
                assert!((ax - b[i]).abs() <= 1e-13, "nv {nv}: residual {} at row {i}", ax - b[i]);
            }
            let mut y = vec![0.0; nv];
            mul_mass(&a, &first, &x, &mut y);
            for i in 0..nv {
                let ax: f64 = (0..nv).map(|j| a[i * nv + j] * x[j]).sum();
                assert!((ax - y[i]).abs() <= 1e-14, "nv {nv}: product row {i}");
            }
        }
    }

    /// A non-finite entry is reported, not factored.
    #[test]
    fn cholesky_refuses_non_finite() {
        let (mut a, first, _) = banded(6, 4);
        a[4 * 6 + 3] = f64::NAN;
        assert!(!cholesky(&mut a, 6, &first));
    }
}
