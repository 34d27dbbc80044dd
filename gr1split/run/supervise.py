"""Watching a run: the board of game states, lost workers, the time limit.

The :class:`Board` lives in shared memory created before the pool forks, so
every worker writes its game's pid, ring and BDD size where the parent can
read them. While the pool runs, :func:`watching` polls the board from a
thread: it forwards progress, and when a worker that was playing a game has
been gone (killed, out of memory), or the pool has started a worker in
place of one that died between games, for :data:`LOST_GRACE_SECONDS`, it
interrupts the main thread, which is waiting inside joblib, with
:class:`WorkerLost`; joblib then terminates the pool.
:func:`time_limit` interrupts the main thread the same way when a run's time
is up. Interrupting only the main thread is what Python's signals allow, so
both need the run to be on the main thread (the CLI's is); elsewhere they are
not armed.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from gr1split.errors import RunError

PENDING, RUNNING, DONE = 0, 1, 2
_FIELDS = 4  # pid, phase, ring, nodes
# How long a game must be seen running in a dead worker before the run stops
# (see watching).
LOST_GRACE_SECONDS = 1.0


class WorkerLost(RunError):
    """A worker process died while it was playing a game."""


class GameFailed(RunError):
    """A game raised an exception in a worker."""


class TimeLimit(RunError):
    """The run's time limit was reached."""


class Board:
    """Per-game status in shared memory: pid, phase, ring, BDD nodes; and the workers started.

    A pool starts its workers once and replaces one only when it died, so a
    worker started past the pool's size (:meth:`pool_starts`,
    :meth:`worker_started`) means one died, whether in a game or between
    games, which no game's slot shows.
    """

    def __init__(self, context, names: list[str], doing: str = "playing game"):
        self.names = names
        self.doing = doing  # what a worker does to a named entry, for messages
        self._cells = context.Array("q", len(names) * _FIELDS, lock=False)
        self._started = context.Value("i", 0)
        self._workers = 0  # the size of the pool being started or running
        self.closing = False  # set while the pool is torn down: no more lost workers

    def start(self, slot: int) -> None:
        self._cells[slot * _FIELDS] = os.getpid()
        self._cells[slot * _FIELDS + 1] = RUNNING

    def ring(self, slot: int, ring: int, nodes: int) -> None:
        self._cells[slot * _FIELDS + 2] = ring
        self._cells[slot * _FIELDS + 3] = nodes

    def finish(self, slot: int) -> None:
        self._cells[slot * _FIELDS + 1] = DONE

    def phase(self, slot: int) -> int:
        return self._cells[slot * _FIELDS + 1]

    def pool_starts(self, workers: int) -> None:
        """In the parent, before a pool of ``workers`` is forked: count its workers from 0."""
        self._workers = workers
        self._started.value = 0

    def worker_started(self) -> None:
        """In a worker, first of all: count it."""
        with self._started.get_lock():
            self._started.value += 1

    def worker_replaced(self) -> bool:
        """Whether the pool has started a worker in place of one that died."""
        return self._started.value > self._workers

    def lost(self) -> str | None:
        """A game that a dead worker was playing when it died, or None.

        A slot read as running in a process found dead afterwards is read
        again: the worker may have finished the game (and the run its
        teardown, which kills the workers) between the two reads. A dead
        process writes no more, so the second read is final. A worker that
        died between games (or writing its answer, after its slot is done)
        shows only as a worker started in its place, and no game is named.
        """
        if self.closing:
            return None
        for slot, (name, pid, phase, _, _) in enumerate(self.rows()):
            if phase == RUNNING and pid and not _alive(pid) and self.phase(slot) == RUNNING:
                return f"the worker {self.doing} {name} (pid {pid}) died (killed, or out of memory)"
        if self.worker_replaced():
            return "a worker process died between tasks (killed, or out of memory)"
        return None

    def rows(self) -> list[tuple[str, int, int, int, int]]:
        """(name, pid, phase, ring, nodes) for every game."""
        cells = self._cells[:]
        return [
            (name, *cells[slot * _FIELDS:(slot + 1) * _FIELDS])
            for slot, name in enumerate(self.names)
        ]


