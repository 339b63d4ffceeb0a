"""``mecanum report``: one interactive HTML page of any result CSVs the commands wrote.

:func:`build_results_report` reads each CSV (``docs/formats.md``) and its JSON sidecar
and gives each a section: what made it (command, version, time), the robot's wheels and
parameters and the run's settings as tables, the animation of the robot (and trailer)
driving the run (:mod:`mecanum.animation`, :mod:`mecanum.report.interactive`), and
interactive plots of every column present — pose, velocities, wheel angles and rates,
torques, voltages, currents, traction forces, trailer angles, the rest grouped by unit.

A CSV without its sidecar still gets its plots; its section says that the robot, and so
the animation, is unknown. A file that is missing, is not a CSV of numbers, or has no
``t_s`` column (not a result) is an input error naming the file; nothing is written.
The page is one self-contained file, written atomically.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.report.html import Report, ReportTable
from mecanum.report.interactive import AnimationBlock, figures_from_columns

__all__ = ["build_results_report", "parameter_table", "robot_table", "settings_table"]

#: Sidecar entries shown elsewhere (or bulky), left out of the settings table.
_NOT_SETTINGS = frozenset(
    {
        "robot",
        "trailer",
        "columns",
        "rows",
        "csv",
        "schema_version",
        "mecanum_version",
        "created_utc",
        "command",
    }
)
#: Longest value shown in the settings table [characters]; the sidecar has the rest.
_MAX_VALUE = 160


def robot_table(robot: RobotSpec) -> ReportTable:
    """The wheels of ``robot``: centre, radius, roller angle and heading (body frame at G).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> robot_table(preset("thesis")).rows[0]
    ('1', 'front_left', '+0.100', '+0.050', '0.010', '+45', '0')
    """
    rows = [
        [
            str(i + 1),
            w.name,
            f"{w.x:+.3f}",
            f"{w.y:+.3f}",
            f"{w.radius:.3f}",
            f"{math.degrees(w.roller_angle):+.0f}",
            f"{math.degrees(w.heading):.0f}",
        ]
        for i, w in enumerate(robot.wheels)
    ]
    return ReportTable(
        ["wheel", "name", "x [m]", "y [m]", "R [m]", "δ [°]", "heading [°]"],
        rows,
        caption=f"Robot {robot.name!r}: wheel centres in the body frame at G",
    )


def _g(x: float | None) -> str:
    return "—" if x is None else f"{float(x) + 0.0:.6g}"


def parameter_table(robot: RobotSpec) -> ReportTable:
    """The robot's mass, inertia, friction and motor parameters (SI), one row each.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> dict(r[:2] for r in parameter_table(preset("thesis")).rows)["U_n"]
    '6'
    """
    rows: list[list[str]] = []
    body = robot.body
    rows.append(["m_G", _g(None if body is None else body.mass), "kg", "chassis mass"])
    rows.append(["J_Gzz", _g(None if body is None else body.inertia), "kg·m²",
                 "chassis inertia about the vertical through G"])  # fmt: skip
    masses = {w.mass for w in robot.wheels}
    if len(masses) == 1:
        w = robot.wheels[0]
        rows.append(["m_w", _g(w.mass), "kg", "mass of each wheel"])
        rows.append(["J_w33", _g(w.inertia_axle), "kg·m²", "wheel inertia about its axle"])
        rows.append(["J_w22", _g(w.inertia_vertical), "kg·m²", "wheel inertia, vertical"])
    rows.append(["μ", _g(robot.friction_coefficient), "", "friction coefficient"])
    motors = {robot.motor_of(i) for i in range(len(robot.wheels))}
    if len(motors) == 1 and None not in motors:
        m = next(iter(motors))
        rows += [
            ["U_n", _g(m.nominal_voltage), "V", "rated (nominal) voltage"],
            ["M_n", _g(m.nominal_torque), "N·m", "nominal torque (motor shaft)"],
            ["ω_n", _g(m.nominal_speed), "rad/s", "nominal speed (motor shaft)"],
            ["M_stall", _g(m.stall_torque), "N·m", "stall torque at U_n"],
            ["R_a", _g(m.resistance), "Ω", "armature resistance"],
            ["k_t", _g(m.torque_constant), "N·m/A", "torque constant"],
            ["k_e", _g(m.back_emf_constant), "V·s/rad", "back-EMF constant"],
            ["N", _g(m.gear_ratio), "", "gear ratio (motor turns per wheel turn)"],
            ["η", _g(m.efficiency), "", "gearbox efficiency"],
            ["I_max", _g(m.max_current), "A", "current limit (max_current_A)"],
        ]
    elif len(motors) > 1:
        rows.append(["motors", "per wheel", "", "see the robot in the sidecar"])
    else:
        rows.append(["motor", "—", "", "no motor data"])
    return ReportTable(["symbol", "value", "unit", "meaning"], rows,
                       caption=f"Robot {robot.name!r}: parameters")  # fmt: skip


def _flatten(prefix: str, value: Any, out: list[tuple[str, str]]) -> None:
    if isinstance(value, Mapping) and value and len(out) < 200:
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
        return
    text = json.dumps(value, ensure_ascii=False, default=str)
    if len(text) > _MAX_VALUE:
        text = text[: _MAX_VALUE - 1] + "…"
    out.append((prefix, text))


def settings_table(sidecar: Mapping[str, Any], source: str) -> ReportTable | None:
    """The sidecar's settings (solver, inputs, checks …) as key/value rows, or None if none."""
    rows: list[tuple[str, str]] = []
    for key, value in sidecar.items():
        if key not in _NOT_SETTINGS:
            _flatten(str(key), value, rows)
    if not rows:
        return None
    return ReportTable(["setting", "value"], rows, caption=f"Settings recorded in {source}")


