"""The specification of a sweep: its parameters, its scenarios and the sweep as a whole.

:class:`SweepSpec` is frozen and checked when built (every problem at once, as one
:class:`~mecanum.errors.ConfigError`); the sweep file reader (:mod:`mecanum.io.sweep_spec`)
builds it from a TOML file, and Python code may build it directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.motor import MotorSpec
from mecanum.simulate import DEFAULT_RTOL
from mecanum.studies.sweep.vocabulary import check_objective, check_parameter_name

__all__ = ["ParameterSpec", "ScenarioSpec", "SweepSpec", "default_chunk_size"]

#: Upper bound of the default chunk size [runs]; the default aims at ≥ 64 chunks.
_MAX_DEFAULT_CHUNK = 100
_TARGET_CHUNKS = 64


@dataclass(frozen=True, slots=True, kw_only=True)
class ParameterSpec:
    """One swept parameter.

    Parameters
    ----------
    name : str
        The parameter, in the robot file's vocabulary (:data:`PARAMETER_HELP`); units as
        its suffix says (degrees for ``*_deg``).
    values : tuple of float or str
        A grid: the values, in order. A random sample with ``distribution="choice"``: the
        values to choose from (uniformly). Strings for ``motor`` and ``scenario``.
    distribution : {"uniform", "normal", "choice"} or None
        Random samples only (:data:`DISTRIBUTIONS`).
    low, high : float or None
        ``uniform``: the interval [low, high).
    mean, std : float or None
        ``normal``: the mean and standard deviation (> 0).
    """

    name: str
    values: tuple[float | str, ...] = ()
    distribution: str | None = None
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class ScenarioSpec:
    """What is computed for each run.

    Parameters
    ----------
    name : str
        Label (``scenario`` parameter values name scenarios).
    analysis : {"allocate", "simulate", "inverse"}
        :data:`ANALYSES`.
    t_end, dt : float
        End time and sampling interval [s]; samples at t_start, t_start + dt, …, t_end.
    t_start : float, default 0
        Start time [s].
    x, y, psi : str or None
        ``allocate`` and ``inverse``: the trajectory of G, expressions in t
        (x [m], y [m], ψ [rad]; ``mecanum.expressions``).
    objective : {"torque", "voltage", "power"}
        ``allocate``: what the allocation minimises at each sample.
    torques, voltages : tuple of str or None
        ``simulate``: one expression in t per wheel, M_i [N·m] or U_i [V]; exactly one.
    initial_pose : 3 floats
        ``simulate``: (x0 [m], y0 [m], ψ0 [rad]).
    initial_velocity_world : 3 floats
        ``simulate``: (ẋ0 [m/s], ẏ0 [m/s], ψ̇0 [rad/s]).
    target_pose : 3 floats or None
        ``simulate``: (x [m], y [m], ψ [rad]) that ``final_position_error_m`` and
        ``final_heading_error_rad`` measure from.
    rtol : float
        Relative tolerance of the adaptive integrator (``simulate``, ``inverse``).
    """

    name: str
    analysis: str
    t_end: float
    dt: float
    t_start: float = 0.0
    x: str | None = None
    y: str | None = None
    psi: str = "0"
    objective: str = "torque"
    torques: tuple[str, ...] | None = None
    voltages: tuple[str, ...] | None = None
    initial_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_velocity_world: tuple[float, float, float] = (0.0, 0.0, 0.0)
    target_pose: tuple[float, float, float] | None = None
    rtol: float = DEFAULT_RTOL


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepSpec:
    """A whole sweep: the base robot, the parameters, the scenarios and the objectives.

    Parameters
    ----------
    robot : RobotSpec
        The base robot; each run changes the swept parameters of it.
    parameters : tuple of ParameterSpec
        At least one; names unique.
    scenarios : tuple of ScenarioSpec
        At least one; with several, a ``scenario`` parameter chooses among them, else
        every run uses the first.
    objectives : tuple of str
        Names from :data:`OBJECTIVES`, recorded per run.
    sampling : {"grid", "random"}
        Cartesian product of the values, or ``samples`` random draws.
    samples : int or None
        Random sampling: the number of runs.
    seed : int
        Seed of ``numpy.random.default_rng`` for random sampling.
    chunk_size : int or None
        Runs per chunk; None picks :func:`default_chunk_size`.
    motors : tuple of (str, MotorSpec)
        Named motors the ``motor`` parameter chooses from.
    name : str
        Label of the sweep.
    digest : str
        A hash of everything that decides the results (set by the file reader; empty
        when built in Python): finished chunks are reused only under the same digest.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> spec = SweepSpec(
    ...     robot=preset("thesis"),
    ...     parameters=(ParameterSpec(name="roller_angle_deg", values=(30.0, 45.0)),),
    ...     scenarios=(ScenarioSpec(name="line", analysis="inverse", x="0.1*t", y="0",
    ...                             t_end=1.0, dt=0.5),),
    ...     objectives=("peak_wheel_rate_rad_s",),
    ... )
    >>> spec.n_runs, spec.n_chunks
    (2, 2)
    """

    robot: RobotSpec
    parameters: tuple[ParameterSpec, ...]
    scenarios: tuple[ScenarioSpec, ...]
    objectives: tuple[str, ...]
    sampling: str = "grid"
    samples: int | None = None
    seed: int = 0
    chunk_size: int | None = None
    motors: tuple[tuple[str, MotorSpec], ...] = ()
    name: str = "sweep"
    digest: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        problems: list[str] = []
        if self.sampling not in ("grid", "random"):
            problems.append(f"sampling must be 'grid' or 'random', got {self.sampling!r}")
        if self.sampling == "random" and not (isinstance(self.samples, int) and self.samples >= 1):
            problems.append(f"random sampling needs samples >= 1, got {self.samples!r}")
        if not self.parameters:
            problems.append("a sweep needs at least one parameter")
        if not self.scenarios:
            problems.append("a sweep needs at least one scenario")
        if not self.objectives:
            problems.append("a sweep needs at least one objective")
        if self.chunk_size is not None and not self.chunk_size >= 1:
            problems.append(f"chunk_size must be >= 1, got {self.chunk_size}")
        for p in self.parameters:
            problem = check_parameter_name(p.name, self.robot)
            if problem is not None:
                problems.append(f"parameter {p.name!r}: {problem}")
            if self.sampling == "grid" and not p.values:
                problems.append(f"parameter {p.name!r}: a grid needs values")
        for name in self.objectives:
            for s in self.scenarios:
                problem = check_objective(name, s)
                if problem is not None:
                    problems.append(problem)
                    break
        names = [s.name for s in self.scenarios]
        if len(set(names)) != len(names):
            problems.append(f"scenario names must be unique, got {names}")
        if problems:
            raise ConfigError(problems=problems)

    @property
    def n_runs(self) -> int:
        """The number of runs: the grid's size, or ``samples``."""
        if self.sampling == "random":
            return int(self.samples)  # type: ignore[arg-type]
        return math.prod(len(p.values) for p in self.parameters)

    @property
    def effective_chunk_size(self) -> int:
        """``chunk_size``, or the default for this many runs."""
        return self.chunk_size or default_chunk_size(self.n_runs)

    @property
    def n_chunks(self) -> int:
        """How many chunks the runs make."""
        return -(-self.n_runs // self.effective_chunk_size)

    def scenario(self, name: str) -> ScenarioSpec:
        """The scenario called ``name``."""
        for s in self.scenarios:
            if s.name == name:
                return s
        raise ConfigError(f"no scenario {name!r}; known: {', '.join(self.names_of_scenarios)}")

    @property
    def names_of_scenarios(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.scenarios)

    def motor(self, name: str) -> MotorSpec:
        """The named motor ``name`` of ``motors``."""
        for n, m in self.motors:
            if n == name:
                return m
        raise ConfigError(f"no motor {name!r}; known: {', '.join(n for n, _ in self.motors)}")


def default_chunk_size(n_runs: int) -> int:
    """Runs per chunk when the spec gives none: about 64 chunks, 1 to 100 runs each.

    It depends on the number of runs only, never on the workers, so the chunks — and
    what a resumed sweep finds finished — are the same on every backend.

    Examples
    --------
    >>> default_chunk_size(18), default_chunk_size(2000), default_chunk_size(10**6)
    (1, 32, 100)
    """
    return max(1, min(_MAX_DEFAULT_CHUNK, -(-n_runs // _TARGET_CHUNKS)))
