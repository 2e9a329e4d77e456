"""Peer benchmark: a parachute descent in decel and in RocketPy, side by side.

A 50 kg payload under a 2.5 m canopy (drag area 3.5 m^2) from 3 km to the ground. decel
flies the payload and the canopy as two bodies on a taut, damped tether (a stiff problem:
the tether's period is hundredths of a second, the descent three minutes); RocketPy flies
its point-mass parachute descent (a `PointMassRocket`, a `Flight` in "3 DOF" mode
started at apogee, the parachute triggered at apogee, as its users fly a recovery).

RocketPy is not a dependency of decel. Install it in a separate environment, then run this
script with that environment's Python and decel importable (decel needs only its wheel):

    python -m venv /tmp/rocketpy-venv
    /tmp/rocketpy-venv/bin/pip install "rocketpy==1.13.*"
    /tmp/rocketpy-venv/bin/pip install -e .   # decel and its own dependencies (pandas, ...)
    /tmp/rocketpy-venv/bin/python benchmarks/peer_rocketpy.py

or, with decel's extension built in python/decel (`pip install -e .` in decel's own
environment) and its dependencies installed in RocketPy's:

    PYTHONPATH=python /tmp/rocketpy-venv/bin/python benchmarks/peer_rocketpy.py

The same gravity and atmosphere: RocketPy is given decel's gravity law
g(h) = g0·(R/(R + h))² (g0 = 9.80665 m/s², R = the report's Earth radius) as a function,
and decel's own air density, read from a decel run (rho = 2·qbar/|v|² on its output rows,
every 0.5 s, i.e. every ~9 m of height) as a custom atmosphere whose pressure is
rho·R_air·T at a fixed T, so that RocketPy's p/(R_air·T) returns decel's density. Both
fly the same total mass (payload + canopy + lines); decel's canopy added mass and the
tether's stretch have no counterpart in RocketPy (their effect on the time to the floor is
below 0.1 %, which the script checks).

Figures only: the median wall time of each call from Python (decel's with its history
kept, its history read as a pandas frame, and summary-only as a study runs it), how much
of decel's is the core's run and how much the Python call path around it, the speed-up
and the two times to the floor. Every call, decel's and RocketPy's, runs with stdout
redirected to a buffer: RocketPy prints a line per flight, and what printing costs on a
terminal is not its integration's. For the same reason RocketPy's warnings are silenced
(each flight here logs one: its parachute's phase starts together with the one before it,
as a parachute deployed at the first instant does)."""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import logging
import statistics
import time
from pathlib import Path

import decel

G0 = 9.80665
EARTH_RADIUS = 20_926_435.0 * 0.3048  # the report's, as decel's atmosphere.rs
# The case, once: the payload and canopy that RocketPy flies are read from it. Its canopy's
# normal force at 90 degrees is 2.4; tests/long_descent.rs flies 1.2, with which the
# canopy's pitch (coning) pair is unstable (+0.166 +- 69.4i): Dormand-Prince then lifts
# round-off into a 0.9 degree coning swing and lands 0.3 % early, a different descent from
# RocketPy's. With 2.4 every mode decays (the script prints the slowest), so the descent is
# the quiet, symmetric one on every integrator.
CASE = Path(__file__).with_name("peer_descent.json")
_D = json.loads(CASE.read_text())
PAYLOAD = _D["forebody"]["mass"]
CANOPY_N, LINES_N = _D["decelerator"]["canopy_weight"], _D["decelerator"]["lines_weight"]
DRAG_AREA = _D["decelerator"]["inflation"]["drag_area"][0]
START, SPEED = _D["forebody"]["initial"]["position"][2], _D["forebody"]["initial"]["speed"]


def case(integrator: str, rtol: float, output_interval: float = 1.0) -> decel.Case:
    """The case of benchmarks/peer_descent.json (the long descent of
    crates/decel-core/tests/long_descent.rs, started from rest at apogee, with a canopy whose
    modes all decay) with this integrator, tolerance and output interval; the core's own
    profile, crates/decel-core/examples/peer_cost.rs, flies the same file."""
    d = json.loads(CASE.read_text())
    d["run"] |= {"output_interval": output_interval, "integrator": integrator, "rtol": rtol, "atol": rtol}
    return decel.Case.from_dict(d, name="peer descent")


def decel_density_profile() -> list[tuple[float, float]]:
    """(height, density) from a decel run: rho = 2·qbar/|v|² of the forebody (no wind)."""
    r = decel.simulate(case("adaptive", 1e-8, output_interval=0.5))
    c = r.history
    rows = []
    for z, q, vx, vy, vz in zip(c["z"], c["qbar"], c["vx"], c["vy"], c["vz"]):
        v2 = vx * vx + vy * vy + vz * vz
        if v2 > 1.0:
            rows.append((float(z), float(2.0 * q / v2)))
    rows.sort()
    return rows


