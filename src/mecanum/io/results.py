"""Time-series CSV files with their JSON sidecars (``docs/formats.md``).

A time series is written as ``FILE.csv`` — a header row of unit-suffixed column
names (``t_s``, ``x_m``, ``phidot1_rad_s``, ...), then one row per sample, SI
values — together with ``FILE.csv.json``, a JSON sidecar that records how the
file was made (command, mecanum version, robot, solver settings) and states the
columns and the number of rows. Both files are written atomically and together:
after a failure neither exists.

Numbers are written as Python's ``repr`` of the float64 value: the shortest text
that reads back as exactly the same float, so a CSV round trip is bit-exact. Tables of
floats are formatted by a compiled copy of that algorithm where ``make kernels`` has built
it (:mod:`mecanum.io._shortest`), the same bytes 8–20 times quicker.
Integer and boolean columns (flags such as ``slip1``) are written as integers
(``0``, ``1``).
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from mecanum.errors import DataFormatError, ShapeError
from mecanum.io.atomic import write_together
from mecanum.io.robot_file import robot_to_dict  # re-exported: the sidecar's "robot" entry

__all__ = [
    "SIDECAR_SCHEMA_VERSION",
    "format_float_rows",
    "read_sidecar",
    "read_timeseries_csv",
    "robot_to_dict",
    "sidecar_path",
    "write_timeseries_csv",
]

#: Version of the sidecar's layout.
SIDECAR_SCHEMA_VERSION = 1
#: Rows formatted per write while streaming a CSV to disk.
_CHUNK_ROWS = 20_000
#: At most this many problems are listed when reading a malformed CSV.
_MAX_PROBLEMS = 10
_FORBIDDEN_IN_NAMES = (",", '"', "\n", "\r")


def sidecar_path(path: str | os.PathLike) -> Path:
    """The sidecar of a CSV: ``FILE.csv`` → ``FILE.csv.json``.

    Examples
    --------
    >>> sidecar_path("out/run.csv").as_posix()
    'out/run.csv.json'
    """
    p = Path(path)
    return p.with_name(p.name + ".json")


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(
        f"sidecar value of type {type(value).__name__} is not JSON serialisable: {value!r}"
    )


def _check_columns(columns: Mapping[str, Any]) -> tuple[list[str], list[np.ndarray]]:
    if not columns:
        raise ShapeError("a time series needs at least one column, got none")
    names = list(columns)
    arrays = []
    problems = []
    for name in names:
        if not isinstance(name, str) or not name.strip() or name != name.strip():
            problems.append(
                f"column name {name!r} must be a non-empty string without surrounding spaces"
            )
        elif any(c in name for c in _FORBIDDEN_IN_NAMES):
            problems.append(f"column name {name!r} must not contain a comma, quote or newline")
        a = np.asarray(columns[name])
        if a.ndim != 1:
            problems.append(f"column {name!r} must be 1-D, got shape {a.shape}")
        elif not (
            np.issubdtype(a.dtype, np.floating)
            or np.issubdtype(a.dtype, np.integer)
            or a.dtype == bool
        ):
            problems.append(f"column {name!r} must hold real numbers, got dtype {a.dtype}")
        arrays.append(a)
    if not problems:
        lengths = {a.shape[0] for a in arrays}
        if len(lengths) > 1:
            sizes = ", ".join(f"{n}: {a.shape[0]}" for n, a in zip(names, arrays, strict=True))
            problems.append(f"columns must have the same length, got {sizes}")
    if problems:
        raise ShapeError("\n".join(problems))
    # Integer and boolean columns (flags such as slip{i}) stay integers: written 0, 1, ...
    return names, [
        a.astype(np.float64 if np.issubdtype(a.dtype, np.floating) else np.int64, copy=False)
        for a in arrays
    ]


def write_timeseries_csv(
    path: str | os.PathLike,
    columns: Mapping[str, Any],
    sidecar: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``path`` (CSV) and ``path + ".json"`` (sidecar) atomically, both or neither.

    Parameters
    ----------
    path : path
        The CSV file; its directory must exist. Existing files are replaced.
    columns : mapping of str to array_like, shape (N,)
        Column name (unit-suffixed, ``docs/formats.md``) → values, in CSV order.
        Float columns are written as ``repr`` of float64, integer and boolean ones as
        integers (``True`` → ``1``).
    sidecar : mapping, optional
        JSON-ready entries merged into the sidecar (``command``, ``robot`` — see
        :func:`robot_to_dict` —, ``solver``, ...); numpy scalars and arrays and
        paths are converted. ``columns``, ``rows`` and ``csv_sha256`` (the SHA-256 of
        the CSV's bytes) are always set from the data, and ``mecanum_version``,
        ``created_utc`` (``SOURCE_DATE_EPOCH`` when set), ``command`` (None unless
        given) and ``schema_version`` are always present.

    Returns
    -------
    Path
        The sidecar's path.

    Raises
    ------
    ShapeError
        For columns that are not 1-D real arrays of one length, or bad names.
    TypeError, ValueError
        For a sidecar value JSON cannot hold (non-finite floats included);
        nothing is written.
    OSError
        If the files cannot be written; nothing is left behind.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> _ = write_timeseries_csv(p, {"t_s": [0.0, 0.1], "x_m": [0.0, 1 / 3]}, {"command": "demo"})
    >>> print(p.read_text())
    t_s,x_m
    0.0,0.0
    0.1,0.3333333333333333
    <BLANKLINE>
    >>> float(read_timeseries_csv(p)["x_m"][1]) == 1 / 3
    True
    """
    from mecanum import __version__

    p = Path(path)
    names, arrays = _check_columns(columns)
    rows = int(arrays[0].shape[0])
    meta: dict[str, Any] = {
        "schema_version": SIDECAR_SCHEMA_VERSION,
        "mecanum_version": __version__,
        "created_utc": _created_utc(),
        "command": None,
        "csv": p.name,
    }
    meta.update(sidecar or {})
    meta["columns"] = names
    meta["rows"] = rows
    meta["csv_sha256"] = "0" * 64  # replaced by the digest of the bytes written

    def sidecar_bytes() -> bytes:
        return (
            json.dumps(meta, indent=2, allow_nan=False, ensure_ascii=False, default=_json_default)
            + "\n"
        ).encode("utf-8")

    # Serialise first: a sidecar JSON cannot hold fails before any file is touched.
    sidecar_bytes()
    all_float = all(a.dtype == np.float64 for a in arrays)
    # A large table is hashed beside its writing (_DigestBeside), a small one inline.
    beside = rows * len(names) >= _SPLIT_VALUES and _cpus() >= 2
    digest = _DigestBeside() if beside else hashlib.sha256()

    def write_csv(fh: BinaryIO) -> None:
        def put(data) -> None:
            digest.update(data)
            fh.write(data)

        put((",".join(names) + "\n").encode("ascii", "backslashreplace"))
        for start in range(0, rows, _CHUNK_ROWS):
            parts = [a[start : start + _CHUNK_ROWS] for a in arrays]
            if all_float:
                for piece in _float_row_pieces(np.column_stack(parts)):
                    put(piece)
            else:  # Python ints and floats side by side
                block = zip(*[a.tolist() for a in parts], strict=True)
                put(("\n".join([",".join(map(repr, row)) for row in block]) + "\n").encode("ascii"))

    def write_sidecar(fh: BinaryIO) -> None:
        # write_together writes the files in the order given: the CSV is complete here.
        meta["csv_sha256"] = digest.hexdigest()
        fh.write(sidecar_bytes())

    side = sidecar_path(p)
    try:
        write_together({p: write_csv, side: write_sidecar})
    finally:
        if beside:
            digest.close()  # a failed write leaves no thread waiting
    return side


