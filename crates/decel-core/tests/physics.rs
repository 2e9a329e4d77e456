//! Physics verification: conservation laws, analytic solutions, convergence order.
//! Each test states the tolerance it needs and why.

#[macro_use]
mod common;

use common::*;
use decel_core::case::IntegratorKind;
use decel_core::dynamics::{angular_momentum, linear_momentum, mechanical_energy};
use decel_core::frames::{dcm_from_euler, Mat3, Vec3};
use decel_core::model::Model;
use decel_core::simulate::{simulate, simulate_with, Options, RunResult};
use serde_json::json;

fn run_states(model: &Model) -> RunResult {
    let r = simulate_with(model, &Options { record_states: true, ..Default::default() });
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    r
}

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.history.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// Relative drift of a scalar over the rows.
fn drift(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    let v0 = v[0];
    v.iter().map(|x| ((x - v0) / v0).abs()).fold(0.0, f64::max)
}

fn forebody_rotation(m: &Model, r: &RunResult) -> (Vec<f64>, Vec<Vec3>) {
    let j = m.forebody.inertia;
    let (psi, theta, phi) = (col(r, "psi"), col(r, "theta"), col(r, "phi"));
    let (p, q, rr) = (col(r, "p"), col(r, "q"), col(r, "r"));
    (0..psi.len())
        .map(|i| {
            let c: Mat3 = dcm_from_euler(psi[i], theta[i], phi[i]);
            let w = Vec3::new(p[i], q[i], rr[i]);
            (0.5 * w.dot(&(j * w)), c.transpose() * (j * w))
        })
        .unzip()
}

for_integrators!(torque_free_forebody_conserves_energy_and_angular_momentum);
fn torque_free_forebody_conserves_energy_and_angular_momentum(kind: IntegratorKind) {
    // RK4's step (the run is otherwise at rtol 1e-12): see the figures below.
    let rk4_dt = 1e-2;
    let m = with_integrator(&torque_free([20.0, 30.0, 10.0], 100.0), kind, rk4_dt);
    let r = run_states(&m);
    assert_eq!(r.summary.t_end, 100.0);
    let (energy, h) = forebody_rotation(&m, &r);
    let h0 = h[0].norm();
    let h_drift = h.iter().map(|x| (x - h[0]).norm() / h0).fold(0.0, f64::max);
    let e_drift = drift(energy.into_iter());
    eprintln!("torque-free 100 s: energy drift {e_drift:.2e}, angular momentum drift {h_drift:.2e}");
    // Measured (energy, angular momentum) over 100 s at rtol 1e-12: Dormand–Prince (and
    // auto, which stays on it) 8.7e-14, 4.9e-13: the local errors, each below the
    // tolerance, add up without growing. DOP853 6.3e-13, 9.6e-12: its global error runs
    // about ten times its rtol on this case (as in tests/integrators.rs). Radau IIA
    // 1.6e-10, 6.3e-10, within its transformed tolerance 0.1·rtol^(2/3) = 1e-9. RK4 at
    // dt = 10 ms (ω·dt ≈ 0.0065) 1.2e-13, 1.1e-12. Each bound is about 10–20 times the
    // kind's worse figure (room for another platform's rounding) and at most 1e-8, a
    // hundred-millionth of what a missing gyroscopic term ω × Jω or a wrong inertia sign
    // gives (order 1).
    let bound = Bounds { adaptive: 1e-11, dop853: 1e-10, implicit: 1e-8, rk4: 1e-11 }.of(kind, &r.summary);
    assert!(e_drift < bound, "energy drift {e_drift:e}");
    assert!(h_drift < bound, "angular momentum drift {h_drift:e}");
}

