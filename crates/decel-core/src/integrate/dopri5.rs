//! Dormand–Prince 5(4): local extrapolation (the 5th-order solution is propagated), FSAL,
//! Hairer's PI step-size control and initial-step heuristic, and the 4th-order continuous
//! extension of Hairer's DOPRI5 (Shampine 1986).

use std::array::from_fn;

use super::{
    eval, eval_end, first_non_finite, h_min, hermite_terms, hermite_value, plan, Core, Hermite, IntegrateError,
    OdeSystem, StepReport, Stepper,
};

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Solving ODEs I, Table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights; they are also row 7 of the tableau, hence FSAL (b2 = 0).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// 5th minus embedded 4th-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension (Shampine 1986, as in Hairer's DOPRI5): the quartic correction
// on top of the cubic Hermite interpolant of the step.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size control as in Hairer's DOPRI5.
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
// Exponent of the current error in the PI controller: 1/5 − 0.75·β (Hairer).
const EXPO1: f64 = 0.2 - 0.75 * BETA;
// Initial "previous error" of the PI controller (Hairer): no memory at the start.
const FAC_OLD_INIT: f64 = 1e-4;

/// Whether the last accepted step's dense output is fitted.
#[derive(Clone, Copy, PartialEq, Debug)]
enum DenseState {
    Ready,
    /// Not yet: its stages are kept for `prepare_dense`.
    Pending,
    /// Not, and a later (failed) trial step overwrote its stages.
    Lost,
}

/// Dormand–Prince 5(4) with its stages, dense-output correction and controller state.
pub(super) struct Dopri5 {
    rtol: f64,
    h_init: f64,
    k2: Box<[f64]>,
    k3: Box<[f64]>,
    k4: Box<[f64]>,
    k5: Box<[f64]>,
    k6: Box<[f64]>,
    y_stage: Box<[f64]>,
    /// Each component's error estimate over its scale, of the last trial step.
    err_scaled: Box<[f64]>,
    /// The last step's dense output: the Hermite cubic and the quartic correction h·Σ dᵢkᵢ.
    dense: Hermite,
    /// Fit it only when the caller asks (`prepare_dense`); its state.
    lazy: bool,
    dense_state: DenseState,
    /// The last accepted step's h as its stages used it (t − t_prev is rounded).
    h_step: f64,
    /// Proposal for the next step.
    h: f64,
    fac_old: f64,
    last_rejected: bool,
}

impl Dopri5 {
    pub(super) fn new(dim: usize, rtol: f64, h_init: f64) -> Dopri5 {
        let buf = || vec![0.0; dim].into_boxed_slice();
        Dopri5 {
            rtol,
            h_init,
            k2: buf(),
            k3: buf(),
            k4: buf(),
            k5: buf(),
            k6: buf(),
            y_stage: buf(),
            err_scaled: buf(),
            dense: Hermite::new(dim),
            lazy: false,
            dense_state: DenseState::Ready,
            h_step: 0.0,
            h: h_init,
            fac_old: FAC_OLD_INIT,
            last_rejected: false,
        }
    }

    /// Hairer's stiffness indicator for the step just accepted: h·‖k7 − k6‖/‖y₁ − y⁽⁶⁾‖,
    /// an estimate of h·|λ| along the dominant direction (y⁽⁶⁾ the 6th stage's value,
    /// k6 its derivative). Above 3.25 the step sits on the stability boundary.
    pub(super) fn stiffness_indicator(&self, core: &Core) -> f64 {
        let h = core.t - core.t_prev;
        let (mut num, mut den) = (0.0, 0.0);
        for (((f, k6), y), y6) in core.f.iter().zip(&self.k6).zip(&core.y).zip(&self.y_stage) {
            num += (f - k6).powi(2);
            den += (y - y6).powi(2);
        }
        if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        }
    }

    /// Continue with a step of `h` (from another method: `auto`'s switch back).
    /// Fit the last accepted step's dense output from its stages unless it is (k1 is now
    /// f_prev, k7 is f).
    fn prepare(&mut self, core: &Core) {
        if self.dense_state == DenseState::Ready {
            return;
        }
        assert!(self.dense_state == DenseState::Pending, "dopri5: prepare_dense after a later step failed");
        let k = [&core.f_prev, &self.k3, &self.k4, &self.k5, &self.k6, &core.f];
        weigh(&mut self.dense.q, self.h_step, [D1, D3, D4, D5, D6, D7], k.map(|k| &k[..]));
        self.dense.fit(core);
        self.dense_state = DenseState::Ready;
    }

    pub(super) fn take_over(&mut self, h: f64) {
        self.h = h;
        self.fac_old = FAC_OLD_INIT;
        self.last_rejected = false;
    }

    fn count_rejection(&mut self, core: &mut Core, rejected: &mut u32, h_new: f64) {
        *rejected += 1;
        core.counters.rejected += 1;
        self.last_rejected = true;
        self.h = h_new;
    }
}

