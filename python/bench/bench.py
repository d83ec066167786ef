#!/usr/bin/env python3
"""Speed of the Python API (the README's "Python: speed" table).

1. Steps per second of ``tetherquad.simulate_many`` against MuJoCo's
   ``mujoco.rollout`` with the same number of threads, on the same chain
   (``bench/compare_mujoco.py``'s model: n uniform rods on ball joints and
   the quadrotor, no input, released tilted, RK4 at the same dt), for a
   batch of equal rollouts. tetherquad is timed in SIMD lanes (four runs a
   lane group, the default) and one run at a time (``lanes=False``: what
   it did before issue 23), recording only the first and last rows, and
   in lanes recording every step (the CSV's columns, as ``rollout``
   records its state every step). All four are timed in turns, best of
   ``--tries``. Issue 23's figure: ``--batch 64 --dt 1e-3 --threads 2``.
2. The overhead of a Python controller callback: a step of Fig. 3 (n = 5)
   with the built-in controller natively, with a Python callable that
   returns a constant input, and with the built-in controller called from
   Python (``tetherquad.Controller``); four calls per step (RK4 stages).

    pip install ./python mujoco
    python3 python/bench/bench.py [--n 5 20] [--threads 1 2] [--batch 8]
"""

import argparse
import os
import sys
import time

import mujoco
import numpy as np
from mujoco import rollout

import tetherquad as tq

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
from compare_mujoco import J, M, TETHER_LEN, TETHER_MASS, TILT, mjcf, tilt_quaternion  # noqa: E402


def chain(n, dt, duration, wind=None):
    d = "[" + ", ".join(f"{v}" for v in TILT) + "]"
    drag = "" if wind is None else "diameter = 0.004\n"
    air = "" if wind is None else f"[environment.wind]\nmean = [{wind}, 0.0, 0.0]\n"
    return tq.Scenario.from_toml(
        f"""{air}[quadrotor]
mass = {M}
inertia = [{J[0]}, {J[1]}, {J[2]}]
[tether]
{drag}links = {n}
mass = {TETHER_MASS}
length = {TETHER_LEN}
[initial]
directions = [{", ".join([d] * n)}]
[controller]
mode = "none"
model = "full"
[simulation]
dt = {dt}
duration = {duration}
"""
    )


def best(f, tries):
    out = float("inf")
    for _ in range(tries):
        t0 = time.perf_counter()
        f()
        out = min(out, time.perf_counter() - t0)
    return out


# A package from before issue 23's lanes has no `lanes` keyword (and runs
# one run at a time): `python/bench/before-after.sh` times one against this.
HAS_LANES = "lanes" in (getattr(tq.simulate_many, "__text_signature__", None) or "")


def tetherquad_run(n, dt, duration, batch, threads, every, lanes, wind=None):
    """One timing of `simulate_many` (in lanes or one run at a time)."""
    sc = chain(n, dt, duration, wind)
    scs = [sc] * batch
    kw = {"lanes": lanes} if HAS_LANES else {}

    def run():
        t0 = time.perf_counter()
        tq.simulate_many(scs, threads=threads, record_every=every, **kw)
        return batch * sc.steps / (time.perf_counter() - t0)

    return run


def mujoco_run(n, dt, duration, batch, threads):
    """One timing of `rollout` on the same batch."""
    model = mujoco.MjModel.from_xml_string(mjcf(n, dt))
    data = mujoco.MjData(model)
    data.qpos[0:4] = tilt_quaternion()
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state0, spec)
    nstep = int(round(duration / dt))
    datas = [mujoco.MjData(model) for _ in range(threads)]
    init = np.tile(state0, (batch, 1))
    out = np.empty((batch, nstep, state0.size))
    rollout.rollout(model, datas, init, nstep=10)

    def run():
        t0 = time.perf_counter()
        rollout.rollout(model, datas, init, nstep=nstep, state=out)
        return batch * nstep / (time.perf_counter() - t0)

    return run


def in_turns(runs, tries):
    """The best rate of each of `runs`, timed in turns (each try runs every
    one once), so that a machine's drift hits them alike."""
    rates = [0.0] * len(runs)
    for _ in range(tries):
        for k, r in enumerate(runs):
            rates[k] = max(rates[k], r())
    return rates


