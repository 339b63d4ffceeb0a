"""A dynamic towing example beyond the thesis: where does the trailer go?

The thesis leaves the trailer's dynamics as future work; :mod:`mecanum.trailer_dynamics`
supplies them (docs/theory/trailers.md §6). The thesis robot drives a prescribed circle
towing the scenario-1 trailer (conventional wheels, free joint) with
:data:`TOWING_MASSES`, in two cases (:func:`towing_example`): the hitch pin at the
trailer's axle centre (c = 0), where the rod cannot steer the trailer and it jams, and a
drawbar (c = :data:`DRAWBAR`) with bearing friction, where it settles at a steady hitch
angle — with its swept path (:func:`mecanum.studies.towing.swept_path`), hitch angles,
hitch force and power balance.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from mecanum.articulated import TrailerSpec
from mecanum.errors import SingularConfigurationError
from mecanum.geometry import RobotSpec
from mecanum.studies.thesis.trailer_inputs import HALF_TRACK, ROD_LENGTH, TRAILER_WHEEL_RADIUS
from mecanum.studies.towing import HitchAngles, SweptPath, hitch_angle, swept_path
from mecanum.trailer_dynamics import simulate_towing
from mecanum.trajectory import circle

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "DRAWBAR",
    "FRICTION",
    "JAM_RTOL",
    "JAM_T_END",
    "START",
    "SWEPT_FROM",
    "TOWING_DT",
    "TOWING_MASSES",
    "TOWING_T_END",
    "TowingExample",
    "last_lap",
    "towing_example",
    "towing_trailer",
]

#: The robot's prescribed circle: radius [m] and period [s], heading along the tangent.
CIRCLE_RADIUS = 0.5
CIRCLE_PERIOD = 20.0
#: The trailer's masses (illustrative: the thesis gives none), those of docs/theory/trailers.md
#: §6: m_T [kg] and J_T about T [kg·m²], a rod of 0.05 kg with J_r = m_r l²/12, J_t33 [kg·m²].
TOWING_MASSES = dict(
    mass=0.5,
    inertia=3e-3,
    rod_mass=0.05,
    rod_inertia=0.05 * ROD_LENGTH**2 / 12,
    wheel_inertia_axle=1e-4,
)
#: The drawbar: the hitch pin c ahead of the trailer axle [m], and the bearing friction b
#: [N·m·s/rad] of the drawbar case.
DRAWBAR = 0.1
FRICTION = 1e-4
#: Span and output interval of the drawbar run [s]: four laps, long enough to settle; dt
#: keeps the section within its time budget (the integration is adaptive, dt only samples).
TOWING_T_END = 80.0
TOWING_DT = 0.2
#: The c = 0 run: its span passes the jam, and its tolerance (following the fold takes many
#: tiny steps; rtol 1e-6 gives the jam time of rtol 1e-10 to the 8 digits of the message).
JAM_T_END = 4.0
JAM_RTOL = 1e-6
#: The swept path is measured over the last lap, once the trailer has settled: over more than
#: one lap the path overlaps itself and a footprint point counts for one pass only
#: (mecanum.studies.towing), which the transient of the first lap turns into spurious widths.
SWEPT_FROM = TOWING_T_END - CIRCLE_PERIOD
#: Start of both runs: rod and trailer along the robot's heading (ψ0 = 90°, tangent).
START = math.pi / 2


def towing_trailer(trailer_hitch: float) -> TrailerSpec:
    """Scenario 1 (conventional wheels, free joint) of ERRATA TR11 with TOWING_MASSES."""
    return TrailerSpec(
        rod_length=ROD_LENGTH,
        half_track=HALF_TRACK,
        wheel_radius=TRAILER_WHEEL_RADIUS,
        wheel_type="conventional",
        joint="free",
        trailer_hitch=trailer_hitch,
        **TOWING_MASSES,
    )


def last_lap(run, t_from: float = SWEPT_FROM) -> SimpleNamespace:
    """The samples of ``run`` from ``t_from`` on, with the fields swept_path reads."""
    keep = run.t >= t_from - 1e-9
    return SimpleNamespace(
        t=run.t[keep],
        pose=run.pose[keep],
        beta=run.beta[keep],
        theta=run.theta[keep],
        trailer_centre=run.trailer_centre[keep],
    )


def _jam(robot: RobotSpec, trajectory) -> tuple[str, str]:
    try:
        simulate_towing(
            robot,
            towing_trailer(0.0),
            robot_trajectory=trajectory,
            t_end=JAM_T_END,
            dt=JAM_T_END / 4,
            beta0=START + 0.2,
            theta0=START,
            rtol=JAM_RTOL,
        )
    except SingularConfigurationError as exc:
        message = str(exc)
    else:
        raise RuntimeError("the c = 0 towing run did not jam")
    found = re.match(r"t = (\S+) s", message)
    if found is None:
        raise RuntimeError(f"no time in the jam message: {message}")
    return message, found.group(1)


@dataclass(frozen=True, slots=True, eq=False)
class TowingExample:
    """The two towing runs on the robot's circle, and what the drawbar run settles to.

    Attributes
    ----------
    message : str
        The :class:`~mecanum.errors.SingularConfigurationError` of the c = 0 run.
    jam_time : str
        The time it names [s], as printed.
    trailer : TrailerSpec
        The drawbar trailer.
    run : TowingRun
        The drawbar run, 0–TOWING_T_END s.
    swept : SweptPath
        Its swept path over the last lap.
    angles : HitchAngles
        β − ψ and β − θ along the run.
    gamma_peak, gamma_end, gamma_spread : float
        Largest β − θ, its final value and its spread over the last lap [rad].
    trailer_radius : float
        Distance of T from the circle's centre at the end [m].
    force, pull : ndarray, shape (N,)
        |F| at the hitch and its component along the rod [N].
    energy : ndarray, shape (N,)
        T(t) − T(0) [J].
    balance : ndarray, shape (N,)
        ΔT − W + D [J] (0 in exact arithmetic).
    power_error : float
        ``run.checks["power_balance_error"]``.
    width_spread : float
        max − min swept width over the lap [m].
    speed : float
        The robot's speed on its circle [m/s].
    """

    message: str
    jam_time: str
    trailer: TrailerSpec
    run: object
    swept: SweptPath
    angles: HitchAngles
    gamma_peak: float
    gamma_end: float
    gamma_spread: float
    trailer_radius: float
    force: np.ndarray
    pull: np.ndarray
    energy: np.ndarray
    balance: np.ndarray
    power_error: float
    width_spread: float
    speed: float


def towing_example(robot: RobotSpec) -> TowingExample:
    """The c = 0 jam and the drawbar run of ``robot`` on its circle.

    Raises
    ------
    RuntimeError
        If the c = 0 run does not jam, or its message names no time.
    """
    trajectory = circle(radius=CIRCLE_RADIUS, period=CIRCLE_PERIOD, heading="tangent")
    message, t_jam = _jam(robot, trajectory)
    trailer = towing_trailer(DRAWBAR)
    run = simulate_towing(
        robot,
        trailer,
        robot_trajectory=trajectory,
        t_end=TOWING_T_END,
        dt=TOWING_DT,
        beta0=START,
        theta0=START,
        bearing_friction=FRICTION,
    )
    swept = swept_path(robot, trailer, last_lap(run))
    gamma_peak = float(np.max(hitch_angle(run).at_trailer))
    angles = hitch_angle(run)
    gamma = angles.at_trailer
    lap = run.t >= run.t[-1] - CIRCLE_PERIOD
    # The pull along the rod: e1(β) points from the joint J to the hitch H, so F·e1(β).
    pull = run.hitch_force[:, 0] * np.cos(run.beta) + run.hitch_force[:, 1] * np.sin(run.beta)
    energy = run.kinetic_energy - run.kinetic_energy[0]
    return TowingExample(
        message=message,
        jam_time=t_jam,
        trailer=trailer,
        run=run,
        swept=swept,
        angles=angles,
        gamma_peak=gamma_peak,
        gamma_end=float(gamma[-1]),
        gamma_spread=float(np.ptp(gamma[lap])),
        trailer_radius=float(np.hypot(*run.trailer_centre[-1])),
        force=np.hypot(run.hitch_force[:, 0], run.hitch_force[:, 1]),
        pull=pull,
        energy=energy,
        balance=energy - run.input_work + run.dissipated_energy,
        power_error=float(run.checks["power_balance_error"]),
        width_spread=float(np.nanmax(swept.width) - np.nanmin(swept.width)),
        speed=2 * math.pi * CIRCLE_RADIUS / CIRCLE_PERIOD,
    )
