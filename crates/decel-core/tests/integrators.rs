//! Every integrator on the verification cases: the implicit and automatic ones reproduce
//! the adaptive (Dormand–Prince) solution to their tolerance, and DOP853 needs far fewer
//! derivative evaluations at tight tolerances.

mod common;

use common::*;
use decel_core::case::IntegratorKind;
use decel_core::integrate::{Integrator, Method, OdeSystem};
use decel_core::model::Model;
use serde_json::json;

fn cases() -> Vec<(&'static str, Model)> {
    verification_cases()
}

/// Measured errors against Dormand–Prince at rtol 1e-13, largest state difference at the
/// output rows relative to each component's range (rtol 1e-8 / 1e-10):
///
/// | case | adaptive | auto | implicit | dop853 |
/// | --- | --- | --- | --- | --- |
/// | torque-free 20 s | 5.7e-8 / 5.7e-10 | same | 2.9e-7 / 1.4e-8 | 7.4e-8 / 7.6e-10 |
/// | snatch cycles | 9.5e-5 / 9.8e-7 | same | 2.3e-5 / 2.3e-6 | 1.5e-5 / 3.2e-7 |
/// | snatch cycles, gravity | 8.9e-5 / 4.1e-7 | same | 2.4e-5 / 2.9e-6 | 1.6e-5 / 3.7e-7 |
/// | two-mass snatch | 3.6e-8 / 5.3e-10 | same | 2.7e-7 / 8.0e-9 | 5.0e-8 / 8.7e-10 |
/// | terminal descent | 1.6e-8 / 6.9e-11 | 6.8e-9 / 6.9e-11 | 2.9e-8 / 1.1e-9 | 8.3e-8 / 2.8e-9 |
///
/// (Measured on main b763635 with the law memory, docs/model.md 10.) `auto` stays on
/// Dormand–Prince here (the steps are held by accuracy), so it is the adaptive solution,
/// but for 3 and 2 implicit steps on the terminal descent. Radau IIA
/// works to RADAU5's transformed tolerance rtol' = 0.1·rtol^(2/3) (its estimate is of
/// order 3): its error stays within 10·max(rtol', adaptive's error). DOP853 is the more
/// accurate on the snatch cycles and within 1.7 times adaptive's error at 1e-10 on the
/// others, except the terminal descent (41 times, 15 before b763635's rounding-level change
/// of exp/ln; its error estimate misjudges the oscillating load there, docs/model.md 10).
/// Before a law met again started from the step it settled at (docs/model.md 10) the snatch
/// cycles gave 5.5e-6 / 4.4e-7 and 5.4e-6 / 3.8e-7 (measured on 742dd3d). Keeping the taut step after a slack event
/// (before the first step on a new law was that law's estimate) the snatch cycles gave
/// 2.4e-5 / 3.1e-7 and 8.7e-7 / 3.4e-7. With Hairer's controller (before the previous
/// session's step-size changes, docs/model.md 10) its figures were 8.0e-8 / 7.1e-10,
/// 1.1e-5 / 3.8e-7, 2.8e-5 / 2.2e-7, 8.0e-8 / 6.4e-10, 2.8e-6 / 2.8e-9; before the restart
/// bound and the first-step growth 6.5e-8 / 8.3e-10, 5.4e-6 / 4.1e-7, 5.4e-6 / 2.5e-7,
/// 2.5e-8 / 1.3e-10, 1.7e-6 / 5.7e-9.
#[test]
fn implicit_and_auto_reproduce_the_adaptive_solution_of_every_verification_case() {
    for (name, model) in cases() {
        let truth = with(&model, IntegratorKind::Adaptive, 1e-13);
        for rtol in [1e-8, 1e-10] {
            let adaptive = with(&model, IntegratorKind::Adaptive, rtol);
            let d_adaptive = difference(&adaptive, &truth);
            for kind in [IntegratorKind::Implicit, IntegratorKind::Auto, IntegratorKind::Dop853] {
                let r = with(&model, kind, rtol);
                let d = difference(&r, &truth);
                let s = &r.summary;
                eprintln!(
                    "{name:28} rtol {rtol:e} {kind:?}: error {d:.2e} (adaptive {d_adaptive:.2e}), {} steps ({} implicit), {} rhs (adaptive {})",
                    s.steps, s.implicit_steps, s.rhs_evaluations, adaptive.summary.rhs_evaluations
                );
                let bound = match kind {
                    IntegratorKind::Implicit => 10.0 * d_adaptive.max(0.1 * rtol.powf(2.0 / 3.0)),
                    IntegratorKind::Auto => 1.5 * d_adaptive,
                    _ => 1e3 * d_adaptive.max(rtol),
                };
                assert!(d <= bound, "{name}, {kind:?} at rtol {rtol}: error {d:e} against adaptive's {d_adaptive:e}");
            }
        }
    }
}

