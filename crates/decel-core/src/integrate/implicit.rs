//! Radau IIA of order 5 (three stages), as in Hairer & Wanner's RADAU5 (Solving ODEs II,
//! IV.8): L-stable, stiffly accurate, for stiff phases such as a long descent on a taut
//! tether, whose period would hold an explicit method to a fraction of it.
//!
//! * The stage equations are solved by simplified Newton iterations with the Jacobian J
//!   of the last evaluation, decoupled by the eigenvectors T of A⁻¹ into one real system
//!   `(γ/h − J)` and one complex system `((α + iβ)/h − J)`, each LU-factored in place
//!   (partial pivoting, preallocated, no allocation in the step).
//! * J by forward differences, a step of √(u·max(10⁻⁵, |y_j|)) per component (n
//!   evaluations), kept from step to step while Newton converges fast (rate θ ≤ 0.1;
//!   RADAU5's `THET` for costly Jacobians), refreshed when it converges slowly or not at
//!   all, and after every restart (an event changes the law).
//! * Hairer's error estimate `(γ/h − J)⁻¹(f₀ + Σ eᵢzᵢ/h)` (filtered through the real
//!   matrix so stiff components do not inflate it), with the tolerance transform
//!   rtol' = 0.1·rtol^(2/3) of RADAU5 (the estimate is of order 3), its step controller
//!   with Gustafsson's predictive correction, and its rule to keep h (and the LU) when the
//!   new step would change it by less than 20 %.
//! * Dense output: the collocation polynomial of the step (order 3 inside, the stage
//!   order; 5 at the step's end).

// The published coefficients keep all their digits (the compiler rounds them).
#![allow(clippy::excessive_precision)]

mod linear;

use super::{eval, eval_end, first_non_finite, h_min, plan, Core, IntegrateError, OdeSystem, StepReport, Stepper};
use linear::NewtonSystems;

/// Radau IIA nodes and the constants of the transformed system (Hairer's RADAU5).
struct Radau {
    c1: f64,
    c2: f64,
    /// Real eigenvalue of A⁻¹ (Hairer's u1).
    gamma: f64,
    /// Complex eigenvalue α + iβ of A⁻¹.
    alpha: f64,
    beta: f64,
    /// Error-estimate weights (Hairer's DD1…DD3).
    dd: [f64; 3],
}

fn radau() -> Radau {
    let sq6 = 6f64.sqrt();
    let (cbrt81, cbrt9) = (81f64.cbrt(), 9f64.cbrt());
    let u1 = (6.0 + cbrt81 - cbrt9) / 30.0;
    let alph = (12.0 - cbrt81 + cbrt9) / 60.0;
    let beta = (cbrt81 + cbrt9) * 3f64.sqrt() / 60.0;
    let cno = alph * alph + beta * beta;
    Radau {
        c1: (4.0 - sq6) / 10.0,
        c2: (4.0 + sq6) / 10.0,
        gamma: 1.0 / u1,
        alpha: alph / cno,
        beta: beta / cno,
        dd: [-(13.0 + 7.0 * sq6) / 3.0, (-13.0 + 7.0 * sq6) / 3.0, -1.0 / 3.0],
    }
}

