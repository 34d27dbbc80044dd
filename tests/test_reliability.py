"""Faults and limits: killed and failing workers, the time limit, Ctrl-C, memory.

The process tests run the real command line in a subprocess on a 40x40
gridworld with 12 goals whose games take seconds, so that the pool is under way when the
test strikes. Every test checks that no worker outlives the run.
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import gr1split
from gr1split.errors import RunError
from tests.conftest import ROOT

sys.path.insert(0, str(ROOT / "scripts"))
from gridworld import gridworld, to_yaml  # noqa: E402


@pytest.fixture(scope="module")
def big_grid(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grid") / "grid_40.yaml"
    path.write_text(to_yaml(gridworld(40, 0.1, 12, 1)))
    return path


def pool_workers(pid: int) -> set[int]:
    """The forked pool workers of ``pid``: its children with its command line.

    (joblib also starts a resource tracker, a child with another command line.)
    """
    try:
        command = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return set()
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                same = (entry / "cmdline").read_bytes() == command
            except OSError:
                continue
            if same and int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.add(int(entry.name))
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def _sigint_by_default() -> None:
    """In the child before it runs: SIGINT's default action, as in a terminal.

    A shell without job control starts a background command (``make test &``
    in a script) with SIGINT ignored; the CLI would inherit that, Python then
    leaves it ignored, and a Ctrl-C test could not interrupt it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_and_strike(args: list[str], strike, wait_for_workers: bool = True,
                   settle: float = 0.3):
    """Start the CLI, call ``strike(process, workers)`` once the pool runs, collect.

    ``settle``: seconds between seeing the workers and striking, so that they
    are inside their games (a strike that needs no game under way takes 0).
    """
    process = subprocess.Popen(
        [sys.executable, "-m", "gr1split", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_sigint_by_default,
    )
    workers: set[int] = set()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        workers |= pool_workers(process.pid)
        if len(workers) >= 2 or not wait_for_workers:
            time.sleep(settle)
            workers |= pool_workers(process.pid)
            strike(process, sorted(workers))
            break
        time.sleep(0.02)
    stdout, stderr = process.communicate(timeout=60)
    return process.returncode, stdout, stderr, workers


def assert_no_orphans(workers: set[int]):
    time.sleep(0.2)
    assert workers, "the pool never started: the test proves nothing"
    assert not [pid for pid in workers if alive(pid)]


def test_killed_worker_stops_the_run(big_grid, tmp_path):
    out = tmp_path / "strategy.json"
    code, stdout, stderr, workers = run_and_strike(
        ["synth", "--jobs", "2", str(big_grid), "-o", str(out)],
        lambda process, pids: os.kill(pids[0], signal.SIGKILL),
    )
    assert code == 3, stderr
    # The message names the game the killed worker played: a chain game, or
    # the blocking game, which plays in the pool beside them.
    assert "died" in stderr and ("game chain" in stderr or "game blocking" in stderr)
    assert "Traceback" not in stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert_no_orphans(workers)


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_a_game_seen_running_in_a_dead_worker_counts_after_the_grace():
    """The pool's own teardown kills its workers once every answer is in; a
    death mid-run stops the run only if the run is still waiting a grace later."""
    import multiprocessing

    from gr1split.run.supervise import LOST_GRACE_SECONDS, Board, WorkerLost, watching

    board = Board(multiprocessing.get_context("fork"), ["chain 1"])
    board._cells[0], board._cells[1] = _dead_pid(), 1  # pid, RUNNING
    with watching(board, interval=0.01):  # ends within the grace: no report
        time.sleep(0.3)
    started = time.monotonic()
    with pytest.raises(WorkerLost, match="game chain 1 .* died"):
        with watching(board, interval=0.01):
            time.sleep(LOST_GRACE_SECONDS + 5)
    assert LOST_GRACE_SECONDS <= time.monotonic() - started < LOST_GRACE_SECONDS + 4


def test_a_game_that_ends_as_its_worker_is_found_dead_is_not_lost(monkeypatch):
    """The race behind the flake the grace guarded: the watcher reads the board,
    the worker finishes its game, the pool's teardown kills the worker, and
    only then does the watcher look for the worker's process."""
    import multiprocessing

    from gr1split.run import supervise

    board = supervise.Board(multiprocessing.get_context("fork"), ["chain 1", "blocking"])
    board._cells[0], board._cells[1] = _dead_pid(), supervise.RUNNING
    board._cells[4], board._cells[5] = _dead_pid(), supervise.DONE
    assert "game chain 1" in board.lost()  # running, and its worker is dead

    def finished_then_died(pid: int) -> bool:
        board._cells[1] = supervise.DONE  # the game ended before the process did
        return False

    monkeypatch.setattr(supervise, "_alive", finished_then_died)
    assert board.lost() is None


def test_timeout_exits_3_without_orphans(big_grid, tmp_path):
    out = tmp_path / "strategy.json"
    code, stdout, stderr, workers = run_and_strike(
        ["synth", "--jobs", "2", "--timeout", "6", str(big_grid), "-o", str(out)],
        lambda process, pids: None,
    )
    assert code == 3 and "time limit" in stderr and stdout == ""
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert_no_orphans(workers)


def test_ctrl_c_exits_130_without_orphans(big_grid):
    code, stdout, stderr, workers = run_and_strike(
        ["check", "--jobs", "2", str(big_grid)],
        # A terminal's Ctrl-C reaches the whole process group, workers included.
        lambda process, pids: os.killpg(process.pid, signal.SIGINT),
        settle=0.0,  # the pool's games can all end within a few tenths of a second
    )
    assert code == 130 and "interrupted" in stderr and "Traceback" not in stderr
    assert_no_orphans(workers)


def test_failing_worker_names_its_game(monkeypatch):
    from gr1split.run import pool

    real_play = pool.play

    def play(game, states, which, **kwargs):
        if which.target == 1:
            raise RuntimeError("injected fault")
        return real_play(game, states, which, **kwargs)

    monkeypatch.setattr(pool, "SERIAL_BUDGET_SECONDS", 0.0)
    monkeypatch.setattr(pool, "play", play)  # forked workers inherit the patch
    spec = gr1split.load_spec(ROOT / "specs" / "grid_8x8_n4.yaml")
    with pytest.raises(RunError, match="game chain 2 failed in a worker: RuntimeError: injected"):
        gr1split.check(spec, jobs=2)


def test_memory_limit_exits_3(run_cli, tmp_path):
    # y' = x' between two 24-bit variables stored one after the other: the
    # BDD of the comparison has about 2**24 nodes in this order.
    path = tmp_path / "blowup.yaml"
    path.write_text('env_vars: {x: "0..16777215"}\nsys_vars: {y: "0..16777215"}\n'
                    'sys_safety: "y\' = x\'"\n')
    code, stdout, stderr = run_cli("check", "--reorder", "never", "--max-memory", "64M", str(path))
    assert code == 3 and "out of memory" in stderr and stdout == ""


def test_live_progress_draws_each_game():
    from rich.console import Console

    from gr1split.run.progress import LiveProgress

    screen = io.StringIO()
    console = Console(file=screen, force_terminal=True, width=100)
    with LiveProgress(console) as progress:
        progress.game("chain 1", "running", 3, 1234)
        progress.game("chain 2", "done", 5, 4321)
        time.sleep(0.4)
    text = screen.getvalue()
    assert "chain 1" in text and "1,234" in text and "chain 2" in text


def test_the_first_call_that_imports_dd_is_not_kept_alive():
    """dd keeps the ImportError of networkx (hidden while dd loads); with its
    traceback it kept the frames, and every local, of the call that first
    imported dd. A fresh interpreter, since this one has dd loaded already."""
    code = """
import gc, weakref
from gr1split.game.bdd import make_manager

class Large:
    pass

def first_solve():
    local = Large()
    make_manager()
    return weakref.ref(local)

ref = first_solve()
gc.collect()
print("freed" if ref() is None else "kept")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=60)
    assert done.stdout.strip() == "freed", (done.stdout, done.stderr)


def test_a_pool_loads_joblib_without_numpy_and_numpy_still_imports():
    """joblib loads without numpy (gr1split passes it no arrays, and numpy was
    half its import); numpy, when installed, imports as usual afterwards.
    A fresh interpreter, with a 2-job pool that plays the decomposed games."""
    code = """
import sys
import gr1split
from gr1split.run import pool

pool.LARGE_TRANSITIONS_NODES = 0  # the games go to the pool at once
spec = gr1split.load_spec("specs/grid_8x8_n4.yaml")
result = gr1split.check(spec, jobs=2, method="decompose")
print(result.realizable, result.workers, "joblib" in sys.modules, "numpy" in sys.modules)
try:
    import numpy
except ImportError:
    print("no numpy")
else:
    print("numpy", numpy.zeros(2).sum())
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    lines = done.stdout.split("\n")
    assert lines[0] == "True 2 True False", (done.stdout, done.stderr)
    assert lines[1] in ("no numpy", "numpy 0.0"), (done.stdout, done.stderr)
