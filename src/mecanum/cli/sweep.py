"""The ``sweep`` command: a parameter sweep from a sweep file (``docs/cli.md``, ``docs/sweeps.md``).

``mecanum sweep SPEC.toml --out DIR`` runs the sweep's chunks in local processes (or on
a Dask cluster with ``--scheduler``), stores each finished chunk in ``DIR/chunks/`` as it
arrives (a rerun after an interruption skips them), then writes ``DIR/results.csv`` with
its sidecar, ``DIR/results.parquet`` (with pyarrow) and ``DIR/<objective>.png``.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_force,
    fmt,
    lines,
    out_dir,
)
from mecanum.errors import ComputationError, InputError, MecanumError

__all__ = ["add_parser", "run_sweep_command"]

#: Local worker processes at most (more than this is a typo, not a machine).
_MAX_WORKERS = 1024


def add_parser(commands: Commands) -> None:
    """Add ``sweep``."""
    f = commands.add(
        "sweep",
        "a parameter sweep from a sweep file, local or on a Dask cluster",
        "Run one analysis per point of a grid or a random sample over robot parameters "
        "(sweep file: docs/formats.md 'Sweep files', docs/sweeps.md). Finished chunks are "
        "kept in DIR/chunks: a rerun after an interruption resumes.",
    )
    f.parser.add_argument("spec", metavar="SPEC.toml", help="the sweep file")
    f.one(
        "--out",
        required=True,
        metavar="DIR",
        help="output directory (created if missing): results.csv (+ .json), results.parquet, "
        "<objective>.png, chunks/",
    )
    f.one(
        "--workers",
        metavar="N",
        help="local worker processes; default the number of CPUs; 1 runs in this process",
    )
    f.one(
        "--scheduler",
        metavar="ADDR",
        help="run on this Dask scheduler (tcp://HOST:PORT) instead of local processes; "
        "needs mecanum[dask]",
    )
    f.one(
        "--max-chunks",
        metavar="K",
        help="compute at most K chunks, then stop (run again to continue)",
    )
    f.switch("--json", help="print a JSON summary instead of text")
    add_force(f)
    f.parser.set_defaults(handler=run_sweep_command)


def _count(text: str | None, flag: str, problems: list[str], maximum: int) -> int | None:
    if text is None:
        return None
    try:
        value = int(text)
    except ValueError:
        problems.append(f"{flag} must be a whole number >= 1, got {text!r}")
        return None
    if not 1 <= value <= maximum:
        problems.append(f"{flag} must be between 1 and {maximum}, got {text}")
        return None
    return value


def _check_flags(args: argparse.Namespace, problems: list[str]) -> dict[str, Any]:
    workers = _count(args.workers, "--workers", problems, _MAX_WORKERS)
    max_chunks = _count(args.max_chunks, "--max-chunks", problems, 10**9)
    scheduler = args.scheduler
    if scheduler is not None:
        if args.workers is not None:
            problems.append(
                "--workers sets local processes; with --scheduler the Dask cluster's workers "
                "run the sweep: give one of the two"
            )
        if "://" not in scheduler or scheduler.split("://", 1)[1] == "":
            problems.append(
                f"--scheduler must be a scheduler address such as tcp://HOST:PORT, got "
                f"{scheduler!r}"
            )
    return {"workers": workers, "max_chunks": max_chunks, "scheduler": scheduler}


def _load_spec(text: str, problems: list[str]):
    from mecanum.io.sweep_spec import load_sweep_spec

    try:
        return load_sweep_spec(text)
    except InputError as exc:
        problems.extend(lines(exc))
        return None


def _backend(flags: dict[str, Any]):
    from mecanum.sweeps import DaskBackend, InlineBackend, ProcessBackend

    if flags["scheduler"] is not None:
        backend = DaskBackend(flags["scheduler"])
        backend.open()  # connection and version problems are exit 2, before any file
        return backend
    if flags["workers"] == 1:
        return InlineBackend()
    return ProcessBackend(flags["workers"])


def _progress_bar(total: int, initial: int):
    """A tqdm bar of runs on stderr; silent when stderr is not a terminal."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="run",
        desc="sweep",
        file=sys.stderr,
        disable=not sys.stderr.isatty(),
        dynamic_ncols=True,
    )


