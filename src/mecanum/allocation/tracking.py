"""The closed loop, (A15): an allocation's inputs fed back through the forward dynamics.

:func:`closed_loop` drives :func:`mecanum.simulate.simulate_dynamics` with the allocated
torques or voltages, evaluated exactly at every time the integrator asks for, and measures
how well the run tracks the trajectory (:class:`ClosedLoopResult`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mecanum.allocation.energy import _cumulative
from mecanum.allocation.model import AllocationModel
from mecanum.allocation.results import AllocationResult
from mecanum.allocation.sampling import _body_motion
from mecanum.errors import ConfigError, ShapeError
from mecanum.geometry import RobotSpec
from mecanum.trajectory import Trajectory

__all__ = ["ClosedLoopResult", "closed_loop"]


class _PlannedInputs:
    """The allocation's torques or voltages as exact functions of time (pointwise re-solve)."""

    def __init__(self, model: AllocationModel, trajectory: Trajectory, drive: str) -> None:
        self.model, self.trajectory, self.drive = model, trajectory, drive
        self._key: float | None = None
        self._value: np.ndarray | None = None

    def values(self, t) -> np.ndarray:
        scalar = np.ndim(t) == 0
        if scalar and self._key == float(t):
            return self._value
        times = np.atleast_1d(np.asarray(t, dtype=float))
        inv = self.model._inverse(_body_motion(self.trajectory, times))
        out = inv.torques
        if self.drive == "voltage":
            out = self.model.voltages(out, inv.wheel_rates)
        if scalar:
            self._key, self._value = float(t), out[0]
            return out[0]
        return out.reshape(*np.shape(t), -1)

    def component(self, i: int) -> Callable[[Any], Any]:
        return lambda t: self.values(t)[..., i]


@dataclass(frozen=True, slots=True, eq=False)
class ClosedLoopResult:
    """The allocated inputs fed back through the forward dynamics, and how well they track.

    Attributes
    ----------
    run : DynamicRun
        The simulation (:func:`mecanum.simulate.simulate_dynamics`).
    reference_pose : ndarray, shape (N, 3)
        The trajectory's pose at the run's times.
    position_error : ndarray, shape (N,)
        |(x, y) − (x, y)_ref| [m].
    heading_error : ndarray, shape (N,)
        |ψ − ψ_ref| [rad].
    path_length : float
        ∫ |(ẋ, ẏ)| dt of the reference over the run [m].
    drive : str
        ``"torque"`` or ``"voltage"``.
    """

    run: Any
    reference_pose: np.ndarray
    position_error: np.ndarray
    heading_error: np.ndarray
    path_length: float
    drive: str

    @property
    def max_position_error(self) -> float:
        """max |Δ(x, y)| [m]."""
        return float(np.max(self.position_error))

    @property
    def relative_position_error(self) -> float:
        """max |Δ(x, y)| divided by the path length."""
        return self.max_position_error / self.path_length if self.path_length > 0 else math.inf

    @property
    def max_heading_error(self) -> float:
        """max |Δψ| [rad]."""
        return float(np.max(self.heading_error))

    def describe(self) -> str:
        """The tracking error in one line."""
        return (
            f"{self.drive} drive: max position error {self.max_position_error:.3g} m "
            f"({self.relative_position_error:.3g} of the {self.path_length:.4g} m path), "
            f"max heading error {self.max_heading_error:.3g} rad"
        )


def closed_loop(
    robot: RobotSpec,
    allocation: AllocationResult,
    *,
    method: str = "adaptive",
    drive: str | None = None,
    step: float | None = None,
    rtol: float | None = None,
) -> ClosedLoopResult:
    """Feed an allocation's torques (or voltages) into the forward dynamics and measure tracking.

    The inputs are evaluated exactly at every time the integrator asks for, by solving the
    allocation there afresh (inverse dynamics of the trajectory, then the same QP): no
    interpolation error. The run starts from the trajectory's pose and velocity at t[0] and
    is sampled on a uniform grid from t[0] to t[-1] with the allocation's mean spacing (the
    allocation's own times when they are uniform); the reference is the trajectory there.

    Parameters
    ----------
    robot : RobotSpec
        The robot simulated; usually ``allocation.robot``, another spec shows the effect of
        a model mismatch.
    allocation : AllocationResult
    method : {"adaptive", "rk4"}, default "adaptive"
    drive : {"torque", "voltage"}, optional
        Default ``"voltage"`` for a voltage-objective allocation, else ``"torque"``.
    step : float, optional
        RK4 step [s].
    rtol : float, optional
        Adaptive tolerance (default that of :func:`~mecanum.simulate.simulate_dynamics`).

    Returns
    -------
    ClosedLoopResult

    Notes
    -----
    This is feed-forward: no feedback corrects a deviation, so the error measures the
    allocation's consistency with the forward dynamics plus the integration error (A15).
    The simulation does not saturate the inputs: at infeasible samples the least-violating
    allocation still meets the dynamics and is tracked.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.allocation import allocate
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 11))
    >>> bool(closed_loop(preset("thesis"), res).relative_position_error < 1e-9)
    True
    """
    from mecanum.simulate import DEFAULT_RTOL, simulate_dynamics  # the layer above: on use

    if not isinstance(allocation, AllocationResult):
        raise ConfigError(
            f"allocation must be an AllocationResult, got {type(allocation).__name__}"
        )
    if drive is None:
        drive = "voltage" if allocation.objective == "voltage" else "torque"
    if drive not in ("torque", "voltage"):
        raise ConfigError(f"drive must be 'torque' or 'voltage', got {drive!r}")
    t = allocation.t
    if t.size < 2:
        raise ShapeError("closed_loop needs an allocation of at least 2 samples")
    planned = _PlannedInputs(allocation.model, allocation.trajectory, drive)
    funcs = [planned.component(i) for i in range(allocation.model.n_wheels)]
    dt = float(t[-1] - t[0]) / (t.size - 1)
    kwargs = {"torques": funcs} if drive == "torque" else {"voltages": funcs}
    run = simulate_dynamics(
        robot,
        **kwargs,
        t_start=float(t[0]),
        t_end=float(t[-1]),
        dt=dt,
        initial_pose=allocation.pose[0],
        initial_velocity_world=allocation.velocity_world[0],
        method=method,
        step=step,
        rtol=DEFAULT_RTOL if rtol is None else rtol,
    )
    traj = allocation.trajectory
    ref = traj.pose(run.t)
    pos_err = np.hypot(run.pose[:, 0] - ref[:, 0], run.pose[:, 1] - ref[:, 1])
    head_err = np.abs(run.pose[:, 2] - ref[:, 2])
    speed = np.hypot(*traj.velocity(run.t)[:, :2].T)
    length = float(_cumulative(speed, run.t)[-1])
    return ClosedLoopResult(
        run=run,
        reference_pose=ref,
        position_error=pos_err,
        heading_error=head_err,
        path_length=length,
        drive=drive,
    )
