"""The exceptions mecanum raises.

Input problems subclass :class:`ValueError`, computations that fail subclass
:class:`RuntimeError`; all of them subclass :class:`MecanumError`, so a caller
can catch everything mecanum raises on purpose with one ``except``.

The command line maps :class:`InputError` subclasses to exit code 2 and
:class:`ComputationError` subclasses to exit code 1.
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
    """Base class of every error mecanum raises on purpose."""


class InputError(MecanumError, ValueError):
    """Something given to mecanum is invalid (CLI exit code 2)."""


class ConfigError(InputError):
    """A robot, trailer or scenario specification is invalid.

    ``problems`` holds every problem found, one line each, so that a file with
    several mistakes is reported once and completely.
    """

    def __init__(self, message: str | None = None, *, problems: list[str] | tuple[str, ...] = ()):
        self.problems: tuple[str, ...] = tuple(problems) if problems else (message or "",)
        super().__init__(message if message is not None else "\n".join(self.problems))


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
