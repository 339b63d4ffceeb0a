"""The study jobs: the effect of the roller angle (thesis §2.3, Table 2.1, corrected)."""

from __future__ import annotations

from dataclasses import dataclass, field

from mecanum.jobs._inputs import finite, nonfinite_problems
from mecanum.jobs.base import JobResult, Naming, Problem
from mecanum.jobs.bases import RobotJob

__all__ = ["RollerStudyJob"]


@dataclass(frozen=True, kw_only=True)
class RollerStudyJob(RobotJob):
    """Sweep the roller angle δ of the robot's wheels (``mecanum roller-study``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`) whose wheels get rollers
        (δ, −δ, −δ, δ).
    deltas_deg : tuple of float, optional
        The roller angles to study [deg], each strictly between 0 and 90; default the
        study's own (:data:`mecanum.studies.roller_angle.DEFAULT_DELTAS_DEG`).

    The result's value is the :class:`~mecanum.studies.roller_angle.RollerStudyResult`; its
    columns the table; its summary the table as text.
    """

    kind = "roller-study"
    command = "roller-study"

    deltas_deg: tuple[float, ...] | None = field(default=None, metadata={"unit": "deg"})

    def problems(self) -> list[Problem]:
        """Every roller angle outside (0, 90) deg."""
        found = self.robot_problems() + nonfinite_problems(self)
        for i, delta in enumerate(self.deltas_deg or ()):
            if finite(delta) and not 0 < delta < 90:  # the study's own range, named here
                found.append(
                    Problem.about(
                        f"{{deltas_deg}} {{deltas_deg[{i}]!v}}: roller angles must lie strictly "
                        "between 0 and 90 deg (0 cannot drive, 90 cannot move sideways with "
                        "rollers (δ, −δ, −δ, δ))",
                        self,
                    )
                )
        return found

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.studies.roller_angle import format_table, roller_study

        keywords = {} if self.deltas_deg is None else {"deltas_deg": list(self.deltas_deg)}
        result = roller_study(self.robot, **keywords)
        sidecar = {
            **self.start_sidecar(),
            "rollers": "(delta, -delta, -delta, delta)",
            "deltas_deg": list(result.rates.delta_deg),
        }
        return JobResult(
            job=self,
            value=result,
            columns=result.columns(),
            sidecar=sidecar,
            summary=(format_table(result),),
        )
