//! Inflation, canopy geometry and added mass: analytic checks, conservation with added
//! mass, the Munk moment, and opening loads against Knacke.

#[macro_use]
mod common;

use common::*;
use decel_core::atmosphere::{gravity, us1962, RHO_SEA_LEVEL};
use decel_core::case::IntegratorKind;
use decel_core::dynamics::{evaluate, Discrete};
use decel_core::frames::{dcm_decelerator, Vec3};
use decel_core::inflation::AreaState;
use decel_core::model::{Model, PowerLaw};
use decel_core::simulate::{initial_state, simulate, simulate_with, Options, RunResult};
use decel_core::state::{self, Body};
use serde_json::{json, Value};

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.history.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn power_laws_pass_through_both_points() {
    let law = PowerLaw::through([3.0, 2.0], [12.0, 90.0]);
    for (d, m) in [(3.0f64, 2.0f64), (12.0, 90.0)] {
        let (got, _) = law.at(d * d, 0.0);
        // Through both points to rounding (1e-13 relative).
        assert!((got / m - 1.0).abs() < 1e-13, "{d}: {got} vs {m}");
    }
    // A straight line on the log–log plot: the midpoint in log D has the geometric-mean mass.
    let (mid, _) = law.at(36.0, 0.0);
    assert!((mid / (2.0f64 * 90.0).sqrt() - 1.0).abs() < 1e-13);
}

/// A decelerator with added mass, moving horizontally; the forebody far ahead on a long
/// slack tether; no aerodynamics. `area` is the drag-area table.
fn added_mass_case(time: Value, area: Value, theta_p: f64) -> Value {
    let mut c = base();
    set(
        &mut c,
        "decelerator.added_mass",
        json!({"longitudinal": [[1.0, 0.5], [4.0, 30.0]], "lateral": [[1.0, 0.2], [4.0, 8.0]]}),
    );
    set(&mut c, "decelerator.inflation", json!({"mode": "table", "time": time, "drag_area": area}));
    set(&mut c, "decelerator.inertia", Value::Null);
    set(&mut c, "decelerator.confluence_distance", Value::Null);
    set(
        &mut c,
        "decelerator.initial",
        json!({"speed": 30.0, "flight_path_angle": 0.0, "euler": [25.0, theta_p], "euler_rates": [4.0, 0.0]}),
    );
    set(&mut c, "forebody.initial.flight_path_angle", json!(0.0));
    set(&mut c, "forebody.initial.speed", json!(30.0));
    set(&mut c, "forebody.initial.euler", json!([0.0, 0.0, 0.0]));
    set(&mut c, "tether.unstretched_length", json!(500.0));
    set(&mut c, "tether.initial_elongation", json!(-480.0));
    set(&mut c, "run.t_end", json!(3.0));
    set(&mut c, "run.output_interval", json!(0.001));
    set(&mut c, "run.rtol", json!(1e-11));
    set(&mut c, "run.atol", json!(1e-11));
    strip_nulls(&mut c);
    c
}

fn strip_nulls(v: &mut Value) {
    if let Value::Object(m) = v {
        m.retain(|_, x| !x.is_null());
        m.values_mut().for_each(strip_nulls);
    }
}

/// The decelerator's total impulse m_p V + Cpᵀ M_a v_r at each recorded state (no wind).
fn impulses(model: &Model, r: &RunResult) -> Vec<Vec3> {
    let (ml, ms) = (col(r, "added_mass_long"), col(r, "added_mass_lat"));
    let mp = model.decelerators[0].mass();
    r.history
        .states
        .iter()
        .enumerate()
        .map(|(i, y)| {
            let b = Body::read(y, state::decelerator(0));
            let v_p = b.attitude * b.velocity;
            let p_added = b.attitude.transpose() * Vec3::new(ml[i] * v_p.x, ms[i] * v_p.y, ms[i] * v_p.z);
            mp * b.velocity + p_added
        })
        .collect()
}