class _DigestBeside:
    """The SHA-256 of the pieces given to :meth:`update`, computed in a thread of its own.

    hashlib releases the GIL while it hashes a large buffer, so the digest of a CSV is
    computed while the same bytes are written and fsync'ed (the 6.8 MB of a 10 s run at 1 kHz:
    about 5 ms that no longer add to the 20 ms of writing them and their fsync). The pieces are
    hashed in the order given and must not change until :meth:`hexdigest` returns.
    """

    def __init__(self) -> None:
        import queue
        import threading

        self._sha = hashlib.sha256()
        self._todo: queue.SimpleQueue = queue.SimpleQueue()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._work, name="mecanum-csv-sha256", daemon=True)
        self._thread.start()

    def _work(self) -> None:
        while (piece := self._todo.get()) is not None:
            if self._error is None:
                try:
                    self._sha.update(piece)
                except BaseException as exc:  # raised again in the caller, by hexdigest
                    self._error = exc

    def update(self, piece) -> None:
        self._todo.put(piece)

    def close(self) -> None:
        """Let the thread finish the pieces given and end; idempotent."""
        if self._thread.is_alive():
            self._todo.put(None)
            self._thread.join()

    def hexdigest(self) -> str:
        self.close()
        if self._error is not None:
            raise self._error
        return self._sha.hexdigest()