/// T: the eigenvectors of A⁻¹ (columns: real, then the real and imaginary parts of the
/// complex one), and TI = T⁻¹, as published in RADAU5 (checked in the tests).
const T: [[f64; 3]; 3] = [
    [9.1232394870892942792e-02, -0.14125529502095420843, -3.0029194105147424492e-02],
    [0.24171793270710701896, 0.20412935229379993199, 0.38294211275726193779],
    [0.96604818261509293619, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [4.3255798900631553510, 0.33919925181580986954, 0.54177053993587487119],
    [-4.1787185915519047273, -0.32768282076106238708, 0.47662355450055045196],
    [-0.50287263494578687595, 2.5719269498556054292, -0.59603920482822492497],
];

/// Most Newton iterations per step (RADAU5's NIT).
const NIT: u32 = 7;
/// Keep J when Newton contracted at least this fast (RADAU5's THET, set for costly J).
const THET: f64 = 0.1;
const SAFETY: f64 = 0.9;
/// Step change bounds: h_new ∈ [h/5, 8h] (RADAU5's FACL, FACR).
const FAC_LEFT: f64 = 5.0;
const FAC_RIGHT: f64 = 0.125;
/// Keep h (and the factorisation) when the proposal is within [1, 1.2]·h.
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// Unit roundoff as RADAU5 takes it.
const UROUND: f64 = 1e-16;

/// Outcome of the Newton iteration of one trial step.
enum Newton<E> {
    Converged {
        iterations: u32,
    },
    /// The system failed at a stage (e.g. a trial state outside the model's domain): a
    /// smaller step may stay inside; reported if the step cannot shrink any more.
    SystemFailed(IntegrateError<E>),
    /// Diverging, singular or non-finite: halve the step.
    Failed,
    /// Converging too slowly to finish within NIT: retry with the step times `factor`.
    TooSlow {
        factor: f64,
    },
}

/// Radau IIA(5) with its matrices, Newton state and collocation polynomial.
pub(super) struct Implicit {
    k: Radau,
    h_init: f64,
    /// Transformed tolerances (RADAU5) and the Newton stopping threshold.
    rtol: f64,
    atol: Box<[f64]>,
    fnewt: f64,
    /// Jacobian, row-major `jac[i·n + j] = ∂fᵢ/∂yⱼ`.
    jac: Box<[f64]>,
    /// γ/h − J and (α + iβ)/h − J, factored.
    lin: NewtonSystems,
    /// Stage increments Z and their transforms W = T⁻¹Z.
    z: [Box<[f64]>; 3],
    w: [Box<[f64]>; 3],
    /// Stage derivatives, and scratch.
    fz: [Box<[f64]>; 3],
    y_stage: Box<[f64]>,
    scal: Box<[f64]>,
    /// Collocation polynomial of the last accepted step (Hairer's CONT(N+1…4N)).
    cont: [Box<[f64]>; 3],
    h: f64,
    h_old: f64,
    /// h for which e1, e2 are factored (NaN: not factored).
    lu_h: f64,
    /// J is stale (after init, a restart, or slow convergence).
    jac_stale: bool,
    /// J was evaluated at the current point (recomputing it cannot help).
    jac_current: bool,
    first: bool,
    reject: bool,
    /// No previous step to extrapolate the starting values from.
    fresh: bool,
    theta: f64,
    faccon: f64,
    h_acc: f64,
    err_acc: f64,
    accepted_since_start: u64,
    /// Spectral radius of J (NaN until [`Implicit::spectral_radius`] is asked for it).
    rho: f64,
    /// J's nonzero entries `(j, Jᵢⱼ)`, row i's at `jac_entries[jac_rows[i]..jac_rows[i + 1]]`
    /// (scratch of the power iteration).
    jac_entries: Box<[(usize, f64)]>,
    jac_rows: Box<[usize]>,
}

impl Implicit {
    pub(super) fn new(atol: &[f64], rtol: f64, h_init: f64) -> Implicit {
        let n = atol.len();
        let buf = || vec![0.0; n].into_boxed_slice();
        let mat = || vec![0.0; n * n].into_boxed_slice();
        let rtol_t = 0.1 * rtol.powf(2.0 / 3.0);
        let atol_t: Box<[f64]> =
            atol.iter().map(|&a| if rtol > 0.0 { rtol_t * a / rtol } else { 0.1 * a.powf(2.0 / 3.0) }).collect();
        let fnewt = if rtol_t > 0.0 { (10.0 * UROUND / rtol_t).max(rtol_t.sqrt().min(0.03)) } else { 0.03 };
        Implicit {
            k: radau(),
            h_init,
            rtol: rtol_t,
            atol: atol_t,
            fnewt,
            jac: mat(),
            lin: NewtonSystems::new(n),
            z: [buf(), buf(), buf()],
            w: [buf(), buf(), buf()],
            fz: [buf(), buf(), buf()],
            y_stage: buf(),
            scal: buf(),
            cont: [buf(), buf(), buf()],
            h: h_init,
            h_old: h_init,
            lu_h: f64::NAN,
            jac_stale: true,
            jac_current: false,
            first: true,
            reject: false,
            fresh: true,
            theta: THET,
            faccon: 1.0,
            h_acc: 0.0,
            err_acc: 1e-2,
            accepted_since_start: 0,
            rho: f64::NAN,
            jac_entries: vec![(0, 0.0); n * n].into_boxed_slice(),
            jac_rows: vec![0; n + 1].into_boxed_slice(),
        }
    }

    /// J at the current point by forward differences (n evaluations).
    fn jacobian<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        let n = core.dim;
        self.y_stage.copy_from_slice(&core.y);
        for j in 0..n {
            let ysafe = core.y[j];
            let delt = (UROUND * ysafe.abs().max(1e-5)).sqrt();
            self.y_stage[j] = ysafe + delt;
            let dy = self.y_stage[j] - ysafe;
            eval(sys, &mut core.counters, core.t, &self.y_stage, &mut self.fz[0])?;
            for i in 0..n {
                self.jac[i * n + j] = (self.fz[0][i] - core.f[i]) / dy;
            }
            self.y_stage[j] = ysafe;
        }
        core.counters.jacobians += 1;
        self.lin.analyse(&self.jac);
        self.jac_current = true;
        self.jac_stale = false;
        self.lu_h = f64::NAN;
        self.rho = f64::NAN;
        Ok(())
    }

    /// |λ|max of the current J (for `auto`'s switch back), at its first use after J was
    /// evaluated.
    pub(super) fn spectral_radius(&mut self) -> f64 {
        if self.rho.is_nan() {
            self.rho = self.power_iteration(self.scal.len());
        }
        self.rho
    }

    /// |λ|max of J by power iteration: the geometric mean growth of ‖Jᵏv‖ over the last
    /// iterations (a complex pair makes the direction rotate but not the growth rate).
    fn power_iteration(&mut self, n: usize) -> f64 {
        const ITERATIONS: usize = 12;
        const AVERAGED: usize = 6;
        let [_, v, jv] = &mut self.fz;
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = 1.0 + 0.1 * (i % 7) as f64;
        }
        // J's nonzero entries, row by row (J is sparse: 150 of 676 on the peer descent);
        // each product then adds the same terms in the same order.
        let mut e = 0;
        for (i, row) in self.jac.chunks_exact(n).enumerate() {
            self.jac_rows[i] = e;
            for (j, &a) in row.iter().enumerate() {
                if a != 0.0 {
                    self.jac_entries[e] = (j, a);
                    e += 1;
                }
            }
        }
        self.jac_rows[n] = e;
        let (rows, entries) = (&self.jac_rows[..=n], &self.jac_entries[..e]);
        let mut log_growth = 0.0;
        for it in 0..ITERATIONS {
            let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            for (i, jvi) in jv.iter_mut().enumerate() {
                let mut s = -0.0;
                for &(j, a) in &entries[rows[i]..rows[i + 1]] {
                    s += a * v[j];
                }
                *jvi = s / vn;
            }
            let g = jv.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(g > 0.0) || !g.is_finite() {
                return if g == 0.0 { 0.0 } else { f64::INFINITY };
            }
            if it >= ITERATIONS - AVERAGED {
                log_growth += g.ln();
            }
            std::mem::swap(v, jv);
        }
        (log_growth / AVERAGED as f64).exp()
    }

    /// Start or continue with a step of `h` and a fresh J (at init, and at `auto`'s switch).
    pub(super) fn take_over(&mut self, h: f64) {
        self.h = h;
        self.jac_stale = true;
        self.fresh = true;
        self.first = true;
        self.reject = false;
        self.faccon = 1.0;
        self.accepted_since_start = 0;
    }

    /// Form and factor γ/h − J and (α + iβ)/h − J; false if either is singular.
    fn factor(&mut self, core: &mut Core, h: f64) -> bool {
        core.counters.factorisations += 1;
        let ok = self.lin.factor(&self.jac, self.k.gamma / h, self.k.alpha / h, self.k.beta / h);
        self.lu_h = if ok { h } else { f64::NAN };
        ok
    }

    /// Starting values of Z (and W) for a step of size h: the last step's collocation
    /// polynomial extrapolated, or zero with nothing to extrapolate.
    fn start_values(&mut self, n: usize, h: f64) {
        if self.fresh {
            for v in self.z.iter_mut().chain(self.w.iter_mut()) {
                v.fill(0.0);
            }
            return;
        }
        let k = &self.k;
        let c3q = h / self.h_old;
        let cq = [k.c1 * c3q, k.c2 * c3q, c3q];
        let (c1m1, c2m1) = (k.c1 - 1.0, k.c2 - 1.0);
        for i in 0..n {
            let (ak1, ak2, ak3) = (self.cont[0][i], self.cont[1][i], self.cont[2][i]);
            let mut zi = [0.0; 3];
            for s in 0..3 {
                zi[s] = cq[s] * (ak1 + (cq[s] - c2m1) * (ak2 + (cq[s] - c1m1) * ak3));
                self.z[s][i] = zi[s];
            }
            for (r, w) in self.w.iter_mut().enumerate() {
                w[i] = TI[r][0] * zi[0] + TI[r][1] * zi[1] + TI[r][2] * zi[2];
            }
        }
    }

    /// Simplified Newton on the stage equations of the step (t, t + h).
    fn newton<S: OdeSystem>(&mut self, core: &mut Core, sys: &S, h: f64, t_new: f64) -> Newton<S::Error> {
        let n = core.dim;
        let t = core.t;
        let (fac1, alphn, betan) = (self.k.gamma / h, self.k.alpha / h, self.k.beta / h);
        let ts = [t + self.k.c1 * h, t + self.k.c2 * h, t_new];
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = THET;
        let (mut dynold, mut thqold) = (0.0, 0.0);
        let mut newt = 0;
        loop {
            if newt >= NIT {
                return Newton::Failed;
            }
            for (s, &t_s) in ts.iter().enumerate() {
                add(&mut self.y_stage, &core.y, &self.z[s]);
                if let Err(e) = eval(sys, &mut core.counters, t_s, &self.y_stage, &mut self.fz[s]) {
                    return Newton::SystemFailed(e);
                }
                if first_non_finite(&self.fz[s]).is_some() {
                    return Newton::Failed;
                }
            }
            newt += 1;
            // Right-hand sides of the decoupled systems, into z (reused as scratch).
            let [z1, z2, z3] = &mut self.z;
            let [f1, f2, f3] = &self.fz;
            let [w1, w2, w3] = &self.w;
            newton_rhs([z1, z2, z3], [f1, f2, f3], [w1, w2, w3], [fac1, alphn, betan]);
            self.lin.solve_real(z1);
            self.lin.solve_complex(z2, z3);
            let dyno = (squares_scaled([z1, z2, z3], &self.scal) / (3 * n) as f64).sqrt();
            if !dyno.is_finite() {
                return Newton::Failed;
            }
            if newt > 1 && newt < NIT {
                let thq = dyno / dynold;
                self.theta = if newt == 2 { thq } else { (thq * thqold).sqrt() };
                thqold = thq;
                if !(self.theta < 0.99) {
                    return Newton::Failed;
                }
                self.faccon = self.theta / (1.0 - self.theta);
                let dyth = self.faccon * dyno * self.theta.powi((NIT - 1 - newt) as i32) / self.fnewt;
                if dyth >= 1.0 {
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    let factor = 0.8 * qnewt.powf(-1.0 / (4.0 + (NIT - 1 - newt) as f64));
                    return Newton::TooSlow { factor };
                }
            }
            dynold = dyno.max(UROUND);
            let [z1, z2, z3] = &mut self.z;
            let [w1, w2, w3] = &mut self.w;
            newton_update([z1, z2, z3], [w1, w2, w3]);
            if self.faccon * dyno <= self.fnewt {
                return Newton::Converged { iterations: newt };
            }
        }
    }

    /// Hairer's error estimate of the converged step, in the scaled RMS norm.
    fn error<S: OdeSystem>(&mut self, core: &mut Core, sys: &S, h: f64) -> Result<f64, IntegrateError<S::Error>> {
        let n = core.dim;
        let hee = self.k.dd.map(|d| d / h);
        // fz[1] holds Σ eᵢzᵢ/h, fz[0] the estimate.
        for i in 0..n {
            let f2 = hee[0] * self.z[0][i] + hee[1] * self.z[1][i] + hee[2] * self.z[2][i];
            self.fz[1][i] = f2;
            self.fz[0][i] = f2 + core.f[i];
        }
        self.lin.solve_real(&mut self.fz[0]);
        let mut err = self.norm(&self.fz[0]);
        if err >= 1.0 && (self.first || self.reject) {
            // Hairer's second estimate, one more evaluation, for a first or retried step.
            for i in 0..n {
                self.y_stage[i] = core.y[i] + self.fz[0][i];
            }
            eval(sys, &mut core.counters, core.t, &self.y_stage, &mut self.fz[2])?;
            for i in 0..n {
                self.fz[0][i] = self.fz[2][i] + self.fz[1][i];
            }
            self.lin.solve_real(&mut self.fz[0]);
            err = self.norm(&self.fz[0]);
        }
        Ok(if err.is_finite() { err.max(1e-10) } else { f64::INFINITY })
    }

    fn norm(&self, v: &[f64]) -> f64 {
        let s: f64 = v.iter().zip(self.scal.iter()).map(|(x, s)| (x / s).powi(2)).sum();
        (s / v.len() as f64).sqrt()
    }

    /// Commit the converged step: y + z₃, its derivative, the collocation polynomial.
    fn accept<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<bool, IntegrateError<S::Error>> {
        let n = core.dim;
        for i in 0..n {
            core.y_new[i] = core.y[i] + self.z[2][i];
        }
        eval_end(sys, &mut core.counters, t_new, &core.y_new, &mut core.f_new)?;
        if first_non_finite(&core.y_new).or_else(|| first_non_finite(&core.f_new)).is_some() {
            return Ok(false);
        }
        let k = &self.k;
        let (c1m1, c2m1, c1mc2) = (k.c1 - 1.0, k.c2 - 1.0, k.c1 - k.c2);
        for i in 0..n {
            let (z1, z2, z3) = (self.z[0][i], self.z[1][i], self.z[2][i]);
            let cont1 = (z2 - z3) / c2m1;
            let ak = (z1 - z2) / c1mc2;
            let acont3 = (ak - z1 / k.c1) / k.c2;
            let cont2 = (ak - cont1) / c1m1;
            self.cont[0][i] = cont1;
            self.cont[1][i] = cont2;
            self.cont[2][i] = cont2 - acont3;
        }
        self.h_old = h;
        core.accept(t_new);
        Ok(true)
    }

    /// After a failed trial: a smaller step, and a fresh J unless it is already current.
    fn retry(&mut self, core: &mut Core, rejected: &mut u32, h_new: f64) {
        *rejected += 1;
        core.counters.rejected += 1;
        self.reject = true;
        self.h = h_new;
        if !self.jac_current {
            self.jac_stale = true;
        }
    }
}

