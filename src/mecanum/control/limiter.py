"""Command limiting: one axis's velocity, acceleration and jerk, as ros2_controllers limits them.

:class:`SpeedLimiter` has the parameters, signs and order of operations of the speed
limiter of ros2_controllers (``control_toolbox::SpeedLimiter``, the rate limiter that
``diff_drive_controller`` and its siblings apply to ``linear.x`` and ``angular.z``), so that
a command limited here is the command such a controller sends. It is written here (a few
lines of plain floats) rather than taken from a library because no Python package carries
those semantics: the asymmetric limits for speeding up and slowing down in either direction,
and a jerk limit applied only while the acceleration grows in magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecanum.errors import ConfigError

__all__ = ["SpeedLimiter"]


def _clamp(v: float, lo: float, hi: float) -> float:
    return min(max(v, lo), hi)


@dataclass(frozen=True, slots=True)
class SpeedLimiter:
    """Velocity, acceleration and jerk limits of one axis (ros2_controllers' semantics).

    Every limit is optional (None: not applied). The signs are ros2_controllers': maxima
    ≥ 0, minima ≤ 0; ``max_deceleration`` and ``max_acceleration_reverse`` ≤ 0,
    ``max_deceleration_reverse`` ≥ 0. A minimum that is None defaults to minus its maximum;
    a limit whose maximum is None is off (a minimum alone does nothing, as there).

    Parameters
    ----------
    min_velocity, max_velocity : float or None
        Range of the command [unit, e.g. m/s or rad/s].
    max_acceleration_reverse : float or None
        ≤ 0: the most negative change rate [unit/s] while the last command is ≤ 0
        (speeding up backwards); default −``max_acceleration``.
    max_acceleration : float or None
        ≥ 0: the largest change rate while the last command is ≥ 0 (speeding up forwards).
        None turns every acceleration limit off.
    max_deceleration : float or None
        ≤ 0: the most negative change rate while the last command is > 0 (slowing down
        from forwards); default ``max_acceleration_reverse``.
    max_deceleration_reverse : float or None
        ≥ 0: the largest change rate while the last command is < 0 (slowing down from
        backwards); default ``max_acceleration``.
    min_jerk, max_jerk : float or None
        Range of the change of the acceleration [unit/s²]; applied only while the
        acceleration grows in magnitude (ros2_controllers, control_toolbox issue 240).

    Raises
    ------
    ConfigError
        When a minimum exceeds its maximum, or a value is not finite, listing every problem.

    Examples
    --------
    >>> lim = SpeedLimiter(max_velocity=1.0, max_acceleration=2.0)
    >>> lim.limit(5.0, 0.5, 0.5, 0.1)          # +0.2 at most in 0.1 s from 0.5
    0.7
    >>> lim.limit(-5.0, -0.95, -0.9, 0.1)      # -1.15 reachable, clamped to -1
    -1.0
    """

    min_velocity: float | None = None
    max_velocity: float | None = None
    max_acceleration_reverse: float | None = None
    max_acceleration: float | None = None
    max_deceleration: float | None = None
    max_deceleration_reverse: float | None = None
    min_jerk: float | None = None
    max_jerk: float | None = None

    def __post_init__(self) -> None:
        problems = []
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not math.isfinite(float(v))):
                problems.append(f"{name} must be a finite number or None, got {v!r}")
        if problems:
            raise ConfigError(problems=problems)
        # The signs of ros2_controllers' parameter checks: a deceleration given as a positive
        # number would otherwise force the command to grow while it should slow down.
        for name, sign in (("max_acceleration", 1), ("max_acceleration_reverse", -1),
                           ("max_deceleration", -1), ("max_deceleration_reverse", 1)):  # fmt: skip
            v = getattr(self, name)
            if v is not None and sign * v < 0:
                problems.append(f"{name} must be {'>=' if sign > 0 else '<='} 0, got {v!r}")
        if problems:
            raise ConfigError(problems=problems)
        lo, hi = self._velocity()
        if hi is not None and lo > hi:
            problems.append(f"min_velocity ({lo}) must be <= max_velocity ({hi})")
        acc = self._acceleration()
        if acc is not None:
            neg, pos, dec, dec_rev = acc
            if neg > pos:
                problems.append(
                    f"max_acceleration_reverse ({neg}) must be <= max_acceleration ({pos})"
                )
            if dec > dec_rev:
                problems.append(
                    f"max_deceleration ({dec}) must be <= max_deceleration_reverse ({dec_rev})"
                )
        jerk = self._jerk()
        if jerk is not None and jerk[0] > jerk[1]:
            problems.append(f"min_jerk ({jerk[0]}) must be <= max_jerk ({jerk[1]})")
        if problems:
            raise ConfigError(problems=problems)

    # The limits with the defaults filled in, as control_toolbox's RateLimiter::set_params.
    def _velocity(self) -> tuple[float | None, float | None]:
        hi = self.max_velocity
        if hi is None:
            return None, None
        lo = -hi if self.min_velocity is None else self.min_velocity
        return float(lo), float(hi)

    def _acceleration(self) -> tuple[float, float, float, float] | None:
        pos = self.max_acceleration
        if pos is None:
            return None
        neg = -pos if self.max_acceleration_reverse is None else self.max_acceleration_reverse
        dec_rev = pos if self.max_deceleration_reverse is None else self.max_deceleration_reverse
        dec = neg if self.max_deceleration is None else self.max_deceleration
        return float(neg), float(pos), float(dec), float(dec_rev)

    def _jerk(self) -> tuple[float, float] | None:
        hi = self.max_jerk
        if hi is None:
            return None
        return float(-hi if self.min_jerk is None else self.min_jerk), float(hi)

    def limit(self, v: float, v0: float, v1: float, dt: float) -> float:
        """The command ``v`` limited: jerk first, then acceleration, then velocity.

        Parameters
        ----------
        v : float
            The command wanted now.
        v0, v1 : float
            The last two commands sent, newest first.
        dt : float
            The period [s], > 0.

        Returns
        -------
        float
            The command to send.

        Raises
        ------
        ConfigError
            When ``dt`` is not > 0.
        """
        v, v0, v1, dt = float(v), float(v0), float(v1), float(dt)
        if not dt > 0 or not math.isfinite(dt):
            raise ConfigError(f"dt must be > 0 s, got {dt}")
        return self.limit_velocity(self.limit_acceleration(self.limit_jerk(v, v0, v1, dt), v0, dt))

    def limit_velocity(self, v: float) -> float:
        """``v`` clamped to [min_velocity, max_velocity]."""
        lo, hi = self._velocity()
        return float(v) if hi is None else _clamp(float(v), lo, hi)

    def limit_acceleration(self, v: float, v0: float, dt: float) -> float:
        """``v`` with its change from ``v0`` in ``dt`` within the acceleration limits.

        The limits depend on the sign of the last command v0: > 0 uses
        [max_deceleration, max_acceleration], < 0 [max_acceleration_reverse,
        max_deceleration_reverse], = 0 [max_acceleration_reverse, max_acceleration].
        """
        acc = self._acceleration()
        if acc is None:
            return float(v)
        neg, pos, dec, dec_rev = acc
        if v0 > 0:
            lo, hi = dec, pos
        elif v0 < 0:
            lo, hi = neg, dec_rev
        else:
            lo, hi = neg, pos
        return v0 + _clamp(v - v0, lo * dt, hi * dt)

    def limit_jerk(self, v: float, v0: float, v1: float, dt: float) -> float:
        """``v`` with its change of acceleration within the jerk limits.

        Applied only when the acceleration grows in magnitude, i.e. when
        (Δv − Δv₀)·Δv > 0 with Δv = v − v0, Δv₀ = v0 − v1.
        """
        jerk = self._jerk()
        if jerk is None:
            return float(v)
        dv, dv0 = v - v0, v0 - v1
        if (dv - dv0) * dv > 0:
            return v0 + dv0 + _clamp(dv - dv0, jerk[0] * dt * dt, jerk[1] * dt * dt)
        return float(v)
