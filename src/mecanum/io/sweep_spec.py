"""Sweep files: the TOML format of ``docs/formats.md`` ("Sweep files") to a :class:`SweepSpec`.

A sweep file (schema 1)::

    schema_version = 1
    name = "roller-angle"
    robot = "thesis"                 # a preset, a robot file (relative to this file) or [robot]
    objectives = ["electrical_energy_J", "peak_current_A"]
    sampling = "grid"                # or "random" (with samples = N, seed = S)
    chunk_size = 4                   # optional: runs per chunk

    [[parameters]]                   # grid: values = [...], or start/stop/step, or start/stop/num
    name = "roller_angle_deg"
    start = 5
    stop = 90
    step = 5

    [scenario]                       # or several [scenarios.NAME] and a "scenario" parameter
    analysis = "allocate"            # "allocate", "simulate" or "inverse"
    x = "0.05*t**2"
    y = "0.05*t**2"
    t_end_s = 2.0
    dt_s = 0.01
    objective = "voltage"

    [motors.dcx16s]                  # optional: motors the "motor" parameter chooses from
    nominal_voltage_V = 6.0          # keys as the robot file's [motor]
    ...

Every problem of a file is collected and raised once, as a :class:`ConfigError` whose
``problems`` name the file and the key, e.g. ``sweep.toml: parameters[1]
(roller_angle_deg): values[1] = 0: ...``. Expressions are parsed with
:func:`mecanum.expressions.parse_expression` (never evaluated as code). The spec's
:attr:`~mecanum.studies.sweep.SweepSpec.digest` is a SHA-256 of everything that decides
the results, the versions of mecanum and numpy included.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mecanum.errors import ConfigError, InputError
from mecanum.geometry import RobotSpec, preset_names
from mecanum.io._toml import read_text_file, read_toml
from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys
from mecanum.io.robot_file import _motor as _parse_motor
from mecanum.io.robot_file import _motor_dict, load_robot, robot_from_dict, robot_to_dict
from mecanum.simulate import DEFAULT_RTOL, MAX_OUTPUT_ROWS
from mecanum.studies.sweep import (
    ANALYSES,
    DISTRIBUTIONS,
    ParameterSpec,
    ScenarioSpec,
    SweepSpec,
    apply_parameter,
    canonical_name,
    check_objective,
    check_parameter_name,
)

__all__ = [
    "SCHEMA_VERSION",
    "load_sweep_spec",
    "parse_sweep_toml",
    "spec_digest",
    "spec_to_dict",
    "with_digest",
]

#: The sweep-file schema this module reads.
SCHEMA_VERSION = 1

#: The most runs one sweep may have (a typo in a range should not ask for 10¹² runs).
MAX_RUNS = 10_000_000

_TOP_KEYS = (
    "schema_version",
    "name",
    "description",
    "robot",
    "sampling",
    "samples",
    "seed",
    "chunk_size",
    "objectives",
    "parameters",
    "scenario",
    "scenarios",
    "motors",
)
_PARAMETER_KEYS = (
    "name",
    "values",
    "start",
    "stop",
    "step",
    "num",
    "distribution",
    "low",
    "high",
    "mean",
    "std",
)
_SCENARIO_KEYS = (
    "analysis",
    "t_start_s",
    "t_end_s",
    "dt_s",
    "x",
    "y",
    "psi",
    "objective",
    "torques",
    "voltages",
    "x0_m",
    "y0_m",
    "psi0_rad",
    "xdot0_m_s",
    "ydot0_m_s",
    "psidot0_rad_s",
    "target_x_m",
    "target_y_m",
    "target_psi_rad",
    "rtol",
)
_TRAJECTORY_ANALYSES = ("allocate", "inverse")
_ALLOCATION_OBJECTIVES = ("torque", "voltage", "power")
#: The smallest rtol: scipy's solve_ivp raises smaller values to 100 machine epsilons.
_MIN_RTOL = 100 * 2.220446049250313e-16


def load_sweep_spec(path: str | os.PathLike) -> SweepSpec:
    """The sweep of a sweep file.

    Parameters
    ----------
    path : path
        A TOML file in the format of ``docs/formats.md`` ("Sweep files"). A robot file
        it names is found relative to the sweep file's directory.

    Raises
    ------
    ConfigError
        Listing every problem, each naming the file and the key.

    Examples
    --------
    >>> load_sweep_spec("no-such-sweep.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: no-such-sweep.toml: no such sweep file
    """
    p = Path(path)
    source = str(path)
    text = read_text_file(path, "sweep")
    return parse_sweep_toml(text, source=source, base_dir=p.parent)


def parse_sweep_toml(text: str, *, source: str, base_dir: str | os.PathLike = ".") -> SweepSpec:
    """A :class:`SweepSpec` from the text of a sweep file.

    Parameters
    ----------
    text : str
        TOML text.
    source : str
        The file name that every message starts with.
    base_dir : path
        Where a robot file named in ``robot`` is looked for.

    Raises
    ------
    ConfigError
        With every problem found, one line each.

    Examples
    --------
    >>> text = '''
    ... schema_version = 1
    ... robot = "thesis"
    ... objectives = ["peak_wheel_rate_rad_s"]
    ... [[parameters]]
    ... name = "roller_angle_deg"
    ... start = 30
    ... stop = 60
    ... step = 15
    ... [scenario]
    ... analysis = "inverse"
    ... x = "0.1*t"
    ... y = "0"
    ... t_end_s = 1
    ... dt_s = 0.5
    ... '''
    >>> spec = parse_sweep_toml(text, source="s.toml")
    >>> spec.parameters[0].values, spec.n_runs
    ((30.0, 45.0, 60.0), 3)
    >>> parse_sweep_toml(text.replace("start = 30", "start = 0"), source="s.toml")
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: s.toml: parameters[1] (roller_angle_deg): values[1] = 0.0: ...
    """
    data = read_toml(text, source=source)
    report = _Report(source)
    problems = report.problems

    _unknown_keys(data, _TOP_KEYS, "unknown top-level key", report)
    version = data.get("schema_version")
    if "schema_version" not in data:
        report(f"schema_version is missing (expected schema_version = {SCHEMA_VERSION})")
    elif isinstance(version, bool) or version != SCHEMA_VERSION:
        raise ConfigError(
            f"{source}: schema_version must be {SCHEMA_VERSION}, got {_show(version)}"
            " (this mecanum reads sweep schema 1 only)"
        )
    name = _string(data, "name", report, default="sweep")
    _string(data, "description", report, default="")
    robot = _robot(data, source, Path(base_dir), report)
    motors = _motors(data.get("motors"), report)
    scenarios = _scenarios(data, robot, report)
    sampling = data.get("sampling", "grid")
    if sampling not in ("grid", "random"):
        report(f"sampling must be 'grid' or 'random', got {_show(sampling)}")
        sampling = None
    samples = _integer(data, "samples", report, minimum=1)
    seed = _integer(data, "seed", report, minimum=0)
    chunk_size = _integer(data, "chunk_size", report, minimum=1)
    if sampling == "random" and samples is None and "samples" not in data:
        report("samples is missing: random sampling needs the number of runs, e.g. samples = 100")
    if sampling == "grid":
        for key in ("samples", "seed"):
            if key in data:
                report(f"{key} applies to sampling = 'random' only (a grid has no random draws)")
    if samples is not None and samples > MAX_RUNS:
        report(f"samples must be <= {MAX_RUNS:,}, got {samples}")
    parameters = _parameters(data, sampling, robot, motors, scenarios, report)
    objectives = _objectives(data, scenarios, robot, motors, parameters, report)
    if problems:
        raise ConfigError(problems=problems)
    spec = SweepSpec(
        robot=robot,
        parameters=tuple(parameters),
        scenarios=tuple(scenarios),
        objectives=tuple(objectives),
        sampling=sampling,
        samples=samples,
        seed=0 if seed is None else seed,
        chunk_size=chunk_size,
        motors=tuple(motors.items()),
        name=name,
    )
    if sampling == "grid" and spec.n_runs > MAX_RUNS:
        raise ConfigError(
            f"{source}: parameters: the grid has {spec.n_runs:,} runs, more than {MAX_RUNS:,}"
        )
    _check_grid_values(spec, source)
    return with_digest(spec)


# -- parts of the file ------------------------------------------------------------------------


class _Report:
    """Collects the problems of a file, each line starting with the file's name."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.problems: list[str] = []

    def __call__(self, line: str) -> None:
        self.problems.append(f"{self.source}: {line}")


def _string(data: Mapping[str, Any], key: str, report, *, default: str) -> str:
    value = data.get(key, default)
    if not isinstance(value, str):
        report(f"{key} must be a string, got {_show(value)}")
        return default
    return value


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _integer(data: Mapping[str, Any], key: str, report, *, minimum: int) -> int | None:
    if key not in data:
        return None
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int):
        report(f"{key} must be an integer, got {_show(value)}")
        return None
    if value < minimum:
        report(f"{key} must be >= {minimum}, got {value}")
        return None
    return value


