"""``TetherEnv``: a Gymnasium environment on tetherquad's physics, and
``TetherVecEnv``: many of them stepped together in native code (below).

Observation (float64): the state relative to the target, ``x − x_d`` (3),
``v`` (3), ``R`` row by row (9), ``Ω`` (3), every ``q_i`` (3n), every
``ω_i`` (3n) and ``T − T_d`` (1; 0 where the mode has no ``T_d``), with
``x_d`` and ``T_d`` the scenario controller's references.

Action (float32 in [−1, 1]): ``(f, M₁, M₂, M₃)`` for the full model,
``(u₁, u₂, u₃)`` for the simplified one, scaled by ``f_scale`` (N) and
``m_scale`` (N m); with ``action="residual"`` (default) it is added to the
paper's controller of the scenario (``tetherquad.Controller``), with
``action="raw"`` it is the input itself (the full model's thrust then
``m_T g (1 + a₀)`` about hover). With ``reel=S`` (m/s; the scenario needs
a ``[winch]``, SPEC §8) the action has one more component, the reel speed
``a_last · S`` the drum is told for the step (within its limits, taken up
at its acceleration limit), and the observation two more, the tether's
length ``L`` and reel speed ``L̇``.

Reward per step: ``−(‖x − x_d‖² + tension_weight (T − T_d)² +
action_weight ‖a‖²)``. An episode ends (terminated, reward −100) only when
the simulator stops it: the run diverged (a non-finite state, or a link or
the body spinning past the simulator's bound), which no controller can
recover from. It is truncated at ``episode_seconds``. A large tracking
error does not end it: the paper's figures start 7 m from ``x_d`` and the
controller brings them in (the tether bounds ``‖x − x_d‖`` by twice its
length anyway). Pass ``max_error`` (m) to end episodes beyond it as well.

``reset(seed=…)`` tilts every link direction of the scenario's initial
state by Gaussian noise of ``init_noise`` (rad, roughly), drawn from the
environment's seeded generator: the same seed gives the same episode
(an elastic tether, SPEC §8, starts as its scenario says).
"""

from __future__ import annotations

import copy
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native


