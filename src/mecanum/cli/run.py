"""The ``run`` command: a scenario file run end to end (``docs/scenarios.md``, ``docs/cli.md``).

``mecanum run SCENARIO.toml [--out DIR] [--force] [--json]`` reads the scenario
(:func:`mecanum.io.scenario.load_scenario`), translates it into the command line of the
command that does its analysis (``forward``, ``inverse``, ``simulate``, ``allocate``,
``trailer``, ``trailer --dynamics``, ``roller-study``) and calls that command's handler:
the same checks, the same library calls, the same CSV and sidecar. The handler writes
into a private staging directory; the figures and the report are drawn from the result
it computed (``args.result``, :func:`mecanum.cli._common.keep_result`); only when all of
it succeeded are the files moved into DIR together (:func:`mecanum.io.atomic.write_together`),
so a failed run writes nothing. The sidecar records the scenario file's text and the
equivalent plain command.

On the terminal the command prints the handler's own lines and a short summary table;
when stdout is not a terminal only the table; with ``--json`` one JSON object.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_force,
    lines,
    out_dir,
)
from mecanum.errors import ComputationError, ConfigError, InputError, SingularConfigurationError

__all__ = ["STOP_MARGIN_S", "add_parser", "command_line", "run_scenario"]

#: ``stop_at_singular``: the rows end this long before the singular time t* [s]. At t* the
#: unknown rates are infinite (they grow like 1/√(t* − t), ERRATA TR3); 1 µs before it they
#: are finite and the integrator still meets its tolerance (the demo's TR3 margin).
STOP_MARGIN_S = 1e-6

#: The command of each analysis kind, with the switches it implies.
_COMMANDS = {
    "forward": ("forward",),
    "inverse": ("inverse",),
    "simulate": ("simulate",),
    "allocate": ("allocate",),
    "trailer": ("trailer",),
    "towing": ("trailer", "--dynamics"),
    "roller-study": ("roller-study",),
}
#: ``[analysis]`` key → flag of the command (values: numbers, choices, wheel lists).
_ANALYSIS_FLAGS = {
    "t_start_s": "--t-start",
    "t_end_s": "--t-end",
    "dt_s": "--dt",
    "method": "--method",
    "step_s": "--step",
    "rtol": "--rtol",
    "known": "--known",
    "x0_m": "--x0",
    "y0_m": "--y0",
    "psi0_rad": "--psi0",
    "xdot0_m_s": "--xdot0",
    "ydot0_m_s": "--ydot0",
    "psidot0_rad_s": "--psidot0",
    "beta0_rad": "--beta0",
    "theta0_rad": "--theta0",
    "mu": "--mu",
    "objective": "--objective",
    "max_voltage_V": "--max-voltage",
    "max_current_A": "--max-current",
    "max_wheel_speed_rad_s": "--max-wheel-speed",
    "scenario": "--scenario",
    "bearing_friction_N_m_s_rad": "--bearing-friction",
    "deltas_deg": "--deltas-deg",
}
#: ``[analysis]`` switches: key → (flag, the value that gives the flag).
_ANALYSIS_SWITCHES = {
    "limits": ("--no-limits", False),
    "scale_to_limits": ("--scale-to-limits", True),
    "closed_loop": ("--closed-loop", True),
}
#: ``[inputs]`` key → (InputsSpec field, flag).
_INPUT_FLAGS = {
    "wheel_rates_rad_s": ("wheel_rates", "--rates"),
    "torques_Nm": ("torques", "--torques"),
    "voltages_V": ("voltages", "--voltages"),
    "x_m": ("x", "--x"),
    "y_m": ("y", "--y"),
    "psi_rad": ("psi", "--psi"),
}
#: Messages of the commands name their flags; a scenario's user reads its keys instead.
_FLAG_KEYS = {
    **{flag: f"[analysis] {key}" for key, flag in _ANALYSIS_FLAGS.items()},
    **{flag: f"[analysis] {key}" for key, (flag, _) in _ANALYSIS_SWITCHES.items()},
    **{flag: f"[inputs] {key}" for key, (_, flag) in _INPUT_FLAGS.items()},
    "--robot": "[robot]",
    "--trailer": "[trailer]",
    "--dynamics": '[analysis] kind = "towing"',
    "--analyze": "[analysis]",
}
_FLAG_PATTERN = re.compile(
    r"(?<![\w-])("
    + "|".join(re.escape(f) for f in sorted(_FLAG_KEYS, key=len, reverse=True))
    + r")(?![\w-])"
)


def add_parser(commands: Commands) -> None:
    """Add ``run``."""
    f = commands.add(
        "run",
        "run a scenario file end to end: robot, inputs, analysis, outputs",
        "Read a scenario TOML file (docs/scenarios.md) and run its analysis with the command "
        "it names (forward, inverse, simulate, allocate, trailer, towing, roller-study): write "
        "DIR/<name>.csv with its sidecar, the figures it asks for and, if asked, "
        "DIR/report.html; print a summary table.",
    )
    f.parser.add_argument("scenario", metavar="SCENARIO.toml", help="the scenario file")
    f.one(
        "--out",
        default="out",
        metavar="DIR",
        help="output directory, created if missing (its parent must exist); default out",
    )
    add_force(f)
    f.switch("--json", help="print one JSON object summarising the run instead of the table")
    f.parser.set_defaults(handler=run_scenario)


# -- the scenario as a command line -------------------------------------------------------


def _text(value: Any) -> list[str]:
    """A setting's value as command-line tokens (floats exactly: repr reads back bit for bit)."""
    if isinstance(value, tuple):
        return [t for v in value for t in _text(v)]
    if isinstance(value, float):
        return [repr(value)]
    return [str(value)]


