//! Integrators over flat `&[f64]` state vectors, behind one interface, [`Integrator`].
//!
//! Each method lives in its own file with its own tests; this file holds what they share:
//! the [`Integrator`] the caller drives, the state it keeps ([`Core`]: the current and
//! previous accepted points), the errors, the step planning and [`locate_root`].
//!
//! * [`Method::DormandPrince54`] (`dopri5.rs`): Dormand–Prince 5(4), local extrapolation,
//!   FSAL, Hairer's PI step control and initial-step heuristic, Hairer's 4th-order dense
//!   output.
//! * [`Method::Dop853`] (`dop853.rs`): Hairer's DOP853, order 8 with error estimates of
//!   orders 5 and 3, and its 7th-order dense output; for tight tolerances.
//! * [`Method::Implicit`] (`implicit.rs`): Radau IIA of order 5 (Hairer's RADAU5), for
//!   stiff phases.
//! * [`Method::Auto`] (`auto.rs`): Dormand–Prince while not stiff, Radau IIA while stiff,
//!   with stiffness detection both ways.
//! * [`Method::Rk4`] (`rk4.rs`): classical fixed-step RK4 with cubic Hermite dense output.
//!
//! The caller drives the integration one accepted step at a time with [`Integrator::step`],
//! bounded by a `t_limit` (a breakpoint, the next output time or the end time) on which the
//! step lands bitwise exactly. Events are located inside the last step with the dense
//! output and [`locate_root`], then the integrator is moved there with
//! [`Integrator::restart`].
//!
//! Integration runs forward only (`t_limit > t`).
//!
//! # No allocation after `new`
//!
//! Every work vector is a `Box<[f64]>` created in [`Integrator::new`]. A boxed slice has no
//! spare capacity and no way to grow, so `init`, `step`, `dense` and `restart` can only
//! write into memory that already exists; accepting a step swaps boxes
//! (`std::mem::swap`), it never creates one. The integration test
//! `tests/integrator_convergence.rs` checks this with a counting global allocator.
//!
//! # Failure leaves the last accepted point intact
//!
//! All trial values are computed in scratch buffers and committed only on success, so
//! after any `Err` from `step` or `restart` the integrator is still at its last accepted
//! point (`t`, `y`, `dydt`, and the dense output of the last step all unchanged).

// Negated comparisons (`!(x > y)`) are deliberate throughout: a NaN must take the safe
// branch (stop, bisect, count as the new sign), which `x <= y` would not do.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod auto;
mod dop853;
mod dopri5;
mod implicit;
mod rk4;
#[cfg(test)]
mod testkit;

use std::fmt;
use std::mem::swap;

use auto::Auto;
use dop853::Dop853;
use dopri5::Dopri5;
use implicit::Implicit;
use rk4::Rk4;

/// A system of first-order ODEs `y' = f(t, y)`.
pub trait OdeSystem {
    type Error;
    /// Write `f(t, y)` into `dydt` (same length as `y`).
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;

    /// [`OdeSystem::rhs`] at a step's new point (accepted or not; its derivative is the next
    /// step's first) or at a start or restart: the point the caller reads after the step.
    /// A system that keeps a by-product of its evaluation for the caller (the run's probe)
    /// keeps it from these calls only, not from the inner stages.
    fn rhs_at_end(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error> {
        self.rhs(t, y, dydt)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Dormand–Prince 5(4) with Hairer's 4th-order dense output, PI step control.
    ///
    /// `rtol ≥ 0`; `h_max > 0` (may be `f64::INFINITY`); `h_init ≥ 0`, where 0 selects
    /// Hairer's initial-step heuristic (costs one extra rhs evaluation in `init`).
    DormandPrince54 { rtol: f64, h_max: f64, h_init: f64 },
    /// Hairer's DOP853 8(5,3) with its 7th-order dense output. Parameters as for
    /// [`Method::DormandPrince54`].
    Dop853 { rtol: f64, h_max: f64, h_init: f64 },
    /// Radau IIA of order 5 (Hairer's RADAU5), L-stable, for stiff problems; dense
    /// output from its collocation polynomial. Parameters as for
    /// [`Method::DormandPrince54`] (h_init = 0: the explicit heuristic's guess).
    Implicit { rtol: f64, h_max: f64, h_init: f64 },
    /// Dormand–Prince while the problem is not stiff, Radau IIA while it is (Hairer's
    /// stiffness test one way, the Jacobian's spectral radius the other). Parameters as
    /// for [`Method::DormandPrince54`].
    Auto { rtol: f64, h_max: f64, h_init: f64 },
    /// Classical fixed-step RK4 with cubic Hermite dense output. `h > 0`.
    Rk4 { h: f64 },
}

/// Why a step failed. In every case the integrator stays at its last accepted point.
#[derive(Debug)]
pub enum IntegrateError<E> {
    /// The system failed at time `t` (a stage time, not necessarily an accepted time).
    Rhs { t: f64, error: E },
    /// The error controller asked for a step below `1e-14·max(|t|, 1)` (or `h_max` was
    /// set below that): the problem is stiff, singular, or has a discontinuity that was
    /// not declared as a breakpoint.
    StepTooSmall { t: f64, h: f64 },
    /// The state (or its derivative) at time `t` became NaN or infinite in component
    /// `index`. For the adaptive methods this is reported only once shrinking the step no
    /// longer helps.
    NonFinite { t: f64, index: usize },
}

impl<E: fmt::Display> fmt::Display for IntegrateError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegrateError::Rhs { t, error } => {
                write!(f, "the system failed at t = {t}: {error}")
            }
            IntegrateError::StepTooSmall { t, h } => {
                write!(f, "step size {h:e} too small at t = {t} (stiff or singular problem?)")
            }
            IntegrateError::NonFinite { t, index } => {
                write!(f, "state component {index} is not finite at t = {t}")
            }
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for IntegrateError<E> {}

/// The accepted interval of one [`Integrator::step`].
#[derive(Clone, Copy, Debug)]
pub struct StepReport {
    pub t_prev: f64,
    pub t: f64,
    /// Trial steps rejected before this one was accepted.
    pub rejected: u32,
}

/// Work done since [`Integrator::init`].
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    pub accepted: u64,
    pub rejected: u64,
    /// Every call of [`OdeSystem::rhs`], including failed ones (and those of the
    /// implicit method's finite-difference Jacobians).
    pub rhs_evaluations: u64,
    /// Accepted steps taken by the implicit method (all of them for `Implicit`, the stiff
    /// phases for `Auto`).
    pub implicit_steps: u64,
    /// Jacobians evaluated and LU factorisations made by the implicit method.
    pub jacobians: u64,
    pub factorisations: u64,
}

/// Stretch the last step before `t_limit` by up to 1 % rather than leave a sliver.
const STRETCH: f64 = 1.01;

/// The smallest step the error controller may ask for at time `t`; below this the
/// step is a few ulps of `t` and the integration cannot make meaningful progress.
fn h_min(t: f64) -> f64 {
    1e-14 * t.abs().max(1.0)
}

/// What every method shares: the last accepted point, the one before it, the derivative
/// at both (the Hermite data of the last step), the trial point a step fills before it is
/// accepted, the tolerances, the step bound and the counters.
struct Core {
    dim: usize,
    atol: Box<[f64]>,
    t: f64,
    y: Box<[f64]>,
    /// f(t, y): the FSAL first stage of the next step.
    f: Box<[f64]>,
    t_prev: f64,
    y_prev: Box<[f64]>,
    f_prev: Box<[f64]>,
    /// The trial point and its derivative; they become `y` and `f` when accepted.
    y_new: Box<[f64]>,
    f_new: Box<[f64]>,
    h_max: f64,
    counters: Counters,
}

impl Core {
    fn new(atol: Vec<f64>, h_max: f64) -> Core {
        let dim = atol.len();
        let buf = || vec![0.0; dim].into_boxed_slice();
        Core {
            dim,
            atol: atol.into_boxed_slice(),
            t: 0.0,
            y: buf(),
            f: buf(),
            t_prev: 0.0,
            y_prev: buf(),
            f_prev: buf(),
            y_new: buf(),
            f_new: buf(),
            h_max,
            counters: Counters::default(),
        }
    }

