"""The motor catalog: each preset against WPILib's DCMotor, the datasheets' own figures, the
robot file's ``preset`` key and its bad inputs."""

from __future__ import annotations

import dataclasses
import math

import pytest

from cli_support import assert_input_error, robot_file
from mecanum.errors import ConfigError
from mecanum.io.robot_file import parse_robot_toml, robot_to_toml
from mecanum.motor import MAXON_DCX16S, REV_NEO, motor_preset, motor_preset_names
from mecanum.motor.catalog import MOTOR_PRESETS

RPM = 2 * math.pi / 60
#: The model reproduces its defining figures up to round-off.
EXACT = 1e-12

#: WPILib's DCMotor factory of each FRC preset (robotpy-wpimath, the yardstick).
WPILIB = {"neo": "NEO", "neo-vortex": "neoVortex", "kraken-x60": "krakenX60",
          "kraken-x60-foc": "krakenX60FOC", "falcon-500": "falcon500",
          "falcon-500-foc": "falcon500FOC", "cim": "CIM"}  # fmt: skip


@pytest.mark.parametrize("name", sorted(WPILIB))
def test_frc_motors_match_wpilibs_dcmotor(name):
    """R, k_t and the speed constant equal WPILib's DCMotor of the same motor."""
    plant = pytest.importorskip("wpimath.system.plant")
    ref = getattr(plant.DCMotor, WPILIB[name])(1)
    m = motor_preset(name)
    assert m.resistance == pytest.approx(ref.R, rel=EXACT)
    assert m.torque_constant == pytest.approx(ref.Kt, rel=EXACT)
    # WPILib's Vortex uses a free current of 3.615 A; REV's sheet says 3.6 A: 1e-4 apart.
    tol = 2e-4 if name == "neo-vortex" else EXACT
    assert 1 / m.back_emf_constant == pytest.approx(ref.Kv, rel=tol)


@pytest.mark.parametrize("name", sorted(MOTOR_PRESETS))
def test_every_preset_gives_back_its_stall_torque_and_names_its_source(name):
    entry = MOTOR_PRESETS[name]
    m = entry.spec
    assert entry.source and entry.figures and entry.title
    stall = m.wheel_torque(m.nominal_voltage, 0.0)  # at the output shaft
    if m.form == "datasheet":
        assert stall == pytest.approx(m.stall_torque, rel=EXACT)
    else:
        figures = entry.figures
        if "kg·cm" in figures:
            kg_cm = float(figures.split(" rpm and ")[1].split(" kg·cm")[0])
            assert stall == pytest.approx(kg_cm * 0.0980665, rel=EXACT)
        else:
            nm = float(figures.split("stall torque ")[1].split(" N·m")[0])
            assert stall == pytest.approx(nm, rel=EXACT)


def test_free_speed_at_the_free_current():
    """NEO: at 12 V and 1.8 A the model turns at 5676 rpm (the datasheet's free speed)."""
    m = motor_preset("neo")
    omega = (12.0 - 1.8 * m.resistance) / m.back_emf_constant
    assert omega / RPM == pytest.approx(5676.0, rel=EXACT)
    # a Yellow Jacket 19.2:1: 312 rpm at the output at 0.25 A
    yj = motor_preset("yellow-jacket-19.2")
    out = (12.0 - 0.25 * yj.resistance) / yj.back_emf_constant / yj.gear_ratio
    assert out / RPM == pytest.approx(312.0, rel=EXACT)
    assert yj.gear_ratio * 28 == pytest.approx(537.7, abs=0.05)  # goBILDA's 537.7 counts/rev


def test_the_named_motors_are_the_catalog_entries():
    assert motor_preset("neo") is REV_NEO
    assert motor_preset("maxon-dcx16s") is MAXON_DCX16S
    assert REV_NEO.resistance == 12.0 / 105.0 and REV_NEO.torque_constant == 2.6 / 105.0
    assert set(motor_preset_names()) >= {"neo", "neo-vortex", "kraken-x60", "falcon-500",
                                         "cim", "rev-hd-hex", "maxon-dcx16s",
                                         "yellow-jacket-19.2"}  # fmt: skip


def test_unknown_preset_names_the_close_ones():
    with pytest.raises(ConfigError, match=r"did you mean 'kraken-x60'"):
        motor_preset("kraken-x6")
    with pytest.raises(ConfigError, match="known: neo, neo-vortex"):
        motor_preset("zzz")


_ROBOT = """schema_version = 1
name = "p"
[[wheels]]
name = "a"
x_m = 0.2
y_m = 0.2
radius_m = 0.05
roller_angle_deg = 45
[[wheels]]
name = "b"
x_m = 0.2
y_m = -0.2
radius_m = 0.05
roller_angle_deg = -45
[[wheels]]
name = "c"
x_m = -0.2
y_m = 0.0
radius_m = 0.05
roller_angle_deg = 90
[motor]
"""


def test_robot_file_preset_with_overrides():
    robot = parse_robot_toml(_ROBOT + 'preset = "neo"\ngear_ratio = 12.0\nefficiency = 0.9\n',
                             source="r.toml")  # fmt: skip
    assert robot.motor == dataclasses.replace(REV_NEO, gear_ratio=12.0, efficiency=0.9)
    # written back as the electrical constants, read back equal
    assert parse_robot_toml(robot_to_toml(robot), source="back.toml") == robot


def test_robot_file_gearmotor_preset_keeps_its_gearbox_unless_overridden():
    robot = parse_robot_toml(_ROBOT + 'preset = "yellow-jacket-19.2"\n', source="r.toml")
    assert robot.motor.gear_ratio == pytest.approx(19.2032, abs=1e-4)


@pytest.mark.parametrize(
    ("extra", "expect"),
    [
        ('preset = "noe"\n', "motor.preset: unknown motor preset 'noe' (did you mean 'neo'?)"),
        ('preset = 3\n', "motor.preset must be a string, got 3"),
        ('preset = "neo"\nstall_torque_Nm = 2.0\n', "give either preset or the motor's own "
         "values, not both; got preset and stall_torque_Nm"),
        ('preset = "neo"\ngear_ratio = -2.0\n', "motor.gear_ratio must be > 0, got -2.0"),
    ],
)  # fmt: skip
def test_bad_presets_are_input_errors(capsys, tmp_path, extra, expect):
    path = robot_file(tmp_path, _ROBOT + extra)
    out = tmp_path / "o.csv"
    assert_input_error(
        capsys,
        tmp_path,
        "inverse",
        "--robot",
        path,
        "--x",
        "t",
        "--y",
        "0",
        "--t-end",
        "1",
        "--dt",
        "0.5",
        "--out",
        str(out),
        expect=expect,
    )