for_integrators!(constant_added_mass_conserves_the_kirchhoff_impulse);
fn constant_added_mass_conserves_the_kirchhoff_impulse(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 1e-3;
    // Zero gravity, no aerodynamics, constant area, level flight (constant density): no
    // external force, so (m_p 1 + M_a)·v in inertial axes is conserved while the Munk
    // moment turns the canopy and its velocity changes direction and size.
    let c = added_mass_case(json!([0.0]), json!([3.0]), 0.0);
    let mut m = compile(&c);
    m.gravity = false;
    let m = with_integrator(&m, kind, rk4_dt);
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    let p = impulses(&m, &r);
    let drift = p.iter().map(|x| (x - p[0]).norm() / p[0].norm()).fold(0.0, f64::max);
    // The real-mass momentum alone is not conserved (the test is not empty).
    let v = col(&r, "vxp");
    assert!((v[v.len() - 1] - v[0]).abs() > 1e-3, "the added mass did nothing");
    eprintln!("Kirchhoff impulse drift with constant added mass: {drift:.2e}");
    // Integration error only, rtol 1e-11 over 3 s: measured Dormand–Prince (auto stays on
    // it) 9.8e-12, DOP853 3.1e-12, RK4 at 1 ms 2.6e-12. 1e-10 is ten times the worst.
    // Radau IIA 7.2e-10, within its working tolerance 0.1·rtol^(2/3) = 4.6e-9: 5e-9. All
    // far below the share the added mass moves (the real-mass velocity alone changes by
    // over 3e-5 of itself, asserted above), which a wrong Munk term would upset.
    let bound = Bounds { adaptive: 1e-10, dop853: 1e-10, implicit: 5e-9, rk4: 1e-10 }.of(kind, &r.summary);
    assert!(drift < bound, "impulse drift {drift:e}");
}

for_integrators!(growing_added_mass_impulse_equals_the_change_of_momentum);
fn growing_added_mass_impulse_equals_the_change_of_momentum(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 1e-3;
    // The canopy opens (area 0.5 → 6 m² in 2 s) while it falls under gravity: the change
    // of (m_p 1 + M_a)·v equals the impulse of the external force, gravity on the real mass,
    // −m_p ∫ g(z) dt Ẑ. The growth and the density's change along the path both enter.
    let c = added_mass_case(json!([0.0, 2.0]), json!([0.5, 6.0]), 0.0);
    let m = with_integrator(&compile(&c), kind, rk4_dt);
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
    let p = impulses(&m, &r);
    let (t, z) = (col(&r, "t"), col(&r, "zp"));
    let mp = m.decelerators[0].mass();
    let mut impulse = 0.0;
    let ma = col(&r, "added_mass_long");
    assert!(ma[ma.len() - 1] > 10.0 * ma[0], "the added mass must grow");
    let mut worst: f64 = 0.0;
    for i in 1..t.len() {
        // Trapezoid in time on 1 ms rows: error ~ (dt²/12)·g'' ≈ 1e-12 relative.
        impulse += 0.5 * (gravity(z[i]) + gravity(z[i - 1])) * (t[i] - t[i - 1]);
        let expect = p[0] - Vec3::new(0.0, 0.0, mp * impulse);
        worst = worst.max((p[i] - expect).norm() / p[0].norm());
    }
    eprintln!("impulse vs change of Kirchhoff momentum, growing added mass: {worst:.2e}");
    // The area's rate jumps at 2 s (a breakpoint the integrator lands on): measured
    // Dormand–Prince (auto stays on it) 2.5e-12, DOP853 2.8e-12, RK4 at 1 ms 7.6e-13 (the
    // integration error at rtol 1e-11 and the trapezoid's 1e-12); 5e-10 leaves room for
    // ten times the 4.5e-11 measured before the modes landed. Radau IIA 4.8e-10, a tenth of
    // its working tolerance 0.1·rtol^(2/3) = 4.6e-9: 5e-9. All against an added mass that
    // grows tenfold (a dropped Ṁ·v term would leave the whole change of M_a·v unbalanced).
    let bound = Bounds { adaptive: 5e-10, dop853: 5e-10, implicit: 5e-9, rk4: 5e-10 }.of(kind, &r.summary);
    assert!(worst < bound, "impulse mismatch {worst:e}");
}

/// B·Dp^A through two points (Dp, m) of the log–log plot, by hand.
fn power_law(p1: (f64, f64), p2: (f64, f64), dp: f64) -> f64 {
    let a = (p2.1 / p1.1).ln() / (p2.0 / p1.0).ln();
    p1.1 * (dp / p1.0).powf(a)
}

