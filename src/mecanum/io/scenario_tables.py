"""The ``[analysis]``, ``[inputs]`` and ``[outputs]`` tables of a scenario file, checked.

Each reader reports every problem through ``report`` (one line each, naming the table
and the key) and returns the spec of its table (:mod:`mecanum.io.scenario_spec`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mecanum.errors import InputError
from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys
from mecanum.io.scenario_spec import (
    _ANALYSIS_KEYS,
    _INPUT_KEYS,
    _LIMITS,
    _METHODS,
    _NAME,
    _OBJECTIVES,
    _OUTPUT_KEYS,
    _PATH,
    _RATES,
    _TORQUES,
    _VOLTAGES,
    FIGURES,
    KINDS,
    AnalysisSpec,
    InputsSpec,
    OutputsSpec,
)


def _number(table: Mapping[str, Any], key: str, report, where: str) -> float | None:
    """``table[key]`` as a finite float, or None (missing, or a problem reported)."""
    if key not in table:
        return None
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        report(f"{where} {key} must be a number, got {_show(value)}")
        return None
    if not math.isfinite(value):
        report(f"{where} {key} must be finite, got {value!r}")
        return None
    return float(value)


def _flag(table: Mapping[str, Any], key: str, report, where: str) -> bool | None:
    if key not in table:
        return None
    value = table[key]
    if not isinstance(value, bool):
        report(f"{where} {key} must be true or false, got {_show(value)}")
        return None
    return value


def _choice(table: Mapping[str, Any], key: str, choices, report, where: str) -> str | None:
    if key not in table:
        return None
    value = table[key]
    if value not in choices or not isinstance(value, str):
        report(f"{where} {key} must be one of {', '.join(choices)}, got {_show(value)}")
        return None
    return value


def _integers(table: Mapping[str, Any], key: str, report, where: str) -> tuple[int, ...] | None:
    if key not in table:
        return None
    value = table[key]
    if (
        not isinstance(value, list)
        or not value
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        report(f"{where} {key} must be a non-empty array of wheel numbers (1, 2, ...), got "
               f"{_show(value) if not isinstance(value, list) else value!r}")  # fmt: skip
        return None
    return tuple(value)


def _analysis(table: Mapping[str, Any], report) -> AnalysisSpec | None:
    where = "[analysis]"
    kind = table.get("kind")
    if "kind" not in table:
        report(f"{where} kind is missing (one of {', '.join(KINDS)})")
        return None
    if kind not in KINDS or not isinstance(kind, str):
        report(f"{where} kind must be one of {', '.join(KINDS)}, got {_show(kind)}")
        return None
    known = _ANALYSIS_KEYS[kind]
    _unknown_keys(
        {k: v for k, v in table.items() if k != "kind"}, known, f"{where} unknown key", report
    )
    values: dict[str, Any] = {}
    for key in known:
        if key not in table:
            continue
        if key == "method":
            value = _choice(table, key, _METHODS, report, where)
        elif key == "objective":
            value = _choice(table, key, _OBJECTIVES, report, where)
        elif key in ("limits", "scale_to_limits", "closed_loop", "stop_at_singular"):
            value = _flag(table, key, report, where)
        elif key == "known":
            value = _integers(table, key, report, where)
        elif key == "scenario":
            value = table[key]
            if isinstance(value, bool) or not isinstance(value, int) or value not in (1, 2, 3, 4):
                report(f"{where} scenario must be 1, 2, 3 or 4, got {_show(value)}")
                value = None
        elif key == "deltas_deg":
            value = _deltas(table, report, where)
        else:
            value = _number(table, key, report, where)
        if value is not None:
            values[key] = value
    if kind != "roller-study":
        _check_times(table, values, report, where)
    if kind == "trailer" and "known" not in table:
        report(
            f"{where} known is missing (the 1-based known wheels, robot 1..n and trailer n+1, "
            "n+2: as many as the scenario has degrees of freedom)"
        )
    _check_ranges(values, report, where)
    order = [k for k in table if k in values]
    return AnalysisSpec(kind=kind, settings=tuple((k, values[k]) for k in order))


def _deltas(table: Mapping[str, Any], report, where: str) -> tuple[float, ...] | None:
    value = table["deltas_deg"]
    if (
        not isinstance(value, list)
        or not value
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        report(f"{where} deltas_deg must be a non-empty array of roller angles [deg], got "
               f"{_show(value) if not isinstance(value, list) else value!r}")  # fmt: skip
        return None
    if not all(math.isfinite(v) for v in value):
        report(f"{where} deltas_deg must be finite, got {value!r}")
        return None
    return tuple(float(v) for v in value)


def _check_times(table: Mapping[str, Any], values: dict[str, Any], report, where: str) -> None:
    for key, meaning in (("t_end_s", "the end time [s]"), ("dt_s", "the output interval [s]")):
        if key not in table:
            report(f"{where} {key} is missing ({meaning})")
    dt = values.get("dt_s")
    if dt is not None and not dt > 0:
        report(f"{where} dt_s must be > 0, got {table['dt_s']!r}")
    t_start = values.get("t_start_s", 0.0)
    t_end = values.get("t_end_s")
    if t_end is not None and "t_start_s" in table and "t_start_s" not in values:
        return  # t_start_s itself is bad: reported
    if t_end is not None and not t_end > t_start:
        start = table.get("t_start_s", 0)
        report(f"{where} t_end_s must be > t_start_s ({start!r}), got {table['t_end_s']!r}")
    method = values.get("method", "adaptive")
    if "step_s" in values and method != "rk4":
        report(f'{where} step_s is for method = "rk4" only (the adaptive method chooses its steps)')
    if method == "rk4" and "method" in values and "step_s" not in table:
        report(f'{where} method = "rk4" needs step_s (the fixed integration step [s])')
    if "rtol" in values and method == "rk4":
        report(f'{where} rtol is for method = "adaptive" only')


def _check_ranges(values: dict[str, Any], report, where: str) -> None:
    positive = ("step_s", "mu", *_LIMITS)
    for key in positive:
        if key in values and not values[key] > 0:
            report(f"{where} {key} must be > 0, got {values[key]!r}")
            del values[key]
    if "rtol" in values and not 2.2e-14 <= values["rtol"] < 1:
        report(f"{where} rtol must be in [2.2e-14, 1), got {values['rtol']!r}")
    friction = values.get("bearing_friction_N_m_s_rad")
    if friction is not None and not friction >= 0:
        report(f"{where} bearing_friction_N_m_s_rad must be >= 0, got {friction!r}")
    if values.get("limits") is False:
        clash = [k for k in (*_LIMITS, "mu") if k in values]
        clash += ["scale_to_limits"] if values.get("scale_to_limits") else []
        if clash:
            report(f"{where} limits = false cannot be combined with {', '.join(clash)}")


# -- [inputs] and [outputs] ------------------------------------------------------------------


def _expression(value: Any, key: str, report) -> str | None:
    """An expression in t: a string (or a plain number), checked by the safe parser."""
    from mecanum.expressions import parse_expression

    if isinstance(value, bool) or not isinstance(value, str | int | float):
        report(f"[inputs] {key} must be an expression in t (a string such as \"0.5*t\") or a "
               f"number, got {_show(value)}")  # fmt: skip
        return None
    text = value if isinstance(value, str) else repr(float(value))
    try:
        parse_expression(text, name=f"[inputs] {key}")
    except InputError as exc:
        report(str(exc))
        return None
    return text


def _expressions(table: Mapping[str, Any], key: str, report) -> tuple[str, ...] | None:
    value = table[key]
    if not isinstance(value, list) or not value:
        report(f"[inputs] {key} must be a non-empty array of expressions in t, one per wheel, "
               f"got {_show(value)}")  # fmt: skip
        return None
    texts = [_expression(v, f"{key}[{i}]", report) for i, v in enumerate(value, 1)]
    return None if any(t is None for t in texts) else tuple(texts)


_DRIVES = {
    "simulate": "give exactly one of torques_Nm, voltages_V (one expression per wheel)",
    "towing": "give exactly one of torques_Nm, voltages_V (one expression per robot wheel) "
    "or the robot's motion x_m, y_m (and psi_rad)",
}


def _inputs(table: Mapping[str, Any], kind: str | None, report) -> InputsSpec:
    if kind is None:
        return InputsSpec()
    known = _INPUT_KEYS[kind]
    if not known and table:
        report(f"[inputs] analysis {kind!r} takes no inputs; got {', '.join(table)}")
        return InputsSpec()
    _unknown_keys(table, known, "[inputs] unknown key", report)
    found: dict[str, Any] = {}
    for key in (_RATES, _TORQUES, _VOLTAGES):
        if key in known and key in table:
            found[key] = _expressions(table, key, report)
    for key in _PATH:
        if key in known and key in table:
            found[key] = _expression(table[key], key, report)
    if kind in ("forward", "trailer") and _RATES not in table:
        report(f"[inputs] {_RATES} is missing (the known wheels' rates [rad/s], expressions in t)")
    if kind in ("inverse", "allocate"):
        for key, what in (("x_m", "x(t) [m]"), ("y_m", "y(t) [m]")):
            if key not in table:
                report(f"[inputs] {key} is missing (the trajectory's {what}, an expression in t)")
    if kind in _DRIVES:
        drives = [k for k in (_TORQUES, _VOLTAGES) if k in table]
        path = [k for k in _PATH if k in table]
        if path and kind == "towing":
            drives.append("x_m/y_m")
            if "x_m" not in table or "y_m" not in table:
                report(
                    "[inputs] the robot's motion needs both x_m and y_m (and optionally psi_rad)"
                )
        if len(drives) != 1:
            report(f"[inputs] {_DRIVES[kind]}" + (f"; got {', '.join(drives)}" if drives else ""))
    return InputsSpec(
        wheel_rates=found.get(_RATES),
        torques=found.get(_TORQUES),
        voltages=found.get(_VOLTAGES),
        x=found.get("x_m"),
        y=found.get("y_m"),
        psi=found.get("psi_rad"),
    )


def _outputs(table: Mapping[str, Any], kind: str | None, name: str, report) -> OutputsSpec:
    _unknown_keys(table, _OUTPUT_KEYS, "[outputs] unknown key", report)
    csv = table.get("csv", f"{name}.csv")
    if (
        not isinstance(csv, str)
        or not csv.endswith(".csv")
        or Path(csv).name != csv
        or not _NAME.match(csv)
    ):
        report(
            f"[outputs] csv must be a file name ending in .csv, without a directory (the "
            f"files go to mecanum run --out DIR), got {_show(csv)}"
        )
        csv = f"{name}.csv"
    report_html = _flag(table, "report", report, "[outputs]") or False
    figures: tuple[str, ...] = ()
    if "figures" in table:
        value = table["figures"]
        allowed = FIGURES.get(kind, ()) if kind else ()
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            report(f"[outputs] figures must be an array of figure names, got {_show(value)}")
        elif kind is not None:
            for v in value:
                if v not in allowed:
                    report(
                        f"[outputs] figures: {v!r} is not a figure of analysis {kind!r} "
                        f"(figures: {', '.join(allowed)})"
                    )
            repeated = sorted({v for v in value if value.count(v) > 1})
            if repeated:
                report(f"[outputs] figures: {', '.join(repeated)} given more than once")
            figures = tuple(v for v in value if v in allowed and v not in repeated)
    return OutputsSpec(csv=csv, report=report_html, figures=figures)
