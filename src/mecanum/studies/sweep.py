"""Parameter sweeps: one analysis per point of a grid or of a seeded random sample.

A sweep (:class:`SweepSpec`) takes a base robot, a list of parameters in the robot
file's vocabulary (``roller_angle_deg``, ``l1_m``, ``body.mass_kg``, ``motor``, …,
:data:`PARAMETER_HELP`), one or more scenarios (an analysis per run: ``allocate``,
``simulate`` or ``inverse``, :class:`ScenarioSpec`) and the objectives to record per
run (:data:`OBJECTIVES`). The run list is a pure function of the spec
(:func:`run_list`): a grid is the Cartesian product of the parameters' values, the
last parameter varying fastest; a random sample draws ``samples`` values per parameter
from ``numpy.random.default_rng(seed)``, parameter after parameter in the order given.

Runs are cut into chunks of ``chunk_size`` consecutive runs; :func:`run_chunk` — a pure
function of the spec and the chunk number, the only function any backend executes —
evaluates one chunk. The same chunk therefore gives bit-identical numbers in this
process (:class:`InlineBackend`), in local worker processes (:class:`ProcessBackend`)
and on a Dask cluster (:class:`DaskBackend`). A run that fails (an invalid robot drawn
at random, a singular layout, a diverging simulation) is recorded in its row — NaN
objectives and the error message — and the sweep goes on.

:func:`run_sweep` drives a backend over the chunks not finished yet and hands each
finished chunk to a callback as it arrives, so that the caller can store it (the
command line writes it atomically to ``OUT_DIR/chunks/``: an interrupted sweep resumes
where it stopped). This module computes only: it reads and writes no file.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import os
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecanum.errors import ConfigError, InputError, MecanumError
from mecanum.geometry import RobotSpec
from mecanum.motor import MotorSpec
from mecanum.simulate import DEFAULT_RTOL

__all__ = [
    "ANALYSES",
    "DISTRIBUTIONS",
    "OBJECTIVES",
    "PARAMETER_HELP",
    "ChunkResult",
    "DaskBackend",
    "InlineBackend",
    "ParameterSpec",
    "ProcessBackend",
    "ScenarioSpec",
    "SweepResult",
    "SweepSpec",
    "apply_parameter",
    "apply_parameters",
    "assemble",
    "canonical_name",
    "check_objective",
    "check_parameter_name",
    "chunk_bounds",
    "default_chunk_size",
    "evaluate_run",
    "run_chunk",
    "run_list",
    "run_rows",
    "run_sweep",
]

#: The analyses a scenario may run, and what each computes per run.
ANALYSES = {
    "allocate": "energy-optimal torques/voltages along a trajectory (mecanum.allocation.allocate)",
    "simulate": "the dynamics under given torques or voltages (simulate_dynamics)",
    "inverse": "the wheel rates and angles that follow a trajectory (inverse_trajectory)",
}

#: Objective name → (unit, analyses that provide it, whether it needs motors, definition).
OBJECTIVES: dict[str, tuple[str, tuple[str, ...], bool, str]] = {
    "input_work_J": ("J", ("allocate", "simulate"), False,
                     "W(t_end) = ∫ Σ M_i φ̇_i dt, the mechanical work of the wheel torques"),
    "electrical_energy_J": ("J", ("allocate", "simulate"), True,
                            "∫ Σ U_i I_i dt at t_end, the energy the motors draw"),
    "copper_energy_J": ("J", ("allocate",), True,
                        "∫ Σ R_a,i I_i² dt at t_end, the motors' copper loss"),
    "torque_cost_N2m2s": ("N²·m²·s", ("allocate",), False,
                          "Σ_i ∫ M_i² dt, the thesis' allocation cost integrated"),
    "peak_torque_Nm": ("N·m", ("allocate", "simulate"), False, "max over t and i of |M_i|"),
    "peak_voltage_V": ("V", ("allocate", "simulate"), True, "max over t and i of |U_i|"),
    "peak_current_A": ("A", ("allocate", "simulate"), True, "max over t and i of |I_i|"),
    "peak_traction_N": ("N", ("allocate", "simulate"), False,
                        "max over t and i of |λ_i|, the traction force along the roller axis"),
    "peak_wheel_rate_rad_s": ("rad/s", ("allocate", "simulate", "inverse"), False,
                              "max over t and i of |φ̇_i|"),
    "peak_speed_m_s": ("m/s", ("allocate", "simulate", "inverse"), False,
                       "max over t of the speed of G, √(ẋ² + ẏ²)"),
    "final_x_m": ("m", ("simulate",), False, "x of G at t_end"),
    "final_y_m": ("m", ("simulate",), False, "y of G at t_end"),
    "final_psi_rad": ("rad", ("simulate",), False, "ψ at t_end"),
    "final_position_error_m": ("m", ("simulate",), False,
                               "distance of G at t_end from the scenario's target (x, y)"),
    "final_heading_error_rad": ("rad", ("simulate",), False,
                                "|ψ(t_end) − target ψ| wrapped to [0, π]"),
}  # fmt: skip

#: Random-sample distributions and their keys.
DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "choice": ("values",),
}

# Keys of one wheel that a parameter may set (robot-file key → WheelSpec field).
_WHEEL_FIELDS = {
    "x_m": "x",
    "y_m": "y",
    "radius_m": "radius",
    "roller_angle_deg": "roller_angle",
    "heading_deg": "heading",
    "mass_kg": "mass",
    "inertia_axle_kg_m2": "inertia_axle",
    "inertia_vertical_kg_m2": "inertia_vertical",
}
# Keys that may be set on every wheel at once (``wheels.KEY``).
_ALL_WHEEL_KEYS = ("radius_m", "roller_angle_deg", "mass_kg", "inertia_axle_kg_m2",
                   "inertia_vertical_kg_m2")  # fmt: skip
_ALIASES = {"roller_angle_deg": "wheels.roller_angle_deg", "radius_m": "wheels.radius_m"}
_LAYOUT_KEYS = ("l1_m", "l2_m", "d1_m", "d2_m", "l_m", "d_m")
_BODY_FIELDS = {"body.mass_kg": "mass", "body.inertia_kg_m2": "inertia"}
# motor.KEY → MotorSpec argument, per form of the motor.
_MOTOR_SHARED = {"nominal_voltage_V": "nominal_voltage", "gear_ratio": "gear_ratio",
                 "efficiency": "efficiency"}  # fmt: skip
_MOTOR_DATASHEET = {
    "nominal_torque_Nm": "nominal_torque",
    "nominal_speed_rad_s": "nominal_speed",
    "stall_torque_Nm": "stall_torque",
}
_MOTOR_ELECTRICAL = {"resistance_ohm": "resistance", "torque_constant_Nm_A": "torque_constant",
                     "back_emf_constant_V_s_rad": "back_emf_constant"}  # fmt: skip
_MOTOR_KEYS = {**_MOTOR_SHARED, **_MOTOR_DATASHEET, **_MOTOR_ELECTRICAL}

#: What a parameter name may be, for messages and the docs.
PARAMETER_HELP = (
    "roller_angle_deg (|δ| of every wheel, each keeping its sign), radius_m, "
    f"wheels.KEY (every wheel; KEY one of {', '.join(_ALL_WHEEL_KEYS)}), "
    f"wheels[i].KEY (wheel i, 1-based; KEY one of {', '.join(_WHEEL_FIELDS)}), "
    f"{', '.join(_LAYOUT_KEYS)} (four-wheel rectangular layouts), "
    f"{', '.join(_BODY_FIELDS)}, friction_coefficient, motor (a name of [motors.NAME]), "
    f"motor.KEY (every motor; KEY one of {', '.join(_MOTOR_KEYS)}), "
    "scenario (a name of [scenarios.NAME])"
)

#: Upper bound of the default chunk size [runs]; the default aims at ≥ 64 chunks.
_MAX_DEFAULT_CHUNK = 100
_TARGET_CHUNKS = 64


# -- specs ------------------------------------------------------------------------------------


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
    >>> run_sweep(spec).objectives[:, 0].round(9).tolist()  # forward at v: φ̇ = v/R, any δ
    [10.0, 10.0]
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


# -- parameter names --------------------------------------------------------------------------


def canonical_name(name: str) -> str:
    """The parameter a name means (``roller_angle_deg`` is ``wheels.roller_angle_deg``)."""
    return _ALIASES.get(name, name)


def check_parameter_name(name: str, robot: RobotSpec) -> str | None:
    """Why ``name`` is no parameter of ``robot``, or None when it is one.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> check_parameter_name("l1_m", preset("thesis")) is None
    True
    >>> check_parameter_name("wheels[5].radius_m", preset("thesis"))
    'wheel 5 does not exist: the robot has 4 wheels'
    """
    name = canonical_name(name)
    if name in _LAYOUT_KEYS:
        return _layout_problem(robot)
    if name in _BODY_FIELDS or name in ("friction_coefficient", "motor", "scenario"):
        return None
    if name.startswith("motor."):
        key = name.removeprefix("motor.")
        if key not in _MOTOR_KEYS:
            return f"unknown motor key {key!r} (known: {', '.join(_MOTOR_KEYS)})"
        return None
    if name.startswith("wheels."):
        key = name.removeprefix("wheels.")
        if key not in _ALL_WHEEL_KEYS:
            return f"wheels.{key}: every wheel at once takes {', '.join(_ALL_WHEEL_KEYS)}"
        return None
    if name.startswith("wheels["):
        head, _, key = name.partition("].")
        number = head.removeprefix("wheels[")
        if not number.isdigit() or not key:
            return "write wheels[i].KEY, i the 1-based wheel number"
        if not 1 <= int(number) <= robot.n_wheels:
            return f"wheel {int(number)} does not exist: the robot has {robot.n_wheels} wheels"
        if key not in _WHEEL_FIELDS:
            return f"unknown wheel key {key!r} (known: {', '.join(_WHEEL_FIELDS)})"
        return None
    return f"unknown parameter (known: {PARAMETER_HELP})"


def _layout_problem(robot: RobotSpec) -> str | None:
    """Why l1/l2/d1/d2 do not apply to ``robot`` (not the four-wheel layout of §2.2)."""
    w = robot.wheels
    if len(w) == 4 and (
        w[0].x == w[1].x > 0 > w[2].x == w[3].x and w[0].y == w[2].y > 0 > w[1].y == w[3].y
    ):
        return None
    return (
        "l1_m, l2_m, d1_m, d2_m, l_m, d_m need the four-wheel layout of thesis §2.2: wheel 1 "
        "at (+l1, +d1), 2 at (+l1, −d2), 3 at (−l2, +d1), 4 at (−l2, −d2)"
    )


def check_objective(name: str, scenario: ScenarioSpec) -> str | None:
    """Why ``name`` cannot be computed in ``scenario``, or None.

    Examples
    --------
    >>> s = ScenarioSpec(name="a", analysis="inverse", x="t", y="0", t_end=1.0, dt=0.5)
    >>> check_objective("input_work_J", s)
    "input_work_J needs the analysis 'allocate' or 'simulate'; scenario 'a' runs 'inverse'"
    """
    if name not in OBJECTIVES:
        return f"unknown objective {name!r} (known: {', '.join(OBJECTIVES)})"
    analyses = OBJECTIVES[name][1]
    if scenario.analysis not in analyses:
        which = " or ".join(repr(a) for a in analyses)
        return (
            f"{name} needs the analysis {which}; scenario {scenario.name!r} runs "
            f"{scenario.analysis!r}"
        )
    if name in ("final_position_error_m", "final_heading_error_rad"):
        if scenario.target_pose is None:
            return f"{name} needs a target pose in scenario {scenario.name!r} (target_x_m, ...)"
    return None


# -- the run list -----------------------------------------------------------------------------


def run_list(spec: SweepSpec) -> list[tuple[float | str, ...]]:
    """The parameter values of every run, in run order (one tuple per run).

    A grid: ``itertools.product`` of the parameters' values (the last varies fastest).
    A random sample: for each parameter in order, ``samples`` draws from
    ``numpy.random.default_rng(seed)`` — ``uniform(low, high)``, ``normal(mean, std)``,
    or ``values[integers(len(values))]`` for ``choice``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> grid = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l_m", values=(0.1, 0.2)),
    ...                 ParameterSpec(name="d_m", values=(0.05, 0.06))),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> run_list(grid)
    [(0.1, 0.05), (0.1, 0.06), (0.2, 0.05), (0.2, 0.06)]
    """
    if spec.sampling == "grid":
        return list(itertools.product(*(p.values for p in spec.parameters)))
    return run_rows(spec, 0, spec.n_runs)


def run_rows(spec: SweepSpec, start: int, stop: int) -> list[tuple[float | str, ...]]:
    """Runs ``start`` to ``stop`` (exclusive) of :func:`run_list`, without building the rest.

    A grid row is found from its run number by mixed-radix digits (the last parameter is
    the fastest digit); a random sample is drawn once per process and kept.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> grid = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l_m", values=(0.1, 0.2)),
    ...                 ParameterSpec(name="d_m", values=(0.05, 0.06, 0.07))),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> run_rows(grid, 2, 4)
    [(0.1, 0.07), (0.2, 0.05)]
    """
    if spec.sampling == "random":
        return list(zip(*(c[start:stop] for c in _random_columns(spec)), strict=True))
    sizes = [len(p.values) for p in spec.parameters]
    rows = []
    for run in range(start, stop):
        digits = []
        for size in reversed(sizes):
            run, digit = divmod(run, size)
            digits.append(digit)
        rows.append(tuple(p.values[d] for p, d in zip(spec.parameters, reversed(digits),
                                                       strict=True)))  # fmt: skip
    return rows


@functools.lru_cache(maxsize=2)
def _random_columns(spec: SweepSpec) -> tuple[list[float | str], ...]:
    """Every parameter's ``samples`` draws, in the order of the spec (cached per process)."""
    n = spec.n_runs
    rng = np.random.default_rng(spec.seed)
    columns: list[list[float | str]] = []
    for p in spec.parameters:
        if p.distribution == "uniform":
            columns.append(rng.uniform(p.low, p.high, n).tolist())
        elif p.distribution == "normal":
            columns.append(rng.normal(p.mean, p.std, n).tolist())
        elif p.distribution == "choice":
            columns.append([p.values[k] for k in rng.integers(len(p.values), size=n).tolist()])
        else:
            raise ConfigError(
                f"parameter {p.name!r}: random sampling needs a distribution "
                f"({', '.join(DISTRIBUTIONS)}), got {p.distribution!r}"
            )
    return tuple(columns)


