"""What every job shares: the input problem, the job's protocol and its result.

A job is one analysis with its inputs, as a frozen dataclass (:class:`Job`); a front end
(the command line, a scenario file, a sweep, the explorer) translates its own input into
a job, asks :meth:`Job.problems` for every input problem at once, renders them in its own
words (:meth:`Problem.render`), and otherwise calls :meth:`Job.run`, which returns a
:class:`JobResult`: the library's result, the CSV columns, the sidecar and the summary
lines.

A :class:`Problem` names the job fields it is about as ``{field}`` placeholders, so that
the command line says ``--t-end``, a scenario ``[analysis] t_end_s`` and the explorer its
form field, from one text. ``{field!v}`` is the field's value as the user wrote it (the
front end's text, else the job's value spelled as Python would: ``repr`` of a float), and
``{field[i]!v}`` the i-th (0-based) of a field of several values; literal braces are
doubled, as in :meth:`str.format`.

This module imports the standard library and :mod:`mecanum.errors` only: front ends import
the job layer at start-up.
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

from mecanum.errors import InputError

__all__ = [
    "Job",
    "JobInputError",
    "JobResult",
    "Naming",
    "Problem",
    "literal",
    "spell",
]

_PLACEHOLDER = re.compile(r"\{\{|\}\}|\{(\w+)(?:\[(\d+)\])?(!v)?\}")


def literal(text: str) -> str:
    """``text`` with its braces doubled: a literal part of a :class:`Problem` text.

    Examples
    --------
    >>> literal("set '{t}'")
    "set '{{t}}'"
    """
    return text.replace("{", "{{").replace("}", "}}")


def spell(value: Any) -> str:
    """A job value as a message shows it when the front end has no text of its own.

    Floats as ``repr`` (the shortest text that reads back exactly), sequences joined by
    spaces, None as an empty text.

    Examples
    --------
    >>> spell(2.0), spell((1, 2, 3)), spell(None)
    ('2.0', '1 2 3', '')
    """
    if value is None:
        return ""
    if isinstance(value, tuple | list):
        return " ".join(spell(v) for v in value)
    return repr(value) if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class Problem:
    """One input problem of a job, with placeholders for the fields it names.

    Parameters
    ----------
    text : str
        The message. ``{field}`` stands for the front end's name of a job field,
        ``{field!v}`` for its value as written, ``{field[i]!v}`` for the i-th of its values;
        ``{{`` and ``}}`` are literal braces.
    fields : tuple of str
        The job fields the problem is about, in the order the text names them.
    values : tuple of (str, str)
        The job's own spelling (:func:`spell`) of each ``{field!v}`` (key ``field``) and
        ``{field[i]!v}`` (key ``field[i]``), used when the front end gives no text for it.

    Examples
    --------
    >>> p = Problem("{t_end} ({t_end!v} s) must be greater than {t_start} ({t_start!v} s)",
    ...             ("t_end", "t_start"), (("t_end", "1.0"), ("t_start", "2.0")))
    >>> p.render({"t_end": "--t-end", "t_start": "--t-start"}, texts={"t_end": "1"})
    '--t-end (1 s) must be greater than --t-start (2.0 s)'
    >>> p.render({"t_end": "[analysis] t_end_s", "t_start": "[analysis] t_start_s"})
    '[analysis] t_end_s (1.0 s) must be greater than [analysis] t_start_s (2.0 s)'
    >>> str(p)
    't_end (1.0 s) must be greater than t_start (2.0 s)'
    """

    text: str
    fields: tuple[str, ...] = ()
    values: tuple[tuple[str, str], ...] = ()

    def render(
        self, names: Mapping[str, str] | None = None, *, texts: Mapping[str, str] | None = None
    ) -> str:
        """The message in a front end's words.

        Parameters
        ----------
        names : mapping of str to str, optional
            The front end's name of each field (``{"t_end": "--t-end"}``); a field not in
            it is called by its own name.
        texts : mapping of str to str or sequence of str, optional
            The value of each field as the user wrote it (``{"t_end": "1"}``, several values
            as a sequence: ``{"known": ("1", "2", "3")}``); a field not in it is spelled
            from the job's value.

        Returns
        -------
        str
            One line.
        """
        names = names or {}
        texts = texts or {}
        values = dict(self.values)

        def sub(m: re.Match) -> str:
            token = m.group(0)
            if token in ("{{", "}}"):
                return token[0]
            name, index, value = m.groups()
            if not value:
                return names.get(name, name)
            text = texts.get(name)
            if index is not None:
                if isinstance(text, list | tuple) and int(index) < len(text):
                    return str(text[int(index)])
                return values.get(f"{name}[{index}]", "")
            if text is None:
                return values.get(name, "")
            return text if isinstance(text, str) else " ".join(map(str, text))

        return _PLACEHOLDER.sub(sub, self.text)

    def __str__(self) -> str:
        return self.render()

    @classmethod
    def about(cls, text: str, job: Job | None = None, **values: Any) -> Problem:
        """A problem whose fields are the placeholders of ``text``, in order.

        ``{field!v}`` values are spelled from ``values`` when given, else from ``job``'s
        attribute of that name.

        Examples
        --------
        >>> Problem.about("{dt} must be > 0 s, got {dt!v}", dt=-0.1)
        Problem(text='{dt} must be > 0 s, got {dt!v}', fields=('dt',), values=(('dt', '-0.1'),))
        """
        named: list[str] = []
        spelled: dict[str, str] = {}
        for m in _PLACEHOLDER.finditer(text):
            name, index, value = m.groups()
            if name is None:
                continue
            if name not in named:
                named.append(name)
            key = name if index is None else f"{name}[{index}]"
            if value and key not in spelled:
                v = values[name] if name in values else getattr(job, name, None)
                if index is not None:
                    v = (
                        v[int(index)]
                        if isinstance(v, list | tuple) and int(index) < len(v)
                        else None
                    )
                spelled[key] = spell(v)
        return cls(text, tuple(named), tuple(spelled.items()))


@dataclass(frozen=True)
class Naming:
    """A front end's words for job fields: names (``--t-end``) and texts as written.

    ``Naming()`` calls each field by its own name. Jobs use it to name the inputs in
    errors raised while running (an expression that is not finite at some time: the
    library's message names the expression as the front end calls it).
    """

    names: Mapping[str, str] = field(default_factory=dict)
    texts: Mapping[str, Any] = field(default_factory=dict)

    def __call__(self, text: str, job: Job | None = None, **values: Any) -> str:
        """``text`` (a :class:`Problem` text) rendered in these words."""
        return Problem.about(text, job, **values).render(self.names, texts=self.texts)

    def render(self, problems: Iterable[Problem]) -> list[str]:
        """Each problem rendered in these words."""
        return [p.render(self.names, texts=self.texts) for p in problems]


class JobInputError(InputError):
    """A job's input problems, raised by :meth:`Job.run`.

    ``problems`` holds the rendered lines (as every mecanum input error with several
    problems does), ``structured`` the :class:`Problem` objects.
    """

    def __init__(self, problems: Sequence[Problem], naming: Naming | None = None, **kw: Any):
        naming = naming or Naming()
        kw.setdefault("kind", "input")
        self.structured: tuple[Problem, ...] = tuple(problems)
        self.problems: tuple[str, ...] = tuple(naming.render(self.structured))
        super().__init__("\n".join(self.problems), **kw)


@dataclass(frozen=True, kw_only=True)
class Job(ABC):
    """An analysis with its inputs: a frozen, typed dataclass.

    Subclasses define :meth:`problems` (every input problem at once, ``[]`` when the job
    can run) and :meth:`_run` (the computation on valid input). Their fields hold
    already-loaded specs (``RobotSpec``, ``TrailerSpec``), expression *texts*, numbers as
    floats and wheel lists as tuples of 1-based ints; each subclass documents its fields.

    Attributes
    ----------
    kind : str
        The name :func:`mecanum.jobs.job_for` knows the job by (``"forward"``, ...).
    command : str
        The command-line command that runs the job (the sidecar's ``subcommand``).
    """

    kind: ClassVar[str] = ""
    command: ClassVar[str] = ""

    @abstractmethod
    def problems(self) -> list[Problem]:
        """Every input problem of the job, at once; ``[]`` when it can run."""

    def run(self, *, naming: Naming | None = None) -> JobResult:
        """Run the job.

        Parameters
        ----------
        naming : Naming, optional
            The front end's words for the fields, used in the messages of the errors
            raised (default: the field names).

        Returns
        -------
        JobResult

        Raises
        ------
        JobInputError
            With every problem of :meth:`problems`, rendered in ``naming``; or an input
            problem found while running (e.g. a trajectory that is not twice
            differentiable somewhere).
        ComputationError
            When the computation on valid input fails (with ``t``, ``state``, ``kind``).
        """
        naming = naming or Naming()
        found = self.problems()
        if found:
            raise JobInputError(found, naming)
        return self._run(naming)

    @abstractmethod
    def _run(self, naming: Naming) -> JobResult:
        """The computation on valid input (:meth:`run` has checked :meth:`problems`)."""

    def field_names(self) -> tuple[str, ...]:
        """The names of the job's fields, in order."""
        return tuple(f.name for f in fields(self))


@dataclass(frozen=True, eq=False)
class JobResult:
    """What a job computed, ready for any front end to show or write.

    Parameters
    ----------
    job : Job
        The job that ran.
    value : object
        The library's result (``KinematicRun``, ``DynamicRun``, ``AllocationRun``,
        ``TrailerRun``, ``TowingRun``, a study, a report, ...).
    columns : dict of str to ndarray, shape (N,)
        The CSV columns of the public contract, in order (``docs/formats.md``); empty for
        an analysis without a time series.
    sidecar : dict
        Everything the sidecar records but the command line (``command``) and
        ``created_utc``: ``subcommand``, ``robot_source``, ``robot``, the inputs, the time
        grid, the solver, checks, ...; empty without a CSV.
    summary : tuple of str
        The result in a few lines, as the command line prints them (without the names of
        the files it wrote).
    warnings : tuple of str
        Lines the command line prints as ``mecanum: warning: ...``.
    files : dict of str to bytes
        Other files of the result by name (the report of ``verify``), written by the front
        end where it chooses.
    """

    job: Job
    value: object
    columns: dict[str, Any] = field(default_factory=dict)
    sidecar: dict[str, Any] = field(default_factory=dict)
    summary: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    files: dict[str, bytes] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        """Number of CSV rows (0 without columns)."""
        return len(next(iter(self.columns.values()))) if self.columns else 0
