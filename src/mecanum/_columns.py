"""The time-series CSV columns of the public contract, written in one place.

Every run (kinematic, dynamic, allocation, trailer, towing) starts its columns with
``t_s, x_m, y_m, psi_rad, xdot_m_s, ydot_m_s, psidot_rad_s`` and continues with
per-wheel groups such as ``phi{i}_rad`` (1-based); ``docs/formats.md``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["motion_columns"]


def motion_columns(t: np.ndarray, pose: np.ndarray, velocity_world: np.ndarray,
                   wheel_groups: Iterable[tuple[str, np.ndarray | None]] = ()
                   ) -> dict[str, np.ndarray]:
    """Time, pose and world velocity columns, then one column per wheel for each group.

    ``wheel_groups`` holds (format, array (N, n)) pairs, e.g. ``("phi{}_rad", angles)``;
    a group whose array is None is left out.

    Examples
    --------
    >>> z = np.zeros((2, 3))
    >>> list(motion_columns(np.zeros(2), z, z, [("phi{}_rad", np.zeros((2, 2)))]))[-3:]
    ['psidot_rad_s', 'phi1_rad', 'phi2_rad']
    """
    cols = {
        "t_s": t,
        "x_m": pose[:, 0],
        "y_m": pose[:, 1],
        "psi_rad": pose[:, 2],
        "xdot_m_s": velocity_world[:, 0],
        "ydot_m_s": velocity_world[:, 1],
        "psidot_rad_s": velocity_world[:, 2],
    }
    for fmt, arr in wheel_groups:
        if arr is None:
            continue
        for i in range(arr.shape[1]):
            cols[fmt.format(i + 1)] = arr[:, i]
    return cols
