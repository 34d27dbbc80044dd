"""A pool worker's signals and large answers (gr1split.run.forked).

Each signal test forks a process that sets itself up as a pool worker does
and then takes SIGTERM where a worker may take it; the parent reads how it
ended and whether a lock it held was let go. Two tests run a pool's
failures in a loop in a subprocess (with a timeout): both loops hung before
the module's fixes. Two more kill a worker outright between tasks, in a
subprocess too: both runs hung before the pool freed the locks of the dead.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
import types

from gr1split.run import forked
from tests.conftest import ROOT

FORK = multiprocessing.get_context("fork")


def _end_of(target, *args) -> int:
    process = FORK.Process(target=target, args=args)
    process.start()
    process.join(20)
    assert process.exitcode is not None, "the process did not end"
    return process.exitcode


def _terminated_while_answering(lock, released, parent):
    forked.start_worker(parent)
    answer = forked.hand_back("verdict", "unused")  # the task is done: SIGTERM waits
    with lock:  # as the pool holds its answer pipe's lock while it writes the answer
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.3)
    released.value = 1
    del answer  # the pool lets the answer go: the SIGTERM kills the worker here
    time.sleep(10)


def test_a_sigterm_while_an_answer_is_written_waits_for_the_lock_to_be_free():
    lock, released = FORK.Lock(), FORK.Value("i", 0)
    assert _end_of(_terminated_while_answering, lock, released, os.getpid()) == -signal.SIGTERM
    assert released.value == 1
    assert lock.acquire(timeout=1)


def _terminated_in_task(lock, parent):
    forked.start_worker(parent)
    lock.acquire()
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(10)


def test_a_sigterm_in_a_task_kills_at_once():
    lock = FORK.Lock()
    assert _end_of(_terminated_in_task, lock, os.getpid()) == -signal.SIGTERM
    assert not lock.acquire(timeout=0.2)  # killed where it stood, even holding a lock


def _answer_never_let_go(parent):
    forked.start_worker(parent)
    answer = forked.hand_back("verdict", "unused")
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(10)
    del answer


def test_the_watch_thread_ends_a_worker_whose_sigterm_waits_too_long():
    started = time.monotonic()
    assert _end_of(_answer_never_let_go, os.getpid()) == 128 + signal.SIGTERM
    assert time.monotonic() - started < forked.SIGTERM_WAIT_SECONDS + 5


def _failing_lets_go(blocked):
    def term_blocked():
        return signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, [])

    failure = forked.failing(RuntimeError("injected"))
    received = pickle.loads(pickle.dumps(failure))  # what the parent gets
    blocked[:3] = [term_blocked(), received.sigterm_held is None, str(received) == "injected"]
    del failure
    blocked[3] = term_blocked()


def test_a_failing_tasks_exception_holds_sigterm_until_it_is_let_go():
    blocked = FORK.Array("b", 4)
    assert _end_of(_failing_lets_go, blocked) == 0
    assert list(blocked) == [1, 1, 1, 0]


def _orphaned(parent):
    forked.start_worker(parent)
    time.sleep(10)


def test_a_worker_exits_once_it_is_no_longer_its_parents_child():
    # "parent" is not this process: to the worker, it is orphaned already.
    assert _end_of(_orphaned, os.getpid() + 1_000_000) == 1


def _through_the_pipe(answer, folder):
    """What the parent receives of a worker's answer (pickled as the pool does)."""
    return pickle.loads(pickle.dumps(forked.hand_back(answer, folder)))


def test_small_answers_go_through_the_pipe_large_ones_through_a_file(tmp_path):
    small = (1, "two")
    assert _through_the_pipe(small, str(tmp_path)) == small
    assert list(tmp_path.iterdir()) == []
    large = {"text": "x" * (forked.SPILL_BYTES + 1)}
    received = _through_the_pipe(large, str(tmp_path))
    assert received != large and len(list(tmp_path.iterdir())) == 1
    assert forked.take_back(received) == large
    assert list(tmp_path.iterdir()) == []


_FAILING_AMONG_LARGE = """
import time
from gr1split.errors import RunError
from gr1split.run.tasks import TaskPool

def task(item):
    if item == 0:
        time.sleep(0.02)
        raise RuntimeError("injected")
    return b"x" * 4_000_000

for attempt in range(5):
    try:
        with TaskPool(task, jobs=2, capacity=8) as pool:
            pool.map(range(8))
    except RunError as exc:
        assert "injected" in str(exc), exc
    else:
        raise AssertionError("the failing task was not reported")
print("ok")
"""


def _ends(script: str) -> None:
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


def test_a_failing_task_among_large_answers_ends_the_run():
    # Before answers went through files, the pool's teardown waited forever
    # here, on the first attempt, for the lock of an answer pipe left full.
    _ends(_FAILING_AMONG_LARGE)


_FAILING_GAME = """
import gr1split
from gr1split.errors import RunError
from gr1split.run import pool

real_play = pool.play

def play(game, states, which, **kwargs):
    if which.target == 1:
        raise RuntimeError("injected")
    return real_play(game, states, which, **kwargs)

pool.SERIAL_BUDGET_SECONDS = 0.0
pool.play = play
spec = gr1split.load_spec("specs/grid_8x8_n4.yaml")
for attempt in range(100):
    try:
        gr1split.check(spec, jobs=2)
    except RunError as exc:
        assert "injected" in str(exc), exc
    else:
        raise AssertionError("the failing game was not reported")
print("ok")
"""


