//! Several decelerators, triggers, deployment, release, jettison and clusters (model.md 13).

#[macro_use]
mod common;

use common::{base, compile, set, with_integrator, Bounds};
use decel_core::case::{Case, IntegratorKind};
use decel_core::dynamics::{angular_momentum, linear_momentum, mechanical_energy};
use decel_core::frames::Vec3;
use decel_core::model::Model;
use decel_core::simulate::{simulate, simulate_with, Options, RunResult};
use serde_json::{json, Value};

const SAMPLE: &str = include_str!("../../../examples/srb_drogue.toml");

/// The one-decelerator form of `case` rewritten as `[[decelerators]]` with one entry.
fn to_array_form(case: &Value, name: &str) -> Value {
    let mut c = case.clone();
    let obj = c.as_object_mut().unwrap();
    let mut d = obj.remove("decelerator").unwrap();
    d["name"] = json!(name);
    d["suspension_lines"] = obj.remove("suspension_lines").unwrap();
    d["tether"] = obj.remove("tether").unwrap();
    obj.insert("decelerators".into(), json!([d]));
    c
}

fn col<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    r.history.column(name).unwrap_or_else(|| panic!("no column {name}: {:?}", r.history.names))
}

fn ok(r: &RunResult) {
    assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
}

fn event_time(r: &RunResult, kind: &str, prefix: &str) -> f64 {
    r.events
        .iter()
        .find(|e| e.kind == kind && e.detail.starts_with(prefix))
        .unwrap_or_else(|| panic!("no {kind} event of {prefix}: {:?}", r.events))
        .t
}

for_integrators!(array_form_gives_the_old_forms_history_bit_for_bit);
fn array_form_gives_the_old_forms_history_bit_for_bit(kind: IntegratorKind) {
    // The same kind on both forms: bit for bit whatever the kind (RK4 at 1 ms, the sample's
    // step in the other tests).
    let rk4_dt = 1e-3;
    let sample: Value = serde_json::to_value(toml::from_str::<toml::Value>(SAMPLE).unwrap()).unwrap();
    for case in [sample, base()] {
        let old = simulate(&with_integrator(&compile(&case), kind, rk4_dt));
        let new = simulate(&with_integrator(&compile(&to_array_form(&case, "drogue")), kind, rk4_dt));
        ok(&old);
        assert_eq!(old.history.names, new.history.names, "a one-decelerator case keeps today's columns");
        assert!(old.history.rows() > 10);
        for (name, (a, b)) in old.history.names.iter().zip(old.history.columns.iter().zip(&new.history.columns)) {
            // Bit for bit: the same floating-point operations in the same order.
            assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "column {name} differs");
        }
        let kinds = |r: &RunResult| r.events.iter().map(|e| (e.t.to_bits(), e.kind)).collect::<Vec<_>>();
        assert_eq!(kinds(&old), kinds(&new));
        assert_eq!(old.summary.peak_tension.to_bits(), new.summary.peak_tension.to_bits());
    }
}

/// A base canopy with drag (CA = 1 on the drag area) and a damped tether, attached at `attach`.
fn canopy(name: &str, attach: [f64; 3], canopy_weight: f64, drag_area: f64) -> Value {
    let b = base();
    let mut d = b["decelerator"].clone();
    d["name"] = json!(name);
    d["attach"] = json!(attach);
    d["canopy_weight"] = json!(canopy_weight);
    d["lines_weight"] = json!(0.0);
    d["aero"]["CA"] = json!([[1.0]]);
    d["inflation"]["drag_area"] = json!([drag_area]);
    d["suspension_lines"] = b["suspension_lines"].clone();
    d["tether"] = b["tether"].clone();
    d["tether"]["damping_ratio"] = json!(0.3);
    d
}

fn with_decelerators(decs: Vec<Value>) -> Value {
    let mut c = base();
    let obj = c.as_object_mut().unwrap();
    for k in ["decelerator", "suspension_lines", "tether"] {
        obj.remove(k);
    }
    obj.insert("decelerators".into(), Value::Array(decs));
    c
}

