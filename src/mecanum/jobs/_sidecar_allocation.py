"""The allocation job's sidecar entries and summary lines, from the library's results."""

from __future__ import annotations

import math
from typing import Any

from mecanum.jobs.summary import at_most, fmt

__all__ = [
    "closed_loop_entry",
    "comparison_entry",
    "energy_entry",
    "feasibility_entry",
    "limits_entry",
    "peaks_entry",
    "saving",
    "summary_lines",
]

#: Violations listed in the summary; the sidecar lists all of them.
SHOWN_VIOLATIONS = 5
#: Savings smaller than this fraction are round-off (equal allocations), shown as 0.
SAME = 1e-9


def _finite(values) -> list[float | None]:
    """Floats, None where infinite (no limit): JSON has no inf."""
    return [float(v) if math.isfinite(v) else None for v in values]


def limits_entry(result, sources) -> dict[str, Any] | None:
    """The sidecar's ``limits``: per-wheel limits, where each came from, in words."""
    lim = result.model.limits
    if lim is None:
        return None
    return {
        "voltage_V": _finite(lim.voltage),
        "current_A": _finite(lim.current),
        "wheel_speed_rad_s": _finite(lim.wheel_speed),
        "friction_coefficient": lim.friction_coefficient,
        "normal_loads_N": None if lim.normal_loads is None else _finite(lim.normal_loads),
        "sources": sources,
        "description": lim.describe(),
    }


def feasibility_entry(report) -> dict[str, Any] | None:
    """The sidecar's ``feasibility``: the verdict and every violation."""
    if report is None:
        return None
    import numpy as np

    return {
        "ok": report.ok,
        "samples": int(report.t.size),
        "infeasible_samples": int(np.count_nonzero(~report.feasible)),
        "max_relative_excess": float(np.max(report.relative_excess)),
        "description": report.describe(),
        "violations": [
            {
                "wheel": v.wheel,
                "wheel_name": v.wheel_name,
                "limit": v.limit,
                "t_start_s": v.t_start,
                "t_end_s": v.t_end,
                "peak_time_s": v.peak_time,
                "peak_value": v.peak_value,
                "limit_value": v.limit_value,
                "peak_excess": v.excess,
                "unit": v.unit,
                "percent": v.excess_percent,
            }
            for v in report.violations
        ],
    }


def peaks_entry(result) -> list[dict[str, Any]]:
    """The sidecar's ``peaks``: per wheel, the largest torque, voltage, current, speed."""
    import numpy as np

    speed = np.max(np.abs(result.wheel_rates), axis=0)
    volts, amps = result.peak_voltage, result.peak_current
    return [
        {
            "wheel": i + 1,
            "name": wheel.name,
            "torque_Nm": float(result.peak_torque[i]),
            "voltage_V": None if volts is None else float(volts[i]),
            "current_A": None if amps is None else float(amps[i]),
            "wheel_speed_rad_s": float(speed[i]),
        }
        for i, wheel in enumerate(result.robot.wheels)
    ]


def saving(result, comparison) -> dict[str, Any]:
    """This allocation against the proportional split: electrical energy, else Σ∫M² dt.

    ``saved`` is in the measure's unit, ``fraction`` of the proportional split's (None when
    that is round-off). Differences below 1e-9 of the motion's energy scale are round-off
    (two ways to compute the same allocation) and count as 0. The scale is the larger of
    the values compared and the peak kinetic energy; for Σ∫M² dt, (T/φ)² times the duration,
    T/φ the torque that would deliver the peak kinetic energy over the wheels' travel.
    """
    import numpy as np

    prop = comparison["proportional"]
    ke = float(np.max(np.abs(result.kinetic_energy)))
    if result.electrical_energy is not None and prop.electrical_energy is not None:
        measure, unit = "electrical_energy_J", "J"
        this, that = float(result.electrical_energy[-1]), prop.electrical_energy
        scale = max(abs(this), abs(that), ke)
    else:
        measure, unit = "torque_cost_N2m2s", "N²·m²·s"
        this, that = result.torque_cost, prop.torque_cost
        travel = float(np.max(np.abs(result.wheel_angles)))
        torque = ke / travel if travel > 0 else 0.0
        scale = max(this, that, torque**2 * float(result.t[-1] - result.t[0]))
    saved = that - this
    if abs(saved) <= SAME * scale:
        saved = 0.0
    fraction = None if abs(that) <= SAME * scale else saved / abs(that)
    # A split that breaks the limits is no alternative: a limit-respecting allocation may
    # cost more than it (a negative saving), and the line must say why.
    report = result.feasibility_of(prop.torques)
    return {
        "measure": measure,
        "unit": unit,
        "this": this,
        "proportional": that,
        "saved": saved,
        "fraction": fraction,
        "proportional_within_limits": None if report is None else report.ok,
        "proportional_infeasible_samples": None
        if report is None
        else int(np.count_nonzero(~report.feasible)),
    }


