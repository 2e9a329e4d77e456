//! Evaluate the sample problem's derivative N times (for instruction counts under
//! `valgrind --tool=callgrind`, which do not depend on the machine's load).
//!
//!     cargo build --release --example derivative_loop
//!     valgrind --tool=callgrind target/release/examples/derivative_loop 100000
//!
//! With a second argument B, B batches of N (after one to warm up) and their median and
//! fastest, ns each: this host's speed drifts, and the median of many short batches is
//! the machine's (as `benchmarks/bench_core.py` times it). To compare two builds, run
//! their binaries alternately, pairwise, several rounds (`scripts/ab_derivative.sh`).
//!
//!     target/release/examples/derivative_loop 200000 15

use decel_core::case::Case;
use decel_core::dynamics::derivative;
use decel_core::model::Model;
use decel_core::simulate::{initial_modes, initial_state};
use std::hint::black_box;

fn main() {
    let arg = |k: usize| std::env::args().nth(k).and_then(|s| s.parse::<u64>().ok());
    let n = arg(1).unwrap_or(1_000_000);
    let case = Case::from_toml_str(include_str!("../../../examples/srb_drogue.toml")).expect("the sample parses");
    let model = Model::compile(&case).expect("the sample compiles");
    let y = initial_state(&model);
    let mut dy = vec![0.0; y.len()];
    let disc = initial_modes(&model).expect("the sample starts");
    let mut batch = || {
        let start = std::time::Instant::now();
        for i in 0..n {
            derivative(black_box(&model), &disc, 1e-9 * i as f64, black_box(&y), &mut dy).expect("in range");
        }
        start.elapsed().as_secs_f64()
    };
    match arg(2) {
        None => {
            let s = batch();
            println!(
                "{n} derivatives in {s:.3} s: {:.2} million per second, {:.0} ns each",
                n as f64 / s / 1e6,
                s / n as f64 * 1e9
            );
        }
        Some(b) => {
            batch();
            let mut ns: Vec<f64> = (0..b.max(1)).map(|_| batch() / n as f64 * 1e9).collect();
            ns.sort_by(f64::total_cmp);
            println!("median {:.1} ns, fastest {:.1} ns ({} batches of {n})", ns[ns.len() / 2], ns[0], ns.len());
        }
    }
}