impl Stepper for Implicit {
    fn init<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        let h = if self.h_init > 0.0 {
            self.h_init.min(core.h_max)
        } else {
            // The explicit heuristic for order 5 is a fair first guess; the controller
            // corrects it within a step or two.
            let rtol = self.rtol;
            core.initial_step(sys, rtol, 5, &mut self.y_stage, &mut self.fz[0])?
        };
        self.take_over(h);
        self.h_old = h;
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>> {
        let n = core.dim;
        let t = core.t;
        for i in 0..n {
            self.scal[i] = self.atol[i] + self.rtol * core.y[i].abs();
        }
        let mut rejected = 0u32;
        loop {
            let h_plan = self.h.min(core.h_max);
            if h_plan < h_min(t) {
                return Err(IntegrateError::StepTooSmall { t, h: h_plan });
            }
            let (h, t_new) = plan(t, h_plan, core.h_max, t_limit);
            if !(t_new > t) {
                return Err(IntegrateError::StepTooSmall { t, h });
            }
            if self.jac_stale {
                self.jacobian(core, sys)?;
            }
            if h != self.lu_h && !self.factor(core, h) {
                self.retry(core, &mut rejected, 0.5 * h);
                continue;
            }
            self.start_values(n, h);
            let iterations = match self.newton(core, sys, h, t_new) {
                Newton::Converged { iterations } => iterations,
                Newton::SystemFailed(e) => {
                    if 0.5 * h < h_min(t) {
                        return Err(e);
                    }
                    self.retry(core, &mut rejected, 0.5 * h);
                    continue;
                }
                Newton::Failed => {
                    self.retry(core, &mut rejected, 0.5 * h);
                    continue;
                }
                Newton::TooSlow { factor } => {
                    self.retry(core, &mut rejected, factor * h);
                    continue;
                }
            };
            let err = self.error(core, sys, h)?;
            let fac = SAFETY.min(SAFETY * (1.0 + 2.0 * NIT as f64) / (iterations + 2 * NIT) as f64);
            let mut quot = (err.powf(0.25) / fac).clamp(FAC_RIGHT, FAC_LEFT);
            if err < 1.0 {
                if !self.accept(core, sys, h, t_new)? {
                    self.retry(core, &mut rejected, 0.5 * h);
                    continue;
                }
                self.accepted_since_start += 1;
                core.counters.implicit_steps += 1;
                if self.accepted_since_start > 1 {
                    // Gustafsson's predictive controller.
                    let facgus =
                        ((self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFETY).clamp(FAC_RIGHT, FAC_LEFT);
                    quot = quot.max(facgus);
                }
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                let mut h_new = (h / quot).min(core.h_max);
                if self.reject {
                    h_new = h_new.min(h);
                }
                if h < h_plan && h_new >= h {
                    // Shortened only to meet t_limit: keep the planned size.
                    h_new = h_new.max(h_plan);
                }
                let qt = h_new / h;
                if !(self.theta <= THET && (QUOT1..=QUOT2).contains(&qt)) {
                    self.h = h_new;
                } else {
                    self.h = h;
                }
                self.first = false;
                self.reject = false;
                self.fresh = false;
                self.jac_current = false;
                self.jac_stale = self.theta > THET;
                return Ok(StepReport { t_prev: t, t: t_new, rejected });
            }
            let h_new = if self.first { 0.1 * h } else { h / quot };
            self.retry(core, &mut rejected, h_new);
        }
    }

    /// The collocation polynomial at s = θ − 1 ∈ [−1, 0]:
    /// y + s(c₁ + (s − c₂ + 1)(c₂' + (s − c₁ + 1)c₃)).
    fn dense(&self, core: &Core, th: f64, out: &mut [f64]) {
        let s = th - 1.0;
        let (c1m1, c2m1) = (self.k.c1 - 1.0, self.k.c2 - 1.0);
        let [c1, c2, c3] = &self.cont;
        for ((((o, y), c1), c2), c3) in out.iter_mut().zip(&core.y[..]).zip(&c1[..]).zip(&c2[..]).zip(&c3[..]) {
            *o = y + s * (c1 + (s - c2m1) * (c2 + (s - c1m1) * c3));
        }
    }

    fn restart(&mut self, core: &Core, last_step: f64) {
        if last_step > 0.0 {
            self.h = self.h.min(last_step.max(100.0 * h_min(core.t)));
        }
        // The law may have changed: a new J, no extrapolation across the restart.
        self.jac_stale = true;
        self.fresh = true;
        self.first = true;
        self.reject = false;
        self.faccon = 1.0;
        self.accepted_since_start = 0;
    }

    fn h_next(&self) -> f64 {
        self.h
    }
}

/// `out = y + z`.
fn add(out: &mut [f64], y: &[f64], z: &[f64]) {
    for ((o, y), z) in out.iter_mut().zip(y).zip(z) {
        *o = y + z;
    }
}

/// The Newton right-hand sides of the decoupled systems, into `z`: TI·F(Z) minus
/// (γ/h)·W₁ for the real one and the complex eigenvalue's (α + iβ)/h times W₂ + iW₃.
/// Separate slices of one length, so the loop has no bounds checks and vectorises.
#[inline(never)]
fn newton_rhs(z: [&mut [f64]; 3], f: [&[f64]; 3], w: [&[f64]; 3], [fac1, alphn, betan]: [f64; 3]) {
    let [z1, z2, z3] = z;
    let n = z1.len();
    assert!(z2.len() == n && z3.len() == n && f.iter().chain(&w).all(|v| v.len() == n));
    for i in 0..n {
        let a = [f[0][i], f[1][i], f[2][i]];
        let ta = |r: usize| TI[r][0] * a[0] + TI[r][1] * a[1] + TI[r][2] * a[2];
        let (w1, w2, w3) = (w[0][i], w[1][i], w[2][i]);
        z1[i] = ta(0) - fac1 * w1;
        z2[i] = ta(1) - alphn * w2 + betan * w3;
        z3[i] = ta(2) - betan * w2 - alphn * w3;
    }
}

/// Σᵢ Σₛ (zₛᵢ/scalᵢ)², summed in component order.
fn squares_scaled(z: [&[f64]; 3], scal: &[f64]) -> f64 {
    let n = scal.len();
    assert!(z.iter().all(|v| v.len() == n));
    let mut sum = 0.0;
    for i in 0..n {
        let s = scal[i];
        sum += (z[0][i] / s).powi(2) + (z[1][i] / s).powi(2) + (z[2][i] / s).powi(2);
    }
    sum
}

/// W += ΔW, then Z = T·W.
#[inline(never)]
fn newton_update(z: [&mut [f64]; 3], w: [&mut [f64]; 3]) {
    let [z1, z2, z3] = z;
    let [w1, w2, w3] = w;
    let n = z1.len();
    assert!(z2.len() == n && z3.len() == n && w1.len() == n && w2.len() == n && w3.len() == n);
    for i in 0..n {
        w1[i] += z1[i];
        w2[i] += z2[i];
        w3[i] += z3[i];
        let w = [w1[i], w2[i], w3[i]];
        z1[i] = T[0][0] * w[0] + T[0][1] * w[1] + T[0][2] * w[2];
        z2[i] = T[1][0] * w[0] + T[1][1] * w[1] + T[1][2] * w[2];
        z3[i] = T[2][0] * w[0] + T[2][1] * w[1] + T[2][2] * w[2];
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::{Integrator, Method, OdeSystem};
    use super::*;
    use std::convert::Infallible;

    fn implicit(rtol: f64, atol: f64, dim: usize) -> Integrator {
        Integrator::new(Method::Implicit { rtol, h_max: f64::INFINITY, h_init: 0.0 }, vec![atol; dim])
    }

    #[test]
    fn the_transformation_diagonalises_the_inverse_tableau() {
        // Radau IIA(5) tableau in closed form; TI·A⁻¹·T must be diag(γ⁻¹…) with the
        // 2×2 block [[α, −β], [β, α]] (as the Newton right-hand sides assume), i.e.
        // TI·A·T = diag(1/γ, [[α, β], [−β, α]]/(α² + β²)), and TI·T = I. A wrong digit in T or TI shows at ≥ 1e-10; the published 20 digits
        // give ~1e-15.
        let s6 = 6f64.sqrt();
        let a = [
            [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
            [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        let mul = |x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]| {
            let mut r = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    r[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
                }
            }
            r
        };
        // A·T = T·Λ⁻¹ is equivalent to TI·A⁻¹·T = Λ; check TI·A·T = Λ⁻¹ without inverting A.
        let k = radau();
        let id = mul(&TI, &T);
        let lam_inv = mul(&mul(&TI, &a), &T);
        let (al, be) = (k.alpha, k.beta);
        let m = al * al + be * be;
        let expect = [[1.0 / k.gamma, 0.0, 0.0], [0.0, al / m, be / m], [0.0, -be / m, al / m]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((id[i][j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14, "TI·T {id:?}");
                assert!((lam_inv[i][j] - expect[i][j]).abs() < 1e-14, "TI·A·T {lam_inv:?} vs {expect:?}");
            }
        }
        // The nodes are A's row sums.
        for (row, c) in a.iter().zip([k.c1, k.c2, 1.0]) {
            assert!((row.iter().sum::<f64>() - c).abs() < 1e-15);
        }
    }

    #[test]
    fn radau5_error_falls_as_the_fifth_power_of_the_step_count() {
        // Kepler (e = 0.5, two periods) at rtol 1e-5 … 1e-11: the worst error over the
        // accepted points against the number of steps N. For order 5 the error goes as
        // N⁻⁵; the least-squares slope measured is −5.46 (66 … 664 steps), the error
        // 65 … 825 times rtol. Bounds: order 5 ± 0.6, error below 10⁴ rtol.
        let mut pts = Vec::new();
        for k in 0..=6 {
            let rtol = 10f64.powi(-5 - k);
            let mut it = implicit(rtol, rtol, 4);
            let worst = kepler_worst_error(&mut it);
            let c = it.counters();
            eprintln!("rtol {rtol:e}: {c:?}, error {worst:e} ({:.1} rtol)", worst / rtol);
            pts.push(((c.accepted as f64).ln(), worst.ln(), worst / rtol));
        }
        let m = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
        let (mx, my) = (sx / m, sy / m);
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        eprintln!("slope {slope}");
        assert!((slope + 5.0).abs() < 0.6, "order {}", -slope);
        // And the error meets the tolerance (within the usual constant for Kepler).
        assert!(pts.iter().all(|p| p.2 < 1e4), "{pts:?}");
    }

    #[test]
    fn radau5_dense_output_follows_the_tolerance() {
        // The collocation polynomial is of the stage order 3 inside the step (5 only at
        // its end), so against the step's own local solution its error is O(h⁴) where
        // the step's is O(h⁶): measured worst 1.7, 13, 69 tolerance units at rtol 1e-6,
        // 1e-9, 1e-11 (Kepler, θ = 0.1 … 0.9). Bound 150: the interpolant follows the
        // tolerance, a wrong coefficient of the polynomial would cost orders more.
        for rtol in [1e-6, 1e-9, 1e-11] {
            let (_, worst) = kepler_dense_error(implicit(rtol, rtol, 4), rtol, || dp5(1e-13, 1e-13, 4));
            eprintln!("Radau5 rtol {rtol}: worst dense error {worst} tolerance units");
            assert!(worst <= 150.0, "rtol {rtol}: dense error {worst} tolerance units");
        }
    }

    /// Prothero–Robinson: y' = λ(y − g) + g′ with g = sin t, λ = −10⁶; y = sin t exactly.
    struct Prothero;
    impl OdeSystem for Prothero {
        type Error = Infallible;
        fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
            d[0] = -1e6 * (y[0] - t.sin()) + t.cos();
            Ok(())
        }
    }

    #[test]
    fn a_very_stiff_problem_takes_steps_set_by_accuracy_not_stability() {
        // An explicit method would need |hλ| ≲ 3, i.e. 3e6 steps over 10 s; Radau IIA
        // is L-stable, so the steps follow sin t alone. Measured: 8 steps, 47
        // evaluations, one Jacobian, error 2.8e-7 (rtol 1e-8, the error estimate of
        // order 3 on steps of ~1.3 s). Bounds: 1000 steps, error 1e-6.
        let mut it = implicit(1e-8, 1e-8, 1);
        it.init(&Prothero, 0.0, &[0.0]).unwrap();
        let mut worst: f64 = 0.0;
        run(&mut it, &Prothero, 10.0, |it, r| worst = worst.max((it.y()[0] - r.t.sin()).abs()));
        let c = it.counters();
        eprintln!("Prothero–Robinson: {c:?}, error {worst:e}");
        assert!(c.accepted < 1000, "{c:?}");
        assert!(worst < 1e-6, "error {worst:e}");
    }
}