def energy_entry(result, saved) -> dict[str, Any]:
    """The sidecar's ``energy``: electrical, copper, input work, Σ∫M² dt, the saving."""

    def last(a):
        return None if a is None else float(a[-1])

    return {
        "electrical_J": last(result.electrical_energy),
        "electrical_without_regeneration_J": result.electrical_energy_without_regeneration,
        "copper_J": last(result.copper_energy),
        "input_work_J": last(result.input_work),
        "torque_cost_N2m2s": result.torque_cost,
        "saving_vs_proportional": saved,  # None when the job made no comparison
    }


def comparison_entry(comparison) -> dict[str, Any]:
    """The sidecar's ``comparison``: the other splits of the same forces."""
    return {
        r.name: {
            "description": r.description,
            "torque_cost_N2m2s": r.torque_cost,
            "copper_energy_J": r.copper_energy,
            "electrical_energy_J": r.electrical_energy,
            "peak_torque_Nm": r.peak_torque,
            "peak_current_A": r.peak_current,
        }
        for r in comparison.rows
    }


def closed_loop_entry(loop) -> dict[str, Any] | None:
    """The sidecar's ``closed_loop``: the tracking error of the allocated inputs."""
    if loop is None:
        return None
    rel = loop.relative_position_error
    return {
        "drive": loop.drive,
        "max_position_error_m": loop.max_position_error,
        "path_length_m": loop.path_length,
        "relative_position_error": rel if math.isfinite(rel) else None,
        "max_heading_error_rad": loop.max_heading_error,
        "solver": loop.run.solver,
        "description": loop.describe(),
    }


def _saving_line(saved) -> str:
    """``against the proportional split (...): saving ...``, the comparison in a line."""
    what = "electrical energy" if saved["measure"] == "electrical_energy_J" else "Σ∫M² dt"
    unit = saved["unit"]
    if saved["saved"] == 0.0:
        verdict = "the same (the proportional split is the minimum-norm one)"
    else:
        verdict = f"saving {fmt(saved['saved'])} {unit}"
        if saved["fraction"] is not None:
            verdict += f" ({100 * saved['fraction']:.3g} %)"
    line = f"against the proportional split ({what} {fmt(saved['proportional'])} {unit}): {verdict}"
    if saved.get("proportional_within_limits") is False and saved["saved"] != 0.0:
        line += (
            f"; the proportional split breaks the limits at "
            f"{saved['proportional_infeasible_samples']} sample(s), so it is no alternative"
            + (" (meeting them costs more)" if saved["saved"] < 0 else "")
        )
    return line


def _peak(symbol: str, values, unit: str) -> str:
    """``|U| 6.86 V (wheel 1)``: the largest magnitude over time and wheels."""
    import numpy as np

    row, wheel = divmod(int(np.argmax(np.abs(values))), values.shape[1])
    return f"{symbol} {fmt(abs(values[row, wheel]))} {unit} (wheel {wheel + 1})"


def summary_lines(result, scaling, saved, loop) -> list[str]:
    """The lines of the result: slow-down, peaks, feasibility, saving, closed loop."""
    lines = []
    if scaling is not None:
        if scaling["k"] == 1.0:
            lines.append("feasible as given: no slow-down needed (k = 1)")
        else:
            before = scaling["as_given"]
            lines.append(
                f"slowed down by k = {scaling['k']:.6g} to meet the limits: "
                f"{fmt(scaling['original_t_end_s'] - scaling['original_t_start_s'])} s become "
                f"{fmt(scaling['duration_s'])} s (as given: infeasible at "
                f"{before['infeasible_samples']} of {before['samples']} samples)"
            )
    peaks = [_peak("|M|", result.torques, "N·m")]
    if result.voltages is not None:
        peaks += [_peak("|U|", result.voltages, "V"), _peak("|I|", result.currents, "A")]
    energy = ""
    if result.electrical_energy is not None:
        energy = f"; electrical energy {fmt(result.electrical_energy[-1])} J"
        without = result.electrical_energy_without_regeneration
        if abs(without - result.electrical_energy[-1]) > SAME * max(abs(without), 1e-300):
            energy += (
                f" (braking energy returned to the supply without loss; "
                f"{fmt(without)} J without regeneration)"
            )
    lines.append(f"{result.objective} objective: peak " + ", ".join(peaks) + energy)
    if result.feasibility is None:
        # The command's own words: a scenario's summary repeats the command's lines.
        lines.append("no limits checked (--no-limits)")
    else:
        head, *violations = result.feasibility.describe().splitlines()
        lines.append(head)
        lines += at_most(violations, SHOWN_VIOLATIONS)
    if saved is not None:
        lines.append(_saving_line(saved))
    if loop is not None:
        lines.append(f"closed loop, {loop.describe()}")
    return lines