def format_float_rows(block: np.ndarray) -> bytes | memoryview:
    """The CSV rows of a float table, as :func:`write_timeseries_csv` writes them.

    Parameters
    ----------
    block : ndarray of float64, shape (rows, columns)
        The values, row by row.

    Returns
    -------
    bytes-like
        ``repr`` of each value, ``,`` between the values of a row, ``\\n`` after each row
        (ASCII). Formatted by the compiled formatter (:mod:`mecanum.io._shortest`) where
        ``make kernels`` has built it, else by ``float.__repr__``: the same bytes.

    Examples
    --------
    >>> bytes(format_float_rows(np.array([[0.1, 1e-05], [-0.0, float("nan")]])))
    b'0.1,1e-05\\n-0.0,nan\\n'
    """
    pieces = _float_row_pieces(block)
    return pieces[0] if len(pieces) == 1 else b"".join(pieces)


#: Tables of at least this many values are formatted in two halves side by side, where the
#: process may use two CPUs (the compiled formatter runs without the GIL): 50,000 values
#: take ≈ 3 ms, against ≈ 0.1 ms to start a thread.
_SPLIT_VALUES = 50_000


def _float_row_pieces(block: np.ndarray) -> list:
    """:func:`format_float_rows` as consecutive pieces of bytes (one, or two halves)."""
    block = np.ascontiguousarray(block, dtype=np.float64)
    compiled = _compiled_formatter()
    if compiled is None or block.ndim != 2:
        # float.__repr__ (the shortest round-trip text) is ~0.5 µs a value; numpy's own
        # formatting (astype(str), Dragon4) is slower, and %.17g is not the shortest text.
        text = "\n".join([",".join(map(repr, row)) for row in np.atleast_2d(block).tolist()])
        return [(text + "\n").encode("ascii") if block.size else b""]
    from mecanum.io._shortest_build import MAX_CHARS

    def text(part: np.ndarray) -> memoryview:
        # part is C-contiguous (a row slice of block): the compiled module's one signature,
        # whose layout it does not check
        buffer = np.empty(part.size * (MAX_CHARS + 1), dtype=np.uint8)
        return memoryview(buffer)[: compiled.format_rows(part.view(np.uint64), buffer)]

    if block.size < _SPLIT_VALUES or _cpus() < 2:
        return [text(block)]
    import threading

    half = block.shape[0] // 2
    second: list = []

    def work() -> None:
        try:
            second.append(text(block[half:]))
        except BaseException as exc:  # raised again below, in the caller
            second.append(exc)

    thread = threading.Thread(target=work, name="mecanum-csv-format")
    thread.start()
    try:
        first = text(block[:half])
    finally:
        thread.join()
    if isinstance(second[0], BaseException):
        raise second[0]
    return [first, second[0]]


def _cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _compiled_formatter():
    """The compiled ``repr`` formatter of float tables (:mod:`mecanum.io._shortest_build`), or
    None where it is not built or not current: ``repr`` then writes the same bytes."""
    global _FORMATTER
    if _FORMATTER is False:
        from mecanum.io._shortest_build import current_module

        _FORMATTER = current_module()
    return _FORMATTER


#: The compiled formatter module once looked up (None: not built); False: not looked up yet.
_FORMATTER: Any = False


def _created_utc() -> str:
    """The sidecar's creation time: now, or ``SOURCE_DATE_EPOCH`` when it is set.

    ``SOURCE_DATE_EPOCH`` (seconds since 1970, the reproducible-builds convention) makes
    two runs of the same command write bit-identical sidecars.
    """
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.isdigit():
        when = _dt.datetime.fromtimestamp(int(epoch), _dt.UTC)
    else:
        when = _dt.datetime.now(_dt.UTC)
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


