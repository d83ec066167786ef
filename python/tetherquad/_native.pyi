"""Type stubs of the extension ``tetherquad._native`` (see ``tetherquad``)."""

from os import PathLike
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
StateDict = dict[str, Array]
"""``q``, ``omega``: (n, 3); ``R``: (3, 3); ``Omega``, ``x``, ``v``: (3,); relative
to the ground station (inertial for a fixed anchor); ``integral`` (3,): the
flexible law's integral of ``e_x`` (beyond the paper; zero without it)."""
ControllerFn = Callable[[float, StateDict], Union[Tuple[float, Sequence[float]], Sequence[float]]]
"""``(t, state) -> (f, M)`` for the full model, ``-> u`` for the simplified one."""
ReferenceFn = Callable[[float], Tuple[Sequence[float], Sequence[float], Sequence[float]]]
"""``t -> (p, p_dot, p_ddot)``: a path and its first two rates (SPEC §9)."""
ScenarioLike = Union["Scenario", str, "PathLike[str]"]

class Diverged(RuntimeError):
    """A run diverged: ``t`` (s) and ``reason`` say when and why; ``columns``
    holds the rows up to then (``simulate``, ``simulate_many``; None from
    ``Simulation.step``); ``index`` the scenario's place in ``simulate_many``."""

    t: float
    reason: str
    columns: Optional[dict[str, Array]]
    index: int

class Scenario:
    """A validated scenario (SPEC §3); immutable."""

    @staticmethod
    def load(path: Union[str, "PathLike[str]"]) -> "Scenario":
        """Reads a scenario file; ``ValueError`` with the CLI's one-line
        message on a bad one, ``FileNotFoundError`` on a missing one."""
    @staticmethod
    def from_toml(text: str) -> "Scenario":
        """Parses TOML text; ``ValueError`` on bad input."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Scenario":
        """From a dict of the file's tables (numpy arrays allowed)."""
    @staticmethod
    def shipped(name: str) -> "Scenario":
        """A shipped scenario by file stem: the paper's ``fig2-taut-n1``,
        ``fig3-taut-n5-T10``, ``fig4-taut-n5-T20``, ``fig5-flexible-n5``; the
        environment's ``wind-taut-n5``, ``wind-flexible-n5``, ``truck-taut-n10``,
        ``ship-flexible-n5`` (``shipped_names()``)."""
    @staticmethod
    def shipped_names() -> list[str]: ...
    def with_values(self, values: Mapping[str, Any]) -> "Scenario":
        """A copy with dotted keys set (``{"controller.taut.tension": 20.0}``,
        the keys of ``tetherquad sweep --set``), validated."""
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def links(self) -> int:
        """Number of links n."""
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def mode(self) -> str:
        """``taut``, ``flexible``, ``open-loop`` or ``none``."""
    @property
    def model(self) -> str:
        """``full`` or ``simplified``."""
    @property
    def has_winch(self) -> bool:
        """Whether there is a ``[winch]`` (SPEC §8) for ``Simulation.set_reel_speed``."""
    @property
    def link_lengths(self) -> list[float]: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def g(self) -> float: ...
    @property
    def columns(self) -> list[str]:
        """The CSV columns of a run, in order."""
    @property
    def warnings(self) -> list[str]: ...

def simulate(scenario: ScenarioLike, record_every: int = 1) -> dict[str, Array]:
    """Runs to the end: the CSV columns of ``tetherquad simulate`` as arrays,
    bit-identical to the CLI; ``Diverged`` carries the rows up to then."""

def simulate_many(
    scenarios: Iterable[ScenarioLike],
    threads: Optional[int] = None,
    record_every: int = 1,
    lanes: bool = True,
) -> list[dict[str, Array]]:
    """``simulate`` of each, in parallel (default: all cores), GIL released;
    results in input order. ``lanes``: runs of one n under ``none`` or
    ``open-loop`` without a ground step four (eight with AVX-512) at a time in SIMD lanes,
    the same results bit for bit (``False``: each alone)."""