impl Stepper for Dopri5 {
    fn init<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.h = if self.h_init > 0.0 {
            self.h_init.min(core.h_max)
        } else {
            core.initial_step(sys, self.rtol, 5, &mut self.y_stage, &mut self.k2)?
        };
        self.fac_old = FAC_OLD_INIT;
        self.last_rejected = false;
        self.dense_state = DenseState::Ready;
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>> {
        let t = core.t;
        let rtol = self.rtol;
        let mut rejected = 0u32;
        if self.dense_state == DenseState::Pending {
            // The trials below overwrite the stages it needs.
            self.dense_state = DenseState::Lost;
        }
        loop {
            let h_plan = self.h.min(core.h_max);
            if h_plan < h_min(t) {
                // The controller's proposal (after accepted steps that kept shrinking,
                // e.g. into a singularity) is down to a few ulps of t.
                return Err(IntegrateError::StepTooSmall { t, h: h_plan });
            }
            let (h, t_new) = plan(t, h_plan, core.h_max, t_limit);
            if !(t_new > t) {
                return Err(IntegrateError::StepTooSmall { t, h });
            }
            let (y, k1) = (&core.y, &core.f);
            let c = &mut core.counters;
            let Dopri5 { k2, k3, k4, k5, k6, y_stage, err_scaled, .. } = self;

            combine(y_stage, y, h, [A21], [k1]);
            eval(sys, c, t + C2 * h, y_stage, k2)?;
            combine(y_stage, y, h, [A31, A32], [k1, k2]);
            eval(sys, c, t + C3 * h, y_stage, k3)?;
            combine(y_stage, y, h, [A41, A42, A43], [k1, k2, k3]);
            eval(sys, c, t + C4 * h, y_stage, k4)?;
            combine(y_stage, y, h, [A51, A52, A53, A54], [k1, k2, k3, k4]);
            eval(sys, c, t + C5 * h, y_stage, k5)?;
            combine(y_stage, y, h, [A61, A62, A63, A64, A65], [k1, k2, k3, k4, k5]);
            // c6 = c7 = 1: use t_new itself so a step clipped to t_limit sees exactly t_limit.
            eval(sys, c, t_new, y_stage, k6)?;
            combine(&mut core.y_new, y, h, [B1, B3, B4, B5, B6], [k1, k3, k4, k5, k6]);
            eval_end(sys, c, t_new, &core.y_new, &mut core.f_new)?;
            let k7 = &core.f_new;
            let err = error_norm(err_scaled, &core.atol, rtol, y, &core.y_new, h, [k1, k3, k4, k5, k6, k7]);

            // Not finite also when y₁ or k7 is not (see error_norm).
            if !err.is_finite() {
                // Overflow or NaN: often just a trial step too large for the system
                // (e.g. a state leaving the range where it is defined), so shrink hard
                // and retry; report only once the step cannot shrink any more.
                let h_new = h * FAC_MIN;
                self.count_rejection(core, &mut rejected, h_new);
                if h_new < h_min(t) {
                    let index = [&core.y_new, &core.f_new, &self.k2, &self.k3, &self.k4, &self.k5, &self.k6]
                        .into_iter()
                        .find_map(|v| first_non_finite(v))
                        .unwrap_or(0);
                    return Err(IntegrateError::NonFinite { t: t_new, index });
                }
                continue;
            }

            let fac11 = err.powf(EXPO1);
            if err <= 1.0 {
                // PI controller: h_new/h = safety·err^(−expo1)·err_old^β, bounded to
                // [facmin, facmax] = [0.2, 10] as in DOPRI5 (computed as h/h_new).
                let inv = (fac11 / self.fac_old.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = h / inv;
                if self.last_rejected {
                    // No increase right after a rejection.
                    h_new = h_new.min(h);
                }
                if h < h_plan && h_new >= h {
                    // The step was shortened only to meet t_limit and passed easily:
                    // the planned size is still a valid guess, do not let the sliver
                    // drag it down.
                    h_new = h_new.max(h_plan);
                }
                self.fac_old = err.max(FAC_OLD_INIT);
                self.last_rejected = false;
                self.h = h_new.min(core.h_max);

                self.h_step = h;
                core.accept(t_new);
                self.dense_state = DenseState::Pending;
                if !self.lazy {
                    self.prepare(core);
                }
                return Ok(StepReport { t_prev: t, t: t_new, rejected });
            }
            let h_new = h / (fac11 / SAFETY).min(1.0 / FAC_MIN);
            self.count_rejection(core, &mut rejected, h_new);
            if h_new < h_min(t) {
                return Err(IntegrateError::StepTooSmall { t, h: h_new });
            }
        }
    }

    /// Hairer's 4th-order continuous extension: the Hermite cubic plus the quartic
    /// correction of the step.
    fn dense(&self, core: &Core, th: f64, out: &mut [f64]) {
        assert!(self.dense_state == DenseState::Ready, "dopri5: dense output of a lazy step before prepare_dense");
        self.dense.eval(&core.y_prev, th, out);
    }

    fn set_lazy_dense(&mut self, lazy: bool) {
        self.lazy = lazy;
    }

    fn prepare_dense<S: OdeSystem>(&mut self, core: &mut Core, _sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.prepare(core);
        Ok(())
    }

    /// An unfitted step: its value from the stages in one pass, the fit's and the
    /// interpolant's arithmetic in their order (a row alone in its step: 40% of the fit
    /// and read).
    fn dense_once<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        _sys: &S,
        th: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        if self.dense_state == DenseState::Ready {
            self.dense(core, th, out);
            return Ok(());
        }
        assert!(self.dense_state == DenseState::Pending, "dopri5: dense output after a later step failed");
        let k = [&core.f_prev[..], &self.k3, &self.k4, &self.k5, &self.k6, &core.f];
        let h = [self.h_step, core.t - core.t_prev];
        dense_unfitted(out, [&core.y_prev, &core.y], k, h, th);
        Ok(())
    }

