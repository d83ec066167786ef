"""The Python controller callback: the built-in controller called from
Python reproduces the native run bit for bit, zeros reproduce `none`, the
callback sees every RK4 stage, and its exceptions propagate."""

import tomllib

import numpy as np
import pytest

import tetherquad as tq
from conftest import SCENARIOS, SHIPPED, assert_bitwise_equal, assert_close


def run(sim, steps):
    """The rows a Simulation records: the initial one, then every step."""
    rows = [sim.sample()]
    for _ in range(steps):
        sim.step()
        rows.append(sim.sample())
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


# Every shipped scenario, run past its Section IV switch (3 s) where it has
# one, plus a truck that speeds up (its apparent gravity).
CASES = [(name, {}) for name in SHIPPED] + [("truck-taut-n10.toml", {"anchor.acceleration": [1.0, 0.5, 0.0]})]


@pytest.mark.parametrize("name, values", CASES)
def test_the_builtin_controller_through_python_reproduces_its_run(name, values):
    sc = tq.Scenario.load(SCENARIOS / name)
    duration = 3.1 if sc.mode == "flexible" else 0.4
    sc = sc.with_values({"simulation.duration": duration, **values})
    native = tq.simulate(sc)
    builtin = tq.Controller(sc)
    calls = []

    def controller(t, state):
        calls.append(t)
        return builtin(t, state)

    got = run(tq.Simulation(sc, controller=controller), sc.steps)
    assert_bitwise_equal(got, native, name)
    rate = tomllib.loads((SCENARIOS / name).read_text()).get("sensors", {}).get("rate")
    if rate is None:
        # Four RK4 stages a step, plus one evaluation per sample.
        assert len(calls) == 4 * sc.steps + sc.steps + 1
    else:
        # A controller at its own rate runs once per update, at the sample
        # of that instant (the step after holds its command).
        period = round(1.0 / (rate * sc.dt))
        assert len(calls) == sc.steps // period + 1
        assert calls == [k * period * sc.dt for k in range(len(calls))] or np.allclose(
            calls, [k * period * sc.dt for k in range(len(calls))], rtol=0, atol=1e-12
        )


def test_the_controller_decides_its_law_at_the_step_it_is_given():
    # Fig. 5 one stage before its switch: the stage at t = 3.0 of the step
    # that began at 2.999 still tracks; a step that begins at 3.0 stabilizes.
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    sim = tq.Simulation(sc)
    state = sim.state()
    c = tq.Controller(sc)
    tracking = c.evaluate(3.0, {**state, "t_step": 2.999})
    stabilizing = c.evaluate(3.0, {**state, "t_step": 3.0})
    assert tracking["f"] != stabilizing["f"]
    assert c.evaluate(3.0, state)["f"] == stabilizing["f"]  # no t_step: decided at t


def test_zeros_reproduce_mode_none():
    sc = tq.Scenario.load(SCENARIOS / "fig3-taut-n5-T10.toml").with_values({"simulation.duration": 0.3})
    none = tq.simulate(sc.with_values({"controller.mode": "none"}))
    got = run(tq.Simulation(sc, controller=lambda t, s: (0.0, [0.0, 0.0, 0.0])), sc.steps)
    # The taut controller's errors and references stay in their columns;
    # everything the plant does is the unforced run's, to rounding: the
    # integrator answers the callback's force on the taut feedforward's kept
    # factors (ω̇(u_a) + G (0 − u_a)) where mode none sweeps with 0 itself.
    plant = [c for c in none if c not in ("eq", "ew", "eR", "eW", "xd_x", "xd_y", "xd_z", "tension_d")]
    assert_close({c: got[c] for c in plant}, {c: none[c] for c in plant}, "zeros vs none")
    assert np.any(got["eq"] != none["eq"])  # the taut errors were really computed


def test_the_callback_sees_the_rk4_stages():
    sc = tq.Scenario.load(SCENARIOS / "fig2-taut-n1.toml")
    seen = []

    def controller(t, state):
        assert state["q"].shape == (1, 3) and state["R"].shape == (3, 3)
        assert state["Omega"].shape == state["x"].shape == state["v"].shape == (3,)
        seen.append(t)
        return (10.0, np.zeros(3))

    sim = tq.Simulation(sc, controller=controller)
    sim.step(2)
    h = sc.dt
    assert seen == [0.0, h / 2, h / 2, h, h, h + h / 2, h + h / 2, 2 * h]
    assert sim.t == 2 * h


class Boom(Exception):
    pass


def test_an_exception_in_the_controller_stops_the_run_and_propagates():
    sc = tq.Scenario.load(SCENARIOS / "fig2-taut-n1.toml")
    builtin = tq.Controller(sc)

    def exploding_controller(t, state):
        if t > 0.0105:
            raise Boom("at t = %g" % t)
        return builtin(t, state)

    sim = tq.Simulation(sc, controller=exploding_controller)
    with pytest.raises(Boom) as e:
        sim.step(100)
    # The traceback reaches into the controller.
    assert any(f.name == "exploding_controller" for f in __import__("traceback").extract_tb(e.value.__traceback__))
    # The state is the one after the last whole step (10 steps: the 11th
    # step's stages reach t = 0.011), as the native run has it.
    assert sim.steps == 10
    ref = tq.Simulation(sc)
    ref.step(10)
    for k, v in ref.state().items():
        assert np.array_equal(sim.state()[k], v), k