/// DOP853 against Dormand–Prince at rtol 1e-10, derivative evaluations (deterministic):
/// measured torque-free 254 / 770 (3.03 times fewer), snatch cycles 1811 / 4802 (2.65; 10
/// rejected steps), with gravity 1820 / 4802 (2.64; 12), two-mass snatch 150 / 310 (2.07),
/// terminal descent 1214 / 1736 (1.43; 12; 1274 / 1724 before b763635's rounding-level
/// change). Before a law met again started from the step it settled at (docs/model.md 10):
/// 254, 1925 (13 rejected), 1925, 165, 1274. Keeping the
/// taut step after a slack event
/// (before the first step on a new law was that law's estimate, docs/model.md 10): 254,
/// 2057, 2087, 177, 1274. With Hairer's controller (before the changes of docs/model.md 10:
/// rejections cut by up to 10, growth on the larger of the last two estimates, the
/// uncapped ramp-up): 254, 2355 (34 rejected), 2400, 186, 1286 (19). The counts move by a
/// few per cent with the rounding of a single step (the terminal descent 1190–1286 between
/// two codings of the same controller): over rtol 0.7–1.4e-10 the sums are torque-free
/// 2.97, snatch cycles 2.64 (each of the eight 2.56 or more; 2.46 before the law memory,
/// 2.29 keeping the taut step, 2.02 before that), with gravity 2.63 (2.53), two-mass snatch
/// 1.97 (each 1.82 or more; 1.80 before), terminal descent 1.39 (1.34).
/// The issue asks for 3 times; what limits each case (docs/model.md 10): an oscillation at
/// rtol 1e-10 gives at most 4.3 times (3.5 with the dense output read in every step, as the
/// two-mass snatch's rows do; `dop853.rs`
/// `on_the_oscillator_at_rtol_1e_10_dop853_takes_4_times_fewer_evaluations`), the snatch
/// phases are a few steps each between restarts, and the terminal descent is held by
/// stability (the test below). The bounds asserted are what holds with a margin.
#[test]
fn dop853_needs_fewer_evaluations_than_adaptive_at_tight_tolerances() {
    for (name, model) in cases() {
        let a = with(&model, IntegratorKind::Adaptive, 1e-10).summary.rhs_evaluations;
        let r = with(&model, IntegratorKind::Dop853, 1e-10);
        let (d, rejected) = (r.summary.rhs_evaluations, r.summary.rejected_steps);
        eprintln!(
            "{name:28}: dop853 {d} evaluations ({rejected} rejected steps), adaptive {a} ({:.2} times fewer)",
            a as f64 / d as f64
        );
        let fewer = match name {
            "torque-free" => 2.9,
            // 2.35 and 1.75 before the law memory, 2.15 and 1.65 while the taut step was
            // kept after a slack event.
            "snatch cycles" | "snatch cycles with gravity" => 2.5,
            "two-mass snatch" => 2.0,
            _ => 1.25,
        };
        assert!(a as f64 >= fewer * d as f64, "{name}: dop853 {d}, adaptive {a}");
        if name.starts_with("snatch") {
            // 70 before the restart bound (each line stretch cut the slack phase's step by
            // 3 up to six times), 34 with Hairer's controller, 13 before the law memory, 10
            // and 12 now.
            assert!(rejected <= 20, "{name}: {rejected} rejected steps");
        }
    }
}

