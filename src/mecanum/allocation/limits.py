"""The limits each wheel's drive must respect, (A10), resolved per wheel of a robot.

:class:`ActuatorLimits` states them (a number, one per wheel, none, or the motor's own);
:meth:`ActuatorLimits.resolve` turns them into the arrays of :class:`ResolvedLimits` for
one robot. :data:`FEASIBLE_RTOL` is the relative margin by which a sample may exceed a
limit and still meet it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.dynamics.traction import static_normal_loads
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.motor import MotorSpec

__all__ = ["FEASIBLE_RTOL", "ActuatorLimits", "ResolvedLimits"]

#: A sample meets a limit when it exceeds it by at most this fraction of the limit. The
#: bounded QP lands on an active bound to round-off (~1e-15 relative); 1e-9 leaves a wide
#: margin for it and is far below any physical significance.
FEASIBLE_RTOL = 1e-9

_UNITS = {"voltage": "V", "current": "A", "wheel_speed": "rad/s", "traction": "N"}
_QUANTITY = {"voltage": "|U|", "current": "|I|", "wheel_speed": "|φ̇|", "traction": "|λ|"}

_FROM_MOTOR = "motor"


@dataclass(frozen=True, slots=True, kw_only=True)
class ActuatorLimits:
    """Limits each wheel's drive must respect, (A10).

    Each field is a number (every wheel), a sequence of n numbers (wheel i = entry i), None
    (no limit) or ``"motor"`` (the wheel's motor's own value: its ``nominal_voltage``,
    ``max_current``, and ``max_speed`` / ``gear_ratio`` — no limit where the motor gives none).

    Parameters
    ----------
    voltage : default "motor"
        U_max, |U_i| ≤ U_max [V]: by default the nominal voltage of each wheel's motor.
    current : default "motor"
        I_max, |I_i| ≤ I_max [A] (through the motor: |τ_i| ≤ η N k_t I_max).
    wheel_speed : default "motor"
        ω_max, |φ̇_i| ≤ ω_max [rad/s] of the wheel (the motor's ``max_speed`` divided by
        the gear ratio). It does not depend on the torques: it is checked, not allocated.
    friction_coefficient : float, "robot" or None, default None
        μ: keep every traction force within the friction limit, |λ_i| ≤ μ N_i (N_i the
        static normal load, ``docs/theory/dynamics.md`` (D11)); ``"robot"`` takes the robot's
        ``friction_coefficient``.

    Raises
    ------
    ConfigError
        Listing every invalid value (a limit must be > 0).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> lim = ActuatorLimits(current=0.5).resolve(preset("thesis"))
    >>> lim.voltage.tolist(), lim.current.tolist(), lim.wheel_speed.tolist()
    ([6.0, 6.0, 6.0, 6.0], [0.5, 0.5, 0.5, 0.5], [inf, inf, inf, inf])
    """

    voltage: float | Sequence[float] | str | None = _FROM_MOTOR
    current: float | Sequence[float] | str | None = _FROM_MOTOR
    wheel_speed: float | Sequence[float] | str | None = _FROM_MOTOR
    friction_coefficient: float | str | None = None

    def __post_init__(self) -> None:
        problems: list[str] = []
        for key in ("voltage", "current", "wheel_speed"):
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, str):
                if value != _FROM_MOTOR:
                    problems.append(
                        f"limits: {key} must be a number, n numbers, None or 'motor', got {value!r}"
                    )
                continue
            values = np.atleast_1d(np.asarray(value, dtype=float))
            if values.ndim != 1 or not np.all(np.isfinite(values)) or np.any(values <= 0):
                problems.append(f"limits: {key} must be > 0 and finite, got {value!r}")
            if np.ndim(value) > 0:  # sequences and arrays are kept as tuples: hashable
                object.__setattr__(self, key, tuple(float(v) for v in values))
        mu = self.friction_coefficient
        if (
            mu is not None
            and mu != "robot"
            and (isinstance(mu, str) or not math.isfinite(mu) or not mu > 0)
        ):
            problems.append(
                f"limits: friction_coefficient must be > 0, 'robot' or None, got {mu!r}"
            )
        if problems:
            raise ConfigError(problems=problems)

    def resolve(self, robot: RobotSpec) -> ResolvedLimits:
        """The limits of every wheel of ``robot`` as arrays, inf where there is none.

        Raises
        ------
        ConfigError
            A sequence of the wrong length; a voltage or current limit on a wheel without a
            motor (naming the wheels and ``[motor]``); ``"robot"`` friction on a robot without
            ``friction_coefficient``. Every problem at once.
        """
        n = robot.n_wheels
        motors = [robot.motor_of(i) for i in range(n)]
        problems: list[str] = []

        def per_wheel(
            key: str, value, from_motor: Callable[[MotorSpec], float | None], needs_motor: bool
        ) -> np.ndarray:
            from_motors = isinstance(value, str)
            if value is None:
                return np.full(n, np.inf)
            if from_motors:
                out = np.full(n, np.inf)
                for i, m in enumerate(motors):
                    if m is not None:
                        v = from_motor(m)
                        out[i] = np.inf if v is None else float(v)
            else:
                out = np.atleast_1d(np.asarray(value, dtype=float)).copy()
                if out.size == 1:
                    out = np.full(n, float(out[0]))
                elif out.shape != (n,):
                    problems.append(
                        f"limits: {key} needs 1 or {n} values (one per wheel), got {out.size}"
                    )
                    return np.full(n, np.inf)
            if needs_motor:
                missing = [
                    robot.wheels[i].name
                    for i in range(n)
                    if motors[i] is None and (from_motors or np.isfinite(out[i]))
                ]
                if missing:
                    problems.append(
                        f"robot {robot.name!r}: a {key} limit needs a motor for every wheel; "
                        f"wheels {', '.join(missing)} have none: add [motor] (or [wheels.motor]) "
                        f"to the robot file, or give {key}=None"
                    )
            return out

        voltage = per_wheel("voltage", self.voltage, lambda m: m.nominal_voltage, True)
        current = per_wheel("current", self.current, lambda m: m.max_current, True)
        speed = per_wheel(
            "wheel_speed",
            self.wheel_speed,
            lambda m: None if m.max_speed is None else m.max_speed / m.gear_ratio,
            False,
        )
        mu = self.friction_coefficient
        if mu == "robot":
            mu = robot.friction_coefficient
            if mu is None:
                problems.append(
                    f"robot {robot.name!r}: friction_coefficient='robot' but the "
                    "robot has no friction_coefficient"
                )
        loads = None
        if mu is not None and not problems:
            loads = static_normal_loads(robot)
            if np.any(loads <= 0):
                bad = [robot.wheels[i].name for i in np.flatnonzero(loads <= 0)]
                problems.append(
                    f"robot {robot.name!r}: wheels {', '.join(bad)} carry no load: "
                    "no traction is possible there"
                )
        if problems:
            raise ConfigError(problems=problems)
        for a in (voltage, current, speed):
            a.setflags(write=False)
        return ResolvedLimits(
            voltage=voltage,
            current=current,
            wheel_speed=speed,
            friction_coefficient=None if mu is None else float(mu),
            normal_loads=loads,
        )


@dataclass(frozen=True, slots=True, eq=False)
class ResolvedLimits:
    """The limits of each wheel of one robot, shape (n,), ``inf`` where there is none.

    Attributes
    ----------
    voltage, current, wheel_speed : ndarray, shape (n,)
        U_max [V], I_max [A], ω_max [rad/s].
    friction_coefficient : float or None
        μ of the traction limit, if enforced.
    normal_loads : ndarray, shape (n,), or None
        N_i [N] of the traction limit.
    """

    voltage: np.ndarray
    current: np.ndarray
    wheel_speed: np.ndarray
    friction_coefficient: float | None
    normal_loads: np.ndarray | None

    def describe(self) -> str:
        """The limits in words, e.g. ``|U| ≤ 6 V, |I| ≤ 0.5 A``."""
        parts = []
        for key, arr in (
            ("voltage", self.voltage),
            ("current", self.current),
            ("wheel_speed", self.wheel_speed),
        ):
            fin = arr[np.isfinite(arr)]
            if fin.size:
                val = (
                    f"{fin[0]:.4g}"
                    if np.all(fin == fin[0])
                    else "(" + ", ".join(f"{v:.4g}" for v in arr) + ")"
                )
                parts.append(f"{_QUANTITY[key]} ≤ {val} {_UNITS[key]}")
        if self.friction_coefficient is not None:
            parts.append(f"|λ| ≤ μN with μ = {self.friction_coefficient:.4g}")
        return ", ".join(parts) if parts else "no limits"