@pytest.mark.parametrize(
    "ret, exc",
    [
        ("abc", TypeError),
        (1.0, TypeError),
        ((1.0,), TypeError),
        ((1.0, [0.0, 0.0]), ValueError),
        ((1.0, np.zeros((2, 3))), ValueError),
        ((1.0, ["a", 0.0, 0.0]), TypeError),
        (("f", [0.0, 0.0, 0.0]), TypeError),
        ((float("nan"), [0.0, 0.0, 0.0]), ValueError),
        ((1.0, [0.0, float("inf"), 0.0]), ValueError),
    ],
)
def test_a_bad_controller_return_is_a_python_error(ret, exc):
    sim = tq.Simulation(tq.Scenario.shipped("fig2-taut-n1"), controller=lambda t, s: ret)
    with pytest.raises(exc):
        sim.step()
    assert sim.steps == 0


def test_the_simplified_model_takes_u():
    sc = tq.Scenario.shipped("fig3-taut-n5-T10").with_values(
        {"controller.model": "simplified", "simulation.duration": 0.2}
    )
    native = tq.simulate(sc)
    builtin = tq.Controller(sc)
    got = run(tq.Simulation(sc, controller=lambda t, s: list(builtin(t, s))), sc.steps)
    assert_bitwise_equal(got, native, "simplified")
    with pytest.raises(TypeError):
        tq.Simulation(sc, controller=lambda t, s: (1.0, [0.0, 0.0, 0.0])).step()
    with pytest.raises(ValueError):
        tq.Simulation(sc, controller=lambda t, s: [0.0, 0.0]).step()


def test_a_non_callable_controller_is_refused():
    with pytest.raises(TypeError):
        tq.Simulation(tq.Scenario.shipped("fig2-taut-n1"), controller=3)


def test_set_gains_before_the_first_step_is_the_scenario_with_those_gains():
    sc = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": 0.5})
    want = tq.simulate(sc.with_values({"controller.taut.tension": 20.0, "controller.taut.kq": 9.0}))
    sim = tq.Simulation(sc)
    sim.set_gains({"controller.taut.tension": 20.0, "controller.taut.kq": 9.0})
    assert_bitwise_equal(run(sim, sc.steps), want, "set_gains")
    with pytest.raises(ValueError, match="controller"):
        sim.set_gains({"tether.mass": 1.0})
    with pytest.raises(ValueError, match=r"\[controller.taut\] kq"):
        sim.set_gains({"controller.taut.kq": -1.0})


def test_set_gains_mid_run_moves_the_tension_to_the_new_target():
    sc = tq.Scenario.shipped("fig2-taut-n1")
    sim = tq.Simulation(sc)
    sim.step(5000)
    sim.set_gains({"controller.taut.tension": 8.0})
    sim.step(5000)
    s = sim.sample()
    assert s["tension_d"] == 8.0
    assert abs(s["tension"] - 8.0) < 0.05, s["tension"]


def test_state_round_trips_and_bad_states_are_refused():
    sim = tq.Simulation(tq.Scenario.shipped("fig3-taut-n5-T10"))
    s = sim.state()
    assert s["q"].shape == (5, 3) and np.allclose(np.linalg.norm(s["q"], axis=1), 1.0)
    assert np.allclose(s["x"], s["q"].sum(axis=0) * 1.0)  # five links of 1 m
    sim.set_state({"q": s["q"]})
    assert np.array_equal(sim.state()["q"], s["q"])
    for bad, exc in [
        ({"q": np.zeros((4, 3))}, ValueError),
        ({"q": np.zeros((5, 2))}, ValueError),
        ({"q": np.zeros((5, 3))}, ValueError),
        ({"q": "up"}, TypeError),
        ({"omega": [[0, 0, float("nan")]] * 5}, ValueError),
        ({"R": np.eye(4)}, ValueError),
        ([1, 2], TypeError),
    ]:
        with pytest.raises(exc):
            sim.set_state(bad)
    assert np.array_equal(sim.state()["q"], s["q"])


def test_unknown_keys_and_incomplete_states_are_refused_by_name():
    sc = tq.Scenario.shipped("fig3-taut-n5-T10")
    sim = tq.Simulation(sc)
    s = sim.state()
    with pytest.raises(ValueError, match="'qq'"):
        sim.set_state({"qq": s["q"]})
    # x and v follow from q and omega: a value that disagrees is refused, one
    # that agrees (the dict state() gave) is accepted.
    sim.set_state(s)
    with pytest.raises(ValueError, match=r"state\['x'\]"):
        sim.set_state({**s, "x": s["x"] + 1.0})
    c = tq.Controller(sc)
    with pytest.raises(ValueError, match="'q'"):
        c(0.0, {"x": 1})
    for missing in ["q", "omega", "R", "Omega"]:
        with pytest.raises(ValueError, match=repr(missing)):
            c(0.0, {k: v for k, v in s.items() if k != missing})
    with pytest.raises(ValueError, match="'bogus'"):
        c(0.0, {**s, "bogus": 1.0})
    f, m = c(0.0, s)
    assert np.isfinite(f) and np.all(np.isfinite(m))


def test_an_elastic_tether_tells_the_controller_its_segments():
    # SPEC §8: the state a callback gets carries the segments' current
    # lengths (stretched or slack, not the rest length L/n) and masses.
    sc = tq.Scenario.shipped("slack-elastic-n20").with_values({"simulation.duration": 0.01})
    assert sc.tether_model == "elastic"
    seen = []
    builtin = tq.Controller(sc)

    def controller(t, state):
        seen.append(np.array(state["link_lengths"]))
        return builtin(t, state)

    sim = tq.Simulation(sc, controller=controller)
    sim.step(4)
    assert len(seen) >= 16
    rest = 5.0 / 20
    assert any(abs(l - rest) > 1e-6 for l in seen[-1]), "the lengths are the rest lengths"
    with pytest.raises(ValueError, match="nodes"):
        sim.set_state({"q": sim.state()["q"]})