def chunk_bounds(spec: SweepSpec, index: int) -> tuple[int, int]:
    """The runs [start, stop) of chunk ``index`` (0-based)."""
    size = spec.effective_chunk_size
    if not 0 <= index < spec.n_chunks:
        raise InputError(f"chunk {index} does not exist: the sweep has {spec.n_chunks} chunks")
    return index * size, min(spec.n_runs, (index + 1) * size)


# -- applying parameters ----------------------------------------------------------------------


def apply_parameters(
    spec: SweepSpec, values: Sequence[float | str]
) -> tuple[RobotSpec, ScenarioSpec]:
    """The robot and the scenario of one run: the base robot with ``values`` applied.

    ``motor`` is applied first (it replaces every motor), then the other parameters in
    the order of the spec; each value in the unit its name says (degrees for ``*_deg``).

    Raises
    ------
    ConfigError
        If the values make an invalid robot (e.g. a radius ≤ 0), naming the parameter.

    Examples
    --------
    >>> import math
    >>> from mecanum.geometry import preset
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="roller_angle_deg", values=(30.0,)),),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> robot, _ = apply_parameters(spec, (30.0,))
    >>> [round(math.degrees(w.roller_angle)) for w in robot.wheels]
    [30, -30, -30, 30]
    """
    robot = spec.robot
    scenario = spec.scenarios[0]
    pairs = list(zip(spec.parameters, values, strict=True))
    order = sorted(range(len(pairs)), key=lambda k: canonical_name(pairs[k][0].name) != "motor")
    for k in order:
        p, value = pairs[k]
        name = canonical_name(p.name)
        if name == "scenario":
            scenario = spec.scenario(str(value))
            continue
        try:
            robot = _apply(spec, robot, name, value)
        except ConfigError as exc:
            raise ConfigError(
                problems=[f"{p.name} = {value!r}: {line}" for line in exc.problems]
            ) from None
    return robot, scenario


