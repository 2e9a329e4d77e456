//! DOP853 against Dormand–Prince on the verification cases (tests/common's
//! `verification_cases`), as docs/model.md 10 reports them:
//!
//!     cargo run --release --example dop853_cost [errors | sweep] [NAME]
//!
//! at rtol = atol = 1e-10: each method's derivative evaluations, DOP853's accepted and
//! rejected steps and the ratio; with `errors`, the largest state difference at the output
//! rows against Dormand–Prince at rtol 1e-13 (as tests/integrators.rs measures it) at rtol
//! 1e-10 and 1e-8; `sweep` sums the evaluations over eight tolerances from 0.7e-10 to
//! 1.4e-10 (the counts move by a few per cent with the rounding of one step). NAME (a
//! substring) selects one case.
#[path = "../tests/common/mod.rs"]
#[allow(dead_code)]
mod common;

use decel_core::case::IntegratorKind;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sweep = args.get(1).map(String::as_str) == Some("sweep");
    let errors = args.get(1).map(String::as_str) == Some("errors");
    let only = args.iter().skip(1).find(|a| !matches!(a.as_str(), "errors" | "sweep"));
    for (name, model) in common::verification_cases() {
        if only.is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        if sweep {
            let (mut a, mut d) = (0u64, 0u64);
            let mut worst = f64::INFINITY;
            for i in 0..8 {
                let rtol = 0.7e-10 * (2.0f64).powf(i as f64 / 7.0);
                let ra = common::with(&model, IntegratorKind::Adaptive, rtol).summary.rhs_evaluations;
                let rd = common::with(&model, IntegratorKind::Dop853, rtol).summary.rhs_evaluations;
                worst = worst.min(ra as f64 / rd as f64);
                a += ra;
                d += rd;
            }
            println!(
                "{name:28} summed: adaptive {a} dop853 {d} ratio {:.3} (each {worst:.3} or more)",
                a as f64 / d as f64
            );
            continue;
        }
        let a = common::with(&model, IntegratorKind::Adaptive, 1e-10);
        let d = common::with(&model, IntegratorKind::Dop853, 1e-10);
        let s = &d.summary;
        let mut line = format!(
            "{name:28} adaptive {:5} dop853 {:5} steps {:4} rejected {:3} ratio {:.3}",
            a.summary.rhs_evaluations,
            s.rhs_evaluations,
            s.steps,
            s.rejected_steps,
            a.summary.rhs_evaluations as f64 / s.rhs_evaluations as f64
        );
        if errors {
            let truth = common::with(&model, IntegratorKind::Adaptive, 1e-13);
            let d8 = common::with(&model, IntegratorKind::Dop853, 1e-8);
            let a8 = common::with(&model, IntegratorKind::Adaptive, 1e-8);
            line += &format!(
                " error at 1e-10 {:.2e} (adaptive {:.2e}), at 1e-8 {:.2e} ({:.2e}); evaluations at 1e-8 {} ({})",
                common::difference(&d, &truth),
                common::difference(&a, &truth),
                common::difference(&d8, &truth),
                common::difference(&a8, &truth),
                d8.summary.rhs_evaluations,
                a8.summary.rhs_evaluations
            );
        }
        println!("{line}");
    }
}