#[test]
fn a_quaternions_norm_changes_nothing_physical() {
    // Why the run lets the norm drift to 1e-7 before it renormalises (and restarts): the
    // derivative reads q/|q|. Scaling both quaternions by 1 + 1e-3 leaves every
    // acceleration and angular acceleration as it was (to rounding: 1e-12 of their size)
    // and scales q̇ by the same factor.
    let model = torque_free([20.0, 30.0, 10.0], 1.0);
    let y = decel_core::simulate::initial_state(&model);
    let disc = decel_core::simulate::initial_modes(&model).expect("starts");
    let (mut dy, mut dy_scaled) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    decel_core::dynamics::derivative(&model, &disc, 0.0, &y, &mut dy).expect("in range");
    let mut scaled = y.clone();
    let s = 1.0 + 1e-3;
    for body in 0..y.len() / decel_core::state::BODY_LEN {
        let o = body * decel_core::state::BODY_LEN + decel_core::state::QUATERNION;
        scaled[o..o + 4].iter_mut().for_each(|q| *q *= s);
    }
    decel_core::dynamics::derivative(&model, &disc, 0.0, &scaled, &mut dy_scaled).expect("in range");
    let size = dy.iter().fold(1.0, |m: f64, v| m.max(v.abs()));
    for (i, (a, b)) in dy.iter().zip(&dy_scaled).enumerate() {
        let q = (i % decel_core::state::BODY_LEN).wrapping_sub(decel_core::state::QUATERNION) < 4;
        let expected = if q { s * a } else { *a };
        assert!((b - expected).abs() <= 1e-12 * size, "component {i}: {b} against {expected}");
    }
    // And a tumbling run renormalises only past 1e-7 (the warning's threshold is 1e-6).
    let r = simulate(&torque_free([20.0, 30.0, 10.0], 20.0));
    assert!(r.summary.quaternion_norm_drift < 1e-6, "{}", r.summary.quaternion_norm_drift);
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
}

for_integrators!(spin_about_the_intermediate_axis_is_unstable);
fn spin_about_the_intermediate_axis_is_unstable(kind: IntegratorKind) {
    // RK4: 10 ms turns the 60°/s spin by 0.01 rad a step, its error far below the tumble
    // (order 1) and the 1e-3 wander this checks.
    let rk4_dt = 1e-2;
    // Spin about the middle principal axis (yy) with a small perturbation tumbles: q
    // reverses. About the largest axis (zz) the spin stays within a few per cent.
    let r = simulate(&with_integrator(&torque_free([0.1, 60.0, 0.1], 60.0), kind, rk4_dt));
    let q = col(&r, "q");
    let q0 = q[0];
    assert!(q.iter().any(|&x| x < -0.9 * q0), "no flip: min q = {}", q.iter().cloned().fold(f64::INFINITY, f64::min));
    let r = simulate(&with_integrator(&torque_free([0.1, 0.1, 60.0], 60.0), kind, rk4_dt));
    let rr = col(&r, "r");
    // A stable spin: the perturbation stays of its own order (0.1/60 of the spin).
    assert!(rr.iter().all(|&x| (x / rr[0] - 1.0).abs() < 1e-3), "the spin about the major axis wandered");
}

for_integrators!(two_bodies_conserve_momentum_and_energy_over_snatch_cycles);
fn two_bodies_conserve_momentum_and_energy_over_snatch_cycles(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 2e-4;
    let m = with_integrator(&bouncing(false), kind, rk4_dt);
    let r = run_states(&m);
    let stretches = r.events.iter().filter(|e| e.kind == "line_stretch").count();
    let slacks = r.events.iter().filter(|e| e.kind == "slack").count();
    assert!(stretches >= 5 && slacks >= 5, "only {stretches} line stretches and {slacks} slacks");
    assert!(r.summary.energy_drift.is_some(), "the model should be recognised as conservative");
    let states = &r.history.states;
    let disc = &r.history.discrete;
    let t = col(&r, "t");
    let p: Vec<Vec3> = states.iter().zip(disc).map(|(y, d)| linear_momentum(&m, d, y)).collect();
    let h: Vec<Vec3> = states.iter().zip(disc).zip(t).map(|((y, d), t)| angular_momentum(&m, d, *t, y)).collect();
    let e: Vec<f64> = states.iter().zip(disc).zip(t).map(|((y, d), t)| mechanical_energy(&m, d, *t, y)).collect();
    let rel = |v: &[Vec3]| v.iter().map(|x| (x - v[0]).norm() / v[0].norm()).fold(0.0, f64::max);
    eprintln!(
        "{stretches} snatch cycles: momentum drift {:.2e}, angular momentum {:.2e}, energy {:.2e}",
        rel(&p),
        rel(&h),
        drift(e.iter().copied())
    );
    // Each located line stretch restarts the integrator on the kink, so the error stays at
    // the tolerance's level (rtol 1e-12). Measured (momentum, angular momentum, energy):
    // Dormand–Prince (auto stays on it) 3.0e-14, 1.2e-11, 5.4e-14; DOP853 2.0e-13,
    // 9.9e-11, 2.6e-13; RK4 at dt = 0.2 ms (ω·dt ≈ 0.012 on the tether's 62 rad/s)
    // 1.5e-14, 1.6e-12, 2.9e-12 (its energy error is its O(dt⁴) dissipation); Radau IIA
    // 2.9e-11, 1.2e-8, 3.9e-11 (its tolerance 0.1·rtol^(2/3) = 1e-9; the momentum, a linear
    // invariant every Runge–Kutta method keeps, drifts by what the simplified Newton
    // iteration leaves with a finite-difference Jacobian). The angular momentum is about
    // the origin, 10 km away: |R × p| is large beside its change, so a position error of
    // 1e-12 relative shows as 1e-11. Bounds 3–30 times the kind's figures: a force acting
    // on one body only (momentum), a torque about the wrong point (angular momentum) or a
    // tether energy off by the damping (energy) are orders larger than the loosest.
    let (bp, bh, be) = (
        Bounds { adaptive: 1e-12, dop853: 1e-12, implicit: 3e-10, rk4: 1e-12 },
        Bounds { adaptive: 1e-10, dop853: 1e-9, implicit: 1e-7, rk4: 1e-10 },
        Bounds { adaptive: 1e-12, dop853: 3e-12, implicit: 3e-10, rk4: 3e-11 },
    );
    let (bp, bh, be) = (bp.of(kind, &r.summary), bh.of(kind, &r.summary), be.of(kind, &r.summary));
    assert!(rel(&p) < bp, "linear momentum drift {:e}", rel(&p));
    assert!(rel(&h) < bh, "angular momentum drift {:e}", rel(&h));
    assert!(drift(e.iter().copied()) < be, "energy drift {:e}", drift(e.iter().copied()));
    // The run's own health figure agrees.
    assert!(r.summary.energy_drift.unwrap() < be);
}

