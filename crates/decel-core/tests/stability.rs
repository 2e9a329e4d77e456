//! Trim and linear stability (docs/model.md 14), the planar lock (11) and the summary's
//! stability figures, against analytic values and the time domain.

#[macro_use]
mod common;

use common::{base, compile, set, with_integrator};
use decel_core::case::{Case, IntegratorKind};
use decel_core::dynamics::evaluate;
use decel_core::model::Model;
use decel_core::simulate::{simulate, simulate_with, Options};
use decel_core::stability::{analyse, analyse_seeded, steady_model, Analysis};
use serde_json::json;

const SAMPLE: &str = include_str!("../../../examples/srb_drogue.toml");

fn sample_case() -> Case {
    Case::from_toml_str(SAMPLE).unwrap_or_else(|e| panic!("{e}"))
}

fn sample() -> Model {
    Model::compile(&sample_case()).unwrap()
}

fn mode<'a>(a: &'a Analysis, name: &str) -> (usize, &'a decel_core::stability::Mode) {
    a.modes.iter().enumerate().find(|(_, m)| m.name.starts_with(name)).unwrap_or_else(|| {
        let names: Vec<&str> = a.modes.iter().map(|m| m.name.as_str()).collect();
        panic!("no {name} mode among {names:?}")
    })
}

/// A heavy point payload (tether at its c.g., no aerodynamics) under a canopy of 0.02 kg
/// on a stiff riser attached at the canopy's c.g. (no tether moment on it) with no
/// pitching moment, so the canopy keeps its attitude; its normal-force slope (100 per
/// rad) resists any sideways motion, so the canopy is a pivot moving on the line of
/// flight (it gives way by 1/(1 + CN_α/CA) of the swing). The payload swings about it as
/// the compound pendulum of a point mass: ω² = m g ℓ / I_pivot = T / (m ℓ), with ℓ the
/// trim's tether length and T = m g its tension.
#[test]
fn pendulum_frequency_is_the_compound_pendulums() {
    let mut c = base();
    set(&mut c, "decelerator.canopy_weight", json!(0.1));
    set(&mut c, "decelerator.lines_weight", json!(0.1));
    set(&mut c, "decelerator.inertia", json!({ "xx": 1e-3, "yy": 1e-3 }));
    set(&mut c, "decelerator.confluence_distance", json!(0.0));
    set(
        &mut c,
        "decelerator.aero",
        json!({ "alpha": [0.0, 10.0], "mach": [0.0], "CA": [[1.0, 1.0]], "CN": [[0.0, 17.45]], "Cm": [[0.0, 0.0]] }),
    );
    set(&mut c, "decelerator.inflation", json!({ "mode": "table", "time": [0.0], "drag_area": [50.0] }));
    set(&mut c, "tether.load", json!([0.0, 1.0e6]));
    set(&mut c, "tether.strain", json!([0.0, 0.01]));
    set(&mut c, "suspension_lines.load", json!([0.0, 1.0e5]));
    set(&mut c, "suspension_lines.strain", json!([0.0, 0.001]));
    let m = compile(&c);
    let a = analyse(&m, 1000.0, true).unwrap_or_else(|e| panic!("{e}"));
    let (_, p) = mode(&a, "forebody pendulum");
    let s = evaluate(&steady_model(&m, 1000.0), &a.trim.discrete, 0.0, &a.trim.state).unwrap();
    let t = &s.decelerators[0].tether;
    let expected = (t.tension / (m.forebody.mass * t.length)).sqrt() / std::f64::consts::TAU;
    let err = (p.frequency / expected - 1.0).abs();
    assert!(err < 0.01, "pendulum {:.6} Hz, analytic {expected:.6} Hz ({err:.2e})", p.frequency);
}

