"""Keep-out regions of the plan: circles and axis-aligned rectangles the centre of mass avoids.

The regions bound the position of G (world frame); inflate them by the robot's own radius
(and a clearance) to keep the whole robot out. :meth:`KeepOut.depth` is how far points lie
inside, the planner's penalty and its final check ((P14)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.errors import ConfigError

__all__ = ["KeepOut"]


@dataclass(frozen=True, slots=True)
class KeepOut:
    """Regions the centre of mass must stay out of.

    Parameters
    ----------
    circles : tuple of (x, y, r)
        Centre [m] and radius [m] > 0.
    rectangles : tuple of (x_min, y_min, x_max, y_max)
        Axis-aligned, world frame [m], x_min < x_max, y_min < y_max.

    Raises
    ------
    ConfigError
        Listing every invalid region.

    Examples
    --------
    >>> k = KeepOut(circles=((1.0, 0.0, 0.5),), rectangles=((3, -1, 4, 1),))
    >>> k.depth(np.array([[1.0, 0.25], [3.5, 0.0], [2.0, 0.0]])).round(3).tolist()
    [0.25, 0.5, 0.0]
    """

    circles: tuple[tuple[float, float, float], ...] = ()
    rectangles: tuple[tuple[float, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        problems = []
        circles = tuple(tuple(float(v) for v in c) for c in self.circles)
        rects = tuple(tuple(float(v) for v in r) for r in self.rectangles)
        for i, c in enumerate(circles):
            if len(c) != 3 or not np.all(np.isfinite(c)) or not c[2] > 0:
                problems.append(f"keep-out circle {i + 1}: needs X,Y,R with R > 0, got {c}")
        for i, r in enumerate(rects):
            if len(r) != 4 or not np.all(np.isfinite(r)) or not (r[0] < r[2] and r[1] < r[3]):
                problems.append(
                    f"keep-out rectangle {i + 1}: needs XMIN,YMIN,XMAX,YMAX with "
                    f"XMIN < XMAX and YMIN < YMAX, got {r}"
                )
        if problems:
            raise ConfigError(problems=problems)
        object.__setattr__(self, "circles", circles)
        object.__setattr__(self, "rectangles", rects)

    def __bool__(self) -> bool:
        return bool(self.circles or self.rectangles)

    def depth(self, points: np.ndarray, inflate: float = 0.0) -> np.ndarray:
        """How far each point (N, 2) lies inside the regions grown by ``inflate`` [m], (N,).

        The largest depth over the regions: 0 outside all of them.
        """
        p = np.asarray(points, dtype=float)
        out = np.zeros(p.shape[0])
        for x, y, r in self.circles:
            d = r + inflate - np.hypot(p[:, 0] - x, p[:, 1] - y)
            out = np.maximum(out, d)
        for x0, y0, x1, y1 in self.rectangles:
            # inside: the distance to the nearest side (grown rectangle)
            dx = np.minimum(p[:, 0] - (x0 - inflate), (x1 + inflate) - p[:, 0])
            dy = np.minimum(p[:, 1] - (y0 - inflate), (y1 + inflate) - p[:, 1])
            out = np.maximum(out, np.minimum(dx, dy))
        return out

    def region_of(self, point) -> str | None:
        """The region (in words) that contains ``point`` (x, y), or None."""
        p = np.asarray(point, dtype=float)[None, :2]
        for i, (x, y, r) in enumerate(self.circles):
            if np.hypot(p[0, 0] - x, p[0, 1] - y) < r:
                return f"keep-out circle {i + 1} ({x:g}, {y:g}, r = {r:g})"
        for i, rect in enumerate(self.rectangles):
            if KeepOut(rectangles=(rect,)).depth(p)[0] > 0:
                return f"keep-out rectangle {i + 1} {rect}"
        return None
