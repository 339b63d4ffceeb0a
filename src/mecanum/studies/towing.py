"""For people who run trailers: hitch angles and jackknife detection (and the swept path).

Works on any robot–trailer run that carries the fields of
:class:`~mecanum.trailers.ArticulatedRun` (the result of every trailer run:
:class:`~mecanum.trailers.TrailerRun`, kinematic, and :class:`~mecanum.trailers.TowingRun`,
dynamic), duck-typed on

* ``t`` (N,) [s], ``pose`` (N, 3) (x [m], y [m], ψ [rad]) of the robot's G,
* ``beta``, ``theta`` (N,) [rad] rod direction and trailer heading,
* ``trailer_centre`` (N, 2) (x_T, y_T) [m],
* ``velocity_world`` (N, 3) (ẋ, ẏ, ψ̇) and ``trailer`` (:class:`TrailerSpec`), for the
  hitch angle and jackknife detection.

All positions are in the world frame, SI units, angles counter-clockwise from world +x
(``docs/conventions.md``, trailer angles: β points from the trailer joint towards the
robot hitch, θ is the trailer heading).

Footprints and the swept path are in :mod:`mecanum.studies.swept_path` (importable from
here too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mecanum.errors import ConfigError
from mecanum.studies.swept_path import (
    MAX_RASTER_CELLS,
    Footprints,
    SweptPath,
    footprints,
    swept_path,
)
from mecanum.trailers.spec import TrailerSpec

__all__ = [
    "DEFAULT_TAIL_FRACTION",
    "MAX_RASTER_CELLS",
    "Footprints",
    "HitchAngles",
    "JackknifeReport",
    "SweptPath",
    "detect_jackknife",
    "footprints",
    "hitch_angle",
    "swept_path",
]

#: Fraction of the samples, at the end of a run, over which "growing at the end" is judged.
DEFAULT_TAIL_FRACTION = 0.1


# -- hitch angle and jackknife ------------------------------------------------------------------


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π].

    Not :func:`mecanum.frames.wrap_angle`, which wraps to [−π, π): a hitch angle of exactly
    π reads π here, and the arithmetic differs.
    """
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


@dataclass(frozen=True, slots=True)
class HitchAngles:
    """The articulation angles of a run, wrapped to (−π, π] [rad].

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    at_robot : ndarray, shape (N,)
        β − ψ at the robot hitch: 0 when the rod trails straight behind the robot,
        positive when the rod points counter-clockwise of the robot's heading.
    at_trailer : ndarray, shape (N,) or None
        β − θ at the trailer joint for a free joint (0 when the trailer is aligned with
        the rod); None for a fixed joint (β ≡ θ).
    """

    t: np.ndarray
    at_robot: np.ndarray
    at_trailer: np.ndarray | None


def hitch_angle(run) -> HitchAngles:
    """β − ψ (and β − θ for a free joint) over a run [rad], wrapped to (−π, π].

    Parameters
    ----------
    run : TrailerRun or TowingRun
        Needs ``t``, ``pose``, ``beta``, ``theta`` and ``trailer`` (its joint).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.05,
    ...                  wheel_type="conventional", joint="free")
    >>> run = SimpleNamespace(t=np.zeros(1), pose=np.array([[0.0, 0.0, 3.0]]),
    ...                       beta=np.array([-3.0]), theta=np.array([-2.9]), trailer=tr)
    >>> a = hitch_angle(run)
    >>> a.at_robot.round(6), a.at_trailer.round(6)
    (array([0.283185]), array([-0.1]))
    """
    pose = np.asarray(run.pose, dtype=float)
    beta = np.asarray(run.beta, dtype=float)
    theta = np.asarray(run.theta, dtype=float)
    at_trailer = None if run.trailer.joint == "fixed" else _wrap(beta - theta)
    return HitchAngles(
        t=np.asarray(run.t, dtype=float), at_robot=_wrap(beta - pose[:, 2]), at_trailer=at_trailer
    )


@dataclass(frozen=True, slots=True)
class JackknifeReport:
    """Whether and when a run's articulation exceeded a limit, and where it was heading.

    Attributes
    ----------
    limit : float
        The articulation limit used [rad].
    exceeded : bool
        Whether |hitch angle| exceeded the limit at any sample.
    first_time : float or None
        First time |hitch angle| reaches the limit [s], linearly interpolated between
        the last sample within and the first beyond it; None if never.
    first_joint : str or None
        ``"robot hitch (β − ψ)"`` or ``"trailer joint (β − θ)"``: where it happened first.
    peak_angle : float
        Largest |hitch angle| over the run, either joint [rad].
    peak_time : float
        When it occurs [s].
    peak_joint : str
    growing_at_end : bool
        |hitch angle| (of the peak joint) strictly increases over the last
        ``tail_fraction`` of the samples (at least 3 samples).
    reversing_at_end : bool
        The robot hitch moves towards the trailer (v_H · e1(β) < 0) at every tail sample.
    """

    limit: float
    exceeded: bool
    first_time: float | None
    first_joint: str | None
    peak_angle: float
    peak_time: float
    peak_joint: str
    growing_at_end: bool
    reversing_at_end: bool

    @property
    def jackknifing(self) -> bool:
        """Reversing with the articulation growing at the end: the trailer is folding."""
        return self.growing_at_end and self.reversing_at_end

    def describe(self) -> str:
        """The report in words."""
        deg = math.degrees
        if self.exceeded:
            head = (
                f"the articulation exceeds the limit {deg(self.limit):.4g}° at the "
                f"{self.first_joint} at t = {self.first_time:.4g} s"
            )
        else:
            head = f"the articulation stays within the limit {deg(self.limit):.4g}°"
        peak = (
            f"; its peak is {deg(self.peak_angle):.4g}° at the {self.peak_joint} at "
            f"t = {self.peak_time:.4g} s"
        )
        if self.jackknifing:
            tail = "; reversing with the hitch angle still growing at the end: jackknifing"
        elif self.growing_at_end:
            tail = "; the hitch angle is still growing at the end (driving forward)"
        else:
            tail = "; the hitch angle is not growing at the end"
        return head + peak + tail


