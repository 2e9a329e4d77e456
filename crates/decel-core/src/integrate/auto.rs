//! `auto`: Dormand–Prince 5(4) while the problem is not stiff, Radau IIA(5) while it is,
//! switching both ways.
//!
//! * To implicit: Hairer's test in DOPRI5. After each accepted explicit step,
//!   h·|λ| ≈ h·‖k7 − k6‖/‖y₁ − y⁽⁶⁾‖ (both stages at t + h, so their difference sees the
//!   dominant eigenvalue). Above 3.25 the step is on the stability boundary: held there by
//!   stability, not accuracy. Eight such steps (six in a row below it reset the count)
//!   declare the problem stiff: Hairer's fifteen are for a Jacobian of n evaluations and
//!   an LU of n³; Radau's step here costs a fraction of that (its Newton systems drop
//!   their kinematic and non-rotating rows, implicit/linear.rs), and on a descent's taut
//!   tether the explicit steps at the boundary alternate with ones below it, so fifteen
//!   took twice as long (peer descent: switch at 2.14 s, 816 evaluations; eight: 1.50 s,
//!   707; five switched while Radau's steps were no longer than Dormand–Prince's and
//!   took a third Jacobian). The verification cases stay explicit but for the terminal
//!   descent: three implicit steps at rtol 1e-8 (841 evaluations against adaptive's 920)
//!   and two at 1e-10 (1737 against 1736: the switch is a threshold on an estimate that
//!   moves with rounding; tests/integrators.rs `auto_is_the_default`).
//! * Back to explicit (as LSODA compares the two methods' steps): with the implicit
//!   method's Jacobian, the spectral radius ρ by power iteration; when the implicit step h
//!   is within the explicit method's stability limit (h·ρ ≤ 3, so Dormand–Prince could
//!   take the same step at a fraction of the cost: no Jacobian, no LU, six evaluations)
//!   for five accepted steps in a row, switch back.
//! * At a new law (a mode switched at an event) always back to explicit: the event may
//!   set the stiff modes ringing, which Radau's filtered estimate would step over.
//!
//! Both methods share the accepted points ([`Core`]); the dense output is that of the
//! method that took the last step.

use super::dopri5::Dopri5;
use super::implicit::Implicit;
use super::{Core, IntegrateError, OdeSystem, StepReport, Stepper};

/// Hairer's bound on h·|λ| for Dormand–Prince, and his counts.
const STIFF_HLAMB: f64 = 3.25;
const STIFF_STEPS: u32 = 8;
const NONSTIFF_RESET: u32 = 6;
/// Switch back when h·ρ stays at or below this for `NONSTIFF_STEPS` implicit steps.
const EXPLICIT_STABLE_HRHO: f64 = 3.0;
const NONSTIFF_STEPS: u32 = 5;

pub(super) struct Auto {
    explicit: Dopri5,
    implicit: Box<Implicit>,
    /// The implicit method is in use (and took the last step).
    stiff: bool,
    last_by_implicit: bool,
    stiff_count: u32,
    nonstiff_count: u32,
}

impl Auto {
    pub(super) fn new(atol: &[f64], rtol: f64, h_init: f64) -> Auto {
        Auto {
            explicit: Dopri5::new(atol.len(), rtol, h_init),
            implicit: Box::new(Implicit::new(atol, rtol, h_init)),
            stiff: false,
            last_by_implicit: false,
            stiff_count: 0,
            nonstiff_count: 0,
        }
    }

    /// After an explicit step: count steps held by stability; switch when there are enough.
    fn watch_explicit(&mut self, core: &Core) {
        if self.explicit.stiffness_indicator(core) > STIFF_HLAMB {
            self.nonstiff_count = 0;
            self.stiff_count += 1;
            if self.stiff_count >= STIFF_STEPS {
                self.stiff = true;
                self.stiff_count = 0;
                self.implicit.take_over(self.explicit.h_next());
            }
        } else {
            self.nonstiff_count += 1;
            if self.nonstiff_count >= NONSTIFF_RESET {
                self.stiff_count = 0;
            }
        }
    }

    /// After an implicit step: switch back once the explicit method would be stable too.
    fn watch_implicit(&mut self, core: &Core) {
        let h = core.t - core.t_prev;
        if h * self.implicit.spectral_radius() <= EXPLICIT_STABLE_HRHO {
            self.nonstiff_count += 1;
            if self.nonstiff_count >= NONSTIFF_STEPS {
                self.stiff = false;
                self.nonstiff_count = 0;
                self.stiff_count = 0;
                self.explicit.take_over(h);
            }
        } else {
            self.nonstiff_count = 0;
        }
    }
}

impl Stepper for Auto {
    fn init<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.stiff = false;
        self.last_by_implicit = false;
        self.stiff_count = 0;
        self.nonstiff_count = 0;
        self.explicit.init(core, sys)?;
        self.implicit.take_over(self.explicit.h_next());
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>> {
        if self.stiff {
            let r = self.implicit.step(core, sys, t_limit)?;
            self.last_by_implicit = true;
            self.watch_implicit(core);
            Ok(r)
        } else {
            let r = self.explicit.step(core, sys, t_limit)?;
            self.last_by_implicit = false;
            self.watch_explicit(core);
            Ok(r)
        }
    }

    fn dense(&self, core: &Core, th: f64, out: &mut [f64]) {
        if self.last_by_implicit {
            self.implicit.dense(core, th, out)
        } else {
            self.explicit.dense(core, th, out)
        }
    }

    /// Both methods restart; the one in use stays (the stiffness test follows the new law
    /// within a few steps either way).
    fn restart(&mut self, core: &Core, last_step: f64) {
        self.explicit.restart(core, last_step);
        self.implicit.restart(core, last_step);
        self.stiff_count = 0;
        self.nonstiff_count = 0;
    }

    /// A new law (a mode switched: line stretch, a stage, the fill's end) can set the
    /// stiff modes ringing: the tether's load overshoots after a kink in the drag. Radau's
    /// filtered error estimate does not ask its steps to resolve that ringing, so it would
    /// step over a load the case is run for. Go back to Dormand–Prince, whose steps follow
    /// the ringing until it has decayed to the tolerance; the stiffness test hands over to
    /// Radau again once the steps are held by stability.
    fn new_law<S: OdeSystem>(&mut self, core: &mut Core, sys: &S, law: u64) -> Result<(), IntegrateError<S::Error>> {
        self.stiff = false;
        self.stiff_count = 0;
        self.nonstiff_count = 0;
        self.explicit.new_law(core, sys, law)
    }

    fn h_next(&self) -> f64 {
        if self.stiff {
            self.implicit.h_next()
        } else {
            self.explicit.h_next()
        }
    }

    fn set_lazy_dense(&mut self, lazy: bool) {
        self.explicit.set_lazy_dense(lazy);
        self.implicit.set_lazy_dense(lazy);
    }

    /// The dense output of the method that took the last step.
    fn prepare_dense<S: OdeSystem>(&mut self, core: &mut Core, sys: &S) -> Result<(), IntegrateError<S::Error>> {
        if self.last_by_implicit {
            self.implicit.prepare_dense(core, sys)
        } else {
            self.explicit.prepare_dense(core, sys)
        }
    }
}
