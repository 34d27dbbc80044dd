"""Independent parts of one computation over BDDs, in forked worker processes.

Some work splits into parts that read the same BDDs and answer a few bytes
each: the symbolic verifier's memory certificate is one fair-state fixpoint
per memory value (:mod:`gr1split.output.symbolic_verify`). :func:`fan_out`
stores the task in this module's table, forks a joblib pool (the workers
inherit the manager and its BDDs copy-on-write, as the games' pool does,
:mod:`gr1split.run.pool`), and sends each worker only the table's key and an
item. The task is never pickled; its answers are.

The pool is watched as the games' pool is (:mod:`gr1split.run.supervise`):
a worker that dies stops the run with :class:`WorkerLost`, Ctrl-C reaches
the parent alone, and workers exit when the parent is gone.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Sequence

from gr1split.errors import RunError
from gr1split.lean_import import import_joblib
from gr1split.run.supervise import (
    Board,
    describe_failure,
    exit_when_orphaned,
    interrupts_for_the_parent,
    watching,
)

# Tasks of the fan-outs running in this process, by key; forked workers
# inherit the table.
_TASKS: dict[int, tuple[Callable, Board]] = {}


class PartFailed(RunError):
    """A part raised an exception in a worker."""


def fan_out(task: Callable, items: Sequence, jobs: int, names: Sequence[str] | None = None,
            doing: str = "working on") -> list:
    """``[task(item) for item in items]``, the items shared among up to ``jobs`` forked workers.

    The items start in the order given (put the longest first) and the
    answers come back in that order. ``names`` (default ``str(item)``) and
    ``doing`` word the message when a worker dies. With one job or one item
    everything runs here.
    """
    items = list(items)
    if jobs <= 1 or len(items) <= 1:
        return [task(item) for item in items]
    import multiprocessing  # here, not at start-up: most runs never fan out

    import_joblib()
    from joblib import Parallel, delayed, parallel_config

    context = multiprocessing.get_context("fork")
    board = Board(context, list(names) if names is not None else [str(i) for i in items], doing)
    key = id(board)
    _TASKS[key] = (task, board)
    try:
        with interrupts_for_the_parent(), watching(board), parallel_config(
                backend="multiprocessing", context=context,
                initializer=functools.partial(exit_when_orphaned, os.getpid())):
            return Parallel(n_jobs=min(jobs, len(items)))(
                delayed(_run_part)(key, slot, item) for slot, item in enumerate(items))
    finally:
        del _TASKS[key]


def _run_part(key: int, slot: int, item):
    """The worker's side: run the stored task on one item."""
    task, board = _TASKS[key]
    board.start(slot)
    try:
        return task(item)
    except Exception as exc:
        raise PartFailed(f"{board.names[slot]} failed in a worker: "
                         f"{describe_failure(exc)}") from None
    finally:
        board.finish(slot)
