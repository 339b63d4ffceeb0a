"""What the testbed shows: the strafe-to-forward speed ratio of K-roller wheels.

On the testbed (:func:`strafe_ratio`, :func:`strafe_ratio_table`), beside the ideal
kinematic model (:func:`kinematic_strafe_ratio`) and the closed form of the roller
passage, sin(π/K)/(π/K) (:func:`roller_strafe_factor`; ``docs/testbed.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mecanum.errors import DomainError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.verify.measured import MeasuredRun
from mecanum.verify.testbed_run import Testbed, _ramped
from mecanum.verify.testbed_settings import TestbedSettings, _finite

__all__ = [
    "STRAFE_SPEED",
    "StrafeRatioRow",
    "kinematic_strafe_ratio",
    "roller_strafe_factor",
    "strafe_ratio",
    "strafe_ratio_table",
]


#: Default surface speed R·|φ̇|max of the strafe-ratio runs [m/s]: a walking-pace robot.
STRAFE_SPEED = 0.4


def _unit_patterns(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Wheel-rate patterns of pure forward and pure strafe motion, scaled to max |φ̇| = 1."""
    J = KinematicModel.of(robot).jacobian
    forward, strafe = J[:, 0], J[:, 1]
    return forward / np.abs(forward).max(), strafe / np.abs(strafe).max()


def kinematic_strafe_ratio(robot: RobotSpec) -> float:
    """Strafe over forward speed of the ideal kinematic model at the same max |φ̇|.

    With v_x = 1/max|J_B e_x| and v_y = 1/max|J_B e_y| per unit wheel rate
    (``docs/theory/kinematics.md`` (K4)), the ratio is max|J_B e_x| / max|J_B e_y|:
    1 for a Mecanum robot whose wheels all have |tan δ| = 1, tan|δ| for one with equal |δ|.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> round(kinematic_strafe_ratio(preset("nexus100")), 12)
    1.0
    """
    J = KinematicModel.of(robot).jacobian
    return float(np.abs(J[:, 0]).max() / np.abs(J[:, 1]).max())


def roller_strafe_factor(rollers: int) -> float:
    """The strafe speed of a K-roller wheel over the ideal wheel's: sin(π/K) / (π/K).

    The roller whose middle is at γ from the bottom constrains slip along the ground
    projection of its tilted axis, tan δ_eff = tan δ cos γ (module docstring); a strafe at
    a fixed wheel rate moves at R φ̇ tan δ_eff, and γ runs uniformly over [−π/K, π/K]
    while a roller passes. Forward driving does not depend on δ_eff, so this is also the
    testbed's strafe ratio relative to :func:`kinematic_strafe_ratio` in the limit of a
    seamless, perfectly round envelope, rigid contact and massless rollers.

    Examples
    --------
    >>> round(roller_strafe_factor(8), 4)
    0.9745
    """
    half = math.pi / rollers
    return math.sin(half) / half


def _pitch_window(phi_ref: np.ndarray, t: np.ndarray, start: float, pitch: float):
    """Fractional sample positions a, b with t[a] >= start and phi_ref(b) − phi_ref(a) a whole
    number of roller pitches (the largest that fits), by linear interpolation."""
    i0 = int(np.searchsorted(t, start))
    turns = math.floor((phi_ref[-1] - phi_ref[i0]) / pitch)
    if turns < 1:
        raise DomainError(
            "the strafe-ratio run is too short for one roller passage after the ramp; "
            "increase duration"
        )
    target = phi_ref[i0] + turns * pitch
    b = float(np.interp(target, phi_ref, np.arange(t.size)))
    return float(i0), b, turns * pitch


def _interp_rows(a: np.ndarray, where: float) -> np.ndarray:
    k = min(int(where), a.shape[0] - 2)
    f = where - k
    return (1 - f) * a[k] + f * a[k + 1]


