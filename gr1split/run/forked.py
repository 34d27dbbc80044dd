"""What a worker of a forked joblib pool does around its tasks, so that no teardown hangs.

Both pools (the decomposed games, :mod:`gr1split.run.pool`, and
:class:`gr1split.run.tasks.TaskPool`) are joblib's ``multiprocessing``
backend, that is Python's ``multiprocessing.pool.Pool``: tasks and answers
travel through two pipes, and the answer pipe has a lock shared by every
process that writes to it. The pool is torn down after every run, and at
once when a task fails, a worker is lost, the time limit strikes or Ctrl-C
comes. Two things made that teardown wait forever (both reproduced,
tests/test_forked.py):

- A worker writing a large answer holds the answer pipe's lock while the
  pipe is full. Once the teardown has begun the pool stops reading answers,
  and the parent must write its own end mark under that lock before it
  terminates the workers: it waits for the lock forever. So an answer that
  pickles to over :data:`SPILL_BYTES` goes through a file (:func:`hand_back`,
  :func:`take_back`) and the pipe carries its name; a pipe holds 64 KiB,
  the small answers of 128 workers.
- The teardown terminates the workers with SIGTERM. A worker killed while
  it writes its answer, even a small one, never releases the lock, and the
  pool's task thread, which writes its own end mark under it after the
  workers are gone, waits for it forever (a test that fails a game in the
  pool hung so in a clean clone, 2026-12-21; in a loop, after 13 to 597
  runs). So a worker blocks SIGTERM from the moment its task's answer
  is ready (:func:`hand_back`), or its exception (:func:`failing`), until
  the pool has written it and let it go: a SIGTERM that comes meanwhile
  waits, and kills the worker once the lock is free. Everywhere else
  SIGTERM kills at once, as before, even in the middle of a long CUDD
  operation. (A Python handler that raised ``SystemExit`` was tried
  first: it can run between the lock's acquisition and the ``try`` that
  releases it, and joblib turns a ``SystemExit`` raised in its own code
  around a task into an answer.)

A worker killed outright (SIGKILL: the kernel's out-of-memory killer, or
``kill -9``) can hold a lock too, and then nothing lets it go: an idle
worker holds the task pipe's read lock while it waits for a task (so no
other worker gets one, and the teardown waits for the lock forever; both
reproduced, tests/test_forked.py), and a worker killed while it writes
an answer holds the answer pipe's lock. The pool starts a worker in place
of a dead one, and the :class:`~gr1split.run.supervise.Board` counts the
workers started, so such a death is seen (the run ends, as for a worker
lost in a game). The pool's teardown then first frees the locks
(:func:`_free_from_the_dead`): it stops the pool from starting workers,
kills the others, and releases each lock that stays held (no worker lives
to hold it rightly then; the pool's task thread holds one only for a
moment).
"""

from __future__ import annotations

import functools
import itertools
import os
import pickle
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from gr1split.lean_import import import_joblib
from gr1split.outfile import scratch_inside, write_scratch
from gr1split.run.supervise import Board, GameFailed, describe_failure

# Answers that pickle to more than this many bytes go through a file.
SPILL_BYTES = 512
# A failing task's reason is cut to this many bytes (UTF-8). A failure's
# message in the answer pipe is about 1,350 bytes and twice its reason (the
# exception and the traceback's text), so with the spilled answers every
# message stays under the 4,096 bytes a pipe writes at once, and a worker
# killed outright never leaves half a message there (which the pool would
# wait for the rest of). Measured: a reason of 1,600 bytes made 4,511.
REASON_BYTES = 1_000
# How often a worker's watch thread checks that the parent still runs and
# that no SIGTERM waits too long.
WATCH_SECONDS = 0.25
# How long a SIGTERM may wait for an answer's write before the watch thread
# ends the worker anyway (a write that cannot end: the pipe's reader gone).
SIGTERM_WAIT_SECONDS = 2.0
# How long the teardown of a pool that lost a worker outright waits for the
# pool's worker handler to end, and for each worker it kills.
DEAD_POOL_WAIT_SECONDS = 2.0
# Once those workers are dead, a lock of the pool's pipes still held after this
# long is held by a dead worker (a live thread holds one for a write's time).
DEAD_LOCK_SECONDS = 0.5

