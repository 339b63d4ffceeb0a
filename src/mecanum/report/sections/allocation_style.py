"""How the §2.5 sections of the demo write their sidecars, CSV columns, numbers and legends.

Shared by :mod:`~mecanum.report.sections.allocation`,
:mod:`~mecanum.report.sections.allocation_energy` and
:mod:`~mecanum.report.sections.feasibility`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.io.results import robot_to_dict
from mecanum.report.html import ReportTable
from mecanum.report.sections.piece import COMMAND, GENERATOR, _g


def _allocation_sidecar(robot: RobotSpec, figure: str, inputs: dict, **extra) -> dict:
    side = {
        "command": COMMAND,
        "generator": GENERATOR,
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "solver": "mecanum.allocation (docs/theory/allocation.md (A1)-(A18))",
    }
    side.update(extra)
    return side


def _columns(result, prefix: str, keys: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """``result.columns()`` without t_s, names prefixed; only names starting with ``keys``."""
    out = {}
    for name, values in result.columns().items():
        if name == "t_s" or (keys is not None and not name.startswith(tuple(keys))):
            continue
        out[f"{prefix}{name}"] = values
    return out


def _per_wheel(values: np.ndarray, digits: int = 5, scale: float = 1.0) -> str:
    return "(" + ", ".join(_g(v * scale + 0.0, digits) for v in values) + ")"


def _legend_on_top(ax, *, room: float = 0.4, ncol: int = 3) -> None:
    """Raise the top of ``ax`` by ``room`` of its height and put the legend there."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + room * (hi - lo))
    ax.legend(loc="upper center", fontsize="x-small", ncol=ncol)


def _sci_torques(ax) -> None:
    """Torque axes of the small thesis robot: mN·m-sized ticks with a shared exponent."""
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2), useMathText=True)


def _slug_name(name: str) -> str:
    return name.replace("-", "_")


def _worst_violation(report) -> str:
    """The largest excess of a feasibility report in words, naming every wheel that reaches it."""
    top = max(v.excess_percent for v in report.violations)
    worst = [v for v in report.violations if v.excess_percent >= top * (1 - 1e-9)]
    v0 = worst[0]
    unit, quantity = v0.unit, {"voltage": "|U|", "current": "|I|"}.get(v0.limit, v0.limit)
    where = {}
    for v in worst:
        where.setdefault(round(v.peak_time, 9), []).append(v.wheel)
    places = " and ".join(
        ("on wheels " + ", ".join(map(str, sorted(ws))) if len(ws) > 1 else f"on wheel {ws[0]}")
        + f" at t = {_g(tp, 4)} s"
        for tp, ws in where.items()
    )
    return (
        f"{quantity} = {_g(v0.peak_value, 5)} {unit}, {_g(v0.excess, 5)} {unit} "
        f"({_g(v0.excess_percent, 4)} %) over the {_g(v0.limit_value, 4)} {unit} limit, {places}"
    )


def _violations_table(report, caption: str) -> ReportTable:
    rows = [
        [
            f"{v.wheel} ({v.wheel_name})",
            v.limit,
            f"{_g(v.t_start, 4)}–{_g(v.t_end, 4)}",
            _g(v.peak_time, 4),
            _g(v.peak_value, 5),
            _g(v.limit_value, 4),
            _g(v.excess, 5),
            _g(v.excess_percent, 4),
        ]
        for v in sorted(report.violations, key=lambda v: (v.t_start, v.wheel))
    ]
    return ReportTable(
        [
            "wheel",
            "limit",
            "over t [s]",
            "peak at t [s]",
            "peak |U| [V]",
            "limit [V]",
            "excess [V]",
            "excess [%]",
        ],
        rows,
        caption=caption,
    )