for_integrators!(tension_is_the_clamped_spring_and_dashpot);
fn tension_is_the_clamped_spring_and_dashpot(kind: IntegratorKind) {
    // The law is checked on each row's own δ and L̇T, so it holds on any kind's solution; RK4
    // at 0.5 ms (a 200th of the tether's 0.1 s period) keeps the rows' branches as the others.
    let rk4_dt = 5e-4;
    // Heavy damping makes the dashpot try to push on every rebound. On these linear lines
    // and tether (constant canopy, so constant σ) the law is, by hand,
    // T = max(0, k·δ + CS·L̇T) for δ ≥ 0 and 0 when slack, with k the series stiffness and
    // CS = 2·ζ·√(k·m_r), m_r = 1000·10/1010 kg (no added mass).
    let mut c = base();
    set(&mut c, "tether.damping_ratio", json!(0.8));
    set(&mut c, "tether.initial_elongation", json!(-0.3));
    set(&mut c, "decelerator.initial.speed", json!(40.0));
    set(&mut c, "run.t_end", json!(3.0));
    set(&mut c, "run.output_interval", json!(0.001));
    let k = base_stiffness(&c);
    let cs = 2.0 * 0.8 * (k * 1000.0 * 10.0 / 1010.0).sqrt();
    let r = simulate(&with_integrator(&compile(&c), kind, rk4_dt));
    let (tension, delta, rate) = (col(&r, "tension"), col(&r, "elongation"), col(&r, "tether_rate"));
    let t_max = tension.iter().cloned().fold(0.0, f64::max);
    let (mut clamped, mut slack, mut pulling) = (0, 0, 0);
    for i in 0..tension.len() {
        let unclamped = k * delta[i] + cs * rate[i];
        // Shorter than its length it never pulls; at line stretch (δ = 0) the dashpot does.
        let expect = if delta[i] >= 0.0 { unclamped.max(0.0) } else { 0.0 };
        // The same arithmetic from the row's own δ and L̇T: rounding, 1e-12 of the peak.
        assert!((tension[i] - expect).abs() <= 1e-12 * t_max, "row {i}: T = {} vs {expect}", tension[i]);
        assert!(tension[i] >= 0.0);
        match (delta[i] >= 0.0, unclamped < 0.0) {
            (true, true) => clamped += 1,
            (false, _) => slack += 1,
            (true, false) => pulling += 1,
        }
    }
    // The clamp is exercised (taut, the dashpot pushing harder than the spring pulls), and
    // so are the slack and pulling branches: the check above covers all three.
    eprintln!("tension rows: {pulling} pulling, {clamped} clamped while taut, {slack} slack");
    assert!(clamped > 0 && slack > 0 && pulling > 0, "{pulling} pulling, {clamped} clamped, {slack} slack");
}