def _robot(data, source: str, base_dir: Path, report: _Report) -> RobotSpec | None:
    if "robot" not in data:
        report("robot is missing: a preset name (thesis, ...), a robot file, or a [robot] table")
        return None
    raw = data["robot"]
    try:
        if isinstance(raw, Mapping):
            return robot_from_dict(raw, source=f"{source}: robot")
        if not isinstance(raw, str) or not raw:
            report(
                f"robot must be a preset name, a robot file or a [robot] table, got {_show(raw)}"
            )
            return None
        if raw in preset_names():
            return load_robot(raw)
        path = Path(raw) if Path(raw).is_absolute() else base_dir / raw
        if not path.is_file():
            report(
                f"robot: {raw!r} is neither a robot file (looked for {path}) nor a preset "
                f"(presets: {', '.join(preset_names())})"
            )
            return None
        return load_robot(path)
    except ConfigError as exc:
        report.problems.extend(exc.problems)
        return None


def _motors(raw: Any, report) -> dict[str, Any]:
    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        report(f"motors must be a table of motor tables ([motors.NAME]), got {_show(raw)}")
        return {}
    motors = {}
    for name, table in raw.items():
        motor = _parse_motor(table, f"motors.{name}: ", report)
        if motor is not None:
            motors[name] = motor
    return motors


