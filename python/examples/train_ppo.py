#!/usr/bin/env python3
"""Trains a residual policy on top of the paper's controller with
stable-baselines3's PPO on `tetherquad.gym.TetherVecEnv` (the environments
stepped together in native code), and plots the reward curve against the
paper's controller alone. Not run in CI (torch is large):

    pip install ./python stable-baselines3 matplotlib
    python3 python/examples/train_ppo.py --minutes 3 --out docs/figures/ppo-residual.png

The task: Fig. 3's vehicle on 5 links (the taut law, T_d = 10 N) starting
from links tilted by seeded noise, 2 s episodes at 10 ms control steps; the
reward is TetherEnv's, −(‖x − x_d‖² + 0.01 (T − T_d)² + 0.001 ‖a‖²) a step.
SB3's VecEnv resets an environment in the step that ended it, Gymnasium's
next-step autoreset one step later: `Bridge` does the former with
`TetherVecEnv.reset_envs`.
"""

import argparse
import time

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

import tetherquad as tq
from tetherquad.gym import TetherVecEnv


class Bridge(VecEnv):
    """stable-baselines3's VecEnv on a TetherVecEnv."""

    def __init__(self, vec: TetherVecEnv, seed: int):
        self.vec = vec
        super().__init__(vec.num_envs, vec.single_observation_space, vec.single_action_space)
        self._seed = seed
        self._actions = None
        self.returns = np.zeros(vec.num_envs)
        self.finished: list[float] = []

    def reset(self):
        obs, _ = self.vec.reset(seed=self._seed)
        self.returns[:] = 0.0
        return obs.astype(np.float32)

    def step_async(self, actions):
        self._actions = actions

    def step_wait(self):
        obs, r, term, trunc, info = self.vec.step(self._actions)
        self.returns += r
        done = term | trunc
        infos = [{} for _ in range(self.num_envs)]
        ended = np.flatnonzero(done)
        if len(ended):
            fresh = self.vec.reset_envs(ended)
            for k, i in enumerate(ended):
                infos[i]["terminal_observation"] = obs[i].astype(np.float32)
                infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
                self.finished.append(float(self.returns[i]))
                self.returns[i] = 0.0
                obs[i] = fresh[k]
        return obs.astype(np.float32), r.astype(np.float32), done, infos

    def close(self):
        pass

    def get_attr(self, name, indices=None):
        return [getattr(self.vec, name)] * self.num_envs

    def set_attr(self, name, value, indices=None):
        setattr(self.vec, name, value)

    def env_method(self, method, *args, indices=None, **kwargs):
        return [None] * self.num_envs

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs

    def seed(self, seed=None):
        self._seed = seed
        return [seed] * self.num_envs


def evaluate(kw, envs, seed, policy=None):
    """Mean return of one episode from each of `envs` fixed starts (seeds
    seed, seed + 1, ...): the deterministic policy's, or with `policy=None`
    the paper's controller alone (a zero residual) on the same starts."""
    vec = TetherVecEnv(envs, **kw)
    obs, _ = vec.reset(seed=seed)
    ret, done = np.zeros(envs), np.zeros(envs, dtype=bool)
    zero = np.zeros((envs,) + vec.single_action_space.shape, dtype=np.float32)
    while not done.all():
        a = zero if policy is None else policy.predict(obs.astype(np.float32), deterministic=True)[0]
        obs, r, term, trunc, _ = vec.step(a)
        ret += np.where(done, 0.0, r)
        done |= term | trunc
    return float(ret.mean())


class Curve(BaseCallback):
    """Stops after `seconds` of wall time; every `every` seconds evaluates
    the policy on the fixed starts: (env steps, mean return)."""

    def __init__(self, kw, envs, seed, seconds: float, every: float):
        super().__init__()
        self.kw, self.envs, self.seed = kw, envs, seed
        self.seconds, self.every = seconds, every
        self.t0 = self.last = time.perf_counter()
        self.points: list[tuple[int, float]] = []

    def _on_step(self) -> bool:
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.points.append((self.num_timesteps, evaluate(self.kw, self.envs, self.seed, self.model)))
            self.last = time.perf_counter()
        return now - self.t0 < self.seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=3.0)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="ppo-residual.png")
    a = ap.parse_args()
    kw = dict(scenario=tq.Scenario.shipped("fig3-taut-n5-T10"), episode_seconds=2.0, init_noise=0.1)
    bridge = Bridge(TetherVecEnv(a.envs, **kw), a.seed)
    model = PPO("MlpPolicy", bridge, n_steps=200, batch_size=400, learning_rate=3e-4, seed=a.seed, verbose=0)
    starts = a.seed + 1000  # the evaluation's starts, never trained on
    curve = Curve(kw, a.envs, starts, 60.0 * a.minutes, max(5.0, 3.0 * a.minutes))
    curve.points.append((0, evaluate(kw, a.envs, starts, model)))
    t0 = time.perf_counter()
    model.learn(total_timesteps=10**9, callback=curve)
    wall = time.perf_counter() - t0
    curve.points.append((curve.num_timesteps, evaluate(kw, a.envs, starts, model)))
    paper = evaluate(kw, a.envs, starts)
    steps, rets = zip(*curve.points)
    print(
        f"{curve.num_timesteps} env-steps in {wall:.0f} s; last mean return {rets[-1] if rets else float('nan'):.2f}, "
        f"the paper's controller alone {paper:.2f}"
    )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    ax.plot(steps, rets, color="tab:red", label="PPO residual on the paper's controller")
    ax.axhline(paper, color="tab:blue", linestyle="--", label="the paper's controller alone")
    ax.set_xlabel("environment steps (10 ms each)")
    ax.set_ylabel(f"mean return, {a.envs} fixed starts (2 s episodes)")
    ax.set_title(f"Fig. 3, n = 5: PPO on TetherVecEnv({a.envs}), {wall / 60:.1f} min on {__import__('os').cpu_count()} cores")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
