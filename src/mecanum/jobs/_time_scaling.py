"""Slowing a trajectory down until every written sample meets the limits (``--scale-to-limits``).

:func:`mecanum.allocation.time_scaling` finds the smallest k at which the path points it is
given are feasible; a run is written at the same dt over k times the duration, so it samples
the path between those points too. Where one of them exceeds a limit, k is found again with
them included, until every written sample meets the limits (one to a few rounds in
practice; at most :data:`MAX_REFINEMENTS`).
"""

from __future__ import annotations

from typing import Any

from mecanum.errors import ComputationError, DomainError
from mecanum.jobs._inputs import too_many_rows
from mecanum.jobs.base import JobInputError, Naming, Problem, literal
from mecanum.jobs.summary import fmt

__all__ = ["MAX_REFINEMENTS", "scale_to_limits"]

#: Rounds of re-scaling on the points the written grid samples.
MAX_REFINEMENTS = 10


def scale_to_limits(
    robot, trajectory, as_given, dt: float, limits, objective: str, naming: Naming
) -> tuple[dict[str, Any], Any]:
    """(the sidecar's ``time_scaling`` entry, the allocation of the slowed trajectory).

    Parameters
    ----------
    robot : RobotSpec
    trajectory : Trajectory
        The trajectory as given.
    as_given : AllocationRun
        Its allocation on the grid as given (``as_given.t``, t_start .. t_end).
    dt : float
        The output interval [s], kept for the slowed run.
    limits : ActuatorLimits
    objective : str
    naming : Naming
        The front end's words for ``scale_to_limits`` and ``dt``, in the messages.

    Raises
    ------
    JobInputError
        When the slowed run would have more rows than a run may write.
    ComputationError
        When k cannot be found, or the samples still exceed a limit after
        :data:`MAX_REFINEMENTS` refinements.
    """
    import numpy as np

    from mecanum.allocation import TimeScaledTrajectory, allocate, time_scaling
    from mecanum.simulate import MAX_OUTPUT_ROWS, output_times

    t = as_given.t
    t_start, t_end = float(t[0]), float(t[-1])
    points, refinements = t, 0
    while True:
        try:
            scaled = time_scaling(robot, trajectory, points, limits=limits, objective=objective)
        except DomainError as exc:  # the trajectory itself was allocated at t already
            raise ComputationError(
                naming("{scale_to_limits}: ") + str(exc),
                t=exc.t,
                state=exc.state,
                wheel=exc.wheel,
                kind=exc.kind,
            ) from exc
        k = scaled.k
        if too_many_rows(k * (t_end - t_start) / dt):
            raise JobInputError(
                [
                    Problem.about(
                        f"{{scale_to_limits}}: the trajectory slowed down by k = {k:.6g} lasts "
                        f"{literal(fmt(k * (t_end - t_start)))} s, more than "
                        f"{MAX_OUTPUT_ROWS:,} rows at {{dt}} {literal(fmt(dt))}; choose a "
                        "larger {dt}"
                    )
                ],
                naming,
            )
        if k == 1.0:
            result = as_given
        else:
            grid = output_times(k * t_start, k * t_end, dt)
            traj = TimeScaledTrajectory(trajectory, k)
            result = allocate(robot, traj, grid, objective=objective, limits=limits)
        if result.feasibility.ok:
            break
        if refinements == MAX_REFINEMENTS:
            rep = result.feasibility
            worst = int(np.argmax(rep.relative_excess))
            raise ComputationError(
                naming("{scale_to_limits}: ")
                + f"slowed down by k = {k:.6g}, the samples at "
                + naming("{dt}")
                + f" still exceed a limit by {100 * rep.relative_excess[worst]:.3g} % at "
                f"t = {fmt(result.t[worst])} s after {refinements} refinements of k",
                t=float(result.t[worst]),
                kind="limit",
            )
        refinements += 1
        points = np.union1d(points, result.t / k)  # the path points the file samples
    before = as_given.feasibility
    entry = {
        "k": k,
        "duration_s": k * (t_end - t_start),
        "t_start_s": float(result.t[0]),
        "t_end_s": float(result.t[-1]),
        "original_t_start_s": t_start,
        "original_t_end_s": t_end,
        "monotone_from": scaled.monotone_from,
        "refinements": refinements,
        "as_given": {
            "ok": before.ok,
            "infeasible_samples": int(np.count_nonzero(~before.feasible)),
            "samples": int(t.size),
            "max_relative_excess": float(np.max(before.relative_excess)),
        },
    }
    return entry, result
