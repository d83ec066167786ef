"""Ctrl+C (SIGINT) while a run goes on in native code with the GIL
released: the call raises KeyboardInterrupt within milliseconds, not after
the run (the take-off scenario's 1.9 M steps take 40 s or more), and the
package goes on working. Before, the interrupt waited for the whole run
and then surfaced in the next Python call (once as a panic in numpy's
first import)."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import tetherquad as tq
from tetherquad import sweep

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGINT") or os.name != "posix", reason="needs POSIX signals")

LONG = "takeoff-winch-n10"


def interrupted(call, after=0.3):
    """Runs `call` with a SIGINT `after` s into it: the seconds from the
    signal to the KeyboardInterrupt."""
    sent = []

    def fire():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    # Python's own SIGINT handler, whatever this process inherited: a
    # process started in the background of a non-interactive shell (CI)
    # has SIGINT ignored, and Python then installs none.
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(after, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
    assert sent, "the call ended before the signal"
    return time.perf_counter() - sent[0]


def long_scenario():
    sc = tq.Scenario.shipped(LONG)
    assert sc.steps > 1_000_000
    return sc


@pytest.mark.parametrize(
    "what",
    ["simulate", "simulate_many on 2 threads", "simulate_many in lanes", "summarize", "a sweep", "Simulation.step"],
)
def test_ctrl_c_stops_a_long_run_at_once(what):
    sc = long_scenario()
    if what == "simulate":
        call = lambda: tq.simulate(sc, record_every=1000)  # noqa: E731
    elif what == "simulate_many on 2 threads":
        call = lambda: tq.simulate_many([sc] * 4, threads=2, record_every=1000)  # noqa: E731
    elif what == "simulate_many in lanes":
        # Free chains of one n go in SIMD lanes: 4 of 200 s at dt = 1e-5.
        free = tq.Scenario.from_toml(
            open(os.path.join(os.path.dirname(__file__), "..", "..", "assets", "scenarios", "fig2-taut-n1.toml")).read()
        ).with_values({"controller.mode": "none", "simulation.dt": 1e-5, "simulation.duration": 200.0})
        call = lambda: tq.simulate_many([free] * 8, threads=2, record_every=100_000)  # noqa: E731
    elif what == "summarize":
        call = lambda: tq.summarize(sc)  # noqa: E731
    elif what == "a sweep":
        path = os.path.join(os.path.dirname(__file__), "..", "..", "assets", "scenarios", LONG + ".toml")
        call = lambda: sweep.rows(path, ["controller.taut.tension=7,8"], threads=2)  # noqa: E731
    else:
        sim = tq.Simulation(sc)
        call = lambda: sim.step(sc.steps)  # noqa: E731
    delay = interrupted(call)
    # Measured here: 2-36 ms. The bound is far below the 40 s run.
    assert delay < 2.0, f"{what}: KeyboardInterrupt {delay:.2f} s after the signal"
    if what == "Simulation.step":
        # Stopped at a whole step, from where it goes on.
        assert sim.steps > 0 and sim.t == pytest.approx(sim.steps * sc.dt, rel=1e-12)
        sim.step(10)


def test_after_an_interrupt_runs_give_their_usual_bits():
    sc = tq.Scenario.shipped("fig2-taut-n1").with_values({"simulation.duration": 1.0})
    before = tq.simulate(sc)
    interrupted(lambda: tq.simulate_many([long_scenario()] * 2, threads=2, record_every=1000))
    after = tq.simulate(sc)
    for k, v in before.items():
        assert np.asarray(after[k]).tobytes() == np.asarray(v).tobytes(), k


def signalled(call, sig, after):
    """`call()` with `sig` sent `after` s into it; its result."""
    timer = threading.Timer(after, lambda: os.kill(os.getpid(), sig))
    timer.start()
    try:
        return call()
    finally:
        timer.cancel()


def test_a_handler_that_does_not_raise_leaves_the_run_as_it_would_be():
    # 20 000 steps of Fig. 5 (about 0.5 s), a handler that only notes the
    # signal: the run goes on to its end with its usual bits.
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    want = tq.simulate(sc, record_every=100)
    seen = []
    old = signal.signal(signal.SIGINT, lambda *_: seen.append(time.perf_counter()))
    try:
        got = signalled(lambda: tq.simulate(sc, record_every=100), signal.SIGINT, 0.1)
    finally:
        signal.signal(signal.SIGINT, old)
    assert seen, "the handler ran"
    for k, v in want.items():
        assert np.asarray(got[k]).tobytes() == np.asarray(v).tobytes(), k


def test_a_handler_may_read_the_simulation_a_long_step_is_advancing():
    # Between slices the Simulation is free: a handler reads its time, and
    # the call goes on to the end, the same state as without the signal.
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    sim, ref = tq.Simulation(sc), tq.Simulation(sc)
    seen = []
    old = signal.signal(signal.SIGUSR1, lambda *_: seen.append(sim.t))
    try:
        signalled(lambda: sim.step(sc.steps), signal.SIGUSR1, 0.1)
    finally:
        signal.signal(signal.SIGUSR1, old)
    ref.step(sc.steps)
    assert len(seen) == 1 and 0.0 < seen[0] < sc.duration, seen
    assert sim.steps == sc.steps
    for k, v in ref.state().items():
        assert np.asarray(sim.state()[k]).tobytes() == np.asarray(v).tobytes(), k