def test_a_failing_game_ends_the_run_every_time():
    # Before a worker held SIGTERM back while it wrote its answer, the
    # pool's teardown waited forever for the lock of a worker killed
    # mid-write, after 13, 108, 277 and 597 runs of this loop (four attempts,
    # 2026-12-22); since, 3,000 runs passed.
    _ends(_FAILING_GAME)


def _term_blocked(item) -> bool:
    return signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, [])


def test_a_worker_lets_sigterm_through_again_once_its_answer_is_written():
    from gr1split.run.tasks import TaskPool

    with TaskPool(_term_blocked, jobs=2, capacity=4) as pool:
        first = pool.map(range(4))
        second = pool.map(range(4))  # tasks that follow answers in the same workers
    assert first == second == [False] * 4


_KILLED_BETWEEN_TASKS = """
import os, signal, tempfile, time
from gr1split.run.supervise import WorkerLost
from gr1split.run.tasks import TaskPool

folder = tempfile.mkdtemp()

def task(item):
    if item == 1:  # quick: this worker then waits for a task, holding the task pipe's lock
        with open(os.path.join(folder, "idle"), "w") as f:
            f.write(str(os.getpid()))
        return item
    while not os.path.exists(os.path.join(folder, "idle")):
        time.sleep(0.01)
    time.sleep(1.0)  # the quick answer is written by then
    with open(os.path.join(folder, "idle")) as f:
        os.kill(int(f.read()), signal.SIGKILL)
    time.sleep(0.5)
    return item

with TaskPool(task, jobs=2, capacity=2) as pool:
    assert pool.map([0, 1]) == [0, 1]
    try:
        pool.map([0, 1])
    except WorkerLost as exc:
        assert "a worker process died between tasks" in str(exc), exc
    else:
        raise AssertionError("the lost worker was not reported")
print("ok")
"""


def test_a_worker_killed_between_tasks_ends_the_next_batch():
    # Before the pool counted its workers and freed the locks of the dead,
    # the second batch waited forever for a task pipe no worker could read.
    _ends(_KILLED_BETWEEN_TASKS)


_KILLED_BETWEEN_GAMES = """
import os, signal, tempfile, time
import gr1split
from gr1split.run import pool
from gr1split.run.supervise import WorkerLost

real_play = pool.play
folder = tempfile.mkdtemp()
parent = os.getpid()

def play(game, states, which, **kwargs):
    # In the pool (the four chain games), the first game waits until the
    # other worker has played the other three and waits for a game, kills
    # it, and sleeps on.
    if os.getpid() == parent:
        return real_play(game, states, which, **kwargs)
    try:
        os.close(os.open(os.path.join(folder, "slow"), os.O_CREAT | os.O_EXCL))
    except FileExistsError:
        result = real_play(game, states, which, **kwargs)
        with open(os.path.join(folder, f"played {which.target}"), "w") as f:
            f.write(str(os.getpid()))
        return result
    while len(os.listdir(folder)) < 4:
        time.sleep(0.01)
    time.sleep(1.0)  # its last answer is written by then
    other = next(name for name in os.listdir(folder) if name.startswith("played"))
    with open(os.path.join(folder, other)) as f:
        os.kill(int(f.read()), signal.SIGKILL)
    time.sleep(2.0)
    return real_play(game, states, which, **kwargs)

pool.SERIAL_BUDGET_SECONDS = 0.0
pool.play = play
try:
    gr1split.check(gr1split.load_spec("specs/grid_8x8_n4.yaml"), jobs=2, vacuity=False)
except WorkerLost as exc:
    assert "a worker process died between tasks" in str(exc), exc
else:
    raise AssertionError("the lost worker was not reported")
print("ok")
"""


def test_a_worker_killed_between_games_ends_the_run():
    _ends(_KILLED_BETWEEN_GAMES)


def _hold_and_die(lock):
    lock.acquire()
    os._exit(0)


def test_a_dead_workers_lock_is_freed_and_a_live_holders_is_left_to_it():
    # The teardown of a pool that lost a worker outright frees the pipes'
    # locks. A dead worker's: at once. One the pool's own task thread holds
    # for a moment: only once it is let go, or that thread's own release
    # fails (a traceback, once, from the loaded test run of 2026-12-24).
    dead_held, briefly_held = FORK.Lock(), FORK.Lock()
    assert _end_of(_hold_and_die, dead_held) == 0
    briefly_held.acquire()
    failures = []

    def let_go_soon():
        time.sleep(0.1)
        try:
            briefly_held.release()
        except ValueError as exc:
            failures.append(exc)

    holder = threading.Thread(target=let_go_soon)
    holder.start()
    finished = threading.Thread(target=lambda: None)
    finished.start()
    pool = types.SimpleNamespace(
        _worker_handler=finished, _change_notifier=types.SimpleNamespace(put=lambda item: None),
        _pool=[], _inqueue=types.SimpleNamespace(_rlock=dead_held),
        _outqueue=types.SimpleNamespace(_wlock=briefly_held))
    forked._free_from_the_dead(pool)
    holder.join()
    assert failures == []
    assert dead_held.acquire(timeout=1) and briefly_held.acquire(timeout=1)
