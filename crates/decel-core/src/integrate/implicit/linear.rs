//! The linear systems of Radau's simplified Newton iteration: `(c − J)·x = b` for the real
//! c = γ/h and the complex c = (α + iβ)/h, factored once per step size, solved a few times
//! a step.
//!
//! * J's structure is used, found in J itself at each evaluation (exact algebra on the
//!   same matrix; only rounding differs):
//!   - leading rows: a row whose nonzeros lie only in columns of earlier leading rows
//!     (none at all to begin with: a body that neither turns nor is turned) is solved
//!     first, xᵢ = (bᵢ + Σ Jᵢⱼxⱼ)/c, and its unknown moves to the other rows' right-hand
//!     sides (block triangular);
//!   - trailing rows, as RADAU5 does for second-order systems (its M1 option): a row with
//!     one entry a, in the column of a kept unknown j (yᵢ' = yⱼ: a position whose
//!     derivative is a velocity of the state), gives xᵢ = (bᵢ + a·xⱼ)/c after the kept
//!     system is solved, and adds −J_ki·a/c to its column j.
//!
//!   The kept system has m unknowns, at (m/n)³ of the factorisation's cost and (m/n)² of
//!   each solve's: for two rigid bodies at most 20 of 26, 12 on a quiet descent whose
//!   forebody neither turns nor is turned.
//! * LU with partial pivoting, whole rows swapped (P·A = L·U, as LAPACK's getrf), so both
//!   triangular solves are dot products along contiguous rows; no allocation after `new`.

/// A row's place in the elimination.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Kept,
    Leading,
    Trailing,
}

/// The Newton matrices of one step size, factored, with the reduction that made them.
pub(super) struct NewtonSystems {
    n: usize,
    role: Box<[Role]>,
    /// Leading rows in the order they are solved.
    lead: Box<[usize]>,
    nl: usize,
    /// The kept unknowns (`free[..m]`) and each one's place in the kept system.
    free: Box<[usize]>,
    m: usize,
    slot: Box<[usize]>,
    /// Trailing rows: `trail[..nt] = (i, j, a)` for yᵢ' = a·yⱼ.
    trail: Box<[(usize, usize, f64)]>,
    nt: usize,
    /// 1/c of the real and of the complex system, for the eliminated rows.
    inv_real: f64,
    c_inv: (f64, f64),
    /// LU factors (m×m, row-major) and their row swaps.
    lu1: Box<[f64]>,
    ip1: Box<[usize]>,
    lu2r: Box<[f64]>,
    lu2i: Box<[f64]>,
    ip2: Box<[usize]>,
    /// J among the leading rows, its nonzero entries `(q, J)` of row p at
    /// `lead_jac[lead_start[p]..lead_start[p + 1]]` (q < p: columns solved before), and
    /// the kept rows' entries in those leading then the trailing columns: the columns
    /// with a nonzero entry, `couple_col[..nc]` (of the `nl + nt` eliminated unknowns, in
    /// that order), each stored whole (`m` rows, `couple[c·m..(c + 1)·m]`). Gathered by
    /// [`NewtonSystems::analyse`]; an entry left out is an exact zero, whose product
    /// adds nothing.
    lead_jac: Box<[(usize, f64)]>,
    lead_start: Box<[usize]>,
    couple: Box<[f64]>,
    couple_col: Box<[usize]>,
    nc: usize,
    /// The kept right-hand side, and the eliminated unknowns gathered (scratch).
    xr: Box<[f64]>,
    xi: Box<[f64]>,
    gr: Box<[f64]>,
    gi: Box<[f64]>,
}

/// `out[r] = Σ_c couple[c·m + r]·g[cols[c]]` for each kept row r, the terms in column
/// order (a row's dot product, the rows side by side: the inner loop vectorises).
fn couple_sums(out: &mut [f64], couple: &[f64], cols: &[usize], g: &[f64]) {
    let m = out.len();
    out.fill(-0.0);
    if m == 0 {
        return;
    }
    for (column, &q) in couple.chunks_exact(m).zip(cols) {
        let gq = g[q];
        for (o, &a) in out.iter_mut().zip(column) {
            *o += a * gq;
        }
    }
}

