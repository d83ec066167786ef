"""tetherquad: a quadrotor UAV on an n-link tether (T. Lee, "Geometric
Controls for a Tethered Quadrotor UAV"), driven from Python.

The physics is the Rust crate's own (the extension ``tetherquad._native``),
so a run here is bit-identical to ``tetherquad simulate``::

    import tetherquad as tq
    sc = tq.Scenario.load("assets/scenarios/fig3-taut-n5-T10.toml")
    cols = tq.simulate(sc.with_values({"controller.taut.tension": 20.0}))
    cols["t"], cols["x"], cols["tension"]          # numpy arrays

- ``Scenario``: ``load``, ``from_toml``, ``from_dict``, ``shipped``, ``with_values``.
- ``simulate(scenario, record_every=1)``: the CSV columns as arrays.
- ``simulate_many(scenarios, threads=None, lanes=True)``: in parallel, GIL
  released; open-loop chains of one n four (eight with AVX-512) at a time in SIMD lanes.
- ``Simulation(scenario, controller=None)``: ``step``, ``state``, ``sample``,
  ``set_gains``, ``set_state``; ``controller`` may be a Python callable.
- ``summarize(scenario)``: the metrics of a ``tetherquad sweep`` row.
- ``Controller(scenario)``: the scenario's built-in controller as a callable.
- ``Diverged``: raised by a diverged run, with the rows up to then.
- ``tetherquad.gym.TetherEnv``: a Gymnasium environment.
- ``python -m tetherquad.sweep``: ``tetherquad sweep``, locally or on Ray.
"""

from ._native import (
    Controller,
    Diverged,
    Scenario,
    Simulation,
    simulate,
    simulate_many,
    summarize,
)

__all__ = [
    "Controller",
    "Diverged",
    "Scenario",
    "Simulation",
    "simulate",
    "simulate_many",
    "summarize",
]