def command_line(scenario, *, robot: str, trailer: str | None, out: str) -> list[str]:
    """The arguments of the command that runs ``scenario`` (after the program name).

    Parameters
    ----------
    scenario : ScenarioSpec
    robot, trailer : str
        The ``--robot`` and ``--trailer`` values (a preset, or a file).
    out : str
        The ``--out`` value (absent for a roller study without a CSV).

    Examples
    --------
    >>> from mecanum.io.scenario import parse_scenario_toml
    >>> s = parse_scenario_toml('''
    ... schema_version = 1
    ... [analysis]
    ... kind = "forward"
    ... known = [1, 2, 3]
    ... t_end_s = 10
    ... dt_s = 0.1
    ... x0_m = -0.5
    ... [inputs]
    ... wheel_rates_rad_s = ["0", "t", "-t"]
    ... ''', source="s.toml")
    >>> " ".join(command_line(s, robot="thesis", trailer=None, out="s.csv"))[:58]
    'forward --robot thesis --known 1 2 3 --t-end 10.0 --dt 0.1'
    >>> command_line(s, robot="thesis", trailer=None, out="s.csv")[-7:]
    ['-0.5', '--rates', '0', 't', '-t', '--out', 's.csv']
    """
    argv = [*_COMMANDS[scenario.analysis.kind], "--robot", robot]
    if trailer is not None:
        argv += ["--trailer", trailer]
    for key, value in scenario.analysis.settings:
        if key in _ANALYSIS_FLAGS:
            argv += [_ANALYSIS_FLAGS[key], *_text(value)]
        elif key in _ANALYSIS_SWITCHES:
            flag, gives = _ANALYSIS_SWITCHES[key]
            if value == gives:
                argv.append(flag)
    for field, flag in _INPUT_FLAGS.values():
        value = getattr(scenario.inputs, field)
        if value is not None:
            argv += [flag, *(value if isinstance(value, tuple) else (value,))]
    return [*argv, "--out", out]


def _parse(argv: list[str]) -> argparse.Namespace:
    """The namespace the command line would give ``argv`` (its parser, its defaults)."""
    from mecanum.cli import _build_parser
    from mecanum.cli._common import join_values

    parser, kinds = _build_parser()
    args = parser.parse_args(join_values(argv, kinds))
    args.argv = list(argv)
    return args


# -- messages ------------------------------------------------------------------------------


