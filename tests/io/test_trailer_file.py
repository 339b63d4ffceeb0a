"""Trailer files (DESIGN §5): every error kind, all errors at once, exact round trips, scenarios."""

from __future__ import annotations

import math

import pytest

from mecanum.articulated import TrailerSpec
from mecanum.errors import ConfigError
from mecanum.io.trailer_file import (
    check_scenario,
    load_trailer,
    parse_trailer_toml,
    scenario_of,
    trailer_from_dict,
    trailer_to_dict,
    trailer_to_toml,
)

#: DESIGN §5 verbatim: a template listing every key, roller angles included.
DESIGN_EXAMPLE = """\
schema_version = 1
[trailer]
rod_length_m = 0.30                  # l: from the robot hitch to the trailer centre T
half_track_m = 0.10                  # p: wheel 5 at T + p·e2(θ), wheel 6 at T − p·e2(θ)
wheel_radius_m = 0.0645
wheel_type = "conventional"          # or "mecanum"
roller_angle_deg = [45, -45]         # wheels 5, 6 (mecanum only)
joint = "free"                       # rod–trailer joint: "free", or "fixed" (rod ⟂ trailer axle, β = θ)
"""  # noqa: E501

MECANUM = """\
schema_version = 1
[trailer]
rod_length_m = 0.3
half_track_m = 0.1
wheel_radius_m = 0.0645
wheel_type = "mecanum"
roller_angle_deg = [45, -45]
joint = "fixed"
"""


def problems_of(text: str, source: str = "t.toml") -> tuple[str, ...]:
    with pytest.raises(ConfigError) as info:
        parse_trailer_toml(text, source=source)
    return info.value.problems


def test_the_design_example():
    """The DESIGN §5 sample, as written, gives roller angles to conventional wheels: one clear
    error; without that line it is scenario 1 with the TR11 values."""
    assert problems_of(DESIGN_EXAMPLE) == (
        't.toml: trailer.roller_angle_deg is given but wheel_type is "conventional": '
        'conventional wheels have no rollers (remove it, or set wheel_type = "mecanum")',
    )
    spec = parse_trailer_toml(
        DESIGN_EXAMPLE.replace("roller_angle_deg", "# roller_angle_deg"), source="t.toml"
    )
    assert spec == TrailerSpec(
        rod_length=0.3, half_track=0.1, wheel_radius=0.0645, wheel_type="conventional", joint="free"
    )
    assert scenario_of(spec) == 1
    mecanum = parse_trailer_toml(
        DESIGN_EXAMPLE.replace('"conventional"', '"mecanum"'), source="t.toml"
    )
    assert mecanum.roller_angles == (math.pi / 4, -math.pi / 4) and mecanum.scenario == 3


def test_load_from_a_file(tmp_path):
    path = tmp_path / "trailer.toml"
    path.write_text(MECANUM, encoding="utf-8")
    spec = load_trailer(path)
    assert (spec.scenario, spec.joint, spec.rod_length) == (4, "fixed", 0.3)
    assert load_trailer(str(path)) == spec


def test_file_problems(tmp_path):
    with pytest.raises(ConfigError, match=r"no-such\.toml: no such trailer file"):
        load_trailer(tmp_path / "no-such.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_trailer(tmp_path)
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"schema_version = 1 # \xe9\n")
    with pytest.raises(ConfigError, match="not a UTF-8 text file"):
        load_trailer(bad)


def test_toml_syntax_error_names_the_line():
    assert problems_of("schema_version = 1\n[trailer\n")[0].startswith(
        "t.toml: line 2: TOML syntax error:"
    )


def test_missing_key():
    text = MECANUM.replace("half_track_m = 0.1\n", "")
    assert problems_of(text) == (
        "t.toml: trailer.half_track_m is missing (p, half the distance between the trailer "
        "wheels [m])",
    )


def test_unknown_key_with_a_suggestion():
    text = MECANUM.replace("rod_length_m", "rod_lenght_m")
    found = problems_of(text)
    assert found[0].startswith(
        "t.toml: trailer: unknown key 'rod_lenght_m' (did you mean "
        "'rod_length_m'? known: rod_length_m, half_track_m,"
    )
    assert found[1].startswith("t.toml: trailer.rod_length_m is missing")
    assert problems_of("schema_version = 1\nname = 'x'\n" + MECANUM[19:])[0].startswith(
        "t.toml: unknown top-level key 'name'"
    )


def test_mecanum_without_roller_angles():
    text = MECANUM.replace("roller_angle_deg = [45, -45]\n", "")
    assert problems_of(text) == (
        't.toml: trailer.roller_angle_deg is missing: wheel_type "mecanum" needs the roller '
        "angles [δ5, δ6]",
    )