def apply_parameter(spec: SweepSpec, robot: RobotSpec, name: str, value: float | str) -> RobotSpec:
    """``robot`` with one parameter (not ``scenario``) set to ``value``.

    Raises
    ------
    ConfigError
        If the value makes an invalid robot, in the spec's words.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l1_m", values=(0.2,)),),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> [w.x for w in apply_parameter(spec, spec.robot, "l1_m", 0.2).wheels]
    [0.2, 0.2, -0.1, -0.1]
    """
    return _apply(spec, robot, canonical_name(name), value)


def _apply(spec: SweepSpec, robot: RobotSpec, name: str, value: Any) -> RobotSpec:
    if name == "motor":
        motor = spec.motor(str(value))
        wheels = tuple(dataclasses.replace(w, motor=None) for w in robot.wheels)
        return dataclasses.replace(robot, wheels=wheels, motor=motor)
    value_f = float(value)
    if name in _LAYOUT_KEYS:
        return _apply_layout(robot, name, value_f)
    if name in _BODY_FIELDS:
        if robot.body is None:
            raise ConfigError(f"robot {robot.name!r} has no [body] to change")
        body = dataclasses.replace(robot.body, **{_BODY_FIELDS[name]: value_f})
        return dataclasses.replace(robot, body=body)
    if name == "friction_coefficient":
        return dataclasses.replace(robot, friction_coefficient=value_f)
    if name.startswith("motor."):
        return _apply_motor(robot, name.removeprefix("motor."), value_f)
    if name.startswith("wheels."):
        key = name.removeprefix("wheels.")
        wheels = tuple(_wheel_with(w, key, value_f, magnitude=True) for w in robot.wheels)
        return dataclasses.replace(robot, wheels=wheels)
    head, _, key = name.partition("].")
    i = int(head.removeprefix("wheels[")) - 1
    wheels = list(robot.wheels)
    wheels[i] = _wheel_with(wheels[i], key, value_f, magnitude=False)
    return dataclasses.replace(robot, wheels=tuple(wheels))


