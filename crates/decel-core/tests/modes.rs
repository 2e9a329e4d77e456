//! The modes switched at events (model.md 12): the fixed-step RK4 of the report is fourth
//! order on the sample and on a snatch from a slack start, the dashpot acts from the first
//! instant of taut, and the located events agree between integrators.

#[macro_use]
mod common;

use common::*;
use decel_core::case::{Case, IntegratorKind};
use decel_core::model::Model;
use decel_core::simulate::{simulate_with, Options, RunResult};
use serde_json::json;

const SAMPLE: &str = include_str!("../../../examples/srb_drogue.toml");

fn sample(t_end: f64) -> Model {
    let mut m = Model::compile(&Case::from_toml_str(SAMPLE).unwrap()).unwrap();
    m.run.t_end = t_end;
    m.run.output_interval = 0.05;
    m
}

/// A snatch from a slack start: the decelerator 0.5 m short of line stretch and 10 m/s
/// slower than the forebody, lines with a stiffening two-segment table, damping 0.06, a
/// canopy's drag (CD·S = 5 m²) that pulls it taut again, so the run holds line stretch,
/// segment switches, the dashpot, slack and further snatches.
fn snatch(damping_ratio: f64) -> Model {
    let mut c = base();
    set(&mut c, "decelerator.aero.CA", json!([[1.0]]));
    set(&mut c, "decelerator.initial.speed", json!(40.0));
    set(&mut c, "tether.initial_elongation", json!(-0.5));
    set(&mut c, "tether.damping_ratio", json!(damping_ratio));
    set(&mut c, "suspension_lines.load", json!([0.0, 4.0e3, 1.2e4]));
    set(&mut c, "suspension_lines.strain", json!([0.0, 0.06, 0.1]));
    set(&mut c, "run.t_end", json!(1.5));
    set(&mut c, "run.output_interval", json!(0.01));
    compile(&c)
}

fn with(model: &Model, integrator: IntegratorKind, dt: Option<f64>, rtol: f64) -> RunResult {
    let mut m = model.clone();
    m.run.integrator = integrator;
    m.run.dt = dt;
    m.run.auto_step = false;
    m.run.rtol = rtol;
    m.run.atol = rtol;
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    r
}