_TERM = {signal.SIGTERM}
# Numbers for the files of one worker's large answers.
_ANSWERS = itertools.count()


def start_worker(parent: int) -> None:
    """A pool worker's initializer: its watch thread (:func:`_watch`).

    The thread is started with SIGTERM blocked, and keeps it blocked, so
    that the signal always goes to the main thread, which blocks it only
    while its answer is written.
    """
    signal.pthread_sigmask(signal.SIG_BLOCK, _TERM)
    try:
        threading.Thread(target=_watch, args=(parent,), name="gr1split-worker-watch",
                         daemon=True).start()
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _TERM)


def _start_pool_worker(parent: int, board: Board) -> None:
    """The pool's initializer: count the worker on ``board``, then :func:`start_worker`."""
    board.worker_started()
    start_worker(parent)


def joblib_settings(context, board: Board):
    """joblib's settings for a pool of workers forked by ``context`` that run as this module says.

    Use with :func:`joblib_pool` inside the returned ``parallel_config``;
    ``board`` counts the workers started and is watched while the pool runs.
    """
    import_joblib()
    from joblib import parallel_config

    initializer = functools.partial(_start_pool_worker, os.getpid(), board)
    return parallel_config(backend=_backend_class()(board, context=context,
                                                    initializer=initializer))


@functools.cache
def _backend_class():
    """joblib's ``multiprocessing`` backend, whose teardown survives a worker killed outright.

    Made on first use: joblib is imported only when a pool starts.
    """
    from joblib._parallel_backends import MultiprocessingBackend

    class ForkedPoolBackend(MultiprocessingBackend):
        def __init__(self, board: Board, **kwargs):
            super().__init__(**kwargs)
            self.board = board

        def configure(self, n_jobs=1, parallel=None, **kwargs):
            self.board.closing = False
            self.board.pool_starts(self.effective_n_jobs(n_jobs))
            return super().configure(n_jobs, parallel, **kwargs)

        def terminate(self):
            pool = self._pool
            if pool is not None:
                self.board.closing = True
                if self.board.worker_replaced() or any(p.exitcode is not None
                                                       for p in pool._pool):
                    _free_from_the_dead(pool)
            super().terminate()

    return ForkedPoolBackend


def _free_from_the_dead(pool) -> None:
    """Make a pool that lost a worker outright fit for its teardown (module doc).

    Reads ``multiprocessing.pool.Pool``'s own attributes (Python 3.11): its
    worker handler (which starts workers in place of dead ones), its
    workers, and the task pipe's read lock and the answer pipe's write lock.
    Once no worker lives, only the pool's task thread takes one of those
    locks, and for a moment (a lock released while it held it would fail
    its own release: a traceback from that thread, seen once in a loaded
    run of tests/test_reliability.py).
    """
    from multiprocessing.pool import TERMINATE

    handler = pool._worker_handler
    handler._state = TERMINATE
    pool._change_notifier.put(None)  # it wakes, stops starting workers and ends
    handler.join(DEAD_POOL_WAIT_SECONDS)
    workers = list(pool._pool)
    for worker in workers:
        if worker.exitcode is None:
            worker.kill()
    for worker in workers:
        worker.join(DEAD_POOL_WAIT_SECONDS)
    for lock in (pool._inqueue._rlock, pool._outqueue._wlock):
        # Free, or held for a moment by the pool's task thread (which writes
        # the answer pipe's end mark under its lock): taken and given back.
        # Held all that time: by a dead worker, and let go here.
        lock.acquire(timeout=DEAD_LOCK_SECONDS)
        lock.release()


def joblib_pool(jobs: int):
    """A joblib ``Parallel`` of ``jobs`` workers, one task a batch.

    In a batch of several, the batch's next task would run with SIGTERM
    blocked, from the moment the previous task's answer is ready
    (:func:`hand_back`).
    """
    import_joblib()
    from joblib import Parallel

    return Parallel(n_jobs=jobs, batch_size=1)


