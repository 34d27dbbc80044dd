"""The one way gr1split writes a file: never damaging what the path points to.

Every command that writes (strategies, DOT, and whatever else a command
produces) opens its output with :func:`output`. The rules, by what the path
names when the write starts:

- ``-`` or None: standard output, written straight through.
- A symbolic link: resolved first (through every link), and the rules below
  apply to the real target, in the real target's folder; the link stays.
- An existing file that is not a regular file (a device such as
  ``/dev/null`` or ``/dev/full``, a FIFO, a socket): written to directly,
  no temporary file, no rename (renaming over it would replace the device).
- A regular file, or a path that does not exist yet: the text goes to a
  temporary file in the target's folder, which is flushed and fsynced,
  given the old file's mode (and, where the process may, its owner; a new
  file gets ``0666`` less the umask), renamed over the target, and the folder
  is fsynced after the rename, so a crash right after the answer loses
  nothing. A reader never sees half a file.

Any failure (a missing folder, no permission, a full disk, an error raised by
the code producing the text) removes the temporary file and leaves the old
file untouched. An operating-system failure becomes an :class:`OutputError`,
``cannot write PATH: reason``, which the CLI reports with exit status 3
(never 1, which means "unrealizable" or "the strategy is wrong").

Scratch files, for a library that reads and writes only files (``dd``'s
DDDMP texts, :mod:`gr1split.game.bddio`), go into a private temporary folder
(:func:`scratch_folder`, :func:`write_scratch`) that is removed, with them,
when the work is done (a pool's workers make theirs inside the pool's own
folder, :func:`scratch_inside`); no output path is involved.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO

from gr1split.errors import RunError


class OutputError(RunError):
    """An output file that could not be written (exit status 3)."""


@contextmanager
def output(path: str | os.PathLike | None, binary: bool = False) -> Iterator[IO]:
    """A stream that writes ``path`` by the module's rules, committed on a clean exit.

    Text streams are UTF-8. Usage::

        with output("strategy.json") as stream:
            stream.write(text)
    """
    if path is None or str(path) == "-":
        stream = sys.stdout.buffer if binary else sys.stdout
        with _reported("standard output"):
            yield stream
            stream.flush()
        return
    shown = os.fspath(path)
    target = os.path.realpath(shown)
    try:
        existing = os.stat(target)
    except FileNotFoundError:
        existing = None
    except OSError as exc:
        raise OutputError(f"cannot write {shown}: {exc.strerror}") from None
    if existing is not None and stat.S_ISDIR(existing.st_mode):
        raise OutputError(f"cannot write {shown}: it is a directory")
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        with _reported(shown):
            with open(target, "wb" if binary else "w", **_text(binary)) as stream:
                yield stream
        return
    with _reported(shown):
        folder = os.path.dirname(target)
        fd, temporary = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(target)}.",
                                         suffix=".tmp")
        try:
            with os.fdopen(fd, "wb" if binary else "w", **_text(binary)) as stream:
                yield stream
                stream.flush()
                os.fsync(stream.fileno())
            _take_over_mode(temporary, existing)
            os.replace(temporary, target)
        except BaseException:
            try:
                os.unlink(temporary)
            except FileNotFoundError:
                pass
            raise
        _sync_folder(folder)


def write_output(path: str | os.PathLike | None, data: str | bytes) -> None:
    """Write ``data`` (text or bytes) to ``path`` by the module's rules."""
    with output(path, binary=isinstance(data, bytes)) as stream:
        stream.write(data)


# Where scratch_folder makes its folders: None for the system's temporary
# folder; inside a pool's folder while a worker runs a task (scratch_inside).
_scratch_parent: str | None = None


@contextmanager
def scratch_folder() -> Iterator[str]:
    """A private temporary folder for scratch files, removed with them on exit.

    A folder that cannot be made or removed is an :class:`OutputError`.
    """
    with _reported("a temporary folder"):
        with tempfile.TemporaryDirectory(prefix="gr1split-", dir=_scratch_parent) as folder:
            yield folder


@contextmanager
def scratch_inside(folder: str) -> Iterator[None]:
    """Make :func:`scratch_folder` put its folders inside ``folder`` meanwhile.

    A pool's worker runs its tasks so, inside the folder the parent made for
    the pool: a worker killed in the middle of a task (the pool's teardown
    terminates them) leaves its scratch files there, and the parent removes
    them with that folder.
    """
    global _scratch_parent
    before, _scratch_parent = _scratch_parent, folder
    try:
        yield
    finally:
        _scratch_parent = before


def write_scratch(path: str, data: bytes) -> None:
    """Write a scratch file inside a :func:`scratch_folder` (no one else reads it: no rename)."""
    with open(path, "wb") as stream:
        stream.write(data)


def _text(binary: bool) -> dict:
    return {} if binary else {"encoding": "utf-8", "newline": ""}


@contextmanager
def _reported(shown: str) -> Iterator[None]:
    """Turn an operating-system failure into an :class:`OutputError` naming the path."""
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot write {shown}: {exc.strerror or exc}") from None


def _take_over_mode(temporary: str, existing: os.stat_result | None) -> None:
    """Give the temporary file the old file's mode and owner, or a new file's mode."""
    if existing is None:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        return
    os.chmod(temporary, stat.S_IMODE(existing.st_mode))
    mine = os.stat(temporary)
    if (mine.st_uid, mine.st_gid) != (existing.st_uid, existing.st_gid):
        try:
            os.chown(temporary, existing.st_uid, existing.st_gid)
        except PermissionError:
            pass  # only root may give a file away: the file is the writer's from now on
        os.chmod(temporary, stat.S_IMODE(existing.st_mode))  # chown may clear set-id bits


def _sync_folder(folder: str) -> None:
    """fsync a folder, so that a rename inside it survives a crash."""
    fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