for_integrators!(snatch_load_matches_the_two_mass_spring);
fn snatch_load_matches_the_two_mass_spring(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 1e-5;
    // A slack start with a linear tether: at line stretch the bodies separate at
    // v_rel = 10 m/s; an undamped spring then peaks at T = v_rel·√(k·m_r).
    let mut c = base();
    set(&mut c, "decelerator.initial.speed", json!(40.0));
    set(&mut c, "tether.initial_elongation", json!(-0.5));
    set(&mut c, "run.t_end", json!(0.3));
    set(&mut c, "run.rtol", json!(1e-12));
    set(&mut c, "run.atol", json!(1e-12));
    let k = base_stiffness(&c);
    let mut m = compile(&c);
    m.gravity = false; // keeps v_rel exactly 10 m/s up to line stretch
    let r = simulate(&with_integrator(&m, kind, rk4_dt));
    let (m1, m2) = (1000.0, 10.0);
    let mr = m1 * m2 / (m1 + m2);
    let expect = 10.0 * (k * mr).sqrt();
    let got = r.summary.peak_tension;
    eprintln!("snatch: peak {got:.3} N, two-mass spring {expect:.3} N, error {:.2e}", got / expect - 1.0);
    // Measured at rtol 1e-12 (the peak located on the dense output): Dormand–Prince (auto
    // stays on it) 9e-12, DOP853 9.0e-12, RK4 at dt = 10 µs 7e-11. 1e-9 leaves 20–100 times
    // those and is 6.6 million times finer than a missing cos²σ in the lines' axial
    // stiffness (0.66 % here). Radau IIA 2.0e-8: its dense output is the collocation
    // polynomial, of the stage order 3 (error O(h⁴) within a step, not the O(h⁶) of its
    // step ends), at its tolerance 0.1·rtol^(2/3) = 1e-9; 2e-7 is ten times that and still
    // 30,000 times finer than the missing cos²σ. (At rtol 1e-10 Dormand–Prince was 1.2e-8
    // before the modes landed, 1.2e-5 after: noted for the integrator's owners.)
    let bound = Bounds { adaptive: 1e-9, dop853: 1e-9, implicit: 2e-7, rk4: 1e-9 }.of(kind, &r.summary);
    assert!((got / expect - 1.0).abs() < bound, "peak {got} N vs {expect} N");
    assert!(r.events.iter().any(|e| e.kind == "line_stretch"));
}

/// The undamped two-mass peak on a piecewise-linear load–elongation curve given by its
/// breakpoints (P, δ) from (0, 0), extended past the last: ½·m_r·v² = ∫F dδ at the peak.
/// On a segment F = P0 + k(δ − δ0), so the energy reaches E where F = √(P0² + 2k(E − e0)).
fn peak_on_curve(points: &[(f64, f64)], energy: f64) -> f64 {
    let mut e0 = 0.0;
    for (i, w) in points.windows(2).enumerate() {
        let ((p0, d0), (p1, d1)) = (w[0], w[1]);
        let k = (p1 - p0) / (d1 - d0);
        let e1 = e0 + 0.5 * (p0 + p1) * (d1 - d0);
        if e1 >= energy || i == points.len() - 2 {
            return (p0 * p0 + 2.0 * k * (energy - e0)).sqrt();
        }
        e0 = e1;
    }
    unreachable!("at least two points")
}

