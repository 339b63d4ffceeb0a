"""A sweep's directory: finished chunks (for resuming), the manifest and the results table.

Layout of ``OUT_DIR``::

    chunks/manifest.json        the spec's digest, the numbers of runs and chunks
    chunks/chunk-000000.json    one file per finished chunk, written atomically
    results.csv                 one row per run (+ results.csv.json, the sidecar)
    results.parquet             the same table, when pyarrow is installed

A chunk file holds the digest of the spec it belongs to, its runs, their parameter
values, objectives (``null`` for NaN: a failed run) and error messages; floats are
written as the shortest text that reads back bit for bit, so a resumed sweep's table
equals an uninterrupted one. Chunks of another spec (a different digest) are never
mixed in: :func:`open_store` refuses them, or with ``force`` deletes them.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mecanum.errors import InputError
from mecanum.io.atomic import atomic_write_text, write_together
from mecanum.studies.sweep import ChunkResult, SweepResult, SweepSpec

__all__ = [
    "RESULT_FILES",
    "SweepStore",
    "open_store",
    "read_results_csv",
    "results_bytes",
    "write_results",
]

#: Files of the results table in ``OUT_DIR`` (the Parquet file only with pyarrow).
RESULT_FILES = ("results.csv", "results.csv.json", "results.parquet")
_MANIFEST = "manifest.json"
_SCHEMA = 1


class SweepStore:
    """The ``chunks/`` directory of one sweep: reads and writes its chunk files."""

    def __init__(self, directory: str | os.PathLike, spec: SweepSpec) -> None:
        if not spec.digest:  # a spec built in Python: key its chunks all the same
            from mecanum.io.sweep_spec import with_digest

            spec = with_digest(spec)
        self.directory = Path(directory)
        self.chunks_dir = self.directory / "chunks"
        self.spec = spec

    def chunk_path(self, index: int) -> Path:
        return self.chunks_dir / f"chunk-{index:06d}.json"

    def write_manifest(self) -> None:
        """Create ``chunks/`` and its manifest (before the first chunk is computed)."""
        self.chunks_dir.mkdir(exist_ok=True)
        manifest = {
            "schema_version": _SCHEMA,
            "digest": self.spec.digest,
            "name": self.spec.name,
            "n_runs": self.spec.n_runs,
            "chunk_size": self.spec.effective_chunk_size,
            "n_chunks": self.spec.n_chunks,
        }
        atomic_write_text(self.chunks_dir / _MANIFEST, json.dumps(manifest, indent=2) + "\n")

    def save(self, chunk: ChunkResult) -> Path:
        """Write one finished chunk atomically."""
        data = {
            "schema_version": _SCHEMA,
            "digest": self.spec.digest,
            "chunk": chunk.index,
            "runs": list(chunk.runs),
            "values": [list(v) for v in chunk.values],
            "objectives": [[v if math.isfinite(v) else None for v in o] for o in chunk.objectives],
            "errors": list(chunk.errors),
        }
        path = self.chunk_path(chunk.index)
        atomic_write_text(path, json.dumps(data, allow_nan=False) + "\n")
        return path

    def load(self) -> dict[int, ChunkResult]:
        """The finished chunks of this spec; a file that does not belong is left out."""
        found: dict[int, ChunkResult] = {}
        for index in range(self.spec.n_chunks):
            chunk = self._read(self.chunk_path(index), index)
            if chunk is not None:
                found[index] = chunk
        return found

    def _read(self, path: Path, index: int) -> ChunkResult | None:
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None  # missing (not finished) or unreadable: computed again
        n_obj = len(self.spec.objectives)
        try:
            if data["digest"] != self.spec.digest or data["chunk"] != index:
                return None
            objectives = tuple(
                tuple(math.nan if v is None else float(v) for v in row)
                for row in data["objectives"]
            )
            chunk = ChunkResult(
                index=index,
                runs=tuple(int(r) for r in data["runs"]),
                values=tuple(tuple(v) for v in data["values"]),
                objectives=objectives,
                errors=tuple(str(e) for e in data["errors"]),
            )
        except (KeyError, TypeError, ValueError):
            return None
        start = index * self.spec.effective_chunk_size
        expected = tuple(range(start, min(self.spec.n_runs, start + len(chunk.runs))))
        sizes = {len(chunk.values), len(chunk.objectives), len(chunk.errors), len(chunk.runs)}
        if chunk.runs != expected or sizes != {len(expected)} or not expected:
            return None
        if any(len(o) != n_obj for o in chunk.objectives):
            return None
        return chunk


def open_store(
    directory: str | os.PathLike, spec: SweepSpec, *, force: bool = False, flag: str = "--out"
) -> tuple[SweepStore, dict[int, ChunkResult]]:
    """The store of ``directory`` and the chunks of ``spec`` finished in it before.

    Raises
    ------
    InputError
        If ``directory/chunks`` holds chunks of another sweep (a changed spec, robot or
        mecanum version) and ``force`` is false. With ``force`` they are deleted.
    """
    store = SweepStore(directory, spec)
    spec = store.spec
    manifest_path = store.chunks_dir / _MANIFEST
    if not store.chunks_dir.exists():
        return store, {}
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        digest = manifest["digest"]
    except (OSError, ValueError, KeyError, TypeError):
        digest = None
    if digest == spec.digest:
        return store, store.load()
    if not force:
        what = (
            "chunks of another sweep (the spec, its robot or the mecanum/numpy version "
            "changed since they were computed)"
            if digest is not None
            else "files that are not chunks of a mecanum sweep"
        )
        raise InputError(
            f"{flag} {directory}: {store.chunks_dir} holds {what}; give --force to discard "
            f"them and start over, or choose another {flag}"
        )
    for path in store.chunks_dir.glob("chunk-*.json"):
        path.unlink()
    manifest_path.unlink(missing_ok=True)
    return store, {}


# -- the results table ------------------------------------------------------------------------


def _cell(value: Any) -> str:
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    return str(value)


def results_bytes(result: SweepResult) -> bytes:
    """The results table as CSV: a header, one row per run; floats as ``repr`` (bit-exact).

    Cells that hold a comma, a quote or a line break (error messages) are quoted as
    RFC 4180 says.
    """
    columns = result.columns()
    names = list(columns)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    rows = zip(*(list(columns[n]) for n in names), strict=True)
    writer.writerows([_cell(v) for v in row] for row in rows)
    return buffer.getvalue().encode("utf-8")


def _parquet_bytes(result: SweepResult, sidecar_text: str) -> bytes | None:
    """The table as Parquet (sidecar in the schema metadata), or None without pyarrow."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    arrays = {}
    for name, column in result.columns().items():
        if isinstance(column, np.ndarray):
            arrays[name] = pa.array(column)
        else:
            arrays[name] = pa.array([str(v) for v in column], type=pa.string())
    table = pa.table(arrays).replace_schema_metadata({"mecanum": sidecar_text})
    sink = io.BytesIO()
    pq.write_table(table, sink)
    return sink.getvalue()


