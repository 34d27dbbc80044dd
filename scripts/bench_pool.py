"""What the process pool costs: start-up, a task's round trip, strategy transfer.

Measured in-process on one spec (default: the paper's 14x14 gridworld):

- pool start-up and teardown with no work (joblib multiprocessing, fork);
- the n chain games with 1 job (in-process) and with 2 jobs (the pool), and
  the difference, which is the pool's overhead plus what parallelism saves;
- for ``synth``: the size of the strategy tables the workers send back and
  the time to export and restore them.

Usage: .venv/bin/python scripts/bench_pool.py [SPEC] [--repeat 5]
"""

from __future__ import annotations

import argparse
import multiprocessing
import pickle
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import gr1split  # noqa: E402
from gr1split.game.bddio import export, restore  # noqa: E402
from gr1split.game.decompose import GameSpec, detect, play  # noqa: E402
from gr1split.game.encode import encode_spec as encode  # noqa: E402
from gr1split.run.pool import solve_decomposed  # noqa: E402


def _nothing(i: int) -> int:
    return i


def median_seconds(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("spec", nargs="?", default=str(ROOT / "specs" / "grid_14x14_n6.yaml"))
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    from joblib import Parallel, delayed, parallel_config

    spec = gr1split.load_spec(args.spec)
    game = encode(spec)
    states = detect(game).states
    context = multiprocessing.get_context("fork")

    def empty_pool():
        with parallel_config(backend="multiprocessing", context=context):
            Parallel(n_jobs=2)(delayed(_nothing)(i) for i in range(len(states)))

    print(f"spec: {args.spec} ({len(states)} goals), medians of {args.repeat} runs")
    print(f"pool start-up + {len(states)} empty tasks + teardown: "
          f"{median_seconds(empty_pool, args.repeat) * 1000:.1f} ms")
    for jobs in (1, 2):
        seconds = median_seconds(
            lambda jobs=jobs: solve_decomposed(game, states, "forall-exists", jobs), args.repeat
        )
        print(f"chain games, {jobs} job(s): {seconds * 1000:.1f} ms")
    for jobs in (1, 2):
        seconds = median_seconds(
            lambda jobs=jobs: solve_decomposed(game, states, "forall-exists", jobs, strategy=True),
            args.repeat,
        )
        print(f"chain games with strategies, {jobs} job(s): {seconds * 1000:.1f} ms")

    result = play(game, states, GameSpec(0, "forall-exists"), strategy=True)
    started = time.perf_counter()
    table = export([result.moves, result.region])
    exported = time.perf_counter() - started
    size = len(pickle.dumps(table))
    started = time.perf_counter()
    restored = restore(game.bdd, table)
    restored_seconds = time.perf_counter() - started
    assert restored == [result.moves, result.region]
    print(f"strategy of game 1: {len(table['nodes'])} nodes, {size / 1024:.0f} KiB pickled, "
          f"export {exported * 1000:.1f} ms, restore {restored_seconds * 1000:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