    /// Evaluate f at (t, y) into scratch, check both, then commit as a one-point
    /// interval. Nothing changes on error.
    fn set_point<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) -> Result<(), IntegrateError<S::Error>> {
        check_finite(t, y)?;
        eval_end(sys, &mut self.counters, t, y, &mut self.f_new)?;
        check_finite(t, &self.f_new)?;
        swap(&mut self.f, &mut self.f_new);
        self.y.copy_from_slice(y);
        self.y_prev.copy_from_slice(y);
        self.f_prev.copy_from_slice(&self.f);
        self.t = t;
        self.t_prev = t;
        Ok(())
    }

    /// Commit the trial point (y_new, f_new) at t_new by swapping buffers.
    fn accept(&mut self, t_new: f64) {
        swap(&mut self.y_prev, &mut self.y);
        swap(&mut self.y, &mut self.y_new);
        swap(&mut self.f_prev, &mut self.f);
        swap(&mut self.f, &mut self.f_new);
        self.t_prev = self.t;
        self.t = t_new;
        self.counters.accepted += 1;
    }

    /// Hairer's initial step for a method of order `order`: make
    /// h^order·max(‖f₀‖, ‖f'‖) ≈ 0.01 in the error norm, with f' estimated from one
    /// explicit Euler step (into the scratch `y1`, `f1`). Uses the same RMS norm as the
    /// error test (Hairer's codes use the unscaled sum; the difference is a factor √dim
    /// inside a root, immaterial for a first guess).
    fn initial_step<S: OdeSystem>(
        &mut self,
        sys: &S,
        rtol: f64,
        order: i32,
        y1: &mut [f64],
        f1: &mut [f64],
    ) -> Result<f64, IntegrateError<S::Error>> {
        let n = self.dim as f64;
        let (mut sf, mut sy) = (0.0, 0.0);
        for i in 0..self.dim {
            let sk = self.atol[i] + rtol * self.y[i].abs();
            sf += (self.f[i] / sk).powi(2);
            sy += (self.y[i] / sk).powi(2);
        }
        let d0 = (sy / n).sqrt();
        let d1 = (sf / n).sqrt();
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        h0 = h0.min(self.h_max);
        for ((y1, y), f) in y1.iter_mut().zip(&self.y).zip(&self.f) {
            *y1 = y + h0 * f;
        }
        eval(sys, &mut self.counters, self.t + h0, y1, f1)?;
        let mut s2 = 0.0;
        for (i, f1) in f1.iter().enumerate() {
            let sk = self.atol[i] + rtol * self.y[i].abs();
            s2 += ((f1 - self.f[i]) / sk).powi(2);
        }
        let d2 = (s2 / n).sqrt() / h0;
        // f64::max ignores a NaN d2 (a non-finite trial derivative): fall back on ‖f₀‖.
        let der12 = d2.max(d1);
        let h1 = if der12 <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / order as f64) };
        Ok((100.0 * h0).min(h1).min(self.h_max))
    }
}

/// The cubic Hermite interpolant of one step from (y0, f0) to (y1, f1), plus a quartic
/// correction q·θ²(1−θ)² (q = 0 for the plain cubic), in Hairer's nested form
/// y0 + θ(Δ + (1−θ)(r3 + θ(r4 + (1−θ) q))). The coefficients are fitted once per accepted
/// step, so each dense output costs a few operations per component (a step is often read
/// several times: output rows, event functions, the peak search).
struct Hermite {
    delta: Box<[f64]>,
    r3: Box<[f64]>,
    r4: Box<[f64]>,
    /// Written by the method that has a quartic correction; zero otherwise.
    q: Box<[f64]>,
}

impl Hermite {
    fn new(dim: usize) -> Hermite {
        let buf = || vec![0.0; dim].into_boxed_slice();
        Hermite { delta: buf(), r3: buf(), r4: buf(), q: buf() }
    }

    /// Fit the cubic to the last accepted step of `core`.
    fn fit(&mut self, core: &Core) {
        let from: [&[f64]; 4] = [&core.y_prev, &core.f_prev, &core.y, &core.f];
        hermite_fit(&mut self.delta, &mut self.r3, &mut self.r4, from, core.t - core.t_prev);
    }

    /// The interpolant at θ in (0, 1) from the step's start `y0`.
    #[inline]
    fn eval(&self, y0: &[f64], th: f64, out: &mut [f64]) {
        let n = out.len();
        let (y0, delta, r3, r4, q) = (&y0[..n], &self.delta[..n], &self.r3[..n], &self.r4[..n], &self.q[..n]);
        let th1 = 1.0 - th;
        for i in 0..n {
            out[i] = hermite_value(y0[i], delta[i], r3[i], r4[i], q[i], th, th1);
        }
    }
}

/// One component's r3 and r4 of the cubic Hermite over a step of h, from Δ = y1 − y0 and
/// the slopes f0, f1 at its ends (shared by every method's dense output, so the same bits).
#[inline(always)]
fn hermite_terms(d: f64, f0: f64, f1: f64, h: f64) -> (f64, f64) {
    let r3 = h * f0 - d;
    (r3, d - h * f1 - r3)
}

/// One component of the interpolant at θ (θ1 = 1 − θ) in Hairer's nested form, with the
/// method's higher-order correction `q` (0 for the cubic).
#[inline(always)]
fn hermite_value(y0: f64, d: f64, r3: f64, r4: f64, q: f64, th: f64, th1: f64) -> f64 {
    y0 + th * (d + th1 * (r3 + th * (r4 + th1 * q)))
}

/// [`Hermite::fit`]: Δ, r3, r4 from [y0, f0, y1, f1]. Separate `&mut` parameters of a
/// function of its own: the compiler then knows they do not overlap and vectorises the
/// loop (inlined, that knowledge is lost).
#[inline(never)]
fn hermite_fit(delta: &mut [f64], r3: &mut [f64], r4: &mut [f64], from: [&[f64]; 4], h: f64) {
    let [y0, f0, y1, f1] = from;
    let n = delta.len();
    assert!(r3.len() == n && r4.len() == n);
    assert!(y0.len() == n && f0.len() == n && y1.len() == n && f1.len() == n);
    for i in 0..n {
        let d = y1[i] - y0[i];
        delta[i] = d;
        (r3[i], r4[i]) = hermite_terms(d, f0[i], f1[i], h);
    }
}