def _wheel_with(wheel, key: str, value: float, *, magnitude: bool):
    """The wheel with one key changed; ``magnitude``: δ keeps the wheel's sign."""
    field_name = _WHEEL_FIELDS[key]
    if key.endswith("_deg"):
        new = math.radians(value)
        if magnitude and key == "roller_angle_deg":
            new = math.copysign(new, wheel.roller_angle)
    else:
        new = value
    return dataclasses.replace(wheel, **{field_name: new})


def _apply_layout(robot: RobotSpec, name: str, value: float) -> RobotSpec:
    problem = _layout_problem(robot)
    if problem is not None:
        raise ConfigError(problem)
    # (wheel index, field, sign) pairs that each layout distance moves.
    moves = {
        "l1_m": ((0, "x", 1), (1, "x", 1)),
        "l2_m": ((2, "x", -1), (3, "x", -1)),
        "d1_m": ((0, "y", 1), (2, "y", 1)),
        "d2_m": ((1, "y", -1), (3, "y", -1)),
    }
    moves["l_m"] = moves["l1_m"] + moves["l2_m"]
    moves["d_m"] = moves["d1_m"] + moves["d2_m"]
    wheels = list(robot.wheels)
    for i, attr, sign in moves[name]:
        wheels[i] = dataclasses.replace(wheels[i], **{attr: sign * value})
    return dataclasses.replace(robot, wheels=tuple(wheels))