def test_impossible_values():
    text = (
        MECANUM.replace("0.3", "-0.3").replace("[45, -45]", "[45, 180]")
        + "hitch_angle_limit_deg = 200\nmass_kg = 0\n"
    )
    assert problems_of(text) == (
        "t.toml: trailer.rod_length_m must be > 0, got -0.3",
        "t.toml: trailer.roller_angle_deg[2] (δ6) = 180 makes the wheel unable to drive or be "
        "driven (sin δ = 0: rollers parallel to the axle); Mecanum wheels use ±45, omni wheels 90",
        "t.toml: trailer.hitch_angle_limit_deg must be in (0, 180], got 200",
        "t.toml: trailer.mass_kg must be > 0, got 0.0",
    )


def test_wrong_types_all_at_once():
    text = """\
schema_version = 1
[trailer]
rod_length_m = "0.3"
half_track_m = true
wheel_radius_m = 0.0645
wheel_type = "tracked"
roller_angle_deg = [45]
joint = 1
robot_hitch_x_m = "behind"
rod_mass_kg = nan
"""
    assert problems_of(text) == (
        "t.toml: trailer.rod_length_m must be a number, got '0.3' (a string)",
        "t.toml: trailer.half_track_m must be a number, got true (a boolean)",
        't.toml: trailer.wheel_type must be "conventional" or "mecanum", got \'tracked\' '
        "(a string)",
        't.toml: trailer.joint must be "free" or "fixed", got 1',
        "t.toml: trailer.roller_angle_deg must be an array of two angles [δ5, δ6] in degrees, "
        "got [45]",
        "t.toml: trailer.robot_hitch_x_m must be a number, got 'behind' (a string)",
        "t.toml: trailer.rod_mass_kg must be finite, got nan",
    )


def test_schema_and_tables():
    assert problems_of(MECANUM.replace("schema_version = 1\n", "")) == (
        "t.toml: schema_version is missing (expected schema_version = 1)",
    )
    assert problems_of(MECANUM.replace("schema_version = 1", "schema_version = 2")) == (
        "t.toml: schema_version must be 1, got 2 (this mecanum reads schema 1 only)",
    )
    assert problems_of("schema_version = 1\n") == (
        "t.toml: [trailer] is missing: the table with rod_length_m, half_track_m, "
        "wheel_radius_m, wheel_type, joint",
    )
    assert problems_of("schema_version = 1\ntrailer = 3\n") == (
        "t.toml: trailer must be a table ([trailer]), got 3",
    )


def full_spec() -> TrailerSpec:
    return TrailerSpec(
        rod_length=0.35,
        half_track=0.12,
        wheel_radius=0.05,
        wheel_type="mecanum",
        roller_angles=(math.radians(30.0), math.radians(-60.0)),
        joint="free",
        robot_hitch=(-0.13, 0.01),
        trailer_hitch=0.04,
        hitch_angle_limit=math.radians(75.0),
        rod_mass=0.1,
        rod_inertia=1e-3,
        mass=0.8,
        inertia=6e-3,
        wheel_inertia_axle=2e-4,
    )


@pytest.mark.parametrize(
    "spec",
    [
        full_spec(),
        TrailerSpec(
            rod_length=0.3,
            half_track=0.1,
            wheel_radius=0.0645,
            wheel_type="conventional",
            joint="fixed",
        ),
        TrailerSpec(
            rod_length=1 / 3,
            half_track=0.1,
            wheel_radius=0.0645,
            wheel_type="mecanum",
            roller_angles=(0.123456789, -1.0),
            joint="fixed",
        ),
    ],
    ids=["every key", "defaults", "radians"],
)
def test_round_trip_is_exact(spec):
    text = trailer_to_toml(spec)
    assert parse_trailer_toml(text, source="t.toml") == spec
    assert trailer_from_dict(trailer_to_dict(spec)) == spec


def test_optional_keys_written_only_when_given():
    table = trailer_to_dict(full_spec())["trailer"]
    assert list(table) == [
        "rod_length_m",
        "half_track_m",
        "wheel_radius_m",
        "wheel_type",
        "roller_angle_deg",
        "joint",
        "robot_hitch_x_m",
        "robot_hitch_y_m",
        "trailer_hitch_m",
        "hitch_angle_limit_deg",
        "rod_mass_kg",
        "rod_inertia_kg_m2",
        "wheel_inertia_axle_kg_m2",
        "mass_kg",
        "inertia_kg_m2",
    ]
    assert table["roller_angle_deg"] == [30.0, -60.0] and table["hitch_angle_limit_deg"] == 75.0


def test_scenario_given_on_the_command_line():
    spec = parse_trailer_toml(MECANUM, source="t.toml")
    assert check_scenario(spec, None) == 4
    assert check_scenario(spec, 4, source="t.toml") == 4
    with pytest.raises(ConfigError) as info:
        check_scenario(spec, 2, source="t.toml")
    assert str(info.value) == (
        "--scenario 2 (conventional wheels, fixed joint) disagrees with t.toml: wheel_type = "
        '"mecanum", joint = "fixed" is scenario 4 (Mecanum wheels, fixed joint)'
    )
    assert isinstance(info.value, ValueError)  # an input error: exit 2
    for bad in (0, 5, "1", True):
        with pytest.raises(ConfigError, match="--scenario must be 1, 2, 3 or 4"):
            check_scenario(spec, bad)