/// The tether's bounce: two masses on the tether's spring, the canopy's with its
/// longitudinal added mass (model.md 8). The spring is stiff enough (KS/m_r ≈ 2000² s⁻²)
/// that the canopy's drag damps the bounce by under 1 %.
#[test]
fn tether_bounce_frequency_is_sqrt_ks_over_reduced_mass() {
    let mut c = base();
    set(
        &mut c,
        "decelerator.aero",
        json!({ "alpha": [0.0, 30.0], "mach": [0.0], "CA": [[1.0, 0.9]], "CN": [[0.0, 0.6]], "Cm": [[0.0, -0.1]] }),
    );
    set(
        &mut c,
        "decelerator.added_mass",
        json!({ "longitudinal": [[1.0, 2.0], [4.0, 20.0]], "lateral": [[1.0, 1.0], [4.0, 10.0]] }),
    );
    set(&mut c, "tether.load", json!([0.0, 1.0e7]));
    set(&mut c, "tether.strain", json!([0.0, 0.01]));
    set(&mut c, "suspension_lines.load", json!([0.0, 1.0e6]));
    set(&mut c, "suspension_lines.strain", json!([0.0, 0.001]));
    let m = compile(&c);
    let a = analyse(&m, 1000.0, false).unwrap_or_else(|e| panic!("{e}"));
    let (_, b) = mode(&a, "tether bounce");
    let s = evaluate(&steady_model(&m, 1000.0), &a.trim.discrete, 0.0, &a.trim.state).unwrap();
    let d = &s.decelerators[0];
    let m_p = m.decelerators[0].mass() + d.added_mass.longitudinal;
    let m_r = m.forebody.mass * m_p / (m.forebody.mass + m_p);
    // The added mass is a real part of it here (without it the test could not tell).
    assert!(d.added_mass.longitudinal > 0.2 * m.decelerators[0].mass());
    assert!((d.tether.reduced_mass / m_r - 1.0).abs() < 1e-12);
    let expected = (a.trim.spring_constant[0] / m_r).sqrt() / std::f64::consts::TAU;
    let err = (b.frequency / expected - 1.0).abs();
    assert!(err < 0.01, "bounce {:.4} Hz, analytic {expected:.4} Hz ({err:.2e})", b.frequency);
}

/// The forebody's rotation about inertial Y relative to `q0`, rad.
fn pitch_from(q0: &[f64], y: &[f64]) -> f64 {
    let (a, b) = ([y[6], y[7], y[8], y[9]], [q0[6], -q0[7], -q0[8], -q0[9]]);
    // y component of a ⊗ b.
    let w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    let qy = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    2.0 * qy.atan2(w)
}

for_integrators!(time_domain_matches_the_linear_pendulum);
/// The sample's drogue and booster trimmed at 4000 m, started along the pendulum mode's
/// eigenvector (0.2° of tilt) and simulated in the air frozen there: the period and the
/// logarithmic decrement seen in the time domain are the eigenvalue's within 2 %.
fn time_domain_matches_the_linear_pendulum(kind: IntegratorKind) {
    // RK4 at 1 ms, where it converges at order 4 on the sample (tests/modes.rs); the 2 %
    // bounds are the linearisation's, far above any kind's error over six periods.
    let rk4_dt = 1e-3;
    let altitude = 4000.0;
    let a = analyse(&sample(), altitude, true).unwrap_or_else(|e| panic!("{e}"));
    let (i, p) = mode(&a, "forebody pendulum");
    let y0 = a.excite(i, 0.2f64.to_radians());
    let mut m = with_integrator(&steady_model(&sample(), altitude), kind, rk4_dt);
    m.run.t_end = 6.0 * p.period;
    m.run.min_altitude = -1000.0;
    m.run.output_interval = 0.002;
    let r = simulate_with(&m, &Options { record_states: true, initial_state: Some(&y0), ..Default::default() });
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    let t = r.history.column("t").unwrap();
    let th: Vec<f64> = r.history.states.iter().map(|y| pitch_from(&a.trim.state, y)).collect();
    // Maxima by parabola through the three samples about each.
    let mut peaks = Vec::new();
    for k in 1..th.len() - 1 {
        if th[k] > th[k - 1] && th[k] >= th[k + 1] && th[k] > 0.0 {
            let (a0, a1, a2) = (th[k - 1], th[k], th[k + 1]);
            let d = 0.5 * (a0 - a2) / (a0 - 2.0 * a1 + a2);
            peaks.push((t[k] + d * (t[k + 1] - t[k]), a1 - 0.25 * (a0 - a2) * d));
        }
    }
    assert!(peaks.len() >= 4, "{peaks:?}");
    let n = peaks.len() - 1;
    let period = (peaks[n].0 - peaks[1].0) / (n - 1) as f64;
    let decrement = (peaks[1].1 / peaks[n].1).ln() / (n - 1) as f64;
    let expected = -p.eigenvalue.re * p.period;
    let (ep, ed) = (period / p.period - 1.0, decrement / expected - 1.0);
    assert!(ep.abs() < 0.02, "period {period:.4} s, linear {:.4} s", p.period);
    assert!(ed.abs() < 0.02, "decrement {decrement:.4}, linear {expected:.4}");
}