#[test]
fn munk_moment_has_its_analytic_value_and_sign() {
    // A decelerator at α = 20° to its relative wind, not rotating, no aerodynamics and a
    // slack tether: its only moment is the Munk moment −v_r × (M_a v_r), so
    // ω̇_y = −(m_al − m_as)·u·w / (Iyy + I_a) with (u, 0, w) the relative velocity in P.
    let c = added_mass_case(json!([0.0]), json!([3.0]), 0.0);
    let mut m = compile(&c);
    m.gravity = false;
    let mut y = initial_state(&m);
    // Put the decelerator's axis 20° below its (horizontal, +X) velocity, ω = 0.
    let cp = dcm_decelerator(0.0, -20f64.to_radians());
    let q = decel_core::frames::quat_from_dcm(&cp);
    let o = state::decelerator(0);
    y[o + state::QUATERNION..o + state::QUATERNION + 4].copy_from_slice(&q);
    y[o + state::VELOCITY..o + state::VELOCITY + 3].copy_from_slice(&[30.0, 0.0, 0.0]);
    y[o + state::RATES..o + state::RATES + 3].copy_from_slice(&[0.0, 0.0, 0.0]);
    let s = evaluate(&m, &Discrete::initial(&m), 0.0, &y).unwrap();
    let d = &s.decelerators[0];
    // Everything by hand from the case: the canopy full open (area 3 of a full 3 m²), so
    // Dp = 0.7·4 m; σ at the decelerator's altitude; the laws through the case's points;
    // the real inertia of the shell and lines (model.md Choice 7.1-b: canopy 8 kg as a
    // hemispherical shell, (2/3)·m·R² about its base; lines 2 kg as rods from the skirt
    // to the confluence, AP = √(LS² − R²)); I_a = m_as·Dp²/10 (Choice 7.3-b).
    let (u, w) = (30.0 * 20f64.to_radians().cos(), 30.0 * 20f64.to_radians().sin());
    let v = d.air_velocity;
    assert!((v - Vec3::new(u, 0.0, w)).norm() < 1e-12 * 30.0, "relative velocity in P {v:?}");
    let dp = 2.8f64;
    let sigma = us1962(y[o + state::POSITION + 2]).unwrap().density / RHO_SEA_LEVEL;
    let m_al = sigma * power_law((1.0, 0.5), (4.0, 30.0), dp);
    let m_as = sigma * power_law((1.0, 0.2), (4.0, 8.0), dp);
    let (r, mc, ml) = (0.5 * dp, 78.4532 / 9.80665, 19.6133 / 9.80665);
    let ap2 = 36.0 - r * r;
    let iyy = (2.0 / 3.0) * mc * r * r + ml * (ap2 / 3.0 + r * r / 6.0);
    let i_a = m_as * dp * dp / 10.0;
    let expect = -(m_al - m_as) * u * w / (iyy + i_a);
    let got = d.angular_acceleration.y;
    // Independent arithmetic of the same law: rounding, 1e-12 relative.
    assert!((got / expect - 1.0).abs() < 1e-12, "{got} vs {expect}");
    // The sign: with the larger added mass along the axis (a canopy, m_al > m_as) the
    // moment turns the axis toward the relative wind: v_r has w > 0 here (the velocity is
    // above the axis), and a negative ω̇_y turns +Xpb toward +Zpb.
    assert!(m_al > m_as && got < 0.0);
    assert_eq!(d.angular_acceleration.x, 0.0);
}

