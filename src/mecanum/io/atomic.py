"""Atomic file output: a file appears complete, or not at all.

Every output of mecanum is written through this module: the bytes go to a
temporary file in the destination directory, are flushed and fsync'ed, and the
temporary file is then renamed over the destination with :func:`os.replace`
(atomic on POSIX and Windows within one file system). A failure at any point
removes the temporary file, so a crash or an error never leaves a partial
file behind.

:func:`write_together` extends this to a group of files (a CSV and its JSON
sidecar): all temporary files are written first, then renamed one after the
other; if a rename fails, the files already renamed are rolled back (a file
that existed before is restored from a hard-link backup), so either every file
of the group appears or none does.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import BinaryIO

from mecanum.errors import InputError

__all__ = [
    "Content",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_not_existing",
    "check_output_path",
    "write_together",
]

#: What :func:`write_together` writes to a file: its bytes, or a function that writes
#: them to the open (binary) temporary file, for outputs too large to hold in memory.
Content = bytes | Callable[[BinaryIO], None]

_UMASK: int | None = None


def _default_mode() -> int:
    """0o666 minus the process umask: the mode ``open(path, "w")`` would give."""
    global _UMASK
    if _UMASK is None:
        # os.umask can only be read by setting it; restore it at once.
        _UMASK = os.umask(0o022)
        os.umask(_UMASK)
    return 0o666 & ~_UMASK


def check_output_path(path: str | os.PathLike, *, what: str = "output file") -> Path:
    """``path`` as a :class:`~pathlib.Path`, if a file can be written there.

    Checked before any work is done, so that a long computation is not lost to
    a typo in the output path.

    Raises
    ------
    InputError
        If the directory of ``path`` does not exist or ``path`` is a directory.

    Examples
    --------
    >>> check_output_path("/no/such/dir/out.csv", what="--out")
    Traceback (most recent call last):
    ...
    mecanum.errors.InputError: --out /no/such/dir/out.csv: directory /no/such/dir does not exist
    """
    p = Path(path)
    parent = p.parent
    if not parent.is_dir():
        raise InputError(f"{what} {p}: directory {parent} does not exist")
    if p.is_dir():
        raise InputError(f"{what} {p} is a directory; give a file name")
    return p


def check_not_existing(*paths: str | os.PathLike, what: str = "output file") -> None:
    """Refuse to replace files that exist (the command line's default without ``--force``).

    Raises
    ------
    InputError
        Naming the first of ``paths`` that exists.

    Examples
    --------
    >>> check_not_existing("/", what="--out")
    Traceback (most recent call last):
    ...
    mecanum.errors.InputError: --out /: exists already; give --force to replace it
    """
    for path in paths:
        if os.path.lexists(path):
            raise InputError(f"{what} {path}: exists already; give --force to replace it")


def _write_temp(path: Path, data: Content) -> Path:
    """Write ``data`` to a new temporary file next to ``path``; return its path."""
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    tmp = Path(name)
    try:
        with os.fdopen(fd, "wb") as fh:
            if callable(data):
                data(fh)
            else:
                fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            mode = stat.S_IMODE(path.stat().st_mode)  # keep the mode of a replaced file
        except FileNotFoundError:
            mode = _default_mode()
        os.chmod(tmp, mode)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return tmp


def _fsync_dir(directory: Path) -> None:
    """Make a rename durable (POSIX); a no-op where directories cannot be opened."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_together(files: Mapping[str | os.PathLike, Content]) -> None:
    """Write several files so that either all of them appear or none does.

    Parameters
    ----------
    files : mapping of path to bytes or callable
        Destination paths (their directories must exist) and their contents: the
        bytes, or a function that writes them to the binary file it is given.
        Existing files are replaced.

    Raises
    ------
    OSError
        If a file cannot be written; then no destination has changed. Any
        exception raised by a content function propagates the same way.

    Notes
    -----
    All contents are first written to temporary files in the destination
    directories and fsync'ed; only then are they renamed into place. Should a
    rename fail, the files renamed so far are removed again, or restored from a
    hard-link backup when they existed before.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> write_together({d / "a.csv": b"t_s\\n0\\n", d / "a.csv.json": b"{}"})
    >>> sorted(p.name for p in d.iterdir())
    ['a.csv', 'a.csv.json']
    """
    items = [(Path(p), data if callable(data) else bytes(data)) for p, data in files.items()]
    temps: list[tuple[Path, Path]] = []
    backups: dict[Path, Path | None] = {}
    done: list[Path] = []
    try:
        for path, data in items:
            temps.append((_write_temp(path, data), path))
        for _, path in temps:
            backups[path] = _backup(path)
        for tmp, path in temps:
            os.replace(tmp, path)
            done.append(path)
    except BaseException:
        for path in reversed(done):
            backup = backups.get(path)
            with contextlib.suppress(OSError):
                if backup is not None:
                    os.replace(backup, path)
                    backups[path] = None
                else:
                    path.unlink()
        for tmp, _ in temps:
            with contextlib.suppress(OSError):
                tmp.unlink()
        raise
    finally:
        for backup in backups.values():
            if backup is not None:
                with contextlib.suppress(OSError):
                    backup.unlink()
    for directory in {path.parent for path, _ in items}:
        _fsync_dir(directory)


def _backup(path: Path) -> Path | None:
    """A hard link to an existing ``path`` (to restore it on rollback), else None."""
    if not path.is_file():
        return None
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".bak")
    os.close(fd)
    backup = Path(name)
    try:
        backup.unlink()
        os.link(path, backup)
    except OSError:
        # No hard links on this file system: the old file cannot be restored on
        # a rollback (it is replaced or removed), but no partial file appears.
        with contextlib.suppress(OSError):
            backup.unlink()
        return None
    return backup


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: the complete file or no change at all.

    Raises
    ------
    OSError
        If the file cannot be written; ``path`` is then unchanged.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.bin"
    >>> atomic_write_bytes(p, b"abc"); p.read_bytes()
    b'abc'
    """
    write_together({path: data})


def atomic_write_text(path: str | os.PathLike, text: str, *, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (``\\n`` line ends, no translation).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.txt"
    >>> atomic_write_text(p, "héllo\\n"); p.read_text(encoding="utf-8")
    'héllo\\n'
    """
    write_together({path: text.encode(encoding)})
