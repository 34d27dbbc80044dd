"""Independent tasks over worker processes, each task's failure its own.

:func:`run_isolated` runs ``function(item, send)`` for every item, at most
``jobs`` at a time, each in a process of its own forked from the caller (so
the caller's imports and data are inherited copy-on-write, and a worker
starts in milliseconds). What one task does cannot touch another: an
exception, a crash of native code, a kill by the out-of-memory killer end that
task's process only, and the task comes back as failed with the reason. The
others run on. ``send(message)`` lets a task report while it runs (progress);
the caller hears it through ``on_message``.

The results come back as they finish (:class:`TaskDone`, with the task's
index); leaving the loop early (``break``, an exception, Ctrl-C, closing the
generator) kills the tasks still running and starts no more.

With ``fork=False`` the tasks run one after the other in the calling process,
with the same contract except the isolation from crashes (a task's exception
is still its own failure).
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import wait
from typing import Any

from gr1split.run.supervise import describe_failure, die_with_parent

# Messages from a worker to the caller: ("message", payload) while it runs,
# then one ("done", value) or ("failed", reason) just before it exits.
_MESSAGE, _DONE, _FAILED = "message", "done", "failed"


@dataclass
class TaskDone:
    """One task's end: its value, or why it failed."""

    index: int
    value: Any  # what the function returned; None when the task failed
    failure: str | None  # None, or a one-line reason (its exception, how its process ended)
    seconds: float  # from its start to its end, as the caller saw it


def run_isolated(function: Callable[[Any, Callable[[Any], None]], Any], items: Iterable,
                 jobs: int, fork: bool = True,
                 on_start: Callable[[int], None] | None = None,
                 on_message: Callable[[int, Any], None] | None = None) -> Iterator[TaskDone]:
    """Run ``function(item, send)`` for every item; yield each :class:`TaskDone` as it ends.

    ``function``, the items and the values must be picklable only in what
    crosses between processes: the value and the messages (the function and
    the item are inherited by the fork). ``on_start(index)`` is called when a
    task starts, ``on_message(index, message)`` for each ``send``.
    """
    on_start = on_start or _ignore
    on_message = on_message or _ignore
    if not fork:
        yield from _run_here(function, items, on_start, on_message)
        return
    context = multiprocessing.get_context("fork")
    pending = list(enumerate(items))
    pending.reverse()  # pop() from the end takes them in order
    running: dict[Any, _Worker] = {}
    try:
        while pending or running:
            while pending and len(running) < max(1, jobs):
                index, item = pending.pop()
                worker = _Worker.start(context, function, index, item)
                running[worker.connection] = worker
                on_start(index)
            for connection in wait(list(running)):
                worker = running[connection]
                done = worker.receive(on_message)
                if done is not None:
                    del running[connection]
                    yield done
    finally:
        for worker in running.values():
            worker.kill()


def _ignore(*args) -> None:
    pass


def _run_here(function, items, on_start, on_message) -> Iterator[TaskDone]:
    """The tasks one by one in this process; an exception fails its task only."""
    for index, item in enumerate(items):
        on_start(index)
        started = time.perf_counter()
        try:
            value, failure = function(item, functools.partial(on_message, index)), None
        except Exception as exc:
            value, failure = None, describe_failure(exc)
        yield TaskDone(index, value, failure, time.perf_counter() - started)


@dataclass
class _Worker:
    """A forked process running one task, and the caller's end of its pipe."""

    index: int
    process: Any
    connection: Any
    started: float

    @classmethod
    def start(cls, context, function, index: int, item) -> _Worker:
        ours, theirs = context.Pipe(duplex=False)
        process = context.Process(target=_work, args=(function, item, theirs),
                                  name=f"gr1split-task-{index}", daemon=False)
        process.start()
        theirs.close()  # the worker holds the only writing end: its exit is our end of file
        return cls(index, process, ours, time.perf_counter())

    def receive(self, on_message) -> TaskDone | None:
        """Read what the worker sent; a :class:`TaskDone` once it has ended."""
        try:
            kind, payload = self.connection.recv()
        except (EOFError, OSError):
            self.process.join()
            return self._end(None, f"its worker process {_how_it_ended(self.process.exitcode)}")
        if kind == _MESSAGE:
            on_message(self.index, payload)
            return None
        self.process.join()
        return self._end(payload, None) if kind == _DONE else self._end(None, payload)

    def _end(self, value, failure: str | None) -> TaskDone:
        self.connection.close()
        return TaskDone(self.index, value, failure, time.perf_counter() - self.started)

    def kill(self) -> None:
        self.process.kill()
        self.process.join()
        self.connection.close()


def _how_it_ended(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"was killed by {name} (killed, or out of memory)"
    return f"exited with status {code} before it answered"


def _work(function, item, connection) -> None:
    """The worker: run the task, send its end, and leave without any clean-up of the parent's."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    die_with_parent()
    code = 0
    try:
        value = function(item, lambda message: connection.send((_MESSAGE, message)))
        connection.send((_DONE, value))
    except Exception as exc:
        try:
            connection.send((_FAILED, describe_failure(exc)))
        except Exception:
            code = 1
    except BaseException:
        code = 1
    finally:
        connection.close()
        os._exit(code)  # not the inherited atexit handlers, buffers or pytest's hooks
