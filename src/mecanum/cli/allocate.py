"""The ``allocate`` command: wheel torques and motor voltages for a trajectory, within limits.

The trajectory x(t), y(t), ψ(t) fixes the force and moment the wheels must supply; the
library (:mod:`mecanum.allocation`, ``docs/theory/allocation.md``) splits it among the
wheels at least cost, within the motors' limits where it can and least-violating where
it cannot. This module checks the command line, builds the limits, calls the library and
writes the CSV, its sidecar and a short summary. An infeasible trajectory is a result,
not an error: exit 0 with the report.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_out,
    add_robot,
    add_times,
    at_most,
    base_sidecar,
    expression,
    fmt,
    friction,
    keep_result,
    load_robot,
    mass_properties,
    out_path,
    positive,
    times,
    too_many_rows,
    wheels_without_motor,
    write_csv,
)
from mecanum.errors import ComputationError, DomainError

__all__ = ["OBJECTIVES", "add_parser", "run_allocate"]

#: The objectives, as :data:`mecanum.allocation.OBJECTIVES` (not imported: start-up stays light).
OBJECTIVES = ("torque", "voltage", "power")
#: Violations listed on the terminal; the sidecar lists all of them.
_SHOWN_VIOLATIONS = 5
#: --scale-to-limits: rounds of re-scaling on the points the written grid samples.
_MAX_REFINEMENTS = 10
#: Savings smaller than this fraction are round-off (equal allocations), shown as 0.
_SAME = 1e-9
#: The limit flags: (ActuatorLimits field, flag, argparse dest, unit).
_LIMIT_FLAGS = (
    ("voltage", "--max-voltage", "max_voltage", "V"),
    ("current", "--max-current", "max_current", "A"),
    ("wheel_speed", "--max-wheel-speed", "max_wheel_speed", "rad/s"),
)


def add_parser(commands: Commands) -> None:
    """Add ``allocate``."""
    f = commands.add(
        "allocate",
        "wheel torques and motor voltages for a trajectory, within the motors' limits",
        "Give the pose x(t), y(t), psi(t) of the centre of mass as expressions in t; compute "
        "the wheel torques, motor voltages and currents that drive it at least cost "
        "(docs/theory/allocation.md (A4)-(A13)), check them against the motors' limits, and "
        "compare with other splits of the same forces.",
    )
    add_robot(f)
    f.one("--x", required=True, metavar="E", help="x(t) [m], an expression in t")
    f.one("--y", required=True, metavar="E", help="y(t) [m], an expression in t")
    f.one("--psi", default="0", metavar="E", help="psi(t) [rad], an expression in t; default 0")
    add_times(f)
    f.one(
        "--objective",
        default="torque",
        choices=OBJECTIVES,
        help="torque: min sum of M^2 (the thesis'; default); voltage: min sum of U^2; "
        "power: min electrical power sum of U*I",
    )
    f.one(
        "--max-voltage",
        metavar="V",
        help="|U| limit of every motor [V]; default each motor's nominal_voltage_V",
    )
    f.one(
        "--max-current",
        metavar="A",
        help="|I| limit of every motor [A]; default each motor's max_current_A (none if absent)",
    )
    f.one(
        "--max-wheel-speed",
        metavar="RAD_S",
        help="|wheel rate| limit [rad/s], checked, not allocated; default each motor's "
        "max_speed_rad_s / gear_ratio (none if absent)",
    )
    f.one(
        "--mu",
        metavar="MU",
        help="friction coefficient, > 0: keep every traction force within mu*N_i; default the "
        "robot file's friction_coefficient (none: no traction limit)",
    )
    f.switch("--no-limits", help="allocate without limits: the unbounded optimum")
    f.switch(
        "--scale-to-limits",
        help="slow the trajectory down by the smallest factor k that meets the limits and "
        "write that: k*(t_end - t_start) s at the same --dt",
    )
    f.switch(
        "--closed-loop",
        help="feed the allocated inputs back through the forward dynamics and report the "
        "tracking error",
    )
    add_out(f)
    f.parser.set_defaults(handler=run_allocate)


# -- checks ---------------------------------------------------------------------------------


def _limit_options(args: argparse.Namespace, robot, problems: list[str]):
    """(ActuatorLimits keywords, where each limit comes from), or None for --no-limits.

    A --max-* flag sets its limit for every wheel; without it the limit is the motors' own
    ("motor"), and a robot without motors has no voltage or current limit.
    """
    given = {key: getattr(args, dest) for key, _, dest, _ in _LIMIT_FLAGS}
    values = {
        key: positive(given[key], flag, problems, unit) for key, flag, _, unit in _LIMIT_FLAGS
    }
    if args.no_limits:
        clash = [flag for key, flag, _, _ in _LIMIT_FLAGS if given[key] is not None]
        clash += ["--mu"] if args.mu is not None else []
        clash += ["--scale-to-limits"] if args.scale_to_limits else []
        if clash:
            problems.append(f"--no-limits cannot be combined with {', '.join(clash)}")
        return None
    mu = friction(args, robot, problems)
    if robot is None:
        return None
    missing = wheels_without_motor(robot)
    options: dict[str, Any] = {}
    sources: dict[str, str | None] = {}
    for key, flag, _, _ in _LIMIT_FLAGS:
        through_motor = key != "wheel_speed"  # U and I limits need the motor's model
        if given[key] is not None:
            options[key], sources[key] = values[key], flag
            if through_motor and missing:
                problems.append(
                    f"{flag}: robot {robot.name!r} has no motor for wheel(s) "
                    f"{', '.join(missing)}: a {key} limit acts through the motor; add [motor] "
                    f"(or [wheels.motor]) to the robot file (docs/formats.md), or leave out {flag}"
                )
        elif through_motor and missing:
            options[key], sources[key] = None, None
        else:
            options[key], sources[key] = "motor", "motor"
    options["friction_coefficient"] = None if mu is None else mu[0]
    sources["friction_coefficient"] = None if mu is None else mu[1]
    return options, sources


def _check_robot(args: argparse.Namespace, robot, problems: list[str]) -> None:
    """What the objective needs of the robot: [body], and motors unless it is "torque"."""
    mass_properties(robot, problems, args.robot)
    missing = wheels_without_motor(robot)
    if args.objective != "torque" and missing:
        problems.append(
            f"--objective {args.objective}: robot {robot.name!r} has no motor for wheel(s) "
            f"{', '.join(missing)}: add [motor] (or [wheels.motor]) to the robot file "
            "(docs/formats.md), or use --objective torque"
        )


# -- the command ----------------------------------------------------------------------------


def run_allocate(args: argparse.Namespace) -> int:
    """``mecanum allocate``: torques, voltages and currents along a trajectory, checked."""
    problems: list[str] = []
    args.times = times(args, problems)
    out = out_path(args.out, "--out", problems, force=args.force)
    robot = load_robot(args.robot, problems)
    texts = {"--x": args.x, "--y": args.y, "--psi": args.psi}
    for flag, text in texts.items():
        expression(text, flag, problems)  # every bad expression reported, not just the first
    if robot is not None:
        _check_robot(args, robot, problems)
    limit_options = _limit_options(args, robot, problems)
    if problems:
        raise UsageError(problems=problems)

    from mecanum.allocation import ActuatorLimits, allocate, compare_allocations
    from mecanum.simulate import output_times
    from mecanum.trajectory import ExpressionTrajectory

    trajectory = ExpressionTrajectory.from_strings(args.x, args.y, args.psi, names=tuple(texts))
    limits = sources = None
    if limit_options is not None:
        keywords, sources = limit_options
        limits = ActuatorLimits(**keywords)
    t_start, t_end, dt = args.times
    t = output_times(t_start, t_end, dt)
    # Input problems of the trajectory (not twice differentiable) surface here, exit 2.
    result = allocate(robot, trajectory, t, objective=args.objective, limits=limits)
    scaling = None
    if args.scale_to_limits:
        scaling, result = _scale_to_limits(robot, trajectory, result, dt, limits, args.objective)
    comparison = compare_allocations(robot, result.trajectory, result.t)
    loop = None
    if args.closed_loop:
        from mecanum.allocation import closed_loop

        loop = closed_loop(robot, result)

    columns = result.columns()
    if result.feasibility is not None:
        columns["feasible"] = result.feasibility.feasible
    saving = _saving(result, comparison)
    sidecar = {
        **base_sidecar(args, robot),
        "trajectory": {"x": args.x, "y": args.y, "psi": args.psi},
        "t_start_s": float(result.t[0]),
        "t_end_s": float(result.t[-1]),
        "dt_s": dt,
        "objective": args.objective,
        "limits": _limits_entry(result, sources),
        "feasibility": _feasibility_entry(result.feasibility),
        "time_scaling": scaling,
        "checks": result.checks,
        "peaks": _peaks_entry(result),
        "energy": _energy_entry(result, saving),
        "comparison": _comparison_entry(comparison),
        "closed_loop": _closed_loop_entry(loop),
    }
    write_csv(out, columns, sidecar)
    keep_result(args, result)
    for line in _summary(result, scaling, saving, loop):
        print(line)
    print(f"wrote {out} ({result.t.size} rows, {len(columns)} columns)")
    return EXIT_OK


def _scale_to_limits(robot, trajectory, as_given, dt: float, limits, objective: str):
    """(the sidecar's ``time_scaling`` entry, the allocation of the slowed trajectory).

    :func:`~mecanum.allocation.time_scaling` finds the smallest k at which the path points
    it is given are feasible; the file is written at the same ``dt`` over k times the
    duration, so it samples the path between those points too. Where one of them exceeds
    a limit, k is found again with them included, until every written sample meets the
    limits (one to a few rounds in practice; at most ten).
    """
    import numpy as np

    from mecanum.allocation import TimeScaledTrajectory, allocate, time_scaling
    from mecanum.simulate import MAX_OUTPUT_ROWS, output_times

    t = as_given.t
    t_start, t_end = float(t[0]), float(t[-1])
    points, refinements = t, 0
    while True:
        try:
            scaled = time_scaling(robot, trajectory, points, limits=limits, objective=objective)
        except DomainError as exc:  # the trajectory itself was allocated at t already
            raise ComputationError(f"--scale-to-limits: {exc}") from exc
        k = scaled.k
        if too_many_rows(k * (t_end - t_start) / dt):
            raise UsageError(
                f"--scale-to-limits: the trajectory slowed down by k = {k:.6g} lasts "
                f"{fmt(k * (t_end - t_start))} s, more than {MAX_OUTPUT_ROWS:,} rows at "
                f"--dt {fmt(dt)}; choose a larger --dt"
            )
        if k == 1.0:
            result = as_given
        else:
            grid = output_times(k * t_start, k * t_end, dt)
            traj = TimeScaledTrajectory(trajectory, k)
            result = allocate(robot, traj, grid, objective=objective, limits=limits)
        if result.feasibility.ok:
            break
        if refinements == _MAX_REFINEMENTS:
            rep = result.feasibility
            worst = int(np.argmax(rep.relative_excess))
            raise ComputationError(
                f"--scale-to-limits: slowed down by k = {k:.6g}, the samples at --dt still "
                f"exceed a limit by {100 * rep.relative_excess[worst]:.3g} % at "
                f"t = {fmt(result.t[worst])} s after {refinements} refinements of k"
            )
        refinements += 1
        points = np.union1d(points, result.t / k)  # the path points the file samples
    before = as_given.feasibility
    entry = {
        "k": k,
        "duration_s": k * (t_end - t_start),
        "t_start_s": float(result.t[0]),
        "t_end_s": float(result.t[-1]),
        "original_t_start_s": t_start,
        "original_t_end_s": t_end,
        "monotone_from": scaled.monotone_from,
        "refinements": refinements,
        "as_given": {
            "ok": before.ok,
            "infeasible_samples": int(np.count_nonzero(~before.feasible)),
            "samples": int(t.size),
            "max_relative_excess": float(np.max(before.relative_excess)),
        },
    }
    return entry, result


# -- sidecar entries ------------------------------------------------------------------------


def _finite(values) -> list[float | None]:
    """Floats, None where infinite (no limit): JSON has no inf."""
    return [float(v) if math.isfinite(v) else None for v in values]


def _limits_entry(result, sources) -> dict[str, Any] | None:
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


def _feasibility_entry(report) -> dict[str, Any] | None:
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


def _peaks_entry(result) -> list[dict[str, Any]]:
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


def _saving(result, comparison) -> dict[str, Any]:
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
    if abs(saved) <= _SAME * scale:
        saved = 0.0
    fraction = None if abs(that) <= _SAME * scale else saved / abs(that)
    return {
        "measure": measure,
        "unit": unit,
        "this": this,
        "proportional": that,
        "saved": saved,
        "fraction": fraction,
    }


def _energy_entry(result, saving) -> dict[str, Any]:
    def last(a):
        return None if a is None else float(a[-1])

    return {
        "electrical_J": last(result.electrical_energy),
        "copper_J": last(result.copper_energy),
        "input_work_J": last(result.input_work),
        "torque_cost_N2m2s": result.torque_cost,
        "saving_vs_proportional": saving,
    }


def _comparison_entry(comparison) -> dict[str, Any]:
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


def _closed_loop_entry(loop) -> dict[str, Any] | None:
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


# -- the terminal ---------------------------------------------------------------------------


def _peak(symbol: str, values, unit: str) -> str:
    """``|U| 6.86 V (wheel 1)``: the largest magnitude over time and wheels."""
    import numpy as np

    row, wheel = divmod(int(np.argmax(np.abs(values))), values.shape[1])
    return f"{symbol} {fmt(abs(values[row, wheel]))} {unit} (wheel {wheel + 1})"


def _summary(result, scaling, saving, loop) -> list[str]:
    """The lines printed before ``wrote ...``."""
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
    lines.append(f"{result.objective} objective: peak " + ", ".join(peaks) + energy)
    if result.feasibility is None:
        lines.append("no limits checked (--no-limits)")
    else:
        head, *violations = result.feasibility.describe().splitlines()
        lines.append(head)
        lines += at_most(violations, _SHOWN_VIOLATIONS)
    what = "electrical energy" if saving["measure"] == "electrical_energy_J" else "Σ∫M² dt"
    unit = saving["unit"]
    if saving["saved"] == 0.0:
        verdict = "the same (the proportional split is the minimum-norm one)"
    else:
        verdict = f"saving {fmt(saving['saved'])} {unit}"
        if saving["fraction"] is not None:
            verdict += f" ({100 * saving['fraction']:.3g} %)"
    lines.append(
        f"against the proportional split ({what} {fmt(saving['proportional'])} {unit}): {verdict}"
    )
    if loop is not None:
        lines.append(f"closed loop, {loop.describe()}")
    return lines