def _scenarios(data, robot: RobotSpec | None, report) -> list[ScenarioSpec]:
    if "scenario" in data and "scenarios" in data:
        report("give either [scenario] or [scenarios.NAME] tables, not both")
        return []
    if "scenario" in data:
        raw = {"default": data["scenario"]}
        where = {"default": "scenario"}
    elif "scenarios" in data:
        raw = data["scenarios"]
        if not isinstance(raw, Mapping) or not raw:
            report(
                f"scenarios must be a table of scenario tables ([scenarios.NAME]), got {_show(raw)}"
            )
            return []
        where = {name: f"scenarios.{name}" for name in raw}
    else:
        report(
            "scenario is missing: a [scenario] table (analysis = 'allocate', 'simulate' or "
            "'inverse', and its keys)"
        )
        return []
    out = []
    for name, table in raw.items():
        scenario = _scenario(name, table, where[name], robot, report)
        if scenario is not None:
            out.append(scenario)
    return out


def _floats(table, keys, where: str, report) -> dict[str, float] | None:
    out, ok = {}, True
    for key in keys:
        if key in table:
            if not _number(table[key]):
                report(f"{where}.{key} must be a finite number, got {_show(table[key])}")
                ok = False
            else:
                out[key] = float(table[key])
    return out if ok else None


def _expression(table, key: str, where: str, report, *, required: bool) -> str | None:
    from mecanum.expressions import parse_expression

    if key not in table:
        if required:
            report(f"{where}.{key} is missing (an expression in t)")
        return None
    text = table[key]
    if isinstance(text, int | float) and not isinstance(text, bool):
        text = repr(float(text))
    if not isinstance(text, str):
        report(f"{where}.{key} must be an expression in t (a string), got {_show(text)}")
        return None
    try:
        parse_expression(text, name=f"{where}.{key}")
    except InputError as exc:
        report(str(exc))
        return None
    return text