for_integrators!(two_canopies_side_by_side_share_the_load_of_one_twice_as_large);
fn two_canopies_side_by_side_share_the_load_of_one_twice_as_large(kind: IntegratorKind) {
    // RK4: 2 ms, a 50th of the tethers' 0.1 s period: the mirror holds to rounding on any
    // kind (the same operations on both sides), the settled load is physics.
    let rk4_dt = 2e-3;
    // Side by side at y = ±1 m on a forebody with no aerodynamics, falling near the pair's
    // terminal speed: symmetric about the x–z plane.
    let mut pair = with_decelerators(vec![
        canopy("left", [0.0, 1.0, 0.0], 98.0665, 5.0),
        canopy("right", [0.0, -1.0, 0.0], 98.0665, 5.0),
    ]);
    let mut one = with_decelerators(vec![canopy("both", [0.0, 0.0, 0.0], 2.0 * 98.0665, 10.0)]);
    for c in [&mut pair, &mut one] {
        set(c, "run.t_end", json!(12.0));
        set(c, "run.output_interval", json!(0.05));
        set(c, "run.rtol", json!(1e-9));
        for d in c["decelerators"].as_array_mut().unwrap() {
            d["initial"]["speed"] = json!(60.0);
        }
        c["forebody"]["initial"]["speed"] = json!(60.0);
    }
    let rp = simulate(&with_integrator(&compile(&pair), kind, rk4_dt));
    let r1 = simulate(&with_integrator(&compile(&one), kind, rk4_dt));
    ok(&rp);
    ok(&r1);
    let (left, right) = (col(&rp, "left.tension"), col(&rp, "right.tension"));
    let scale = left.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let asym = left.iter().zip(right).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    // Mirror images: equal to rounding, relative to the largest tension.
    assert!(asym <= 1e-9 * scale, "left and right differ by {asym:.3e} N of {scale:.3e} N");
    // Once settled (the damped snatch has decayed over 12 s), the pair carries what one
    // canopy of twice the drag area and mass carries: 1e-4 of the load (their lines lean
    // by the 2 m spacing over 26 m, a cosine within 1.5e-3 of one, on both sides alike).
    let total = left.last().unwrap() + right.last().unwrap();
    let single = *col(&r1, "tension").last().unwrap();
    let rel = (total - single).abs() / single;
    eprintln!("settled: pair {total:.6} N, one canopy {single:.6} N, relative {rel:.3e}");
    assert!(rel < 1e-3, "pair {total} N vs one canopy {single} N");
    let tt = *col(&rp, "tension_total").last().unwrap();
    assert!((tt - total).abs() < 2e-3 * total, "tension_total {tt} vs the sum {total}");
    assert_eq!(rp.summary.decelerators.len(), 2);
    assert!(rp.summary.peak_tension_of == "left" || rp.summary.peak_tension_of == "right");
}

/// "a", the base decelerator attached from the start, and "b", its copy stowed at
/// [1, 0, 0.5] m and ejected at 0.1 s at 30 m/s, its pack without drag paying out 26 m of
/// lines and riser against `restraint` N (its confluence at LS: no elongation at line stretch).
fn attached_and_pack(restraint: f64) -> Value {
    let mut a = base()["decelerator"].clone();
    a["name"] = json!("a");
    a["suspension_lines"] = base()["suspension_lines"].clone();
    a["tether"] = base()["tether"].clone();
    let mut b = a.clone();
    b["name"] = json!("b");
    b["attach"] = json!([1.0, 0.0, 0.5]);
    b["deploy"] = json!({ "time": 0.1 });
    b.as_object_mut().unwrap().remove("initial");
    b["confluence_distance"] = json!(6.0);
    b["deployment"] = json!({ "ejection_speed": 30.0, "pack_drag_area": 0.0, "restraint_force": restraint });
    with_decelerators(vec![a, b])
}

/// A conservative model: no aerodynamics, no damping, no gravity, constant areas.
fn conservative(case: &Value) -> Model {
    let mut m = compile(case);
    m.gravity = false;
    m
}

