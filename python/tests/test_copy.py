"""`copy.deepcopy` of a run part way (`TetherEnv`, `TetherVecEnv`,
`Simulation`): the copy goes on exactly as the original would, which a
replay of the same actions from the start checks, and neither sees the
other's steps (a search branching from a state). Pickling is refused with
what to do instead."""

import copy
import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tetherquad as tq  # noqa: E402
from tetherquad.gym import TetherEnv, TetherVecEnv  # noqa: E402

# Sensors with noise and delay (their buffers are state), wind with
# gusts on an elastic winch with the reel action, and the paper's Fig. 3.
CASES = [
    ("fig3-taut-n5-T10", {}),
    ("noisy-flexible-n5", {}),
    ("winch-wind-n10", {"reel": 0.5}),
]


def actions(env, k, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-0.3, 0.3, env.action_space.shape).astype(np.float32) for _ in range(k)]


def same(a, b, what):
    """Two step results (obs, reward, terminated, truncated, info) bit for bit."""
    assert np.asarray(a[0]).tobytes() == np.asarray(b[0]).tobytes(), f"{what}: observation"
    for k in (1, 2, 3):
        assert np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes(), f"{what}: item {k}"
    assert np.asarray(a[4]["t"]).tobytes() == np.asarray(b[4]["t"]).tobytes(), f"{what}: t"


@pytest.mark.parametrize("name,kw", CASES, ids=[c[0] for c in CASES])
def test_a_deep_copy_of_an_env_goes_on_as_the_original_and_alone(name, kw):
    sc = tq.Scenario.shipped(name)
    env = TetherEnv(sc, **kw)
    env.reset(seed=5)
    before, after, other = actions(env, 12, 1), actions(env, 12, 2), actions(env, 12, 3)
    for a in before:
        env.step(a)
    wanderer = copy.deepcopy(env)
    for a in other:
        wanderer.step(a)
    # Made after the first copy wandered off: it still copies env's state.
    twin = copy.deepcopy(env)
    shallow = copy.copy(env)  # an env's copy.copy is its deep copy
    replay = TetherEnv(sc, **kw)
    replay.reset(seed=5)
    for a in before:
        replay.step(a)
    for k, a in enumerate(after):
        want = replay.step(a)
        same(env.step(a), want, f"{name}: the original, step {k}")
        same(twin.step(a), want, f"{name}: the copy, step {k}")
        same(shallow.step(a), want, f"{name}: copy.copy, step {k}")
    # The copies carry the generator too: the next unseeded reset is the
    # original's (the rigid chains' resets draw from it; the elastic
    # winch's start does not).
    assert np.array_equal(env.reset()[0], twin.reset()[0])
    # The wanderer went its own way.
    assert not np.array_equal(wanderer.state()["x"], env.state()["x"])


@pytest.mark.parametrize("when", ["part way", "an autoreset pending"])
def test_a_deep_copy_of_the_vector_env_goes_on_as_the_original(when):
    sc = tq.Scenario.shipped("fig3-taut-n5-T10")
    kw = dict(episode_seconds=0.25, threads=2)
    env = TetherVecEnv(4, sc, **kw)
    env.reset(seed=9)
    rng = np.random.default_rng(4)
    # Steps of 10 ms: every env truncates at 0.25 s, step 25, and resets at
    # the next; copied at step 10, or at 25 with the autoresets pending.
    k0 = 10 if when == "part way" else 25
    before = [rng.uniform(-0.3, 0.3, env.action_space.shape) for _ in range(k0)]
    after = [rng.uniform(-0.3, 0.3, env.action_space.shape) for _ in range(30)]
    for a in before:
        last = env.step(a)
    assert last[3].all() == (when != "part way")
    wanderer = copy.deepcopy(env)
    wanderer.step(after[0] * 0.5)
    twin = copy.deepcopy(env)
    shallow = copy.copy(env)  # an env's copy.copy is its deep copy
    replay = TetherVecEnv(4, sc, **kw)
    replay.reset(seed=9)
    for a in before:
        replay.step(a)
    for k, a in enumerate(after):
        want = replay.step(a)
        same(env.step(a), want, f"the original, step {k}")
        same(twin.step(a), want, f"the copy, step {k}")
        same(shallow.step(a), want, f"copy.copy, step {k}")


class Counting:
    """A Python controller with state of its own: how often it was called."""

    def __init__(self, sc):
        self.law = tq.Controller(sc)
        self.calls = 0

    def __call__(self, t, state):
        self.calls += 1
        return self.law(t, state)


def test_a_deep_copy_of_a_simulation_copies_its_python_controller():
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    mine = Counting(sc)
    sim = tq.Simulation(sc, controller=mine)
    sim.step(3100)  # past the flexible law's switch at 3 s, which it latched
    twin = copy.deepcopy(sim)
    replay = tq.Simulation(sc, controller=Counting(sc))
    replay.step(3100)
    calls = mine.calls
    twin.step(200)
    # The copy called a copy of the controller, not this one.
    assert mine.calls == calls
    sim.step(200)
    replay.step(200)
    assert mine.calls > calls
    for name, s in (("the original", sim), ("the copy", twin)):
        assert s.t == replay.t
        for k, v in replay.state().items():
            assert np.asarray(s.state()[k]).tobytes() == np.asarray(v).tobytes(), f"{name}: {k}"
    # copy.copy shares the controller, as it shares any attribute.
    shallow, calls = copy.copy(sim), mine.calls
    shallow.step(1)
    assert mine.calls > calls


class Steering:
    """A controller that keeps a handle on its simulation (to read its
    time, say): the copy's must be the copy."""

    def __init__(self, sc):
        self.law = tq.Controller(sc)
        self.sim = None

    def __call__(self, t, state):
        return self.law(t, state)


def test_a_controller_that_refers_to_its_simulation_refers_to_the_copy():
    sc = tq.Scenario.shipped("fig2-taut-n1")
    steering = Steering(sc)
    sim = tq.Simulation(sc, controller=steering)
    steering.sim = sim
    sim.step(10)
    # The simulation is in the memo before its controller is copied, so
    # the controller's copy refers to the simulation's copy, and the list's
    # second item is that same controller's copy, not a third run's.
    both = copy.deepcopy([sim, steering])
    assert both[0] is not sim and both[1] is not steering
    assert both[1].sim is both[0]
    pair = copy.deepcopy({"sim": sim, "law": steering})
    assert pair["law"].sim is pair["sim"]


def test_a_copied_controller_is_another_object_with_the_same_answers():
    sc = tq.Scenario.shipped("fig5-flexible-n5")
    law = tq.Controller(sc)
    sim = tq.Simulation(sc)
    states = []
    for _ in range(40):
        sim.step(100)  # past the switch at 3 s
        states.append((sim.t, sim.state()))
    law(*states[0])
    twin, shallow = copy.deepcopy(law), copy.copy(law)
    assert twin is not law and shallow is not law
    for t, s in states:
        want = law.evaluate(t, s)
        for other in (twin, shallow):
            got = other.evaluate(t, s)
            for k, v in want.items():
                assert np.asarray(got[k]).tobytes() == np.asarray(v).tobytes(), (t, k)


def test_pickling_a_run_is_refused_with_what_to_do():
    sc = tq.Scenario.shipped("fig2-taut-n1")
    for obj in (TetherEnv(), TetherVecEnv(2, threads=1), tq.Simulation(sc), tq.Controller(sc)):
        with pytest.raises(TypeError, match="copy.deepcopy"):
            pickle.dumps(obj)