    fn restart(&mut self, core: &Core, last_step: f64) {
        if last_step > 0.0 {
            // A sliver step (clipped to a nearby t_limit) says nothing about the
            // scale of the problem; do not let it shrink the guess below 100·h_min.
            self.h = self.h.min(last_step.max(100.0 * h_min(core.t)));
        }
        self.fac_old = FAC_OLD_INIT;
        self.last_rejected = false;
        self.dense_state = DenseState::Ready;
    }

    fn h_next(&self) -> f64 {
        self.h
    }
}

/// The width of the blocks the stage loops work in: eight f64, two AVX2 vectors (a
/// narrower target splits them).
const LANES: usize = 8;

/// `*out = body` on blocks of LANES components covering `out`, the last moved back to end
/// at its end (overlapping the one before when LANES does not divide the length), or of
/// one component when `out` is shorter than LANES; in `body`, `b(s)` is a slice's block at
/// the same place, by value. Each block is straight-line code the compiler vectorises
/// without the overlap checks and the scalar tail of a plain loop (the moved last block
/// also keeps it from vectorising across blocks). The kernels compute each output
/// component from inputs they do not write, so a component computed twice gets the same
/// bits twice. A macro, so that the body is inlined (a closure called from two places is
/// not).
macro_rules! for_blocks {
    ($out:expr, |$b:ident| $body:expr) => {{
        let out: &mut [f64] = $out;
        let n = out.len();
        if n < LANES {
            for i in 0..n {
                let $b = |s: &[f64]| [s[i]];
                let [v] = $body;
                out[i] = v;
            }
        } else {
            for c in 0..n.div_ceil(LANES) {
                let i = (c * LANES).min(n - LANES);
                let $b = |s: &[f64]| *s[i..].first_chunk::<LANES>().expect("as long as out");
                *out[i..].first_chunk_mut::<LANES>().expect("i <= n - LANES") = $body;
            }
        }
    }};
}

