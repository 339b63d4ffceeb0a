"""Inverse dynamics and energy-optimal actuation of the wheels, within real motor limits.

A trajectory (x, y, ψ)(t) fixes the body twist ν and its rate ν̇ at every instant,
and through the reduced equations of motion ``M_r ν̇ + c(ν) = J_Bᵀ τ``
(``docs/theory/dynamics.md`` (D7)) the generalized force b = M_r ν̇ + c(ν) the wheels
must supply. With more than three wheels the torques τ are not unique: any step
along null(J_Bᵀ) — the robot's wheels pushing against each other — leaves the motion
unchanged. This module picks the allocation that minimises a cost, as thesis §2.5
does, and goes beyond it:

* **objectives** (``docs/theory/allocation.md`` (A4)–(A8)): ``"torque"`` min Σ τ²
  (the thesis' min Σ M², ``ERRATA.md`` S6), ``"voltage"`` min Σ U² (S9), ``"power"`` min
  electrical power Σ U I. For identical motors all three give the same torques (S8, S9);
  for different motors per wheel each is solved as the weighted least-norm problem it is;
* **limits** (A10)–(A13): per-motor voltage, current, wheel speed and the traction
  (no-slip) limit. Voltage, current and traction bound each τ_i to an interval, so the
  bounded allocation is a small convex QP per sample; where no allocation meets the
  limits the least-violating one is returned and the sample marked infeasible
  (:class:`FeasibilityReport`);
* **time scaling** (A14): the smallest uniform slow-down that makes a trajectory feasible;
* **comparison** with other allocations that meet the same dynamics
  (:func:`compare_allocations`);
* **closed loop** (A15): the allocated inputs fed back through
  :func:`mecanum.simulate.simulate_dynamics`.

The package, one module per concern: :mod:`~mecanum.allocation.sampling` (the trajectory
at the sample times, (A1)–(A3)), :mod:`~mecanum.allocation.limits` (A10),
:mod:`~mecanum.allocation.qp` (the solvers of (A12), (A13)),
:mod:`~mecanum.allocation.model` (the problem of one robot and the allocation along a
trajectory), :mod:`~mecanum.allocation.energy` (motor quantities, powers, energies),
:mod:`~mecanum.allocation.feasibility`, :mod:`~mecanum.allocation.results`,
:mod:`~mecanum.allocation.comparison` (A17), :mod:`~mecanum.allocation.scaling` (A14) and
:mod:`~mecanum.allocation.tracking` (A15). Every public name is importable from
``mecanum.allocation``.

Shapes: time series are time-major, ``(N,)``, ``(N, 3)`` or ``(N, n)`` for N samples and
n wheels. Frames, signs and units are those of ``docs/conventions.md``: pose and
``velocity_world`` in the world frame, ``twist_body`` (vx, vy, ω) in the body frame,
torques positive driving a wheel forward, SI throughout.

Examples
--------
>>> import numpy as np
>>> from mecanum.geometry import preset
>>> from mecanum.trajectory import thesis_lissajous
>>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 5))
>>> res.torques.shape, res.voltages.shape
((5, 4), (5, 4))
>>> bool(np.allclose(res.torques @ res.model.dynamics.kinematics.jacobian,
...                  res.generalized_forces, rtol=1e-12, atol=1e-15))
True
"""

from __future__ import annotations

from mecanum.allocation.comparison import (
    AllocationComparison,
    AllocationSummary,
    compare_allocations,
)
from mecanum.allocation.feasibility import FeasibilityReport, LimitViolation
from mecanum.allocation.limits import FEASIBLE_RTOL, ActuatorLimits, ResolvedLimits
from mecanum.allocation.model import (
    OBJECTIVES,
    AllocationModel,
    SampleAllocation,
    allocate,
    inverse_dynamics,
)
from mecanum.allocation.results import AllocationResult, InverseDynamicsResult
from mecanum.allocation.scaling import TimeScaledTrajectory, TimeScalingResult, time_scaling
from mecanum.allocation.tracking import ClosedLoopResult, closed_loop

__all__ = [
    "FEASIBLE_RTOL",
    "OBJECTIVES",
    "ActuatorLimits",
    "AllocationComparison",
    "AllocationModel",
    "AllocationResult",
    "AllocationSummary",
    "ClosedLoopResult",
    "FeasibilityReport",
    "InverseDynamicsResult",
    "LimitViolation",
    "ResolvedLimits",
    "SampleAllocation",
    "TimeScaledTrajectory",
    "TimeScalingResult",
    "allocate",
    "closed_loop",
    "compare_allocations",
    "inverse_dynamics",
    "time_scaling",
]
