"""Where a sweep's chunks run — this process, local processes, a Dask cluster — and the driver.

Every backend executes :func:`~mecanum.sweeps.points.run_chunk` and nothing else,
so a chunk's numbers do not depend on where it ran. :func:`run_sweep` drives a backend over
the chunks not finished yet and hands each finished chunk to a callback as it arrives, so
that the caller can store it (the command line writes it atomically to ``OUT_DIR/chunks/``:
an interrupted sweep resumes where it stopped). This module computes only: it reads and
writes no file.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence

from mecanum.errors import InputError
from mecanum.io.results import _cpus
from mecanum.studies.sweep.results import ChunkResult, SweepResult, assemble
from mecanum.studies.sweep.spec import SweepSpec
from mecanum.sweeps.points import run_chunk

__all__ = ["DaskBackend", "InlineBackend", "ProcessBackend", "run_sweep"]


class InlineBackend:
    """Run the chunks one after the other in this process."""

    name = "inline"
    workers = 1

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        for i in indices:
            yield run_chunk(spec, i)


class ProcessBackend:
    """Run the chunks in ``workers`` local processes (``concurrent.futures``).

    The processes are started with ``forkserver`` where it exists (``spawn``
    elsewhere): a fresh interpreter per worker, not a fork of a process that may hold
    threads (a progress bar's, a Dask client's).

    Parameters
    ----------
    workers : int or None
        Number of processes; default the number of CPUs this process may use.
    """

    name = "processes"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or _cpus()
        if self.workers < 1:
            raise InputError(f"workers must be >= 1, got {self.workers}")

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        method = (
            "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        )
        context = multiprocessing.get_context(method)
        workers = min(self.workers, max(1, len(indices)))
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            pending = {pool.submit(run_chunk, spec, i) for i in indices}
            try:
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in done:
                        yield future.result()
            finally:
                for future in pending:
                    future.cancel()


class DaskBackend:
    """Run the chunks on a Dask cluster (``dask.distributed``, extra ``mecanum[dask]``).

    Parameters
    ----------
    address : str or None
        The scheduler, ``tcp://HOST:PORT``.
    client : distributed.Client or None
        An existing client instead of ``address``; it is not closed.
    timeout : float
        Seconds to wait for the scheduler [s].

    Notes
    -----
    Before any chunk runs, every worker reports the versions of mecanum, numpy and
    scipy it imports; a worker with other versions than this process is refused
    (its numbers could differ in the last bits).
    """

    name = "dask"

    def __init__(self, address: str | None = None, *, client=None, timeout: float = 10.0):
        if (address is None) == (client is None):
            raise InputError("give a scheduler address or a client")
        self.address = address
        self.client = client
        self.timeout = timeout
        self.workers = 0
        self._own = None

    def open(self) -> None:
        """Connect to the scheduler and check the workers (before any chunk is sent).

        Raises
        ------
        InputError
            Without dask.distributed, when the scheduler cannot be reached, when it has
            no workers, or when a worker runs other versions of mecanum, numpy or scipy.
        """
        if self.client is not None:
            self._check_workers(self.client)
            return
        try:
            from distributed import Client
        except ImportError:
            raise InputError(
                "--scheduler needs dask.distributed: pip install mecanum[dask]"
            ) from None
        try:
            self._own = Client(self.address, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(
                f"--scheduler {self.address}: cannot connect to a Dask scheduler: {exc}"
            ) from None
        self.client = self._own
        try:
            self._check_workers(self.client)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Close the client this backend opened (a client given to it stays open)."""
        if self._own is not None:
            self._own.close()
            self._own = None
            self.client = None

    def map(self, spec: SweepSpec, indices: Sequence[int]) -> Iterator[ChunkResult]:
        if self.client is None:
            self.open()
        from distributed import as_completed

        client = self.client
        if not indices:
            return
        remote_spec = client.scatter(spec, broadcast=True, hash=False)
        # one message for every task (client.map), not one per submit
        futures = client.map(run_chunk, [remote_spec] * len(indices), list(indices), pure=False)
        try:
            for future in as_completed(futures, loop=client.loop):
                yield future.result()
        finally:
            client.cancel(futures)

    def _check_workers(self, client) -> None:
        local = _versions()
        try:
            remote = client.run(_versions)
        except Exception as exc:  # a worker that cannot import mecanum, or is gone
            raise InputError(
                f"--scheduler {self.address or client}: the workers cannot run mecanum: "
                f"{type(exc).__name__}: {exc} (install mecanum where the workers run)"
            ) from None
        self.workers = len(remote)
        if not remote:
            raise InputError(f"--scheduler {self.address}: the cluster has no workers")
        for worker, versions in sorted(remote.items()):
            if versions != local:
                raise InputError(
                    f"--scheduler: worker {worker} runs {_show_versions(versions)}, this "
                    f"process {_show_versions(local)}: results would not be identical; "
                    "install the same versions on the workers"
                )


def _versions() -> dict[str, str]:
    import numpy
    import scipy

    import mecanum

    return {"mecanum": mecanum.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__}


def _show_versions(v: Mapping[str, str]) -> str:
    return ", ".join(f"{k} {v[k]}" for k in sorted(v))


def run_sweep(
    spec: SweepSpec,
    *,
    backend=None,
    finished: Mapping[int, ChunkResult] | None = None,
    on_chunk: Callable[[ChunkResult], None] | None = None,
    progress: Callable[[int], None] | None = None,
    max_chunks: int | None = None,
) -> SweepResult | None:
    """Evaluate the chunks not ``finished`` yet on ``backend`` and assemble the table.

    Parameters
    ----------
    spec : SweepSpec
    backend : InlineBackend, ProcessBackend or DaskBackend, default InlineBackend()
    finished : mapping of chunk index to ChunkResult, optional
        Chunks computed before (read back from a sweep directory); not recomputed.
    on_chunk : callable, optional
        Called with each newly computed chunk as soon as it arrives (to store it).
    progress : callable, optional
        Called with the number of runs each newly computed chunk holds.
    max_chunks : int, optional
        Compute at most this many chunks, the first ones not finished (a partial sweep,
        continued by a later call); then None is returned if chunks remain.

    Returns
    -------
    SweepResult or None
        The whole table; None when ``max_chunks`` left chunks to do.
    """
    backend = backend or InlineBackend()
    chunks = dict(finished or {})
    todo = [i for i in range(spec.n_chunks) if i not in chunks]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    computed = 0
    for chunk in backend.map(spec, todo):
        chunks[chunk.index] = chunk
        computed += 1
        if on_chunk is not None:
            on_chunk(chunk)
        if progress is not None:
            progress(len(chunk.runs))
    if any(i not in chunks for i in range(spec.n_chunks)):
        return None
    return assemble(spec, chunks, computed=computed, reused=len(chunks) - computed)