/// What a method provides to [`Integrator`]; the shared state is passed in as [`Core`].
trait Stepper {
    /// After `core.set_point` at the start: choose the first step.
    fn init<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>>;
    /// One accepted step of at most `t_limit − core.t`, committed with `core.accept`.
    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>>;
    /// The dense output at `th` in (0, 1) of the last accepted step.
    fn dense(&self, core: &Core, th: f64, out: &mut [f64]);
    /// After `core.set_point` at a restart; `last_step` is the length of the step before.
    fn restart(&mut self, core: &Core, last_step: f64);
    /// The step size the next `step` will try (before limiting by `t_limit` and `h_max`).
    fn h_next(&self) -> f64;
    /// After `restart`, when the system's law changed at the restart: bound the next step
    /// for the new law, `law` its key (equal keys, the same law).
    fn new_law<S: OdeSystem>(&mut self, _core: &mut Core, _sys: &S, _law: u64) -> Result<(), IntegrateError<S::Error>> {
        Ok(())
    }
    /// Compute the dense output of each step only when `prepare_dense` asks for it.
    fn set_lazy_dense(&mut self, _lazy: bool) {}
    /// After `init`: the key of the law in force (as `new_law` has it).
    fn set_law(&mut self, _law: u64) {}
    /// Make the dense output of the last accepted step available.
    fn prepare_dense<S: OdeSystem>(&mut self, _core: &mut Core, _sys: &S) -> Result<(), IntegrateError<S::Error>> {
        Ok(())
    }
    /// The dense output at `th` in (0, 1) of the last accepted step, for a step read once:
    /// the numbers of `prepare_dense` then `dense`, bit for bit, a method may leave the step
    /// unfitted (a later `prepare_dense` fits it).
    fn dense_once<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        th: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        self.prepare_dense(core, sys)?;
        self.dense(core, th, out);
        Ok(())
    }
}

/// The method in use, with its own work buffers.
enum Stepping {
    Dopri5(Dopri5),
    Dop853(Dop853),
    Implicit(Box<Implicit>),
    Auto(Box<Auto>),
    Rk4(Rk4),
}

/// Run `$body` with `$s` bound to the method in use.
macro_rules! with_stepper {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            Stepping::Dopri5($s) => $body,
            Stepping::Dop853($s) => $body,
            Stepping::Implicit($s) => $body,
            Stepping::Auto($s) => $body,
            Stepping::Rk4($s) => $body,
        }
    };
}

/// One integrator; see the [module documentation](self).
pub struct Integrator {
    method: Method,
    core: Core,
    stepping: Stepping,
    initialized: bool,
}

impl Integrator {
    /// `atol` is per component (len = dim): states of different kinds (positions,
    /// quaternions) need their own scale. Each `atol[i]` must be positive and finite
    /// for the adaptive methods (it keeps the error scale away from zero); RK4 uses only
    /// its length.
    ///
    /// # Panics
    /// On an empty `atol` or invalid method parameters (see [`Method`]).
    pub fn new(method: Method, atol: Vec<f64>) -> Self {
        let dim = atol.len();
        assert!(dim > 0, "integrator: the state must have at least one component");
        let (stepping, h_max) = match method {
            Method::DormandPrince54 { rtol, h_max, h_init } => {
                check_adaptive(rtol, h_max, h_init, &atol);
                (Stepping::Dopri5(Dopri5::new(dim, rtol, h_init)), h_max)
            }
            Method::Dop853 { rtol, h_max, h_init } => {
                check_adaptive(rtol, h_max, h_init, &atol);
                (Stepping::Dop853(Dop853::new(dim, rtol, h_init)), h_max)
            }
            Method::Implicit { rtol, h_max, h_init } => {
                check_adaptive(rtol, h_max, h_init, &atol);
                (Stepping::Implicit(Box::new(Implicit::new(&atol, rtol, h_init))), h_max)
            }
            Method::Auto { rtol, h_max, h_init } => {
                check_adaptive(rtol, h_max, h_init, &atol);
                (Stepping::Auto(Box::new(Auto::new(&atol, rtol, h_init))), h_max)
            }
            Method::Rk4 { h } => {
                assert!(h > 0.0 && h.is_finite(), "integrator: the RK4 step must be finite and > 0");
                (Stepping::Rk4(Rk4::new(dim, h)), f64::INFINITY)
            }
        };
        Integrator { method, core: Core::new(atol, h_max), stepping, initialized: false }
    }

    pub fn dim(&self) -> usize {
        self.core.dim
    }

    pub fn method(&self) -> Method {
        self.method
    }

    /// Set the initial state and evaluate the derivative there (also chooses h0 for the
    /// adaptive methods). Resets the counters. Must be called before `step`.
    ///
    /// # Panics
    /// If `y0.len() != dim` or `t0` is not finite.
    pub fn init<S: OdeSystem>(&mut self, sys: &S, t0: f64, y0: &[f64]) -> Result<(), IntegrateError<S::Error>> {
        assert_eq!(y0.len(), self.core.dim, "integrator: initial state has the wrong length");
        assert!(t0.is_finite(), "integrator: t0 must be finite");
        self.initialized = false;
        self.core.counters = Counters::default();
        self.core.set_point(sys, t0, y0)?;
        with_stepper!(&mut self.stepping, s => s.init(&mut self.core, sys))?;
        self.initialized = true;
        Ok(())
    }

    /// Take one accepted step, never beyond `t_limit` (a breakpoint or the end time: land
    /// on it exactly and take the next step from there). Returns the accepted interval.
    ///
    /// When the remaining distance is at most 1.01 times the planned step, the step goes
    /// straight to `t_limit` (the returned `t` is bitwise `t_limit`) instead of leaving a
    /// sliver; the step never exceeds `h_max`.
    ///
    /// # Panics
    /// If `init` has not succeeded, or unless `t_limit > t()`.
    pub fn step<S: OdeSystem>(&mut self, sys: &S, t_limit: f64) -> Result<StepReport, IntegrateError<S::Error>> {
        assert!(self.initialized, "integrator: step before a successful init");
        assert!(t_limit > self.core.t, "integrator: t_limit ({t_limit}) must be after t ({})", self.core.t);
        with_stepper!(&mut self.stepping, s => s.step(&mut self.core, sys, t_limit))
    }

    pub fn t(&self) -> f64 {
        self.core.t
    }

    pub fn y(&self) -> &[f64] {
        &self.core.y
    }

    /// Start of the last accepted step (equal to `t()` after `init` or `restart`).
    pub fn t_prev(&self) -> f64 {
        self.core.t_prev
    }

    pub fn y_prev(&self) -> &[f64] {
        &self.core.y_prev
    }

    /// The derivative at the current point (FSAL), useful to callers.
    pub fn dydt(&self) -> &[f64] {
        &self.core.f
    }

    /// The step size the next `step` will try (before limiting by `t_limit`).
    pub fn h_next(&self) -> f64 {
        with_stepper!(&self.stepping, s => s.h_next()).min(self.core.h_max)
    }