def rocketpy_flight(profile):
    from rocketpy import EmptyMotor, Environment, Flight, PointMassRocket

    env = Environment(gravity=lambda h: G0 * (EARTH_RADIUS / (EARTH_RADIUS + h)) ** 2, elevation=0.0)
    temperature = 288.15
    r_air = getattr(env, "air_gas_constant", 287.05287)
    env.set_atmospheric_model(
        type="custom_atmosphere",
        pressure=[(h, rho * r_air * temperature) for h, rho in profile],
        temperature=[(h, temperature) for h, _ in profile],
        wind_u=0,
        wind_v=0,
    )
    mass = PAYLOAD + (CANOPY_N + LINES_N) / G0
    rocket = PointMassRocket(radius=0.05, mass=mass, center_of_mass_without_motor=0.0, power_off_drag=0.0, power_on_drag=0.0)
    rocket.add_motor(EmptyMotor(), position=0.0)
    rocket.add_parachute("main", cd_s=DRAG_AREA, trigger="apogee", sampling_rate=100, lag=0.0)
    initial = [0.0, 0.0, 0.0, START, 0.0, 0.0, -SPEED, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

    def fly():
        return Flight(rocket=rocket, environment=env, rail_length=1.0, inclination=90.0, heading=0.0,
                      initial_solution=initial, max_time=600.0, simulation_mode="3 DOF")

    return fly


def timed(fn) -> tuple[float, object]:
    """The wall time of one call, its stdout going to a buffer (not timed: made before)."""
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink):
        t0 = time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t0
    return wall, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--block", type=int, default=6, help="calls of each in a round (the first one warms up)")
    parser.add_argument("--rtol", type=float, default=1e-6)
    args = parser.parse_args()
    logging.getLogger("rocketpy").setLevel(logging.ERROR)

    modes = decel.stability(case("auto", args.rtol), altitude=START / 2)
    modes = modes[~modes.neutral]
    slowest = modes.loc[modes.real.idxmax()]
    print(f"decel case at {START / 2:.0f} m: slowest mode {slowest['name']}, {slowest.real:+.4f} {slowest.imag:+.1f}i /s"
          f" ({'stable' if slowest.real < 0 else 'UNSTABLE'})")
    profile = decel_density_profile()
    print(f"decel density profile: {len(profile)} points, {profile[0][0]:.0f} to {profile[-1][0]:.0f} m")
    fly = rocketpy_flight(profile)
    # decel with its history (a row a second: kept as the rows' states, or read as a pandas
    # frame, whose columns are computed then) and summary-only (as a study runs); adaptive
    # (Dormand-Prince, held by the tether's stability) for scale.
    runs = [("auto", "kept"), ("auto", "frame"), ("auto", "summary only"), ("implicit", "kept"), ("adaptive", "kept")]
    cases = [case(integrator, args.rtol) for integrator, _ in runs]

    def call(c, history):
        r = decel.simulate(c, history=history != "summary only")
        if history == "frame":
            r.history
        return r

    # Rounds of a block of calls of each, so that RocketPy and decel share whatever load
    # the machine has; the first call of a block warms its caches up and is not counted;
    # the medians over the rest.
    walls = {k: [] for k in ["rocketpy", *range(len(runs))]}
    cores = {k: [] for k in range(len(runs))}
    last = {}
    calls = {"rocketpy": fly} | {k: (lambda c=c, h=h: call(c, h)) for k, (c, (_, h)) in enumerate(zip(cases, runs))}
    for _ in range(args.rounds):
        for k, fn in calls.items():
            for i in range(args.block):
                wall, last[k] = timed(fn)
                if i > 0:
                    walls[k].append(wall)
                    if k != "rocketpy":
                        cores[k].append(last[k].summary["wall_seconds"])
    rp_wall, rp_floor = statistics.median(walls["rocketpy"]), float(last["rocketpy"].t_final)

    print(f"\n{'':28s} {'wall (median)':>14s} {'time to floor':>14s}   (the rest: the Python call path and, read as a frame, the history's columns)")
    print(f"{'RocketPy 3 DOF point mass':28s} {rp_wall * 1e3:11.2f} ms {rp_floor:12.4f} s   (10 times faster: {rp_wall * 1e2:.3f} ms)")
    for k, (integrator, history) in enumerate(runs):
        wall, core, s = statistics.median(walls[k]), statistics.median(cores[k]), last[k].summary
        label = f"decel {integrator}, {history}"
        print(
            f"{label:28s} {wall * 1e3:11.2f} ms {s['t_end']:12.4f} s   "
            f"{s['steps']} steps ({s['implicit_steps']} implicit), {s['rhs_evaluations']} rhs; core's run {core * 1e3:.2f} ms + the rest {(wall - core) * 1e3:.2f} ms; "
            f"{rp_wall / wall:.1f} times faster than RocketPy, floor {100 * (s['t_end'] / rp_floor - 1):+.3f} %"
        )


if __name__ == "__main__":
    main()