for_integrators!(snatch_load_follows_the_scaled_load_axis_of_the_line_table);
fn snatch_load_follows_the_scaled_load_axis_of_the_line_table(kind: IntegratorKind) {
    // RK4's step as in the two-mass snatch (the same tether, stiffer knee).
    let rk4_dt = 1e-5;
    // The slack-start snatch of `snatch_load_matches_the_two_mass_spring`, with lines of
    // AERATO = 0.9 on a stiffening table (300 N at 0.3 %, 2000 N at 1 %, per line). model.md 8:
    // a line carries AERATO·P_table(ε), so εL(P_line) = ε_table(P_line/AERATO): the knee sits
    // at 0.9·300 N per line. Dividing the strain by AERATO instead keeps the knee at 300 N.
    let (ns, ls, aerato) = (10.0, 6.0, 0.9);
    let (table_p, table_e) = ([0.0, 300.0, 2000.0], [0.0, 0.003, 0.01]);
    let mut c = base();
    set(&mut c, "suspension_lines.load", json!(table_p));
    set(&mut c, "suspension_lines.strain", json!(table_e));
    set(&mut c, "suspension_lines.stiffness_ratio", json!(aerato));
    set(&mut c, "decelerator.initial.speed", json!(40.0));
    set(&mut c, "tether.initial_elongation", json!(-0.5));
    set(&mut c, "run.t_end", json!(0.3));
    set(&mut c, "run.rtol", json!(1e-12));
    set(&mut c, "run.atol", json!(1e-12));
    let mut m = compile(&c);
    m.gravity = false;
    let got = simulate(&with_integrator(&m, kind, rk4_dt)).summary.peak_tension;
    // The curve by hand: Dp = 0.7·4 m, sin σ = Dp/(2 LS); the tether linear, EA = 1e6 N over
    // 20 m; a total load P puts P/(NS cos σ) on each line.
    let cos_s = (1.0 - (2.8f64 / (2.0 * ls)).powi(2)).sqrt();
    let tether = |p: f64| 20.0 * p / 1e6;
    // The breakpoints of δ(P) at the table's knee: P = AERATO·NS·cos σ·300 N (model.md) or
    // NS·cos σ·300 N (strain divided), and the table's last point likewise.
    let model_md: Vec<(f64, f64)> = (0..3)
        .map(|i| {
            let p = aerato * ns * cos_s * table_p[i];
            (p, ls * table_e[i] / cos_s + tether(p))
        })
        .collect();
    let strain_divided: Vec<(f64, f64)> = (0..3)
        .map(|i| {
            let p = ns * cos_s * table_p[i];
            (p, ls * table_e[i] / (aerato * cos_s) + tether(p))
        })
        .collect();
    let energy = 0.5 * (1000.0 * 10.0 / 1010.0) * 10.0f64.powi(2);
    let (expect, other) = (peak_on_curve(&model_md, energy), peak_on_curve(&strain_divided, energy));
    eprintln!(
        "AERATO snatch: peak {got:.4} N, model.md law {expect:.4} N (error {:.2e}), strain divided {other:.4} N ({:+.3} %)",
        got / expect - 1.0,
        100.0 * (other / expect - 1.0)
    );
    // The two laws differ by 0.35 % here; the run matches the hand-built curve to 1e-6
    // (measured 3e-9: the peak located on the dense output at rtol 1e-12), 3500 times finer.
    assert!((other / expect - 1.0).abs() > 3e-3);
    assert!((got / expect - 1.0).abs() < 1e-6, "peak {got} N vs {expect} N");
}

#[test]
fn a_one_point_roll_grid_means_no_roll_dependence() {
    // model.md 6: one point means no dependence, so no mirror: CY, Cl, Cn keep their sign
    // on both sides of φ = 0 (a mirror would flip them, a jump of twice their value).
    let mut c = base();
    set(&mut c, "forebody.aero.axisymmetric", json!(false));
    set(&mut c, "forebody.aero.roll", json!([0.0]));
    for (name, v) in [("CY", 0.3), ("Cl", 0.02), ("Cn", -0.05)] {
        set(&mut c, &format!("forebody.aero.{name}"), json!([[[v]]]));
    }
    let m = compile(&c);
    for roll in [1e-9, 0.5, 3.0] {
        let (a, b) = (m.forebody.aero.coefficients(0.3, 0.2, roll), m.forebody.aero.coefficients(0.3, 0.2, -roll));
        assert_eq!((a.cy, a.cl, a.cn_yaw), (0.3, 0.02, -0.05));
        assert_eq!((b.cy, b.cl, b.cn_yaw), (0.3, 0.02, -0.05), "at roll {}", -roll);
    }
    // Two points from 0 are a mirror: the sign flips for negative roll.
    set(&mut c, "forebody.aero.roll", json!([0.0, 180.0]));
    for (name, v) in [("CY", 0.3), ("Cl", 0.02), ("Cn", -0.05)] {
        set(&mut c, &format!("forebody.aero.{name}"), json!([[[v], [v]]]));
    }
    for name in ["CA", "CN", "Cm"] {
        set(&mut c, &format!("forebody.aero.{name}"), json!([[[0.0], [0.0]]]));
    }
    let m = compile(&c);
    assert_eq!(m.forebody.aero.coefficients(0.3, 0.2, -0.5).cy, -0.3);
}

