"""The parameters of a sweep file: ``[[parameters]]`` tables to ParameterSpecs.

A grid parameter gives ``values = [...]``, or ``start``, ``stop`` and one of ``step`` or
``num``; a random one a ``distribution`` and its keys
(:data:`~mecanum.studies.sweep.DISTRIBUTIONS`).
``motor`` and ``scenario`` take names of the file's ``[motors.NAME]`` and
``[scenarios.NAME]`` tables; every other parameter takes numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys
from mecanum.io.sweep_spec.problems import _number
from mecanum.studies.sweep import (
    DISTRIBUTIONS,
    ParameterSpec,
    canonical_name,
    check_parameter_name,
)

__all__: list[str] = []

#: The most runs one sweep may have (a typo in a range should not ask for 10¹² runs).
MAX_RUNS = 10_000_000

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