/// Σⱼ a[j]·k[j] on the block `b` reads, each component's sum taken left to right.
#[inline(always)]
fn weighted_block<const N: usize, const W: usize>(
    a: &[f64; N],
    k: &[&[f64]; N],
    b: impl Fn(&[f64]) -> [f64; W],
) -> [f64; W] {
    let mut s = b(k[0]);
    for x in &mut s {
        *x *= a[0];
    }
    for j in 1..N {
        let kj = b(k[j]);
        for l in 0..W {
            s[l] += a[j] * kj[l];
        }
    }
    s
}

/// `out = y + h·Σⱼ a[j]·k[j]`, each component's sum taken left to right as the tableau's
/// rows are written, in blocks ([`for_blocks!`]; same rounding).
#[inline(always)]
fn combine<const N: usize>(out: &mut [f64], y: &[f64], h: f64, a: [f64; N], k: [&[f64]; N]) {
    assert!(all_of_length(&k, out.len()) && y.len() == out.len());
    for_blocks!(out, |b| {
        let (s, y) = (weighted_block(&a, &k, b), b(y));
        from_fn(|l| y[l] + h * s[l])
    });
}

/// `out = h·Σⱼ a[j]·k[j]`, as [`combine`].
#[inline(always)]
fn weigh<const N: usize>(out: &mut [f64], h: f64, a: [f64; N], k: [&[f64]; N]) {
    assert!(all_of_length(&k, out.len()));
    for_blocks!(out, |b| {
        let s = weighted_block(&a, &k, b);
        from_fn(|l| h * s[l])
    });
}

/// The dense output at `th` of a step from y0 to y1 with stages k (k1 = f0 … k7 = f1) and
/// h = [the step's h, t − t_prev]: [`weigh`]'s correction, `hermite_fit`'s Δ, r3, r4 and
/// `Hermite::eval`'s nesting, operation for operation (so the same bits), in one pass.
#[inline(never)]
fn dense_unfitted(out: &mut [f64], y: [&[f64]; 2], k: [&[f64]; 6], h: [f64; 2], th: f64) {
    let n = out.len();
    let [y0, y1] = y;
    assert!(y0.len() == n && y1.len() == n && all_of_length(&k, n));
    let th1 = 1.0 - th;
    for_blocks!(out, |b| {
        let s = weighted_block(&[D1, D3, D4, D5, D6, D7], &k, b);
        let (y0, y1, f0, f1) = (b(y0), b(y1), b(k[0]), b(k[5]));
        from_fn(|l| {
            let d = y1[l] - y0[l];
            let (r3, r4) = hermite_terms(d, f0[l], f1[l], h[1]);
            hermite_value(y0[l], d, r3, r4, h[0] * s[l], th, th1)
        })
    });
}

#[inline(always)]
fn all_of_length<const N: usize>(k: &[&[f64]; N], n: usize) -> bool {
    k.iter().all(|k| k.len() == n)
}