def _apply_motor(robot: RobotSpec, key: str, value: float) -> RobotSpec:
    def changed(m: MotorSpec | None) -> MotorSpec | None:
        if m is None:
            return None
        keys = _MOTOR_DATASHEET if m.form == "datasheet" else _MOTOR_ELECTRICAL
        if key not in _MOTOR_SHARED and key not in keys:
            raise ConfigError(
                f"motor.{key} does not apply to a motor given by its {m.form} values "
                f"(it takes {', '.join([*_MOTOR_SHARED, *keys])})"
            )
        kwargs = {arg: getattr(m, arg) for arg in (*_MOTOR_SHARED.values(), *keys.values())}
        kwargs.update(max_current=m.max_current, max_speed=m.max_speed)
        kwargs[_MOTOR_KEYS[key]] = value
        return MotorSpec(**kwargs)

    if robot.motor is None and all(w.motor is None for w in robot.wheels):
        raise ConfigError(f"robot {robot.name!r} has no motor to change")
    wheels = tuple(dataclasses.replace(w, motor=changed(w.motor)) for w in robot.wheels)
    return dataclasses.replace(robot, wheels=wheels, motor=changed(robot.motor))


# -- one run ----------------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _trajectory(x: str, y: str, psi: str):
    from mecanum.trajectory import ExpressionTrajectory

    return ExpressionTrajectory.from_strings(x, y, psi, names=("x", "y", "psi"))


@functools.lru_cache(maxsize=32)
def _functions(texts: tuple[str, ...], what: str):
    from mecanum.expressions import parse_expression

    return tuple(
        parse_expression(text, name=f"{what}[{i}]") for i, text in enumerate(texts, start=1)
    )