for_integrators!(momentum_is_conserved_across_deployment_release_and_jettison);
fn momentum_is_conserved_across_deployment_release_and_jettison(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 1e-4;
    // "a" attached from the start and released at 1.8 s; "b" ejected at 0.1 s with a pack
    // that pays out 26 m of lines and riser against 100 N; a 100 kg part jettisoned at 0.5 s
    // off the c.g. The forebody spins.
    let mut case = attached_and_pack(100.0);
    case["decelerators"][0]["release"] = json!({ "time": 1.8 });
    set(&mut case, "run.t_end", json!(2.5));
    set(&mut case, "forebody.initial.body_rates", json!([20.0, -10.0, 5.0]));
    // Near the origin, so the angular momentum about it is not dominated by r × p.
    set(&mut case, "forebody.initial.position", json!([0.0, 0.0, 0.0]));
    set(&mut case, "run.min_altitude", json!(-4000.0));
    case["forebody"]["cg_offset"] = json!([0.3, 0.0, 0.0]);
    case["forebody"]["jettison"] = json!([{ "name": "nozzle", "trigger": { "time": 0.5 }, "mass": 100.0,
        "part_cg": [-1.0, 0.2, 0.1], "part_inertia": { "xx": 5.0, "yy": 8.0, "zz": 8.0 } }]);
    let m = with_integrator(&conservative(&case), kind, rk4_dt);
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    ok(&r);
    for (kind, who) in [("deploy", "b"), ("line_stretch", "b"), ("release", "a"), ("jettison", "nozzle")] {
        event_time(&r, kind, who);
    }
    let t = col(&r, "t");
    let (states, disc) = (&r.history.states, &r.history.discrete);
    let t_release = event_time(&r, "release", "a");
    let t_jettison = event_time(&r, "jettison", "nozzle");
    let t_stretch = event_time(&r, "line_stretch", "b");
    assert!(t_stretch > 0.5 && t_stretch < t_release, "line stretch at {t_stretch}");
    // The parts that left carry their momentum off unchanged (no force acts on them);
    // before they leave, they are in the state.
    let departed = |ti: f64| {
        let [p, h] = r.departed_momentum;
        let mut out = [Vec3::zeros(); 2];
        if ti >= t_jettison && ti < t_release {
            // Only the jettisoned part has left: recompute its share from the run's totals.
            out = part_share(&m, &r, t_jettison);
        } else if ti >= t_release {
            out = [p, h];
        }
        out
    };
    let p0 = linear_momentum(&m, &disc[0], &states[0]);
    let h0 = angular_momentum(&m, &disc[0], t[0], &states[0]);
    let (mut dp, mut dh) = (0.0_f64, 0.0_f64);
    for ((y, d), &ti) in states.iter().zip(disc).zip(t) {
        let [pd, hd] = departed(ti);
        dp = dp.max((linear_momentum(&m, d, y) + pd - p0).norm() / p0.norm());
        dh = dh.max((angular_momentum(&m, d, ti, y) + hd - h0).norm() / h0.norm());
    }
    eprintln!("relative drift: linear {dp:.3e}, angular {dh:.3e}");
    // At rtol 1e-10, measured (linear, angular): Dormand–Prince (auto stays on it) 2.8e-12,
    // 5.0e-10; DOP853 1.9e-11, 5.9e-9 (its global error runs about ten times Dormand–
    // Prince's at one rtol on these spinning bodies, as in tests/physics.rs); Radau IIA
    // 8.3e-10, 1.6e-7 (its working tolerance 0.1·rtol^(2/3) = 2.2e-8; the linear momentum,
    // kept exactly by the Runge–Kutta formula, drifts by what the simplified Newton
    // iteration leaves); RK4 at 0.1 ms 6e-15, 1.1e-13. Bounds 2–12 times those. A part
    // leaving with the wrong momentum (its own c.g. velocity, the r × p about O) moves
    // these by its share, 10 % of the mass: orders above the loosest.
    let (bp, bh) = (
        Bounds { adaptive: 1e-9, dop853: 1e-9, implicit: 1e-8, rk4: 1e-9 }.of(kind, &r.summary),
        Bounds { adaptive: 1e-9, dop853: 3e-8, implicit: 1e-6, rk4: 1e-9 }.of(kind, &r.summary),
    );
    assert!(dp < bp, "linear momentum drifts by {dp:.3e}");
    assert!(dh < bh, "angular momentum drifts by {dh:.3e}");
}

