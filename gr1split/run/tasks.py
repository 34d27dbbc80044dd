"""Independent tasks mapped over workers: in-process, a forked pool, or a Dask cluster.

:func:`map_tasks` is ``[task(item) for item in items]``, in order, with the
items spread over workers. It knows nothing of what a task does: a core
search (:mod:`gr1split.core`) maps the realizability checks of candidate
sub-specs through it, and any batch of independent checks can.

- One job (or one item) and no scheduler: in this process, in order.
- ``jobs > 1``: joblib's ``multiprocessing`` backend with the ``fork`` start
  method, as for the decomposed games (:mod:`gr1split.run.pool`). The workers
  inherit this process's memory at the call, copy-on-write, so a task may
  read what the caller built before (an encoded game in a table of its own
  module): only the item and the answer are pickled, and ``task`` may be any
  callable. A worker that dies ends the run with :class:`WorkerLost`, a task
  that raises with :class:`GameFailed` naming the item (both exit 3).
- ``scheduler``: on that ``dask.distributed`` cluster (:mod:`gr1split.run.cluster`
  for the connection and its errors). A remote worker shares no memory with
  this process: ``task`` must be a module-level function that the workers
  import by name, each item must carry what the task needs (a spec as text
  and format, as the decomposed games travel), and the task may keep what it
  builds for the later items (a table of its module). A task that raises or
  whose worker is lost is run once more; failing again ends the run with
  :class:`ClusterError` (exit 3).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence

from gr1split.errors import RunError
from gr1split.run.supervise import Board, GameFailed, describe_failure, watching

# Tasks of the pool now running, by key, with their board; forked workers inherit it.
_RUNNING: dict[int, tuple[Callable, Board]] = {}


def map_tasks(task: Callable, items: Sequence, *, jobs: int = 1, scheduler: str | None = None,
              names: Sequence[str] | None = None) -> list:
    """``[task(item) for item in items]`` over ``jobs`` processes or the Dask ``scheduler``.

    ``names`` (one per item; default ``task 1``, ``task 2``, ...) name the
    item in the message of a failure.
    """
    items = list(items)
    names = list(names) if names is not None else [f"task {k + 1}" for k in range(len(items))]
    if scheduler is not None:
        return _on_cluster(task, items, names, scheduler)
    if jobs <= 1 or len(items) <= 1:
        return [task(item) for item in items]
    return _in_pool(task, items, names, min(jobs, len(items)))


def _in_worker(key: int, slot: int, item):
    task, board = _RUNNING[key]
    board.start(slot)
    try:
        return task(item)
    except Exception as exc:
        raise GameFailed(f"{board.names[slot]} failed in a worker: "
                         f"{describe_failure(exc)}") from None
    finally:
        board.finish(slot)


def _in_pool(task: Callable, items: list, names: list[str], jobs: int) -> list:
    """The items in a forked joblib pool, watched for lost workers."""
    from joblib import Parallel, delayed, parallel_config

    context = multiprocessing.get_context("fork")
    board = Board(context, names)
    key = id(board)
    _RUNNING[key] = (task, board)
    try:
        with watching(board), parallel_config(backend="multiprocessing", context=context):
            return Parallel(n_jobs=jobs)(
                delayed(_in_worker)(key, slot, item) for slot, item in enumerate(items)
            )
    finally:
        del _RUNNING[key]


def _on_cluster(task: Callable, items: list, names: list[str], scheduler: str) -> list:
    """The items as Dask tasks on the cluster at ``scheduler``, one task an item."""
    from gr1split.run.cluster import (
        ATTEMPTS,
        WORKER_WAIT_SECONDS,
        ClusterError,
        _distributed,
        connect,
    )

    distributed = _distributed()
    client = connect(scheduler)
    futures = []
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_SECONDS)
        futures = client.map(task, items, pure=False, retries=ATTEMPTS - 1)
        return client.gather(futures)
    except RunError:
        raise  # the time limit, from this process's own alarm
    except distributed.KilledWorker as exc:
        name = next((n for f, n in zip(futures, names) if f.key == exc.task), "a task")
        raise ClusterError(f"{name} failed on the Dask cluster at {scheduler}: its worker "
                           "was lost too many times (killed, or out of memory)") from None
    except (OSError, TimeoutError, distributed.TimeoutError) as exc:
        raise ClusterError(f"lost the Dask scheduler at {scheduler}: {exc}") from None
    except Exception as exc:
        raise ClusterError(f"a task failed on the Dask cluster at {scheduler}: "
                           f"{describe_failure(exc)}") from None
    finally:
        try:
            client.close(timeout=5)
        except Exception:
            pass  # the scheduler is gone: nothing to release
