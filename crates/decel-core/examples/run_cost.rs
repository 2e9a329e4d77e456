//! What a run costs beyond its derivatives: for the sample problem (adaptive and RK4) and
//! every verification case (tests/common's `verification_cases`, at the tolerance the
//! integrator tests use them at), wall time / (derivative evaluations × the cost of one
//! derivative of that case along its own path: at its output rows' states and modes,
//! which cost more than the initial state when a tether is taut or a canopy fills), best
//! of N runs: with its history's columns computed, with
//! them deferred (the run records its rows' states; Python's default), and summary only
//! (as Python's studies run it: its last row's columns deferred as well).
//!
//!     cargo run --release --example run_cost [runs]
//!
//! Instruction counts under `valgrind --tool=callgrind`, which do not depend on the
//! machine's load: `run_cost callgrind NAME` runs case NAME (a substring) once, then as
//! many derivatives as it took at its initial state, and as many again along its path (at
//! its output rows' states and modes in turn), each in its own function; the ratio is the
//! inclusive count of `run_once` over that of `derivatives_on_path` (or of `derivatives`,
//! the cost at the start, as bench_core.py times it); a third argument `deferred` or
//! `summary` selects those runs:
//!
//!     valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/run_cost callgrind sample
//!     callgrind_annotate --inclusive=yes cg.out | grep -E 'run_once|derivatives'
//!
//! `run_cost fingerprint` prints, per case and row mode, a hash of everything a run
//! produced but its wall time (summary, events, rows' times, states and angles, history),
//! to check that a speed change left the results bit for bit.

#[path = "../tests/common/mod.rs"]
#[allow(dead_code)]
mod common;

use decel_core::case::{Case, IntegratorKind};
use decel_core::dynamics::derivative;
use decel_core::model::Model;
use decel_core::simulate::{initial_modes, initial_state, simulate_with, Options, RunResult};
use std::hint::black_box;
use std::time::Instant;

/// `n` derivative evaluations of a model at its initial state.
#[inline(never)]
fn derivatives(model: &Model, n: u64) {
    let y = initial_state(model);
    let mut dy = vec![0.0; y.len()];
    let disc = initial_modes(model).expect("the case starts");
    let t0 = model.run.t_start;
    for i in 0..n {
        derivative(black_box(model), &disc, t0 + 1e-12 * i as f64, black_box(&y), &mut dy).expect("in range");
    }
}

/// The rows of a run (a second run, outside `run_once`'s count).
#[inline(never)]
fn path_of(model: &Model) -> RunResult {
    simulate_with(model, &Options { defer_columns: true, ..Default::default() })
}

/// `n` derivative evaluations along a run's path: at its output rows' states and modes in
/// turn (a tether taut or slack, a canopy filling or open, as the run met them).
#[inline(never)]
fn derivatives_on_path(model: &Model, rows: &decel_core::simulate::Rows, n: u64) {
    let mut dy = vec![0.0; rows.state(0).len()];
    for i in 0..n as usize {
        let j = i % rows.len();
        derivative(black_box(model), rows.modes(j), rows.t[j], black_box(rows.state(j)), &mut dy).expect("in range");
    }
}

