//! Classical fixed-step RK4 (the report's method) with cubic Hermite dense output.

use super::{check_finite, eval, eval_end, plan, Core, Hermite, IntegrateError, OdeSystem, StepReport, Stepper};

/// RK4 with its stages; the step is fixed (capped by the caller's `h_max`).
pub(super) struct Rk4 {
    h: f64,
    k2: Box<[f64]>,
    k3: Box<[f64]>,
    k4: Box<[f64]>,
    y_stage: Box<[f64]>,
    /// The last step's cubic Hermite interpolant.
    dense: Hermite,
    /// Fit it only when the caller asks (`prepare_dense`), and whether it is fitted.
    lazy: bool,
    dense_ready: bool,
}

impl Rk4 {
    pub(super) fn new(dim: usize, h: f64) -> Rk4 {
        let buf = || vec![0.0; dim].into_boxed_slice();
        Rk4 {
            h,
            k2: buf(),
            k3: buf(),
            k4: buf(),
            y_stage: buf(),
            dense: Hermite::new(dim),
            lazy: false,
            dense_ready: true,
        }
    }
}

impl Rk4 {
    /// Fit the last step's interpolant unless it is.
    fn prepare(&mut self, core: &Core) {
        if !self.dense_ready {
            self.dense.fit(core);
            self.dense_ready = true;
        }
    }
}

impl Stepper for Rk4 {
    fn init<S: OdeSystem>(&mut self, _core: &mut Core, _sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.dense_ready = true;
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        core: &mut Core,
        sys: &S,
        t_limit: f64,
    ) -> Result<StepReport, IntegrateError<S::Error>> {
        let t = core.t;
        let (h, t_new) = plan(t, self.h.min(core.h_max), f64::INFINITY, t_limit);
        if !(t_new > t) {
            return Err(IntegrateError::StepTooSmall { t, h });
        }
        let (y, k1, c) = (&core.y, &core.f, &mut core.counters);
        let Rk4 { k2, k3, k4, y_stage, .. } = self;
        let t_mid = t + 0.5 * h;
        axpy(y_stage, y, 0.5 * h, k1);
        eval(sys, c, t_mid, y_stage, k2)?;
        axpy(y_stage, y, 0.5 * h, k2);
        eval(sys, c, t_mid, y_stage, k3)?;
        axpy(y_stage, y, h, k3);
        eval(sys, c, t_new, y_stage, k4)?;
        rk4_sum(&mut core.y_new, y, h / 6.0, [k1, k2, k3, k4]);
        check_finite(t_new, &core.y_new)?;
        // The derivative at the new point: next step's k1 and the Hermite end slope.
        eval_end(sys, c, t_new, &core.y_new, &mut core.f_new)?;
        check_finite(t_new, &core.f_new)?;
        core.accept(t_new);
        self.dense_ready = false;
        if !self.lazy {
            self.prepare(core);
        }
        Ok(StepReport { t_prev: t, t: t_new, rejected: 0 })
    }

    /// The cubic Hermite interpolant of (y_prev, f_prev, y, f), order 4 like the step.
    fn dense(&self, core: &Core, th: f64, out: &mut [f64]) {
        assert!(self.dense_ready, "rk4: dense output of a lazy step before prepare_dense");
        self.dense.eval(&core.y_prev, th, out);
    }

    fn restart(&mut self, _core: &Core, _last_step: f64) {
        self.dense_ready = true;
    }

    fn set_lazy_dense(&mut self, lazy: bool) {
        self.lazy = lazy;
    }

    fn prepare_dense<S: OdeSystem>(&mut self, core: &mut Core, _sys: &S) -> Result<(), IntegrateError<S::Error>> {
        self.prepare(core);
        Ok(())
    }

    fn h_next(&self) -> f64 {
        self.h
    }
}

/// `out = y + a·k` (zipped: no bounds checks, vectorised; the rounding of the indexed loop).
fn axpy(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        *o = y + a * k;
    }
}

/// `out = y + (h/6)·(k1 + 2k2 + 2k3 + k4)`, with `h6` = h/6.
fn rk4_sum(out: &mut [f64], y: &[f64], h6: f64, k: [&[f64]; 4]) {
    let n = out.len();
    assert!(y.len() == n && k.iter().all(|k| k.len() == n));
    let [k1, k2, k3, k4] = k;
    for i in 0..n {
        out[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::{Integrator, Method};
    use std::f64::consts::PI;

    #[test]
    fn rk4_global_error_falls_as_h4() {
        // Harmonic oscillator over three periods; errors 2e-4 … 5e-8, far above
        // rounding (~1e-14 after 800 steps). Measured orders 3.986, 3.997, 3.999.
        let t_end = 6.0 * PI;
        let errors: Vec<f64> = [100, 200, 400, 800]
            .iter()
            .map(|&n| {
                let mut it = Integrator::new(Method::Rk4 { h: t_end / n as f64 }, vec![1.0; 2]);
                let (last, _) = oscillator_errors(&mut it, t_end, &[]);
                assert_eq!(it.counters().accepted, n as u64);
                last
            })
            .collect();
        for p in orders(&errors) {
            assert!((p - 4.0).abs() <= 0.1, "RK4 oscillator order {p}, errors {errors:?}");
        }

        // Nonlinear: y' = y² on [0, 0.5], y(0.5) = 2. Measured 3.983, 3.996, 3.999.
        let errors: Vec<f64> = [10, 20, 40, 80]
            .iter()
            .map(|&n| {
                let mut it = Integrator::new(Method::Rk4 { h: 0.5 / n as f64 }, vec![1.0]);
                it.init(&Riccati, 0.0, &[1.0]).unwrap();
                run(&mut it, &Riccati, 0.5, |_, _| {});
                (it.y()[0] - 2.0).abs()
            })
            .collect();
        for p in orders(&errors) {
            assert!((p - 4.0).abs() <= 0.1, "RK4 Riccati order {p}, errors {errors:?}");
        }
    }

    #[test]
    fn rk4_hermite_dense_output_is_order_4() {
        // Worst error at the step midpoints (where the Hermite interpolant is least
        // accurate) over three periods. Measured orders 3.989, 3.997, 3.999.
        let t_end = 6.0 * PI;
        let errors: Vec<f64> = [200, 400, 800, 1600]
            .iter()
            .map(|&n| {
                let mut it = Integrator::new(Method::Rk4 { h: t_end / n as f64 }, vec![1.0; 2]);
                oscillator_errors(&mut it, t_end, &[0.5]).1
            })
            .collect();
        for p in orders(&errors) {
            assert!((p - 4.0).abs() <= 0.1, "RK4 dense order {p}, errors {errors:?}");
        }
    }
}
