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


def thread_cpu():
    """CPU seconds of each thread of this process, from /proc (Linux)."""
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{tid}/stat") as f:
                rest = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        # After the name: state is field 3, utime 14, stime 15.
        out[tid] = (int(rest[11]) + int(rest[12])) / tick
    return out


def busy_threads(batch, threads):
    """The threads that did a share of the work of simulate_many(batch):
    CPU time per thread, sampled every few ms while it runs (a worker that
    exits keeps its last sample). CPU time, unlike a wall-clock ratio, is
    not changed by other work on the machine."""
    seen = {}
    done = threading.Event()
    go = threading.Event()

    def watch():
        go.wait()
        while not done.is_set():
            for tid, c in thread_cpu().items():
                seen[tid] = max(seen.get(tid, 0.0), c)
            time.sleep(0.003)

    w = threading.Thread(target=watch)
    w.start()
    before = thread_cpu()
    go.set()
    tq.simulate_many(batch, threads=threads, record_every=1000)
    for tid, c in thread_cpu().items():
        seen[tid] = max(seen.get(tid, 0.0), c)
    done.set()
    w.join()
    used = {tid: c - before.get(tid, 0.0) for tid, c in seen.items()}
    total = sum(used.values())
    return sorted(c for c in used.values() if c > 0.25 * total / threads), total


def two_halves_side_by_side(batch):
    """CPU seconds of the reference for threads=2: the two halves of the
    batch run at the same time by two Python threads, one simulate_many of
    one thread each. Two busy threads on this machine may cost more CPU per
    unit of work than one (SMT siblings, a shared VM's cache), so the
    reference pays that cost too, measured at the same time."""
    half = len(batch) // 2
    parts = [batch[:half], batch[half:]]
    workers = [
        threading.Thread(target=tq.simulate_many, args=(p,), kwargs={"threads": 1, "record_every": 1000})
        for p in parts
    ]
    t0 = time.process_time()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    return time.process_time() - t0


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux's /proc")
def test_two_threads_share_the_work_and_one_does_it_alone():
    # Eight equal runs of about 0.1 s each; little recorded, so the physics dominates.
    sc = tq.Scenario.shipped("fig5-flexible-n5").with_values({"simulation.duration": 12.0})
    batch = [sc] * 8
    one, cpu1 = busy_threads(batch, 1)
    assert len(one) == 1, f"threads=1 ran on {len(one)} threads: {one}"
    # threads=2 and its reference in turns, the least of two each: what a
    # second thread costs changes with what else the machine runs.
    cpu2, ref = float("inf"), float("inf")
    for _ in range(2):
        two, c = busy_threads(batch, 2)
        assert len(two) == 2, f"threads=2 ran on {len(two)} threads: {two}"
        # Each of the two did at least a third of the work.
        assert min(two) > c / 3, two
        cpu2 = min(cpu2, c)
        ref = min(ref, two_halves_side_by_side(batch))
    # Splitting the batch costs about what running its halves side by side
    # does (up to 1.18x of it seen here, from run to run on a shared VM); a
    # worker that ran each scenario twice, or spun waiting for work, would
    # cost twice the reference (1.8-2.4x measured with a doubled batch).
    assert cpu2 < 1.5 * ref + 0.05, (cpu1, cpu2, ref)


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


def free_chain(n, mass=0.755, tether_mass=0.3, tilt=0.3, dt=1e-3, duration=0.5, controller='mode = "none"'):
    d = f"[{tilt}, 0.0, 1.0]"
    return tq.Scenario.from_toml(
        f"""[quadrotor]
mass = {mass}
inertia = [0.0043, 0.0043, 0.0080]
[tether]
links = {n}
mass = {tether_mass}
length = 5.0
[initial]
directions = [{", ".join([d] * n)}]
[controller]
{controller}
[simulation]
dt = {dt}
duration = {duration}
"""
    )


def test_lanes_give_every_run_its_own_rows_bit_for_bit():
    # Six chains of n = 4 that fit in lanes (free and open-loop, masses,
    # shapes and steps that differ), one of another n and a closed loop,
    # shuffled: simulate_many groups them, each result is its single run.
    open_loop = 'mode = "open-loop"\nmodel = "full"\n[controller.open_loop]\nf = 12.0\nmoment = [0.0, 0.001, 0.0]'
    batch = [
        free_chain(4),
        free_chain(4, mass=0.9, tilt=0.5),
        free_chain(6),
        free_chain(4, tether_mass=0.5, dt=2e-3, duration=1.0),
        tq.Scenario.shipped("fig2-taut-n1").with_values({"simulation.duration": 0.5}),
        free_chain(4, controller=open_loop),
        free_chain(4, tilt=-0.2, controller='mode = "none"\nmodel = "simplified"'),
        free_chain(4, mass=0.6, tilt=1.5),
    ]
    many = tq.simulate_many(batch, threads=2, record_every=9)
    alone = tq.simulate_many(batch, threads=2, record_every=9, lanes=False)
    for k, sc in enumerate(batch):
        want = tq.simulate(sc, record_every=9)
        assert_bitwise_equal(many[k], want, f"scenario {k} in lanes")
        assert_bitwise_equal(alone[k], want, f"scenario {k} alone")
    # The chains moved (rows that differ from the start, not a still life).
    assert abs(many[1]["x"][-1] - many[1]["x"][0]) > 0.1


def test_a_lane_that_diverges_stops_alone_and_is_named():
    good = [free_chain(4, tilt=0.1 * k) for k in range(3)]
    # dt = 0.25 s: far past RK4's stable step; 2 steps as the others' 500.
    bad = free_chain(4, dt=0.25, duration=125.0)
    with pytest.raises(tq.Diverged) as alone:
        tq.simulate(bad)
    with pytest.raises(tq.Diverged) as e:
        tq.simulate_many([good[0], bad, good[1], good[2]], threads=1)
    assert e.value.index == 1
    assert e.value.t == alone.value.t and e.value.reason == alone.value.reason
    assert_bitwise_equal(e.value.columns, alone.value.columns, "the diverged lane's rows")


def test_lanes_cost_less_cpu_than_one_run_at_a_time():
    # If the lanes silently fell back to single runs, the rows would still
    # be equal; the CPU time says whether they ran together. Measured
    # here: about 2.5-3x less; the bound leaves room for a noisy machine.
    batch = [free_chain(20, tilt=0.1 + 0.05 * k, duration=3.0) for k in range(8)]

    def cpu(lanes):
        best = float("inf")
        for _ in range(3):
            t0 = time.process_time()
            tq.simulate_many(batch, threads=1, record_every=1000, lanes=lanes)
            best = min(best, time.process_time() - t0)
        return best

    alone, together = cpu(False), cpu(True)
    assert together < 0.7 * alone, (together, alone)