/// The jettisoned part's momentum: the whole's momentum just before the jettison less the
/// state's just after (the state itself does not jump at a jettison).
fn part_share(m: &Model, r: &RunResult, tj: f64) -> [Vec3; 2] {
    let t = col(r, "t");
    let i = t.iter().position(|&x| x == tj).expect("a row at the jettison");
    let (y, d_after) = (&r.history.states[i], &r.history.discrete[i]);
    let mut d_before = *d_after;
    d_before.forebody = r.history.discrete[i - 1].forebody;
    let p = linear_momentum(m, &d_before, y) - linear_momentum(m, d_after, y);
    let h = angular_momentum(m, &d_before, tj, y) - angular_momentum(m, d_after, tj, y);
    [p, h]
}

for_integrators!(energy_is_conserved_between_events_when_nothing_dissipates);
fn energy_is_conserved_between_events_when_nothing_dissipates(kind: IntegratorKind) {
    // RK4's step: see the figures below.
    let rk4_dt = 1e-4;
    // The pack without restraint or drag: nothing dissipates between the events, and the
    // ejection and line stretch change the energy only at their instants.
    let mut case = attached_and_pack(0.0);
    set(&mut case, "run.t_end", json!(2.0));
    set(&mut case, "forebody.initial.body_rates", json!([20.0, -10.0, 5.0]));
    let m = with_integrator(&conservative(&case), kind, rk4_dt);
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    ok(&r);
    let t = col(&r, "t");
    let cuts: Vec<f64> = r
        .events
        .iter()
        .filter(|e| matches!(e.kind, "deploy" | "line_stretch") && e.detail.starts_with("b: "))
        .map(|e| e.t)
        .collect();
    assert_eq!(cuts.len(), 2, "{:?}", r.events);
    let segment = |ti: f64| cuts.iter().filter(|&&c| ti >= c).count();
    let mut worst = 0.0_f64;
    let mut start: Option<(usize, f64)> = None;
    for ((y, d), &ti) in r.history.states.iter().zip(&r.history.discrete).zip(t) {
        let e = mechanical_energy(&m, d, ti, y);
        match start {
            Some((s, e0)) if s == segment(ti) => worst = worst.max(((e - e0) / e0).abs()),
            _ => start = Some((segment(ti), e)),
        }
    }
    eprintln!("energy drift within segments: {worst:.3e}");
    // rtol 1e-10 over a few hundred steps. Measured Dormand–Prince (auto stays on it)
    // 3.9e-12, DOP853 1.3e-12, Radau IIA 7.7e-11 (its working tolerance 2.2e-8), RK4 at
    // 0.1 ms 2.2e-13: 1e-8 holds every kind, 130 times the loosest (Radau's).
    assert!(worst < 1e-8, "energy drifts by {worst:.3e}");
}

