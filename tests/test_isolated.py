"""Independent tasks over forked workers (gr1split/run/isolated.py): each failure its own."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest

from gr1split.run.isolated import run_isolated


def task(item, send):
    """Square a number, report it first; 'raise' and 'die' fail in their two ways."""
    if item == "raise":
        raise ValueError("no square")
    if item == "die":
        os.kill(os.getpid(), signal.SIGKILL)
    if item == "sleep":
        time.sleep(60)
    send(("seen", item))
    return item * item


@pytest.mark.parametrize("fork", [True, False])
def test_values_failures_and_messages_by_index(fork):
    items = [3, "raise", 4] + (["die"] if fork else [])
    started, messages = [], []
    done = list(run_isolated(task, items, jobs=2, fork=fork, on_start=started.append,
                             on_message=lambda index, message: messages.append((index, message))))
    by_index = {d.index: d for d in done}
    assert sorted(by_index) == list(range(len(items))) and sorted(started) == sorted(by_index)
    assert (by_index[0].value, by_index[0].failure) == (9, None)
    assert (by_index[2].value, by_index[2].failure) == (16, None)
    assert by_index[1].value is None and by_index[1].failure == "ValueError: no square"
    if fork:
        assert by_index[3].failure == ("its worker process was killed by SIGKILL "
                                       "(killed, or out of memory)")
    assert sorted(messages) == [(0, ("seen", 3)), (2, ("seen", 4))]
    assert all(d.seconds >= 0 for d in done)


def test_leaving_early_kills_the_running_and_starts_no_more():
    before = _children()
    started = []
    tasks = run_isolated(task, [2, "sleep", "sleep", 5], jobs=2, on_start=started.append)
    first = next(tasks)
    assert (first.index, first.value) == (0, 4)
    began = time.monotonic()
    tasks.close()
    assert time.monotonic() - began < 10  # the sleeping worker was killed, not waited for
    assert started == [0, 1]
    assert _children() <= before  # no worker left behind


def _children() -> set[int]:
    """The live child processes of this one."""
    found = set()
    for name in os.listdir("/proc"):
        try:
            fields = Path(f"/proc/{name}/stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == os.getpid() and fields[0] not in ("Z", "X"):
            found.add(int(name))
    return found