def answer_in_worker(board: Board, slot: int, folder: str, what: str, work):
    """In a worker, one task: ``work()`` with its slot of ``board`` marked, its answer handed back.

    Any exception becomes a :class:`GameFailed` that names ``what`` (its
    reason cut to :data:`REASON_BYTES`), with SIGTERM held until the pool
    has written it (:func:`failing`). The
    task's scratch folders go inside ``folder``, the pool's, which the parent
    removes: a worker terminated in the middle of a task leaves none behind.
    """
    board.start(slot)
    try:
        with scratch_inside(folder):
            answer = work()
        return hand_back(answer, folder)
    except Exception as exc:
        reason = describe_failure(exc)
        encoded = reason.encode()
        if len(encoded) > REASON_BYTES:
            reason = encoded[:REASON_BYTES].decode(errors="ignore") + " [...]"
        raise failing(GameFailed(f"{what} failed in a worker: {reason}")) from None
    finally:
        board.finish(slot)


def _watch(parent: int) -> None:
    """The worker's second thread: it ends the worker once orphaned, or once a SIGTERM waits long.

    A worker forked while the pool is torn down (the pool replaces a worker
    that died) would otherwise wait for work forever once its parent is
    gone, holding the run's standard output and error open, so a pipeline
    never sees them close. Linux's parent-death signal does not serve here:
    it fires when the *thread* that forked the worker ends, and the pool's
    own thread forks the replacements and ends at teardown. A SIGTERM held
    back over :data:`SIGTERM_WAIT_SECONDS` means an answer's write that
    does not end (the pipe's reader gone); the worker ends then too.
    """
    waiting_since = None
    while os.getppid() == parent:
        time.sleep(WATCH_SECONDS)
        if signal.SIGTERM not in signal.sigpending():
            waiting_since = None
        elif waiting_since is None:
            waiting_since = time.monotonic()
        elif time.monotonic() - waiting_since >= SIGTERM_WAIT_SECONDS:
            os._exit(128 + signal.SIGTERM)
    os._exit(1)


@dataclass(frozen=True)
class _Spilled:
    """An answer written to a file, by its path."""

    path: str


class _SigtermHeld:
    """SIGTERM blocked from this object's making until it dies; it pickles as its payload.

    In a worker it is a task's answer (or rides on its exception) on the
    way through the pool's pipe: the pool drops it as soon as it has
    written it, and SIGTERM comes through again. The parent only ever
    receives the payload.
    """

    def __init__(self, payload):
        self.payload = payload
        signal.pthread_sigmask(signal.SIG_BLOCK, _TERM)

    def __reduce__(self):
        return _payload, (self.payload,)

    def __del__(self):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _TERM)


def _payload(payload):
    return payload


def hand_back(answer, folder: str) -> _SigtermHeld:
    """In a worker, a task's last step: ``answer``, or the file it is written to when large.

    From here SIGTERM waits until the pool has written the answer (so one
    task a batch: :func:`joblib_pool`).
    """
    data = pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL)
    if len(data) <= SPILL_BYTES:
        return _SigtermHeld(answer)
    path = os.path.join(folder, f"{os.getpid()}-{next(_ANSWERS)}.pickle")
    write_scratch(path, data)
    return _SigtermHeld(_Spilled(path))


def failing(exc: BaseException) -> BaseException:
    """In a worker, a failing task's last step: ``exc``, with SIGTERM held until it is written.

    The pool writes the exception as it writes an answer; the exception
    carries the hold (an attribute that reaches the parent as None) and
    drops it when the pool lets the exception go.
    """
    exc.sigterm_held = _SigtermHeld(None)
    return exc


def take_back(answer):
    """In the parent: the answer a worker handed back (its file read and removed)."""
    if not isinstance(answer, _Spilled):
        return answer
    path = Path(answer.path)
    data = path.read_bytes()
    os.unlink(path)
    return pickle.loads(data)