def summarize(scenario: ScenarioLike) -> dict[str, Any]:
    """The metrics of a ``tetherquad sweep`` row for one run (floats, NaN where
    they do not apply) and ``status`` (``"ok"`` or why the run stopped)."""

class Controller:
    """The scenario's built-in controller as a controller callback."""

    def __init__(self, scenario: ScenarioLike) -> None: ...
    def __call__(self, t: float, state: Mapping[str, Any]) -> Union[Tuple[float, Array], Array]:
        """``(f, M)`` (full model) or ``u`` (simplified) at ``(t, state)``."""
    def evaluate(self, t: float, state: Mapping[str, Any]) -> dict[str, Any]:
        """Inputs, errors and references at ``(t, state)``."""
    def __copy__(self) -> "Controller": ...
    def __deepcopy__(self, memo: dict[int, Any]) -> "Controller":
        """A copy with what the law latched: called alike, the same bits."""

class Simulation:
    """A simulation in progress."""

    def __init__(
        self,
        scenario: ScenarioLike,
        controller: Optional[ControllerFn] = None,
        reference: Optional[ReferenceFn] = None,
    ) -> None:
        """``controller``: None (the scenario's), or a Python callable called at
        every RK4 stage; its input replaces the scenario controller's.
        ``reference``: None (the scenario's), or ``t -> (p, p_dot, p_ddot)``:
        the flexible law tracks ``x_d = p``, the taut law ``q_d = p/|p|``;
        sampled every 10 ms over the duration (+1 s), joined by quintic
        Hermite pieces that match all three at every sample."""
    def step(self, k: int = 1) -> None:
        """``k`` steps of dt; ``Diverged`` on divergence; a controller's
        exception propagates (the state stays at the last whole step)."""
    @property
    def t(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def scenario(self) -> Scenario: ...
    def state(self) -> StateDict: ...
    def set_state(self, state: Mapping[str, Any]) -> None: ...
    def sample(self) -> dict[str, float]:
        """One CSV row of now, ``{column: value}``."""
    def set_reel_speed(self, speed: float) -> None:
        """Commands the winch's reel speed (m/s, > 0 pays out) from now on, within its limits."""
    def set_gains(self, values: Mapping[str, Any]) -> None:
        """Changes ``controller.*`` keys live (``{"controller.taut.kq": 20.0}``)."""
    def __copy__(self) -> "Simulation":
        """The run as it is now; a Python controller shared."""
    def __deepcopy__(self, memo: dict[int, Any]) -> "Simulation":
        """The run as it is now; a Python controller deep-copied. Stepped
        alike, copy and original give the same bits. (Pickling is refused.)"""

class VecSimulation:
    """Many runs of one scenario stepped together in native code (``TetherVecEnv``'s engine)."""
    def __init__(
        self,
        scenario: Scenario,
        num_envs: int,
        residual: bool,
        substeps: int,
        f_scale: float,
        m_scale: float,
        hover: float,
        reel: Optional[float] = None,
        threads: Optional[int] = None,
    ) -> None: ...
    def reset(self, i: int, state: Optional[Mapping[str, Any]] = None) -> np.ndarray: ...
    def step(
        self, actions: np.ndarray, active: Optional[list[bool]] = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[Optional[str]]]: ...
    def state(self, i: int) -> StateDict:
        """Run ``i``'s state now, as ``Simulation.state`` gives it."""
    def sample(self, i: int) -> dict[str, float]:
        """Run ``i``'s CSV row now, with its last action's input."""
    def __copy__(self) -> "VecSimulation": ...
    def __deepcopy__(self, memo: dict[int, Any]) -> "VecSimulation":
        """Every run as it is now: stepped alike, the same bits. (Pickling is refused.)"""
    @property
    def num_envs(self) -> int: ...

def _sweep_plan(path: Union[str, "PathLike[str]"], axes: Sequence[str]) -> tuple[str, str, int]: ...
def _sweep_rows(
    text: str, shown: str, axes: Sequence[str], indices: Sequence[int], threads: int = 1
) -> list[str]: ...