    /// Dense output anywhere in `[t_prev, t]` into `out` (no allocation). The endpoints
    /// return `y_prev` and `y` bitwise. Outside the interval the polynomial is
    /// extrapolated (finite, but not accurate far away). Each method's own interpolant:
    /// see its file.
    ///
    /// # Panics
    /// If `out.len() != dim`.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        let core = &self.core;
        assert_eq!(out.len(), core.dim, "integrator: dense output buffer has the wrong length");
        // After init/restart the interval is the single point (t, y): hold it.
        if t == core.t || core.t == core.t_prev {
            out.copy_from_slice(&core.y);
            return;
        }
        if t == core.t_prev {
            out.copy_from_slice(&core.y_prev);
            return;
        }
        let th = (t - core.t_prev) / (core.t - core.t_prev);
        with_stepper!(&self.stepping, s => s.dense(core, th, out));
    }

    /// Restart from (t, y): after an event located inside the last step (t in
    /// [t_prev, t]) or after the caller changed the state (renormalised quaternions, a
    /// discrete change). Re-evaluates the derivative (the FSAL derivative of the old
    /// point is stale); keeps the current step size guess for the adaptive methods but
    /// not larger than the step just taken (nor, if that step was a sliver, smaller than
    /// 100 times the minimum step), and forgets the controller's history.
    /// After restart, t_prev = t, and the dense output returns y until the next step.
    ///
    /// `t` may be any finite time (the integrator simply continues from there). On
    /// error nothing changes.
    ///
    /// # Panics
    /// If `init` has not succeeded, `y.len() != dim` or `t` is not finite.
    pub fn restart<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) -> Result<(), IntegrateError<S::Error>> {
        assert!(self.initialized, "integrator: restart before a successful init");
        assert_eq!(y.len(), self.core.dim, "integrator: restart state has the wrong length");
        assert!(t.is_finite(), "integrator: restart time must be finite");
        let last_step = self.core.t - self.core.t_prev;
        self.core.set_point(sys, t, y)?;
        with_stepper!(&mut self.stepping, s => s.restart(&self.core, last_step));
        Ok(())
    }

    /// After [`Integrator::restart`] where the system's law changed (a mode switched at
    /// an event): the next step is for the new law, not the old law's step in use: the step
    /// that law's kind of phase settled at when last in force, else the initial-step
    /// estimate for it (one more evaluation either way). `law` is the caller's key of the
    /// law (equal keys, the same law). DOP853 only, see docs/model.md 10.
    pub fn new_law<S: OdeSystem>(&mut self, sys: &S, law: u64) -> Result<(), IntegrateError<S::Error>> {
        with_stepper!(&mut self.stepping, s => s.new_law(&mut self.core, sys, law))
    }

    /// After [`Integrator::init`]: the key of the law in force, as [`Integrator::new_law`]
    /// takes it (DOP853 learns the step each law settles at, docs/model.md 10).
    pub fn set_law(&mut self, law: u64) {
        with_stepper!(&mut self.stepping, s => s.set_law(law))
    }

    /// Compute each step's dense output only when [`Integrator::prepare_dense`] asks for
    /// it (DOP853's three extra stages; the other methods' dense output costs nothing).
    pub fn set_lazy_dense(&mut self, lazy: bool) {
        with_stepper!(&mut self.stepping, s => s.set_lazy_dense(lazy))
    }

    /// Make the dense output of the last accepted step available (a no-op unless lazy).
    /// On error (a stage outside the system's domain) the step stays accepted without
    /// dense output.
    pub fn prepare_dense<S: OdeSystem>(&mut self, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        with_stepper!(&mut self.stepping, s => s.prepare_dense(&mut self.core, sys))
    }

    /// [`Integrator::prepare_dense`] then [`Integrator::dense`] (the same numbers, bit for
    /// bit), for a step read only here: Dormand–Prince then computes the value from the
    /// step's stages without fitting the interpolant (a later `prepare_dense` still can).
    pub fn dense_once<S: OdeSystem>(
        &mut self,
        sys: &S,
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrateError<S::Error>> {
        let core = &self.core;
        assert_eq!(out.len(), core.dim, "integrator: dense output buffer has the wrong length");
        if t == core.t || core.t == core.t_prev || t == core.t_prev {
            // The endpoints (and a restart's single point): as `dense` has them.
            self.prepare_dense(sys)?;
            self.dense(t, out);
            return Ok(());
        }
        let th = (t - core.t_prev) / (core.t - core.t_prev);
        with_stepper!(&mut self.stepping, s => s.dense_once(&mut self.core, sys, th, out))
    }

    /// Accepted steps, rejected steps and rhs evaluations since `init`.
    pub fn counters(&self) -> Counters {
        self.core.counters
    }

    /// The caller may change the bound between steps. For RK4 it caps the fixed step
    /// (the configured `h` applies again once the bound is raised).
    ///
    /// # Panics
    /// Unless `h_max > 0`.
    pub fn set_h_max(&mut self, h_max: f64) {
        assert!(h_max > 0.0, "integrator: h_max must be > 0");
        self.core.h_max = h_max;
    }
}

/// The parameters every adaptive method takes.
fn check_adaptive(rtol: f64, h_max: f64, h_init: f64, atol: &[f64]) {
    assert!(rtol >= 0.0 && rtol.is_finite(), "integrator: rtol must be finite and ≥ 0");
    assert!(h_max > 0.0, "integrator: h_max must be > 0");
    assert!(h_init >= 0.0 && h_init.is_finite(), "integrator: h_init must be finite and ≥ 0");
    assert!(atol.iter().all(|a| *a > 0.0 && a.is_finite()), "integrator: every atol must be finite and > 0");
}

/// The step to take from `t` given the planned size `h`: land exactly on `t_limit` when
/// it is within 1.01·h (no sliver left) unless that would exceed `h_max`, in which case
/// split the remainder in two. Returns (step length, end time).
fn plan(t: f64, h: f64, h_max: f64, t_limit: f64) -> (f64, f64) {
    let remaining = t_limit - t;
    if remaining <= h || (remaining <= STRETCH * h && remaining <= h_max) {
        (remaining, t_limit)
    } else if remaining <= STRETCH * h {
        let half = 0.5 * remaining;
        (half, t + half)
    } else {
        (h, t + h)
    }
}

fn eval<S: OdeSystem>(
    sys: &S,
    counters: &mut Counters,
    t: f64,
    y: &[f64],
    out: &mut [f64],
) -> Result<(), IntegrateError<S::Error>> {
    counters.rhs_evaluations += 1;
    sys.rhs(t, y, out).map_err(|error| IntegrateError::Rhs { t, error })
}

/// [`eval`] at a step's new point or a start ([`OdeSystem::rhs_at_end`]).
fn eval_end<S: OdeSystem>(
    sys: &S,
    counters: &mut Counters,
    t: f64,
    y: &[f64],
    out: &mut [f64],
) -> Result<(), IntegrateError<S::Error>> {
    counters.rhs_evaluations += 1;
    sys.rhs_at_end(t, y, out).map_err(|error| IntegrateError::Rhs { t, error })
}

fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// `Ok` when every component of `v` (a state or derivative at time `t`) is finite: one
/// pass without an early exit, which the compiler vectorises; the first component that
/// is not is looked for only when one is not.
fn check_finite<E>(t: f64, v: &[f64]) -> Result<(), IntegrateError<E>> {
    if v.iter().fold(true, |ok, x| ok & x.is_finite()) {
        return Ok(());
    }
    Err(IntegrateError::NonFinite { t, index: first_non_finite(v).unwrap_or(0) })
}