_JOINT_NAMES = ("robot hitch (β − ψ)", "trailer joint (β − θ)")


def detect_jackknife(
    run,
    trailer: TrailerSpec,
    *,
    limit: float | None = None,
    tail_fraction: float = DEFAULT_TAIL_FRACTION,
) -> JackknifeReport:
    """Find where the articulation exceeds a limit and whether the trailer is folding.

    Parameters
    ----------
    run : TrailerRun or TowingRun
        Needs ``t``, ``pose``, ``velocity_world``, ``beta``, ``theta``; the joint type is
        taken from ``trailer``.
    trailer : TrailerSpec
        Its ``joint`` decides whether β − θ counts; its ``hitch_angle_limit`` is the
        default limit; its ``robot_hitch`` places H for the reversing test.
    limit : float, optional
        Articulation limit [rad], in (0, π]; default the trailer's hitch_angle_limit.
    tail_fraction : float, default DEFAULT_TAIL_FRACTION
        Fraction of the samples at the end that decides "growing" and "reversing".

    Returns
    -------
    JackknifeReport

    Raises
    ------
    ConfigError
        No limit given and none in the trailer spec, or a limit outside (0, π].

    Notes
    -----
    A simulation stops when it reaches the spec's limit (:class:`SimulationError`); to
    watch a run go past it, simulate with ``hitch_angle_limit=None`` and pass the limit
    here.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.05,
    ...                  wheel_type="conventional", joint="fixed")
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> run = SimpleNamespace(t=t, pose=np.zeros((11, 3)), theta=0.5 * t, beta=0.5 * t,
    ...                       velocity_world=np.tile([-0.1, 0.0, 0.0], (11, 1)), trailer=tr)
    >>> rep = detect_jackknife(run, tr, limit=0.25)
    >>> rep.first_time, rep.jackknifing
    (0.5, True)
    """
    lim = trailer.hitch_angle_limit if limit is None else float(limit)
    if lim is None:
        raise ConfigError(
            "detect_jackknife needs a limit: give limit=… [rad] or a trailer with hitch_angle_limit"
        )
    if not 0 < lim <= math.pi:
        raise ConfigError(f"limit must be in (0, π] rad, got {lim}")
    if not 0 < tail_fraction <= 1:
        raise ConfigError(f"tail_fraction must be in (0, 1], got {tail_fraction}")
    angles = hitch_angle(_WithTrailer(run, trailer))
    series = [np.abs(angles.at_robot)]
    if angles.at_trailer is not None:
        series.append(np.abs(angles.at_trailer))
    t = angles.t
    first_time, first_joint = None, None
    for k, a in enumerate(series):
        over = np.flatnonzero(a >= lim)
        if not over.size:
            continue
        i = int(over[0])
        if i == 0:
            tc = float(t[0])
        else:
            tc = float(t[i - 1] + (lim - a[i - 1]) / (a[i] - a[i - 1]) * (t[i] - t[i - 1]))
        if first_time is None or tc < first_time:
            first_time, first_joint = tc, _JOINT_NAMES[k]
    peaks = [int(np.argmax(a)) for a in series]
    which = int(np.argmax([a[i] for a, i in zip(series, peaks, strict=True)]))
    peak_i = peaks[which]
    n = t.size
    m = min(n, max(3, math.ceil(tail_fraction * n)))
    tail = series[which][n - m :]
    growing = bool(n >= 3 and np.all(np.diff(tail) > 0))
    pose = np.asarray(run.pose, dtype=float)
    vel = np.asarray(run.velocity_world, dtype=float)
    beta = np.asarray(run.beta, dtype=float)
    hx, hy = trailer.robot_hitch
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    rx, ry = c * hx - s * hy, s * hx + c * hy  # G→H in the world
    vHx = vel[:, 0] - vel[:, 2] * ry
    vHy = vel[:, 1] + vel[:, 2] * rx
    toward = vHx * np.cos(beta) + vHy * np.sin(beta)
    reversing = bool(np.all(toward[n - m :] < 0))
    return JackknifeReport(
        limit=lim,
        exceeded=first_time is not None,
        first_time=first_time,
        first_joint=first_joint,
        peak_angle=float(series[which][peak_i]),
        peak_time=float(t[peak_i]),
        peak_joint=_JOINT_NAMES[which],
        growing_at_end=growing,
        reversing_at_end=reversing,
    )


class _WithTrailer:
    """A run seen with a given trailer spec (the joint type of :func:`hitch_angle`)."""

    def __init__(self, run, trailer: TrailerSpec) -> None:
        self.t, self.pose, self.beta, self.theta = run.t, run.pose, run.beta, run.theta
        self.trailer = trailer
