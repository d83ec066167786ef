"""`tetherquad.gym.TetherEnv`: Gymnasium's own checker, seeded episodes
that repeat exactly, and each episode against the same environment
written independently on the Python controller API (a callback at every
RK4 stage adding the residual to `tetherquad.Controller`)."""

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


class CallbackEnv:
    """The environment as its docstring defines it, on the public Python
    API: `tetherquad.Simulation` driven by a callable that adds the action
    (scaled) to `tetherquad.Controller`'s output at every RK4 stage, the
    observation from `state()` and `sample()`, the reward from them. The
    native env must give its numbers bit for bit."""

    def __init__(self, env):
        self.env = env
        sc = env.scenario
        self.base = tq.Controller(sc) if env.action_mode == "residual" else None
        self.action = np.zeros(env.action_space.shape)
        self.sim = None

    def control(self, t, state):
        e = self.env
        a = self.action[:-1] if e.reel else self.action
        if e.full:
            f, m = a[0] * e.f_scale, a[1:] * e.m_scale
            if self.base is not None:
                f0, m0 = self.base(t, state)
                return (f0 + f, m0 + m)
            return (e.hover + f, m)
        u = a * e.f_scale
        return u if self.base is None else self.base(t, state) + u

    def observe(self):
        s, row = self.sim.state(), self.sim.sample()
        e_x = s["x"] - np.array([row["xd_x"], row["xd_y"], row["xd_z"]])
        e_t = row["tension"] - row["tension_d"] if row["tension_d"] != 0.0 else 0.0
        parts = [e_x, s["v"], s["R"].ravel(), s["Omega"], s["q"].ravel(), s["omega"].ravel(), [e_t]]
        if self.env.reel:
            parts.append([row["length"], row["reel_speed"]])
        return np.concatenate(parts), float(e_x[0] ** 2 + e_x[1] ** 2 + e_x[2] ** 2), e_t

    def reset(self, seed):
        e = self.env
        rng, _ = gym.utils.seeding.np_random(seed)
        self.action[:] = 0.0
        self.sim = tq.Simulation(e.scenario, controller=self.control)
        if e.init_noise > 0.0 and e.scenario.tether_model == "rigid":
            q = self.sim.state()["q"]
            self.sim.set_state({"q": q + e.init_noise * rng.standard_normal(q.shape)})
        return self.observe()[0]

    def step(self, action):
        e = self.env
        self.action[:] = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        if e.reel:
            self.sim.set_reel_speed(float(self.action[-1]) * e.reel)
        self.sim.step(e.substeps)
        obs, ex2, et = self.observe()
        squares = sum(float(x) * float(x) for x in self.action)
        reward = -(ex2 + e.tension_weight * et * et + e.action_weight * squares)
        return obs, reward, self.sim.t >= e.episode_seconds - 1e-9