/// Locate a sign change of a scalar function `g` on `[t0, t1]` (`t0 < t1`).
///
/// Preconditions: `g0 = g(t0)` is nonzero, and `g1 = g(t1)` has the opposite sign or is
/// zero. Zero counts as the *new* sign throughout (an event fires when g reaches zero).
///
/// Returns `t_root` in `(t0, t1]` such that `g(t_root)` has the new sign or is zero and
/// some `t_a ≥ t_root − tol` has `g(t_a)` of the old sign: the crossing lies in
/// `(t_root − tol, t_root]`, so `t_root` is the first time (to within `tol`) at which
/// the sign has changed, provided `[t0, t1]` holds a single crossing (with several,
/// one of them is found). `tol = 0` brackets the crossing between adjacent floats.
///
/// Method: Illinois regula falsi, with each trial kept at least `tol/2` inside the
/// bracket (so a bracket of width ≤ tol forms around the root even when one end never
/// moves) and a bisection whenever an iteration fails to halve the bracket, so at most
/// about 2·log2((t1 − t0)/tol) evaluations are needed even for nearly flat g.
///
/// Zeros: a trial where g is exactly zero may lie anywhere on a plateau of zeros, whose
/// first point is the answer. A guard computed from positions far from the origin rounds
/// to zero over a plateau some hundred `tol` wide about its root (two-mass snatch: ~2e-13
/// s, `tol` ~1e-15 s); bisecting to its start from the far end of the bracket took ~75
/// evaluations. So from a new zero the search looks back at `tol`, 2·`tol`, 4·`tol`, …
/// ([`back_off`]) for the old sign, and bisects the bracket that leaves: with g zero
/// at its end a secant step would only creep by `tol/2`. A genuine plateau (g reaching
/// zero and staying there) is found the same way, to its first zero within `tol`.
///
/// Degenerate inputs: `g0 == 0` returns `t0` (the sign has already changed); `g1` of the
/// same (nonzero) sign as `g0` returns `t1` (there is nothing to locate).
pub fn locate_root<F: FnMut(f64) -> f64>(mut g: F, t0: f64, g0: f64, t1: f64, g1: f64, tol: f64) -> f64 {
    if g0 == 0.0 {
        return t0;
    }
    let old_positive = g0 > 0.0;
    // "New side": zero, the opposite sign, or NaN (never mistaken for the old side).
    let is_new = |v: f64| if old_positive { !(v > 0.0) } else { !(v < 0.0) };
    if !is_new(g1) {
        return t1;
    }
    let tol = if tol > 0.0 { tol } else { 0.0 };
    // Invariant: g(a) has the old sign, g(b) the new one (or is zero), a < b.
    let (mut a, mut ga, mut b, mut gb) = (t0, g0, t1, g1);
    let mut last_moved = 0i8; // +1: b moved last, −1: a moved last
    let mut bisect = false;
    loop {
        let w = b - a;
        if !(w > tol) {
            return b;
        }
        let mid = a + 0.5 * w;
        let mut x = if bisect || gb == 0.0 { mid } else { b - gb * (w / (gb - ga)) };
        if !x.is_finite() {
            x = mid;
        }
        let margin = 0.5 * tol;
        if !(x >= a + margin) {
            x = a + margin;
        }
        if !(x <= b - margin) {
            x = b - margin;
        }
        if !(x > a && x < b) {
            // The secant hit an end (or the margin rounded away): try the midpoint; if
            // even that is not strictly inside, a and b are adjacent floats.
            x = mid;
            if !(x > a && x < b) {
                return b;
            }
        }
        let gx = g(x);
        if gx == 0.0 && gb != 0.0 && tol > 0.0 {
            // The first zero met: look back for the plateau's start, then bisect.
            (a, ga, b, gb) = back_off(&mut g, &is_new, (a, ga), x, tol);
            (last_moved, bisect) = (0, true);
            continue;
        }
        if is_new(gx) {
            b = x;
            gb = gx;
            if last_moved == 1 {
                // a retained twice in a row: halve its weight (Illinois) so the secant
                // stops creeping toward a fixed end.
                ga *= 0.5;
            }
            last_moved = 1;
        } else {
            a = x;
            ga = gx;
            if last_moved == -1 {
                gb *= 0.5;
            }
            last_moved = -1;
        }
        bisect = b - a > 0.5 * w;
    }
}

/// Most look-backs of [`back_off`]: plateaus up to 2²⁰ `tol` wide (1e-9 s at t ≈ 1 s).
const BACK_OFF_STEPS: u32 = 20;

/// From a zero of g at `x` (the old sign at `a` < `x`), probes at `x − tol`, then back by
/// twice the last distance each time, until one has the old sign or passes `a` (or
/// [`BACK_OFF_STEPS`] were taken): the bracket (a, g(a), b, g(b)) that leaves, g(b) zero
/// or of the new sign.
fn back_off<F: FnMut(f64) -> f64>(
    g: &mut F,
    is_new: &impl Fn(f64) -> bool,
    (a, ga): (f64, f64),
    x: f64,
    tol: f64,
) -> (f64, f64, f64, f64) {
    let (mut b, mut gb, mut d) = (x, 0.0, tol);
    for _ in 0..BACK_OFF_STEPS {
        let p = b - d;
        if !(p > a) {
            break;
        }
        let gp = g(p);
        if !is_new(gp) {
            return (p, gp, b, gb);
        }
        (b, gb, d) = (p, gp, 2.0 * d);
    }
    (a, ga, b, gb)
}

#[cfg(test)]
mod tests {
    use super::testkit::*;
    use super::*;
    use std::cell::Cell;
    use std::convert::Infallible;
    use std::f64::consts::PI;

    #[test]
    fn dense_output_hits_the_endpoints_bitwise() {
        for mut it in [dp5(1e-6, 1e-6, 2), Integrator::new(Method::Rk4 { h: 0.1 }, vec![1.0; 2])] {
            it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
            let mut out = [0.0; 2];
            for _ in 0..5 {
                it.step(&Oscillator, 10.0).unwrap();
                it.dense(it.t(), &mut out);
                assert_eq!(out, it.y());
                it.dense(it.t_prev(), &mut out);
                assert_eq!(out, it.y_prev());
            }
        }
    }

    /// The methods whose dense output is fitted only when asked.
    const LAZY_METHODS: [Method; 2] =
        [Method::DormandPrince54 { rtol: 1e-9, h_max: f64::INFINITY, h_init: 0.0 }, Method::Rk4 { h: 0.01 }];

    /// An eager and a lazy integrator of `method`, both started on Kepler's orbit (e = 0.5).
    fn eager_and_lazy_on_kepler(method: Method) -> (Integrator, Integrator) {
        let (mut eager, mut lazy) = (Integrator::new(method, vec![1e-9; 4]), Integrator::new(method, vec![1e-9; 4]));
        lazy.set_lazy_dense(true);
        eager.init(&Kepler, 0.0, &kepler_exact(0.5, 0.0)).unwrap();
        lazy.init(&Kepler, 0.0, &kepler_exact(0.5, 0.0)).unwrap();
        (eager, lazy)
    }

