"""Reading a sweep file: the whole file, its robot, motors and objectives, into a SweepSpec.

The parts with many keys have modules of their own: the scenarios
(:mod:`~mecanum.io.sweep_spec.scenarios`) and the parameters
(:mod:`~mecanum.io.sweep_spec.parameters`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec, preset_names
from mecanum.io._toml import read_text_file, read_toml
from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys
from mecanum.io.robot_file import _motor as _parse_motor
from mecanum.io.robot_file import load_robot, robot_from_dict
from mecanum.io.sweep_spec.digest import with_digest
from mecanum.io.sweep_spec.parameters import MAX_RUNS, _parameters
from mecanum.io.sweep_spec.problems import _Report
from mecanum.io.sweep_spec.scenarios import _scenarios
from mecanum.studies.sweep import (
    OBJECTIVES,
    SweepSpec,
    apply_parameter,
    canonical_name,
    check_objective,
)

__all__ = ["SCHEMA_VERSION", "load_sweep_spec", "parse_sweep_toml"]

#: The sweep-file schema this module reads.
SCHEMA_VERSION = 1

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


def _string(data: Mapping[str, Any], key: str, report, *, default: str) -> str:
    value = data.get(key, default)
    if not isinstance(value, str):
        report(f"{key} must be a string, got {_show(value)}")
        return default
    return value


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


def _objectives(data, scenarios, robot, motors, parameters, report) -> list[str]:
    raw = data.get("objectives")
    if "objectives" not in data:
        report('objectives is missing: e.g. objectives = ["electrical_energy_J"]')
        return []
    if not isinstance(raw, list) or not raw or not all(isinstance(o, str) for o in raw):
        report(f"objectives must be a non-empty array of names, got {_show(raw)}")
        return []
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