for_integrators!(added_mass_follows_the_density_ratio_and_the_laws);
fn added_mass_follows_the_density_ratio_and_the_laws(kind: IntegratorKind) {
    // The law is checked on each row's own area and altitude, true of any kind's solution;
    // RK4 at 1 ms (as the report's sample is run) keeps the rows' opening as the others.
    let rk4_dt = 1e-3;
    // On the sample problem: each row's added masses equal σ·B·Dp^A, by hand from the case's
    // two points per law (ft and slug), the row's drag area (Dp = 0.7·54 ft·√(S/S_full),
    // floored at the packed canopy's 5 % of the full diameter) and the row's altitude.
    let case = decel_core::case::Case::from_toml_str(include_str!("../../../examples/srb_drogue.toml")).unwrap();
    let r = simulate(&with_integrator(&Model::compile(&case).unwrap(), kind, rk4_dt));
    let (ft, slug) = (0.3048, 14.593902937206364);
    let (area, z, ml, ms) =
        (col(&r, "drag_area"), col(&r, "zp"), col(&r, "added_mass_long"), col(&r, "added_mass_lat"));
    let (dp_full, s_full) = (0.7 * 54.0 * ft, 1259.6 * ft * ft);
    let mut rows = 0;
    for i in (0..area.len()).step_by(97) {
        let dp = (dp_full * (area[i] / s_full).sqrt()).max(0.05 * dp_full) / ft;
        let sigma = us1962(z[i]).unwrap().density / RHO_SEA_LEVEL;
        let el = sigma * power_law((10.0, 0.38030), (40.0, 24.339), dp) * slug;
        let es = sigma * power_law((10.0, 0.19015), (40.0, 12.170), dp) * slug;
        // The same law by independent arithmetic, and unit conversion: rounding, 1e-12.
        assert!((ml[i] / el - 1.0).abs() < 1e-12 && (ms[i] / es - 1.0).abs() < 1e-12, "row {i}: {} vs {el}", ml[i]);
        rows += 1;
    }
    assert!(rows > 10);
}

#[test]
fn canopy_geometry_feeds_the_tether() {
    // AP = √(LS² − (Dp/2)²) and the lines' axial stiffness NS·EA·cos²σ/LS: KS falls as the
    // canopy opens.
    let mut c = base();
    set(&mut c, "decelerator.confluence_distance", Value::Null);
    strip_nulls(&mut c);
    let m = compile(&c);
    let d = &m.decelerators[0];
    let full = d.geometry(AreaState { area: d.full_drag_area, rate: 0.0, stage: 0 });
    let half = d.geometry(AreaState { area: 0.25 * d.full_drag_area, rate: 0.0, stage: 0 });
    let ls = 6.0f64;
    assert!((full.projected_diameter - 2.8).abs() < 1e-12 && (half.projected_diameter - 1.4).abs() < 1e-12);
    assert!((full.confluence_distance - (ls * ls - 1.4f64 * 1.4).sqrt()).abs() < 1e-12);
    let k_full = d.spring.at_elongation(0.01, full.cos_sigma).stiffness;
    let k_half = d.spring.at_elongation(0.01, half.cos_sigma).stiffness;
    let expect = |cos2: f64| 1.0 / (6.0 / (10.0 * 1e5 * cos2) + 20.0 / 1e6);
    assert!((k_full / expect(full.cos_sigma.powi(2)) - 1.0).abs() < 1e-12);
    assert!((k_half / expect(half.cos_sigma.powi(2)) - 1.0).abs() < 1e-12);
    assert!(k_full < k_half);
}

/// An unreefed ribbon canopy opening at line stretch behind a forebody of the given mass,
/// in level flight at 80 m/s and 3 km (run with no gravity): Knacke's opening-load setting.
fn opening_case(forebody_mass: f64, overinflation: f64) -> Value {
    let mut c = base();
    set(&mut c, "forebody.mass", json!(forebody_mass));
    set(&mut c, "forebody.inertia", json!({"xx": forebody_mass, "yy": forebody_mass, "zz": forebody_mass}));
    set(
        &mut c,
        "forebody.initial",
        json!({"position": [0.0, 0.0, 3000.0], "speed": 80.0, "flight_path_angle": 0.0, "euler": [0.0, 0.0, 0.0]}),
    );
    set(&mut c, "decelerator.nominal_diameter", json!(6.0));
    set(&mut c, "decelerator.projected_diameter_ratio", json!(0.7));
    set(&mut c, "decelerator.fill_constant", json!(14.0));
    set(&mut c, "decelerator.inertia", Value::Null);
    set(&mut c, "decelerator.confluence_distance", Value::Null);
    set(
        &mut c,
        "decelerator.aero",
        json!({"alpha": [0.0, 90.0, 180.0], "mach": [0.0],
        "CA": [[1.0, 0.0, -1.0]], "CN": [[0.0, 1.3, 0.0]], "Cm": [[0.0, -0.15, 0.0]]}),
    );
    let s0 = 0.55 * std::f64::consts::PI / 4.0 * 36.0;
    set(
        &mut c,
        "decelerator.inflation",
        json!({"mode": "reefed", "initial_area": 0.02 * s0,
        "stages": [{"start": 0.0, "drag_area": s0, "overinflation": overinflation}]}),
    );
    set(
        &mut c,
        "decelerator.added_mass",
        json!({"longitudinal": [[1.0, 0.196], [4.0, 12.54]], "lateral": [[1.0, 0.098], [4.0, 6.27]]}),
    );
    set(&mut c, "decelerator.initial", json!({"speed": 80.0, "flight_path_angle": 0.0, "euler": [0.0, 0.0]}));
    set(&mut c, "forebody.tether_point", json!([0.0, 0.0, 0.0]));
    set(&mut c, "suspension_lines", json!({"count": 20, "length": 6.0, "load": [0.0, 5000.0], "strain": [0.0, 0.15]}));
    set(
        &mut c,
        "tether",
        json!({"count": 1, "unstretched_length": 15.0, "load": [0.0, 1.0e5], "strain": [0.0, 0.2], "damping_ratio": 0.06}),
    );
    set(&mut c, "run.t_end", json!(4.0));
    set(&mut c, "run.output_interval", json!(0.005));
    strip_nulls(&mut c);
    c
}