def _in_scenario_words(problems: list[str], scenario, replace: dict[str, str]) -> list[str]:
    """The command's messages with its flags named as the scenario's keys, staging paths out."""
    out = []
    for line in problems:
        for old, new in replace.items():
            line = line.replace(old, new)
        line = _FLAG_PATTERN.sub(lambda m: _FLAG_KEYS[m.group(1)], line)
        out.append(line if line.startswith(scenario.source) else f"{scenario.source}: {line}")
    return out


def _singular_time(exc: SingularConfigurationError) -> float | None:
    """t* of a "t = ... s: ... singular configuration" message, or None."""
    found = re.match(r"t = (\S+) s", str(exc))
    try:
        return float(found.group(1)) if found else None
    except ValueError:
        return None


# -- the command -----------------------------------------------------------------------------


def run_scenario(args: argparse.Namespace) -> int:
    """``mecanum run``: run a scenario file; write its files into --out; summarise."""
    from mecanum.io.scenario import load_scenario

    problems: list[str] = []
    try:
        scenario = load_scenario(args.scenario)
    except InputError as exc:
        problems.extend(lines(exc))
        scenario = None
    names = () if scenario is None else _output_names(scenario)
    out = out_dir(args.out, "--out", problems, force=args.force, names=names)
    if problems:
        raise UsageError(problems=problems)
    stage = Path(tempfile.mkdtemp(prefix="mecanum-run-"))
    try:
        done = _run_staged(scenario, stage, out)
        files = _outputs(scenario, done, stage, out, args)
        out.mkdir(exist_ok=True)
        from mecanum.io.atomic import write_together

        try:
            write_together({out / name: data for name, data in files.items()})
        except OSError as exc:
            raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    _print_summary(scenario, done, out, list(files), args)
    return EXIT_OK


def _output_names(scenario) -> tuple[str, ...]:
    names = [scenario.outputs.csv, scenario.outputs.csv + ".json"]
    names += [f"{scenario.name}-{f}.png" for f in scenario.outputs.figures]
    if scenario.outputs.report:
        names.append("report.html")
    return tuple(names)


def _run_staged(scenario, stage: Path, out: Path) -> dict[str, Any]:
    """Run the scenario's command with its outputs in ``stage``; what it did."""
    from mecanum.io.robot_file import robot_to_toml
    from mecanum.io.trailer_file import trailer_to_toml

    replace: dict[str, str] = {}
    robot = scenario.robot_source
    if robot is None:  # inline tables: the command reads them from a robot file
        path = stage / "robot.toml"
        path.write_text(robot_to_toml(scenario.robot), encoding="utf-8")
        robot = str(path)
        replace[robot] = scenario.robot_label
    trailer = scenario.trailer_source
    if scenario.trailer is not None and trailer is None:
        path = stage / "trailer.toml"
        path.write_text(trailer_to_toml(scenario.trailer), encoding="utf-8")
        trailer = str(path)
        replace[trailer] = scenario.trailer_label
    replace[str(stage)] = str(out)
    staged_csv = str(stage / scenario.outputs.csv)
    argv = command_line(scenario, robot=robot, trailer=trailer, out=staged_csv)
    done: dict[str, Any] = {"argv": argv, "replace": replace, "singular": None}
    try:
        args, details = _call(argv, scenario, replace)
    except SingularConfigurationError as exc:
        t_star = _singular_time(exc)
        t_start = scenario.analysis.get("t_start_s", 0.0)
        if not scenario.analysis.get("stop_at_singular") or t_star is None:
            raise _computation(exc, scenario) from exc
        if not t_star - STOP_MARGIN_S > t_start:
            raise _computation(exc, scenario) from exc
        # Rerun to just before t*: the rows up to the singular configuration.
        i = argv.index("--t-end")
        argv = [*argv[: i + 1], repr(t_star - STOP_MARGIN_S), *argv[i + 2 :]]
        done["argv"] = argv
        done["singular"] = {"t_s": t_star, "message": str(exc)}
        args, details = _call(argv, scenario, replace)
    done["args"] = args
    done["details"] = [_replace(line, replace) for line in details]
    return done


def _replace(line: str, replace: dict[str, str]) -> str:
    for old, new in replace.items():
        line = line.replace(old, new)
    return line