def run_sweep_command(args: argparse.Namespace) -> int:
    """``mecanum sweep``: run (or resume) a sweep and write its table and figures."""
    problems: list[str] = []
    flags = _check_flags(args, problems)
    spec = _load_spec(args.spec, problems)
    from mecanum.io.sweep_store import RESULT_FILES

    names = (*RESULT_FILES, *(f"{o}.png" for o in (spec.objectives if spec else ())))
    out = out_dir(args.out, "--out", problems, force=args.force, names=names)
    store = finished = None
    if spec is not None and out is not None:
        from mecanum.io.sweep_store import open_store

        try:
            store, finished = open_store(out, spec, force=args.force)
        except InputError as exc:
            problems.extend(lines(exc))
    if problems:
        raise UsageError(problems=problems)

    backend = _backend(flags)
    try:
        result = _run(spec, backend, store, finished, flags, out)
    finally:
        if hasattr(backend, "close"):
            backend.close()
    if result is None:
        done = len(store.load())
        message = (
            f"sweep {spec.name!r}: {done} of {spec.n_chunks} chunks finished, kept in "
            f"{store.chunks_dir}; run the same command again to continue"
        )
        if args.json:
            print(json.dumps({"complete": False, "chunks": spec.n_chunks, "finished": done}))
        else:
            print(message)
        return EXIT_OK
    files = _write(args, spec, result, backend, out)
    summary = _summary(spec, result, backend, files)
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
    else:
        for line in _summary_lines(summary):
            print(line)
    return EXIT_OK


def _run(spec, backend, store, finished, flags, out):
    """The sweep, each new chunk stored as it arrives; a failure of the machinery is exit 1."""
    from mecanum.sweeps import run_sweep

    out.mkdir(exist_ok=True)
    store.write_manifest()
    done_runs = sum(len(c.runs) for c in finished.values())
    with _progress_bar(spec.n_runs, done_runs) as bar:
        try:
            return run_sweep(
                spec,
                backend=backend,
                finished=finished,
                on_chunk=store.save,
                progress=bar.update,
                max_chunks=flags["max_chunks"],
            )
        except KeyboardInterrupt:
            kept = len(store.load())
            print(
                f"mecanum: sweep interrupted: {kept} of {spec.n_chunks} chunks finished, kept "
                f"in {store.chunks_dir}; run the same command again to resume",
                file=sys.stderr,
            )
            raise
        except MecanumError:
            raise
        except Exception as exc:  # a worker that died, a lost cluster: not the model's fault
            kept = len(store.load())
            raise ComputationError(
                f"the sweep stopped after {kept} of {spec.n_chunks} chunks: "
                f"{type(exc).__name__}: {exc}; the finished chunks are kept in "
                f"{store.chunks_dir}: run the same command again to resume"
            ) from exc


def _write(args, spec, result, backend, out) -> list[str]:
    from mecanum.io.sweep_spec import spec_to_dict
    from mecanum.io.sweep_store import write_results
    from mecanum.report.sweep import sweep_figures

    figures = sweep_figures(result)  # rendered before any file is written
    sidecar = {
        "command": ["mecanum", *args.argv],
        "subcommand": "sweep",
        "spec_source": args.spec,
        "spec_digest": spec.digest,
        "spec": spec_to_dict(spec),
        "backend": {"name": backend.name, "workers": backend.workers},
        "chunks": {
            "total": spec.n_chunks,
            "computed": result.computed_chunks,
            "reused": result.reused_chunks,
        },
        "failed_runs": result.n_failed,
    }
    try:
        paths = write_results(out, result, sidecar, extra=figures)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    return [str(p) for p in paths]


def _summary(spec, result, backend, files: list[str]) -> dict[str, Any]:
    best = {}
    for k, (name, run) in enumerate(result.best().items()):
        if run is None:
            best[name] = None
            continue
        best[name] = {
            "run": run,
            "value": float(result.objectives[run, k]),
            "parameters": {p.name: result.values[run][j] for j, p in enumerate(spec.parameters)},
        }
    return {
        "complete": True,
        "name": spec.name,
        "runs": spec.n_runs,
        "failed_runs": result.n_failed,
        "chunks": spec.n_chunks,
        "computed_chunks": result.computed_chunks,
        "reused_chunks": result.reused_chunks,
        "backend": backend.name,
        "workers": backend.workers,
        "best": best,
        "files": files,
    }


def _summary_lines(s: dict[str, Any]) -> list[str]:
    from mecanum.studies.sweep import OBJECTIVES

    out = [
        f"sweep {s['name']!r}: {s['runs']} runs ({s['failed_runs']} failed) in {s['chunks']} "
        f"chunks ({s['computed_chunks']} computed, {s['reused_chunks']} reused) on "
        f"{s['backend']} ({s['workers']} workers)"
    ]
    for name, best in s["best"].items():
        if best is None:
            out.append(f"  {name}: every run failed")
            continue
        values = ", ".join(
            f"{k} = {v if isinstance(v, str) else fmt(v)}" for k, v in best["parameters"].items()
        )
        unit = OBJECTIVES[name][0]
        out.append(
            f"  smallest {name}: {fmt(best['value'])} {unit} at run {best['run']} ({values})"
        )
    out.append(f"wrote {', '.join(s['files'])}")
    return out
