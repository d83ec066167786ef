"""`tetherquad.gym.TetherEnv`: Gymnasium's own checker, and seeded
episodes that repeat exactly."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import tetherquad as tq  # noqa: E402
from tetherquad.gym import TetherEnv  # noqa: E402


@pytest.mark.parametrize("action", ["residual", "raw"])
def test_check_env_passes(action):
    check_env(TetherEnv(action=action, episode_seconds=0.5), skip_render_check=True)


def episode(env, seed, steps=30):
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_a_seeded_reset_gives_the_same_episode_twice():
    env = TetherEnv(tq.Scenario.shipped("fig3-taut-n5-T10"), episode_seconds=1.0)
    a_obs, a_r = episode(env, seed=3)
    b_obs, b_r = episode(env, seed=3)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_r, b_r)
    c_obs, _ = episode(env, seed=4)
    assert not np.array_equal(a_obs[0], c_obs[0])


def test_zero_residual_is_the_papers_controller():
    # No noise, zero action: the env's run is the scenario's own run.
    sc = tq.Scenario.shipped("fig2-taut-n1")
    env = TetherEnv(sc, init_noise=0.0, control_dt=0.01, episode_seconds=1.0)
    obs, _ = env.reset(seed=0)
    for _ in range(100):
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
    cols = tq.simulate(sc.with_values({"simulation.duration": 1.0}))
    x = np.array([cols["x"][-1], cols["y"][-1], cols["z"][-1]])
    xd = np.array([cols["xd_x"][-1], cols["xd_y"][-1], cols["xd_z"][-1]])
    assert np.array_equal(obs[:3], x - xd)


def test_bad_options_are_refused():
    with pytest.raises(ValueError):
        TetherEnv(action="torque")
    with pytest.raises(ValueError):
        TetherEnv(tq.Scenario.shipped("fig2-taut-n1").with_values({"controller.mode": "none"}))
