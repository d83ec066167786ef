#!/usr/bin/env python3
"""TetherVecEnv against Gymnasium's SyncVectorEnv of TetherEnv: env-steps
per second of the same batch, the same actions, one run on this machine.

    python3 python/bench/vec_env.py [--envs 64] [--steps 100] [--scenario fig3-taut-n5-T10] [--threads N]

Each env-step is one control step (10 ms: 10 RK4 steps of the scenario's
1 ms) with a random residual on the scenario's controller. Also prints
one `TetherEnv` alone (its env-steps/s and µs per env-step), the cost
`SyncVectorEnv` multiplies by the batch.
"""

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import tetherquad as tq
from tetherquad.gym import TetherEnv, TetherVecEnv


def rate(env, steps, seed):
    env.reset(seed=seed)
    env.action_space.seed(seed)
    acts = [env.action_space.sample() * 0.1 for _ in range(steps)]
    t0 = time.perf_counter()
    for a in acts:
        env.step(a)
    return steps * env.num_envs / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--scenario", default="fig3-taut-n5-T10")
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    sc = tq.Scenario.shipped(a.scenario)
    kw = dict(scenario=sc, episode_seconds=1e9)
    native = TetherVecEnv(a.envs, threads=a.threads, **kw)
    sync = gym.vector.SyncVectorEnv([lambda: TetherEnv(**kw) for _ in range(a.envs)])
    r_native = rate(native, a.steps, 0)
    # The same steps for both: the single env's cost is steady, but a few
    # steps alone are at the mercy of this machine's noise.
    r_sync = rate(sync, a.steps, 0)
    one = TetherEnv(**kw)
    one.num_envs = 1
    r_one = rate(one, a.steps * 10, 0)
    cores = os.cpu_count()
    print(f"one TetherEnv alone: {r_one:.0f} env-steps/s ({1e6 / r_one:.0f} µs an env-step)")
    print(f"{a.scenario}, {a.envs} envs, {cores} cores: TetherVecEnv {r_native:.0f} env-steps/s, "
          f"SyncVectorEnv of TetherEnv {r_sync:.0f} env-steps/s: {r_native / r_sync:.1f}x")


if __name__ == "__main__":
    main()