/// Seconds per derivative evaluation along the run's path, best of a few batches.
fn derivative_seconds(model: &Model) -> f64 {
    let n = 100_000;
    let path = path_of(model);
    (0..5)
        .map(|_| {
            let start = Instant::now();
            derivatives_on_path(model, &path.rows, n);
            start.elapsed().as_secs_f64() / n as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// How a run keeps its rows.
#[derive(Clone, Copy)]
enum Rows {
    Columns,
    Deferred,
    /// Summary only as a study runs it (Python's `history=False`): its one row's columns
    /// deferred too, never computed (they cost a layout of ~100 names and columns, 62 k
    /// instructions, a tenth of the two-mass snatch's run).
    SummaryOnly,
}

#[inline(never)]
fn run_once(model: &Model, rows: Rows) -> RunResult {
    let options = Options {
        summary_only: matches!(rows, Rows::SummaryOnly),
        defer_columns: !matches!(rows, Rows::Columns),
        ..Default::default()
    };
    simulate_with(black_box(model), &options)
}

/// The priced runs: the sample (adaptive at its rtol 1e-8, RK4 at 1 ms) and the
/// verification cases with Dormand–Prince at rtol 1e-8, as tests/integrators.rs runs them.
fn cases() -> Vec<(String, Model)> {
    let case = Case::from_toml_str(include_str!("../../../examples/srb_drogue.toml")).expect("the sample parses");
    let sample = Model::compile(&case).expect("the sample compiles");
    let mut rk4 = sample.clone();
    rk4.run.integrator = IntegratorKind::Rk4;
    rk4.run.dt = Some(1e-3);
    let mut out = vec![("sample, adaptive rtol 1e-8".to_string(), sample), ("sample, rk4 dt 1 ms".to_string(), rk4)];
    for (name, mut m) in common::verification_cases() {
        m.run.integrator = IntegratorKind::Adaptive;
        m.run.rtol = 1e-8;
        m.run.atol = 1e-8;
        out.push((format!("{name}, adaptive rtol 1e-8"), m));
    }
    out
}

/// A hash of everything a run produced but its wall time.
fn fingerprint(r: &RunResult) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let mut summary = r.summary.clone();
    summary.wall_seconds = 0.0;
    format!("{summary:?}{:?}", r.events).hash(&mut h);
    for i in 0..r.rows.len() {
        r.rows.t[i].to_bits().hash(&mut h);
        r.rows.state(i).iter().chain(&r.rows.signed[i]).for_each(|v| v.to_bits().hash(&mut h));
        format!("{:?}", r.rows.modes(i)).hash(&mut h);
    }
    r.history.columns.iter().flatten().for_each(|v| v.to_bits().hash(&mut h));
    h.finish()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("fingerprint") {
        for (name, model) in cases() {
            let mut line = format!("{name:44}");
            for rows in [Rows::Columns, Rows::Deferred, Rows::SummaryOnly] {
                let r = run_once(&model, rows);
                line += &format!(" {:5} {:016x}", r.summary.rhs_evaluations, fingerprint(&r));
            }
            println!("{line}");
        }
        return;
    }
    if args.get(1).map(String::as_str) == Some("callgrind") {
        let only = args.get(2).expect("callgrind NAME");
        let (name, model) = cases().into_iter().find(|(n, _)| n.contains(only.as_str())).expect("a case of that name");
        let rows = match args.get(3).map(String::as_str) {
            Some("summary") => Rows::SummaryOnly,
            Some("deferred") => Rows::Deferred,
            _ => Rows::Columns,
        };
        let r = run_once(&model, rows);
        derivatives(&model, r.summary.rhs_evaluations);
        let path = path_of(&model);
        derivatives_on_path(&model, &path.rows, r.summary.rhs_evaluations);
        println!("{name}: {} evaluations", r.summary.rhs_evaluations);
        return;
    }
    let runs: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    println!("wall / (evaluations x one derivative on the case's path), best of {runs} runs; target <= 1.25");
    for (name, model) in cases() {
        let cost = derivative_seconds(&model);
        let mut line = format!("{name:44} {:4.0} ns/rhs", cost * 1e9);
        for (rows, what) in [(Rows::Columns, "columns"), (Rows::Deferred, "deferred"), (Rows::SummaryOnly, "summary")] {
            let (mut best, mut evals) = (f64::INFINITY, 0);
            for _ in 0..runs {
                let r = run_once(&model, rows);
                best = best.min(r.summary.wall_seconds);
                evals = r.summary.rhs_evaluations;
            }
            line += &format!("  {what}: {:7.3} ms {:5.2} x", best * 1e3, best / (evals as f64 * cost));
        }
        println!("{line}");
    }
}