/// |R(z)| of a method: one fixed step of h = 1 on y' = z·y (z complex, as a real pair).
fn amplification(dop853: bool, z: (f64, f64)) -> f64 {
    struct Linear(f64, f64);
    impl OdeSystem for Linear {
        type Error = std::convert::Infallible;
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Self::Error> {
            d[0] = self.0 * y[0] - self.1 * y[1];
            d[1] = self.1 * y[0] + self.0 * y[1];
            Ok(())
        }
    }
    let (rtol, h_max, h_init) = (1e30, 1.0, 1.0);
    let method =
        if dop853 { Method::Dop853 { rtol, h_max, h_init } } else { Method::DormandPrince54 { rtol, h_max, h_init } };
    let mut it = Integrator::new(method, vec![1e30; 2]);
    let sys = Linear(z.0, z.1);
    it.init(&sys, 0.0, &[1.0, 0.0]).expect("a linear system");
    it.step(&sys, 1.0).expect("a fixed step");
    it.y()[0].hypot(it.y()[1])
}

/// The radius of a method's stability region along the direction `dir` (a unit complex
/// number): the first r with |R(r·dir)| > 1, to 1e-9.
fn stability_radius(dop853: bool, dir: (f64, f64)) -> f64 {
    let stable = |r: f64| amplification(dop853, (r * dir.0, r * dir.1)) <= 1.0;
    let mut b = 0.05;
    while stable(b) {
        b += 0.05;
    }
    let mut a = b - 0.05;
    while b - a > 1e-9 {
        let m = 0.5 * (a + b);
        if stable(m) {
            a = m;
        } else {
            b = m;
        }
    }
    a
}

/// The terminal descent's evaluations are set by stability, not by DOP853's controller.
/// Its fastest mode is the damped tether, λ = −11.83 ± 20.19i (`stability::analyse`, the
/// same at 3000 and 2600 m). Along that ray the stability regions reach |hλ| = 6.76
/// (DOP853) and 3.40 (Dormand–Prince), from the methods' own steps. Over 4–10 s, after the
/// tether's ringing has decayed (e^(−11.8·4)), measured: DOP853 27 steps, mean h|λ| 5.20
/// (0.77 of its radius: its controller swings about the boundary, rejecting), Dormand–
/// Prince 41 steps, 3.42 (1.01, held there by its PI controller): both are held by
/// stability, and DOP853's region is twice as large for twice the evaluations a step, so
/// there it costs 420 evaluations against 294 (249 even at its radius). Over 0–4 s, where
/// accuracy holds the steps, it costs 794 against 1442 (1.82 times fewer). So no
/// controller can bring the case's ratio above (1442 + 294)/(794 + 249) = 1.66 (on main
/// b763635; 30 steps, 4.68, 492 / 282, 782 and 1.67 before its rounding change). Bounds:
/// each method's mean step between 0.6 and 1.05 of its radius; DOP853's radius at most
/// 2.05 times Dormand–Prince's, and its evaluations over 4–10 s not below 0.9 times
/// Dormand–Prince's.
#[test]
fn the_terminal_descent_is_held_at_the_stability_boundary_of_both_methods() {
    let model = cases().into_iter().find(|(n, _)| *n == "terminal descent").expect("the case").1;
    let a = decel_core::stability::analyse(&model, 2700.0, false).expect("the descent trims");
    let lambda = a.modes.iter().map(|m| m.eigenvalue).max_by(|x, y| x.norm().total_cmp(&y.norm())).expect("modes");
    let dir = (lambda.re / lambda.norm(), lambda.im.abs() / lambda.norm());
    let (r8, r5) = (stability_radius(true, dir), stability_radius(false, dir));
    eprintln!("lambda {lambda}: stability radius DOP853 {r8:.4}, Dormand-Prince {r5:.4}");
    assert!(lambda.re < 0.0 && (20.0..30.0).contains(&lambda.norm()), "{lambda}");
    assert!(r8 <= 2.05 * r5, "radii {r8} {r5}");
    let run = |kind, t_end: f64| {
        let mut m = model.clone();
        m.run.t_end = t_end;
        let s = with(&m, kind, 1e-10).summary;
        (s.steps, s.rhs_evaluations)
    };
    let mut late = Vec::new();
    for (kind, radius) in [(IntegratorKind::Dop853, r8), (IntegratorKind::Adaptive, r5)] {
        let ((s4, e4), (s10, e10)) = (run(kind, 4.0), run(kind, 10.0));
        let h = 6.0 / (s10 - s4) as f64;
        let share = h * lambda.norm() / radius;
        eprintln!(
            "{kind:?}: 0-4 s {e4} evaluations; 4-10 s {} steps, {} evaluations, mean h {h:.4} s, h|lambda| {:.3} ({share:.2} of the radius)",
            s10 - s4,
            e10 - e4,
            h * lambda.norm()
        );
        assert!((0.6..=1.05).contains(&share), "{kind:?}: mean step {share} of the stability radius");
        late.push((e10 - e4) as f64);
    }
    assert!(late[0] >= 0.9 * late[1], "DOP853 {} evaluations over 4-10 s, Dormand-Prince {}", late[0], late[1]);
}