for_integrators!(the_opening_peak_carries_the_added_mass_rate_load);
fn the_opening_peak_carries_the_added_mass_rate_load(kind: IntegratorKind) {
    // RK4 on the stiff tether (about 5000 rad/s): 10 µs, ω·dt ≈ 0.05.
    let rk4_dt = 1e-5;
    // Without over-inflation the area rises along S0 + (S − S0)(τ/t_f)² to the end of the
    // fill, t_f = n·D/V = 14·6/80 s, fastest at its end: the peak comes while the canopy
    // still grows, and carries the load Ṁ_a·v of the air set moving (model.md 7.3). Behind
    // a very heavy forebody the speed stays 80 m/s, so removing the added mass removes
    // Ṁ_a·v from the peak (M_a·v̇ is nil at constant speed).
    let run = |added_mass: bool| {
        let mut c = opening_case(1e9, 0.0);
        // Lines and riser 10 000 times stiffer: the tether then follows its load closely.
        set(&mut c, "suspension_lines.load", json!([0.0, 5.0e7]));
        set(&mut c, "tether.load", json!([0.0, 1.0e9]));
        // A fixed confluence distance: the confluence moving in as the canopy spreads would
        // add a load of its own.
        set(&mut c, "decelerator.confluence_distance", json!(5.5));
        // The peaks come by the fill's end (1.05 s) and the overshoot just after it.
        set(&mut c, "run.t_end", json!(1.5));
        if !added_mass {
            c["decelerator"].as_object_mut().unwrap().remove("added_mass");
        }
        let mut m = compile(&c);
        m.gravity = false;
        let r = simulate(&with_integrator(&m, kind, rk4_dt));
        assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
        (r.summary.peak_tension, r.summary.t_peak_tension)
    };
    let ((with, t_peak), (without, t_without)) = (run(true), run(false));
    // Ṁ_a·v at the peak, by hand: Dp² = Dp,full²·S/S_full, m_al = σ·B·Dp^A through the
    // case's points, so Ṁ_al = (A/2)·m_al·Ṡ/S (level flight: σ constant).
    let t_f = 14.0 * 6.0 / 80.0;
    let s_full = 0.55 * std::f64::consts::PI / 4.0 * 36.0;
    let s_0 = 0.02 * s_full;
    let tau = t_peak.min(t_f);
    let area = s_0 + (s_full - s_0) * (tau / t_f).powi(2);
    let rate = 2.0 * (s_full - s_0) * tau / (t_f * t_f);
    let dp = 0.7 * 6.0 * (area / s_full).sqrt();
    let sigma = us1962(3000.0).unwrap().density / RHO_SEA_LEVEL;
    let exponent = (12.54f64 / 0.196).ln() / 4f64.ln();
    let m_al = sigma * power_law((1.0, 0.196), (4.0, 12.54), dp);
    let predicted = 0.5 * exponent * m_al * rate / area * 80.0;
    let drag = 0.5 * us1962(3000.0).unwrap().density * 80.0 * 80.0 * s_full;
    eprintln!(
        "opening peak {with:.1} N at {t_peak:.4} s (fill ends {t_f:.4} s); without added mass {without:.1} N at {t_without:.4} s; \
         difference {:.1} N, Ṁ_a·v by hand {predicted:.1} N ({:.2} % of the full drag {drag:.1} N)",
        with - without,
        100.0 * predicted / drag
    );
    assert!(t_peak > 0.9 * t_f && t_peak <= t_f * (1.0 + 1e-9), "the peak at {t_peak} s is not in the fill's end");
    // The peak is the full drag plus Ṁ_a·v (measured 0.4 N below it, 8e-6: the stiff
    // tether's lag), to 1e-4; without Ṁ_a·v, or with it doubled, it is 5 % off.
    assert!((with / (drag + predicted) - 1.0).abs() < 1e-4, "peak {with} N vs q·S + Ṁ_a·v = {} N", drag + predicted);
    // Removing the added mass lowers the peak by Ṁ_a·v: measured 0.67 % less with
    // Dormand–Prince, DOP853, RK4 and auto, because the lighter canopy overshoots its drag
    // by 15.8 N (measured: Ṫ/ω, where the load stops rising on the stiff tether); 0.04 %
    // less with Radau IIA alone: the L-stable method damps that ringing of the 5000 rad/s
    // tether, whose period (1.3 ms) its steps do not resolve at rtol 1e-8 (its filtered
    // error estimate does not ask them to). auto resolves it: the fill's end is a new law,
    // where auto goes back to Dormand–Prince (it damped it too, 0.04 %, before it did). 1 %.
    assert!(
        ((with - without) / predicted - 1.0).abs() < 0.01,
        "difference {} N vs Ṁ_a·v = {predicted} N",
        with - without
    );
    // Every kind but Radau alone resolves the overshoot: the difference falls short of
    // Ṁ_a·v by more than 0.3 % (7 N, half the overshoot; measured 0.67 %), which a method
    // that damps the ringing (Radau: 0.04 %) does not.
    if kind != IntegratorKind::Implicit {
        assert!(
            (with - without) / predicted < 0.997,
            "{kind:?} damped the tether's overshoot: difference {} N",
            with - without
        );
    }
}

