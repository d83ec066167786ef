"""`tetherquad.gym.TetherVecEnv`: every environment of the batch is the
single `TetherEnv` for the same seed and actions, bit for bit (the same
native engine, batched and on threads; `test_gym.py` holds the single env
to the environment written on the Python controller API), with
Gymnasium's next-step autoreset, step for step what Gymnasium's own SyncVectorEnv
of the single env gives."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tetherquad as tq  # noqa: E402
from tetherquad.gym import TetherEnv, TetherVecEnv  # noqa: E402


def singles(kwargs, n, seed, actions):
    """The single envs' rollouts: observations, rewards, terminated, truncated per step."""
    out = []
    for i in range(n):
        env = TetherEnv(**kwargs)
        obs, _ = env.reset(seed=seed + i)
        rows = [(obs, 0.0, False, False)]
        for a in actions[:, i]:
            obs, r, term, trunc, _ = env.step(a)
            rows.append((obs, r, term, trunc))
            if term or trunc:
                break
        out.append(rows)
    return out


@pytest.mark.parametrize(
    "name, action",
    [("fig3-taut-n5-T10", "residual"), ("fig5-flexible-n5", "residual"), ("fig2-taut-n1", "raw")],
)
def test_each_env_of_the_batch_is_the_single_env(name, action):
    kwargs = dict(scenario=tq.Scenario.shipped(name), action=action, episode_seconds=0.3)
    n, steps, seed = 3, 40, 11
    vec = TetherVecEnv(n, threads=2, **kwargs)
    rng = np.random.default_rng(5)
    actions = rng.uniform(-0.3, 0.3, size=(steps, n, vec.single_action_space.shape[0])).astype(np.float32)
    want = singles(kwargs, n, seed, actions)
    obs, _ = vec.reset(seed=seed)
    for i in range(n):
        assert np.array_equal(obs[i], want[i][0][0]), i
    ended = np.zeros(n, dtype=bool)
    for k in range(steps):
        obs, r, term, trunc, info = vec.step(actions[k])
        for i in range(n):
            if ended[i] or k + 1 >= len(want[i]):
                continue
            w_obs, w_r, w_term, w_trunc = want[i][k + 1]
            assert np.array_equal(obs[i], w_obs), (i, k)
            assert r[i] == w_r, (i, k, r[i], w_r)
            assert (term[i], trunc[i]) == (w_term, w_trunc), (i, k)
            ended[i] = w_term or w_trunc
    assert ended.all(), "the episodes ran to their truncation"


@pytest.mark.parametrize("tether", ["rigid", "elastic"])
def test_each_env_with_the_reel_action_is_the_single_env(tmp_path, tether):
    if tether == "rigid":
        text = (__import__("conftest").SCENARIOS / "fig3-taut-n5-T10.toml").read_text()
        path = tmp_path / "drum.toml"
        path.write_text(text + '\n[winch]\nmode = "speed"\nspeed = 0.0\nmax_length = 20.0\n')
        sc = tq.Scenario.load(str(path))
    else:
        sc = tq.Scenario.shipped("slack-elastic-n20")
    kwargs = dict(scenario=sc, reel=0.5, episode_seconds=0.2)
    n, steps, seed = 2, 20, 3
    vec = TetherVecEnv(n, **kwargs)
    rng = np.random.default_rng(9)
    actions = rng.uniform(-1.0, 1.0, size=(steps, n, 5)).astype(np.float32)
    want = singles(kwargs, n, seed, actions)
    vec.reset(seed=seed)
    for k in range(steps):
        obs, r, *_ = vec.step(actions[k])
        for i in range(n):
            assert np.array_equal(obs[i], want[i][k + 1][0]), (tether, i, k)
            assert r[i] == want[i][k + 1][1]


def test_next_step_autoreset_starts_an_ended_env_again():
    # 0.05 s episodes at 10 ms: truncated at the 5th step; the 6th resets it
    # (reward 0, not ended) to the start the env's own generator draws next.
    kwargs = dict(scenario=tq.Scenario.shipped("fig3-taut-n5-T10"), episode_seconds=0.05)
    vec = TetherVecEnv(2, **kwargs)
    single = TetherEnv(**kwargs)
    vec.reset(seed=7)
    single.reset(seed=7)
    zero = np.zeros((2, 4), dtype=np.float32)
    for k in range(5):
        obs, r, term, trunc, info = vec.step(zero)
    assert trunc.all() and not term.any()
    obs, r, term, trunc, info = vec.step(zero)
    assert np.array_equal(r, [0.0, 0.0]) and not (term.any() or trunc.any())
    again, _ = single.reset()  # the same generator's next draw
    assert np.array_equal(obs[0], again)
    assert np.all(info["t"] == 0.0)