def _computation(exc: ComputationError, scenario) -> ComputationError:
    """The same failure, its message starting with the scenario file."""
    try:
        return type(exc)(f"{scenario.source}: {exc}")
    except TypeError:  # a subclass with another constructor: keep the class family
        return ComputationError(f"{scenario.source}: {exc}")


def _call(argv: list[str], scenario, replace: dict[str, str]):
    """Call the command's handler on ``argv``; (its namespace, the lines it printed)."""
    try:
        args = _parse(argv)
    except InputError as exc:  # a value the command's parser refuses
        raise ConfigError(problems=_in_scenario_words(lines(exc), scenario, replace)) from exc
    buffer = io.StringIO()
    try:
        with contextlib.redirect_stdout(buffer):
            args.handler(args)
    except InputError as exc:
        raise ConfigError(problems=_in_scenario_words(lines(exc), scenario, replace)) from exc
    except SingularConfigurationError:
        raise  # the caller decides: stop_at_singular, or exit 1
    except ComputationError as exc:
        raise _computation(exc, scenario) from exc
    return args, buffer.getvalue().splitlines()


# -- outputs ---------------------------------------------------------------------------------


def _equivalent_command(scenario, done: dict[str, Any], out: Path) -> list[str] | None:
    """The plain command that writes the same CSV (None when robot or trailer is inline)."""
    if scenario.robot_source is None or (
        scenario.trailer is not None and scenario.trailer_source is None
    ):
        return None
    argv = list(done["argv"])
    argv[-1] = str(out / scenario.outputs.csv)
    return ["mecanum", *argv]


def _outputs(scenario, done: dict[str, Any], stage: Path, out: Path, args) -> dict[str, bytes]:
    """Every file of the run, by name: CSV, sidecar (with the scenario), figures, report."""
    from mecanum.io.results import read_timeseries_csv

    csv = stage / scenario.outputs.csv
    sidecar = json.loads((stage / (scenario.outputs.csv + ".json")).read_text(encoding="utf-8"))
    sidecar["command"] = ["mecanum", *args.argv]
    sidecar["robot_source"] = scenario.robot_label
    if scenario.trailer is not None:
        sidecar["trailer_source"] = scenario.trailer_label
    sidecar["scenario_file"] = {
        "path": scenario.source,
        "name": scenario.name,
        "analysis": scenario.analysis.kind,
        "equivalent_command": _equivalent_command(scenario, done, out),
        "stopped_at_singular": done["singular"],
        "text": scenario.text,
    }
    columns = read_timeseries_csv(csv)
    done["columns"] = columns
    done["sidecar"] = sidecar
    done["summary"] = _summary(scenario, done)
    side_bytes = (json.dumps(sidecar, indent=2, ensure_ascii=False) + "\n").encode("utf-8")
    (stage / (scenario.outputs.csv + ".json")).write_bytes(side_bytes)
    files = {scenario.outputs.csv: csv.read_bytes(), scenario.outputs.csv + ".json": side_bytes}
    result = done["args"].result
    figures = {name: _figure_png(name, result) for name in scenario.outputs.figures}
    for name, png in figures.items():
        files[f"{scenario.name}-{name}.png"] = png
    if scenario.outputs.report:
        files["report.html"] = _report(scenario, done, figures, result, csv)
    return files


def _figure_png(name: str, result) -> bytes:
    """The figure ``name`` of ``result`` (see mecanum.io.scenario.FIGURES) as PNG bytes."""
    from mecanum import plotting

    if name == "run":
        fig = plotting.plot_run(result)
    elif name == "allocation":
        fig = plotting.plot_allocation(result)
    elif name == "pose":
        fig = plotting.plot_pose(result)[0].figure
    elif name == "roller_study":
        fig = plotting.plot_roller_study(result)[0].figure
    elif name == "paths":
        fig = plotting.plot_trailer_paths(result).figure
    else:
        fig = getattr(plotting, f"plot_{name}")(result).figure
    return plotting.figure_png(fig)


