"""Benchmark a batch: the conformance suite checked in one process against one process a spec.

The specs are those of the conformance suite's ``expected.tsv`` but ``slow/``
(about 40). Three ways of checking them all, each a whole-process wall time
of the installed ``gr1split`` command, the median of ``--repeat`` rounds (the
three take turns within a round, so that a change of load on the machine
hits them alike):

1. batch: ``gr1split check --jobs 2 --expect-from expected.tsv SPEC...``,
   one process, the specs spread over 2 forked workers (and, for
   comparison, the same with ``--jobs 1``);
2. one process a spec, one after the other;
3. one process a spec, two at a time (what a shell loop with ``xargs -P 2``
   gets from 2 cores).

Every verdict is compared with the suite's: the batch must exit 0 (all
verdicts as expected), each single process with the status of its verdict.
The machine's load average is printed with the figures.

Usage::

    .venv/bin/python scripts/bench_batch.py [--repeat 5] [--out scripts/results/bench-batch.md]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFORMANCE = Path(os.environ.get("GR1SPLIT_CONFORMANCE", ROOT.parent / "shared" / "conformance"))
GR1SPLIT = str(Path(sys.executable).parent / "gr1split")
EXIT = {"realizable": 0, "unrealizable": 1}


def suite() -> list[tuple[str, str]]:
    """(spec path, verdict) of every conformance spec but slow/."""
    rows = []
    for line in (CONFORMANCE / "expected.tsv").read_text().splitlines()[1:]:
        name, verdict = line.split("\t")[:2]
        if not name.startswith("slow/"):
            rows.append((str(CONFORMANCE / name), verdict))
    return rows


def timed(command: list[str]) -> tuple[float, int, str]:
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    return time.perf_counter() - started, done.returncode, done.stderr


def batch(specs: list[tuple[str, str]], jobs: int) -> float:
    seconds, code, err = timed([GR1SPLIT, "check", "-q", "--jobs", str(jobs), "--expect-from",
                                str(CONFORMANCE / "expected.tsv"), *(s for s, _ in specs)])
    if code != 0:
        raise SystemExit(f"the batch exited {code}: a verdict differs from the suite's\n{err}")
    return seconds


def one(spec: str, verdict: str) -> None:
    _, code, err = timed([GR1SPLIT, "check", "-q", "--jobs", "1", spec])
    if code != EXIT[verdict]:
        raise SystemExit(f"{spec}: exit {code}, expected {verdict}\n{err}")


def per_process(specs: list[tuple[str, str]], parallel: int) -> float:
    started = time.perf_counter()
    with ThreadPoolExecutor(parallel) as pool:
        list(pool.map(lambda row: one(*row), specs))
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None, help="also write the table here")
    args = parser.parse_args()
    if not CONFORMANCE.is_dir():
        raise SystemExit(f"no conformance suite at {CONFORMANCE} (set GR1SPLIT_CONFORMANCE)")
    specs = suite()
    runs: dict[str, list[float]] = {"batch": [], "batch1": [], "sequential": [],
                                    "parallel": []}
    load_before = os.getloadavg()
    for _ in range(args.repeat):
        runs["batch"].append(batch(specs, 2))
        runs["batch1"].append(batch(specs, 1))
        runs["sequential"].append(per_process(specs, 1))
        runs["parallel"].append(per_process(specs, 2))
    load_after = os.getloadavg()
    median = {mode: statistics.median(times) for mode, times in runs.items()}
    lines = [
        f"{len(specs)} conformance specs, {os.cpu_count()} CPUs, median of {args.repeat} rounds; "
        f"load average {load_before[0]:.1f} before, {load_after[0]:.1f} after",
        "",
        "| how | median s | min s | max s | against the batch |",
        "|---|---|---|---|---|",
    ]
    titles = {"batch": "one batch, --jobs 2", "batch1": "one batch, --jobs 1",
              "sequential": "one process a spec, in turn",
              "parallel": "one process a spec, 2 at a time"}
    for mode, times in runs.items():
        lines.append(f"| {titles[mode]} | {median[mode]:.2f} | {min(times):.2f} | "
                     f"{max(times):.2f} | {median[mode] / median['batch']:.1f}x |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
