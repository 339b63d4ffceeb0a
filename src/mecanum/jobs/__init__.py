"""The job layer: one typed job per analysis, under every front end (``docs/cli.md``).

A front end only translates: an argparse namespace, a scenario table, a sweep point or an
HTTP request becomes one job (a frozen dataclass), ``job.problems()`` lists every input
problem at once (render them with :meth:`Problem.render` in the front end's words),
``job.run()`` returns a :class:`JobResult` (the library's result, the CSV columns, the
sidecar, the summary lines), and :func:`write_result` writes the CSV and its sidecar.

>>> from mecanum.geometry import preset
>>> job = job_for("forward", robot=preset("thesis"), rates=("0", "t"), t_end=1.0, dt=0.0)
>>> [p.render({"dt": "--dt"}) for p in job.problems()]
['--dt must be > 0 s, got 0.0']

Importing this package loads the standard library and :mod:`mecanum.errors` only; each job
imports the library when it checks or runs.
"""

from __future__ import annotations

from mecanum.jobs.allocation import AllocateJob
from mecanum.jobs.base import Job, JobInputError, JobResult, Naming, Problem
from mecanum.jobs.convert import ExportJob, ImportJob
from mecanum.jobs.dynamic import EquationsJob, SimulateJob
from mecanum.jobs.follow import FollowJob
from mecanum.jobs.kinematic import ForwardJob, InverseJob, LayoutJob
from mecanum.jobs.odometry import OdometryJob
from mecanum.jobs.output import write_result
from mecanum.jobs.planning import CheckJob, PlanJob, RetimeJob
from mecanum.jobs.studies import RollerStudyJob
from mecanum.jobs.trailer import TowingJob, TrailerAnalysisJob, TrailerJob
from mecanum.jobs.verify import MountingJob, TestbedJob, Verification, VerifyJob

__all__ = [
    "JOBS",
    "AllocateJob",
    "CheckJob",
    "EquationsJob",
    "ExportJob",
    "FollowJob",
    "ForwardJob",
    "ImportJob",
    "InverseJob",
    "Job",
    "JobInputError",
    "JobResult",
    "LayoutJob",
    "MountingJob",
    "Naming",
    "OdometryJob",
    "PlanJob",
    "Problem",
    "RetimeJob",
    "RollerStudyJob",
    "SimulateJob",
    "TestbedJob",
    "TowingJob",
    "TrailerAnalysisJob",
    "TrailerJob",
    "Verification",
    "VerifyJob",
    "job_for",
    "write_result",
]

#: Every job class by its kind.
JOBS: dict[str, type[Job]] = {
    cls.kind: cls
    for cls in (
        ForwardJob,
        InverseJob,
        LayoutJob,
        SimulateJob,
        EquationsJob,
        AllocateJob,
        TrailerJob,
        TrailerAnalysisJob,
        TowingJob,
        RollerStudyJob,
        VerifyJob,
        MountingJob,
        TestbedJob,
        FollowJob,
        ExportJob,
        ImportJob,
        OdometryJob,
        PlanJob,
        RetimeJob,
        CheckJob,
    )
}


def job_for(kind: str, **fields) -> Job:
    """The job of analysis ``kind`` (a key of :data:`JOBS`) with ``fields``.

    Parameters
    ----------
    kind : str
        ``"forward"``, ``"inverse"``, ``"simulate"``, ``"allocate"``, ``"trailer"``,
        ``"towing"``, ...
    **fields
        The job's fields (see each job's docstring).

    Raises
    ------
    InputError
        For an unknown kind, naming the known ones.
    TypeError
        For a field the job does not have, or a missing one.
    """
    from mecanum.errors import InputError

    try:
        cls = JOBS[kind]
    except KeyError:
        raise InputError(
            f"unknown job kind {kind!r} (known: {', '.join(JOBS)})", kind="unknown"
        ) from None
    return cls(**fields)
