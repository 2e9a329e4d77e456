//! Output rows are what the state says: a summary-only run (how studies run) has the
//! summary and the last row of a run with its history, bit for bit, and each row's
//! columns are those of a fresh evaluation of the row's state.

mod common;

use common::*;
use decel_core::case::Case;
use decel_core::dynamics::evaluate;
use decel_core::model::Model;
use decel_core::simulate::{simulate_with, Options, RunResult};

fn sample() -> Model {
    let case = Case::from_toml_str(include_str!("../../../examples/srb_drogue.toml")).expect("the sample parses");
    Model::compile(&case).expect("the sample compiles")
}

/// The summary less its wall time, as text (every figure, event time and warning).
fn summary_text(r: &RunResult) -> String {
    let mut s = r.summary.clone();
    s.wall_seconds = 0.0;
    format!("{s:?}")
}

/// The sample and every verification case.
fn cases() -> Vec<(String, Model)> {
    let mut cases = vec![("sample".to_string(), sample())];
    cases.extend(verification_cases().into_iter().map(|(n, m)| (n.to_string(), m)));
    cases
}

fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan()
}

#[test]
fn a_summary_only_run_has_the_summary_and_last_row_of_a_full_run() {
    for (name, model) in cases() {
        let full = simulate_with(&model, &Options::default());
        let quick = simulate_with(&model, &Options { summary_only: true, ..Default::default() });
        assert_eq!(summary_text(&quick), summary_text(&full), "{name}");
        assert_eq!(quick.events, full.events, "{name}");
        assert_eq!(quick.history.rows(), 1, "{name}");
        assert_eq!(quick.history.names, full.history.names);
        let last = full.history.rows() - 1;
        for (c, (q, f)) in quick.history.columns.iter().zip(&full.history.columns).enumerate() {
            assert!(same_bits(q[0], f[last]), "{name}: {} {} vs {}", full.history.names[c], q[0], f[last]);
        }
    }
}

#[test]
fn each_row_reads_a_fresh_evaluation_of_its_state() {
    // Exact: the row and the fresh evaluation do the same arithmetic on the same state.
    let model = sample();
    let r = simulate_with(&model, &Options { record_states: true, ..Default::default() });
    let h = &r.history;
    let col = |name: &str| h.column(name).unwrap_or_else(|| panic!("{name}"));
    let (t, tension, alpha, qbar, cm, area, speed) =
        (col("t"), col("tension"), col("alpha"), col("qbar"), col("Cm"), col("drag_area"), col("speed"));
    assert_eq!(h.states.len(), h.rows());
    for i in (0..h.rows()).step_by(7) {
        let s = evaluate(&model, &h.discrete[i], t[i], &h.states[i]).expect("in range");
        let f = &s.forebody;
        let d = &s.decelerators[0];
        let fresh = [
            d.tether.tension,
            f.loads.alpha,
            f.loads.qbar,
            f.loads.coefficients.cm,
            d.geometry.area.area,
            f.loads.mach * f.air.speed_of_sound,
        ];
        let row = [tension[i], alpha[i], qbar[i], cm[i], area[i], speed[i]];
        for (a, b) in fresh.iter().zip(&row) {
            assert!(same_bits(*a, *b), "row {i} at t = {}: {row:?} vs {fresh:?}", t[i]);
        }
    }
}

#[test]
fn deferred_columns_are_the_columns_of_a_run_that_computes_them() {
    // Exact: the same states through the same evaluation, at the end or later.
    for (name, model) in cases() {
        let eager = simulate_with(&model, &Options::default());
        let lazy = simulate_with(&model, &Options { defer_columns: true, ..Default::default() });
        assert_eq!(summary_text(&lazy), summary_text(&eager), "{name}");
        assert!(lazy.history.columns.is_empty() && lazy.history.names.is_empty(), "{name}");
        let (h, failed) = decel_core::simulate::history(&model, &lazy.rows, false);
        assert!(failed.is_none(), "{name}");
        assert_eq!(h.rows(), eager.history.rows(), "{name}");
        assert_eq!(h.names, eager.history.names, "{name}");
        for (c, (a, b)) in h.columns.iter().zip(&eager.history.columns).enumerate() {
            assert!(a.iter().zip(b).all(|(x, y)| same_bits(*x, *y)), "{name}: column {}", h.names[c]);
        }
    }
}

#[test]
fn the_summary_reads_the_rows_angles_without_evaluating_them() {
    // The row samples compute the angle of attack as the evaluation does: the final α is
    // the last row's bit for bit, and no row exceeds the largest α (the step ends count too).
    let model = sample();
    let r = simulate_with(&model, &Options::default());
    let alpha = r.history.column("alpha").expect("alpha");
    assert!(same_bits(r.summary.final_alpha, *alpha.last().unwrap()));
    assert!(alpha.iter().all(|a| *a <= r.summary.max_alpha));
    let (p, q, w) = (r.history.column("p").unwrap(), r.history.column("q").unwrap(), r.history.column("r").unwrap());
    for i in 0..alpha.len() {
        assert!((p[i] * p[i] + q[i] * q[i] + w[i] * w[i]).sqrt() <= r.summary.max_body_rate * (1.0 + 1e-15), "row {i}");
    }
}