// Pflanz's finite-mass opening (Knacke, Parachute Recovery Systems Design Manual, NWC TP
// 6575, the Pflanz method): level flight, no gravity, no added mass, the whole system's
// mass m decelerated by the canopy alone, m·v̇ = −½ρv²·(CD·S)(t), the drag area growing as
// (CD·S)_s·τⁿ, τ = t/t_f. With the ballistic parameter A = 2m/((CD·S)_s·ρ·v_s·t_f),
// 1/v − 1/v_s = τⁿ⁺¹/((n+1)·A·v_s), so v/v_s = 1/(1 + τⁿ⁺¹/((n+1)A)) and the force
// F/F_s = τⁿ(v/v_s)², F_s = ½ρv_s²(CD·S)_s. Knacke's force-reduction factor X1 is its
// largest value on τ ≤ 1 (after t_f the area holds and v falls).

/// X1(A, n) in closed form: dF/dτ = 0 where u = τⁿ⁺¹/((n+1)A) = n/(n+2); beyond τ = 1
/// the peak is at the end of the fill.
fn knacke_x1(a: f64, n: f64) -> f64 {
    let u = n / (n + 2.0);
    let tau = (u * (n + 1.0) * a).powf(1.0 / (n + 1.0));
    if tau < 1.0 {
        tau.powf(n) / (1.0 + u).powi(2)
    } else {
        (1.0 + 1.0 / ((n + 1.0) * a)).powi(-2)
    }
}

/// The same opening (n = 2) from a drag area that starts at ε·(CD·S)_s, as decel's stage
/// curve does: S/S_s = ε + (1 − ε)τ², v_s/v = 1 + (ετ + (1 − ε)τ³/3)/A. Returns
/// (S/S_s, v/v_s, F/F_s).
fn pflanz_opening(a: f64, eps: f64, tau: f64) -> (f64, f64, f64) {
    let area = eps + (1.0 - eps) * tau * tau;
    let speed = 1.0 / (1.0 + (eps * tau + (1.0 - eps) * tau.powi(3) / 3.0) / a);
    (area, speed, area * speed * speed)
}

/// The largest F/F_s of `pflanz_opening` on τ ≤ 1 (one maximum: golden-section search).
fn pflanz_peak(a: f64, eps: f64) -> f64 {
    let force = |tau: f64| pflanz_opening(a, eps, tau).2;
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    while hi - lo > 1e-12 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if force(x1) < force(x2) {
            lo = x1;
        } else {
            hi = x2;
        }
    }
    force(hi).max(force(1.0))
}