@pytest.mark.parametrize(
    "name, kwargs",
    [
        ("fig3-taut-n5-T10", dict()),
        ("fig5-flexible-n5", dict(tension_weight=0.3)),
        ("fig2-taut-n1", dict(action="raw", f_scale=2.0)),
        ("slack-elastic-n20", dict(reel=0.5)),
        ("fig5-flexible-n5/simplified", dict()),
        ("fig3-taut-n5-T10/simplified", dict(action="raw")),
    ],
)
def test_each_step_is_the_environment_written_on_the_python_controller_api(name, kwargs):
    name, _, model = name.partition("/")
    sc = tq.Scenario.shipped(name)
    if model:
        sc = sc.with_values({"controller.model": model})
    env = TetherEnv(sc, episode_seconds=0.15, **kwargs)
    assert env.action_space.shape == ((3,) if model else (5,) if env.reel else (4,))
    ref = CallbackEnv(env)
    obs = env.reset(seed=21)[0]
    assert np.array_equal(obs, ref.reset(21))
    rng = np.random.default_rng(4)
    for k in range(15):
        a = rng.uniform(-1.0, 1.0, size=env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        w_obs, w_r, w_trunc = ref.step(a)
        assert np.array_equal(obs, w_obs), (name, k, np.max(np.abs(obs - w_obs)))
        assert r == w_r and (term, trunc) == (False, w_trunc), (name, k, r, w_r)
        assert info["t"] == ref.sim.t
        assert env.state()["x"].tolist() == ref.sim.state()["x"].tolist()
    assert trunc, "the episode ran to its truncation"


def test_bad_options_are_refused():
    with pytest.raises(ValueError):
        TetherEnv(action="torque")
    with pytest.raises(ValueError):
        TetherEnv(tq.Scenario.shipped("fig2-taut-n1").with_values({"controller.mode": "none"}))


@pytest.mark.parametrize("name", [p.removesuffix(".toml") for p in __import__("conftest").SHIPPED])
def test_the_papers_controller_alone_runs_every_shipped_scenario_to_its_end(name):
    # A zero residual is the paper's controller: it recovers from the
    # figures' 7 m initial error, so nothing may end the episode early.
    sc = tq.Scenario.shipped(name)
    env = TetherEnv(sc, init_noise=0.0, control_dt=0.02)
    env.reset(seed=0)
    steps, term, trunc = 0, False, False
    while not (term or trunc):
        _, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        steps += 1
        assert np.isfinite(r)
    assert trunc and not term, f"{name}: ended at t = {info['t']}"
    assert abs(info["t"] - sc.duration) < 1e-9 and steps == round(sc.duration / 0.02)


def test_reward_is_the_tracking_and_tension_error_of_the_run():
    # With a zero action the env's run is the scenario's: its reward at each
    # control step follows from the CSV columns of `simulate`.
    sc = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": 0.5})
    env = TetherEnv(sc, init_noise=0.0, control_dt=0.01, tension_weight=0.3, action_weight=2.0)
    env.reset(seed=0)
    cols = tq.simulate(sc)
    for k in range(1, 51):
        obs, r, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
        i = 10 * k
        ex = np.array([cols[c][i] - cols["xd_" + c][i] for c in "xyz"])
        et = cols["tension"][i] - cols["tension_d"][i]
        assert r == pytest.approx(-(ex @ ex + 0.3 * et * et), rel=1e-12, abs=1e-15)
        assert not term and trunc == (k == 50)
    # An action costs action_weight ‖a‖² on top.
    env.reset(seed=0)
    a = np.array([0.1, 0.0, 0.0, 0.0], dtype=np.float32)
    obs, r, *_ = env.step(a)
    ex, et = obs[:3], obs[-1]
    assert r == pytest.approx(-(ex @ ex + 0.3 * et * et + 2.0 * float(a[0]) ** 2), rel=1e-12)


def test_a_diverging_run_terminates_with_the_penalty():
    sc = tq.Scenario.shipped("fig2-taut-n1").with_values({"controller.attitude.eps": 0.002})
    env = TetherEnv(sc, init_noise=0.0)
    env.reset(seed=0)
    for _ in range(1000):
        obs, r, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
        if term or trunc:
            break
    assert term and not trunc and r == -100.0 and "diverged" in info


def test_a_raw_zero_action_is_hover_thrust():
    # Raw mode: a = 0 is f = m_T g and M = 0, the open-loop run with those.
    sc = tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": 0.3})
    env = TetherEnv(sc, action="raw", init_noise=0.0, control_dt=0.01)
    env.reset(seed=0)
    for _ in range(30):
        env.step(np.zeros(4, dtype=np.float32))
    open_loop = sc.with_values(
        {
            "controller.mode": "open-loop",
            "controller.open_loop.f": sc.total_mass * sc.g,
            "controller.open_loop.moment": [0.0, 0.0, 0.0],
        }
    )
    cols = tq.simulate(open_loop)
    x = env.state()["x"]
    # To rounding: the taut feedforward's kept factors answer the raw
    # thrust, where the open-loop run sweeps with it.
    want = np.array([cols["x"][-1], cols["y"][-1], cols["z"][-1]])
    assert np.max(np.abs(x - want)) < 1e-12 * np.max(np.abs(want)), (x, want)


def test_max_error_ends_an_episode_only_when_asked():
    sc = tq.Scenario.shipped("fig2-taut-n1")
    env = TetherEnv(sc, init_noise=0.0, max_error=5.0)
    env.reset(seed=0)
    _, _, term, _, _ = env.step(np.zeros(4, dtype=np.float32))
    assert term  # it starts 7.07 m from x_d


def fig3_on_a_drum(tmp_path):
    """Fig. 3's rigid chain with a stopped speed-mode winch (SPEC §8)."""
    text = (__import__("conftest").SCENARIOS / "fig3-taut-n5-T10.toml").read_text()
    path = tmp_path / "fig3-drum.toml"
    path.write_text(text + '\n[winch]\nmode = "speed"\nspeed = 0.0\nmax_length = 20.0\n')
    return tq.Scenario.load(str(path))


@pytest.mark.parametrize("tether", ["rigid", "elastic"])
def test_the_reel_action_drives_the_drum(tmp_path, tether):
    # +1 for 1 s, then −1 for 1 s at reel = 0.5 m/s: the drum speeds up at
    # its 5 m/s² limit (0.1 s to 0.5 m/s) with its 50 ms lag, so the length
    # grows by a little less than 0.5 m, then comes back; the observation's
    # last two entries are L and L̇ as the CSV columns have them.
    sc = fig3_on_a_drum(tmp_path) if tether == "rigid" else tq.Scenario.shipped("slack-elastic-n20")
    assert sc.tether_model == tether and sc.has_winch
    env = TetherEnv(sc, reel=0.5, init_noise=0.0, episode_seconds=3.0)
    assert env.action_space.shape == (5,)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.shape == obs.shape == (3 + 3 + 9 + 3 + 6 * sc.links + 1 + 2,)
    l0 = obs[-2]
    push = np.zeros(5, dtype=np.float32)
    push[-1] = 1.0
    for _ in range(100):
        obs, *_ = env.step(push)
    out = obs[-2] - l0
    assert 0.4 < out < 0.5, out
    assert abs(obs[-1] - 0.5) < 1e-3, obs[-1]
    row = env.sample()
    assert (obs[-2], obs[-1]) == (row["length"], row["reel_speed"])
    push[-1] = -1.0
    for _ in range(100):
        obs, *_ = env.step(push)
    assert abs(obs[-1] + 0.5) < 1e-3, obs[-1]
    assert obs[-2] < l0 + out - 0.3, (obs[-2], l0 + out)


def test_the_reel_action_needs_a_winch():
    with pytest.raises(ValueError, match=r"\[winch\]"):
        TetherEnv(tq.Scenario.shipped("fig3-taut-n5-T10"), reel=1.0)
    sim = tq.Simulation(tq.Scenario.shipped("fig3-taut-n5-T10"))
    with pytest.raises(ValueError, match=r"no \[winch\]"):
        sim.set_reel_speed(1.0)


def test_check_env_passes_with_the_reel_action(tmp_path):
    check_env(TetherEnv(fig3_on_a_drum(tmp_path), reel=0.5, episode_seconds=0.5), skip_render_check=True)