def _scenario(name: str, table: Any, where: str, robot, report) -> ScenarioSpec | None:
    if not isinstance(table, Mapping):
        report(f"{where} must be a table, got {_show(table)}")
        return None
    n_before = len(report.problems)
    _unknown_keys(table, _SCENARIO_KEYS, f"{where}: unknown key", report)
    analysis = table.get("analysis")
    if analysis not in ANALYSES:
        report(
            f"{where}.analysis must be one of {', '.join(map(repr, ANALYSES))}, got "
            f"{_show(analysis) if 'analysis' in table else 'nothing'}"
        )
        return None
    numbers = _floats(
        table,
        (
            "t_start_s",
            "t_end_s",
            "dt_s",
            "x0_m",
            "y0_m",
            "psi0_rad",
            "xdot0_m_s",
            "ydot0_m_s",
            "psidot0_rad_s",
            "target_x_m",
            "target_y_m",
            "target_psi_rad",
            "rtol",
        ),
        where,
        report,
    )
    for key in ("t_end_s", "dt_s"):
        if key not in table:
            meaning = "the end time" if key == "t_end_s" else "the sampling interval"
            report(f"{where}.{key} is missing ({meaning} [s])")
    if numbers is not None and "t_end_s" in numbers and "dt_s" in numbers:
        t0, t1, dt = numbers.get("t_start_s", 0.0), numbers["t_end_s"], numbers["dt_s"]
        if not dt > 0:
            report(f"{where}.dt_s must be > 0, got {dt}")
        elif not t1 > t0:
            report(f"{where}.t_end_s ({t1}) must be greater than t_start_s ({t0})")
        elif (t1 - t0) / dt + 2 > MAX_OUTPUT_ROWS:
            report(
                f"{where}: (t_end_s - t_start_s)/dt_s = {(t1 - t0) / dt:.4g} samples is more "
                f"than {MAX_OUTPUT_ROWS:,}; choose a larger dt_s"
            )
    rtol = (numbers or {}).get("rtol", DEFAULT_RTOL)
    if not _MIN_RTOL <= rtol < 1:
        report(f"{where}.rtol must be in [{_MIN_RTOL:.3g}, 1), got {rtol}")
    belongs = {
        "allocate": ("x", "y", "psi", "objective"),
        "inverse": ("x", "y", "psi"),
        "simulate": (
            "torques",
            "voltages",
            "x0_m",
            "y0_m",
            "psi0_rad",
            "xdot0_m_s",
            "ydot0_m_s",
            "psidot0_rad_s",
            "target_x_m",
            "target_y_m",
            "target_psi_rad",
        ),
    }
    others = {k for a, keys in belongs.items() if a != analysis for k in keys} - set(
        belongs[analysis]
    )
    for key in sorted(others & set(table)):
        report(f"{where}.{key} does not apply to analysis = {analysis!r}")
    kwargs: dict[str, Any] = {}
    if analysis in _TRAJECTORY_ANALYSES:
        kwargs["x"] = _expression(table, "x", where, report, required=True)
        kwargs["y"] = _expression(table, "y", where, report, required=True)
        kwargs["psi"] = _expression(table, "psi", where, report, required=False) or "0"
    if analysis == "allocate":
        objective = table.get("objective", "torque")
        if objective not in _ALLOCATION_OBJECTIVES:
            known = ", ".join(map(repr, _ALLOCATION_OBJECTIVES))
            report(f"{where}.objective must be one of {known}, got {_show(objective)}")
        kwargs["objective"] = objective
    if analysis == "simulate":
        kwargs.update(_drive(table, where, robot, report))
        if numbers is not None:
            kwargs["initial_pose"] = tuple(
                numbers.get(k, 0.0) for k in ("x0_m", "y0_m", "psi0_rad")
            )
            kwargs["initial_velocity_world"] = tuple(
                numbers.get(k, 0.0) for k in ("xdot0_m_s", "ydot0_m_s", "psidot0_rad_s")
            )
            target = [k in numbers for k in ("target_x_m", "target_y_m")]
            if any(target) and not all(target):
                report(f"{where}: give target_x_m and target_y_m together (the target position)")
            elif all(target):
                kwargs["target_pose"] = (
                    numbers["target_x_m"],
                    numbers["target_y_m"],
                    numbers.get("target_psi_rad", 0.0),
                )
            elif "target_psi_rad" in numbers:
                report(f"{where}.target_psi_rad needs target_x_m and target_y_m too")
    if len(report.problems) > n_before or numbers is None:
        return None
    return ScenarioSpec(
        name=name,
        analysis=analysis,
        t_start=numbers.get("t_start_s", 0.0),
        t_end=numbers["t_end_s"],
        dt=numbers["dt_s"],
        rtol=rtol,
        **kwargs,
    )