#[test]
fn knackes_force_reduction_factor_matches_his_chart() {
    // Knacke's X1 chart for n = 2, as digitised from the manual's figure in the public
    // repository AjoAceite777/Parachute-Opening-Shock (X1_Curve_1_N2.txt), read here at
    // five A by log–log interpolation between its neighbouring points. The closed form
    // lies within 5.4 % of them (7.5 % anywhere between A = 0.1 and 10: the chart is a
    // small log–log plot, and its digitised curve even reaches 1 at a finite A): 8 %. A
    // wrong exponent (τⁿ⁺¹/n instead of /(n+1)) moves X1 by 9 % to 24 % for A ≤ 3.
    let chart = [(0.1, 0.1206), (0.3, 0.2760), (1.0, 0.5934), (3.0, 0.8439), (10.0, 0.9718)];
    for (a, x1) in chart {
        let got = knacke_x1(a, 2.0);
        assert!((got / x1 - 1.0).abs() < 0.08, "A = {a}: X1 {got:.4} vs the chart's {x1}");
        // The closed form is the maximum of the force history on τ ≤ 1 (to 1e-12).
        assert!((pflanz_peak(a, 0.0) - got).abs() < 1e-12, "A = {a}");
    }
}

/// The departure of the tether-borne opening load from Pflanz's rigid system, in units of
/// F_s, bounded from the case alone. Forebody m_f and canopy m_p joined by a spring and
/// dashpot of stretch e: T = (m_f/m)·D − μ·ë exactly (μ = m_f·m_p/m), the canopy flies
/// at v_c − (m_f/m)·ė (v_c the centre of mass's speed, m·v̇_c = −D), and e follows T/k.
/// Terms: μ·D̈/k = f̈/ω² while the area grows smoothly; the oscillation a kink in Ḋ
/// starts, at most Δḟ/ω (Ṡ/S = 2/t_f stops at t_f); the canopy's lag 2(m_f/m)·ė/v on its
/// drag; and that lag's drag deficit carried in v_c, 2·Δv_c/v.
struct Tether {
    /// Compliance of the lines at S/S_s = s (their cone opens as the canopy spreads) plus the riser's.
    compliance: Box<dyn Fn(f64) -> f64>,
    reduced_mass: f64,
    share: f64,
    mass: f64,
    full_force: f64,
}

fn tether_departure(a: f64, eps: f64, t_f: f64, v_s: f64, tether: &Tether) -> f64 {
    let n = 4000;
    let dt = t_f / n as f64;
    let at = |i: usize| pflanz_opening(a, eps, i as f64 / n as f64);
    let k_min = 1.0 / (tether.compliance)(1.0);
    let omega = (k_min / tether.reduced_mass).sqrt();
    let stretch = |i: usize| {
        let (s, _, f) = at(i);
        tether.share * f * tether.full_force * (tether.compliance)(s)
    };
    let (mut smooth, mut lag, mut deficit): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 1..n {
        let (_, v, f) = at(i);
        let f_ddot = (at(i + 1).2 - 2.0 * f + at(i - 1).2) / (dt * dt);
        let e_dot = (stretch(i + 1) - stretch(i - 1)) / (2.0 * dt);
        smooth = smooth.max(f_ddot.abs() / (omega * omega));
        lag = lag.max(f * 2.0 * tether.share * e_dot.abs() / (v * v_s));
        // Δ(m·v_c) = ∫ 2·D·(m_f/m)·ė/v dt
        deficit += 2.0 * f * tether.full_force * tether.share * e_dot.abs() / (v * v_s) * dt;
    }
    let (_, v_end, f_end) = at(n);
    let kink = f_end * 2.0 * (1.0 - eps) / (eps + 1.0 - eps) / t_f / omega;
    smooth + kink + lag + 2.0 * deficit / (tether.mass * v_end * v_s)
}

