"""The exceptions mecanum raises.

Input problems subclass :class:`ValueError`, computations that fail subclass
:class:`RuntimeError`; all of them subclass :class:`MecanumError`, so a caller
can catch everything mecanum raises on purpose with one ``except``.

The command line maps :class:`InputError` subclasses to exit code 2 and
:class:`ComputationError` subclasses to exit code 1.

Every error may carry structured fields beside its message, so that a caller reads the
time of a singular configuration or the wheel at fault from the error, never from its
text: ``t`` (the time reached [s]), ``state`` (the state vector there), ``wheel`` (a
1-based wheel number) and ``kind`` (a short machine-readable word, e.g. ``"singular"``,
``"limit"``, ``"diverged"``).

>>> err = SingularConfigurationError("t = 2.5 s: singular", t=2.5, kind="singular")
>>> err.t, err.kind, str(err)
(2.5, 'singular', 't = 2.5 s: singular')
"""

from __future__ import annotations

__all__ = [
    "ComputationError",
    "ConfigError",
    "DataFormatError",
    "DomainError",
    "ExpressionError",
    "InputError",
    "MecanumError",
    "ShapeError",
    "SimulationError",
    "SingularConfigurationError",
]


class MecanumError(Exception):
    """Base class of every error mecanum raises on purpose.

    Parameters
    ----------
    *args
        The message (one line per problem), as for :class:`Exception`.
    t : float, optional
        Time reached when the error happened [s].
    state : array_like, optional
        State vector at ``t`` (its layout is the raising model's).
    wheel : int, optional
        The 1-based wheel the error concerns.
    kind : str, optional
        A short machine-readable word for what happened.
    """

    def __init__(self, *args, t=None, state=None, wheel=None, kind=None):
        super().__init__(*args)
        self.t = None if t is None else float(t)
        self.state = state
        self.wheel = wheel
        self.kind = kind


class InputError(MecanumError, ValueError):
    """Something given to mecanum is invalid (CLI exit code 2)."""


class ConfigError(InputError):
    """A robot, trailer or scenario specification is invalid.

    ``problems`` holds every problem found, one line each, so that a file with
    several mistakes is reported once and completely.
    """

    def __init__(
        self,
        message: str | None = None,
        *,
        problems: list[str] | tuple[str, ...] = (),
        **fields,
    ):
        self.problems: tuple[str, ...] = tuple(problems) if problems else (message or "",)
        super().__init__(message if message is not None else "\n".join(self.problems), **fields)


class ShapeError(InputError):
    """An array has the wrong shape."""


class DomainError(InputError):
    """A value lies outside the domain where it has a meaning."""


class DataFormatError(InputError):
    """A data file (CSV log, bag) does not follow its documented format."""


class ExpressionError(InputError):
    """An expression in ``t`` is malformed, unsafe or evaluates to a non-finite value."""


class ComputationError(MecanumError, RuntimeError):
    """A computation on valid input failed (CLI exit code 1)."""


class SingularConfigurationError(ComputationError):
    """A linear system of the model is singular: the requested quantity is not determined."""


class SimulationError(ComputationError):
    """A time integration failed: integrator failure, non-finite state or divergence."""
