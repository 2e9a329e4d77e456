//! The linear systems of Radau's simplified Newton iteration: `(c − J)·x = b` for the real
//! c = γ/h and the complex c = (α + iβ)/h, factored once per step size, solved a few times
//! a step.
//!
//! * Kinematic rows are eliminated first, as RADAU5 does for second-order systems (its
//!   M1 option), but found in J itself: a row of J that is a unit vector eⱼ (yᵢ' = yⱼ, a
//!   position whose derivative is a velocity of the state) gives xᵢ = (bᵢ + xⱼ)/c, which
//!   substituted into the other rows leaves the m = n − (kinematic rows) system
//!   `(c − J_RR − J_RK·S/c)·x_R = b_R + J_RK·b_K/c` (S maps each kinematic row to its
//!   source column). It is exactly the same system (only rounding differs), at (m/n)³ of
//!   the factorisation's cost and (m/n)² of each solve's: for two rigid bodies 20 of 26.
//! * LU with partial pivoting, whole rows swapped (P·A = L·U, as LAPACK's getrf), so both
//!   triangular solves are dot products along contiguous rows; no allocation after `new`.

/// The Newton matrices of one step size, factored, with the reduction that made them.
pub(super) struct NewtonSystems {
    n: usize,
    /// The kept unknowns (`free[..m]`) and each one's place in the reduced system.
    free: Box<[usize]>,
    m: usize,
    slot: Box<[usize]>,
    /// Kinematic rows and the column each copies: `kin[..nk] = (i, j)` for yᵢ' = yⱼ.
    kin: Box<[(usize, usize)]>,
    nk: usize,
    /// The real c and 1/c of the complex one, for the eliminated rows.
    c_real: f64,
    c_inv: (f64, f64),
    /// LU factors (m×m, row-major) and their row swaps.
    lu1: Box<[f64]>,
    ip1: Box<[usize]>,
    lu2r: Box<[f64]>,
    lu2i: Box<[f64]>,
    ip2: Box<[usize]>,
    /// The reduced right-hand side (scratch).
    xr: Box<[f64]>,
    xi: Box<[f64]>,
}

const NOT_KEPT: usize = usize::MAX;

impl NewtonSystems {
    pub(super) fn new(n: usize) -> NewtonSystems {
        let buf = || vec![0.0; n].into_boxed_slice();
        let mat = || vec![0.0; n * n].into_boxed_slice();
        NewtonSystems {
            n,
            free: (0..n).collect(),
            m: n,
            slot: (0..n).collect(),
            kin: vec![(0, 0); n].into_boxed_slice(),
            nk: 0,
            c_real: f64::NAN,
            c_inv: (f64::NAN, f64::NAN),
            lu1: mat(),
            ip1: vec![0; n].into_boxed_slice(),
            lu2r: mat(),
            lu2i: mat(),
            ip2: vec![0; n].into_boxed_slice(),
            xr: buf(),
            xi: buf(),
        }
    }

    /// Find the kinematic rows of a new J (row-major n×n): rows equal to a unit vector eⱼ,
    /// j ≠ i, whose column j is not itself such a row.
    pub(super) fn analyse(&mut self, jac: &[f64]) {
        let n = self.n;
        let unit_column = |i: usize| -> Option<usize> {
            let row = &jac[i * n..(i + 1) * n];
            let j = row.iter().position(|&a| a != 0.0)?;
            (j != i && row[j] == 1.0 && row[j + 1..].iter().all(|&a| a == 0.0)).then_some(j)
        };
        self.nk = 0;
        for i in 0..n {
            if let Some(j) = unit_column(i) {
                if unit_column(j).is_none() {
                    self.kin[self.nk] = (i, j);
                    self.nk += 1;
                }
            }
        }
        self.m = 0;
        for i in 0..n {
            if self.kin[..self.nk].iter().any(|&(k, _)| k == i) {
                self.slot[i] = NOT_KEPT;
            } else {
                self.slot[i] = self.m;
                self.free[self.m] = i;
                self.m += 1;
            }
        }
    }

    /// Form and factor the reduced c − J for c = γ/h (real) and c = α/h + iβ/h; false if
    /// either is singular.
    pub(super) fn factor(&mut self, jac: &[f64], gamma_h: f64, alpha_h: f64, beta_h: f64) -> bool {
        let (n, m) = (self.n, self.m);
        let den = alpha_h * alpha_h + beta_h * beta_h;
        let (qr, qi) = (alpha_h / den, -beta_h / den);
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
            // The eliminated rows: −J_ik·(x_k = (b_k + x_j)/c) adds −J_ik/c at column j.
            for &(k, j) in &self.kin[..self.nk] {
                let (a, c) = (jrow[k], self.slot[j]);
                row1[c] -= a / gamma_h;
                row2r[c] -= a * qr;
                row2i[c] -= a * qi;
            }
        }
        self.c_real = gamma_h;
        self.c_inv = (qr, qi);
        lu_real(m, &mut self.lu1, &mut self.ip1) && lu_complex(m, &mut self.lu2r, &mut self.lu2i, &mut self.ip2)
    }

    /// Solve (γ/h − J)·x = b in place.
    pub(super) fn solve_real(&mut self, jac: &[f64], b: &mut [f64]) {
        let (n, m, c) = (self.n, self.m, self.c_real);
        let kin = &self.kin[..self.nk];
        for (r, &i) in self.free[..m].iter().enumerate() {
            let jrow = &jac[i * n..(i + 1) * n];
            self.xr[r] = b[i] + kin.iter().map(|&(k, _)| jrow[k] * b[k]).sum::<f64>() / c;
        }
        solve_real(m, &self.lu1, &self.ip1, &mut self.xr[..m]);
        for (r, &i) in self.free[..m].iter().enumerate() {
            b[i] = self.xr[r];
        }
        for &(k, j) in kin {
            b[k] = (b[k] + b[j]) / c;
        }
    }

    /// Solve ((α + iβ)/h − J)·(xr + i·xi) = br + i·bi in place.
    pub(super) fn solve_complex(&mut self, jac: &[f64], br: &mut [f64], bi: &mut [f64]) {
        let (n, m, (qr, qi)) = (self.n, self.m, self.c_inv);
        let kin = &self.kin[..self.nk];
        for (r, &i) in self.free[..m].iter().enumerate() {
            let jrow = &jac[i * n..(i + 1) * n];
            let (mut sr, mut si) = (0.0, 0.0);
            for &(k, _) in kin {
                sr += jrow[k] * br[k];
                si += jrow[k] * bi[k];
            }
            self.xr[r] = br[i] + sr * qr - si * qi;
            self.xi[r] = bi[i] + sr * qi + si * qr;
        }
        solve_complex(m, &self.lu2r, &self.lu2i, &self.ip2, &mut self.xr[..m], &mut self.xi[..m]);
        for (r, &i) in self.free[..m].iter().enumerate() {
            br[i] = self.xr[r];
            bi[i] = self.xi[r];
        }
        for &(k, j) in kin {
            let (sr, si) = (br[k] + br[j], bi[k] + bi[j]);
            br[k] = sr * qr - si * qi;
            bi[k] = sr * qi + si * qr;
        }
    }
}