for_integrators!(finite_mass_opening_loads_match_knackes_pflanz_factor);
fn finite_mass_opening_loads_match_knackes_pflanz_factor(kind: IntegratorKind) {
    // RK4 on the stiff tether (about 2400 rad/s on the canopy's 10 kg): 20 µs, ω·dt ≈ 0.05.
    let rk4_dt = 2e-5;
    // The opening case made Pflanz's: no gravity, level flight (the tether pulls along the
    // path, so the altitude and ρ hold), no added mass, no over-inflation, a drag area
    // from 1e-4 of full along decel's stage curve S_s·(ε + (1 − ε)(t/t_f)²), t_f =
    // n·D/v_s, a fixed confluence distance (the canopy does not move along the lines), a
    // stiff damped tether. m = m_f + m_p is Pflanz's mass (the canopy is decelerated too)
    // and the tether carries the share m_f/m of the canopy's drag, so decel's factor is
    // C_x = T_peak·(m/m_f)/F_s. A spans Knacke's curve from the light forebody (peak
    // early, speed falling to a quarter) to the nearly infinite mass (peak at t_f).
    let rho = us1962(3000.0).unwrap().density;
    let (v_s, diameter, fill) = (80.0, 6.0, 14.0);
    let s_s = 0.55 * std::f64::consts::PI / 4.0 * diameter * diameter;
    let t_f = fill * diameter / v_s;
    let f_s = 0.5 * rho * v_s * v_s * s_s;
    let eps = 1e-4;
    let canopy = (78.4532 + 19.6133) / 9.80665; // base(): canopy and lines weights / g0
    let (lines, riser) = ((20.0, 6.0, 1.0e8), (15.0, 1.0e9)); // (count, length, EA), (length, EA)
    let cone = 0.7 * diameter / (2.0 * lines.1);
    let mut rows = Vec::new();
    for a in [0.1, 0.3, 1.0, 3.0, 10.0] {
        let mass = a * s_s * rho * v_s * t_f / 2.0;
        let forebody = mass - canopy;
        let mut c = opening_case(forebody, 0.0);
        c["decelerator"].as_object_mut().unwrap().remove("added_mass");
        set(&mut c, "decelerator.inflation.initial_area", json!(eps * s_s));
        set(&mut c, "decelerator.confluence_distance", json!(5.5));
        set(&mut c, "suspension_lines.load", json!([0.0, lines.2 * 0.1]));
        set(&mut c, "suspension_lines.strain", json!([0.0, 0.1]));
        set(&mut c, "tether.load", json!([0.0, riser.1 * 0.1]));
        set(&mut c, "tether.strain", json!([0.0, 0.1]));
        set(&mut c, "tether.damping_ratio", json!(0.3));
        set(&mut c, "run.t_end", json!(1.2 * t_f));
        let mut m = compile(&c);
        m.gravity = false;
        let r = simulate(&with_integrator(&m, kind, rk4_dt));
        assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
        let cx = r.summary.peak_tension * (mass / forebody) / f_s;
        let x1 = knacke_x1(a, 2.0);
        let tether = Tether {
            compliance: Box::new(move |s: f64| {
                lines.1 / (lines.0 * lines.2 * (1.0 - cone * cone * s)) + riser.0 / riser.1
            }),
            reduced_mass: forebody * canopy / mass,
            share: forebody / mass,
            mass,
            full_force: f_s,
        };
        let departure = tether_departure(a, eps, t_f, v_s, &tether);
        let start = pflanz_peak(a, eps) - x1;
        rows.push((a, mass, x1, cx, start, departure, r.summary.t_peak_tension / t_f));
    }
    eprintln!("A, m [kg], X1 Knacke, C_x decel, C_x − X1, X1(ε) − X1, tether bound, t_peak/t_f");
    for &(a, mass, x1, cx, start, departure, tp) in &rows {
        eprintln!("{a:5} {mass:8.1} {x1:.5} {cx:.5} {:+.2e} {start:+.2e} {departure:.2e} {tp:.4}", cx - x1);
    }
    for &(a, _, x1, cx, start, departure, _) in &rows {
        // The start from ε·S_s is exact (closed form); the tether's terms are first-order
        // estimates: twice them, plus the integrator's 1e-8. Every kind gives the figures
        // printed to their last digit but one (C_x within 1e-6: Radau's working tolerance
        // at rtol 1e-8 is 4.6e-7, RK4's error at 20 µs smaller), far inside the tether's terms.
        let tolerance = start.abs() + 2.0 * departure + 1e-8;
        assert!((cx - x1).abs() <= tolerance, "A = {a}: C_x {cx} vs X1 {x1}: {:e} > {tolerance:e}", cx - x1);
    }
}