/// (a + ib)(c + id)
#[inline]
fn cmul((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    (a * c - b * d, a * d + b * c)
}

impl NewtonSystems {
    pub(super) fn new(n: usize) -> NewtonSystems {
        let buf = || vec![0.0; n].into_boxed_slice();
        let mat = || vec![0.0; n * n].into_boxed_slice();
        let index = || (0..n).collect::<Box<[usize]>>();
        NewtonSystems {
            n,
            role: vec![Role::Kept; n].into_boxed_slice(),
            lead: index(),
            nl: 0,
            free: index(),
            m: n,
            slot: index(),
            trail: vec![(0, 0, 0.0); n].into_boxed_slice(),
            nt: 0,
            inv_real: f64::NAN,
            c_inv: (f64::NAN, f64::NAN),
            lu1: mat(),
            ip1: vec![0; n].into_boxed_slice(),
            lu2r: mat(),
            lu2i: mat(),
            ip2: vec![0; n].into_boxed_slice(),
            lead_jac: vec![(0, 0.0); n * n].into_boxed_slice(),
            lead_start: vec![0; n + 1].into_boxed_slice(),
            couple: mat(),
            couple_col: vec![0; n].into_boxed_slice(),
            nc: 0,
            xr: buf(),
            xi: buf(),
            gr: buf(),
            gi: buf(),
        }
    }

    /// Sort the rows of a new J (row-major n×n) into leading, trailing and kept.
    pub(super) fn analyse(&mut self, jac: &[f64]) {
        let n = self.n;
        let row = |i: usize| &jac[i * n..(i + 1) * n];
        self.role.fill(Role::Kept);
        // Leading rows, to closure: zero diagonal, nonzeros only in leading columns.
        self.nl = 0;
        loop {
            let before = self.nl;
            for i in 0..n {
                let r = row(i);
                if self.role[i] == Role::Kept
                    && r[i] == 0.0
                    && r.iter().zip(self.role.iter()).all(|(&a, &q)| a == 0.0 || q == Role::Leading)
                {
                    self.role[i] = Role::Leading;
                    self.lead[self.nl] = i;
                    self.nl += 1;
                }
            }
            if self.nl == before {
                break;
            }
        }
        // Trailing rows: one entry, off the diagonal, in a column that stays kept.
        let single = |i: usize| -> Option<(usize, f64)> {
            let r = row(i);
            let j = r.iter().position(|&a| a != 0.0)?;
            (j != i && r[j + 1..].iter().all(|&a| a == 0.0)).then_some((j, r[j]))
        };
        self.nt = 0;
        for i in 0..n {
            if self.role[i] != Role::Kept {
                continue;
            }
            if let Some((j, a)) = single(i) {
                if self.role[j] == Role::Kept && single(j).is_none() {
                    self.trail[self.nt] = (i, j, a);
                    self.nt += 1;
                }
            }
        }
        for &(i, _, _) in &self.trail[..self.nt] {
            self.role[i] = Role::Trailing;
        }
        self.m = 0;
        for i in 0..n {
            if self.role[i] == Role::Kept {
                self.slot[i] = self.m;
                self.free[self.m] = i;
                self.m += 1;
            }
        }
        self.gather_lead(jac);
        self.gather_couple(jac);
    }

    /// The leading rows' nonzero entries, row by row (all in columns solved before).
    fn gather_lead(&mut self, jac: &[f64]) {
        let (n, nl) = (self.n, self.nl);
        let mut e = 0;
        for (p, &i) in self.lead[..nl].iter().enumerate() {
            self.lead_start[p] = e;
            for (q, &j) in self.lead[..p].iter().enumerate() {
                if jac[i * n + j] != 0.0 {
                    self.lead_jac[e] = (q, jac[i * n + j]);
                    e += 1;
                }
            }
        }
        self.lead_start[nl] = e;
    }

    /// The kept rows' entries in the eliminated columns that have one.
    fn gather_couple(&mut self, jac: &[f64]) {
        let (n, m, nl) = (self.n, self.m, self.nl);
        self.nc = 0;
        let columns = self.lead[..nl].iter().copied().chain(self.trail[..self.nt].iter().map(|t| t.0));
        for (q, j) in columns.enumerate() {
            if self.free[..m].iter().all(|&i| jac[i * n + j] == 0.0) {
                continue;
            }
            let column = &mut self.couple[self.nc * m..(self.nc + 1) * m];
            for (x, &i) in column.iter_mut().zip(&self.free[..m]) {
                *x = jac[i * n + j];
            }
            self.couple_col[self.nc] = q;
            self.nc += 1;
        }
    }

    /// `g[p]` of leading row p: (b + Σ J·g over its entries)·`scale`, in order.
    #[inline(always)]
    fn lead_sum(&self, p: usize, g: &[f64]) -> f64 {
        let mut s = -0.0;
        for &(q, a) in &self.lead_jac[self.lead_start[p]..self.lead_start[p + 1]] {
            s += a * g[q];
        }
        s
    }

    /// Form and factor the kept c − J for c = γ/h (real) and c = α/h + iβ/h; false if
    /// either is singular.
    pub(super) fn factor(&mut self, jac: &[f64], gamma_h: f64, alpha_h: f64, beta_h: f64) -> bool {
        let (n, m) = (self.n, self.m);
        let den = alpha_h * alpha_h + beta_h * beta_h;
        let (qr, qi) = (alpha_h / den, -beta_h / den);
        let inv_real = 1.0 / gamma_h;
        for (r, &i) in self.free[..m].iter().enumerate() {
            let (jrow, row1) = (&jac[i * n..(i + 1) * n], &mut self.lu1[r * m..(r + 1) * m]);
            let (row2r, row2i) = (&mut self.lu2r[r * m..(r + 1) * m], &mut self.lu2i[r * m..(r + 1) * m]);
            for (c, &j) in self.free[..m].iter().enumerate() {
                row1[c] = -jrow[j];
                row2r[c] = -jrow[j];
                row2i[c] = 0.0;
            }
            row1[r] += gamma_h;
            row2r[r] += alpha_h;
            row2i[r] = beta_h;
            // −J_ik·x_k with x_k = (b_k + a·x_j)/c: −J_ik·a/c at column j.
            for &(k, j, a) in &self.trail[..self.nt] {
                let (e, c) = (jrow[k] * a, self.slot[j]);
                row1[c] -= e * inv_real;
                row2r[c] -= e * qr;
                row2i[c] -= e * qi;
            }
        }
        self.inv_real = inv_real;
        self.c_inv = (qr, qi);
        lu_real(m, &mut self.lu1, &mut self.ip1) && lu_complex(m, &mut self.lu2r, &mut self.lu2i, &mut self.ip2)
    }

    /// Solve (γ/h − J)·x = b in place.
    pub(super) fn solve_real(&mut self, b: &mut [f64]) {
        let (m, nl, nt, q) = (self.m, self.nl, self.nt, self.inv_real);
        let w = nl + nt;
        // The leading unknowns in order, then the trailing rows' b/c: what the kept rows
        // take from the eliminated columns is one dot product each.
        for (p, &i) in self.lead[..nl].iter().enumerate() {
            self.gr[p] = (b[i] + self.lead_sum(p, &self.gr)) * q;
            b[i] = self.gr[p];
        }
        for (g, &(k, _, _)) in self.gr[nl..w].iter_mut().zip(&self.trail[..nt]) {
            *g = b[k] * q;
        }
        let cols = &self.couple_col[..self.nc];
        couple_sums(&mut self.xr[..m], &self.couple[..self.nc * m], cols, &self.gr[..w]);
        for (x, &i) in self.xr[..m].iter_mut().zip(&self.free[..m]) {
            *x = b[i] + *x;
        }
        solve_real(m, &self.lu1, &self.ip1, &mut self.xr[..m]);
        for (r, &i) in self.free[..m].iter().enumerate() {
            b[i] = self.xr[r];
        }
        for &(k, j, a) in &self.trail[..nt] {
            b[k] = (b[k] + a * b[j]) * q;
        }
    }

    /// Solve ((α + iβ)/h − J)·(xr + i·xi) = br + i·bi in place, as [`Self::solve_real`].
    pub(super) fn solve_complex(&mut self, br: &mut [f64], bi: &mut [f64]) {
        let (m, nl, nt, q) = (self.m, self.nl, self.nt, self.c_inv);
        let w = nl + nt;
        for (p, &i) in self.lead[..nl].iter().enumerate() {
            let s = (br[i] + self.lead_sum(p, &self.gr), bi[i] + self.lead_sum(p, &self.gi));
            (self.gr[p], self.gi[p]) = cmul(s, q);
            (br[i], bi[i]) = (self.gr[p], self.gi[p]);
        }
        for (p, &(k, _, _)) in self.trail[..nt].iter().enumerate() {
            (self.gr[nl + p], self.gi[nl + p]) = cmul((br[k], bi[k]), q);
        }
        let (cols, couple) = (&self.couple_col[..self.nc], &self.couple[..self.nc * m]);
        couple_sums(&mut self.xr[..m], couple, cols, &self.gr[..w]);
        couple_sums(&mut self.xi[..m], couple, cols, &self.gi[..w]);
        for (r, &i) in self.free[..m].iter().enumerate() {
            self.xr[r] = br[i] + self.xr[r];
            self.xi[r] = bi[i] + self.xi[r];
        }
        solve_complex(m, &self.lu2r, &self.lu2i, &self.ip2, &mut self.xr[..m], &mut self.xi[..m]);
        for (r, &i) in self.free[..m].iter().enumerate() {
            br[i] = self.xr[r];
            bi[i] = self.xi[r];
        }
        for &(k, j, a) in &self.trail[..nt] {
            (br[k], bi[k]) = cmul((br[k] + a * br[j], bi[k] + a * bi[j]), q);
        }
    }
}

/// Swap rows k and p (k < p) of the row-major m-column matrix `a`.
fn swap_rows(a: &mut [f64], m: usize, k: usize, p: usize) {
    let (top, bottom) = a.split_at_mut(p * m);
    top[k * m..(k + 1) * m].swap_with_slice(&mut bottom[..m]);
}

/// The first row in k..m of the largest `size` (a NaN is never larger).
#[inline(always)]
fn pivot(k: usize, m: usize, size: impl Fn(usize) -> f64) -> usize {
    let (mut p, mut best) = (k, size(k));
    for i in k + 1..m {
        let s = size(i);
        if s > best {
            (p, best) = (i, s);
        }
    }
    p
}

/// In-place LU with partial pivoting of the row-major m×m matrix `a` (P·A = L·U, L unit
/// lower below the diagonal); `ip[k]` is the row swapped with row k. False if a pivot is
/// zero or not finite.
pub(super) fn lu_real(m: usize, a: &mut [f64], ip: &mut [usize]) -> bool {
    let a = &mut a[..m * m];
    for k in 0..m {
        let p = pivot(k, m, |i| a[i * m + k].abs());
        ip[k] = p;
        if a[p * m + k] == 0.0 || !a[p * m + k].is_finite() {
            return false;
        }
        if p != k {
            swap_rows(a, m, k, p);
        }
        let (top, bottom) = a.split_at_mut((k + 1) * m);
        let pivot_row = &top[k * m + k + 1..(k + 1) * m];
        let inv = 1.0 / top[k * m + k];
        for row in bottom.chunks_exact_mut(m) {
            let l = row[k] * inv;
            row[k] = l;
            if l != 0.0 {
                for (x, u) in row[k + 1..].iter_mut().zip(pivot_row) {
                    *x -= l * u;
                }
            }
        }
    }
    true
}

/// Solve with the factors of [`lu_real`], in place.
pub(super) fn solve_real(m: usize, a: &[f64], ip: &[usize], b: &mut [f64]) {
    for k in 0..m {
        b.swap(k, ip[k]);
    }
    for i in 1..m {
        let s: f64 = a[i * m..i * m + i].iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
        b[i] -= s;
    }
    for i in (0..m).rev() {
        let s: f64 = a[i * m + i + 1..(i + 1) * m].iter().zip(&b[i + 1..m]).map(|(u, x)| u * x).sum();
        b[i] = (b[i] - s) / a[i * m + i];
    }
}

/// In-place LU with partial pivoting of the complex m×m matrix `ar + i·ai` (row-major),
/// as [`lu_real`]; the pivot is the largest |re| + |im|.
pub(super) fn lu_complex(m: usize, ar: &mut [f64], ai: &mut [f64], ip: &mut [usize]) -> bool {
    let (ar, ai) = (&mut ar[..m * m], &mut ai[..m * m]);
    for k in 0..m {
        let p = pivot(k, m, |i| ar[i * m + k].abs() + ai[i * m + k].abs());
        ip[k] = p;
        let (pr, pi) = (ar[p * m + k], ai[p * m + k]);
        let den = pr * pr + pi * pi;
        if den == 0.0 || !den.is_finite() {
            return false;
        }
        if p != k {
            swap_rows(ar, m, k, p);
            swap_rows(ai, m, k, p);
        }
        let (qr, qi) = (pr / den, -pi / den);
        let (top_r, bottom_r) = ar.split_at_mut((k + 1) * m);
        let (top_i, bottom_i) = ai.split_at_mut((k + 1) * m);
        let (ur, ui) = (&top_r[k * m + k + 1..(k + 1) * m], &top_i[k * m + k + 1..(k + 1) * m]);
        for (row_r, row_i) in bottom_r.chunks_exact_mut(m).zip(bottom_i.chunks_exact_mut(m)) {
            let (xr, xi) = (row_r[k], row_i[k]);
            let (lr, li) = (xr * qr - xi * qi, xr * qi + xi * qr);
            row_r[k] = lr;
            row_i[k] = li;
            if lr != 0.0 || li != 0.0 {
                for (((yr, yi), &vr), &vi) in row_r[k + 1..].iter_mut().zip(&mut row_i[k + 1..]).zip(ur).zip(ui) {
                    *yr -= lr * vr - li * vi;
                    *yi -= lr * vi + li * vr;
                }
            }
        }
    }
    true
}

/// Solve with the factors of [`lu_complex`], the right-hand side `br + i·bi` in place.
pub(super) fn solve_complex(m: usize, ar: &[f64], ai: &[f64], ip: &[usize], br: &mut [f64], bi: &mut [f64]) {
    for k in 0..m {
        br.swap(k, ip[k]);
        bi.swap(k, ip[k]);
    }
    // Σ (l_r + i l_i)(x_r + i x_i) along a row.
    let dot = |lr: &[f64], li: &[f64], xr: &[f64], xi: &[f64]| {
        lr.iter()
            .zip(li)
            .zip(xr.iter().zip(xi))
            .fold((0.0, 0.0), |(sr, si), ((a, b), (c, d))| (sr + a * c - b * d, si + a * d + b * c))
    };
    for i in 1..m {
        let (sr, si) = dot(&ar[i * m..i * m + i], &ai[i * m..i * m + i], &br[..i], &bi[..i]);
        br[i] -= sr;
        bi[i] -= si;
    }
    for i in (0..m).rev() {
        let row = i * m + i + 1..(i + 1) * m;
        let (sr, si) = dot(&ar[row.clone()], &ai[row], &br[i + 1..m], &bi[i + 1..m]);
        let (xr, xi) = (br[i] - sr, bi[i] - si);
        let (pr, pi) = (ar[i * m + i], ai[i * m + i]);
        let den = pr * pr + pi * pi;
        br[i] = (xr * pr + xi * pi) / den;
        bi[i] = (xi * pr - xr * pi) / den;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7×7 matrix that needs pivoting (zero leading entry).
    fn entry(i: usize, j: usize) -> f64 {
        if i == 0 && j == 0 {
            0.0
        } else {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 9.0 } else { 0.0 }
        }
    }

    #[test]
    fn lu_solves_real_and_complex_systems() {
        // Real and complex, against the residual: ‖Ax − b‖ at rounding level.
        let n = 7;
        let a: Vec<f64> = (0..n * n).map(|k| entry(k / n, k % n)).collect();
        let ai: Vec<f64> = (0..n * n).map(|k| ((k * 5) % 7) as f64 - 3.0).collect();
        let b: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        let bi: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
        let mut lu = a.clone();
        let mut ip = vec![0; n];
        assert!(lu_real(n, &mut lu, &mut ip));
        let mut x = b.clone();
        solve_real(n, &lu, &ip, &mut x);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-12, "real residual {r}");
        }
        let (mut lr, mut li) = (a.clone(), ai.clone());
        assert!(lu_complex(n, &mut lr, &mut li, &mut ip));
        let (mut xr, mut xi) = (b.clone(), bi.clone());
        solve_complex(n, &lr, &li, &ip, &mut xr, &mut xi);
        for i in 0..n {
            let rr: f64 = (0..n).map(|j| a[i * n + j] * xr[j] - ai[i * n + j] * xi[j]).sum::<f64>() - b[i];
            let ri: f64 = (0..n).map(|j| a[i * n + j] * xi[j] + ai[i * n + j] * xr[j]).sum::<f64>() - bi[i];
            assert!(rr.abs() < 1e-12 && ri.abs() < 1e-12, "complex residual {rr}, {ri}");
        }
        // A singular matrix is reported, not divided by.
        let mut z = vec![1.0; n * n];
        assert!(!lu_real(n, &mut z, &mut ip));
    }

    #[test]
    fn the_structured_rows_are_eliminated_and_the_solution_is_the_full_systems() {
        // J (9×9): y7' = 0 and y8' = 0.7·y7 (leading: a body that does not turn), y0' = y3
        // and y1' = 2·y4 (trailing), y2' = y2 + y5 (kept: two entries), y6' = y0 (kept: its
        // column is trailing), rows 3–5 dense (and fed by the leading unknowns). Solved
        // reduced against the full system by the plain LU, real and complex: equal to
        // rounding, with a kept system of 5. Then again with y8 reaching no kept row: its
        // column is left out of the kept rows' products.
        let n = 9;
        let jac: Vec<f64> = (0..n * n).map(|k| 0.3 * entry(k / n % 7, k % n % 7) + 0.01 * (k % n) as f64).collect();
        structured_rows_solved_as_the_full_system(jac.clone(), false);
        structured_rows_solved_as_the_full_system(jac, true);
    }

    fn structured_rows_solved_as_the_full_system(mut jac: Vec<f64>, sparse: bool) {
        let n = 9;
        if sparse {
            for i in [2, 3, 4, 5, 6] {
                jac[i * n + 8] = 0.0;
            }
        }
        let mut only = |i: usize, entries: &[(usize, f64)]| {
            jac[i * n..(i + 1) * n].fill(0.0);
            for &(j, a) in entries {
                jac[i * n + j] = a;
            }
        };
        only(7, &[]);
        only(8, &[(7, 0.7)]);
        only(0, &[(3, 1.0)]);
        only(1, &[(4, 2.0)]);
        only(2, &[(2, 1.0), (5, 1.0)]);
        only(6, &[(0, 1.0)]);
        let mut sys = NewtonSystems::new(n);
        sys.analyse(&jac);
        assert_eq!((sys.nl, sys.nt, sys.m), (2, 2, 5));
        assert_eq!(&sys.lead[..2], &[7, 8]);
        assert_eq!(&sys.trail[..2], &[(0, 3, 1.0), (1, 4, 2.0)]);
        // Eliminated columns y7, y8, y0, y1: all reach the kept rows, or all but y8.
        assert_eq!(&sys.couple_col[..sys.nc], if sparse { &[0, 2, 3][..] } else { &[0, 1, 2, 3][..] });
        let (g, al, be) = (2.7, 1.9, 1.4);
        assert!(sys.factor(&jac, g, al, be));
        let b: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        let bi: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
        // Reference: the full matrices with the plain LU.
        let diagonal = |c: f64| -> Vec<f64> { (0..n * n).map(|k| if k / n == k % n { c } else { 0.0 }).collect() };
        let minus_j = |d: Vec<f64>| -> Vec<f64> { d.iter().zip(&jac).map(|(d, j)| d - j).collect() };
        let close =
            |x: &[f64], x_ref: &[f64]| x.iter().zip(x_ref).all(|(u, v)| (u - v).abs() < 1e-13 * v.abs().max(1.0));
        let mut ip = vec![0; n];
        let mut a1 = minus_j(diagonal(g));
        assert!(lu_real(n, &mut a1, &mut ip));
        let mut x_ref = b.clone();
        solve_real(n, &a1, &ip, &mut x_ref);
        let mut x = b.clone();
        sys.solve_real(&mut x);
        assert!(close(&x, &x_ref), "real {x:?} vs {x_ref:?}");
        let (mut a2r, mut a2i) = (minus_j(diagonal(al)), diagonal(be));
        assert!(lu_complex(n, &mut a2r, &mut a2i, &mut ip));
        let (mut xr_ref, mut xi_ref) = (b.clone(), bi.clone());
        solve_complex(n, &a2r, &a2i, &ip, &mut xr_ref, &mut xi_ref);
        let (mut xr, mut xi) = (b.clone(), bi.clone());
        sys.solve_complex(&mut xr, &mut xi);
        assert!(close(&xr, &xr_ref) && close(&xi, &xi_ref), "{xr:?} {xi:?} vs {xr_ref:?} {xi_ref:?}");
    }
}