def _summary(scenario, done: dict[str, Any]) -> list[tuple[str, str, str, Any]]:
    """(label, text, JSON key, JSON value) rows of the summary, from the CSV and sidecar."""
    import numpy as np

    from mecanum.cli._common import fmt

    c, side = done["columns"], done["sidecar"]
    rows: list[tuple[str, str, str, Any]] = [
        ("analysis", scenario.analysis.kind, "analysis", scenario.analysis.kind),
        ("robot", scenario.robot_label, "robot", scenario.robot_label),
    ]
    if scenario.trailer is not None:
        number = side.get("scenario")
        text = f"{scenario.trailer_label} (scenario {number})"
        rows.append(("trailer", text, "trailer", {"source": scenario.trailer_label,
                                                  "scenario": number}))  # fmt: skip
    n = len(next(iter(c.values()))) if c else 0
    rows.append(("rows × columns", f"{n} × {len(c)}", "rows", n))
    if "t_s" in c and n:
        t0, t1 = float(c["t_s"][0]), float(c["t_s"][-1])
        rows.append(("time span", f"{fmt(t0)} … {fmt(t1)} s", "t_span_s", [t0, t1]))
    if {"x_m", "y_m", "psi_rad"} <= c.keys() and n:
        x, y, psi = (float(c[k][-1]) for k in ("x_m", "y_m", "psi_rad"))
        text = f"x = {fmt(x)} m, y = {fmt(y)} m, ψ = {fmt(psi)} rad"
        rows.append(("final pose", text, "final_pose", {"x_m": x, "y_m": y, "psi_rad": psi}))
    for pattern, label, unit, key in (
        (r"phidot(\d+)_rad_s", "max |wheel rate|", "rad/s", "max_abs_wheel_rate_rad_s"),
        (r"M(\d+)_Nm", "max |torque|", "N·m", "max_abs_torque_Nm"),
        (r"U(\d+)_V", "max |voltage|", "V", "max_abs_voltage_V"),
    ):
        cols = [(k, int(m.group(1))) for k in c if (m := re.fullmatch(pattern, k))]
        if cols and n:
            peak = np.max(np.abs(np.column_stack([c[k] for k, _ in cols])), axis=0)
            j = int(np.argmax(peak))
            value = float(peak[j])
            text = f"{fmt(value)} {unit} (wheel {cols[j][1]})"
            rows.append((label, text, key, {"value": value, "wheel": cols[j][1]}))
    if "beta_rad" in c and n:
        beta, theta = float(c["beta_rad"][-1]), float(c["theta_rad"][-1])
        text = f"{fmt(beta)} rad, {fmt(theta)} rad"
        rows.append(("final β, θ", text, "final_angles", {"beta_rad": beta, "theta_rad": theta}))
        gamma = float(np.max(np.abs(np.angle(np.exp(1j * (c["beta_rad"] - c["theta_rad"]))))))
        rows.append(("max |β − θ|", f"{fmt(gamma)} rad", "max_abs_beta_minus_theta_rad", gamma))
    checks = side.get("checks") or {}
    if "power_balance_error" in checks:
        error = checks["power_balance_error"]
        rows.append(("power balance error", f"{error:.2g}", "power_balance_error", error))
    traction = side.get("traction")
    if traction:
        first = traction.get("first_slip_time_s")
        text = "none" if first is None else f"t = {fmt(first)} s"
        rows.append(("first slip", text, "first_slip_time_s", first))
    feasibility = side.get("feasibility")
    if isinstance(feasibility, dict) and "samples" in feasibility:
        total, bad = feasibility["samples"], feasibility.get("infeasible_samples", 0)
        text = f"{total - bad} of {total}" + ("" if not bad else " (see the sidecar)")
        rows.append(("within the limits", text, "feasible_samples", total - bad))
    if "delta_deg" in c:
        deltas = [float(d) for d in c["delta_deg"]]
        text = ", ".join(f"{fmt(d)}°" for d in deltas)
        rows.append(("roller angles", text, "deltas_deg", deltas))
    if done["singular"] is not None:
        t_star = done["singular"]["t_s"]
        text = f"at t* = {t_star:.9g} s (the rows end {STOP_MARGIN_S:g} s before)"
        rows.append(("singular configuration", text, "singular_time_s", t_star))
    return rows


