"""Trajectories whose components are expressions in ``t``, differentiated symbolically."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass
from typing import Any

import numpy as np

from mecanum.errors import DomainError, ShapeError
from mecanum.expressions import Expression, parse_expression
from mecanum.trajectory.base import Trajectory, _finite_float

__all__ = ["ExpressionTrajectory"]


def _check_domain(t_start: Any, t_end: Any) -> tuple[float | None, float | None]:
    start = None if t_start is None else _finite_float(t_start, "t_start")
    end = None if t_end is None else _finite_float(t_end, "t_end")
    if start is not None and end is not None and not start < end:
        raise DomainError(f"t_start = {start!r} s must be less than t_end = {end!r} s")
    return start, end


@dataclass(frozen=True, slots=True)
class ExpressionTrajectory(Trajectory):
    """A trajectory whose components are expressions in ``t``.

    Derivatives are exact: they are the symbolic derivatives of the
    expressions (:meth:`~mecanum.expressions.Expression.derivative`).

    Parameters
    ----------
    x, y : str or Expression
        Position of G in the world frame [m] as functions of ``t`` [s].  Text is
        parsed with :func:`~mecanum.expressions.parse_expression`, named
        ``"x"`` and ``"y"`` in error messages.
    psi : str or Expression, default "0"
        Heading [rad], named ``"psi"``.
    t_start, t_end : float or None, default None
        Time domain [s] (keyword only); None means unbounded.

    Raises
    ------
    ExpressionError
        If a text is not a valid expression.
    DomainError
        If the domain is not finite or ``t_start >= t_end``.
    TypeError
        If a component is neither text nor an Expression.

    Examples
    --------
    >>> from mecanum.trajectory import ExpressionTrajectory
    >>> traj = ExpressionTrajectory("cos(t)", "sin(t)", "t")
    >>> traj.velocity(0.0).tolist()
    [-0.0, 1.0, 1.0]
    >>> print(traj)
    x(t) = cos(t), y(t) = sin(t), psi(t) = t
    """

    x: Expression | str
    y: Expression | str
    psi: Expression | str = "0"
    _: KW_ONLY
    t_start: float | None = None
    t_end: float | None = None

    def __post_init__(self) -> None:
        for attr in ("x", "y", "psi"):
            value = getattr(self, attr)
            if isinstance(value, str):
                object.__setattr__(self, attr, parse_expression(value, name=attr))
            elif not isinstance(value, Expression):
                raise TypeError(f"{attr} must be a str or an Expression, got {value!r}")
        start, end = _check_domain(self.t_start, self.t_end)
        object.__setattr__(self, "t_start", start)
        object.__setattr__(self, "t_end", end)

    @classmethod
    def from_strings(
        cls,
        x: str,
        y: str,
        psi: str = "0",
        names: Sequence[str] = ("--x", "--y", "--psi"),
        *,
        t_start: float | None = None,
        t_end: float | None = None,
    ) -> ExpressionTrajectory:
        """Build from text, naming each component as the caller wishes in messages.

        Parameters
        ----------
        x, y, psi : str
            Expressions in ``t`` for x [m], y [m] and psi [rad].
        names : sequence of 3 str, default ("--x", "--y", "--psi")
            Names of the three texts in error messages (e.g. the CLI flags).
        t_start, t_end : float or None, default None
            Time domain [s].

        Returns
        -------
        ExpressionTrajectory
            The trajectory.

        Raises
        ------
        ExpressionError
            If a text is not a valid expression; the message names its flag.
        ShapeError
            If ``names`` does not hold exactly three names.

        Examples
        --------
        >>> from mecanum.trajectory import ExpressionTrajectory
        >>> ExpressionTrajectory.from_strings("t", "2*t").pose(1.0).tolist()
        [1.0, 2.0, 0.0]
        >>> ExpressionTrajectory.from_strings("t", "2*u")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        mecanum.errors.ExpressionError: --y: unknown name 'u' in '2*u'; allowed: ...
        """
        names = tuple(names)
        if len(names) != 3:
            raise ShapeError(f"names must hold 3 names (x, y, psi), got {len(names)}")
        return cls(
            parse_expression(x, name=names[0]),
            parse_expression(y, name=names[1]),
            parse_expression(psi, name=names[2]),
            t_start=t_start,
            t_end=t_end,
        )

    def _components(self) -> tuple[Expression, Expression, Expression]:
        return self.x, self.y, self.psi  # type: ignore[return-value]

    def _pose(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c(t) for c in self._components()], axis=-1)

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c.derivative(1)(t) for c in self._components()], axis=-1)

    def _acceleration(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c.derivative(2)(t) for c in self._components()], axis=-1)

    def __str__(self) -> str:
        x, y, psi = self._components()
        return f"x(t) = {x}, y(t) = {y}, psi(t) = {psi}"
