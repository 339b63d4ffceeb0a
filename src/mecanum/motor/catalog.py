"""The motor catalog: common competition and research motors from their datasheets.

Each preset is a :class:`~mecanum.motor.MotorSpec` built from the figures its maker
publishes, and names the source of every figure. This module is the one place of those
figures (``mecanum.motor.REV_NEO`` and ``MAXON_DCX16S`` are these entries).

Most makers publish four figures at the nominal voltage U_n: the free speed ω_f with its
free current I_f, and the stall torque τ_s with its stall current I_s. The DC-motor model
of :mod:`mecanum.motor` follows from them as WPILib's ``DCMotor`` derives it::

    R_a = U_n / I_s,    k_t = τ_s / I_s,    k_e = (U_n − I_f R_a) / ω_f

so the model gives back the stall torque exactly and the free speed at the free current.
A gearmotor sold as one unit (goBILDA Yellow Jacket) is published at its output shaft; its
preset is the motor at the motor shaft with its gear ratio N, k_t and k_e taken as the
output figures divided by N, so that the gearbox losses the maker measured stay in k_t
(efficiency 1, the stall torque at the output exactly the datasheet's).

``[motor] preset = "NAME"`` in a robot file selects one (``docs/formats.md``); keys given
beside it (``gear_ratio``, ``efficiency``, ``max_current_A``, ``max_speed_rad_s``) replace
the preset's, ``gear_ratio`` being the whole ratio from motor to wheel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecanum.errors import ConfigError
from mecanum.motor import MotorSpec

__all__ = [
    "MAXON_DCX16S",
    "MOTOR_PRESETS",
    "REV_NEO",
    "MotorPreset",
    "motor_preset",
    "motor_preset_names",
]

_RPM = 2.0 * math.pi / 60.0
#: 1 kg·cm of torque (goBILDA's unit) in N·m: 9.80665 N × 0.01 m.
_KG_CM = 0.0980665


@dataclass(frozen=True, slots=True)
class MotorPreset:
    """One motor of the catalog.

    Attributes
    ----------
    name : str
        The preset's name in robot files (``preset = "neo"``).
    title : str
        The motor as its maker names it, with the part number.
    spec : MotorSpec
        The model.
    source : str
        Where each figure comes from.
    figures : str
        The figures as published, in the maker's units.
    """

    name: str
    title: str
    spec: MotorSpec
    source: str
    figures: str


def _free_stall(
    voltage: float,
    free_speed_rpm: float,
    free_current: float,
    stall_torque: float,
    stall_current: float,
    gear_ratio: float = 1.0,
) -> MotorSpec:
    """The model of a motor published by free speed/current and stall torque/current.

    Figures at the output shaft of a gearmotor of ratio ``gear_ratio`` (free speed in rpm
    at the output, stall torque in N·m at the output).
    """
    resistance = voltage / stall_current
    return MotorSpec(
        nominal_voltage=voltage,
        resistance=resistance,
        torque_constant=stall_torque / stall_current / gear_ratio,
        back_emf_constant=(voltage - free_current * resistance)
        / (free_speed_rpm * _RPM)
        / gear_ratio,
        gear_ratio=gear_ratio,
    )


#: Maxon DCX 16 S, 6 V winding, as quoted in thesis section 2.5.
MAXON_DCX16S = MotorSpec(
    nominal_voltage=6.0,
    nominal_torque=4.04e-3,
    nominal_speed=506.8,
    stall_torque=10.5e-3,
)

#: REV Robotics NEO brushless motor (REV-21-1650), from its datasheet at 12 V: free speed
#: 5676 rpm at 1.8 A free current, stall torque 2.6 N·m at 105 A. R_a = 12 V / 105 A;
#: k_t = 2.6 N·m / 105 A; k_e from the free speed after the resistive drop of the free
#: current, (12 V − 1.8 A·R_a) / 594.4 rad/s. No gearbox (give ``gear_ratio`` with
#: ``dataclasses.replace``).
REV_NEO = MotorSpec(
    nominal_voltage=12.0,
    resistance=12.0 / 105.0,
    torque_constant=2.6 / 105.0,
    back_emf_constant=(12.0 - 1.8 * 12.0 / 105.0) / (5676.0 * 2.0 * math.pi / 60.0),
)

#: When the sources below were read (or, for a maker's page that could not be reached, when
#: the figures were checked against the independent transcriptions named).
_READ = "read 2026-12-25"
#: WPILib's DCMotor factories (robotpy-wpimath 2026.2.2) carry the same four figures of
#: every FRC motor below; tests/motor/test_motor_catalog.py checks R, k_t and k_v against
#: them to round-off.
_WPILIB = "WPILib wpimath DCMotor.{factory} (robotpy-wpimath 2026.2.2), the same figures"

_GOBILDA_SOURCE = (
    "goBILDA, 5203 Series Yellow Jacket Planetary Gear Motor product page of 5203-2402-{part} "
    "(https://www.gobilda.com/5203-series-yellow-jacket-planetary-gear-motor-{slug}/): "
    "no-load speed and stall torque at the output shaft, no-load current 0.25 A and stall "
    "current 9.2 A at 12 VDC. The page itself was not reachable here; its figures as "
    "transcribed in the public FTC code base ftc17191/FTCLayer "
    "(ftclayer/src/main/java/org/ftc17191/ftclayer/hardware/motors/gobilda/YellowJacket.java, "
    "the 5202 series: the same motor and gearbox) and in two more FTC motor tables agree on "
    "every figure used, " + _READ + ". The exact ratio: goBILDA's stages of "
    "1 + 46/17 and 1 + 46/11, confirmed by the encoder counts goBILDA gives at the output "
    "(28 × ratio: 537.7 for 19.2:1)"
)
# (ratio as sold, exact ratio of its planetary stages 1 + 46/17 and 1 + 46/11, free rpm at
# the output, stall torque kg·cm at the output, part-number suffix). 26.9:1 (223 rpm) was
# 33.1 kg·cm before 2026-12-25, a figure of no source: goBILDA gives 38.0 kg·cm (3.73 N·m).
_YELLOW_JACKET = (
    ("3.7", (1 + 46 / 17), 1620.0, 5.4, "0003"),
    ("5.2", (1 + 46 / 11), 1150.0, 7.9, "0005"),
    ("13.7", (1 + 46 / 17) ** 2, 435.0, 18.7, "0014"),
    ("19.2", (1 + 46 / 17) * (1 + 46 / 11), 312.0, 24.3, "0019"),
    ("26.9", (1 + 46 / 11) ** 2, 223.0, 38.0, "0027"),
    ("50.9", (1 + 46 / 17) ** 3, 117.0, 68.4, "0051"),
    ("71.2", (1 + 46 / 17) ** 2 * (1 + 46 / 11), 84.0, 93.6, "0071"),
    ("99.5", (1 + 46 / 17) * (1 + 46 / 11) ** 2, 60.0, 133.2, "0100"),
    ("139", (1 + 46 / 11) ** 3, 43.0, 185.0, "0139"),
    ("188", (1 + 46 / 17) ** 4, 30.0, 250.0, "0188"),
)


def _catalog() -> dict[str, MotorPreset]:
    entries = [
        MotorPreset(
            "neo",
            "REV Robotics NEO Brushless Motor (REV-21-1650)",
            REV_NEO,
            "REV Robotics, NEO Brushless Motor (REV-21-1650) product page and motor curve at "
            "12 V (https://www.revrobotics.com/rev-21-1650/); "
            + _WPILIB.format(factory="NEO")
            + ", "
            + _READ,
            "12 V; free speed 5676 rpm at 1.8 A; stall torque 2.6 N·m at 105 A",
        ),
        MotorPreset(
            "neo-vortex",
            "REV Robotics NEO Vortex (REV-21-1652)",
            _free_stall(12.0, 6784.0, 3.6, 3.6, 211.0),
            "REV Robotics, NEO Vortex (REV-21-1652) specifications, empirical motor curve at "
            "12 V (https://www.revrobotics.com/rev-21-1652/); "
            + _WPILIB.format(factory="neoVortex")
            + " (its free current 3.615 A, REV's 3.6 A), "
            + _READ,
            "12 V; free speed 6784 rpm at 3.6 A; stall torque 3.6 N·m at 211 A",
        ),
        MotorPreset(
            "kraken-x60",
            "WCP Kraken X60 (WCP-0940), trapezoidal commutation",
            _free_stall(12.0, 6000.0, 2.0, 7.09, 366.0),
            "West Coast Products, Kraken X60 (WCP-0940) motor performance table, trapezoidal "
            "commutation at 12 V (https://wcproducts.com/products/kraken); "
            + _WPILIB.format(factory="krakenX60")
            + ", "
            + _READ,
            "12 V; free speed 6000 rpm at 2 A; stall torque 7.09 N·m at 366 A",
        ),
        MotorPreset(
            "kraken-x60-foc",
            "WCP Kraken X60 (WCP-0940), field-oriented control",
            _free_stall(12.0, 5800.0, 2.0, 9.37, 483.0),
            "West Coast Products, Kraken X60 (WCP-0940) motor performance table, FOC at 12 V "
            "(https://wcproducts.com/products/kraken); "
            + _WPILIB.format(factory="krakenX60FOC")
            + ", "
            + _READ,
            "12 V; free speed 5800 rpm at 2 A; stall torque 9.37 N·m at 483 A",
        ),
        MotorPreset(
            "falcon-500",
            "CTR Electronics Falcon 500 (217-6515), trapezoidal commutation",
            _free_stall(12.0, 6380.0, 1.5, 4.69, 257.0),
            "VEX Robotics / CTR Electronics, Falcon 500 (217-6515) motor curve, trapezoidal "
            "commutation at 12 V (https://www.vexrobotics.com/217-6515.html); "
            + _WPILIB.format(factory="falcon500")
            + ", "
            + _READ,
            "12 V; free speed 6380 rpm at 1.5 A; stall torque 4.69 N·m at 257 A",
        ),
        MotorPreset(
            "falcon-500-foc",
            "CTR Electronics Falcon 500 (217-6515), field-oriented control",
            _free_stall(12.0, 6080.0, 1.5, 5.84, 304.0),
            "CTR Electronics, Falcon 500 FOC motor curve at 12 V (Phoenix Pro FOC figures, "
            "https://www.vexrobotics.com/217-6515.html); "
            + _WPILIB.format(factory="falcon500FOC")
            + ", "
            + _READ,
            "12 V; free speed 6080 rpm at 1.5 A; stall torque 5.84 N·m at 304 A",
        ),
        MotorPreset(
            "cim",
            "CIM motor (AndyMark am-0255)",
            _free_stall(12.0, 5310.0, 2.7, 2.42, 133.0),
            "AndyMark, CIM Motor (am-0255) specifications at 12 V "
            "(https://www.andymark.com/products/2-5-in-cim-motor), the FIRST FR801-001 motor "
            "specification (343.4 oz·in = 2.42 N·m); "
            + _WPILIB.format(factory="CIM")
            + ", "
            + _READ,
            "12 V; free speed 5310 rpm at 2.7 A; stall torque 2.42 N·m at 133 A",
        ),
        MotorPreset(
            "rev-hd-hex",
            "REV Robotics HD Hex Motor, bare motor (no gearbox)",
            _free_stall(12.0, 6000.0, 0.4, 0.105, 8.5),
            "REV Robotics, HD Hex Motor (REV-41-1291) specifications, bare motor at 12 V "
            "(https://www.revrobotics.com/rev-41-1291/). Free speed 6000 rpm: REV's own "
            "encoder page (https://docs.revrobotics.com/duo-control/sensors/encoders/"
            "motor-based-encoders, table 'HD Hex Motor Reduction', bare motor), "
            + _READ
            + "; stall torque, stall and free current: REV's product page figures, not "
            "reachable here, as transcribed in a public FTC motor table, "
            + _READ
            + " (a JavaScript FTC simulator's motor table, entry 'rev-hdhex', the one "
            "transcription found; the previous entry had the same figures)",
            "12 V; free speed 6000 rpm at 0.4 A; stall torque 0.105 N·m at 8.5 A",
        ),
        MotorPreset(
            "maxon-dcx16s",
            "Maxon DCX 16 S, 6 V winding (the thesis' motor)",
            MAXON_DCX16S,
            "thesis §2.5, quoting the Maxon DCX 16 S datasheet (units corrected, ERRATA S7)",
            "6 V; nominal torque 4.04 mN·m at 506.8 rad/s; stall torque 10.5 mN·m",
        ),
    ]
    for ratio, exact, rpm, kg_cm, part in _YELLOW_JACKET:
        slug = (f"{ratio.replace('.', '-')}-1-ratio-24mm-length-8mm-rex-shaft-{rpm:g}-rpm-"
                "3-3-5v-encoder")  # fmt: skip
        entries.append(MotorPreset(
            f"yellow-jacket-{ratio}",
            f"goBILDA 5203 Series Yellow Jacket, {ratio}:1 (5203-2402-{part})",
            _free_stall(12.0, rpm, 0.25, kg_cm * _KG_CM, 9.2, gear_ratio=exact),
            _GOBILDA_SOURCE.format(part=part, slug=slug),
            f"12 V; {rpm:g} rpm and {kg_cm:g} kg·cm at the output; 0.25 A free, 9.2 A stall; "
            f"ratio {exact:.4f}:1"))  # fmt: skip
    return {e.name: e for e in entries}


#: Every motor preset by name, in the order of ``mecanum`` documentation.
MOTOR_PRESETS: dict[str, MotorPreset] = _catalog()


def motor_preset_names() -> tuple[str, ...]:
    """The names :func:`motor_preset` accepts (``[motor] preset = ...``)."""
    return tuple(MOTOR_PRESETS)


def motor_preset(name: str) -> MotorSpec:
    """The motor of a preset name.

    Parameters
    ----------
    name : str
        A name of :func:`motor_preset_names` (``"neo"``, ``"kraken-x60"``, ...).

    Returns
    -------
    MotorSpec

    Raises
    ------
    ConfigError
        For an unknown name, with the close names (and the full list when none is close).

    Examples
    --------
    >>> round(motor_preset("cim").no_load_speed * 60 / (2 * math.pi))  # rpm at 0 A
    5420
    >>> motor_preset("noe")
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: unknown motor preset 'noe' (did you mean 'neo'?)
    """
    try:
        return MOTOR_PRESETS[name].spec
    except (KeyError, TypeError):
        raise ConfigError(unknown_preset_message(name)) from None


def unknown_preset_message(name: object) -> str:
    """``unknown motor preset 'X' (did you mean ...?)``, with the close names or all."""
    import difflib  # for the message only

    close = difflib.get_close_matches(str(name), MOTOR_PRESETS, n=3, cutoff=0.6)
    if close:
        hint = "did you mean " + " or ".join(repr(c) for c in close) + "?"
    else:
        hint = "known: " + ", ".join(MOTOR_PRESETS)
    return f"unknown motor preset {name!r} ({hint})"