def _report(scenario, done: dict[str, Any], figures: dict[str, bytes], result, csv: Path) -> bytes:
    """``report.html``: the interactive report of a time series, else a static page.

    A run's CSV (it has ``t_s``) gets the page of ``mecanum report``
    (:func:`mecanum.report.results.build_results_report`: interactive plots of every column,
    the robot driving the run); a table without time (the roller study) gets a static page
    of the summary, the settings and the figures.
    """
    if "t_s" in done["columns"]:
        from mecanum.report.results import build_results_report

        page = build_results_report(
            [csv], csv.parent / "report.html", title=f"mecanum run: {scenario.name}"
        )
        return page.read_bytes()
    return _static_report(scenario, done, figures, result).encode("utf-8")


def _static_report(scenario, done: dict[str, Any], figures: dict[str, bytes], result) -> str:
    """A static offline HTML page: the scenario, the summary, the figures, the data."""
    from mecanum import __version__
    from mecanum.io.scenario import FIGURES
    from mecanum.report.html import Report, ReportFigure, ReportTable

    shown = dict(figures)
    if not shown:  # the report shows the kind's main figure even if no PNG was asked for
        first = FIGURES[scenario.analysis.kind][0]
        shown[first] = _figure_png(first, result)
    report = Report(
        f"mecanum run: {scenario.name}",
        subtitle=scenario.description or f"Scenario {scenario.source}",
        footer=f"Made by mecanum {__version__} (mecanum run {scenario.source}). "
        "No external resources: this page works offline.",
    )
    settings = [(f"[analysis] {k}", " ".join(_text(v))) for k, v in scenario.analysis.settings]
    for key, (field, _) in _INPUT_FLAGS.items():
        value = getattr(scenario.inputs, field)
        if value is not None:
            settings.append(
                (f"[inputs] {key}", ", ".join(value) if isinstance(value, tuple) else value)
            )
    equivalent = done["sidecar"]["scenario_file"]["equivalent_command"]
    paragraphs = [
        f"Scenario file {scenario.source}: analysis {scenario.analysis.kind!r} of robot "
        f"{scenario.robot_label}"
        + (f" towing the trailer {scenario.trailer_label}" if scenario.trailer else "")
        + ".",
    ]
    if equivalent:
        paragraphs.append("The same run as a plain command: " + " ".join(equivalent))
    if done["singular"] is not None:
        paragraphs.append(
            "The run reached a singular configuration and stops just before it: "
            + done["singular"]["message"]
        )
    report.add_section(
        "Summary",
        paragraphs,
        tables=[
            ReportTable(("quantity", "value"), [r[:2] for r in done["summary"]], caption="Results"),
            ReportTable(("setting", "value"), settings or [("(defaults)", "")], caption="Settings"),
        ],
        files=[
            (f"{scenario.outputs.csv} (sidecar {scenario.outputs.csv}.json)", scenario.outputs.csv)
        ],
    )
    report.add_section(
        "Figures",
        figures=[
            ReportFigure(
                png,
                name.replace("_", " "),
                file=f"{scenario.name}-{name}.png" if name in figures else None,
            )
            for name, png in shown.items()
        ],
    )
    return report.render()


def _print_summary(scenario, done: dict[str, Any], out: Path, names: list[str], args) -> None:
    if args.json:
        data = {
            "scenario": scenario.source,
            "name": scenario.name,
            "analysis": scenario.analysis.kind,
            "out": str(out),
            "files": [str(out / n) for n in names],
            "summary": {key: value for _, _, key, value in done["summary"]},
            "details": done["details"],
            "equivalent_command": done["sidecar"]["scenario_file"]["equivalent_command"],
            "stopped_at_singular": done["singular"],
        }
        print(json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False))
        return
    if sys.stdout.isatty():
        for line in done["details"]:
            print(line)
    rows = [r[:2] for r in done["summary"]]
    rows.append(("wrote", ", ".join(str(out / n) for n in names)))
    width = max(len(k) for k, _ in rows)
    print(f"{scenario.name} ({scenario.source})")
    for key, value in rows:
        print(f"  {key:<{width}}  {value}")
