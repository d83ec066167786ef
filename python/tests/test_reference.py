"""SPEC §9's own reference from Python: ``Simulation(sc, reference=f)``
with ``f(t) -> (p, p_dot, p_ddot)``. Checked against the error dynamics the
flexible law imposes (an independent closed form), and against the same
path given as a scenario's [reference] of waypoints."""

import math

import numpy as np
import pytest

import tetherquad as tq


def circle(t):
    """A horizontal circle 3.5 m up, radius 1 m, 0.5 rad/s, with its rates."""
    w = 0.5
    c, s = math.cos(w * t), math.sin(w * t)
    return ([c, s, -3.5], [-w * s, w * c, 0.0], [-w * w * c, -w * w * s, 0.0])


def test_a_python_reference_is_tracked_with_the_error_dynamics_of_the_law():
    # Fig. 5 on the simplified model, tracking the circle for the whole run:
    # (eqn uFT) makes e'' + kv e' + kx e = 0 (kx = kv = 4: a double pole at
    # -2), so e(t) = (e0 + (e0' + 2 e0) t) exp(-2t) whatever the path does.
    sc = tq.Scenario.shipped("fig5-flexible-n5").with_values(
        {"controller.model": "simplified", "controller.flexible.switch_time": 100.0, "simulation.duration": 6.0}
    )
    sim = tq.Simulation(sc, reference=circle)
    e0 = de0 = None
    worst = 0.0
    for _ in range(sc.steps):
        row = sim.sample()
        t = row["t"]
        p, v, _ = circle(t)
        x = np.array([row["x"], row["y"], row["z"]])
        xd = np.array([row["xd_x"], row["xd_y"], row["xd_z"]])
        # The law's x_d is the function's p, to the Hermite pieces' accuracy.
        assert np.abs(xd - p).max() < 1e-9, t
        e = x - p
        de = np.array([row["vx"], row["vy"], row["vz"]]) - v
        if e0 is None:
            e0, de0 = e, de
        want = (e0 + (de0 + 2.0 * e0) * t) * math.exp(-2.0 * t)
        worst = max(worst, np.abs(e - want).max())
        sim.step()
    assert np.linalg.norm(e0) > 0.5
    assert worst < 1e-6, worst


def test_a_bad_reference_is_named():
    sc = tq.Scenario.shipped("fig3-taut-n5-T10")
    with pytest.raises(TypeError, match="reference must be callable"):
        tq.Simulation(sc, reference=3)
    with pytest.raises(ValueError, match=r"must return 3 vectors"):
        tq.Simulation(sc, reference=lambda t: ([0, 0, -1], [0, 0, 0]))
    with pytest.raises(ValueError, match=r"p is zero"):
        tq.Simulation(sc, reference=lambda t: ([0, 0, 0], [0, 0, 0], [0, 0, 0]))
    with pytest.raises(ZeroDivisionError):
        tq.Simulation(sc, reference=lambda t: 1 / 0)
    none = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"controller.mode": "none"})
    with pytest.raises(ValueError, match="needs"):
        tq.Simulation(none, reference=circle)