def _distance_per_radian(
    run: MeasuredRun, pattern: np.ndarray, twist_dir: np.ndarray, start: float, rollers: int
) -> float:
    """Body-frame distance along ``twist_dir`` per radian of the fastest wheels [m/rad]."""
    fastest = np.abs(pattern) > 1 - 1e-9
    phi_ref = np.mean(np.abs(run.phi[:, fastest]), axis=1)
    a, b, turned = _pitch_window(phi_ref, run.t, start, 2 * math.pi / rollers)
    # Body-frame displacement, step by step (the heading hardly moves, but take it out).
    d = np.diff(run.pose[:, :2], axis=0)
    c, s = np.cos(run.pose[:-1, 2]), np.sin(run.pose[:-1, 2])
    steps = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    cum = np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    moved = _interp_rows(cum, b) - _interp_rows(cum, a)
    return float(moved @ twist_dir) / turned


def strafe_ratio(
    robot: RobotSpec,
    rollers: int = 8,
    *,
    speed: float = STRAFE_SPEED,
    duration: float = 2.0,
    ramp: float = 0.5,
    settings: TestbedSettings | None = None,
) -> float:
    """The testbed's strafe speed over its forward speed at the same wheel-rate magnitude.

    Two runs from rest: wheel rates ramped linearly over ``ramp`` seconds to the pure-forward
    and to the pure-strafe pattern of the kinematic model, each scaled to
    max |φ̇| = ``speed`` / R. The achieved speed of each is the body-frame distance along
    the commanded direction per radian turned by the fastest wheels, taken over the
    largest whole number of roller passages after the ramp (so the roller ripple averages
    out and the rate loop's small lag does not enter).

    Parameters
    ----------
    robot : RobotSpec
    rollers : int, default 8
        K.
    speed : float, default STRAFE_SPEED
        R·max|φ̇| [m/s].
    duration, ramp : float
        Length of each run and of its ramp [s].
    settings : TestbedSettings, optional

    Returns
    -------
    float
        v_strafe / v_forward [1]. The ideal kinematic model gives
        :func:`kinematic_strafe_ratio` (1 for a 45° Mecanum robot); the K-roller wheel
        about that times :func:`roller_strafe_factor`.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> 0.95 < strafe_ratio(preset("nexus100"), 8, duration=1.0, ramp=0.3) < 1.0
    True
    """
    if not (_finite(duration) and _finite(ramp) and 0 <= ramp < duration):
        raise DomainError(
            f"need 0 <= ramp < duration, got ramp = {ramp!r}, duration = {duration!r}"
        )
    if not (_finite(speed) and speed > 0):
        raise DomainError(f"speed must be > 0 m/s, got {speed!r}")
    bed = Testbed(robot, rollers=rollers, settings=settings)
    rate = speed / min(w.radius for w in robot.wheels)
    forward, strafe = _unit_patterns(robot)
    dt = bed.settings.timestep * max(1, round(0.005 / bed.settings.timestep))
    duration = dt * round(duration / dt)
    out = []
    for pattern, direction in ((forward, np.array([1.0, 0.0])), (strafe, np.array([0.0, 1.0]))):
        commands = [_ramped(rate * p, ramp) for p in pattern]
        run = bed.run(commands, t_end=duration, dt=dt)
        out.append(_distance_per_radian(run, pattern, direction, ramp + 0.1 * duration, rollers))
    return out[1] / out[0]


@dataclass(frozen=True, slots=True)
class StrafeRatioRow:
    """One row of :func:`strafe_ratio_table`.

    Attributes
    ----------
    rollers : int
        K.
    testbed : float
        :func:`strafe_ratio` on the testbed.
    roller_average : float
        The closed form :func:`kinematic_strafe_ratio` × :func:`roller_strafe_factor`.
    kinematic : float
        The ideal kinematic model's ratio.
    """

    rollers: int
    testbed: float
    roller_average: float
    kinematic: float


def strafe_ratio_table(
    robot: RobotSpec, rollers: Sequence[int] = (6, 8, 10, 12, 16), **options: Any
) -> tuple[StrafeRatioRow, ...]:
    """:func:`strafe_ratio` for several K, beside the closed form and the ideal model.

    ``options`` go to :func:`strafe_ratio` (``speed``, ``duration``, ``ramp``, ``settings``).
    """
    ideal = kinematic_strafe_ratio(robot)
    return tuple(
        StrafeRatioRow(
            rollers=k,
            testbed=strafe_ratio(robot, k, **options),
            roller_average=ideal * roller_strafe_factor(k),
            kinematic=ideal,
        )
        for k in rollers
    )