    #[test]
    fn lazy_dense_output_is_the_eager_one() {
        // Dormand–Prince and RK4 fit a step's dense output only when asked: Kepler, asked
        // in every third step, gives the same steps and bitwise the same dense values.
        for method in LAZY_METHODS {
            let (mut eager, mut lazy) = eager_and_lazy_on_kepler(method);
            let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
            for n in 0.. {
                let r = eager.step(&Kepler, 2.0 * PI).unwrap();
                let s = lazy.step(&Kepler, 2.0 * PI).unwrap();
                assert_eq!((r.t, r.rejected), (s.t, s.rejected));
                assert_eq!(eager.y(), lazy.y());
                if n % 3 == 0 {
                    lazy.prepare_dense(&Kepler).unwrap();
                    lazy.prepare_dense(&Kepler).unwrap(); // the second call does nothing
                    for th in [0.2, 0.5, 0.9] {
                        let tm = r.t_prev + th * (r.t - r.t_prev);
                        eager.dense(tm, &mut a);
                        lazy.dense(tm, &mut b);
                        assert_eq!(a, b, "{method:?}: step {n}, θ = {th}");
                    }
                }
                if r.t >= 2.0 * PI {
                    break;
                }
            }
            assert_eq!(eager.counters().rhs_evaluations, lazy.counters().rhs_evaluations);
        }
    }

    #[test]
    fn a_dense_value_read_once_is_the_fitted_ones_bit_for_bit() {
        // `dense_once` on a lazy step (Dormand–Prince computes it from the stages, unfitted)
        // gives the bits of an eager integrator's `dense`, inside the step and at its ends;
        // and the step can still be fitted and read after it (the same bits again).
        let bits = |v: [f64; 4]| v.map(f64::to_bits);
        for method in LAZY_METHODS {
            let (mut eager, mut lazy) = eager_and_lazy_on_kepler(method);
            let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
            for n in 0.. {
                let r = eager.step(&Kepler, 2.0 * PI).unwrap();
                lazy.step(&Kepler, 2.0 * PI).unwrap();
                // The ends, and 199 θ inside (a reordered operation shows in a few).
                for j in 0..=200 {
                    let th = j as f64 / 200.0;
                    let tm = if j == 200 { r.t } else { r.t_prev + th * (r.t - r.t_prev) };
                    eager.dense(tm, &mut a);
                    lazy.dense_once(&Kepler, tm, &mut b).unwrap();
                    assert_eq!(bits(a), bits(b), "{method:?}: step {n}, θ = {th}");
                }
                if n % 2 == 0 {
                    lazy.prepare_dense(&Kepler).unwrap();
                    let tm = r.t_prev + 0.3 * (r.t - r.t_prev);
                    eager.dense(tm, &mut a);
                    lazy.dense(tm, &mut b);
                    assert_eq!(bits(a), bits(b), "{method:?}: step {n}, fitted after");
                }
                if r.t >= 2.0 * PI {
                    break;
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "before prepare_dense")]
    fn a_lazy_step_read_before_it_is_prepared_panics() {
        let mut it = dp5(1e-6, 1e-6, 2);
        it.set_lazy_dense(true);
        it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
        let r = it.step(&Oscillator, 1.0).unwrap();
        it.dense(0.5 * (r.t_prev + r.t), &mut [0.0; 2]);
    }

    #[test]
    fn step_lands_on_t_limit_exactly_and_never_passes_it() {
        // Breakpoints at 0.1·k (not representable, so any drift would show) for the
        // adaptive method with an h_max that is not a divisor of them, and for RK4 with
        // a step that does not divide them either.
        let h_max = 0.07;
        let methods = [Method::DormandPrince54 { rtol: 1e-8, h_max, h_init: 0.0 }, Method::Rk4 { h: 0.03 }];
        for method in methods {
            let mut it = Integrator::new(method, vec![1e-8; 2]);
            it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
            for k in 1..=30 {
                let limit = 0.1 * k as f64;
                while it.t() < limit {
                    let before = it.t();
                    let r = it.step(&Oscillator, limit).unwrap();
                    assert_eq!(r.t_prev, before);
                    assert_eq!(r.t, it.t());
                    assert!(r.t <= limit, "{method:?}: stepped to {} past {limit}", r.t);
                    if let Method::DormandPrince54 { .. } = method {
                        // One ulp of slack: t + h is rounded.
                        assert!(r.t - r.t_prev <= h_max * (1.0 + 1e-12));
                    }
                }
                assert_eq!(it.t().to_bits(), limit.to_bits(), "{method:?}");
            }
            // The solution through 30 breakpoints is still right (measured errors: RK4
            // with h ≤ 0.03 2e-8, DP5 at 1e-8 1e-9; bound 1e-6).
            assert!(max_diff(it.y(), &oscillator_exact(3.0)) < 1e-6);
        }
    }

    #[test]
    fn step_stretches_by_at_most_one_percent_and_respects_h_max() {
        // RK4, h = 0.1: a limit 0.5 % beyond one step is reached in that step...
        let mut it = Integrator::new(Method::Rk4 { h: 0.1 }, vec![1.0; 2]);
        it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
        let r = it.step(&Oscillator, 0.1005).unwrap();
        assert_eq!(r.t.to_bits(), 0.1005f64.to_bits());
        // ...but one 2 % beyond is not.
        it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
        assert!(it.step(&Oscillator, 0.102).unwrap().t < 0.102);
        assert_eq!(it.step(&Oscillator, 0.102).unwrap().t, 0.102);

        // DP5 at its h_max = 0.1: stretching would break h_max, so the remainder
        // 0.1005 is split into two halves instead of a step and a sliver.
        let mut it = Integrator::new(Method::DormandPrince54 { rtol: 1e30, h_max: 0.1, h_init: 0.1 }, vec![1e30; 2]);
        it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
        let r1 = it.step(&Oscillator, 0.1005).unwrap();
        let r2 = it.step(&Oscillator, 0.1005).unwrap();
        assert!((r1.t - 0.05025).abs() < 1e-15);
        assert_eq!(r2.t, 0.1005);

        // set_h_max takes effect on the next step.
        it.set_h_max(0.01);
        let r = it.step(&Oscillator, 1.0).unwrap();
        assert!(r.t - r.t_prev <= 0.01 * (1.0 + 1e-12));
    }

    #[test]
    fn restart_at_an_interior_time_continues_correctly() {
        // Locate t_e = 1.234 inside a step, restart there from the dense output, go on
        // to t = 10. Tolerance: DP5 at rtol = atol = 1e-10 gives a global error of a
        // few 1e-10 here (measured 2.8e-10); 1e-8 leaves margin. RK4 (h = 0.01): global
        // error 7e-10 and Hermite value at t_e 9e-11 measured; same 1e-8 bound.
        let t_e = 1.234;
        for method in
            [Method::DormandPrince54 { rtol: 1e-10, h_max: f64::INFINITY, h_init: 0.0 }, Method::Rk4 { h: 0.01 }]
        {
            for kick in [0.0, 0.5] {
                let mut it = Integrator::new(method, vec![1e-10; 2]);
                it.init(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
                let mut y_e = [0.0; 2];
                loop {
                    let r = it.step(&Oscillator, 10.0).unwrap();
                    if r.t > t_e {
                        assert!(r.t_prev < t_e);
                        it.dense(t_e, &mut y_e);
                        break;
                    }
                }
                let last_step = it.t() - it.t_prev();
                let evals = it.counters().rhs_evaluations;
                // A discrete change of the state (kick) or a plain restart (kick = 0).
                y_e[1] += kick;
                it.restart(&Oscillator, t_e, &y_e).unwrap();
                assert_eq!(it.counters().rhs_evaluations, evals + 1);
                assert_eq!((it.t(), it.t_prev()), (t_e, t_e));
                assert_eq!(it.y(), &y_e);
                assert_eq!(it.y_prev(), &y_e);
                assert_eq!(it.dydt(), &[y_e[1], -y_e[0]]);
                if let Method::DormandPrince54 { .. } = method {
                    assert!(it.h_next() <= last_step);
                }
                run(&mut it, &Oscillator, 10.0, |_, _| {});
                // Exact: from (cos t_e, −sin t_e + kick) at t_e.
                let (a, b) = (t_e.cos(), -t_e.sin() + kick);
                let s = 10.0 - t_e;
                let exact = [a * s.cos() + b * s.sin(), -a * s.sin() + b * s.cos()];
                let err = max_diff(it.y(), &exact);
                assert!(err < 1e-8, "{method:?}, kick {kick}: error {err}");
            }
        }
    }

    #[test]
    fn every_method_ends_each_step_and_start_on_rhs_at_end_at_its_new_point() {
        /// The oscillator, noting where its last `rhs_at_end` was.
        struct Ends {
            last_end: Cell<Option<(f64, [f64; 2])>>,
            inner: Cell<u64>,
        }
        impl OdeSystem for Ends {
            type Error = Infallible;
            fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
                self.inner.set(self.inner.get() + 1);
                Oscillator.rhs(t, y, d)
            }
            fn rhs_at_end(&self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
                self.last_end.set(Some((t, [y[0], y[1]])));
                Oscillator.rhs(t, y, d)
            }
        }
        let (rtol, h_max, h_init) = (1e-8, f64::INFINITY, 0.0);
        for method in [
            Method::DormandPrince54 { rtol, h_max, h_init },
            Method::Dop853 { rtol, h_max, h_init },
            Method::Implicit { rtol, h_max, h_init },
            Method::Auto { rtol, h_max, h_init },
            Method::Rk4 { h: 0.01 },
        ] {
            let sys = Ends { last_end: Cell::new(None), inner: Cell::new(0) };
            let mut it = Integrator::new(method, vec![1e-8; 2]);
            // What the caller reads at its point (the run's probe) is what the last
            // `rhs_at_end` left: it must have been there (plain calls after it may follow,
            // such as the initial-step heuristic's).
            let at_point = |it: &Integrator| sys.last_end.get() == Some((it.t(), [it.y()[0], it.y()[1]]));
            it.init(&sys, 0.0, &[1.0, 0.0]).unwrap();
            assert!(at_point(&it), "{method:?}: init");
            for _ in 0..20 {
                it.step(&sys, 1000.0).unwrap();
                assert!(at_point(&it), "{method:?}: step to {}", it.t());
            }
            let (t, y) = (it.t(), [it.y()[0] + 1e-3, it.y()[1]]);
            it.restart(&sys, t, &y).unwrap();
            assert!(at_point(&it), "{method:?}: restart");
            // The inner stages and the Jacobians are plain evaluations.
            assert!(sys.inner.get() >= 20, "{method:?}: {} inner evaluations", sys.inner.get());
        }
    }

    #[test]
    fn counters_count_every_rhs_call() {
        /// Counts its own calls, and fails for t > 0.5.
        struct Counting(Cell<u64>);
        impl OdeSystem for Counting {
            type Error = &'static str;
            fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), &'static str> {
                self.0.set(self.0.get() + 1);
                d[0] = -y[0];
                if t > 0.5 {
                    Err("boom")
                } else {
                    Ok(())
                }
            }
        }
        for method in [Method::DormandPrince54 { rtol: 1e-6, h_max: 0.05, h_init: 0.0 }, Method::Rk4 { h: 0.05 }] {
            let sys = Counting(Cell::new(0));
            let mut it = Integrator::new(method, vec![1e-6]);
            it.init(&sys, 0.0, &[1.0]).unwrap();
            let mut result = Ok(());
            let mut calls = 0;
            while result.is_ok() && calls < 1000 {
                calls += 1;
                result = it.step(&sys, 1.0).map(|_| ());
            }
            match result {
                Err(IntegrateError::Rhs { t, error }) => {
                    assert!(t > 0.5 && t <= 0.5 + 0.05, "{method:?}: failed at {t}");
                    assert_eq!(error, "boom");
                }
                other => panic!("{method:?}: expected an rhs error, got {other:?}"),
            }
            // The integrator stayed at its last accepted point, which is ≤ 0.5.
            assert!(it.t() <= 0.5 && it.t() > 0.4);
            assert!((it.y()[0] - (-it.t()).exp()).abs() < 1e-6);
            assert_eq!(it.counters().rhs_evaluations, sys.0.get());
            if let Method::Rk4 { .. } = method {
                assert_eq!(sys.0.get(), 1 + 4 * it.counters().accepted + 1);
            }
            // A failing initial evaluation is reported with its time.
            match it.init(&sys, 0.75, &[1.0]) {
                Err(IntegrateError::Rhs { t, .. }) => assert_eq!(t, 0.75),
                other => panic!("expected an rhs error from init, got {other:?}"),
            }
        }
    }