def bench_callback(steps, tries):
    sc = tq.Scenario.shipped("fig3-taut-n5-T10")

    def per_step(controller):
        def run():
            sim = tq.Simulation(sc, controller=controller)
            sim.step(steps)

        return best(run, tries) / steps

    native = per_step(None)
    const = per_step(lambda t, s: (10.3, (0.0, 0.0, 0.0)))
    builtin = per_step(tq.Controller(sc))
    return native, const, builtin


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[5, 20])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--tries", type=int, default=3)
    ap.add_argument("--wind", type=float, default=None, help="also time the chains with tether drag in this wind (m/s), lanes against one at a time")
    a = ap.parse_args()
    print(f"tetherquad from {os.path.dirname(tq.__file__)}")
    print(
        f"mujoco {mujoco.__version__}, {os.cpu_count()} cores (load average {os.getloadavg()[0]:.1f} at start), "
        f"batch of {a.batch} rollouts of {a.duration} s at dt = {a.dt} (RK4), steps/s (best of {a.tries})"
    )
    print()
    print(
        "| n | threads | tetherquad in lanes (first/last row) | one run at a time (first/last row) "
        "| in lanes (every row) | MuJoCo rollout | lanes / MuJoCo | one at a time / MuJoCo | lanes / one at a time |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    steps = int(round(a.duration / a.dt))
    for n in a.n:
        for th in a.threads:
            if not HAS_LANES:
                alone, full, mj = in_turns(
                    [
                        tetherquad_run(n, a.dt, a.duration, a.batch, th, steps, False),
                        tetherquad_run(n, a.dt, a.duration, a.batch, th, 1, False),
                        mujoco_run(n, a.dt, a.duration, a.batch, th),
                    ],
                    a.tries,
                )
                print(f"| {n} | {th} | – | {alone:,.0f} | {full:,.0f} (one at a time) | {mj:,.0f} | – | {alone / mj:.2f} | – |")
                continue
            lanes, alone, full, mj = in_turns(
                [
                    tetherquad_run(n, a.dt, a.duration, a.batch, th, steps, True),
                    tetherquad_run(n, a.dt, a.duration, a.batch, th, steps, False),
                    tetherquad_run(n, a.dt, a.duration, a.batch, th, 1, True),
                    mujoco_run(n, a.dt, a.duration, a.batch, th),
                ],
                a.tries,
            )
            print(
                f"| {n} | {th} | {lanes:,.0f} | {alone:,.0f} | {full:,.0f} | {mj:,.0f} "
                f"| {lanes / mj:.2f} | {alone / mj:.2f} | {lanes / alone:.2f} |"
            )
    if a.wind is not None and HAS_LANES:
        print()
        print(f"With drag on the links (d = 4 mm) in a {a.wind} m/s wind (no MuJoCo counterpart):")
        print()
        print("| n | threads | in lanes | one run at a time | lanes / one at a time |")
        print("|---|---|---|---|---|")
        for n in a.n:
            for th in a.threads:
                lanes, alone = in_turns(
                    [
                        tetherquad_run(n, a.dt, a.duration, a.batch, th, steps, True, a.wind),
                        tetherquad_run(n, a.dt, a.duration, a.batch, th, steps, False, a.wind),
                    ],
                    a.tries,
                )
                print(f"| {n} | {th} | {lanes:,.0f} | {alone:,.0f} | {lanes / alone:.2f} |")
    native, const, builtin = bench_callback(2000, a.tries)
    print()
    print(f"(load average {os.getloadavg()[0]:.1f} at the end)")
    print()
    print("| Fig. 3 (n = 5), one step | µs | Python overhead per call (µs) |")
    print("|---|---|---|")
    print(f"| native controller | {native * 1e6:.1f} | – |")
    print(f"| Python callable, constant input | {const * 1e6:.1f} | {(const - native) * 1e6 / 4:.1f} |")
    print(f"| built-in controller called from Python | {builtin * 1e6:.1f} | {(builtin - native) * 1e6 / 4:.1f} |")


if __name__ == "__main__":
    main()