def _analyse(robot: RobotSpec, s: ScenarioSpec):
    """The result object of the scenario's analysis for ``robot``."""
    from mecanum.simulate import output_times

    if s.analysis == "allocate":
        from mecanum.allocation import allocate

        t = output_times(s.t_start, s.t_end, s.dt)
        return allocate(robot, _trajectory(s.x, s.y, s.psi), t, objective=s.objective)
    if s.analysis == "inverse":
        from mecanum.simulate import inverse_trajectory

        return inverse_trajectory(robot, _trajectory(s.x, s.y, s.psi), t_start=s.t_start,
                                  t_end=s.t_end, dt=s.dt, rtol=s.rtol)  # fmt: skip
    from mecanum.simulate import simulate_dynamics

    drive = "torques" if s.torques is not None else "voltages"
    funcs = _functions(s.torques if s.torques is not None else s.voltages, drive)
    return simulate_dynamics(
        robot, **{drive: funcs}, t_start=s.t_start, t_end=s.t_end, dt=s.dt,
        initial_pose=s.initial_pose, initial_velocity_world=s.initial_velocity_world,
        rtol=s.rtol,
    )  # fmt: skip


def _peak(a) -> float:
    return math.nan if a is None else float(np.max(np.abs(a)))


def _last(a) -> float:
    return math.nan if a is None else float(a[-1])


def _objective(name: str, result, s: ScenarioSpec) -> float:
    """The value of objective ``name`` (:data:`OBJECTIVES`) of one analysis result."""
    if name == "input_work_J":
        return _last(result.input_work)
    if name == "electrical_energy_J":
        return _last(result.electrical_energy)
    if name == "copper_energy_J":
        return _last(result.copper_energy)
    if name == "torque_cost_N2m2s":
        return float(result.torque_cost)
    if name == "peak_torque_Nm":
        return _peak(result.torques)
    if name == "peak_voltage_V":
        return _peak(result.voltages)
    if name == "peak_current_A":
        return _peak(result.currents)
    if name == "peak_traction_N":
        return _peak(result.traction)
    if name == "peak_wheel_rate_rad_s":
        return _peak(result.wheel_rates)
    if name == "peak_speed_m_s":
        return float(np.max(np.hypot(result.velocity_world[:, 0], result.velocity_world[:, 1])))
    x, y, psi = (float(v) for v in result.pose[-1])
    if name == "final_x_m":
        return x
    if name == "final_y_m":
        return y
    if name == "final_psi_rad":
        return psi
    tx, ty, tpsi = s.target_pose  # type: ignore[misc]
    if name == "final_position_error_m":
        return math.hypot(x - tx, y - ty)
    if name == "final_heading_error_rad":
        return abs(math.remainder(psi - tpsi, 2 * math.pi))
    raise ConfigError(f"unknown objective {name!r}")


#: What a failed run may raise and still be recorded in its row: mecanum's own errors and
#: the numerical failures numpy and the warnings filter raise.
_RUN_FAILURES = (MecanumError, ArithmeticError, np.linalg.LinAlgError, Warning)


