"""DC motor data as a robot file gives it.

The thesis (section 2.5) models each drive as ``M = C_u U − C_v φ̇`` and takes
the constants from the datasheet::

    C_u = M_stall / U_n                      [N·m/V]
    C_v = (M_stall − M_n) / ω_n              [N·m·s/rad]

with the units right (the thesis prints C_u = 1.75 N/V and C_v = 0.013 N·s for
the Maxon DCX 16 S; the values are 1.75e-3 N·m/V and 1.2747e-5 N·m·s/rad, see
``docs/theory/errata.md``). Through a gearbox of ratio ``N`` (motor turns per
wheel turn) and efficiency ``η`` the wheel sees ``M_w = η N (C_u U − C_v N φ̇_w)``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mecanum._validation import check_positive
from mecanum.errors import ConfigError

__all__ = ["MAXON_DCX16S", "MotorSpec"]


@dataclass(frozen=True, slots=True, kw_only=True)
class MotorSpec:
    """A DC motor from its datasheet, with an optional gearbox.

    Parameters
    ----------
    nominal_voltage : float
        U_n [V], > 0.
    nominal_torque : float
        M_n, torque at the nominal point [N·m], > 0.
    nominal_speed : float
        ω_n, motor speed at the nominal point [rad/s], > 0.
    stall_torque : float
        M_1, starting (stall) torque at U_n [N·m], > nominal_torque.
    gear_ratio : float, default 1
        N, motor turns per wheel turn, > 0.
    efficiency : float, default 1
        η of the gearbox, in (0, 1].

    Examples
    --------
    >>> round(MAXON_DCX16S.torque_constant_per_volt, 6), round(MAXON_DCX16S.speed_constant, 10)
    (0.00175, 1.27466e-05)
    """

    nominal_voltage: float
    nominal_torque: float
    nominal_speed: float
    stall_torque: float
    gear_ratio: float = 1.0
    efficiency: float = 1.0

    def __post_init__(self) -> None:
        problems: list[str] = []
        problems += check_positive("nominal_voltage_V", self.nominal_voltage)
        problems += check_positive("nominal_torque_Nm", self.nominal_torque)
        problems += check_positive("nominal_speed_rad_s", self.nominal_speed)
        problems += check_positive("stall_torque_Nm", self.stall_torque)
        problems += check_positive("gear_ratio", self.gear_ratio)
        problems += check_positive("efficiency", self.efficiency)
        if not problems:
            if self.stall_torque <= self.nominal_torque:
                problems.append(
                    f"stall_torque_Nm must be > nominal_torque_Nm ({self.nominal_torque}), "
                    f"got {self.stall_torque}"
                )
            if self.efficiency > 1:
                problems.append(f"efficiency must be <= 1, got {self.efficiency}")
        if problems:
            raise ConfigError(problems=problems)

    @property
    def torque_constant_per_volt(self) -> float:
        """C_u = M_stall / U_n of the motor shaft [N·m/V]."""
        return self.stall_torque / self.nominal_voltage

    @property
    def speed_constant(self) -> float:
        """C_v = (M_stall − M_n) / ω_n of the motor shaft [N·m·s/rad]."""
        return (self.stall_torque - self.nominal_torque) / self.nominal_speed

    @property
    def back_emf_constant(self) -> float:
        """k_e = C_v / C_u [V·s/rad]: the voltage induced per motor-shaft rad/s."""
        return self.speed_constant / self.torque_constant_per_volt

    @property
    def torque_constant(self) -> float:
        """k_t [N·m/A]; equal to k_e in SI units for a DC motor without losses."""
        return self.back_emf_constant

    @property
    def resistance(self) -> float:
        """Armature resistance R_a = k_t / C_u [Ω]."""
        return self.torque_constant / self.torque_constant_per_volt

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
                                      - self.speed_constant * n * wheel_rate)

    def current(self, voltage, wheel_rate):
        """Armature current I = (U − k_e N φ̇) / R_a [A]."""
        return (voltage - self.back_emf_constant * self.gear_ratio * wheel_rate) / self.resistance

    def voltage_for(self, wheel_torque, wheel_rate):
        """The voltage [V] that gives ``wheel_torque`` [N·m] at ``wheel_rate`` [rad/s]."""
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