def _drive(table, where: str, robot, report) -> dict[str, Any]:
    given = [k for k in ("torques", "voltages") if k in table]
    if len(given) != 1:
        report(
            f"{where}: analysis = 'simulate' needs exactly one of torques or voltages "
            f"(one expression in t per wheel), got {' and '.join(given) or 'neither'}"
        )
        return {}
    key = given[0]
    raw = table[key]
    if not isinstance(raw, list) or not raw:
        report(
            f"{where}.{key} must be an array of expressions in t, one per wheel, got {_show(raw)}"
        )
        return {}
    if robot is not None and len(raw) != robot.n_wheels:
        report(
            f"{where}.{key} has {len(raw)} expressions; robot {robot.name!r} has "
            f"{robot.n_wheels} wheels"
        )
    texts = []
    for i, _ in enumerate(raw, start=1):
        text = _expression({f"{key}[{i}]": raw[i - 1]}, f"{key}[{i}]", where, report, required=True)
        texts.append(text)
    return {key: tuple(texts)} if all(t is not None for t in texts) else {}


def _grid_values(p: Mapping[str, Any], where: str, report) -> tuple[float | str, ...] | None:
    """The values of a grid parameter: ``values``, or start/stop/step, or start/stop/num."""
    import numpy as np

    ranged = [k for k in ("start", "stop", "step", "num") if k in p]
    if "values" in p:
        if ranged:
            report(f"{where}: give values or a range (start, stop, step or num), not both")
            return None
        return _value_list(p["values"], f"{where}.values", report)
    if not {"start", "stop"} <= set(ranged) or ("step" in p) == ("num" in p):
        report(
            f"{where}: a grid parameter needs values = [...], or start, stop and one of "
            f"step or num; got {', '.join(ranged) or 'none of them'}"
        )
        return None
    bad = [k for k in ("start", "stop", "step") if k in p and not _number(p[k])]
    for k in bad:
        report(f"{where}.{k} must be a finite number, got {_show(p[k])}")
    if bad:
        return None
    start, stop = float(p["start"]), float(p["stop"])
    if "num" in p:
        num = p["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            report(f"{where}.num must be an integer >= 1, got {_show(num)}")
            return None
        if num > MAX_RUNS:
            report(f"{where}.num must be <= {MAX_RUNS:,}, got {num}")
            return None
        return tuple(np.linspace(start, stop, num).tolist())
    step = float(p["step"])
    if not step > 0:
        report(f"{where}.step must be > 0, got {step}")
        return None
    if stop < start:
        report(f"{where}.stop ({stop}) must be >= start ({start})")
        return None
    count = (stop - start) / step
    if count > MAX_RUNS:
        report(f"{where}: the range has {count:.3g} values, more than {MAX_RUNS:,}")
        return None
    # start + k·step for k = 0, 1, …, stop included when within 1e-9 steps of the grid
    # (so 5, 10, …, 90 ends at 90 despite the round-off of the division).
    k_max = math.floor(count + 1e-9)
    return tuple(start + k * step for k in range(k_max + 1))


def _value_list(raw: Any, where: str, report) -> tuple[float | str, ...] | None:
    if not isinstance(raw, list) or not raw:
        report(f"{where} must be a non-empty array, got {_show(raw)}")
        return None
    if all(isinstance(v, str) for v in raw):
        return tuple(raw)
    bad = [i for i, v in enumerate(raw, start=1) if not _number(v)]
    if bad:
        report(
            f"{where}[{bad[0]}] must be a finite number (all values numbers, or all "
            f"strings), got {_show(raw[bad[0] - 1])}"
        )
        return None
    return tuple(float(v) for v in raw)


def _random_values(p: Mapping[str, Any], where: str, report) -> dict[str, Any] | None:
    dist = p.get("distribution")
    if dist not in DISTRIBUTIONS:
        report(
            f"{where}.distribution must be one of {', '.join(map(repr, DISTRIBUTIONS))} "
            f"for sampling = 'random', got {_show(dist) if 'distribution' in p else 'nothing'}"
        )
        return None
    keys = DISTRIBUTIONS[dist]
    extra = [
        k
        for k in ("values", "low", "high", "mean", "std", "start", "stop", "step", "num")
        if k in p and k not in keys
    ]
    for k in extra:
        report(
            f"{where}.{k} does not apply to distribution = {dist!r} (it takes {', '.join(keys)})"
        )
    missing = [k for k in keys if k not in p]
    for k in missing:
        report(f"{where}.{k} is missing (distribution = {dist!r} takes {', '.join(keys)})")
    if extra or missing:
        return None
    if dist == "choice":
        values = _value_list(p["values"], f"{where}.values", report)
        return None if values is None else {"distribution": dist, "values": values}
    bad = [k for k in keys if not _number(p[k])]
    for k in bad:
        report(f"{where}.{k} must be a finite number, got {_show(p[k])}")
    if bad:
        return None
    a, b = float(p[keys[0]]), float(p[keys[1]])
    if dist == "uniform" and not a < b:
        report(f"{where}: low ({a}) must be < high ({b})")
        return None
    if dist == "normal" and not b > 0:
        report(f"{where}.std must be > 0, got {b}")
        return None
    return {"distribution": dist, keys[0]: a, keys[1]: b}


def _parameters(data, sampling, robot, motors, scenarios, report) -> list[ParameterSpec]:
    raw = data.get("parameters")
    if "parameters" not in data:
        report("parameters is missing: give one [[parameters]] table per swept parameter")
        return []
    if not isinstance(raw, list) or not raw:
        report(f"parameters must be an array of tables ([[parameters]]), got {_show(raw)}")
        return []
    out: list[ParameterSpec] = []
    seen: dict[str, int] = {}
    for i, p in enumerate(raw, start=1):
        label = f"parameters[{i}]"
        if not isinstance(p, Mapping):
            report(f"{label} must be a table ([[parameters]]), got {_show(p)}")
            continue
        name = p.get("name")
        if isinstance(name, str) and name:
            label = f"parameters[{i}] ({name})"
        _unknown_keys(p, _PARAMETER_KEYS, f"{label}: unknown key", report)
        if not isinstance(name, str) or not name:
            report(
                f"{label}.name is missing or not a string (the parameter, e.g. 'roller_angle_deg')"
            )
            continue
        if robot is not None:
            problem = check_parameter_name(name, robot)
            if problem is not None:
                report(f"{label}: {problem}")
                continue
        canonical = canonical_name(name)
        if canonical in seen:
            report(f"{label}: the same parameter as parameters[{seen[canonical]}]")
            continue
        seen[canonical] = i
        if sampling == "random":
            fields = _random_values(p, label, report)
        elif sampling == "grid":
            if "distribution" in p:
                report(f"{label}.distribution applies to sampling = 'random' only")
            values = _grid_values(p, label, report)
            fields = None if values is None else {"values": values}
        else:
            continue
        if fields is None:
            continue
        if not _values_fit(canonical, fields, label, motors, scenarios, report):
            continue
        out.append(ParameterSpec(name=name, **fields))
    if robot is not None and motors and "motor" not in seen:
        report(
            "motors: the [motors.NAME] tables are used only by a 'motor' parameter; "
            "add one (name = 'motor', values = [...]) or remove them"
        )
    if len(scenarios) > 1 and "scenario" not in seen:
        report(
            "scenarios: with several [scenarios.NAME] a 'scenario' parameter must choose "
            "among them (name = 'scenario', values = [...])"
        )
    return out


def _values_fit(name: str, fields, label: str, motors, scenarios, report) -> bool:
    """Text values for ``motor`` and ``scenario`` (naming known ones), numbers elsewhere."""
    values = fields.get("values", ())
    text = name in ("motor", "scenario")
    if not values:
        if text:
            report(
                f"{label}: {name} takes values (names), not a {fields['distribution']} distribution"
            )
            return False
        return True
    if text != isinstance(values[0], str):
        kind = "names (strings)" if text else "numbers"
        report(f"{label}.values must be {kind}, got {_show(values[0])}")
        return False
    if text:
        known = tuple(motors) if name == "motor" else tuple(s.name for s in scenarios)
        table = "[motors.NAME]" if name == "motor" else "[scenarios.NAME]"
        for j, v in enumerate(values, start=1):
            if v not in known:
                report(
                    f"{label}.values[{j}]: no {table} called {v!r} (known: "
                    f"{', '.join(known) or 'none'})"
                )
                return False
    return True


def _objectives(data, scenarios, robot, motors, parameters, report) -> list[str]:
    raw = data.get("objectives")
    if "objectives" not in data:
        report('objectives is missing: e.g. objectives = ["electrical_energy_J"]')
        return []
    if not isinstance(raw, list) or not raw or not all(isinstance(o, str) for o in raw):
        report(f"objectives must be a non-empty array of names, got {_show(raw)}")
        return []
    from mecanum.studies.sweep import OBJECTIVES

    motor_swept = any(canonical_name(p.name) == "motor" for p in parameters)
    out = []
    for i, name in enumerate(raw, start=1):
        if name in out:
            report(f"objectives[{i}]: {name!r} is listed twice")
            continue
        problems = [check_objective(name, s) for s in scenarios]
        problems = [p for p in problems if p is not None]
        if problems:
            report(f"objectives[{i}]: {problems[0]}")
            continue
        if OBJECTIVES[name][2] and robot is not None and not motor_swept:
            missing = [w.name for k, w in enumerate(robot.wheels) if robot.motor_of(k) is None]
            if missing:
                report(
                    f"objectives[{i}]: {name} needs a motor for every wheel; robot "
                    f"{robot.name!r} has none for {', '.join(missing)} (add [motor])"
                )
                continue
        out.append(name)
    needs_body = any(s.analysis in ("allocate", "simulate") for s in scenarios)
    if robot is not None and needs_body and robot.body is None:
        report(
            f"robot: {robot.name!r} has no [body]; the analyses 'allocate' and 'simulate' "
            "need its mass_kg and inertia_kg_m2"
        )
    if robot is not None and any(s.voltages is not None for s in scenarios) and not motor_swept:
        missing = [w.name for k, w in enumerate(robot.wheels) if robot.motor_of(k) is None]
        if missing:
            report(
                f"robot: voltages act through the motors; {robot.name!r} has none for "
                f"{', '.join(missing)} (add [motor])"
            )
    return out


def _check_grid_values(spec: SweepSpec, source: str) -> None:
    """Each value alone applied to the base robot: one that makes an invalid robot is an error.

    Grid and choice values are checked one by one; a uniform distribution by the middle of
    its interval, a normal one by its mean (if the centre of a distribution is invalid, the
    spec is; single draws may still fail, in their rows).
    """
    problems = []
    for i, p in enumerate(spec.parameters, start=1):
        if canonical_name(p.name) == "scenario":
            continue
        if p.distribution == "uniform":
            checks = [("the middle of [low, high)", 0.5 * (p.low + p.high))]
        elif p.distribution == "normal":
            checks = [("the mean", p.mean)]
        else:
            checks = [(f"values[{j}]", v) for j, v in enumerate(p.values, start=1)]
        for where, value in checks:
            try:
                apply_parameter(spec, spec.robot, p.name, value)
            except ConfigError as exc:
                problems += [
                    f"{source}: parameters[{i}] ({p.name}): {where} = {value!r}: {line}"
                    for line in exc.problems
                ]
    if problems:
        raise ConfigError(problems=problems)


# -- the digest -------------------------------------------------------------------------------


def spec_to_dict(spec: SweepSpec) -> dict[str, Any]:
    """The spec as JSON-ready tables (robot and motors as the robot file writes them)."""
    import dataclasses

    return {
        "name": spec.name,
        "robot": robot_to_dict(spec.robot),
        "sampling": spec.sampling,
        "samples": spec.samples,
        "seed": spec.seed,
        "chunk_size": spec.effective_chunk_size,
        "n_runs": spec.n_runs,
        "objectives": list(spec.objectives),
        "parameters": [dataclasses.asdict(p) for p in spec.parameters],
        "scenarios": [dataclasses.asdict(s) for s in spec.scenarios],
        "motors": {name: _motor_dict(m) for name, m in spec.motors},
    }


def spec_digest(spec: SweepSpec) -> str:
    """SHA-256 (hex) of the spec's tables (its name aside) and the versions of mecanum and numpy.

    Everything that decides a run's numbers is in it: the resolved robot (not the name of
    its file), the parameters, scenarios, objectives, sampling, seed and chunk size.
    """
    import numpy

    from mecanum import __version__

    tables = spec_to_dict(spec)
    del tables["name"]  # a label: renaming a sweep keeps its finished chunks
    content = {"spec": tables, "mecanum": __version__, "numpy": numpy.__version__}
    text = json.dumps(content, sort_keys=True, allow_nan=False, ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def with_digest(spec: SweepSpec) -> SweepSpec:
    """``spec`` with its :func:`spec_digest` set."""
    import dataclasses

    return dataclasses.replace(spec, digest=spec_digest(spec))