for_integrators!(triggers_fire_at_their_located_times);
fn triggers_fire_at_their_located_times(kind: IntegratorKind) {
    // RK4: 1 ms; its Hermite dense output, of order 4, puts the altitude within far less
    // than 1e-6 m of its steps' (z changes smoothly at 50 m/s).
    let rk4_dt = 1e-3;
    // Falling from 10 km: "b" deploys when O falls through 9,950 m; "c" at t = 0.37 s;
    // the part goes 0.25 s after b's deployment.
    let mut a = canopy("a", [0.0, 0.0, 0.0], 98.0665, 5.0);
    a["tether"]["damping_ratio"] = json!(0.0);
    let mut b = a.clone();
    b["name"] = json!("b");
    b["deploy"] = json!({ "altitude": 9950.0 });
    b.as_object_mut().unwrap().remove("initial");
    let mut c = b.clone();
    c["name"] = json!("c");
    c["attach"] = json!([0.0, 5.0, 0.0]);
    c["deploy"] = json!({ "time": 0.37 });
    let mut case = with_decelerators(vec![a, b, c]);
    set(&mut case, "run.t_end", json!(2.0));
    case["forebody"]["jettison"] =
        json!([{ "name": "cap", "trigger": { "event": "b.deploy", "delay": 0.25 }, "mass": 10.0 }]);
    let m = with_integrator(&compile(&case), kind, rk4_dt);
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    ok(&r);
    let tb = event_time(&r, "deploy", "b");
    // The deployment's row, or the row of an event within 1e-12 s after it, which replaces
    // it (rows.rs; Radau puts b's tether taut 5e-13 s after its deployment; z moves 3e-11 m).
    let i = col(&r, "t").iter().position(|&t| t >= tb && t - tb <= 1e-12).unwrap();
    let z = col(&r, "z")[i];
    // Located on the dense output to near machine precision; the dense output itself is
    // good to the integrator's tolerance (1e-10 relative of 10 km: 1e-6 m).
    assert!((z - 9950.0).abs() < 1e-6, "deployed at z = {z}");
    assert!(tb > 0.5 && tb < 1.5);
    assert_eq!(event_time(&r, "deploy", "c"), 0.37);
    let tj = event_time(&r, "jettison", "cap");
    assert!((tj - (tb + 0.25)).abs() < 1e-12, "jettison at {tj}, deploy at {tb}");
    let s = &r.summary.decelerators;
    assert_eq!(s[1].t_deploy, Some(tb));
    assert_eq!(s[1].t_line_stretch, Some(tb), "without a pack it appears at line stretch");
    assert_eq!(r.summary.jettisons[0].1, Some(tj));
    // Blank while stowed, then present.
    let xb = col(&r, "b.xp");
    assert!(xb[0].is_nan() && xb.last().unwrap().is_finite());
}

for_integrators!(terminal_descent_under_a_cluster_lands_at_the_analytic_speed);
fn terminal_descent_under_a_cluster_lands_at_the_analytic_speed(kind: IntegratorKind) {
    // RK4: 2 ms, a 50th of the tethers' period; the bound is physics (0.5 %).
    let rk4_dt = 2e-3;
    // Three canopies of 15 m² each, cluster efficiency 0.9, in contact when they touch, on
    // a 1000 kg forebody without drag, started near terminal speed 1.2 km up and ended at
    // the sea-level floor.
    let r0 = 2.0;
    let attach = |k: f64| {
        let a = std::f64::consts::TAU * k / 3.0;
        [r0 * a.cos(), r0 * a.sin(), 0.0]
    };
    let mut decs = Vec::new();
    for k in 0..3 {
        let mut d = canopy(&format!("main_{}", k + 1), attach(k as f64), 98.0665, 15.0);
        d["cluster"] = json!("mains");
        d["cluster_efficiency"] = json!(0.9);
        d["contact"] = json!({ "stiffness": 1e4, "damping_ratio": 0.5 });
        d["initial"]["speed"] = json!(21.0);
        decs.push(d);
    }
    let mut case = with_decelerators(decs);
    set(&mut case, "run.t_end", json!(100.0));
    set(&mut case, "run.min_altitude", json!(0.0));
    set(&mut case, "run.output_interval", json!(0.5));
    case["forebody"]["initial"]["position"] = json!([0.0, 0.0, 1200.0]);
    case["forebody"]["initial"]["speed"] = json!(21.0);
    let m = with_integrator(&compile(&case), kind, rk4_dt);
    let r = simulate(&m);
    ok(&r);
    let impact = r.summary.impact.expect("the run ends at the floor");
    let w = (m.forebody.mass + 3.0 * 10.0) * decel_core::atmosphere::gravity(0.0);
    let rho = decel_core::atmosphere::us1962(0.0).unwrap().density;
    let expected = (2.0 * w / (rho * 0.9 * 45.0)).sqrt();
    let rel = (impact.speed - expected).abs() / expected;
    eprintln!("impact {:.4} m/s, analytic {expected:.4} m/s, relative {rel:.2e}", impact.speed);
    // 0.5 %: the descent is quasi-steady; the density grows by 1e-4 per metre, so the
    // canopies decelerate by v²·|ρ'|/(2ρ) ≈ 0.02 m/s² and fall ~0.1 % faster than terminal.
    assert!(rel < 5e-3);
    assert!(impact.vertical_speed > 0.99 * impact.speed);
    assert!(impact.drift < 1.0 && impact.t > 20.0);
}