class TetherEnv(gym.Env):
    """A tethered quadrotor to steer: residual on the paper's controller, or raw (f, M).

    The run is stepped in native code (the engine of :class:`TetherVecEnv`,
    a batch of one on the calling thread): the scenario, the action mode,
    ``control_dt`` and the scales ``f_scale``, ``m_scale`` and ``reel`` are
    fixed when the env is built (make a new env to change them); the
    reward's weights, ``max_error`` and ``episode_seconds`` are read at each
    step. ``state()`` and ``sample()`` give the run's state and CSV row
    after the last step (after a divergence, the row before it).
    ``copy.deepcopy(env)`` copies the run part way (a search branching from
    a state): stepped alike, the copy and the original give the same bits.
    ``copy.copy`` is the same deep copy: a shallow one would share the run.
    """

    metadata = {"render_modes": []}

    def __copy__(self) -> "TetherEnv":
        return copy.deepcopy(self)

    def __init__(
        self,
        scenario: Any = None,
        action: str = "residual",
        control_dt: float = 0.01,
        episode_seconds: Optional[float] = None,
        init_noise: float = 0.05,
        f_scale: Optional[float] = None,
        m_scale: float = 0.02,
        tension_weight: float = 0.01,
        action_weight: float = 1e-3,
        max_error: Optional[float] = None,
        reel: Optional[float] = None,
    ) -> None:
        if scenario is None:
            scenario = _native.Scenario.shipped("fig2-taut-n1")
        elif not isinstance(scenario, _native.Scenario):
            scenario = _native.Scenario.load(scenario)
        if action not in ("residual", "raw"):
            raise ValueError(f'action must be "residual" or "raw", got {action!r}')
        if action == "residual" and scenario.mode not in ("taut", "flexible"):
            raise ValueError(
                f"a residual action needs a taut or flexible controller, the scenario's is {scenario.mode!r}"
            )
        if reel is not None:
            if not scenario.has_winch:
                raise ValueError(f"reel needs a scenario with a [winch] (SPEC §8); {scenario.name!r} has none")
            if not (np.isfinite(reel) and reel > 0.0):
                raise ValueError(f"reel must be a speed > 0 m/s, got {reel!r}")
        self.reel = None if reel is None else float(reel)
        self.scenario = scenario
        self.action_mode = action
        self.full = scenario.model == "full"
        self.substeps = max(1, int(round(control_dt / scenario.dt)))
        self.control_dt = self.substeps * scenario.dt
        self.episode_seconds = scenario.duration if episode_seconds is None else float(episode_seconds)
        self.init_noise = float(init_noise)
        self.hover = scenario.total_mass * scenario.g
        self.f_scale = 0.5 * self.hover if f_scale is None else float(f_scale)
        self.m_scale = float(m_scale)
        self.tension_weight = float(tension_weight)
        self.action_weight = float(action_weight)
        self.max_error = None if max_error is None else float(max_error)
        n = scenario.links
        dim = 3 + 3 + 9 + 3 + 6 * n + 1 + (2 if self.reel else 0)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(dim,), dtype=np.float64)
        inputs = (4 if self.full else 3) + (1 if self.reel else 0)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(inputs,), dtype=np.float32)
        # The run, stepped in native code: the scenario's controller plus the
        # residual held over the control step (or the raw input), applied at
        # every RK4 stage without a Python call (a batch of one of
        # `TetherVecEnv`'s engine, on this thread).
        self._native = self._engine(1, 1)
        # The scenario's initial link directions, which reset tilts.
        self._q0 = _native.Simulation(scenario).state()["q"]
        self._action = np.zeros(self.action_space.shape, dtype=np.float64)
        self._t: Optional[float] = None

    def _engine(self, num_envs: int, threads: Optional[int]) -> Any:
        """`num_envs` runs of this env's scenario and action, stepped
        natively (this env's, and `TetherVecEnv`'s)."""
        return _native.VecSimulation(
            self.scenario,
            num_envs,
            self.action_mode == "residual",
            self.substeps,
            self.f_scale,
            self.m_scale,
            self.hover,
            self.reel,
            threads,
        )

    def _start(self, rng: np.random.Generator) -> Optional[dict]:
        """The state `reset` starts from, drawn from `rng`: every link
        direction tilted by `init_noise` (None: the scenario's own start; an
        elastic tether's state is its nodes, which set_state does not set)."""
        if self.init_noise > 0.0 and self.scenario.tether_model == "rigid":
            return {"q": self._q0 + self.init_noise * rng.standard_normal(self._q0.shape)}
        return None

    def _reward(self, ex2, et, a):
        """The reward of one row of actions `a` or of a batch (rows on the
        first axis): `‖a‖²` summed in order, in doubles, so that the batch's
        rewards are the single env's bits (a BLAS dot may sum otherwise)."""
        squares = a[..., 0] * a[..., 0]
        for j in range(1, a.shape[-1]):
            squares = squares + a[..., j] * a[..., j]
        return -(ex2 + self.tension_weight * et * et + self.action_weight * squares)

    def state(self) -> dict:
        """The run's state now, as ``tetherquad.Simulation.state`` gives it."""
        return self._native.state(0)

    def sample(self) -> dict:
        """The run's CSV row now (``{column: value}``), with the last
        action's input: the row the last observation was read from."""
        return self._native.sample(0)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self._action[:] = 0.0
        obs = self._native.reset(0, self._start(self.np_random))
        self._t = 0.0
        return obs, {"t": self._t}

    def step(self, action):
        if self._t is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        self._action[:] = np.clip(a, -1.0, 1.0)
        obs, ex2, et, t, diverged = self._native.step(self._action.reshape(1, -1))
        self._t = float(t[0])
        if diverged[0] is not None:
            return obs[0], -100.0, True, False, {"t": self._t, "diverged": diverged[0]}
        obs, ex2, et = obs[0], float(ex2[0]), float(et[0])
        reward = self._reward(ex2, et, self._action)
        terminated = bool(
            not np.all(np.isfinite(obs)) or (self.max_error is not None and ex2 > self.max_error**2)
        )
        truncated = bool(self._t >= self.episode_seconds - 1e-9)
        return obs, float(reward), terminated, truncated, {"t": self._t}


class TetherVecEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of :class:`TetherEnv` (the same keyword
    arguments), stepped together in native code: each environment's control
    step runs its ``substeps`` RK4 steps with the residual (or raw input)
    applied there, on threads with the GIL released (``threads``: default
    all cores). Each environment's episode is the single env's for the same
    seed and actions, bit for bit.

    Gymnasium's ``VectorEnv`` with next-step autoreset: the step after an
    environment terminated or was truncated resets it (its action ignored,
    reward 0). ``reset(seed=s)`` seeds environment i with ``s + i`` (as
    ``SyncVectorEnv`` does). ``infos["t"]`` holds each environment's time;
    ``infos["diverged"]`` the message of one whose run diverged.
    ``copy.deepcopy`` (and ``copy.copy``) copy every run part way, as
    :class:`TetherEnv`'s do.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP, "render_modes": []}

    def __copy__(self) -> "TetherVecEnv":
        return copy.deepcopy(self)

    def __init__(self, num_envs: int, scenario: Any = None, threads: Optional[int] = None, **kwargs: Any) -> None:
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be ≥ 1, got {num_envs!r}")
        self.num_envs = int(num_envs)
        single = TetherEnv(scenario, **kwargs)
        self._single = single
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = gym.vector.utils.batch_space(single.observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(single.action_space, self.num_envs)
        self._native = single._engine(self.num_envs, threads)
        self._rngs: list[Optional[np.random.Generator]] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._t = np.zeros(self.num_envs)

    def _reset_one(self, i: int, seed: Optional[int]) -> np.ndarray:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = gym.utils.seeding.np_random(seed)
        self._t[i] = 0.0
        return self._native.reset(i, self._single._start(self._rngs[i]))

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        obs = np.stack([self._reset_one(i, s) for i, s in enumerate(seeds)])
        self._autoreset[:] = False
        return obs, {"t": self._t.copy()}

    def reset_envs(self, indices) -> np.ndarray:
        """Resets the environments ``indices`` now (each continuing its own
        generator) and returns their observations; the next ``step`` steps
        them instead of autoresetting them. For libraries that reset in the
        same step (stable-baselines3's ``VecEnv``)."""
        idx = [int(i) for i in np.atleast_1d(indices)]
        obs = np.stack([self._reset_one(i, None) for i in idx]) if idx else np.zeros((0,) + self.single_observation_space.shape)
        self._autoreset[idx] = False
        return obs

    def step(self, actions):
        single = self._single
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        a = np.clip(a, -1.0, 1.0)
        active = ~self._autoreset
        obs, ex2, et, t, diverged = self._native.step(a, active.tolist())
        rewards = single._reward(ex2, et, a)
        finite = np.all(np.isfinite(obs), axis=1)
        terminated = ~finite
        if single.max_error is not None:
            terminated |= ex2 > single.max_error**2
        infos: dict[str, Any] = {}
        # (The loops over environments only where one diverged or ended.)
        failed = [i for i, d in enumerate(diverged) if d is not None and active[i]]
        messages = np.full(self.num_envs, None, dtype=object)
        for i in failed:
            messages[i] = diverged[i]
            rewards[i] = -100.0
            terminated[i] = True
        self._t = np.where(active, t, 0.0)
        ran_on = active.copy()
        ran_on[failed] = False
        truncated = ran_on & (self._t >= single.episode_seconds - 1e-9)
        terminated &= active
        # Next-step autoreset: those that ended last step start again now.
        if not active.all():
            for i in np.flatnonzero(~active):
                obs[i] = self._reset_one(i, None)
                rewards[i] = 0.0
        self._autoreset = terminated | truncated
        infos["t"] = self._t.copy()
        if failed:
            infos["diverged"] = messages
            infos["_diverged"] = np.array([m is not None for m in messages])
        return obs, rewards.astype(np.float64), terminated, truncated, infos