/// The two-mass snatch (a slack start, a linear undamped tether, v_rel = 10 m/s at line
/// stretch) at rtol 1e-10: its peak T = v_rel·√(k·m_r). Measured errors: Dormand–Prince
/// (auto stays on it) −2.2e-9, DOP853 +1.3e-9. After the modes first landed (57dd834) the
/// same run gave −1.23e-5 with the same solution (the same line-stretch and slack times to
/// the last digit): the reported peak was a point sampled 80 µs before the maximum,
/// which that peak search did not refine; the search on the tension's rate (bracket and
/// golden section on the dense output, simulate/mod.rs `track_peak_tension`) fixed it.
/// Bound 1e-8: 4.5 times the worst measured, a thousandth of that regression.
#[test]
fn the_snatch_peak_at_rtol_1e_10_is_the_two_mass_springs() {
    let mut c = base();
    set(&mut c, "decelerator.initial.speed", json!(40.0));
    set(&mut c, "tether.initial_elongation", json!(-0.5));
    set(&mut c, "run.t_end", json!(0.3));
    let k = base_stiffness(&c);
    let mut m = compile(&c);
    m.gravity = false;
    let mr = 1000.0 * 10.0 / 1010.0;
    let expect = 10.0 * (k * mr).sqrt();
    for kind in [IntegratorKind::Adaptive, IntegratorKind::Dop853, IntegratorKind::Auto] {
        let r = with(&m, kind, 1e-10);
        let error = r.summary.peak_tension / expect - 1.0;
        eprintln!(
            "{kind:?}: peak {:.4} N at {:.7} s, error {error:.2e}",
            r.summary.peak_tension, r.summary.t_peak_tension
        );
        assert!(error.abs() < 1e-8, "{kind:?}: peak {} N vs {expect} N", r.summary.peak_tension);
    }
}

/// `auto` is the default (docs/model.md 10): as accurate as `adaptive` on every
/// verification case (the error table above: the same solution) and never more than 10 %
/// slower. Wall time, medians of 31 runs each on this 2-core machine under a load of 3–4
/// (the core's own clock), adaptive / auto, ms, rtol 1e-8 and 1e-10:
///
/// | case | 1e-8 | 1e-10 |
/// | --- | --- | --- |
/// | torque-free | 0.245 / 0.247 (1.006) | 0.393 / 0.403 (1.027) |
/// | snatch cycles | 3.323 / 3.391 (1.020) | 4.498 / 4.537 (1.009) |
/// | with gravity | 3.346 / 3.396 (1.015) | 4.507 / 4.542 (1.008) |
/// | two-mass snatch | 0.137 / 0.140 (1.023) | 0.195 / 0.198 (1.016) |
/// | terminal descent | 0.425 / 0.454 (1.067) | 0.751 / 0.740 (0.986) |
/// | sample (srb_drogue) | 9.180 / 9.061 (0.987) | 16.312 / 16.422 (1.007) |
///
/// Evaluations equal everywhere except the terminal descent at 1e-8 (913 against 926, three
/// implicit steps; since fastcore's derivative changes, d8b6cd4, auto takes no implicit
/// step there either and the counts are equal; since decel's own exp and ln, deriv4, it
/// switches again: 841 against 920 at 1e-8, three implicit steps, and 1737 against 1736 at
/// 1e-10, two). What is asserted is what does not depend on the machine: the default,
/// and evaluations never above adaptive's by more than one explicit step's six (the switch
/// is a threshold on an estimate that moves with rounding: at 1e-10 it costs one more).
#[test]
fn auto_is_the_default() {
    assert_eq!(IntegratorKind::default(), IntegratorKind::Auto);
    for (name, model) in cases() {
        for rtol in [1e-8, 1e-10] {
            let a = with(&model, IntegratorKind::Adaptive, rtol).summary.rhs_evaluations;
            let b = with(&model, IntegratorKind::Auto, rtol).summary.rhs_evaluations;
            assert!(b <= a + 6, "{name} at {rtol}: auto {b} evaluations, adaptive {a}");
        }
    }
}