/// Largest error over the output rows (not the event rows: their times differ between
/// runs by the location tolerance), each component scaled by its largest magnitude in
/// the reference (at least 1: quaternions, rates).
fn row_error(r: &RunResult, reference: &RunResult, output_interval: f64, t0: f64) -> f64 {
    let on_grid = |t: f64| ((t - t0) / output_interval - ((t - t0) / output_interval).round()).abs() < 1e-9;
    let rows = |x: &RunResult| -> Vec<(f64, Vec<f64>)> {
        let t = x.history.column("t").unwrap();
        t.iter().zip(&x.history.states).filter(|(t, _)| on_grid(**t)).map(|(t, y)| (*t, y.clone())).collect()
    };
    let (a, b) = (rows(r), rows(reference));
    assert_eq!(a.len(), b.len());
    let n = b[0].1.len();
    let scale: Vec<f64> = (0..n).map(|i| b.iter().map(|(_, y)| y[i].abs()).fold(1.0, f64::max)).collect();
    a.iter()
        .zip(&b)
        .map(|((ta, ya), (tb, yb))| {
            assert!((ta - tb).abs() < 1e-9);
            (0..n).map(|i| (ya[i] - yb[i]).abs() / scale[i]).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn orders(model: &Model, dts: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let reference = with(model, IntegratorKind::Adaptive, None, 1e-13);
    // The reference's own error, estimated against one ten times looser, must be far
    // below the smallest RK4 error measured (1 %), or the orders would measure it.
    let coarser = with(model, IntegratorKind::Adaptive, None, 1e-12);
    let reference_error = row_error(&coarser, &reference, model.run.output_interval, model.run.t_start);
    let errors: Vec<f64> = dts
        .iter()
        .map(|&dt| {
            row_error(
                &with(model, IntegratorKind::Rk4, Some(dt), 1e-8),
                &reference,
                model.run.output_interval,
                model.run.t_start,
            )
        })
        .collect();
    let smallest = errors.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(reference_error < 0.01 * smallest, "reference error {reference_error:e} against {smallest:e}");
    let orders = errors.windows(2).zip(dts.windows(2)).map(|(e, h)| (e[0] / e[1]).ln() / (h[0] / h[1]).ln()).collect();
    (errors, orders)
}

// The sample (t_end 12 s: reefing with over-inflation, line stretch at the start, the
// line table's segments, disreef): measured errors 5.0e-5, 3.1e-6, 1.7e-7 at 8, 4, 2 ms,
// orders 4.00 and 4.18; the reference's error 3.5e-10. At 1 ms the order falls to 3.4
// (error 1.6e-8): the aerodynamic tables are multilinear, their kinks (not modes) leave
// an O(h²) term that shows once the O(h⁴) one has shrunk (docs/model.md 12).
#[test]
fn rk4_is_fourth_order_on_the_sample() {
    let (errors, orders) = orders(&sample(12.0), &[8e-3, 4e-3, 2e-3]);
    eprintln!("sample: rk4 errors {errors:?}, orders {orders:?}");
    assert!(orders.iter().all(|p| (3.7..=4.3).contains(p)), "{orders:?}");
}

// Measured errors 2.0e-5, 1.3e-6, 8.8e-8 at 4, 2, 1 ms, orders 3.92 and 3.89.
#[test]
fn rk4_is_fourth_order_on_a_snatch_from_slack() {
    let (errors, orders) = orders(&snatch(0.06), &[4e-3, 2e-3, 1e-3]);
    eprintln!("snatch: rk4 errors {errors:?}, orders {orders:?}");
    assert!(orders.iter().all(|p| (3.7..=4.3).contains(p)), "{orders:?}");
}

fn event_times(r: &RunResult, kind: &str) -> Vec<f64> {
    r.events.iter().filter(|e| e.kind == kind).map(|e| e.t).collect()
}

/// The step or tolerance `kind` runs these tests at: its line of [`INTEGRATORS`].
fn setting(kind: IntegratorKind) -> (Option<f64>, f64) {
    let &(_, dt, rtol, _) = INTEGRATORS.iter().find(|(k, ..)| *k == kind).expect("every kind has a line");
    (dt, rtol)
}

// The event row's state is the dense output at the located zero of δ, so T = CS·L̇T there
// holds to the root's tolerance on every integrator, whatever its own accuracy.
for_integrators!(the_dashpot_acts_from_the_first_instant_of_taut);
fn the_dashpot_acts_from_the_first_instant_of_taut(kind: IntegratorKind) {
    let (dt, rtol) = setting(kind);
    let r = with(&snatch(0.06), kind, dt, rtol);
    let te = event_times(&r, "line_stretch")[0];
    let col = |name| r.history.column(name).unwrap();
    let (t, tension, cs, rate) = (col("t"), col("tension"), col("damping_constant"), col("tether_rate"));
    let (ks, delta) = (col("spring_constant"), col("elongation"));
    let i = t.iter().position(|&x| x == te).expect("an event row");
    // The event row: δ = 0 to the location's tolerance, so T = CS·L̇T (with F_s(δ) of
    // order KS·(1e-12 s)·L̇T, far below 1e-9 of it); without the dashpot T would be 0.
    assert!(rate[i] > 1.0 && cs[i] > 0.0);
    assert!((tension[i] / (cs[i] * rate[i]) - 1.0).abs() < 1e-9, "{} vs {}", tension[i], cs[i] * rate[i]);
    // The next row, on the first segment: T = KS·δ + CS·L̇T to rounding (1e-9), and the
    // dashpot is a tenth or more of it, so its absence could not pass.
    let j = i + 1;
    let spring = ks[j] * delta[j];
    assert!((tension[j] - (spring + cs[j] * rate[j])).abs() < 1e-9 * tension[j], "row {j}");
    assert!(cs[j] * rate[j] > 0.1 * tension[j], "{} of {}", cs[j] * rate[j], tension[j]);
}

/// Each integrator with its setting and the bound its located event times must meet
/// against a tight adaptive run (a new integrator adds its line).
const INTEGRATORS: &[(IntegratorKind, Option<f64>, f64, f64)] = &[
    // rtol 1e-10: event times within 1e-9 s (measured 1.0e-10).
    (IntegratorKind::Adaptive, None, 1e-10, 1e-9),
    // dt 1e-4 s: states to ~1e-12, times within 1e-9 s (measured 9e-12).
    (IntegratorKind::Rk4, Some(1e-4), 1e-8, 1e-9),
    // DOP853 at rtol 1e-10: within 1e-9 s (measured 1.7e-11, 5.1e-11).
    (IntegratorKind::Dop853, None, 1e-10, 1e-9),
    // Radau IIA at rtol 1e-10, whose error estimate is of order 3 and its tolerance
    // RADAU5's rtol' = 0.1·rtol^(2/3): within 1e-8 s (measured 6.7e-10, 2.5e-9).
    (IntegratorKind::Implicit, None, 1e-10, 1e-8),
    // auto: stays on Dormand–Prince here (steps held by accuracy, not stability), so the
    // same times as adaptive (measured 1.0e-10, 9.1e-11).
    (IntegratorKind::Auto, None, 1e-10, 1e-9),
];

#[test]
fn located_slack_and_line_stretch_agree_between_integrators() {
    let model = snatch(0.06);
    let reference = with(&model, IntegratorKind::Adaptive, None, 1e-13);
    let (stretch, slack) = (event_times(&reference, "line_stretch"), event_times(&reference, "slack"));
    // Line stretch, slack, line stretch again: a case that has both.
    assert!(stretch.len() >= 2 && !slack.is_empty(), "{:?}", reference.events);
    for &(kind, dt, rtol, bound) in INTEGRATORS {
        let r = with(&model, kind, dt, rtol);
        for (name, times) in [("line_stretch", &stretch), ("slack", &slack)] {
            let got = event_times(&r, name);
            assert_eq!(got.len(), times.len(), "{kind:?}: {name}");
            let worst = got.iter().zip(times.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!("{kind:?}: {name} times within {worst:e} s");
            assert!(worst < bound, "{kind:?}: {name} off by {worst:e} s");
        }
    }
}

#[test]
fn the_peak_tension_is_found_inside_long_steps() {
    // RK4 at 2 ms takes about a twentieth of the tether's period per step, so the peak lies
    // anywhere in a step (also in its last quarter); the bracket by the tension's rate and
    // the golden section on the dense output find it. Reference: adaptive at 1e-13.
    let model = snatch(0.06);
    let reference = with(&model, IntegratorKind::Adaptive, None, 1e-13).summary;
    for (kind, dt, rtol, bound) in [
        (IntegratorKind::Rk4, Some(2e-3), 1e-8, 1e-5),
        (IntegratorKind::Adaptive, None, 1e-7, 1e-5),
        (IntegratorKind::Dop853, None, 1e-7, 1e-5),
        (IntegratorKind::Implicit, None, 1e-7, 1e-5),
        (IntegratorKind::Auto, None, 1e-7, 1e-5),
    ] {
        let s = with(&model, kind, dt, rtol).summary;
        let err = (s.peak_tension / reference.peak_tension - 1.0).abs();
        eprintln!("{kind:?}: peak {} N at {} s, error {err:e} ({} steps)", s.peak_tension, s.t_peak_tension, s.steps);
        // Measured 6.4e-7 (RK4: its state error at 2 ms), 3.5e-7 (adaptive and auto at rtol
        // 1e-7), 4.1e-7 (DOP853, 46 steps), 4.0e-7 (Radau); bound 1e-5.
        assert!(err < bound, "{kind:?}: {err:e}");
        assert!((s.t_peak_tension - reference.t_peak_tension).abs() < 1e-4);
    }
}

#[test]
fn a_peak_just_before_an_event_in_its_step_is_found() {
    // The floor is reached 10 µs after the first snatch's peak, inside the same 4 ms RK4
    // step: the tension falls into the event, so the part of the step before it is
    // searched (skipped as if still rising, the step would report its ends, below the
    // peak by about (ωδ)²/2, ω ≈ 80 rad/s). The floor changes nothing before it, so the
    // peak is the run's without the floor, found on the same step's dense output.
    let model = snatch(0.06);
    let free = with(&model, IntegratorKind::Rk4, Some(4e-3), 1e-8).summary;
    // The forebody's height 10 µs after the peak, from rows every µs (rows do not cut steps).
    let mut fine = model.clone();
    fine.run.output_interval = 1e-6;
    fine.run.t_end = free.t_peak_tension + 2e-5;
    let r = with(&fine, IntegratorKind::Rk4, Some(4e-3), 1e-8);
    let (t, z) = (r.history.column("t").unwrap(), r.history.column("z").unwrap());
    let i = t.iter().position(|&x| x >= free.t_peak_tension + 1e-5).unwrap();
    let mut floored = model.clone();
    floored.run.min_altitude = z[i];
    let s = with(&floored, IntegratorKind::Rk4, Some(4e-3), 1e-8).summary;
    assert_eq!(s.end_reason.as_str(), "altitude");
    assert!(s.t_end > s.t_peak_tension && s.t_end - s.t_peak_tension < 2e-5, "{} {}", s.t_end, s.t_peak_tension);
    let err = (s.peak_tension / free.peak_tension - 1.0).abs();
    eprintln!(
        "peak {} N at {} s, floor at {} s: {err:e} from the run without it",
        s.peak_tension, s.t_peak_tension, s.t_end
    );
    // Two golden sections on one step's dense output, to 1e-7 of the step (over the step
    // and over its part before the floor): measured 1.5e-12 apart; bound 1e-10 (the run
    // that skips this search fails it).
    assert!(err < 1e-10, "{err:e}");
}

#[test]
fn the_peak_is_never_after_the_run_ends() {
    // The floor is reached while the tension still rises after line stretch (at 0.05 s):
    // the peak is the tension at the end, not one read past it on the step's dense output.
    let mut model = snatch(0.06);
    model.run.min_altitude = 10_000.0 - 50.0 * 0.06;
    let r = with(&model, IntegratorKind::Rk4, Some(4e-3), 1e-8);
    assert_eq!(r.summary.end_reason.as_str(), "altitude");
    let tension = r.history.column("tension").unwrap();
    let last = *tension.last().unwrap();
    assert!(r.summary.t_peak_tension <= r.summary.t_end, "{} after {}", r.summary.t_peak_tension, r.summary.t_end);
    // The rows' largest tension is the last one; the peak equals it to rounding.
    assert!(tension.iter().all(|&x| x <= last));
    assert!((r.summary.peak_tension / last - 1.0).abs() < 1e-12, "{} vs {last}", r.summary.peak_tension);
}

// The start is decided from the input before any step, so on every integrator alike.
for_integrators!(a_start_at_line_stretch_is_decided_by_the_input);
fn a_start_at_line_stretch_is_decided_by_the_input(kind: IntegratorKind) {
    let (dt, rtol) = setting(kind);
    // DLTO = 0: line stretch at the start exactly when the tether is being stretched, the
    // same whichever way the initial distance rounds (the forebody moved by odd amounts).
    for (speed, stretched) in [(40.0, true), (60.0, false)] {
        for x in [0.0, 0.1, 1.0 / 3.0, 12345.678] {
            let mut c = base();
            set(&mut c, "decelerator.initial.speed", json!(speed));
            set(&mut c, "tether.initial_elongation", json!(0.0));
            set(&mut c, "tether.damping_ratio", json!(0.06));
            set(&mut c, "forebody.initial.position", json!([x, -x, 10000.0 + x]));
            set(&mut c, "run.t_end", json!(0.01));
            let r = with(&compile(&c), kind, dt, rtol);
            let at_start = r.events.iter().any(|e| e.kind == "line_stretch" && e.t == 0.0);
            assert_eq!(at_start, stretched, "speed {speed}, x {x}: {:?}", r.events);
            // Taut from the start: the first row carries the dashpot's CS·L̇T.
            let t0 = r.history.column("tension").unwrap()[0];
            assert_eq!(t0 > 0.0, stretched, "speed {speed}, x {x}: T(0) = {t0}");
        }
    }
}
