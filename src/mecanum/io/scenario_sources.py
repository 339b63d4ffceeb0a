"""The robot and the trailer a scenario names: a preset, a file or inline tables, checked.

``[robot]`` and ``[trailer]`` of a scenario file (``docs/scenarios.md``): files are
relative to the scenario file's directory; the problems of a robot or trailer file are
placed in the scenario's messages.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from mecanum.articulated import TrailerSpec
from mecanum.errors import InputError
from mecanum.geometry import RobotSpec, preset, preset_names
from mecanum.io._toml import show as _show
from mecanum.io.scenario_spec import _ROBOT_REFERENCES, SCHEMA_VERSION, OutputsSpec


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