def evaluate_run(spec: SweepSpec, values: Sequence[float | str]) -> tuple[tuple[float, ...], str]:
    """The objectives of one run, and "" — or NaN everywhere and the error message.

    Warnings are errors inside a run (a run that overflows fails, in every process
    alike, whatever the caller's warning filters).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="radius_m", values=(-1.0,)),),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> evaluate_run(spec, (-1.0,))
    ((nan,), 'ConfigError: radius_m = -1.0: front_left: radius_m must be > 0, got -1.0')
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            robot, scenario = apply_parameters(spec, values)
            result = _analyse(robot, scenario)
            out = tuple(_objective(name, result, scenario) for name in spec.objectives)
        return out, ""
    except _RUN_FAILURES as exc:
        message = "; ".join(str(exc).splitlines()) or type(exc).__name__
        return (math.nan,) * len(spec.objectives), f"{type(exc).__name__}: {message}"


# -- chunks -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ChunkResult:
    """The runs of one chunk: run numbers, parameter values, objectives and errors.

    Attributes
    ----------
    index : int
        The chunk number, 0-based.
    runs : tuple of int
        The 0-based run numbers (consecutive).
    values : tuple of tuples
        Each run's parameter values, in the order of the spec's parameters.
    objectives : tuple of tuples of float
        Each run's objectives, in the order of the spec's objectives; NaN where it failed.
    errors : tuple of str
        Each run's error message, "" where it succeeded.
    """

    index: int
    runs: tuple[int, ...]
    values: tuple[tuple[float | str, ...], ...]
    objectives: tuple[tuple[float, ...], ...]
    errors: tuple[str, ...]


def run_chunk(spec: SweepSpec, index: int) -> ChunkResult:
    """Evaluate chunk ``index`` of the sweep: a pure function of the spec and the index.

    Every backend runs exactly this function, so a chunk's numbers do not depend on
    where it ran.
    """
    start, stop = chunk_bounds(spec, index)
    rows = run_rows(spec, start, stop)
    evaluated = [evaluate_run(spec, values) for values in rows]
    return ChunkResult(
        index=index,
        runs=tuple(range(start, stop)),
        values=tuple(tuple(r) for r in rows),
        objectives=tuple(e[0] for e in evaluated),
        errors=tuple(e[1] for e in evaluated),
    )


# -- backends ---------------------------------------------------------------------------------


class InlineBackend:
    """Run the chunks one after the other in this process."""

    name = "inline"
    workers = 1

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        for i in indices:
            yield run_chunk(spec, i)


class ProcessBackend:
    """Run the chunks in ``workers`` local processes (``concurrent.futures``).

    The processes are started with ``forkserver`` where it exists (``spawn``
    elsewhere): a fresh interpreter per worker, not a fork of a process that may hold
    threads (a progress bar's, a Dask client's).

    Parameters
    ----------
    workers : int or None
        Number of processes; default the number of CPUs this process may use.
    """

    name = "processes"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or _cpu_count()
        if self.workers < 1:
            raise InputError(f"workers must be >= 1, got {self.workers}")

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        method = (
            "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        )
        context = multiprocessing.get_context(method)
        workers = min(self.workers, max(1, len(indices)))
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            pending = {pool.submit(run_chunk, spec, i) for i in indices}
            try:
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in done:
                        yield future.result()
            finally:
                for future in pending:
                    future.cancel()


class DaskBackend:
    """Run the chunks on a Dask cluster (``dask.distributed``, extra ``mecanum[dask]``).

    Parameters
    ----------
    address : str or None
        The scheduler, ``tcp://HOST:PORT``.
    client : distributed.Client or None
        An existing client instead of ``address``; it is not closed.
    timeout : float
        Seconds to wait for the scheduler [s].

    Notes
    -----
    Before any chunk runs, every worker reports the versions of mecanum, numpy and
    scipy it imports; a worker with other versions than this process is refused
    (its numbers could differ in the last bits).
    """

    name = "dask"

    def __init__(self, address: str | None = None, *, client=None, timeout: float = 10.0):
        if (address is None) == (client is None):
            raise InputError("give a scheduler address or a client")
        self.address = address
        self.client = client
        self.timeout = timeout
        self.workers = 0
        self._own = None

    def open(self) -> None:
        """Connect to the scheduler and check the workers (before any chunk is sent).

        Raises
        ------
        InputError
            Without dask.distributed, when the scheduler cannot be reached, when it has
            no workers, or when a worker runs other versions of mecanum, numpy or scipy.
        """
        if self.client is not None:
            self._check_workers(self.client)
            return
        try:
            from distributed import Client
        except ImportError:
            raise InputError(
                "--scheduler needs dask.distributed: pip install mecanum[dask]"
            ) from None
        try:
            self._own = Client(self.address, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(
                f"--scheduler {self.address}: cannot connect to a Dask scheduler: {exc}"
            ) from None
        self.client = self._own
        try:
            self._check_workers(self.client)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Close the client this backend opened (a client given to it stays open)."""
        if self._own is not None:
            self._own.close()
            self._own = None
            self.client = None

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        if self.client is None:
            self.open()
        from distributed import as_completed

        client = self.client
        if not indices:
            return
        remote_spec = client.scatter(spec, broadcast=True, hash=False)
        # one message for every task (client.map), not one per submit
        futures = client.map(run_chunk, [remote_spec] * len(indices), list(indices), pure=False)
        try:
            for future in as_completed(futures, loop=client.loop):
                yield future.result()
        finally:
            client.cancel(futures)

    def _check_workers(self, client) -> None:
        local = _versions()
        try:
            remote = client.run(_versions)
        except Exception as exc:  # a worker that cannot import mecanum, or is gone
            raise InputError(
                f"--scheduler {self.address or client}: the workers cannot run mecanum: "
                f"{type(exc).__name__}: {exc} (install mecanum where the workers run)"
            ) from None
        self.workers = len(remote)
        if not remote:
            raise InputError(f"--scheduler {self.address}: the cluster has no workers")
        for worker, versions in sorted(remote.items()):
            if versions != local:
                raise InputError(
                    f"--scheduler: worker {worker} runs {_show_versions(versions)}, this "
                    f"process {_show_versions(local)}: results would not be identical; "
                    "install the same versions on the workers"
                )


def _versions() -> dict[str, str]:
    import numpy
    import scipy

    import mecanum

    return {"mecanum": mecanum.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__}


def _show_versions(v: Mapping[str, str]) -> str:
    return ", ".join(f"{k} {v[k]}" for k in sorted(v))


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


