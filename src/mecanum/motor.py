"""DC motors with an optional gearbox: from the datasheet or from the electrical constants.

A permanent-magnet DC motor is stored by its electrical constants — armature
resistance R_a, torque constant k_t, back-EMF constant k_e, nominal voltage
U_n — and a gearbox of ratio N (motor turns per wheel turn) and efficiency η.
At motor-shaft speed ω = N φ̇ and voltage U it draws ``I = (U − k_e ω) / R_a``
and gives ``M = k_t I``, i.e. the thesis' (section 2.5) ``M = C_u U − C_v ω``
with::

    C_u = k_t / R_a                          [N·m/V]
    C_v = k_t k_e / R_a                      [N·m·s/rad]

The wheel sees ``M_w = η N M = η N (C_u U − C_v N φ̇)``.

A motor may also be given by four datasheet values, as the thesis does: the
nominal voltage U_n, the nominal torque M_n at the nominal speed ω_n, and the
stall torque M_stall at U_n. The thesis takes ``C_u = M_stall / U_n`` and
``C_v = (M_stall − M_n) / ω_n``; with the units right (the thesis prints
C_u = 1.75 N/V and C_v = 0.013 N·s for the Maxon DCX 16 S; the values are
1.75e-3 N·m/V and 1.2747e-5 N·m·s/rad, ``ERRATA.md`` S7) the electrical
constants follow as ``k_e = C_v / C_u``, ``k_t = k_e`` (SI units, no losses) and
``R_a = k_t / C_u``: for the DCX 16 S k_e = 7.284e-3 V·s/rad, R_a = 4.16 Ω and a
no-load speed U_n / k_e = 823.7 rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mecanum._validation import check_positive
from mecanum.errors import ConfigError

if TYPE_CHECKING:
    from mecanum.geometry import RobotSpec

__all__ = ["COULOMB_SMOOTHING", "MAXON_DCX16S", "DriveFriction", "DriveGains", "MotorSpec"]

#: Default smoothing rate ω_s [rad/s] of the Coulomb friction tanh(φ̇/ω_s): the friction
#: torque reaches 76 % of its value at 1 rad/s, a few encoder counts per second.
COULOMB_SMOOTHING = 1.0

# The datasheet values that define a motor besides U_n: keyword → robot-file key.
_DATASHEET_KEYS = {
    "nominal_torque": "nominal_torque_Nm",
    "nominal_speed": "nominal_speed_rad_s",
    "stall_torque": "stall_torque_Nm",
}
# The electrical constants that define a motor besides U_n (k_e is optional, default k_t).
_ELECTRICAL_KEYS = {"resistance": "resistance_ohm", "torque_constant": "torque_constant_Nm_A"}

_EITHER = (
    "give a motor either by its datasheet values (nominal_torque_Nm, nominal_speed_rad_s, "
    "stall_torque_Nm) or by its electrical constants (resistance_ohm, torque_constant_Nm_A, "
    "optional back_emf_constant_V_s_rad)"
)


def _datasheet_problems(
    nominal_torque: float | None, nominal_speed: float | None, stall_torque: float | None
) -> list[str]:
    """Problems of the datasheet values (each named by its robot-file key)."""
    problems: list[str] = []
    values = {"nominal_torque": nominal_torque, "nominal_speed": nominal_speed,
              "stall_torque": stall_torque}  # fmt: skip
    for key, value in values.items():
        if value is None:
            problems.append(
                f"{_DATASHEET_KEYS[key]} is missing (a motor given by its datasheet needs "
                "nominal_torque_Nm, nominal_speed_rad_s and stall_torque_Nm)"
            )
        else:
            problems += check_positive(_DATASHEET_KEYS[key], value)
    if not problems and stall_torque <= nominal_torque:
        problems.append(
            f"stall_torque_Nm must be > nominal_torque_Nm ({nominal_torque}), got {stall_torque}"
        )
    return problems


def _from_datasheet(
    nominal_voltage: float, nominal_torque: float, nominal_speed: float, stall_torque: float
) -> tuple[float, float, float]:
    """(R_a, k_t, k_e) from valid datasheet values (thesis §2.5, units of ERRATA S7)."""
    cu = stall_torque / nominal_voltage
    cv = (stall_torque - nominal_torque) / nominal_speed
    ke = cv / cu
    kt = ke
    return kt / cu, kt, ke


@dataclass(frozen=True, slots=True, init=False)
class MotorSpec:
    """A DC motor with an optional gearbox, from its datasheet or its electrical constants.

    Give ``nominal_voltage`` and either the datasheet values (``nominal_torque``,
    ``nominal_speed``, ``stall_torque``) or the electrical constants
    (``resistance``, ``torque_constant``, optional ``back_emf_constant``). The
    stored, canonical values are the electrical constants; datasheet values, when
    given, are kept as given (a robot file written back shows them), else they are
    None. :meth:`from_datasheet` and :meth:`from_electrical` say the form by name.

    Parameters
    ----------
    nominal_voltage : float
        U_n [V], > 0.
    nominal_torque : float, optional
        M_n, motor-shaft torque at the nominal point [N·m], > 0 (datasheet form).
    nominal_speed : float, optional
        ω_n, motor-shaft speed at the nominal point [rad/s], > 0 (datasheet form).
    stall_torque : float, optional
        M_stall, starting (stall) torque at U_n [N·m], > nominal_torque (datasheet form).
    resistance : float, optional
        R_a, armature resistance [Ω], > 0 (electrical form).
    torque_constant : float, optional
        k_t [N·m/A], > 0 (electrical form).
    back_emf_constant : float, optional
        k_e [V·s/rad], > 0; default k_t (equal in SI units for an ideal motor).
    gear_ratio : float, default 1
        N, motor turns per wheel turn, > 0.
    efficiency : float, default 1
        η of the gearbox, in (0, 1].
    max_current : float or None, default None
        Largest permissible armature current [A], > 0 (stored and checked only).
    max_speed : float or None, default None
        Largest permissible motor-shaft speed [rad/s], > 0 (stored and checked only).

    Attributes
    ----------
    resistance, torque_constant, back_emf_constant : float
        R_a [Ω], k_t [N·m/A], k_e [V·s/rad], whichever form was given.
    nominal_torque, nominal_speed, stall_torque : float or None
        The datasheet values, None for a motor given by electrical constants.

    Raises
    ------
    ConfigError
        Listing every invalid value, naming it by its robot-file key
        (``stall_torque_Nm must be > nominal_torque_Nm (...)``); for a mix of the two
        forms, or neither.

    Notes
    -----
    From datasheet values (thesis §2.5, units of ``ERRATA.md`` S7):
    C_u = M_stall/U_n, C_v = (M_stall − M_n)/ω_n, k_e = C_v/C_u, k_t = k_e,
    R_a = k_t/C_u; C_u and C_v computed back from R_a, k_t, k_e equal the datasheet's to
    round-off (an ulp). ``dataclasses.replace`` works when the values it passes on agree:
    changing ``gear_ratio``, ``efficiency`` or the limits of either form, or any
    electrical constant of an electrical motor.

    Examples
    --------
    >>> round(MAXON_DCX16S.torque_constant_per_volt, 6), round(MAXON_DCX16S.speed_constant, 10)
    (0.00175, 1.27466e-05)
    >>> round(MAXON_DCX16S.back_emf_constant, 7), round(MAXON_DCX16S.resistance, 3)
    (0.0072838, 4.162)
    >>> m = MotorSpec.from_electrical(resistance=4.0, torque_constant=0.007, nominal_voltage=6.0)
    >>> m.back_emf_constant, m.stall_torque
    (0.007, None)
    """

    resistance: float
    torque_constant: float
    back_emf_constant: float
    nominal_voltage: float
    gear_ratio: float
    efficiency: float
    max_current: float | None
    max_speed: float | None
    nominal_torque: float | None
    nominal_speed: float | None
    stall_torque: float | None

    def __init__(
        self,
        *,
        nominal_voltage: float,
        nominal_torque: float | None = None,
        nominal_speed: float | None = None,
        stall_torque: float | None = None,
        resistance: float | None = None,
        torque_constant: float | None = None,
        back_emf_constant: float | None = None,
        gear_ratio: float = 1.0,
        efficiency: float = 1.0,
        max_current: float | None = None,
        max_speed: float | None = None,
    ) -> None:
        problems: list[str] = check_positive("nominal_voltage_V", nominal_voltage)
        sheet = {"nominal_torque": nominal_torque, "nominal_speed": nominal_speed,
                 "stall_torque": stall_torque}  # fmt: skip
        elec = (resistance, torque_constant, back_emf_constant)
        has_sheet = any(v is not None for v in sheet.values())
        has_elec = any(v is not None for v in elec)
        derived: tuple[float, float, float] | None = None
        if has_sheet:
            sheet_problems = _datasheet_problems(**sheet)
            if not sheet_problems and not problems:
                derived = _from_datasheet(nominal_voltage, **sheet)
            if has_elec and derived != elec:
                # The one mix accepted: the values dataclasses.replace passes on for a
                # datasheet motor, which agree. Anything else is two motors in one.
                problems.append(
                    f"{_EITHER}, not both (to change a datasheet motor's values, build a new "
                    "one with MotorSpec.from_datasheet)"
                )
                derived = None
            else:
                problems += sheet_problems
        elif has_elec:
            for key, value in (("resistance", resistance), ("torque_constant", torque_constant)):
                if value is None:
                    problems.append(
                        f"{_ELECTRICAL_KEYS[key]} is missing (a motor given by its electrical "
                        "constants needs resistance_ohm and torque_constant_Nm_A)"
                    )
                else:
                    problems += check_positive(_ELECTRICAL_KEYS[key], value)
            if back_emf_constant is None:
                back_emf_constant = torque_constant
            else:
                problems += check_positive("back_emf_constant_V_s_rad", back_emf_constant)
            derived = (resistance, torque_constant, back_emf_constant)
        else:
            problems.append(_EITHER)
        problems += check_positive("gear_ratio", gear_ratio)
        eta = check_positive("efficiency", efficiency)
        if not eta and efficiency > 1:
            eta.append(f"efficiency must be <= 1, got {efficiency}")
        problems += eta
        if max_current is not None:
            problems += check_positive("max_current_A", max_current)
        if max_speed is not None:
            problems += check_positive("max_speed_rad_s", max_speed)
        if problems:
            raise ConfigError(problems=problems)
        assert derived is not None
        values = {
            "resistance": derived[0],
            "torque_constant": derived[1],
            "back_emf_constant": derived[2],
            "nominal_voltage": nominal_voltage,
            "gear_ratio": gear_ratio,
            "efficiency": efficiency,
            "max_current": max_current,
            "max_speed": max_speed,
            **(sheet if has_sheet else dict.fromkeys(sheet)),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_datasheet(
        cls,
        *,
        nominal_voltage: float,
        nominal_torque: float,
        nominal_speed: float,
        stall_torque: float,
        gear_ratio: float = 1.0,
        efficiency: float = 1.0,
        max_current: float | None = None,
        max_speed: float | None = None,
    ) -> MotorSpec:
        """A motor from its datasheet: U_n [V], M_n [N·m] at ω_n [rad/s], M_stall [N·m].

        Examples
        --------
        >>> m = MotorSpec.from_datasheet(nominal_voltage=6.0, nominal_torque=4.04e-3,
        ...                              nominal_speed=506.8, stall_torque=10.5e-3)
        >>> m == MAXON_DCX16S, round(m.no_load_speed, 1)
        (True, 823.7)
        """
        return cls(
            nominal_voltage=nominal_voltage,
            nominal_torque=nominal_torque,
            nominal_speed=nominal_speed,
            stall_torque=stall_torque,
            gear_ratio=gear_ratio,
            efficiency=efficiency,
            max_current=max_current,
            max_speed=max_speed,
        )

    @classmethod
    def from_electrical(
        cls,
        *,
        resistance: float,
        torque_constant: float,
        nominal_voltage: float,
        back_emf_constant: float | None = None,
        gear_ratio: float = 1.0,
        efficiency: float = 1.0,
        max_current: float | None = None,
        max_speed: float | None = None,
    ) -> MotorSpec:
        """A motor from R_a [Ω], k_t [N·m/A], U_n [V] and k_e [V·s/rad] (default k_t).

        Examples
        --------
        >>> m = MotorSpec.from_electrical(resistance=4.0, torque_constant=0.007,
        ...                               nominal_voltage=6.0, gear_ratio=19.0)
        >>> round(m.wheel_torque(6.0, 0.0), 6)        # η N k_t U / R_a at standstill
        0.1995
        """
        return cls(
            nominal_voltage=nominal_voltage,
            resistance=resistance,
            torque_constant=torque_constant,
            back_emf_constant=back_emf_constant,
            gear_ratio=gear_ratio,
            efficiency=efficiency,
            max_current=max_current,
            max_speed=max_speed,
        )

    @property
    def form(self) -> str:
        """``"datasheet"`` or ``"electrical"``: how the motor was given (and is written back)."""
        return "electrical" if self.stall_torque is None else "datasheet"

    @property
    def torque_constant_per_volt(self) -> float:
        """C_u = k_t / R_a of the motor shaft [N·m/V]; M_stall / U_n for a datasheet motor."""
        return self.torque_constant / self.resistance

    @property
    def speed_constant(self) -> float:
        """C_v = k_t k_e / R_a of the motor shaft [N·m·s/rad]; (M_stall − M_n)/ω_n by datasheet."""
        return self.torque_constant * self.back_emf_constant / self.resistance

    @property
    def no_load_speed(self) -> float:
        """Motor-shaft speed at U_n without load, U_n / k_e [rad/s]."""
        return self.nominal_voltage / self.back_emf_constant

    def wheel_torque(self, voltage, wheel_rate):
        """Torque on the wheel [N·m]: η N (C_u U − C_v N φ̇) for voltage U [V], wheel rate φ̇ [rad/s].

        Broadcasts over arrays.

        Examples
        --------
        >>> round(MAXON_DCX16S.wheel_torque(6.0, 506.8), 9)     # the nominal point
        0.00404
        """
        n = self.gear_ratio
        return self.efficiency * n * (self.torque_constant_per_volt * voltage
                                      - self.speed_constant * n * wheel_rate)  # fmt: skip

    def current(self, voltage, wheel_rate):
        """Armature current I = (U − k_e N φ̇) / R_a [A] at voltage U [V], wheel rate φ̇ [rad/s]."""
        return (voltage - self.back_emf_constant * self.gear_ratio * wheel_rate) / self.resistance

    def voltage_for(self, wheel_torque, wheel_rate):
        """The voltage [V] that gives ``wheel_torque`` [N·m] at ``wheel_rate`` [rad/s].

        The inverse of :meth:`wheel_torque`: U = (M_w / (η N) + C_v N φ̇) / C_u.
        """
        n = self.gear_ratio
        motor_torque = wheel_torque / (self.efficiency * n)
        return (motor_torque + self.speed_constant * n * wheel_rate) / self.torque_constant_per_volt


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

@dataclass(frozen=True, slots=True)
class DriveFriction:
    """Friction at each wheel: smoothed Coulomb plus viscous.

    τ_f(φ̇) = τ_c tanh(φ̇ / ω_s) + b φ̇, opposing the wheel's rotation; subtracted from
    the drive's wheel torque (:meth:`DriveGains.torque`, and the ``friction`` of
    :func:`mecanum.simulate.simulate_dynamics`; ``docs/theory/calibration.md``).

    Parameters
    ----------
    coulomb : float
        τ_c [N·m], >= 0.
    viscous : float
        b [N·m·s/rad], >= 0.
    smoothing : float
        ω_s [rad/s], > 0.

    Examples
    --------
    >>> DriveFriction(coulomb=0.01, viscous=0.001).torque(np.array([-100.0, 0.0])).round(6)
    array([-0.11,  0.  ])
    """

    coulomb: float = 0.0
    viscous: float = 0.0
    smoothing: float = COULOMB_SMOOTHING

    def __post_init__(self) -> None:
        problems = []
        for key in ("coulomb", "viscous"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                problems.append(f"friction {key} must be >= 0, got {v}")
        if not (math.isfinite(self.smoothing) and self.smoothing > 0):
            problems.append(f"friction smoothing must be > 0 rad/s, got {self.smoothing}")
        if problems:
            raise ConfigError(problems=problems)

    def torque(self, rates) -> np.ndarray:
        """τ_f [N·m] at wheel rates φ̇ [rad/s] (any shape)."""
        r = np.asarray(rates, dtype=float)
        return self.coulomb * np.tanh(r / self.smoothing) + self.viscous * r


@dataclass(frozen=True, eq=False)
class DriveGains:
    """The per-wheel drive law τ = a·U − c·φ̇ (− τ_f(φ̇) with friction), thesis §2.5.

    A wheel driven by its motor through the gearbox gets
    τ = η N (C_u U − C_v N φ̇) = a U − c φ̇ with a = η N C_u and c = η N² C_v.

    Attributes
    ----------
    a : ndarray (n,)
        Voltage gain per wheel, η N C_u [N·m/V].
    c : ndarray (n,)
        Back-EMF damping per wheel, η N² C_v [N·m·s/rad].
    friction : DriveFriction or None
        Wheel friction subtracted from the motor torque.

    Examples
    --------
    >>> g = DriveGains.of_motors([MAXON_DCX16S] * 4)
    >>> float(g.torque([6.0] * 4, [506.8] * 4)[0].round(9))      # the nominal point
    0.00404
    """

    a: np.ndarray
    c: np.ndarray
    friction: DriveFriction | None = None

    @classmethod
    def of_motors(
        cls, motors: Sequence[MotorSpec], friction: DriveFriction | None = None
    ) -> DriveGains:
        """The gains of these motors, one per wheel in order."""
        a = np.array([m.efficiency * m.gear_ratio * m.torque_constant_per_volt for m in motors])
        c = np.array([m.efficiency * m.gear_ratio**2 * m.speed_constant for m in motors])
        return cls(a, c, friction)

    @classmethod
    def of(cls, robot: RobotSpec, friction: DriveFriction | None = None) -> DriveGains:
        """The gains of every wheel's motor (:meth:`RobotSpec.motor_of`).

        Raises
        ------
        ConfigError
            If a wheel has no motor, naming the wheels.
        """
        motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
        missing = [robot.wheels[i].name for i, m in enumerate(motors) if m is None]
        if missing:
            raise ConfigError(
                f"robot {robot.name!r}: the drive law needs a motor for every wheel; wheels "
                f"{', '.join(missing)} have none"
            )
        return cls.of_motors(motors, friction)

    def torque(self, voltages, rates) -> np.ndarray:
        """Wheel torques τ = a U − c φ̇ − τ_f(φ̇) [N·m], shape (..., n).

        Parameters
        ----------
        voltages, rates : array_like (..., n)
            U [V] and φ̇ [rad/s].
        """
        u = np.asarray(voltages, dtype=float)
        r = np.asarray(rates, dtype=float)
        tau = self.a * u - self.c * r
        if self.friction is not None:
            tau = tau - self.friction.torque(r)
        return tau
