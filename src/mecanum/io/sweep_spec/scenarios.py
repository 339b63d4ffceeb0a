"""The scenarios of a sweep file: ``[scenario]`` or ``[scenarios.NAME]`` tables to ScenarioSpecs.

A scenario's keys depend on its analysis (``allocate``, ``inverse``: the trajectory ``x``,
``y``, ``psi``; ``simulate``: ``torques`` or ``voltages``, the initial state and an optional
target); every problem is reported naming the table and the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mecanum.errors import InputError
from mecanum.geometry import RobotSpec
from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys
from mecanum.io.sweep_spec.problems import _number
from mecanum.simulate import DEFAULT_RTOL, MAX_OUTPUT_ROWS
from mecanum.studies.sweep import ANALYSES, ScenarioSpec

__all__: list[str] = []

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