    #[test]
    fn blow_up_is_reported_not_looped_on() {
        // y' = y² from y(0) = 1 is singular at t = 1; ask for t = 2.
        for method in
            [Method::DormandPrince54 { rtol: 1e-8, h_max: f64::INFINITY, h_init: 0.0 }, Method::Rk4 { h: 0.01 }]
        {
            let mut it = Integrator::new(method, vec![1e-8]);
            it.init(&Riccati, 0.0, &[1.0]).unwrap();
            let mut outcome = None;
            // Bounded: the adaptive method needs a few hundred steps to creep up to
            // the singularity, RK4 overflows within a few steps past it.
            for _ in 0..100_000 {
                if let Err(e) = it.step(&Riccati, 2.0) {
                    outcome = Some(e);
                    break;
                }
            }
            match outcome {
                Some(IntegrateError::StepTooSmall { t, h }) => {
                    assert!((t - 1.0).abs() < 1e-6 && h < 1e-13, "{method:?}: t {t}, h {h}");
                }
                Some(IntegrateError::NonFinite { t, index }) => {
                    assert_eq!(index, 0);
                    assert!(t > 0.99 && t < 1.2, "{method:?}: t {t}");
                }
                other => panic!("{method:?}: expected a failure, got {other:?}"),
            }
            assert!(it.y()[0].is_finite());
        }
    }

