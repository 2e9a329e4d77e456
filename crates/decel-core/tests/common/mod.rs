//! Small verification cases built in code (SI), so each test states exactly what it runs.
#![allow(dead_code)]

use decel_core::case::{Case, IntegratorKind};
use decel_core::model::Model;
use decel_core::simulate::{simulate, simulate_with, Options, RunResult, Summary};
use serde_json::{json, Value};

/// One `#[test]` per integrator kind listed, each named after its kind and calling
/// `name(kind)`, so that a failure names the integrator: `for_integrators!(name);` for all
/// five, `for_integrators!(name: adaptive, dop853, rk4);` (names of `run.integrator`) for
/// some. A kind left out is one the test does not apply to, and the test says why;
/// attributes (`#[ignore = "why"]`) may precede a kind.
#[allow(unused_macros)]
macro_rules! for_integrators {
    ($name:ident) => {
        for_integrators!($name: adaptive, dop853, implicit, auto, rk4);
    };
    ($name:ident: $($(#[$attr:meta])* $kind:ident),+ $(,)?) => {
        mod $name {
            $(
                #[test]
                $(#[$attr])*
                fn $kind() {
                    super::$name($crate::common::kind(stringify!($kind)))
                }
            )+
        }
    };
}

/// The integrator kind of a `run.integrator` name.
pub fn kind(name: &str) -> IntegratorKind {
    serde_json::from_value(json!(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `model` run by `kind`: the adaptive kinds at the model's own rtol and atol, RK4 at the
/// fixed step `rk4_dt` (the test says why that step suffices for what it checks).
pub fn with_integrator(model: &Model, kind: IntegratorKind, rk4_dt: f64) -> Model {
    let mut m = model.clone();
    m.run.integrator = kind;
    if kind == IntegratorKind::Rk4 {
        m.run.dt = Some(rk4_dt);
        m.run.auto_step = false;
    }
    m
}

/// The error per unit step an adaptive kind works to at `rtol`: rtol for the explicit
/// pairs; RADAU5's transformed tolerance 0.1·rtol^(2/3) for Radau IIA (its estimate is of
/// order 3, docs/model.md 10) and for `auto`, which may hand steps to it. RK4 has none (its
/// error is the problem's at its step): tests state their own.
pub fn working_tolerance(kind: IntegratorKind, rtol: f64) -> f64 {
    match kind {
        IntegratorKind::Adaptive | IntegratorKind::Dop853 => rtol,
        IntegratorKind::Implicit | IntegratorKind::Auto => rtol.max(0.1 * rtol.powf(2.0 / 3.0)),
        IntegratorKind::Rk4 => panic!("RK4 has no tolerance: the test states the error at its step"),
    }
}

/// A test's bound on one figure for each kind, each stated and justified in the test.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    pub adaptive: f64,
    pub dop853: f64,
    pub implicit: f64,
    pub rk4: f64,
}

impl Bounds {
    /// The same bound for every kind (a physical figure that the integration error cannot
    /// approach at any kind's settings).
    pub fn all(b: f64) -> Bounds {
        Bounds { adaptive: b, dop853: b, implicit: b, rk4: b }
    }

    /// The bound of `kind`; `auto` is held to Dormand–Prince's while it takes no implicit
    /// step (it is then the adaptive solution) and to Radau's once it does.
    pub fn of(&self, kind: IntegratorKind, summary: &Summary) -> f64 {
        match kind {
            IntegratorKind::Adaptive => self.adaptive,
            IntegratorKind::Auto if summary.implicit_steps == 0 => self.adaptive,
            IntegratorKind::Dop853 => self.dop853,
            IntegratorKind::Implicit | IntegratorKind::Auto => self.implicit,
            IntegratorKind::Rk4 => self.rk4,
        }
    }
}

/// A table of zeros over one-point grids, `[mach][roll][alpha]`.
pub fn zero3() -> Value {
    json!([[[0.0]]])
}

/// A base case: a 1000 kg forebody with no aerodynamics, a 10 kg decelerator with no
/// aerodynamics, on linear lines and tether; everything at 10 km, falling at 50 m/s.
pub fn base() -> Value {
    json!({
        "title": "verification",
        "units": "si",
        "run": { "t_end": 1.0, "output_interval": 0.01, "rtol": 1e-10, "atol": 1e-10 },
        "forebody": {
            "mass": 1000.0,
            "inertia": { "xx": 100.0, "yy": 400.0, "zz": 400.0 },
            "reference_area": 1.0,
            "reference_length": 1.0,
            "tether_point": [0.0, 0.0, 0.0],
            "initial": { "position": [0.0, 0.0, 10000.0], "speed": 50.0, "flight_path_angle": -90.0,
                         "euler": [0.0, 0.0, 0.0] },
            "aero": { "roll": [0.0], "alpha_force": [0.0], "alpha_moment": [0.0], "mach": [0.0],
                      "axisymmetric": true, "CA": zero3(), "CN": zero3(), "Cm": zero3() }
        },
        "decelerator": {
            "nominal_diameter": 4.0,
            "projected_diameter_ratio": 0.7,
            "canopy_weight": 78.4532,
            "lines_weight": 19.6133,
            "inertia": { "xx": 5.0, "yy": 4.0 },
            "confluence_distance": 5.0,
            "aero": { "alpha": [0.0], "mach": [0.0], "CA": [[0.0]], "CN": [[0.0]], "Cm": [[0.0]] },
            "inflation": { "mode": "table", "time": [0.0], "drag_area": [5.0] },
            "initial": { "speed": 50.0, "flight_path_angle": -90.0, "euler": [0.0, -90.0] }
        },
        "suspension_lines": { "count": 10, "length": 6.0, "load": [0.0, 1.0e4], "strain": [0.0, 0.1] },
        "tether": { "count": 1, "unstretched_length": 20.0, "load": [0.0, 1.0e5], "strain": [0.0, 0.1],
                    "damping_ratio": 0.0 }
    })
}

/// Set a value at a dotted path.
pub fn set(case: &mut Value, path: &str, value: Value) {
    let mut node = case;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        node = node.get_mut(*p).unwrap_or_else(|| panic!("no {p} in {path}"));
    }
    node[parts[parts.len() - 1]] = value;
}

pub fn compile(case: &Value) -> Model {
    let c = Case::from_json_str(&case.to_string()).unwrap_or_else(|e| panic!("{e}"));
    Model::compile(&c).unwrap_or_else(|e| panic!("{e}"))
}

/// Series stiffness of the base case's linear lines and tether, the lines on their cone at
/// full open: 1 / (LS/(NS·EA_l·cos²σ) + LTO/(NT·EA_t)), sin σ = Dp/(2 LS).
pub fn base_stiffness(case: &Value) -> f64 {
    let l = &case["suspension_lines"];
    let t = &case["tether"];
    let d = &case["decelerator"];
    let ea = |v: &Value| v["load"][1].as_f64().unwrap() / v["strain"][1].as_f64().unwrap();
    let dp = d["nominal_diameter"].as_f64().unwrap() * d["projected_diameter_ratio"].as_f64().unwrap();
    let ls = l["length"].as_f64().unwrap();
    let cos2 = 1.0 - (dp / (2.0 * ls)).powi(2);
    let c_lines = ls / (l["count"].as_f64().unwrap() * ea(l) * cos2);
    let c_tether = t["unstretched_length"].as_f64().unwrap() / (t["count"].as_f64().unwrap() * ea(t));
    1.0 / (c_lines + c_tether)
}

/// A forebody alone (its decelerator far behind on a slack tether, never taut), no gravity.
pub fn torque_free(rates_deg: [f64; 3], t_end: f64) -> Model {
    let mut c = base();
    set(&mut c, "forebody.inertia", json!({"xx": 300.0, "yy": 400.0, "zz": 600.0}));
    set(&mut c, "forebody.initial.body_rates", json!(rates_deg));
    set(&mut c, "forebody.initial.euler", json!([10.0, 20.0, 30.0]));
    set(&mut c, "tether.initial_elongation", json!(-10.0));
    set(&mut c, "run.t_end", json!(t_end));
    set(&mut c, "run.output_interval", json!(0.5));
    set(&mut c, "run.rtol", json!(1e-12));
    set(&mut c, "run.atol", json!(1e-12));
    let mut m = compile(&c);
    m.gravity = false;
    m
}

/// Two bodies on a linear tether with relative motion across it: many snatch cycles.
pub fn bouncing(gravity: bool) -> Model {
    let mut c = base();
    set(&mut c, "forebody.cg_offset", json!([0.5, 0.1, 0.0]));
    set(&mut c, "forebody.tether_point", json!([2.0, 0.0, 0.3]));
    set(&mut c, "forebody.initial.euler", json!([0.0, 80.0, 0.0]));
    set(&mut c, "forebody.initial.body_rates", json!([5.0, 3.0, -2.0]));
    set(&mut c, "decelerator.initial.speed", json!(45.0));
    set(&mut c, "decelerator.initial.flight_path_angle", json!(-80.0));
    set(&mut c, "tether.initial_elongation", json!(-0.3));
    set(&mut c, "run.t_end", json!(12.0));
    set(&mut c, "run.rtol", json!(1e-12));
    set(&mut c, "run.atol", json!(1e-12));
    let mut m = compile(&c);
    m.gravity = gravity;
    m
}

/// A light payload (1 kg, no drag) under a 10 kg canopy of CD·S = 4 m² at 3 km, falling
/// at `speed`; the tether taut and well damped.
pub fn canopy_and_payload(speed: f64, t_end: f64, output_interval: f64) -> serde_json::Value {
    let mut c = base();
    set(&mut c, "forebody.mass", json!(1.0));
    set(&mut c, "forebody.inertia", json!({"xx": 0.01, "yy": 0.02, "zz": 0.02}));
    set(&mut c, "forebody.initial.position", json!([0.0, 0.0, 3000.0]));
    set(&mut c, "forebody.initial.speed", json!(speed));
    set(&mut c, "decelerator.initial.speed", json!(speed));
    set(
        &mut c,
        "decelerator.aero",
        json!({"alpha": [0.0, 90.0, 180.0], "mach": [0.0],
        "CA": [[1.0, 0.0, -1.0]], "CN": [[0.0, 1.2, 0.0]], "Cm": [[0.0, -0.1, 0.0]]}),
    );
    set(&mut c, "decelerator.inflation.drag_area", json!([4.0]));
    set(&mut c, "tether.load", json!([0.0, 1000.0]));
    set(&mut c, "tether.damping_ratio", json!(0.5));
    set(&mut c, "tether.initial_elongation", json!(0.05));
    set(&mut c, "run.t_end", json!(t_end));
    set(&mut c, "run.output_interval", json!(output_interval));
    c
}

/// The verification cases of tests/physics.rs (conservation over long runs, snatch
/// cycles, the two-mass snatch, the terminal descent), shortened where they are long
/// (tests/integrators.rs runs every integrator on them; examples/run_cost.rs prices them).
pub fn verification_cases() -> Vec<(&'static str, Model)> {
    let mut snatch = base();
    set(&mut snatch, "decelerator.initial.speed", json!(40.0));
    set(&mut snatch, "tether.initial_elongation", json!(-0.5));
    set(&mut snatch, "run.t_end", json!(0.3));
    let mut snatch = compile(&snatch);
    snatch.gravity = false;
    vec![
        ("torque-free", torque_free([20.0, 30.0, 10.0], 20.0)),
        ("snatch cycles", bouncing(false)),
        ("snatch cycles with gravity", bouncing(true)),
        ("two-mass snatch", snatch),
        ("terminal descent", compile(&canopy_and_payload(60.0, 10.0, 0.5))),
    ]
}

/// A smooth run (taut oscillating tether, tumbling forebody) with the given integrator.
pub fn smooth(integrator: &str, dt: f64, rtol: f64) -> RunResult {
    let mut c = base();
    set(&mut c, "forebody.initial.body_rates", json!([10.0, 20.0, 5.0]));
    set(&mut c, "forebody.inertia", json!({"xx": 300.0, "yy": 400.0, "zz": 600.0}));
    // The canopy's drag (about 2.6 kN) holds the tether stretched about 7 cm; starting at
    // 8 cm it oscillates about that and never goes slack.
    set(
        &mut c,
        "decelerator.aero",
        json!({"alpha": [0.0, 90.0, 180.0], "mach": [0.0],
        "CA": [[1.0, 0.0, -1.0]], "CN": [[0.0, 1.2, 0.0]], "Cm": [[0.0, -0.1, 0.0]]}),
    );
    set(&mut c, "tether.initial_elongation", json!(0.08));
    set(&mut c, "run.t_end", json!(1.0));
    set(&mut c, "run.output_interval", json!(0.25));
    set(&mut c, "run.integrator", json!(integrator));
    set(&mut c, "run.dt", json!(dt));
    set(&mut c, "run.rtol", json!(rtol));
    set(&mut c, "run.atol", json!(rtol));
    let r = simulate(&compile(&c));
    assert!(!r.events.iter().any(|e| e.kind == "slack"), "the tether must stay taut for a smooth solution");
    r
}

/// Largest difference of the states at the output rows, per component relative to the
/// component's largest magnitude over the run (at least 1): how integrators are compared
/// (tests/integrators.rs, examples/dop853_cost.rs).
pub fn difference(r: &RunResult, reference: &RunResult) -> f64 {
    assert_eq!(r.history.states.len(), reference.history.states.len());
    let n = reference.history.states[0].len();
    let scale: Vec<f64> =
        (0..n).map(|i| reference.history.states.iter().map(|y| y[i].abs()).fold(1.0, f64::max)).collect();
    r.history
        .states
        .iter()
        .zip(&reference.history.states)
        .flat_map(|(a, b)| a.iter().zip(b).zip(&scale).map(|((x, y), s)| (x - y).abs() / s))
        .fold(0.0, f64::max)
}

/// `model` run with `kind` at rtol = atol = `rtol`, its states kept; it must not fail.
pub fn with(model: &Model, kind: IntegratorKind, rtol: f64) -> RunResult {
    let mut m = model.clone();
    m.run.integrator = kind;
    m.run.rtol = rtol;
    m.run.atol = rtol;
    let r = simulate_with(&m, &Options { record_states: true, ..Default::default() });
    assert!(r.summary.error.is_none(), "{kind:?}: {:?}", r.summary.error);
    r
}