def read_timeseries_csv(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a time-series CSV: column name → float64 array of shape (N,).

    Accepts what :func:`write_timeseries_csv` writes and the usual variants of
    other tools: CRLF line ends, a UTF-8 byte-order mark, quoted cells, spaces
    around numbers, trailing blank lines.

    Raises
    ------
    DataFormatError
        Naming the file, and the line, row and column, for a missing or empty
        file, an empty or duplicate column name, a row with the wrong number of
        cells, or a cell that is not a number (up to ten problems listed).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "log.csv"
    >>> _ = p.write_text("t_s,x_m\\n0,0.5\\n1,oops\\n")
    >>> read_timeseries_csv(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.DataFormatError: ...log.csv: line 3 (row 2), column 'x_m': 'oops' is not a number
    """
    source = os.fspath(path)
    try:
        fh = open(path, newline="", encoding="utf-8-sig")  # closed by the with below
    except FileNotFoundError:
        raise DataFormatError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise DataFormatError(f"{source}: is a directory, not a CSV file") from None
    except OSError as exc:
        raise DataFormatError(f"{source}: cannot read: {exc.strerror or exc}") from None
    problems: list[str] = []
    values: list[list[float]] = []
    with fh:
        reader = csv.reader(fh, skipinitialspace=True)
        try:
            header = next(reader, None)
            if header is None or not any(cell.strip() for cell in header):
                raise DataFormatError(
                    f"{source}: empty file; expected a header row of column names (t_s, ...)"
                )
            names = [cell.strip() for cell in header]
            k = len(names)
            for j, name in enumerate(names, start=1):
                if not name:
                    problems.append(f"{source}: line 1: column {j} has an empty name")
            for name in sorted({n for n in names if n and names.count(n) > 1}):
                problems.append(
                    f"{source}: line 1: column {name!r} appears "
                    f"{names.count(name)} times; names must be unique"
                )
            if problems:
                raise DataFormatError("\n".join(problems))
            blank_at = None
            row = 0
            for cells in reader:
                if not cells or (len(cells) == 1 and not cells[0].strip()):
                    blank_at = blank_at or reader.line_num
                    continue
                row += 1
                line = reader.line_num
                if blank_at is not None:
                    problems.append(
                        f"{source}: line {blank_at}: blank line inside the data (before row {row})"
                    )
                    blank_at = None
                if len(cells) != k:
                    problems.append(
                        f"{source}: line {line} (row {row}): {len(cells)} cells, "
                        f"but the header has {k} columns"
                    )
                else:
                    try:
                        values.append([float(c) for c in cells])
                    except ValueError:
                        for name, cell in zip(names, cells, strict=True):
                            if not _is_number(cell):
                                problems.append(
                                    f"{source}: line {line} (row {row}), column "
                                    f"{name!r}: {cell!r} is not a number"
                                )
                if len(problems) >= _MAX_PROBLEMS:
                    problems.append(f"{source}: stopped after {_MAX_PROBLEMS} problems")
                    break
        except UnicodeDecodeError as exc:
            raise DataFormatError(f"{source}: not a UTF-8 text file ({exc.reason})") from None
        except csv.Error as exc:
            raise DataFormatError(f"{source}: line {reader.line_num}: {exc}") from None
    if problems:
        raise DataFormatError("\n".join(problems))
    data = np.array(values, dtype=float).reshape(len(values), k)
    return {name: np.ascontiguousarray(data[:, j]) for j, name in enumerate(names)}


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def read_sidecar(path: str | os.PathLike) -> dict[str, Any]:
    """The JSON sidecar of a CSV written by :func:`write_timeseries_csv`.

    Parameters
    ----------
    path : path
        The CSV (``FILE.csv``) or the sidecar itself (``FILE.csv.json``).

    Raises
    ------
    DataFormatError
        If the sidecar is missing or is not a JSON object.
    """
    p = Path(path)
    side = p if p.name.endswith(".json") else sidecar_path(p)
    try:
        data = json.loads(side.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFormatError(f"{side}: no such file (the sidecar of {p.name})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"{side}: cannot read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise DataFormatError(f"{side}: line {exc.lineno}: invalid JSON: {exc.msg}") from None
    if not isinstance(data, dict):
        raise DataFormatError(f"{side}: expected a JSON object, got {type(data).__name__}")
    return data
