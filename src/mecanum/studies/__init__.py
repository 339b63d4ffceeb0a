"""Studies: questions asked of the model over a range of designs or inputs.

Each study is a function of specs and settings that returns an immutable result
with ``columns()`` for a CSV and a plain-text formatter; studies compute, they
never write files or plot (the report and the command line do that).

* :mod:`mecanum.studies.roller_angle` — the effect of the roller angle δ
  (thesis §2.3, Table 2.1): the printed table replayed, why it cannot be right,
  and the study it was after.
"""

from __future__ import annotations

from mecanum.studies.roller_angle import (
    PRINTED_TABLE_2_1,
    RollerStudyResult,
    format_table,
    roller_study,
)

__all__ = ["PRINTED_TABLE_2_1", "RollerStudyResult", "format_table", "roller_study"]