def test_a_diverging_env_terminates_alone():
    # A huge raw moment in env 0 only: it diverges and terminates with −100;
    # env 1 flies on.
    kwargs = dict(scenario=tq.Scenario.shipped("fig2-taut-n1"), action="raw", m_scale=50.0, episode_seconds=5.0)
    vec = TetherVecEnv(2, **kwargs)
    vec.reset(seed=0)
    a = np.zeros((2, 4), dtype=np.float32)
    a[0, 1:] = 1.0
    for _ in range(200):
        obs, r, term, trunc, info = vec.step(a)
        if term[0]:
            break
    assert term[0] and r[0] == -100.0 and "diverged" in info and "diverged" in info["diverged"][0]
    assert not term[1] and info["diverged"][1] is None


def test_the_batch_spaces_and_bad_arguments():
    vec = TetherVecEnv(4, scenario=tq.Scenario.shipped("fig3-taut-n5-T10"))
    assert vec.observation_space.shape == (4,) + vec.single_observation_space.shape
    assert vec.action_space.shape == (4, 4)
    obs, _ = vec.reset(seed=1)
    assert vec.observation_space.contains(obs)
    with pytest.raises(ValueError):
        TetherVecEnv(0)
    with pytest.raises(ValueError):
        vec.step(np.zeros((3, 4)))


def test_reset_envs_restarts_now_and_the_next_step_steps_them():
    # The same-step reset that stable-baselines3's VecEnv wants: env 1
    # restarts from its generator's next draw, like the single env's reset().
    kwargs = dict(scenario=tq.Scenario.shipped("fig3-taut-n5-T10"), episode_seconds=0.05)
    vec = TetherVecEnv(2, **kwargs)
    single = TetherEnv(**kwargs)
    vec.reset(seed=4)
    single.reset(seed=5)  # env 1's seed
    zero = np.zeros((2, 4), dtype=np.float32)
    for _ in range(5):
        _, _, _, trunc, _ = vec.step(zero)
    assert trunc.all()
    obs = vec.reset_envs([1])
    assert np.array_equal(obs[0], single.reset()[0])
    o, r, term, trunc, info = vec.step(zero)
    assert info["t"][1] > 0.0 and r[1] != 0.0, "env 1 stepped, not autoreset"
    assert info["t"][0] == 0.0 and r[0] == 0.0, "env 0 autoreset"


@pytest.mark.parametrize("threads", [1, 3])
def test_rollouts_equal_gymnasiums_own_sync_vector_env_across_autoresets(threads):
    # Gymnasium's SyncVectorEnv of the single env is the reference for the
    # vector API: seeds s + i, next-step autoreset (reward 0, not ended,
    # the env's generator drawing the next start). Episodes end at
    # different steps: truncated at 0.12 s, or terminated once ‖e_x‖ passes
    # max_error under random residuals (‖e_x‖ starts at 7.0-7.1 m here:
    # Fig. 3's x_d is on the figure-eight, away from the start).
    kwargs = dict(scenario=tq.Scenario.shipped("fig3-taut-n5-T10"), episode_seconds=0.12, max_error=7.12, m_scale=0.5)
    n = 5
    ours = TetherVecEnv(n, threads=threads, **kwargs)
    theirs = gym.vector.SyncVectorEnv([lambda: TetherEnv(**kwargs) for _ in range(n)])
    assert theirs.metadata["autoreset_mode"] == ours.metadata["autoreset_mode"]
    a_obs, _ = ours.reset(seed=21)
    b_obs, _ = theirs.reset(seed=21)
    assert a_obs.tobytes() == b_obs.tobytes()
    rng = np.random.default_rng(8)
    ended = {"terminated": 0, "truncated": 0, "reset": 0}
    for k in range(60):
        act = rng.uniform(-1.0, 1.0, (n, 4)).astype(np.float32)
        a, b = ours.step(act), theirs.step(act)
        for item, name in zip(range(4), ("observation", "reward", "terminated", "truncated")):
            assert np.asarray(a[item]).tobytes() == np.asarray(b[item]).tobytes(), f"step {k}: {name}"
        assert np.array_equal(a[4]["t"], b[4]["t"]), f"step {k}: t"
        ended["terminated"] += int(a[2].sum())
        ended["truncated"] += int(a[3].sum())
        ended["reset"] += int((a[4]["t"] == 0.0).sum())
    # The case covers what it says: both kinds of end, and the resets after them.
    assert ended["terminated"] >= 3 and ended["truncated"] >= 3 and ended["reset"] >= 6, ended