for_integrators!(decelerator_reaches_its_terminal_speed);
fn decelerator_reaches_its_terminal_speed(kind: IntegratorKind) {
    // RK4: 2 ms is a 140th of the taut tether's 0.27 s period; the bound is the physics' lag,
    // which no kind's integration error approaches (all measure 1.47e-4).
    let rk4_dt = 2e-3;
    // A light payload (1 kg, no drag) under a 10 kg canopy of CD·S = 4 m², falling from
    // 3 km: the system settles at √(2W/(ρ·CD·S)) with W the total weight at its altitude.
    let c = canopy_and_payload(20.0, 60.0, 0.1);
    let m = with_integrator(&compile(&c), kind, rk4_dt);
    let r = simulate(&m);
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    let n = col(&r, "t").len() - 1;
    let z = col(&r, "zp")[n];
    let v = col(&r, "vzp")[n].abs();
    let air = decel_core::atmosphere::us1962(z).unwrap();
    let w = 11.0 * decel_core::atmosphere::gravity(z);
    let vt = (2.0 * w / (air.density * 4.0)).sqrt();
    eprintln!("terminal: {v:.5} m/s vs {vt:.5} m/s at {z:.0} m, error {:.2e}", v / vt - 1.0);
    // The terminal speed falls as the density grows on the way down; the system lags it by
    // its response time v/g, that is by v²/(2gH) ≈ 3.6e-4 of it at 7.5 m/s (H ≈ 8 km), an
    // upper bound (the response is damped). Measured 1.5e-4; 5e-4 allows the lag, and a
    // weight or density off by 0.1 % (5e-4 in speed) fails.
    assert!((v / vt - 1.0).abs() < 5e-4, "speed {v} vs terminal {vt}");
}

fn final_error(r: &RunResult, reference: &RunResult) -> f64 {
    ["x", "z", "zp", "xp", "vzp", "theta", "q", "r"]
        .iter()
        .map(|name| {
            let (a, b) = (col(r, name).last().unwrap(), col(reference, name).last().unwrap());
            (a - b).abs() / (1.0 + b.abs())
        })
        .fold(0.0, f64::max)
}

/// RK4 only: its order. The adaptive kinds' error follows their tolerance (the test below).
#[test]
fn rk4_error_falls_as_dt_to_the_fourth() {
    let reference = smooth("adaptive", 1e-3, 1e-13);
    let errors: Vec<f64> =
        [4e-3, 2e-3, 1e-3].iter().map(|&dt| final_error(&smooth("rk4", dt, 1e-8), &reference)).collect();
    eprintln!("rk4 errors at dt 4, 2, 1 ms: {errors:?}");
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        eprintln!("rk4 observed order {order:.3}");
        // Halving dt divides the error by 16; the band 3.7–4.3 allows the O(dt) correction
        // at these steps and the reference's own error (1e-13, far below).
        assert!((3.7..4.3).contains(&order), "observed order {order} from errors {errors:?}");
    }
}

// Every kind with a tolerance (RK4 has a step, not a tolerance: its order is the test above).
for_integrators!(adaptive_error_follows_its_tolerance: adaptive, dop853, implicit, auto);
fn adaptive_error_follows_its_tolerance(kind: IntegratorKind) {
    let name = serde_json::to_value(kind).unwrap();
    let name = name.as_str().unwrap();
    let reference = smooth("adaptive", 1e-3, 1e-13);
    let tols = [1e-5, 1e-7, 1e-9];
    let errors: Vec<f64> = tols.iter().map(|&tol| final_error(&smooth(name, 1.0, tol), &reference)).collect();
    eprintln!("{name} errors at rtol 1e-5, 1e-7, 1e-9: {errors:?}");
    for (w, e) in tols.windows(2).zip(errors.windows(2)) {
        // Tightening the tolerance 100 times shrinks the error about 100 times (tolerance
        // proportionality); measured Dormand–Prince (and auto, on it throughout) 18 and 74,
        // DOP853 65 and 39, Radau IIA 31 and 70 (its working tolerance 0.1·rtol^(2/3) falls
        // only 21.5 times, its error a little faster). A band of 10 to 300 holds all and
        // fails an error that does not follow the tolerance (a fixed step, a floor).
        let gain = e[0] / e[1];
        assert!((10.0..300.0).contains(&gain), "tol {w:?}: errors {e:?}");
    }
    for (tol, e) in tols.iter().zip(&errors) {
        // The global error is the local errors (each under the tolerance) carried along:
        // measured 2.0, 11 and 16 times rtol (Dormand–Prince), 0.53, 0.38, 1.6 (DOP853),
        // 6.5, 21, 30 (Radau IIA, which works to 0.1·rtol^(2/3): 1.4, 1.0, 0.30 times that).
        // 30 times rtol is twice Dormand–Prince's worst; Radau is held to 3 times its
        // working tolerance, twice its worst.
        let bound = match kind {
            IntegratorKind::Implicit => 3.0 * working_tolerance(kind, *tol),
            _ => 30.0 * tol,
        };
        assert!(*e < bound, "error {e} at tolerance {tol}");
    }
}

