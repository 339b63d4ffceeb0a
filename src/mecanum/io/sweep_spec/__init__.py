"""Sweep files: the TOML format of ``docs/formats.md`` ("Sweep files") to a :class:`SweepSpec`.

A sweep file (schema 1)::

    schema_version = 1
    name = "roller-angle"
    robot = "thesis"                 # a preset, a robot file (relative to this file) or [robot]
    objectives = ["electrical_energy_J", "peak_current_A"]
    sampling = "grid"                # or "random" (with samples = N, seed = S)
    chunk_size = 4                   # optional: runs per chunk

    [[parameters]]                   # grid: values = [...], or start/stop/step, or start/stop/num
    name = "roller_angle_deg"
    start = 5
    stop = 90
    step = 5

    [scenario]                       # or several [scenarios.NAME] and a "scenario" parameter
    analysis = "allocate"            # "allocate", "simulate" or "inverse"
    x = "0.05*t**2"
    y = "0.05*t**2"
    t_end_s = 2.0
    dt_s = 0.01
    objective = "voltage"

    [motors.dcx16s]                  # optional: motors the "motor" parameter chooses from
    nominal_voltage_V = 6.0          # keys as the robot file's [motor]
    ...

Every problem of a file is collected and raised once, as a :class:`ConfigError` whose
``problems`` name the file and the key, e.g. ``sweep.toml: parameters[1]
(roller_angle_deg): values[1] = 0: ...``. Expressions are parsed with
:func:`mecanum.expressions.parse_expression` (never evaluated as code). The spec's
:attr:`~mecanum.studies.sweep.SweepSpec.digest` is a SHA-256 of everything that decides
the results, the versions of mecanum and numpy included.
"""

from __future__ import annotations

from mecanum.io.sweep_spec.digest import spec_digest, spec_to_dict, with_digest
from mecanum.io.sweep_spec.parameters import MAX_RUNS
from mecanum.io.sweep_spec.reader import SCHEMA_VERSION, load_sweep_spec, parse_sweep_toml

__all__ = [
    "MAX_RUNS",
    "SCHEMA_VERSION",
    "load_sweep_spec",
    "parse_sweep_toml",
    "spec_digest",
    "spec_to_dict",
    "with_digest",
]
