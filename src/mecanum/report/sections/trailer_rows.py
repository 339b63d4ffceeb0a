"""The robot–trailer constraint rows of thesis §2.6, as printed and as the model builds them.

The data (transcribed from the thesis text, with the model's rows in symbols) live in
:mod:`mecanum.studies.thesis.trailer_rows` and
:mod:`mecanum.studies.thesis.trailer_model_rows`; this module re-exports them for the
constraint-matrix section of the demo.
"""

from __future__ import annotations

from mecanum.studies.thesis.trailer_model_rows import MODEL_ROBOT_ROWS, MODEL_ROWS
from mecanum.studies.thesis.trailer_rows import (
    PRINTED,
    PRINTED_ROBOT_ROWS,
    PRINTED_SCENARIO_2_SOLVED,
    MatrixRow,
    PrintedScenario,
    Values,
    columns_of,
)

__all__ = [
    "MODEL_ROBOT_ROWS",
    "MODEL_ROWS",
    "PRINTED",
    "PRINTED_ROBOT_ROWS",
    "PRINTED_SCENARIO_2_SOLVED",
    "MatrixRow",
    "PrintedScenario",
    "Values",
    "columns_of",
]
