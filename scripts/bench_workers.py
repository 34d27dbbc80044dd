"""Are the pool's forked workers slower than the parent, and what do 2 jobs gain?

On one decomposable spec (default: the 40x40 gridworld, density 0.1, 10 goals):

1. the chain games played in-process, then in forked workers, split
   between two workers (games k, k+2, ... and k+1, k+3, ...), run one after
   the other and both at once. A worker either plays on the manager it
   inherits by ``fork`` (what the pool does: CUDD writes reference counts
   into the inherited nodes, so every page it touches is copied) or first
   re-encodes the spec in a fresh manager (what the Dask transport does).
   Each row gives wall and CPU seconds and the worker's minor page faults:
   CPU seconds tell a slower worker from a machine whose other core is busy.
2. ``gr1split check --jobs 1`` against ``--jobs 2`` as whole processes,
   alternated, medians of wall and CPU seconds (process and children).

Usage: .venv/bin/python scripts/bench_workers.py [SPEC] [--repeat 3]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import gr1split  # noqa: E402
from gr1split.game.decompose import GameSpec, detect, play  # noqa: E402
from gr1split.game.encode import encode_spec  # noqa: E402


def _play_share(spec, game, states, fresh: bool, first: int, queue) -> None:
    """A worker: play the chain games first, first + 2, ...; report wall, CPU, faults."""
    started, cpu = time.perf_counter(), time.process_time()
    if fresh:
        game = encode_spec(spec)
        states = detect(game).states
    for target in range(first, len(states), 2):
        play(game, states, GameSpec(target, "forall-exists"))
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    queue.put((time.perf_counter() - started, time.process_time() - cpu, faults))


def workers_row(spec, game, states, fresh: bool, together: bool) -> str:
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    workers = [context.Process(target=_play_share, args=(spec, game, states, fresh, first, queue))
               for first in (0, 1)]
    started = time.perf_counter()
    reports = []
    if together:
        for worker in workers:
            worker.start()
        reports = [queue.get() for _ in workers]
        for worker in workers:
            worker.join()
    else:
        for worker in workers:
            worker.start()
            reports.append(queue.get())
            worker.join()
    wall = time.perf_counter() - started
    cpu = sum(r[1] for r in reports)
    faults = sum(r[2] for r in reports)
    manager = "fresh (re-encoded)" if fresh else "inherited"
    how = "both at once" if together else "one after the other"
    return (f"| {manager} | {how} | {wall:.2f} | {cpu:.2f} | "
            f"{' / '.join(f'{r[0]:.2f}' for r in reports)} | {faults} |")


def whole_check(spec: str, jobs: int) -> tuple[float, float]:
    """Wall and CPU seconds (the process and its children) of one ``gr1split check``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "gr1split", "check", "-q", "--jobs", str(jobs), spec],
                   check=False, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("spec", nargs="?", default=None)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    path = args.spec
    if path is None:
        path = "/tmp/gr1split-bench-grid40.yaml"
        subprocess.run([sys.executable, str(ROOT / "scripts" / "gridworld.py"), "--size", "40",
                        "--density", "0.1", "--goals", "10", "--seed", "1", "--format", "yaml",
                        "-o", path.removesuffix(".yaml")], check=True)
    spec = gr1split.load_spec(path)
    game = encode_spec(spec)
    states = detect(game).states
    print(f"spec: {path} ({len(states)} goals); load average {os.getloadavg()[0]:.2f}")
    started, cpu = time.perf_counter(), time.process_time()
    for target in range(len(states)):
        play(game, states, GameSpec(target, "forall-exists"))
    print(f"in-process: {time.perf_counter() - started:.2f} s wall, "
          f"{time.process_time() - cpu:.2f} s CPU\n")
    print("| worker manager | workers | wall s | CPU s (both) | wall s per worker | minor faults |")
    print("|---|---|---|---|---|---|")
    for fresh in (False, True):
        for together in (False, True):
            print(workers_row(spec, game, states, fresh, together), flush=True)
    runs: dict[int, list[tuple[float, float]]] = {1: [], 2: []}
    for _ in range(args.repeat):
        for jobs in (1, 2):
            runs[jobs].append(whole_check(path, jobs))
    medians = {jobs: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs))
               for jobs, rs in runs.items()}
    print(f"\ncheck --jobs 1: {medians[1][0]:.2f} s wall, {medians[1][1]:.2f} s CPU; "
          f"--jobs 2: {medians[2][0]:.2f} s wall, {medians[2][1]:.2f} s CPU; "
          f"jobs 1 / jobs 2 (wall) {medians[1][0] / medians[2][0]:.2f}; "
          f"load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
