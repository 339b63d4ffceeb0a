"""The ``serve`` command: the interactive explorer as a local web app (``docs/explorer.md``)."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

from mecanum.cli._common import EXIT_OK, Commands, UsageError, number

__all__ = ["add_parser", "run_serve"]


def add_parser(commands: Commands) -> None:
    """Add ``serve``."""
    f = commands.add(
        "serve",
        "the interactive explorer: a local web app",
        "Serve the explorer page: set roller angles, wheel layout and a trajectory and see "
        "the wheel rates, torques and the robot's animation update. Binds 127.0.0.1 (this "
        "machine only) unless --host says otherwise; Ctrl-C or SIGTERM stops it.",
    )
    f.one("--host", default="127.0.0.1", metavar="H", help="address to bind; default 127.0.0.1")
    f.one("--port", default="8765", metavar="P", help="port; 0 picks a free one; default 8765")
    f.one(
        "--max-samples",
        default="20001",
        metavar="N",
        help="time samples one request may ask for; default 20001",
    )
    f.switch("--log", help="log every request on stderr")
    f.parser.set_defaults(handler=run_serve)


def run_serve(args: argparse.Namespace) -> int:
    """``mecanum serve``: serve until interrupted."""
    problems: list[str] = []
    port = number(args.port, "--port", problems)
    if port is not None and not (port == int(port) and 0 <= port <= 65535):
        problems.append(f"--port must be an integer in [0, 65535], got {args.port}")
    samples = number(args.max_samples, "--max-samples", problems)
    if samples is not None and not (samples == int(samples) and samples >= 2):
        problems.append(f"--max-samples must be an integer >= 2, got {args.max_samples}")
    if problems:
        raise UsageError(problems=problems)
    from mecanum.server import Limits, make_server

    server = make_server(
        args.host, int(port), limits=Limits(max_samples=int(samples)), log=args.log
    )
    loopback = args.host in ("127.0.0.1", "localhost", "::1")
    if not loopback:
        print(
            f"mecanum: warning: serving on {args.host}: other machines can reach the explorer",
            file=sys.stderr,
        )
    reach = "this machine only" if loopback else f"reachable on {args.host}"
    print(f"serving the explorer on {server.url} ({reach}; Ctrl-C to stop)", flush=True)
    try:
        with _stop_on_sigterm():
            server.serve_forever()
    except (KeyboardInterrupt, _Terminated):
        pass
    finally:
        server.server_close()
    return EXIT_OK


class _Terminated(BaseException):
    """SIGTERM arrived: stop serving (raised by the signal handler in the main thread).

    A BaseException, as KeyboardInterrupt is: raised wherever the main thread happens to be,
    it must pass the ``except Exception`` of socketserver's request handling (which reports an
    error and serves on), not be taken for a failed request.
    """


def _raise_terminated(signum: int, frame: object) -> None:
    raise _Terminated


@contextlib.contextmanager
def _stop_on_sigterm() -> Iterator[None]:
    """While inside: SIGTERM ends ``serve_forever`` as Ctrl-C does, so ``serve`` exits 0.

    Python's default for SIGTERM kills the process on the spot (exit status −15, no
    ``server_close``); this handler instead raises :class:`_Terminated` in the main thread,
    which interrupts the wait for the next connection at once. The previous handler is put
    back on the way out. Signal handlers belong to the main thread: elsewhere (``serve``
    called from another thread) nothing is installed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