/// Hairer's RMS norm of the error estimate h·Σ eⱼkⱼ, each component over its scale
/// atol + rtol·max(|y|, |y₁|). The scaled components go to `scaled` in blocks
/// ([`for_blocks!`]), then are summed in order (the rounding of a plain loop). Not finite
/// when y₁ or k7 has a component that is not: k7's enters the estimate, and 0·y₁ (±0 for
/// a finite y₁, NaN otherwise) is added to each, so no separate scan is needed.
#[inline(always)]
fn error_norm(scaled: &mut [f64], atol: &[f64], rtol: f64, y: &[f64], y1: &[f64], h: f64, k: [&[f64]; 6]) -> f64 {
    let n = scaled.len();
    assert!(atol.len() == n && y.len() == n && y1.len() == n && all_of_length(&k, n));
    let e = [E1, E3, E4, E5, E6, E7];
    for_blocks!(&mut *scaled, |b| {
        let (s, y, y1, atol) = (weighted_block(&e, &k, b), b(y), b(y1), b(atol));
        from_fn(|l| {
            let (a, c) = (y[l].abs(), y1[l].abs());
            // max(a, c) for the finite a (a NaN c gives NaN, as it should here).
            let scale = atol[l] + rtol * if a > c { a } else { c };
            h * s[l] / scale + 0.0 * y1[l]
        })
    });
    let sum: f64 = scaled.iter().fold(0.0, |s, q| s + q.powi(2));
    (sum / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::{hermite_terms, hermite_value};
    use super::*;
    use std::f64::consts::PI;

    /// `n` numbers of both signs over six decades, every seventh an exact zero (a fixed LCG).
    fn numbers(n: usize, seed: u64) -> Vec<f64> {
        let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (0..n)
            .map(|i| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                if i % 7 == 3 {
                    0.0
                } else {
                    (2.0 * u - 1.0) * 10f64.powi((x % 7) as i32 - 3)
                }
            })
            .collect()
    }

    /// Σⱼ a[j]·k[j][i] as a plain loop writes it, left to right.
    fn plain_sum(a: &[f64], k: &[&[f64]], i: usize) -> f64 {
        a.iter().zip(k).skip(1).fold(a[0] * k[0][i], |s, (a, k)| s + a * k[i])
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn the_block_kernels_give_a_plain_loops_bits_at_every_length() {
        // Lengths below LANES (one component at a time), whole blocks, and a last block
        // moved back over the one before (26: the sample; 39: two canopies). The outputs
        // start as NaN, so a component left unwritten, written from a neighbour's inputs
        // or summed in another order shows in the bits.
        for n in [1, 2, 7, 8, 9, 13, 15, 16, 17, 26, 39, 64] {
            let v: Vec<Vec<f64>> = (0..9).map(|s| numbers(n, s + 10 * n as u64)).collect();
            let k: [&[f64]; 6] = from_fn(|j| &v[j][..]);
            let (y, y1) = (&v[6][..], &v[7][..]);
            let atol: Vec<f64> = v[8].iter().map(|x| x.abs() + 1e-9).collect();
            let (h, rtol, th) = (0.37, 1e-8, 0.61);
            let a = [A61, A62, A63, A64, A65];
            let mut out = vec![f64::NAN; n];
            combine(&mut out, y, h, a, [k[0], k[1], k[2], k[3], k[4]]);
            let want: Vec<f64> = (0..n).map(|i| y[i] + h * plain_sum(&a, &k[..5], i)).collect();
            assert_eq!(bits(&out), bits(&want), "combine, n = {n}");

            let d = [D1, D3, D4, D5, D6, D7];
            out.fill(f64::NAN);
            weigh(&mut out, h, d, k);
            let want: Vec<f64> = (0..n).map(|i| h * plain_sum(&d, &k, i)).collect();
            assert_eq!(bits(&out), bits(&want), "weigh, n = {n}");

            out.fill(f64::NAN);
            dense_unfitted(&mut out, [y, y1], k, [h, 0.9 * h], th);
            let want: Vec<f64> = (0..n)
                .map(|i| {
                    let q = h * plain_sum(&d, &k, i);
                    let dl = y1[i] - y[i];
                    let (r3, r4) = hermite_terms(dl, k[0][i], k[5][i], 0.9 * h);
                    hermite_value(y[i], dl, r3, r4, q, th, 1.0 - th)
                })
                .collect();
            assert_eq!(bits(&out), bits(&want), "dense_unfitted, n = {n}");

            out.fill(f64::NAN);
            let norm = error_norm(&mut out, &atol, rtol, y, y1, h, k);
            let e = [E1, E3, E4, E5, E6, E7];
            let want: Vec<f64> =
                (0..n).map(|i| h * plain_sum(&e, &k, i) / (atol[i] + rtol * y[i].abs().max(y1[i].abs()))).collect();
            assert_eq!(bits(&out), bits(&want), "error_norm's components, n = {n}");
            let sum = want.iter().fold(0.0, |s, q| s + q * q);
            assert_eq!(norm.to_bits(), (sum / n as f64).sqrt().to_bits(), "error_norm, n = {n}");
        }
    }

    #[test]
    fn dp5_fixed_step_is_order_5_and_so_is_its_dense_output() {
        // Errors 1e-6 … 4e-11, above rounding. Measured final-state orders 4.956,
        // 4.989, 4.999 and midpoint dense orders 4.964, 4.967, 4.984. The continuous
        // extension is 4th order locally (O(h⁵) per step), so at midpoints it is
        // globally O(h⁵) like the solution; a wrong dᵢ would drop it to the Hermite
        // cubic's order 4.
        let t_end = 6.0 * PI;
        let mut finals = Vec::new();
        let mut dense = Vec::new();
        for n in [100, 200, 400, 800] {
            let mut it = dp5_fixed(t_end / n as f64, 2);
            let (last, worst) = oscillator_errors(&mut it, t_end, &[0.5]);
            // Fixed indeed: n steps (±1 for the rounding of n·h against t_end), none rejected.
            let c = it.counters();
            assert!(c.accepted.abs_diff(n as u64) <= 1 && c.rejected == 0, "{c:?}");
            finals.push(last);
            dense.push(worst);
        }
        for p in orders(&finals) {
            assert!((p - 5.0).abs() <= 0.1, "DP5 order {p}, errors {finals:?}");
        }
        for p in orders(&dense) {
            assert!((p - 5.0).abs() <= 0.15, "DP5 dense order {p}, errors {dense:?}");
        }
    }

    #[test]
    fn dp5_global_error_tracks_tolerance() {
        // Kepler, e = 0.5, two periods; atol = rtol (all components are O(1)). Error =
        // the worst error over all accepted points (the final error alone can vanish by
        // cancellation). Local extrapolation makes the global error proportional to
        // the tolerance, so error/rtol should be roughly constant: measured 1241, 1616,
        // 1259, 745, 544, 325, 232, 225, 224 for rtol = 1e-4 … 1e-8 (spread 7.2; the
        // loose end is pre-asymptotic at pericentre). Kepler's phase error grows over
        // the orbits, hence the large constant. Bound on the spread: 30.
        let (mut rtols, mut errors) = (Vec::new(), Vec::new());
        for k in 0..=8 {
            let rtol = 10f64.powf(-4.0 - 0.5 * k as f64);
            let mut it = dp5(rtol, rtol, 4);
            errors.push(kepler_worst_error(&mut it));
            // FSAL: 2 evaluations in init (f0 and the h0 heuristic), 6 per trial step.
            let c = it.counters();
            assert_eq!(c.rhs_evaluations, 2 + 6 * (c.accepted + c.rejected));
            rtols.push(rtol);
        }
        assert_error_tracks_tolerance(&errors, &rtols, 30.0);
    }

    #[test]
    fn dp5_dense_output_is_as_accurate_as_the_step() {
        // For each accepted step, compare the dense output at θ = 0.1 … 0.9 against a
        // tight reference solution started from the step's own initial point, which
        // isolates the interpolation error from the propagated global error. In the
        // scaled norm of the error test, the step itself is accepted at ≤ 1 (4th-order
        // estimate); measured worst dense errors are 1.14, 1.98, 1.33 (and worst actual
        // step errors 1.30, 0.51, 0.07) for rtol = 1e-4, 1e-6, 1e-8. Bound: 5, i.e. the
        // interpolant is within a small multiple of the tolerance everywhere.
        for rtol in [1e-4, 1e-6, 1e-8] {
            let (steps, worst) = kepler_dense_error(dp5(rtol, rtol, 4), rtol, || dp5(1e-13, 1e-13, 4));
            assert!(steps > 20, "the test needs several steps per orbit");
            assert!(worst <= 5.0, "rtol {rtol}: dense error {worst} tolerance units");
        }
    }
}
