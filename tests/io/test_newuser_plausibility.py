"""Issue 17, item 3: unit slips in a robot file load, with a warning naming file and key."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cli_support import robot_file, run
from mecanum.geometry import preset, preset_names
from mecanum.io.plausibility import plausibility_warnings
from mecanum.io.robot_file import load_robot

THESIS = Path(__file__).parents[1] / "data" / "thesis_robot.toml"


def _slip(tmp_path, old: str, new: str, count: int = 1) -> str:
    text = THESIS.read_text(encoding="utf-8")
    assert old in text
    return robot_file(tmp_path, text.replace(old, new, count))


@pytest.mark.parametrize(
    ("old", "new", "key", "advice"),
    [
        (
            "radius_m = 0.01",
            "radius_m = 50",
            "wheels[1] (front_left): radius_m = 50",
            "millimetres, write radius_m = 0.05",
        ),
        ("mass_kg = 0.8", "mass_kg = 3000", "body: mass_kg = 3000", "grams, write mass_kg = 3"),
        (
            "roller_angle_deg = 45",
            "roller_angle_deg = 1.047",
            "wheels[1] (front_left): roller_angle_deg = 1.047",
            "radians",
        ),
        ("mass_kg = 0.02", "mass_kg = 20", "wheels[1]: mass_kg is more than the chassis'", "grams"),
    ],
)
def test_a_unit_slip_warns_and_still_runs(capsys, tmp_path, old, new, key, advice):
    path = _slip(tmp_path, old, new)
    code, out, err = run(capsys, "layout", "--robot", path)
    assert code == 0 and out  # the value stays allowed
    (line,) = err.splitlines()
    assert line.startswith(f"mecanum: warning: {path}: {key}"), line
    assert advice in line, line


def test_radians_typed_roller_angle_suggests_the_degrees(tmp_path):
    robot = load_robot(_slip(tmp_path, "roller_angle_deg = 45", "roller_angle_deg = 0.7854"))
    (line,) = plausibility_warnings(robot, "r.toml")
    assert line.endswith("write roller_angle_deg = 45")


def test_radians_typed_heading(tmp_path):
    path = _slip(tmp_path, 'name = "front_left"', 'name = "front_left"\nheading_deg = 1.5708')
    (line,) = plausibility_warnings(load_robot(path), "r.toml")
    assert re.search(r"heading_deg = 1\.5708 .* write heading_deg = 90$", line), line


def test_presets_and_shipped_robots_are_plausible():
    root = Path(__file__).parents[2]
    for name in preset_names():
        assert plausibility_warnings(preset(name), name) == []
    files = [*sorted((root / "examples" / "robots").glob("*.toml")), THESIS]
    assert files
    for f in files:
        assert plausibility_warnings(load_robot(f), str(f)) == [], f


def test_a_preset_prints_nothing(capsys):
    code, _, err = run(capsys, "layout", "--robot", "thesis")
    assert code == 0 and err == ""