def _alive(pid: int) -> bool:
    """Whether a process exists and is not a zombie (Linux /proc)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] not in ("Z", "X")


def _on_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def watching(board: Board, progress=None, interval: float = 0.05):
    """Poll ``board`` while the pool runs; raise :class:`WorkerLost` on a dead worker."""
    if not _on_main_thread():
        yield
        return
    lost: list[str] = []
    stop = threading.Event()
    main = threading.main_thread().ident

    def interrupt(signum, frame):
        # When the run is already ending (Ctrl-C, the time limit), the pool is
        # being torn down and its workers die for that reason, not this one.
        if sys.exc_info()[0] is None:
            raise WorkerLost(lost[0] if lost else "a worker process was lost")

    def poll():
        dead_since = None  # when a game was first seen running in a dead worker
        while not stop.wait(interval):
            if progress is not None:
                for name, _pid, phase, ring, nodes in board.rows():
                    if phase != PENDING:
                        progress.game(name, "done" if phase == DONE else "running", ring, nodes)
            dead = board.lost()
            if dead is None:
                dead_since = None
                continue
            # A game whose worker died never answers, and the pool would wait
            # for it forever. Once every answer is in, the pool terminates its
            # workers; Board.lost reads a slot again after finding its worker
            # dead, as the teardown may come between the two. The grace is a
            # second guard: a death counts only if the block still runs then.
            dead_since = dead_since or time.monotonic()
            if time.monotonic() - dead_since >= LOST_GRACE_SECONDS:
                lost.append(dead)
                signal.pthread_kill(main, signal.SIGUSR1)
                return

    previous = signal.signal(signal.SIGUSR1, interrupt)
    watcher = threading.Thread(target=poll, name="gr1split-watch", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        stop.set()
        watcher.join()
        signal.signal(signal.SIGUSR1, previous if previous is not None else signal.SIG_DFL)


@contextmanager
def interrupts_for_the_parent():
    """While the block runs, Ctrl-C (SIGINT) interrupts this process and not its forked workers.

    A terminal's Ctrl-C reaches the whole process group. A pool worker that
    takes the KeyboardInterrupt while it holds the pool's task-queue lock
    never releases it, and the parent's pool teardown then waits for that
    lock forever. Forked workers inherit this handler, which raises only in
    the process that installed it: workers carry on until the parent, which
    handles the interrupt, terminates them.
    """
    if not _on_main_thread():
        yield
        return
    parent = os.getpid()

    def on_interrupt(signum, frame):
        if os.getpid() == parent:
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.SIG_DFL)


_PR_SET_PDEATHSIG = 1  # Linux prctl: a signal for the child when its parent dies


def die_with_parent() -> None:
    """Ask Linux to kill this forked process when the thread that forked it ends.

    For a process forked by the main thread for one task (a batch's spec),
    which must not outlive the run. Elsewhere than Linux: nothing to do.
    """
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):
            pass


@contextmanager
def time_limit(seconds: float | None):
    """Raise :class:`TimeLimit` in the main thread after ``seconds`` (None: no limit)."""
    if seconds is None or not _on_main_thread():
        yield
        return

    def expire(signum, frame):
        raise TimeLimit(f"the time limit of {seconds:g} s was reached")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous if previous is not None else signal.SIG_DFL)


def describe_failure(exc: BaseException) -> str:
    """A one-line reason, with CUDD's out-of-memory answer said plainly."""
    if isinstance(exc, MemoryError) or "NULL" in str(exc):
        return "out of memory (the BDD manager could not allocate a node; see --max-memory)"
    return f"{type(exc).__name__}: {exc}"
