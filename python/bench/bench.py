#!/usr/bin/env python3
"""Speed of the Python API (the README's "Python: speed" table).

1. Steps per second of ``tetherquad.simulate_many`` against MuJoCo's
   ``mujoco.rollout`` with the same number of threads, on the same chain
   (``bench/compare_mujoco.py``'s model: n uniform rods on ball joints and
   the quadrotor, no input, released tilted, RK4 at the same dt), for a
   batch of equal rollouts. tetherquad is timed recording only the first
   and last rows, and recording every step (the CSV's columns, as
   ``rollout`` records its state every step).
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


def chain(n, dt, duration):
    d = "[" + ", ".join(f"{v}" for v in TILT) + "]"
    return tq.Scenario.from_toml(
        f"""[quadrotor]
mass = {M}
inertia = [{J[0]}, {J[1]}, {J[2]}]
[tether]
links = {n}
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


def bench_tetherquad(n, dt, duration, batch, threads, every, tries):
    sc = chain(n, dt, duration)
    scs = [sc] * batch
    wall = best(lambda: tq.simulate_many(scs, threads=threads, record_every=every), tries)
    return batch * sc.steps / wall


def bench_mujoco(n, dt, duration, batch, threads, tries):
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
    wall = best(lambda: rollout.rollout(model, datas, init, nstep=nstep, state=out), tries)
    return batch * nstep / wall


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
    a = ap.parse_args()
    print(
        f"mujoco {mujoco.__version__}, {os.cpu_count()} cores (load average {os.getloadavg()[0]:.1f} at start), "
        f"batch of {a.batch} rollouts of {a.duration} s at dt = {a.dt} (RK4), steps/s (best of {a.tries})"
    )
    print()
    print("| n | threads | tetherquad (first/last row) | tetherquad (every row) | MuJoCo rollout | tetherquad / MuJoCo |")
    print("|---|---|---|---|---|---|")
    steps = int(round(a.duration / a.dt))
    for n in a.n:
        for th in a.threads:
            lean = bench_tetherquad(n, a.dt, a.duration, a.batch, th, steps, a.tries)
            full = bench_tetherquad(n, a.dt, a.duration, a.batch, th, 1, a.tries)
            mj = bench_mujoco(n, a.dt, a.duration, a.batch, th, a.tries)
            print(f"| {n} | {th} | {lean:,.0f} | {full:,.0f} | {mj:,.0f} | {lean / mj:.2f} |")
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