# -- the sweep --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SweepResult:
    """The results table of a sweep: one row per run, in run order.

    Attributes
    ----------
    spec : SweepSpec
    values : tuple of tuples
        Each run's parameter values.
    objectives : ndarray, shape (n_runs, n_objectives)
        NaN where a run failed.
    errors : tuple of str
        "" where a run succeeded.
    computed_chunks, reused_chunks : int
        Chunks evaluated now, and chunks taken from an earlier, interrupted run.
    """

    spec: SweepSpec
    values: tuple[tuple[float | str, ...], ...]
    objectives: np.ndarray
    errors: tuple[str, ...]
    computed_chunks: int = 0
    reused_chunks: int = 0

    @property
    def n_failed(self) -> int:
        """How many runs failed."""
        return sum(1 for e in self.errors if e)

    def columns(self) -> dict[str, list | np.ndarray]:
        """The table's columns: ``run`` (0-based), the parameters, the objectives, ``error``.

        Parameter columns are float arrays, or lists of str for ``motor`` and ``scenario``.
        """
        cols: dict[str, list | np.ndarray] = {"run": np.arange(len(self.values))}
        for k, p in enumerate(self.spec.parameters):
            column = [row[k] for row in self.values]
            cols[p.name] = column if _is_text(p) else np.array(column, dtype=float)
        for k, name in enumerate(self.spec.objectives):
            cols[name] = self.objectives[:, k]
        cols["error"] = list(self.errors)
        return cols

    def best(self) -> dict[str, int | None]:
        """For each objective the run with the smallest value (first of equals), or None."""
        out: dict[str, int | None] = {}
        for k, name in enumerate(self.spec.objectives):
            column = self.objectives[:, k]
            ok = np.isfinite(column)
            out[name] = int(np.flatnonzero(ok)[np.argmin(column[ok])]) if ok.any() else None
        return out


def _is_text(p: ParameterSpec) -> bool:
    return canonical_name(p.name) in ("motor", "scenario")


def assemble(spec: SweepSpec, chunks: Mapping[int, ChunkResult], *, computed: int = 0,
             reused: int = 0) -> SweepResult:  # fmt: skip
    """The results table from every chunk of the sweep."""
    missing = [i for i in range(spec.n_chunks) if i not in chunks]
    if missing:
        raise InputError(f"chunks {missing[:5]} of the sweep are missing")
    ordered = [chunks[i] for i in range(spec.n_chunks)]
    values = tuple(v for c in ordered for v in c.values)
    objectives = np.array([o for c in ordered for o in c.objectives], dtype=float)
    objectives = objectives.reshape(spec.n_runs, len(spec.objectives))
    errors = tuple(e for c in ordered for e in c.errors)
    return SweepResult(spec, values, objectives, errors, computed, reused)


def run_sweep(
    spec: SweepSpec,
    *,
    backend=None,
    finished: Mapping[int, ChunkResult] | None = None,
    on_chunk: Callable[[ChunkResult], None] | None = None,
    progress: Callable[[int], None] | None = None,
    max_chunks: int | None = None,
) -> SweepResult | None:
    """Evaluate the chunks not ``finished`` yet on ``backend`` and assemble the table.

    Parameters
    ----------
    spec : SweepSpec
    backend : InlineBackend, ProcessBackend or DaskBackend, default InlineBackend()
    finished : mapping of chunk index to ChunkResult, optional
        Chunks computed before (read back from a sweep directory); not recomputed.
    on_chunk : callable, optional
        Called with each newly computed chunk as soon as it arrives (to store it).
    progress : callable, optional
        Called with the number of runs each newly computed chunk holds.
    max_chunks : int, optional
        Compute at most this many chunks, the first ones not finished (a partial sweep,
        continued by a later call); then None is returned if chunks remain.

    Returns
    -------
    SweepResult or None
        The whole table; None when ``max_chunks`` left chunks to do.
    """
    backend = backend or InlineBackend()
    chunks = dict(finished or {})
    todo = [i for i in range(spec.n_chunks) if i not in chunks]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    computed = 0
    for chunk in backend.map(spec, todo):
        chunks[chunk.index] = chunk
        computed += 1
        if on_chunk is not None:
            on_chunk(chunk)
        if progress is not None:
            progress(len(chunk.runs))
    if any(i not in chunks for i in range(spec.n_chunks)):
        return None
    return assemble(spec, chunks, computed=computed, reused=len(chunks) - computed)