def _read(path: Path, problems: list[str]):
    """(columns, sidecar or None, why no sidecar) of one result CSV; problems recorded."""
    from mecanum.io.results import read_sidecar, read_timeseries_csv, sidecar_path

    try:
        columns = read_timeseries_csv(path)
    except DataFormatError as exc:
        problems.extend(str(exc).splitlines())
        return None
    if "t_s" not in columns or len(columns) < 2:
        shown = ", ".join(list(columns)[:8]) + (", …" if len(columns) > 8 else "")
        problems.append(
            f"{path}: not a result CSV: expected a t_s column and at least one more "
            f"(docs/formats.md), got columns {shown}"
        )
        return None
    if next(iter(columns.values())).shape[0] == 0:
        problems.append(f"{path}: not a result CSV: a header but no rows")
        return None
    side = sidecar_path(path)
    if not side.exists():
        return columns, None, f"no sidecar {side.name} next to it"
    try:
        sidecar = read_sidecar(path)
    except DataFormatError as exc:
        problems.extend(str(exc).splitlines())
        return None
    return columns, sidecar, ""


def _section(report: Report, path: Path, columns, sidecar, why: str, base: Path) -> None:
    from mecanum.animation import DEFAULT_MAX_FRAMES, robot_and_trailer, scene_from_columns

    n = next(iter(columns.values())).shape[0]
    t = columns["t_s"]
    paragraphs = [f"{path.name}: {n} rows, t = {_g(t[0])} … {_g(t[-1])} s, {len(columns)} columns."]
    tables: list[ReportTable] = []
    animations: list[AnimationBlock] = []
    if sidecar is None:
        paragraphs.append(
            f"No animation and no robot parameters: {why}, so the robot that made the run is "
            "unknown. The plots below show the CSV's columns."
        )
    else:
        command = sidecar.get("command")
        made = " ".join(map(str, command)) if isinstance(command, list) else str(command)
        paragraphs.append(
            f"Made by: {made} (mecanum {sidecar.get('mecanum_version', '?')}, "
            f"{sidecar.get('created_utc', 'time not recorded')})."
        )
        try:
            robot, trailer = robot_and_trailer(sidecar, f"{path.name}.json")
        except InputError as exc:
            paragraphs.append(f"No animation: {exc}")
            robot = trailer = None
        if robot is not None:
            tables += [robot_table(robot), parameter_table(robot)]
            try:
                scene = scene_from_columns(
                    columns, robot, trailer, max_frames=DEFAULT_MAX_FRAMES, source=path.name
                )
            except InputError as exc:
                paragraphs.append(f"No animation: {exc}")
            else:
                what = f"{robot.name} towing its trailer" if trailer else robot.name
                animations.append(AnimationBlock(scene, f"Animation: {what} driving {path.name}"))
        settings = settings_table(sidecar, f"{path.name}.json")
        if settings is not None:
            tables.append(settings)
    report.add_section(
        path.name,
        paragraphs,
        tables=tables,
        plots=figures_from_columns(columns, title=path.name),
        animations=animations,
        files=_link(path, base),
    )


def _link(path: Path, base: Path) -> list[tuple[str, str]]:
    """A link to the CSV if it lies in (or below) the report's directory."""
    try:
        rel = os.path.relpath(path.resolve(), base.resolve())
    except ValueError:  # another drive (Windows)
        return []
    if rel.startswith("..") or os.path.isabs(rel):
        return []
    return [(f"{path.name} (the data of this section)", rel)]


def build_results_report(
    csv_paths: Sequence[str | os.PathLike],
    out: str | os.PathLike,
    *,
    title: str | None = None,
) -> Path:
    """Write one interactive, self-contained HTML report of result CSVs to ``out``.

    Parameters
    ----------
    csv_paths : sequence of path
        Result CSVs (``t_s`` and more columns, ``docs/formats.md``), each ideally with
        its sidecar ``FILE.csv.json``, or a sweep's ``results.csv`` (its figures and table,
        :mod:`mecanum.report.sweep_results`); one section each, in this order.
    out : path
        The HTML file; replaced atomically if it exists (the CLI refuses that without
        ``--force``).
    title : str, optional
        Page title; default "mecanum results: " and the file names.

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    DataFormatError
        Listing every file that is missing, unreadable, not a CSV of numbers, not a
        result (no ``t_s``), or has a sidecar that is not valid JSON; nothing is written.
    """
    paths = [Path(p) for p in csv_paths]
    if not paths:
        raise DataFormatError("no result CSV given")
    from mecanum.report.sweep_results import add_sweep_section, is_sweep_table

    problems: list[str] = []
    # A sweep's results table (DIR/results.csv) is no time series: its own section.
    loaded = [(p, "sweep" if is_sweep_table(p) else _read(p, problems)) for p in paths]
    if problems:
        raise DataFormatError("\n".join(problems))
    from mecanum import __version__

    target = Path(out)
    report = Report(
        title or "mecanum results: " + ", ".join(p.name for p in paths),
        subtitle="Interactive plots (zoom: drag; values: hover; reset: double-click) and the "
        "robot driving each run. One self-contained file: it works offline.",
        footer=f"Made by mecanum {__version__} (mecanum report). No external resources.",
    )
    for path, read in loaded:
        if read == "sweep":
            add_sweep_section(report, path, _link(path, target.parent))
        else:
            _section(report, path, *read, target.parent)
    return report.write(target)