for_integrators!(tumbling_through_vertical_is_smooth);
fn tumbling_through_vertical_is_smooth(kind: IntegratorKind) {
    // RK4: 1 ms turns the body by 7e-4 rad a step, an attitude error of order 1e-13 by
    // the end; Radau at rtol 1e-8 works to 4.6e-7 per step, the attitude here is smooth enough
    // that all kinds meet 1e-7.
    let rk4_dt = 1e-3;
    // A symmetric forebody pitching at a constant rate through θ = 90°: with ω along Yb
    // it rotates about a fixed axis at the rate q, whatever the Euler angles do there.
    let mut c = base();
    set(&mut c, "forebody.initial.euler", json!([30.0, 60.0, 0.0]));
    set(&mut c, "forebody.initial.body_rates", json!([0.0, -40.0, 0.0]));
    set(&mut c, "tether.initial_elongation", json!(-10.0));
    set(&mut c, "run.t_end", json!(2.0));
    set(&mut c, "run.output_interval", json!(0.01));
    let mut m = compile(&c);
    m.gravity = false;
    let r = simulate(&with_integrator(&m, kind, rk4_dt));
    let (t, theta, q) = (col(&r, "t"), col(&r, "theta"), col(&r, "q"));
    // Passes the vertical: θ rises to 90° and comes back down.
    assert!(theta.iter().cloned().fold(f64::NEG_INFINITY, f64::max) > 89.0f64.to_radians());
    assert!(*theta.last().unwrap() < 60.0f64.to_radians());
    // The body rate stays constant (continuous, torque-free about a principal axis): 1e-9.
    assert!(q.iter().all(|&x| (x - q[0]).abs() < 1e-9), "q varied");
    // The attitude from the output Euler angles is the analytic rotation at every row:
    // C(t) = R2(q t)·C(0) for a rotation about Yb at rate q (1e-7, the integration error).
    let c0 = dcm_from_euler(30f64.to_radians(), 60f64.to_radians(), 0.0);
    let (psi, phi) = (col(&r, "psi"), col(&r, "phi"));
    for i in 0..t.len() {
        let analytic = decel_core::frames::r2(q[0] * t[i]) * c0;
        let got = dcm_from_euler(psi[i], theta[i], phi[i]);
        assert!(
            (got - analytic).abs().max() < 1e-7,
            "t = {}: attitude off by {:e}",
            t[i],
            (got - analytic).abs().max()
        );
    }
}

for_integrators!(a_statically_stable_body_turns_into_the_wind);
fn a_statically_stable_body_turns_into_the_wind(kind: IntegratorKind) {
    // RK4: 2 ms, a small part of the weathercock period (about 1 s): a qualitative check.
    let rk4_dt = 2e-3;
    // Cm = −2 sin α (Cmα < 0) with pitch damping: released at α = 30°, the nose turns
    // toward the relative wind, and α decays.
    let mut c = base();
    let alpha = json!([0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0]);
    let cm: Vec<f64> =
        [0.0f64, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0].iter().map(|a| -2.0 * a.to_radians().sin()).collect();
    let cn: Vec<f64> =
        [0.0f64, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0].iter().map(|a| 2.0 * a.to_radians().sin()).collect();
    set(
        &mut c,
        "forebody.aero",
        json!({
            "roll": [0.0], "alpha_force": alpha, "alpha_moment": alpha, "mach": [0.0], "axisymmetric": true,
            "CA": [[[0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]]], "CN": [[cn]], "Cm": [[cm]],
            "damping": {"Cmq": -20.0, "Cnr": -20.0}
        }),
    );
    set(&mut c, "forebody.initial.euler", json!([0.0, -60.0, 0.0]));
    set(&mut c, "forebody.initial.speed", json!(100.0));
    // The drag-free decelerator falls away from the braked forebody: a long tether keeps
    // it slack for the whole run.
    set(&mut c, "tether.unstretched_length", json!(1000.0));
    set(&mut c, "tether.initial_elongation", json!(-995.0));
    set(&mut c, "run.t_end", json!(20.0));
    let r = simulate(&with_integrator(&compile(&c), kind, rk4_dt));
    let a = col(&r, "alpha");
    assert!((a[0] - 30f64.to_radians()).abs() < 1e-9);
    // The pitching moment restores: α falls first, then stays well below its start.
    assert!(a[20] < a[0]);
    let late = &a[a.len() * 3 / 4..];
    let late_max = late.iter().cloned().fold(0.0, f64::max);
    assert!(late_max < 0.5 * a[0], "α late in the run {late_max} vs {}", a[0]);
}

