#!/usr/bin/env python3
"""Gain search with Ray Tune: the taut controller's kq, kw and T_d on the
flexible tether of Fig. 3 (n = 5) that minimise the RMS lateral deviation
of the links (x_1 and x_3 from the line pivot → quadrotor, after 5 s; the
metrics of a `tetherquad sweep` row, from the same Rust code).

Each trial is one run in Rust (`tetherquad.summarize`, the GIL released);
Tune spreads the trials over the cores of this machine, or of a cluster:

    pip install ./python "ray[tune]"
    python3 python/examples/tune_gains.py --samples 32            # here
    python3 python/examples/tune_gains.py --ray auto --samples 500  # a Ray cluster

A diverged run (gains past what the tether takes: about a quarter of this
search space, mostly a large kq with a small kw) scores +inf, which Tune
leaves out of the ranking; a tension below 2 N is not searched (a slack
tether is not what the taut law assumes). The first trial is always Fig. 3's
own gains, so the search has a finite baseline to beat whatever the random
draws; `--seed` makes the draws reproducible.
"""

import argparse
import math

import ray
from ray import tune
from ray.tune.search.basic_variant import BasicVariantGenerator

import tetherquad as tq


def objective(config):
    base = tq.Scenario.shipped("fig3-taut-n5-T10")
    sc = base.with_values(
        {
            "controller.taut.kq": config["kq"],
            "controller.taut.kw": config["kw"],
            "controller.taut.tension": config["tension"],
            "simulation.duration": config["duration"],
        }
    )
    m = tq.summarize(sc)
    ok = m["status"] == "ok"
    lateral = math.hypot(m["rms_lateral_x1"], m["rms_lateral_x3"]) / math.sqrt(2) if ok else math.inf
    tune.report({"rms_lateral": lateral, "final_eq": m["final_eq"] if ok else math.inf, "status": m["status"]})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=16, help="trials")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per trial (> 5)")
    ap.add_argument("--ray", metavar="ADDRESS", help="a Ray cluster (auto: the one this machine is in)")
    ap.add_argument("--cpus", type=int, help="CPUs of a local Ray (default: all)")
    ap.add_argument("--seed", type=int, help="seed of the random draws (default: fresh each run)")
    a = ap.parse_args()
    if a.ray:
        ray.init(address=a.ray)
    else:
        ray.init(num_cpus=a.cpus, include_dashboard=False)
    space = {
        "kq": tune.loguniform(1.0, 32.0),
        "kw": tune.loguniform(1.0, 16.0),
        "tension": tune.uniform(2.0, 30.0),
        "duration": a.duration,
    }
    tuner = tune.Tuner(
        objective,
        param_space=space,
        tune_config=tune.TuneConfig(
            metric="rms_lateral",
            mode="min",
            num_samples=a.samples,
            # Fig. 3's own gains first: a finite baseline in every search.
            search_alg=BasicVariantGenerator(
                points_to_evaluate=[{"kq": 4.0, "kw": 4.0, "tension": 10.0}], random_state=a.seed
            ),
        ),
    )
    results = tuner.fit()
    diverged = sum(1 for r in results if r.metrics and r.metrics.get("status") != "ok")
    best = results.get_best_result()
    c = best.config
    print(f"{diverged} of {len(results)} trials diverged")
    print(
        f"best of {a.samples}: kq = {c['kq']:.3f}, kw = {c['kw']:.3f}, T_d = {c['tension']:.2f} N: "
        f"RMS lateral {best.metrics['rms_lateral']:.4f} m, final e_q {best.metrics['final_eq']:.2e}"
    )
    # The shipped gains for comparison.
    m = tq.summarize(tq.Scenario.shipped("fig3-taut-n5-T10").with_values({"simulation.duration": a.duration}))
    print(
        f"Fig. 3's own gains (kq = 4, kw = 4, T_d = 10 N): RMS lateral "
        f"{math.hypot(m['rms_lateral_x1'], m['rms_lateral_x3']) / math.sqrt(2):.4f} m"
    )


if __name__ == "__main__":
    main()
