#!/usr/bin/env python3
"""Side-by-side: tetherquad against MuJoCo's C core on the same model.

The same chain of n uniform rods on ball joints with the quadrotor (a point
mass for translation, its attitude decoupled at its mass centre) at the end,
no input, released from a tilted straight line, both with RK4 at the same dt.
Checks that the trajectories of the quadrotor agree, and prints the speed of
each (MuJoCo through mujoco.rollout, its C loop; tetherquad through
`tetherquad simulate`, release build).

    pip install mujoco numpy
    cargo build --release
    python3 bench/compare_mujoco.py [--n 5 20 100] [--duration 2] [--dt 1e-4]
                                    [--in-process] [--controlled]

`--in-process` times tetherquad inside this process through its Python
package (`pip install ./python`), as `rollout` is timed: the run alone,
without a process start or a CSV written to disk. `--controlled` adds a
row for Fig. 3's chain (n = 5) flown by the paper's taut controller with
its exact attitude feedforward, against MuJoCo's free chain of the same n
and dt (MuJoCo has no such controller; the row says what the controller
costs on top of a chain that MuJoCo steps without one).
"""
import argparse, math, os, subprocess, sys, tempfile, time

import numpy as np
import mujoco
from mujoco import rollout

# MuJoCo rejects the paper's J (J33 > J11 + J22); with Omega = 0 and M = 0 the
# attitude stays still and J does not enter the translation, so both use a valid one.
M, J = 0.755, (0.0043, 0.0043, 0.0080)
TETHER_MASS, TETHER_LEN = 0.3, 5.0
TILT = (0.3, 0.0, 1.0)  # initial direction of every link, tetherquad frame (e3 down)


def mjcf(n, dt):
    """Chain along +x at rest; MuJoCo frame = tetherquad's rotated by π about x (z up)."""
    l, m = TETHER_LEN / n, TETHER_MASS / n
    r = 1e-3
    body = f"""<body name="quad" pos="{l} 0 0"><joint type="ball"/>
      <inertial pos="0 0 0" mass="{M}" diaginertia="{J[0]} {J[1]} {J[2]}"/></body>"""
    for i in reversed(range(n)):
        pos = "0 0 0" if i == 0 else f"{l} 0 0"
        body = f"""<body name="link{i + 1}" pos="{pos}"><joint type="ball"/>
      <geom type="capsule" fromto="0 0 0 {l} 0 0" size="{r}" mass="{m}" contype="0" conaffinity="0"/>
      {body}</body>"""
    return f"""<mujoco><option timestep="{dt}" integrator="RK4" gravity="0 0 -9.81"/>
  <worldbody>{body}</worldbody></mujoco>"""


def tilt_quaternion():
    # Rotate +x onto the tilted direction expressed in MuJoCo's frame (y, z flipped).
    d = np.array([TILT[0], -TILT[1], -TILT[2]], float)
    d /= np.linalg.norm(d)
    x = np.array([1.0, 0, 0])
    axis = np.cross(x, d)
    s, c = np.linalg.norm(axis), float(x @ d)
    ang = math.atan2(s, c)
    axis = axis / s
    return np.array([math.cos(ang / 2), *(axis * math.sin(ang / 2))])


def run_mujoco(n, dt, duration, every):
    model = mujoco.MjModel.from_xml_string(mjcf(n, dt))
    data = mujoco.MjData(model)
    # Only the first joint is tilted: the chain stays straight, tilted.
    data.qpos[0:4] = tilt_quaternion()
    mujoco.mj_forward(model, data)
    nstep = int(round(duration / dt))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state0, spec)
    quad = model.body("quad").id
    # Warm-up, then time the C loop.
    rollout.rollout(model, data, state0, nstep=min(nstep, 100))
    t0 = time.perf_counter()
    states, _ = rollout.rollout(model, data, state0, nstep=nstep)
    wall = time.perf_counter() - t0
    # Positions from the recorded states (not timed).
    xs = []
    for k in range(every - 1, nstep, every):
        mujoco.mj_setState(model, data, states[0, k], spec)
        mujoco.mj_kinematics(model, data)
        p = data.xpos[quad]
        xs.append((p[0], -p[1], -p[2]))
    return wall, np.array(xs)


def run_tetherquad(binary, n, dt, duration, every):
    toml = tetherquad_toml(n, dt, duration)
    with tempfile.TemporaryDirectory() as tmp:
        sc, out = os.path.join(tmp, "s.toml"), os.path.join(tmp, "o.csv")
        open(sc, "w").write(toml)
        t0 = time.perf_counter()
        subprocess.run([binary, "simulate", sc, "--out", out, "--record-every", str(every)], check=True, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        rows = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return wall, rows[1:, 1:4]


def tetherquad_toml(n, dt, duration):
    d = "[" + ", ".join(f"{v}" for v in TILT) + "]"
    return f"""[quadrotor]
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


def best_of(f, tries=3):
    walls = []
    for _ in range(tries):
        t0 = time.perf_counter()
        out = f()
        walls.append(time.perf_counter() - t0)
    return min(walls), out


def run_tetherquad_in_process(n, dt, duration, every):
    import tetherquad as tq
    sc = tq.Scenario.from_toml(tetherquad_toml(n, dt, duration))
    wall, out = best_of(lambda: tq.simulate(sc, record_every=every))
    return wall, np.stack([out["x"], out["y"], out["z"]], axis=1)[1:]


def run_fig3_in_process(dt, duration):
    import tetherquad as tq
    text = open(os.path.join(os.path.dirname(__file__), "..", "assets", "scenarios", "fig3-taut-n5-T10.toml")).read()
    text = text.replace("dt = 0.001", f"dt = {dt}").replace("duration = 10.0", f"duration = {duration}")
    sc = tq.Scenario.from_toml(text)
    every = int(round(duration / dt))
    wall, _ = best_of(lambda: tq.simulate(sc, record_every=every))
    return wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[5, 20, 100])
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--binary", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "tetherquad"))
    ap.add_argument("--in-process", action="store_true", help="time tetherquad through its Python package")
    ap.add_argument("--controlled", action="store_true", help="add Fig. 3 with its controller (n = 5)")
    a = ap.parse_args()
    every = int(round(0.01 / a.dt))
    print(f"mujoco {mujoco.__version__}, RK4, dt = {a.dt}, {a.duration} s simulated, free chain released tilted")
    print("| n | max ‖x_tq − x_mj‖ (m) | tetherquad (s) | MuJoCo rollout (s) | MuJoCo / tetherquad |")
    print("|---|---|---|---|---|")
    ok = True
    for n in a.n:
        if a.in_process:
            tw, tx = run_tetherquad_in_process(n, a.dt, a.duration, every)
        else:
            tw, tx = run_tetherquad(a.binary, n, a.dt, a.duration, every)
        mw, mx = run_mujoco(n, a.dt, a.duration, every)
        k = min(len(tx), len(mx))
        err = float(np.max(np.linalg.norm(tx[:k] - mx[:k], axis=1)))
        ok &= err < 1e-3
        print(f"| {n} | {err:.2e} | {tw:.3f} | {mw:.3f} | {mw / tw:.2f} (tetherquad / MuJoCo {tw / mw:.4f}) |")
    if a.controlled:
        tw = run_fig3_in_process(a.dt, a.duration)
        mw, _ = run_mujoco(5, a.dt, a.duration, every)
        print(f"| Fig. 3 with its controller (n = 5) | – | {tw:.3f} | {mw:.3f} (free chain) | {mw / tw:.2f} (tetherquad / MuJoCo {tw / mw:.4f}) |")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