/// A canopy whose moment pushes it away from α = 0 (CMP > 0 below 15°) and restores
/// beyond, more strongly than the tether's pull at its confluence point 0.5 m away: the
/// trim glides at about 15° (the tether's moment moves it a little), every mode there
/// decays, and the equilibrium at α = 0 has an unstable mode. (Its lift, CN cos α −
/// CA sin α, grows with α at the glide angle: with a falling lift curve the canopy's
/// pitch oscillation would take energy from its glide, and that trim would be unstable.)
#[test]
fn gliding_canopy_trims_at_its_glide_angle() {
    let mut c = base();
    set(&mut c, "decelerator.confluence_distance", json!(0.5));
    set(
        &mut c,
        "decelerator.aero",
        json!({ "alpha": [0.0, 10.0, 15.0, 20.0, 45.0, 90.0], "mach": [0.0],
                "CA": [[1.0, 0.98, 0.96, 0.94, 0.7, 0.1]],
                "CN": [[0.0, 0.02, 0.15, 0.28, 0.6, 0.8]],
                "Cm": [[0.0, 0.2, 0.0, -0.3, -0.5, -0.6]] }),
    );
    let m = compile(&c);
    let glide = analyse(&m, 1000.0, false).unwrap_or_else(|e| panic!("{e}"));
    let alpha = glide.trim.decelerator_alpha[0].to_degrees();
    assert!((alpha - 15.0).abs() < 1.5, "trim at {alpha:.3} deg");
    // It glides: the velocity is off the vertical.
    assert!(glide.trim.flight_path_angle.to_degrees() > -89.0, "{}", glide.trim.flight_path_angle.to_degrees());
    assert!(
        glide.modes.iter().all(|m| !m.unstable),
        "{:?}",
        glide.modes.iter().map(|m| (&m.name, m.eigenvalue)).collect::<Vec<_>>()
    );
    let straight = analyse_seeded(&m, 1000.0, false, Some(0.0)).unwrap_or_else(|e| panic!("{e}"));
    assert!(straight.trim.decelerator_alpha[0].to_degrees() < 1e-6);
    assert!(straight.modes.iter().any(|m| m.unstable));
}

/// No trim: a canopy whose moment never vanishes; the message names the residual left.
#[test]
fn no_trim_names_the_residual() {
    let mut c = base();
    set(
        &mut c,
        "decelerator.aero",
        json!({ "alpha": [0.0, 90.0, 180.0], "mach": [0.0], "CA": [[1.0, 0.5, 0.2]], "CN": [[0.2, 0.2, 0.2]], "Cm": [[0.1, 0.1, 0.1]] }),
    );
    let e = analyse(&compile(&c), 1000.0, true).unwrap_err().to_string();
    assert!(e.contains("no steady descent") && e.contains("decelerator"), "{e}");
}

