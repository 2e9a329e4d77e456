//! The core's cost on the peer benchmark's descent (benchmarks/peer_descent.json, the case
//! benchmarks/peer_rocketpy.py flies against RocketPy): for each integrator, steps
//! (implicit of them), rejected steps, derivative evaluations, Jacobians, the time to the
//! floor and the best wall time of N runs, with its history and summary only.
//!
//!     cargo run --release --example peer_cost [runs]
//!
//! Instruction counts (independent of the machine's load): `peer_cost callgrind KIND
//! [deferred|summary]` runs the case once with integrator KIND (auto, implicit, adaptive,
//! dop853), its history computed, deferred (the rows' states kept, as Python's
//! `decel.simulate` runs it) or summary only:
//!
//!     valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/peer_cost callgrind auto deferred
//!     callgrind_annotate --inclusive=yes cg.out | head -40

use decel_core::case::{Case, IntegratorKind};
use decel_core::model::Model;
use decel_core::simulate::{simulate_with, Options, RunResult};
use std::hint::black_box;

/// The benchmark's case with integrator `kind` (its rtol as the script's default).
fn model(kind: &str) -> Model {
    let case = Case::from_json_str(include_str!("../../../benchmarks/peer_descent.json")).expect("the case parses");
    let mut m = Model::compile(&case).expect("the case compiles");
    m.run.integrator = match kind {
        "auto" => IntegratorKind::Auto,
        "implicit" => IntegratorKind::Implicit,
        "adaptive" => IntegratorKind::Adaptive,
        "dop853" => IntegratorKind::Dop853,
        other => panic!("unknown integrator {other}"),
    };
    m
}

#[inline(never)]
fn run_once(model: &Model, summary_only: bool, defer_columns: bool) -> RunResult {
    simulate_with(black_box(model), &Options { summary_only, defer_columns, ..Default::default() })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("callgrind") {
        let kind = args.get(2).map(String::as_str).unwrap_or("auto");
        let rows = args.get(3).map(String::as_str);
        let r = run_once(&model(kind), rows == Some("summary"), rows == Some("deferred"));
        let s = &r.summary;
        println!(
            "{kind}: {} steps ({} implicit), {} rhs, {} Jacobians",
            s.steps, s.implicit_steps, s.rhs_evaluations, s.jacobians
        );
        return;
    }
    let runs: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    println!("peer descent, best of {runs} runs");
    for kind in ["auto", "implicit", "dop853"] {
        let m = model(kind);
        let mut line = String::new();
        for summary_only in [false, true] {
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..runs {
                let r = run_once(&m, summary_only, false);
                best = best.min(r.summary.wall_seconds);
                last = Some(r);
            }
            let s = last.expect("at least one run").summary;
            if line.is_empty() {
                line = format!(
                    "{kind:9} {:5} steps ({:3} implicit), {:3} rejected, {:6} rhs, {:2} Jacobians, floor {:.4} s",
                    s.steps, s.implicit_steps, s.rejected_steps, s.rhs_evaluations, s.jacobians, s.t_end
                );
            }
            line += &format!("; {}: {:.3} ms", if summary_only { "summary only" } else { "history" }, best * 1e3);
        }
        println!("{line}");
    }
}
