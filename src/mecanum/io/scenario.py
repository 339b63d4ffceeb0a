"""Scenario files: one run of mecanum, end to end, as a TOML file (``docs/scenarios.md``).

A scenario names the robot (a preset, a robot file or inline robot tables), the trailer
when the analysis is a robot–trailer one, the analysis with its settings (the names and
defaults of the command-line flags, with the unit as suffix: ``t_end_s``, ``dt_s``,
``x0_m`` ...), its inputs (wheel rates, torques or voltages, or a trajectory, as
expressions in ``t``) and what to write. ``mecanum run SCENARIO.toml`` runs it
(:mod:`mecanum.cli.run`)::

    schema_version = 1
    name = "fig-2.4"
    [robot]
    preset = "thesis"
    [analysis]
    kind = "forward"
    known = [1, 2, 3]
    t_end_s = 10
    dt_s = 0.1
    [inputs]
    wheel_rates_rad_s = ["0", "t", "t"]
    [outputs]
    figures = ["run"]

:func:`load_scenario` reads a file into a frozen :class:`ScenarioSpec`. Every problem is
collected and raised at once as one :class:`~mecanum.errors.ConfigError`, each line
naming the file, the table and the key
(``scenario.toml: [analysis] t_end_s must be > t_start_s (0), got -1``); unknown keys
are errors with a did-you-mean. Expressions are checked with
:func:`mecanum.expressions.parse_expression` and never evaluated as code. Files named
by the scenario (robot, trailer) are relative to the scenario file's directory.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mecanum.articulated import TrailerSpec
from mecanum.errors import ConfigError, InputError
from mecanum.geometry import RobotSpec, preset, preset_names
from mecanum.io._toml import read_text_file, read_toml
from mecanum.io._toml import show as _show
from mecanum.io._toml import unknown_keys as _unknown_keys

__all__ = [
    "FIGURES",
    "KINDS",
    "SCHEMA_VERSION",
    "AnalysisSpec",
    "InputsSpec",
    "OutputsSpec",
    "ScenarioSpec",
    "load_scenario",
    "parse_scenario_toml",
]

#: The scenario-file schema this module reads.
SCHEMA_VERSION = 1

#: The analyses, as ``[analysis] kind``; each is one command of the command line.
KINDS = ("forward", "inverse", "simulate", "allocate", "trailer", "towing", "roller-study")

_TIMES = ("t_start_s", "t_end_s", "dt_s")
_SOLVER = ("method", "step_s", "rtol")
_POSE = ("x0_m", "y0_m", "psi0_rad")
_VELOCITY = ("xdot0_m_s", "ydot0_m_s", "psidot0_rad_s")
_TRAILER_ANGLES = ("beta0_rad", "theta0_rad")
_LIMITS = ("max_voltage_V", "max_current_A", "max_wheel_speed_rad_s")

#: The ``[analysis]`` keys of each kind (besides ``kind``).
_ANALYSIS_KEYS: dict[str, tuple[str, ...]] = {
    "forward": (*_TIMES, *_SOLVER, "known", *_POSE),
    "inverse": (*_TIMES, *_SOLVER),
    "simulate": (*_TIMES, *_SOLVER, *_POSE, *_VELOCITY, "mu"),
    "allocate": (
        *_TIMES, "objective", *_LIMITS, "mu", "limits", "scale_to_limits", "closed_loop",
    ),
    "trailer": (*_TIMES, *_SOLVER, "scenario", "known", *_POSE, *_TRAILER_ANGLES,
                "stop_at_singular"),
    "towing": (*_TIMES, *_SOLVER, "scenario", *_POSE, *_VELOCITY, *_TRAILER_ANGLES,
               "bearing_friction_N_m_s_rad"),
    "roller-study": ("deltas_deg",),
}  # fmt: skip

_RATES = "wheel_rates_rad_s"
_TORQUES = "torques_Nm"
_VOLTAGES = "voltages_V"
_PATH = ("x_m", "y_m", "psi_rad")
#: The ``[inputs]`` keys of each kind.
_INPUT_KEYS: dict[str, tuple[str, ...]] = {
    "forward": (_RATES,),
    "inverse": _PATH,
    "simulate": (_TORQUES, _VOLTAGES),
    "allocate": _PATH,
    "trailer": (_RATES,),
    "towing": (_TORQUES, _VOLTAGES, *_PATH),
    "roller-study": (),
}

_RUN_FIGURES = ("run", "path", "pose", "wheel_angles", "wheel_rates")
#: The figures ``[outputs] figures`` may ask for, per kind (``docs/scenarios.md``).
FIGURES: dict[str, tuple[str, ...]] = {
    "forward": _RUN_FIGURES,
    "inverse": _RUN_FIGURES,
    "simulate": (*_RUN_FIGURES, "torques", "traction", "energy", "voltages", "currents"),
    "allocate": ("allocation", "torques", "voltages", "currents", "power", "wheel_rates"),
    "trailer": ("paths", "hitch_angle"),
    "towing": ("paths", "hitch_angle", "energy"),
    "roller-study": ("roller_study",),
}

_TOP_KEYS = ("schema_version", "name", "description", "robot", "trailer", "analysis",
             "inputs", "outputs")  # fmt: skip
_OUTPUT_KEYS = ("csv", "report", "figures")
_METHODS = ("adaptive", "rk4")
_OBJECTIVES = ("torque", "voltage", "power")
#: A name that is safe as a file stem: letters, digits, ``.``, ``_``, ``-``.
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
#: Keys of ``[robot]`` that name the robot instead of giving its tables inline.
_ROBOT_REFERENCES = ("preset", "file")


@dataclass(frozen=True, slots=True)
class AnalysisSpec:
    """What to compute, ``[analysis]``: the kind and the settings given (None: the default).

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    settings : tuple of (str, value) pairs
        The keys of ``[analysis]`` that were given, in file order, with their checked
        values: floats in SI (the unit is the key's suffix), strings, booleans, or tuples
        of ints (``known``) or floats (``deltas_deg``).
    """

    kind: str
    settings: tuple[tuple[str, Any], ...] = ()

    def get(self, key: str, default: Any = None) -> Any:
        """The value of ``key``, or ``default`` if the scenario does not give it."""
        return dict(self.settings).get(key, default)


@dataclass(frozen=True, slots=True)
class InputsSpec:
    """The inputs of the run, ``[inputs]``: expression texts in ``t`` (None: not given).

    Attributes
    ----------
    wheel_rates : tuple of str, optional
        φ̇_k(t) [rad/s] of the known wheels, in the order of ``[analysis] known``.
    torques, voltages : tuple of str, optional
        M_i(t) [N·m] or U_i(t) [V] of every (robot) wheel, wheel 1 first.
    x, y, psi : str, optional
        The trajectory of G: x(t), y(t) [m], ψ(t) [rad].
    """

    wheel_rates: tuple[str, ...] | None = None
    torques: tuple[str, ...] | None = None
    voltages: tuple[str, ...] | None = None
    x: str | None = None
    y: str | None = None
    psi: str | None = None


@dataclass(frozen=True, slots=True)
class OutputsSpec:
    """What to write, ``[outputs]``, into the output directory of ``mecanum run``.

    Attributes
    ----------
    csv : str
        File name of the time series (default ``<name>.csv``); its sidecar is ``csv + ".json"``.
    report : bool
        Whether to write ``report.html``.
    figures : tuple of str
        Figures to write as ``<name>-<figure>.png``, from :data:`FIGURES` of the kind.
    """

    csv: str
    report: bool = False
    figures: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class ScenarioSpec:
    """A scenario file, read and checked.

    Attributes
    ----------
    source : str
        The file as named by the caller (every message starts with it).
    text : str
        The file's text (recorded in the sidecar of the run).
    name : str
        The scenario's name, a file stem (default the file's stem).
    description : str
        Free text.
    robot : RobotSpec
        The robot.
    robot_source : str or None
        The preset name, or the path of the robot file (relative to the working directory
        when the scenario's path is); None for a robot given inline.
    trailer : TrailerSpec or None
        The trailer (``trailer`` and ``towing`` only).
    trailer_source : str or None
        The trailer file's path; None for a trailer given inline or no trailer.
    analysis : AnalysisSpec
    inputs : InputsSpec
    outputs : OutputsSpec
    """

    source: str
    text: str
    name: str
    description: str
    robot: RobotSpec
    robot_source: str | None
    trailer: TrailerSpec | None
    trailer_source: str | None
    analysis: AnalysisSpec
    inputs: InputsSpec
    outputs: OutputsSpec

    @property
    def robot_label(self) -> str:
        """How messages and sidecars name the robot: its preset, its file, or the scenario's."""
        return self.robot_source or f"{self.source} [robot]"

    @property
    def trailer_label(self) -> str | None:
        """How messages and sidecars name the trailer (None without a trailer)."""
        if self.trailer is None:
            return None
        return self.trailer_source or f"{self.source} [trailer]"


# -- reading --------------------------------------------------------------------------------


def load_scenario(path: str | os.PathLike) -> ScenarioSpec:
    """Read and check a scenario file.

    Parameters
    ----------
    path : str or path
        The scenario TOML file (``docs/scenarios.md``).

    Returns
    -------
    ScenarioSpec

    Raises
    ------
    ConfigError
        Listing every problem, each line naming the file, the table and the key.

    Examples
    --------
    >>> load_scenario("no-such-scenario.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: no-such-scenario.toml: no such scenario file
    """
    source = str(path)
    p = Path(path)
    text = read_text_file(path, "scenario")
    return parse_scenario_toml(text, source=source, base=p.parent, stem=p.stem)


def parse_scenario_toml(
    text: str, *, source: str, base: str | os.PathLike = ".", stem: str = "scenario"
) -> ScenarioSpec:
    """A :class:`ScenarioSpec` from the text of a scenario file.

    Parameters
    ----------
    text : str
        TOML text in the format of ``docs/scenarios.md``.
    source : str
        The file name (or another label) that every message starts with.
    base : path
        The directory that robot and trailer files are relative to.
    stem : str
        The default name (the file's stem).

    Raises
    ------
    ConfigError
        With every problem found, one line each.

    Examples
    --------
    >>> s = parse_scenario_toml('''
    ... schema_version = 1
    ... [analysis]
    ... kind = "forward"
    ... t_end_s = 10
    ... dt_s = 0.1
    ... [inputs]
    ... wheel_rates_rad_s = ["0", "t", "t"]
    ... ''', source="fig24.toml", stem="fig24")
    >>> s.robot.name, s.analysis.kind, s.analysis.get("t_end_s"), s.outputs.csv
    ('thesis', 'forward', 10.0, 'fig24.csv')
    >>> parse_scenario_toml('''
    ... schema_version = 1
    ... [analysis]
    ... kind = "inverse"
    ... t_end_s = -1
    ... dt_s = 0.1
    ... [inputs]
    ... x_m = "0.1*t"
    ... psi = "0"
    ... ''', source="s.toml")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: s.toml: [analysis] t_end_s must be > t_start_s (0), got -1
    s.toml: [inputs] unknown key 'psi' (did you mean 'psi_rad'? known: x_m, y_m, psi_rad)
    s.toml: [inputs] y_m is missing (the trajectory's y(t) [m], an expression in t)
    """
    problems: list[str] = []

    def report(line: str) -> None:
        problems.append(f"{source}: {line}")

    data = read_toml(text, source=source)
    _unknown_keys(data, _TOP_KEYS, "unknown top-level key", report)
    version = data.get("schema_version")
    if "schema_version" not in data:
        report(f"schema_version is missing (expected schema_version = {SCHEMA_VERSION})")
    elif isinstance(version, bool) or version != SCHEMA_VERSION:
        raise ConfigError(
            problems=[f"{source}: schema_version must be {SCHEMA_VERSION}, got {_show(version)}"]
        )
    # The default name is the file's stem, made safe as a file stem ("my run" → "my-run").
    name = data.get("name", re.sub(r"[^A-Za-z0-9._-]+", "-", stem).strip("-.") or "scenario")
    if not isinstance(name, str) or not _NAME.match(name):
        report(f"name must be a file stem of letters, digits, '.', '_' and '-', got {_show(name)}")
        name = "scenario"
    description = data.get("description", "")
    if not isinstance(description, str):
        report(f"description must be a string, got {_show(description)}")
        description = ""

    tables = {}
    for key in ("robot", "trailer", "analysis", "inputs", "outputs"):
        value = data.get(key, {})
        if not isinstance(value, Mapping):
            report(f"{key} must be a table ([{key}]), got {_show(value)}")
            value = {}
        tables[key] = value

    analysis = _analysis(tables["analysis"], report)
    kind = analysis.kind if analysis is not None else None
    robot, robot_source = _robot(tables["robot"], "robot" in data, source, Path(base), problems)
    trailer, trailer_source = _trailer(
        tables["trailer"], "trailer" in data, kind, source, Path(base), problems, report
    )
    inputs = _inputs(tables["inputs"], kind, report)
    outputs = _outputs(tables["outputs"], kind, name, report)
    if robot is not None:
        _check_motor_figures(robot, outputs, report)
    known = analysis.get("known") if analysis is not None else None
    if known is not None and inputs.wheel_rates is not None:
        if len(known) != len(inputs.wheel_rates):
            report(
                f"[inputs] wheel_rates_rad_s gives {len(inputs.wheel_rates)} expression(s) but "
                f"[analysis] known names {len(known)} wheel(s); give one rate per known wheel"
            )
    if problems:
        raise ConfigError(problems=problems)
    return ScenarioSpec(
        source=source,
        text=text,
        name=name,
        description=description,
        robot=robot,
        robot_source=robot_source,
        trailer=trailer,
        trailer_source=trailer_source,
        analysis=analysis,
        inputs=inputs,
        outputs=outputs,
    )


# -- the robot and the trailer --------------------------------------------------------------


def _check_motor_figures(robot: RobotSpec, outputs: OutputsSpec, report) -> None:
    """Voltage and current figures need a motor on every wheel."""
    asked = [f for f in outputs.figures if f in ("voltages", "currents")]
    missing = robot.wheels_without_motor()
    if asked and missing:
        report(
            f"[outputs] figures: {', '.join(asked)} need a motor on every wheel, but robot "
            f"{robot.name!r} has none for wheel(s) {', '.join(map(str, missing))} (add [motor])"
        )


def _resolve(base: Path, name: str) -> str:
    """A file name of the scenario, relative to the scenario's directory."""
    p = Path(name).expanduser()
    return str(p if p.is_absolute() else base / p)


def _robot(
    table: Mapping[str, Any], given: bool, source: str, base: Path, problems: list[str]
) -> tuple[RobotSpec | None, str | None]:
    """The robot of ``[robot]``: a preset, a file, or inline tables (default: ``thesis``)."""
    from mecanum.io import robot_file

    if not given:
        return preset("thesis"), "thesis"
    refs = [k for k in _ROBOT_REFERENCES if k in table]
    if refs:
        extra = [k for k in table if k not in _ROBOT_REFERENCES]
        if len(refs) > 1 or extra:
            problems.append(
                f'{source}: [robot] give one of preset = "...", file = "..." or the tables '
                f"of a robot file inline, not several; got {', '.join(table)}"
            )
            return None, None
        key = refs[0]
        value = table[key]
        if not isinstance(value, str) or not value:
            problems.append(
                f"{source}: [robot] {key} must be a non-empty string, got {_show(value)}"
            )
            return None, None
        if key == "preset":
            if value not in preset_names():
                problems.append(
                    f"{source}: [robot] preset {value!r} is not a preset "
                    f'(presets: {", ".join(preset_names())}; a robot file is file = "...")'
                )
                return None, None
            return preset(value), value
        path = _resolve(base, value)
        if not Path(path).is_file():
            problems.append(
                f"{source}: [robot] file {value!r}: no such robot file ({path}; relative to "
                "the scenario file's directory)"
            )
            return None, None
        try:
            return robot_file.load_robot(Path(path)), path
        except InputError as exc:
            problems.extend(_lines(exc))
            return None, None
    inline = dict(table)
    inline.setdefault("schema_version", SCHEMA_VERSION)
    try:
        return robot_file.robot_from_dict(inline, source=f"{source}: [robot]"), None
    except InputError as exc:
        problems.extend(_lines(exc))
        return None, None


def _trailer(
    table: Mapping[str, Any],
    given: bool,
    kind: str | None,
    source: str,
    base: Path,
    problems: list[str],
    report: Callable[[str], None],
) -> tuple[TrailerSpec | None, str | None]:
    """The trailer of ``[trailer]`` (a file or the keys of a trailer file's [trailer])."""
    from mecanum.io import trailer_file

    needs = kind in ("trailer", "towing")
    if not given:
        if needs:
            report(
                f'[trailer] is missing: analysis {kind!r} needs a trailer (file = "...", or the '
                "keys of a trailer file's [trailer] table: rod_length_m, half_track_m, ...)"
            )
        return None, None
    if kind is not None and not needs:
        report(f"[trailer] is given but analysis {kind!r} has no trailer (drop it)")
        return None, None
    if "file" in table:
        if len(table) > 1:
            report(
                '[trailer] give file = "..." or the trailer\'s keys inline, not both; got '
                + ", ".join(table)
            )
            return None, None
        value = table["file"]
        if not isinstance(value, str) or not value:
            report(f"[trailer] file must be a non-empty string, got {_show(value)}")
            return None, None
        path = _resolve(base, value)
        if not Path(path).is_file():
            report(
                f"[trailer] file {value!r}: no such trailer file ({path}; relative to the "
                "scenario file's directory)"
            )
            return None, None
        try:
            return trailer_file.load_trailer(path), path
        except InputError as exc:
            problems.extend(_lines(exc))
            return None, None
    try:
        spec = trailer_file.trailer_from_dict(
            {"schema_version": SCHEMA_VERSION, "trailer": dict(table)},
            source=f"{source}: [trailer]",
        )
    except InputError as exc:
        problems.extend(line.replace("[trailer]: trailer.", "[trailer] ") for line in _lines(exc))
        return None, None
    return spec, None


def _lines(exc: BaseException) -> list[str]:
    found = getattr(exc, "problems", None)
    return [str(p) for p in found] if found else str(exc).splitlines()


# -- [analysis] ------------------------------------------------------------------------------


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