for_integrators!(planar_mode_is_the_longitudinal_subset);
/// The planar lock changes nothing for a planar case (the sample), and the planar modes
/// are the longitudinal subset of the full ones.
fn planar_mode_is_the_longitudinal_subset(kind: IntegratorKind) {
    // RK4 at 1 ms as the sample elsewhere; see the bound below.
    let rk4_dt = 1e-3;
    let full = simulate(&with_integrator(&sample(), kind, rk4_dt));
    let mut case = sample_case();
    case.run.planar = true;
    let planar = simulate(&with_integrator(&Model::compile(&case).unwrap(), kind, rk4_dt));
    // The lock changes the derivative by rounding only, which may move the adaptive steps a
    // little: the histories agree to the integrator's tolerance (rtol 1e-8; the
    // stiff tension by a little more), not necessarily bitwise. Measured: Dormand–Prince,
    // auto, DOP853 and RK4 bit for bit (DOP853 5.8e-10 with Hairer's controller); Radau IIA
    // within 1.6e-11 of each column's scale: 1e-5 holds every kind.
    // A lock that changed the in-plane physics would differ by far more.
    for name in ["x", "z", "vx", "vz", "q", "tension", "xp", "zp", "alpha_trail"] {
        let (a, b) = (full.history.column(name).unwrap(), planar.history.column(name).unwrap());
        assert_eq!(a.len(), b.len());
        let scale = a.iter().fold(1e-300, |s: f64, v| s.max(v.abs()));
        let diff = a.iter().zip(b).fold(0.0, |d: f64, (x, y)| d.max((x - y).abs()));
        assert!(diff <= 1e-5 * scale, "{name}: {diff:e} of {scale:e}");
    }
    let lat = full.history.column("y").unwrap().iter().fold(0.0, |d: f64, v| d.max(v.abs()));
    assert!(lat < 1e-9, "lateral drift {lat:e} m without the lock");
    let m = sample();
    let (a3, a2) = (analyse(&m, 4000.0, false).unwrap(), analyse(&m, 4000.0, true).unwrap());
    assert!(a2.modes.len() < a3.modes.len());
    for p in a2.modes.iter().filter(|p| !p.neutral) {
        let near = a3.modes.iter().map(|f| (f.eigenvalue - p.eigenvalue).norm()).fold(f64::INFINITY, f64::min);
        assert!(near <= 1e-6 * p.eigenvalue.norm(), "{} {}: {near:e}", p.name, p.eigenvalue);
    }
}

for_integrators!(t_stabilised_is_where_the_signed_angle_stays_in_the_band);
/// `t_stabilised` of the sample is where the signed angle enters the band for good, as
/// the history shows it; a summary-only run gives the same figures.
fn t_stabilised_is_where_the_signed_angle_stays_in_the_band(kind: IntegratorKind) {
    // The band is checked on the run's own rows, true of any kind's solution; RK4 at 1 ms.
    let rk4_dt = 1e-3;
    let m = with_integrator(&sample(), kind, rk4_dt);
    let r = simulate(&m);
    let band = m.run.stabilised_within;
    let t = r.history.column("t").unwrap();
    let signed = r.history.column("alpha_trail").unwrap();
    let alpha = r.history.column("alpha").unwrap();
    for (s, a) in signed.iter().zip(alpha) {
        assert!((s.abs() - (std::f64::consts::PI - a)).abs() < 1e-12);
    }
    // It swings through trailing: both signs.
    assert!(signed.iter().any(|&s| s > 0.05) && signed.iter().any(|&s| s < -0.05));
    let last_out = signed.iter().rposition(|s| s.abs() > band).expect("the sample starts broadside");
    let f = r.summary.forebody_oscillation;
    let ts = f.t_stabilised.expect("the sample stabilises");
    assert!(ts > t[last_out] && ts <= t[last_out + 1], "{ts} not in ({}, {}]", t[last_out], t[last_out + 1]);
    assert!(f.period.is_some() && f.amplitude.is_some());
    let quick = simulate_with(&m, &Options { summary_only: true, ..Default::default() });
    assert_eq!(quick.summary.forebody_oscillation, f);
    assert_eq!(quick.summary.canopy_oscillation, r.summary.canopy_oscillation);
}

/// A case out of the X–Z plane cannot run planar; the message names the key.
#[test]
fn planar_needs_a_planar_case() {
    let mut case = sample_case();
    case.run.planar = true;
    case.forebody.initial.heading = 10.0;
    let e = Model::compile(&case).unwrap_err().to_string();
    assert!(e.contains("forebody.initial.heading"), "{e}");
}
