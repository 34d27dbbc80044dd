"""Independent tasks mapped over workers: in-process, a forked pool, or a Dask cluster.

A :class:`TaskPool` runs one task function over batches of items:
``pool.map(items)`` is ``[task(item) for item in items]``, in order, with the
items spread over the workers, and the workers live from the pool's start to
its end, whatever the number of batches (a search that asks many small
batches pays the start-up once). It knows nothing of what a task does: a core
search (:mod:`gr1split.core`) maps the realizability checks of candidate
sub-specs through it, the symbolic verifier its memory certificate's
fixpoints (one per memory value), and any batch of independent checks can.

- One job and no scheduler: in this process, in order.
- ``jobs > 1``: joblib's ``multiprocessing`` backend with the ``fork`` start
  method, as for the decomposed games (:mod:`gr1split.run.pool`). The workers
  are forked when the pool starts and inherit this process's memory then,
  copy-on-write, so a task may read what the caller built before (an encoded
  game in a table of its own module): only items and answers are pickled,
  and ``task`` may be any callable. A worker that dies ends the run with
  :class:`gr1split.run.supervise.WorkerLost`, a task that raises with
  :class:`GameFailed` naming the item (both exit 3). Answers and failures come back as
  :mod:`gr1split.run.forked` says (large ones through files, each written
  with SIGTERM held), so that no teardown of the pool hangs.
- ``scheduler``: on that ``dask.distributed`` cluster (:mod:`gr1split.run.cluster`
  for the connection and its errors), one Dask task an item. A remote worker
  shares no memory with this process: ``task`` must be picklable by
  reference (a module-level function, or a ``functools.partial`` of one),
  each item must carry what the task needs (a spec as text and format, as the
  decomposed games travel), and the task may keep what it builds for later
  items (a table of its module). A task that raises or whose worker is lost
  is run once more; failing again ends the run with ``ClusterError`` (exit 3).
"""

from __future__ import annotations

import functools
import multiprocessing
from collections.abc import Callable, Sequence
from contextlib import ExitStack

from gr1split.errors import RunError
from gr1split.outfile import scratch_folder
from gr1split.run.forked import answer_in_worker, joblib_pool, joblib_settings, take_back
from gr1split.run.supervise import Board, describe_failure, interrupts_for_the_parent, watching

# Pools now running, by key: the task, the board and the folder for large
# answers; forked workers inherit it.
_RUNNING: dict[int, tuple[Callable, Board, str]] = {}


class TaskPool:
    """Workers for batches of one task; use it as a context manager.

    ``capacity`` is the largest batch :meth:`map` will be given (the board
    that watches the forked workers has one slot an item of a batch).
    """

    def __init__(self, task: Callable, *, jobs: int = 1, scheduler: str | None = None,
                 capacity: int = 1):
        self.task = task
        self.jobs = jobs
        self.scheduler = scheduler
        self.capacity = capacity
        self._stack = ExitStack()
        self._parallel = None
        self._client = None
        self._board: Board | None = None

    def __enter__(self) -> TaskPool:
        try:
            self._start()
        except BaseException:
            self._stack.close()
            raise
        return self

    def _start(self) -> None:
        if self.scheduler is not None:
            from gr1split.run.cluster import WORKER_WAIT_SECONDS, ClusterError, connect

            self._client = connect(self.scheduler)
            self._stack.callback(_close, self._client)
            try:
                self._client.wait_for_workers(1, timeout=WORKER_WAIT_SECONDS)
            except (OSError, TimeoutError) as exc:
                raise ClusterError(f"the Dask scheduler at {self.scheduler} has no worker "
                                   f"(waited {WORKER_WAIT_SECONDS:g} s): {exc}") from None
        elif self.jobs > 1:
            context = multiprocessing.get_context("fork")
            self._board = Board(context, [""] * self.capacity, "running")
            key = id(self._board)
            folder = self._stack.enter_context(scratch_folder())  # for large answers
            _RUNNING[key] = (self.task, self._board, folder)
            self._stack.callback(_RUNNING.pop, key)
            self._stack.enter_context(interrupts_for_the_parent())
            self._stack.enter_context(joblib_settings(context, self._board))
            self._parallel = self._stack.enter_context(joblib_pool(self.jobs))

    def __exit__(self, *exc) -> None:
        self._stack.close()

    def map(self, items: Sequence, names: Sequence[str] | None = None) -> list:
        """``[task(item) for item in items]``; ``names`` name the items in failures."""
        items = list(items)
        names = list(names) if names is not None else [f"task {k + 1}"
                                                       for k in range(len(items))]
        if self._client is not None:
            return self._on_cluster(items, names)
        if self._parallel is None or len(items) <= 1:
            return [self.task(item) for item in items]
        if len(items) > self.capacity:
            raise ValueError(f"a batch of {len(items)} items, over the pool's {self.capacity}")
        from joblib import delayed

        board = self._board
        board.names[:len(names)] = names  # read by the watcher, in this process
        with watching(board):
            answers = self._parallel(delayed(_in_worker)(id(board), slot, name, item)
                                     for slot, (name, item) in enumerate(zip(names, items)))
        return [take_back(answer) for answer in answers]

    def _on_cluster(self, items: list, names: list[str]) -> list:
        from gr1split.run.cluster import ATTEMPTS, ClusterError, _distributed

        distributed = _distributed()
        futures = []
        try:
            futures = self._client.map(self.task, items, pure=False, retries=ATTEMPTS - 1)
            return self._client.gather(futures)
        except RunError:
            raise  # the time limit, from this process's own alarm
        except distributed.KilledWorker as exc:
            name = next((n for f, n in zip(futures, names) if f.key == exc.task), "a task")
            raise ClusterError(f"{name} failed on the Dask cluster at {self.scheduler}: its "
                               "worker was lost too many times (killed, or out of memory)"
                               ) from None
        except (OSError, TimeoutError, distributed.TimeoutError) as exc:
            raise ClusterError(f"lost the Dask scheduler at {self.scheduler}: {exc}") from None
        except Exception as exc:
            raise ClusterError(f"a task failed on the Dask cluster at {self.scheduler}: "
                               f"{describe_failure(exc)}") from None


def _in_worker(key: int, slot: int, name: str, item):
    task, board, folder = _RUNNING[key]
    return answer_in_worker(board, slot, folder, name, functools.partial(task, item))


def _close(client) -> None:
    try:
        client.close(timeout=5)
    except Exception:
        pass  # the scheduler is gone: nothing to release