/// Swap rows k and p (k < p) of the row-major m-column matrix `a`.
fn swap_rows(a: &mut [f64], m: usize, k: usize, p: usize) {
    let (top, bottom) = a.split_at_mut(p * m);
    top[k * m..(k + 1) * m].swap_with_slice(&mut bottom[..m]);
}

/// In-place LU with partial pivoting of the row-major m×m matrix `a` (P·A = L·U, L unit
/// lower below the diagonal); `ip[k]` is the row swapped with row k. False if a pivot is
/// zero or not finite.
pub(super) fn lu_real(m: usize, a: &mut [f64], ip: &mut [usize]) -> bool {
    let a = &mut a[..m * m];
    for k in 0..m {
        let p = (k..m).fold(k, |p, i| if a[i * m + k].abs() > a[p * m + k].abs() { i } else { p });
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
        let modulus = |i: usize| ar[i * m + k].abs() + ai[i * m + k].abs();
        let p = (k..m).fold(k, |p, i| if modulus(i) > modulus(p) { i } else { p });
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
    fn the_kinematic_rows_are_eliminated_and_the_solution_is_the_full_systems() {
        // J of a second-order system: y0' = y3, y1' = y4 (kinematic), y2' = y2 + y5 (not:
        // two entries), y6' = y0 (its column is kinematic itself: kept), the rest a dense
        // block. Solved reduced against the full complex system by the plain LU: equal to
        // rounding, and the reduced system is n − 2.
        let n = 7;
        let mut jac: Vec<f64> = (0..n * n).map(|k| 0.3 * entry(k / n, k % n)).collect();
        let unit = |jac: &mut Vec<f64>, i: usize, j: usize| {
            jac[i * n..(i + 1) * n].fill(0.0);
            jac[i * n + j] = 1.0;
        };
        unit(&mut jac, 0, 3);
        unit(&mut jac, 1, 4);
        unit(&mut jac, 6, 0);
        jac[2 * n..3 * n].fill(0.0);
        jac[2 * n + 2] = 1.0;
        jac[2 * n + 5] = 1.0;
        let mut sys = NewtonSystems::new(n);
        sys.analyse(&jac);
        assert_eq!((sys.nk, sys.m), (2, 5));
        assert_eq!(&sys.kin[..2], &[(0, 3), (1, 4)]);
        let (g, al, be) = (2.7, 1.9, 1.4);
        assert!(sys.factor(&jac, g, al, be));
        let b: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        let bi: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
        // Reference: the full matrices with the plain LU.
        let full = |c: f64| -> Vec<f64> { (0..n * n).map(|k| if k / n == k % n { c } else { 0.0 } - jac[k]).collect() };
        let mut ip = vec![0; n];
        let mut a1 = full(g);
        assert!(lu_real(n, &mut a1, &mut ip));
        let mut x_ref = b.clone();
        solve_real(n, &a1, &ip, &mut x_ref);
        let mut x = b.clone();
        sys.solve_real(&jac, &mut x);
        for (u, v) in x.iter().zip(&x_ref) {
            assert!((u - v).abs() < 1e-13 * v.abs().max(1.0), "real {x:?} vs {x_ref:?}");
        }
        let (mut a2r, mut a2i) =
            (full(al), (0..n * n).map(|k| if k / n == k % n { be } else { 0.0 }).collect::<Vec<_>>());
        assert!(lu_complex(n, &mut a2r, &mut a2i, &mut ip));
        let (mut xr_ref, mut xi_ref) = (b.clone(), bi.clone());
        solve_complex(n, &a2r, &a2i, &ip, &mut xr_ref, &mut xi_ref);
        let (mut xr, mut xi) = (b.clone(), bi.clone());
        sys.solve_complex(&jac, &mut xr, &mut xi);
        for i in 0..n {
            assert!((xr[i] - xr_ref[i]).abs() < 1e-13 * xr_ref[i].abs().max(1.0), "re {xr:?} vs {xr_ref:?}");
            assert!((xi[i] - xi_ref[i]).abs() < 1e-13 * xi_ref[i].abs().max(1.0), "im {xi:?} vs {xi_ref:?}");
        }
    }
}