for_integrators!(a_canopy_drifts_with_the_wind);
fn a_canopy_drifts_with_the_wind(kind: IntegratorKind) {
    // RK4: 5 ms, a 50th of the tether's period; the checks are physics (1 %), far above
    // any kind's error.
    let rk4_dt = 5e-3;
    // The terminal-speed system in a steady 10 m/s wind along Y, the payload now with a
    // little drag of its own (a sphere-like CD = 1 on 0.05 m², which damps its pendulum
    // swing): aerodynamics see the air-relative velocity, so the system ends up moving with
    // the wind horizontally and descending at its still-air terminal speed.
    let mut c = canopy_and_payload(8.0, 120.0, 0.5);
    set(&mut c, "forebody.reference_area", json!(0.05));
    set(
        &mut c,
        "forebody.aero",
        json!({"roll": [0.0], "alpha_force": [0.0, 90.0, 180.0], "alpha_moment": [0.0],
        "mach": [0.0], "axisymmetric": true, "CA": [[[1.0, 0.0, -1.0]]], "CN": [[[0.0, 1.0, 0.0]]], "Cm": [[[0.0]]],
        "damping": {"Cmq": -5.0, "Cnr": -5.0}}),
    );
    c["wind"] = json!({"altitude": [0.0, 5000.0], "velocity": [[0.0, 10.0, 0.0], [0.0, 10.0, 0.0]]});
    let r = simulate(&with_integrator(&compile(&c), kind, rk4_dt));
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    // At the start both bodies fall at 8 m/s in a 10 m/s wind: their dynamic pressures are
    // ½ρ(8² + 10²) (the air-relative speed), to rounding.
    let q0 = |z: f64| 0.5 * decel_core::atmosphere::us1962(z).unwrap().density * (64.0 + 100.0);
    assert!((col(&r, "qbar")[0] / q0(col(&r, "z")[0]) - 1.0).abs() < 1e-12);
    assert!((col(&r, "qbarp")[0] / q0(col(&r, "zp")[0]) - 1.0).abs() < 1e-12);
    assert_eq!(col(&r, "vyp")[0], 0.0);
    // The system is carried along: over the last minute its mean crossrange speed is the
    // wind's to 1 %. (The canopy keeps a swing of a few degrees in the wind, a limit cycle of
    // this CN, Cm pair; the mean is what the wind fixes.)
    let t = col(&r, "t");
    let late: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 60.0).collect();
    for name in ["vyp", "vy"] {
        let mean = late.iter().map(|&i| col(&r, name)[i]).sum::<f64>() / late.len() as f64;
        assert!((mean / 10.0 - 1.0).abs() < 1e-2, "mean {name} = {mean}");
    }
}

/// RK4 only: `auto_step` is the step RK4 takes; for the adaptive kinds it only caps theirs.
#[test]
fn the_automatic_step_is_a_twentieth_of_the_tether_period() {
    // Linear lines and tether: k_max is the series stiffness with straight lines,
    // NS·EA/LS in series with EA_t/LTO; the period 2π√(m_r/k) with the real masses.
    let c = base();
    let m = compile(&c);
    let k = 1.0 / (6.0 / (10.0 * 1e5) + 20.0 / 1e6);
    let mr: f64 = 1000.0 * 10.0 / 1010.0;
    let expect = std::f64::consts::TAU * (mr / k).sqrt() / 20.0;
    assert!((decel_core::simulate::auto_step(&m) / expect - 1.0).abs() < 1e-12);
    // RK4 with auto_step and no dt takes steps of that size.
    let mut c = base();
    set(&mut c, "run.integrator", json!("rk4"));
    set(&mut c, "run.auto_step", json!(true));
    set(&mut c, "run.t_end", json!(0.5));
    let r = simulate(&compile(&c));
    let steps = r.summary.steps as f64;
    assert!((steps - (0.5 / expect).ceil()).abs() <= 1.0, "{steps} steps for h = {expect}");
}