    #[test]
    fn nan_from_the_system_is_reported_as_non_finite() {
        /// Well-behaved until t = 0.5, then produces NaN in component 1.
        struct Poisoned;
        impl OdeSystem for Poisoned {
            type Error = Infallible;
            fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
                d[0] = -y[0];
                d[1] = if t > 0.5 { f64::NAN } else { 1.0 };
                Ok(())
            }
        }
        for method in
            [Method::DormandPrince54 { rtol: 1e-6, h_max: f64::INFINITY, h_init: 0.0 }, Method::Rk4 { h: 0.1 }]
        {
            let mut it = Integrator::new(method, vec![1e-6; 2]);
            it.init(&Poisoned, 0.0, &[1.0, 0.0]).unwrap();
            let mut outcome = None;
            for _ in 0..10_000 {
                if let Err(e) = it.step(&Poisoned, 1.0) {
                    outcome = Some(e);
                    break;
                }
            }
            match outcome {
                Some(IntegrateError::NonFinite { t, index }) => {
                    assert_eq!(index, 1, "{method:?}");
                    assert!(t > 0.5, "{method:?}: t {t}");
                }
                other => panic!("{method:?}: expected NonFinite, got {other:?}"),
            }
            assert!(it.t() <= 0.5 && it.y().iter().all(|v| v.is_finite()));
            if let Method::DormandPrince54 { .. } = method {
                // Each trial across t = 0.5 is rejected and cut 5×, the steps before it
                // are accepted, so the integrator creeps up to the edge of where the
                // system is defined before giving up: ≈ log5(0.5/1e-14) ≈ 20 cuts plus
                // the regrowth attempts in between. Measured: t within 1e-14 of 0.5,
                // 36 rejections; bound 100.
                assert!(it.t() > 0.5 - 1e-12, "stopped early at {}", it.t());
                assert!(it.counters().rejected <= 100, "{:?}", it.counters());
            }
        }
        // A non-finite initial state is refused up front.
        let mut it = dp5(1e-6, 1e-6, 2);
        match it.init(&Oscillator, 0.0, &[1.0, f64::INFINITY]) {
            Err(IntegrateError::NonFinite { t: 0.0, index: 1 }) => {}
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }

    /// Calls `g`, counting evaluations.
    fn counted<'a>(g: impl Fn(f64) -> f64 + 'a, n: &'a Cell<u32>) -> impl FnMut(f64) -> f64 + 'a {
        move |t| {
            n.set(n.get() + 1);
            g(t)
        }
    }

    #[test]
    fn locate_root_brackets_the_crossing_within_tol() {
        let n = Cell::new(0);
        // cos t − 0.5 falls through zero at π/3. The returned time lies in
        // (root − tol, root] shifted by the rounding of g near the root (|g'| ≈ 0.87,
        // g rounded to ~1e-16, so 1e-15 of slack on top of tol).
        let g = |t: f64| t.cos() - 0.5;
        for tol in [1e-3, 1e-8, 1e-12] {
            n.set(0);
            let t = locate_root(counted(g, &n), 0.0, g(0.0), 2.0, g(2.0), tol);
            assert!(t >= PI / 3.0 - 1e-15 && t <= PI / 3.0 + tol + 1e-15, "tol {tol}: {t}");
            assert!(g(t) <= 0.0, "must return a time on the new side");
            // Measured 9, 16, 20 evaluations; the bisection fallback caps the count at
            // 2·log2(2/tol) + 2 ≤ 84 regardless. Bound 30: the fast path must work.
            assert!(n.get() <= 30, "tol {tol}: {} evaluations", n.get());
        }

        // Rising direction, and tol = 0: adjacent floats around the root.
        let g = |t: f64| t - 0.3;
        let t = locate_root(g, 0.0, g(0.0), 1.0, g(1.0), 0.0);
        assert!(g(t) >= 0.0 && g(t.next_down()) < 0.0, "{t}");
    }

    #[test]
    fn locate_root_handles_flat_and_steep_functions() {
        let n = Cell::new(0);
        let tol = 1e-10;
        // Nearly flat at the root (all derivatives up to the 8th vanish), where regula
        // falsi alone creeps: the bisection fallback must keep the count within
        // 2·log2(1/tol) + 2 ≈ 68 (measured 59; 18 for the tanh below).
        let g = |t: f64| (t - 0.7).powi(9);
        let t = locate_root(counted(g, &n), 0.0, g(0.0), 1.0, g(1.0), tol);
        assert!(t >= 0.7 - 1e-16 && t <= 0.7 + tol, "{t}");
        assert!(g(t) >= 0.0);
        assert!(n.get() <= 2 * 34 + 2, "{} evaluations", n.get());
        // Tiny values everywhere.
        let g = |t: f64| 1e-300 * (0.25 - t);
        let t = locate_root(g, 0.0, g(0.0), 1.0, g(1.0), tol);
        assert!((t - 0.25).abs() <= tol && g(t) <= 0.0, "{t}");
        // Nearly a step.
        let g = |t: f64| (1e4 * (t - 0.6)).tanh();
        n.set(0);
        let t = locate_root(counted(g, &n), 0.0, g(0.0), 1.0, g(1.0), tol);
        assert!(t >= 0.6 - 1e-16 && t <= 0.6 + tol, "{t}");
        assert!(n.get() <= 2 * 34 + 2, "{} evaluations", n.get());
    }

    #[test]
    fn locate_root_on_a_rounding_plateau_finds_its_first_zero_in_few_evaluations() {
        // A guard from positions 10 km up moving at 10 m/s: 10⁴ + 10t rounds in steps of
        // 1.8e-12 m, so g is exactly zero over ~1.8e-13 s about its root (200 tol at
        // t ≈ 0.5 s, tol = 4 ulp as the run locates events), as on the two-mass snatch.
        let n = Cell::new(0);
        let tol = 4.0 * f64::EPSILON;
        let at_root = 1e4 + 10.0 * 0.5;
        let g = |t: f64| at_root - (1e4 + 10.0 * t);
        for (t0, t1) in [(0.4999, 0.5003), (0.49, 0.5000001), (0.5 - 1e-13, 0.51)] {
            n.set(0);
            let t = locate_root(counted(g, &n), t0, g(t0), t1, g(t1), tol);
            // The first zero, to within tol: zero there, the old sign tol before.
            assert!(g(t) == 0.0 && g(t - tol) > 0.0, "[{t0}, {t1}]: {t}");
            // Measured 14, 14, 15 evaluations (67 on the first bracket bisecting to the
            // plateau's start from the bracket's end). Bound 30: the look-back must work.
            assert!(n.get() <= 30, "[{t0}, {t1}]: {} evaluations", n.get());
        }
    }

    #[test]
    fn locate_root_with_g1_zero_and_degenerate_brackets() {
        // g1 == 0 at the end of the bracket and nowhere before: the end is the root.
        let g = |t: f64| 1.0 - t;
        assert_eq!(locate_root(g, 0.0, 1.0, 1.0, 0.0, 1e-9), 1.0);
        // g reaches zero at 0.4 and stays there: the first zero is the crossing.
        let g = |t: f64| (0.4 - t).max(0.0);
        let t = locate_root(g, 0.0, g(0.0), 1.0, g(1.0), 1e-9);
        assert!((0.4..=0.4 + 1e-9).contains(&t) && g(t) == 0.0, "{t}");
        // Already at the root, and no sign change at all.
        assert_eq!(locate_root(|t| t, 0.0, 0.0, 1.0, 1.0, 1e-9), 0.0);
        assert_eq!(locate_root(|t| t + 1.0, 0.0, 1.0, 1.0, 2.0, 1e-9), 1.0);
    }
}