fn issues(case: &Value) -> String {
    match Case::from_json_str(&case.to_string()) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_sequences_are_refused_with_their_key_paths() {
    let two = || {
        let mut b = canopy("b", [0.0, 2.0, 0.0], 98.0665, 5.0);
        b["deploy"] = json!({ "time": 0.5 });
        with_decelerators(vec![canopy("a", [0.0, 0.0, 0.0], 98.0665, 5.0), b])
    };
    // (what, the edit making it bad, the message expected)
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "duplicate name",
            Box::new(|c| c["decelerators"][1]["name"] = json!("a")),
            "decelerators[1].name: duplicate name",
        ),
        (
            "unknown decelerator",
            Box::new(|c| c["decelerators"][1]["deploy"] = json!({ "event": "drogue.full_open" })),
            "decelerators[1].deploy.event: \"drogue.full_open\": no decelerator",
        ),
        (
            "unknown event",
            Box::new(|c| c["decelerators"][1]["deploy"] = json!({ "event": "a.opened" })),
            "decelerators[1].deploy.event: \"a.opened\": unknown event",
        ),
        (
            "two conditions",
            Box::new(|c| c["decelerators"][1]["deploy"] = json!({ "time": 1.0, "altitude": 5.0 })),
            "decelerators[1].deploy: give exactly one",
        ),
        (
            "release before deployment",
            Box::new(|c| c["decelerators"][1]["release"] = json!({ "time": 0.2 })),
            "decelerators[1].release: at t = 0.2 s, not after its deployment",
        ),
        (
            "cycle",
            Box::new(|c| {
                c["decelerators"][1]["deploy"] = json!({ "event": "a.release" });
                c["decelerators"][0]["release"] = json!({ "event": "b.line_stretch" });
            }),
            "the triggers form a cycle",
        ),
        (
            "negative mass",
            Box::new(|c| {
                c["forebody"]["jettison"] = json!([{ "name": "all", "trigger": { "time": 1.0 }, "mass": 1000.0 }])
            }),
            "forebody.jettison[0].mass: removes",
        ),
        (
            "inertia not positive definite",
            Box::new(
                |c| c["forebody"]["jettison"] = json!([{ "name": "big", "trigger": { "time": 1.0 }, "mass": 10.0, "part_inertia": { "xx": 200.0, "yy": 10.0, "zz": 10.0 } }]),
            ),
            "forebody.jettison[0].part_inertia: leaves an inertia that is not positive definite",
        ),
        (
            "coincident cluster",
            Box::new(|c| {
                for k in 0..2 {
                    c["decelerators"][k]["cluster"] = json!("mains");
                    c["decelerators"][k]["attach"] = json!([0.0, 0.0, 0.0]);
                    c["decelerators"][k]["contact"] = json!({ "stiffness": 1e4 });
                }
            }),
            "decelerators[1].attach: coincides with a's in cluster \"mains\" with contact",
        ),
        (
            "missing name",
            Box::new(|c| {
                c["decelerators"][0].as_object_mut().unwrap().remove("name");
            }),
            "decelerators[0].name: missing",
        ),
        (
            "both forms",
            Box::new(|c| c["decelerator"] = base()["decelerator"].clone()),
            "decelerators: give [decelerator] or [[decelerators]], not both",
        ),
        (
            "no initial",
            Box::new(|c| {
                c["decelerators"][0].as_object_mut().unwrap().remove("initial");
            }),
            "decelerators[0].initial: missing",
        ),
    ];
    for (what, edit, expected) in cases {
        let mut c = two();
        edit(&mut c);
        let msg = issues(&c);
        assert!(msg.contains(expected), "{what}: expected {expected:?} in\n{msg}");
    }
    // The untouched case is valid.
    Case::from_json_str(&two().to_string()).unwrap();
}
