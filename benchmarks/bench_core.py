"""Speed of the core: derivative evaluations per second (one decelerator, and four in a
cluster against one), the sample problem's wall time with each integrator, with automatic
reefing and added mass against the table mode, and the whole SRB recovery.

    python benchmarks/bench_core.py [--repeat N]

Figures only; no assertion (speed is measured here, never in tests)."""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import decel
from decel import _core

# The sample's drag-area time table (the report's second-degree fill sampled at fifths of
# each fill time), to compare the table mode without added mass against automatic reefing.
TABLE = {
    "mode": "table",
    "time": [0.0, 0.2476, 0.4952, 0.7428, 0.9904, 1.238, 7.0, 7.378, 7.756, 8.134, 8.512, 8.89],
    "drag_area": [25.2, 65.5, 186.4, 388.0, 670.1, 1032.9, 1032.9, 1042.0, 1069.2, 1114.5, 1178.0, 1259.6],
}


def wall(case: decel.Case, repeat: int, history: bool = True) -> tuple[float, float, dict]:
    """Median wall time of the core's run (its own clock) and of the whole call from Python."""
    core, total = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = decel.simulate(case, history=history)
        total.append(time.perf_counter() - t0)
        core.append(result.summary["wall_seconds"])
    return statistics.median(core), statistics.median(total), result.summary


def several(sample: decel.Case, n: int) -> decel.Case:
    """The sample's drogue n times, attached from the start 60 ft apart, in one cluster with
    contact (n = 1: the same drogue in the array form)."""
    d = sample.to_dict()
    drogue = d.pop("decelerator")
    drogue["suspension_lines"] = d.pop("suspension_lines")
    drogue["tether"] = d.pop("tether")
    a = d["forebody"]["tether_point"]
    decs = []
    for k in range(n):
        e = dict(drogue, name=f"d{k}", attach=[a[0], 60.0 * k, 0.0])
        if n > 1:
            e.update(cluster="c", cluster_efficiency=0.9, contact={"stiffness": 1e5, "damping_ratio": 0.2})
        decs.append(e)
    d["decelerators"] = decs
    return decel.Case.from_dict(d, name=f"{n} decelerators")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    sample = decel.sample_case()

    # Batches of 200k, their median: one long batch takes whatever the host's other tenants
    # leave it (this VM's speed drifts), the median of many is the machine's.
    n = 2_000_000
    _core.time_derivative(sample._core, n // 10)
    batches = sorted(_core.time_derivative(sample._core, n // 10) / (n // 10) for _ in range(15))
    seconds = statistics.median(batches) * n
    print(
        f"derivative: {n / seconds / 1e6:.2f} million evaluations per second ({seconds / n * 1e9:.0f} ns each,"
        f" median of 15 batches of 200k, fastest {batches[0] * 1e9:.0f} ns; sample problem, one core)"
    )
    one = _core.time_derivative(several(sample, 1)._core, n // 4) / (n // 4)
    four = _core.time_derivative(several(sample, 4)._core, n // 4) / (n // 4)
    print(f"derivative with 4 decelerators (a cluster with contact) {four * 1e9:.0f} ns against 1: {one * 1e9:.0f} ns, ratio {four / one:.2f} (target < 4)")

    recovery = Path(__file__).parent.parent / "examples" / "srb_recovery.toml"
    if recovery.exists():
        case = decel.load_case(recovery)
        core, total, s = wall(case, max(3, args.repeat // 3))
        print(f"SRB recovery (examples/srb_recovery.toml): core {core * 1e3:.1f} ms, from Python {total * 1e3:.1f} ms, {s['steps']} steps, ends {s['end_reason']} at t = {s['t_end']:.1f} s (target < 200 ms)")

    variants = {
        "adaptive, rtol 1e-8 (default)": sample,
        "adaptive, rtol 1e-6": sample.with_values({"run.rtol": 1e-6, "run.atol": 1e-6}),
        "rk4, dt 1 ms": sample.with_values({"run.integrator": "rk4", "run.dt": 1e-3}),
        "rk4, dt 0.5 ms": sample.with_values({"run.integrator": "rk4", "run.dt": 5e-4}),
    }
    for integrator in ("adaptive", "dop853", "implicit", "auto"):
        for rtol in (1e-8, 1e-10):
            variants[f"{integrator}, rtol {rtol:.0e}"] = sample.with_values({"run.integrator": integrator, "run.rtol": rtol, "run.atol": rtol})
    per_derivative = seconds / n
    print(f"\nsample problem wall time (median of {args.repeat}); 'x rhs' is the core's wall time over")
    print("(derivative evaluations x one derivative at the initial state), an upper bound of what the run")
    print("costs beyond its derivatives: along the run's path a derivative costs more (2,600 instructions")
    print("against 2,190; examples/run_cost.rs measures the run against the path's)")
    runs = [(name, case, True) for name, case in variants.items()]
    runs.insert(1, ("adaptive, rtol 1e-8, summary only", sample, False))
    for name, case, history in runs:
        core, total, s = wall(case, args.repeat, history)
        overhead = core / (s["rhs_evaluations"] * per_derivative)
        print(
            f"  {name:32s} core {core * 1e3:7.2f} ms   from Python {total * 1e3:7.2f} ms   {s['steps']:6d} steps"
            f" {s['rejected_steps']:5d} rejected ({s['implicit_steps']} implicit)  {s['rhs_evaluations']:7d} rhs"
            f"  {overhead:5.2f} x rhs  peak {s['peak_tension']:.6g} N"
        )

    d = sample.to_dict()
    d["decelerator"]["inflation"] = TABLE
    del d["decelerator"]["added_mass"]
    table = decel.Case.from_dict(d, name="table")
    reefed_core, _, rs = wall(sample, args.repeat)
    table_core, _, ts = wall(table, args.repeat)
    print("\nautomatic reefing and added mass against the table mode without added mass:")
    print(f"  table, no added mass     {table_core * 1e3:7.2f} ms  ({ts['rhs_evaluations']} rhs)")
    print(f"  reefed, added mass       {reefed_core * 1e3:7.2f} ms  ({rs['rhs_evaluations']} rhs)")
    print(f"  cost: {100 * (reefed_core / table_core - 1):+.1f} % wall time")


if __name__ == "__main__":
    main()
