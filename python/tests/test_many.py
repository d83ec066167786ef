"""`simulate_many`: the same results as one run at a time, in input
order, in parallel with the GIL released."""

import os
import threading
import time

import pytest

import tetherquad as tq
from conftest import assert_bitwise_equal


def eight():
    fig3 = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": 2.0})
    fig5 = tq.Scenario.shipped("fig5-flexible-n5").with_values({"simulation.duration": 4.0})
    out = [fig3.with_values({"controller.taut.tension": t}) for t in (5.0, 10.0, 15.0, 20.0)]
    out += [fig5.with_values({"controller.flexible.kx": k}) for k in (2.0, 3.0, 4.0)]
    out.append(tq.Scenario.shipped("fig2-taut-n1"))
    return out


def test_simulate_many_equals_single_runs_in_input_order():
    scenarios = eight()
    many = tq.simulate_many(scenarios, threads=2, record_every=3)
    assert len(many) == 8
    for k, (sc, got) in enumerate(zip(scenarios, many)):
        assert_bitwise_equal(got, tq.simulate(sc, record_every=3), f"scenario {k}")


def best_of(f, tries=3):
    best = float("inf")
    for _ in range(tries):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs 2 cores")
@pytest.mark.skipif(
    os.environ.get("TETHERQUAD_SKIP_SPEEDUP") == "1",
    reason="TETHERQUAD_SKIP_SPEEDUP=1: the cores are shared with other work, a timing means nothing",
)
def test_two_threads_are_at_least_1_6_times_faster_than_one():
    # Eight equal runs of about 0.1 s each; little recorded, so the physics dominates.
    sc = tq.Scenario.shipped("fig5-flexible-n5").with_values({"simulation.duration": 12.0})
    batch = [sc] * 8

    def ratio():
        # In turns, the best of five each.
        one, two = float("inf"), float("inf")
        for _ in range(5):
            one = min(one, best_of(lambda: tq.simulate_many(batch, threads=1, record_every=1000), 1))
            two = min(two, best_of(lambda: tq.simulate_many(batch, threads=2, record_every=1000), 1))
        return one, two

    # On this shared 2-core VM the second core is now and then taken for a
    # few seconds (seen: 1.60x in one measurement, 1.8-2.1x in the ones
    # around it), so a short measurement is repeated up to three times; a
    # serial simulate_many (about 1.0x) fails every one of them.
    seen = []
    for _ in range(3):
        one, two = ratio()
        seen.append(f"1 thread {one:.3f} s, 2 threads {two:.3f} s: {one / two:.2f}x")
        if one / two >= 1.6:
            break
    assert one / two >= 1.6, "; ".join(seen)


def test_the_gil_is_released_while_a_run_goes_on():
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    done = threading.Event()
    ticks = 0

    def work():
        tq.simulate_many([sc, sc], threads=1, record_every=1000)
        done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    wall = time.perf_counter() - t0
    # Held GIL: the loop would tick about once (at the start); released,
    # it ticks about once a millisecond for the run's 0.3 s or so.
    assert wall > 0.05 and ticks > 20, (wall, ticks)


def test_a_diverged_run_in_a_batch_names_its_index():
    good = tq.Scenario.shipped("fig2-taut-n1").with_values({"simulation.duration": 0.5})
    bad = good.with_values(
        {"simulation.duration": 10.0, "controller.attitude.kR": 1.0, "controller.attitude.kOmega": 1.0, "controller.attitude.eps": 0.05}
    )
    with pytest.raises(tq.Diverged) as e:
        tq.simulate_many([good, bad, good])
    assert e.value.index == 1 and len(e.value.columns["t"]) > 1


def test_bad_arguments_are_python_errors():
    with pytest.raises(ValueError):
        tq.simulate_many([tq.Scenario.shipped("fig2-taut-n1")], threads=0)
    with pytest.raises(TypeError):
        tq.simulate_many(5)
    with pytest.raises(TypeError):
        tq.simulate_many([1, 2])
    assert tq.simulate_many([]) == []
