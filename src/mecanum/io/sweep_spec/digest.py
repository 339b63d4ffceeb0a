"""The digest of a sweep: a SHA-256 of everything that decides its numbers.

Finished chunks are reused only under the same digest (:mod:`mecanum.io.sweep_store`): the
resolved robot (not the name of its file), the parameters, scenarios, objectives,
sampling, seed and chunk size, and the versions of mecanum and numpy.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from mecanum.io.robot_file import _motor_dict, robot_to_dict
from mecanum.studies.sweep import SweepSpec

__all__ = ["spec_digest", "spec_to_dict", "with_digest"]


def spec_to_dict(spec: SweepSpec) -> dict[str, Any]:
    """The spec as JSON-ready tables (robot and motors as the robot file writes them)."""
    import dataclasses

    return {
        "name": spec.name,
        "robot": robot_to_dict(spec.robot),
        "sampling": spec.sampling,
        "samples": spec.samples,
        "seed": spec.seed,
        "chunk_size": spec.effective_chunk_size,
        "n_runs": spec.n_runs,
        "objectives": list(spec.objectives),
        "parameters": [dataclasses.asdict(p) for p in spec.parameters],
        "scenarios": [dataclasses.asdict(s) for s in spec.scenarios],
        "motors": {name: _motor_dict(m) for name, m in spec.motors},
    }


def spec_digest(spec: SweepSpec) -> str:
    """SHA-256 (hex) of the spec's tables (its name aside) and the versions of mecanum and numpy.

    Everything that decides a run's numbers is in it: the resolved robot (not the name of
    its file), the parameters, scenarios, objectives, sampling, seed and chunk size.
    """
    import numpy

    from mecanum import __version__

    tables = spec_to_dict(spec)
    del tables["name"]  # a label: renaming a sweep keeps its finished chunks
    content = {"spec": tables, "mecanum": __version__, "numpy": numpy.__version__}
    text = json.dumps(content, sort_keys=True, allow_nan=False, ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def with_digest(spec: SweepSpec) -> SweepSpec:
    """``spec`` with its :func:`spec_digest` set."""
    import dataclasses

    return dataclasses.replace(spec, digest=spec_digest(spec))