def write_results(
    directory: str | os.PathLike,
    result: SweepResult,
    sidecar: Mapping[str, Any],
    *,
    parquet: bool = True,
    extra: Mapping[str, bytes] | None = None,
) -> list[Path]:
    """Write ``results.csv``, its sidecar and (with pyarrow) ``results.parquet`` together.

    ``extra`` (file name → bytes, e.g. the figures) is written in the same group: every
    file appears, or none does.

    Returns
    -------
    list of Path
        The files written.
    """
    from mecanum import __version__
    from mecanum.io.results import _created_utc  # SOURCE_DATE_EPOCH: reproducible sidecars

    d = Path(directory)
    table = results_bytes(result)
    meta = {
        "schema_version": _SCHEMA,
        "mecanum_version": __version__,
        "created_utc": _created_utc(),
        "command": None,
        "csv": "results.csv",
        **sidecar,
        "columns": list(result.columns()),
        "rows": len(result.values),
        "csv_sha256": hashlib.sha256(table).hexdigest(),  # as every sidecar (docs/formats.md)
    }
    text = json.dumps(meta, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
    files: dict[Path, bytes] = {
        d / "results.csv": table,
        d / "results.csv.json": text.encode("utf-8"),
    }
    if parquet:
        data = _parquet_bytes(result, text)
        if data is not None:
            files[d / "results.parquet"] = data
    for name, data in (extra or {}).items():
        files[d / name] = data
    write_together(files)
    return list(files)


def read_results_csv(path: str | os.PathLike) -> dict[str, list[str]]:
    """The columns of a results CSV as text cells (``float()`` reads numbers back exactly)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not rows:
        raise InputError(f"{path}: empty file; expected a header row")
    header, body = rows[0], rows[1:]
    return {name: [r[k] for r in body] for k, name in enumerate(header)}
