"""What a small check costs before the answer: the process, and each import.

Runs, alternately and ``--repeat`` times each, in fresh processes:

- ``python -c pass`` (the interpreter's floor, site included);
- ``gr1split check -q SPEC`` (default: specs/grid_5x5_n2.yaml), the whole
  process;
- ``python -X importtime -m gr1split check -q SPEC``, whose report gives
  every module's own import time (CPython's ``self`` column, microseconds).

Prints the medians of the two wall times, and the modules that cost most
(median of ``self`` over the runs, summed per top-level package, and the
single largest modules), as Markdown tables.

Usage: .venv/bin/python scripts/bench_startup.py [SPEC] [--repeat 9] [--top 12]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GR1SPLIT = str(Path(sys.executable).parent / "gr1split")


def wall(command: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(command, capture_output=True, check=False)
    return time.perf_counter() - started


def import_times(spec: str) -> dict[str, int]:
    """Module -> own import microseconds, from one ``-X importtime`` run."""
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "gr1split", "check", "-q", spec],
        capture_output=True, text=True, check=False,
    )
    times = {}
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        own, _, name = line[len("import time:"):].split("|")
        times[name.strip()] = int(own)
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("spec", nargs="?", default=str(ROOT / "specs" / "grid_5x5_n2.yaml"))
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--top", type=int, default=12)
    args = parser.parse_args()
    floors, checks, reports = [], [], []
    for _ in range(args.repeat):
        floors.append(wall([sys.executable, "-c", "pass"]))
        checks.append(wall([GR1SPLIT, "check", "-q", args.spec]))
        reports.append(import_times(args.spec))
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    modules = sorted({name for report in reports for name in report})
    own = {m: statistics.median(r.get(m, 0) for r in reports) for m in modules}
    packages: dict[str, float] = defaultdict(float)
    for name, micros in own.items():
        packages[name.split(".")[0]] += micros
    total = sum(own.values())
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {os.cpu_count()} cores, load average {load};"
          f" medians of {args.repeat} runs\n")
    print("| what | seconds |\n|---|---|")
    print(f"| `python -c pass` | {statistics.median(floors):.3f} |")
    print(f"| `gr1split check -q {Path(args.spec).name}` | {statistics.median(checks):.3f} |")
    print(f"| all imports (sum of own times) | {total / 1e6:.3f} |\n")
    print("| top-level package | import ms (own times summed) |\n|---|---|")
    for name, micros in sorted(packages.items(), key=lambda kv: -kv[1])[: args.top]:
        print(f"| {name} | {micros / 1000:.1f} |")
    print("\n| module | own import ms |\n|---|---|")
    for name, micros in sorted(own.items(), key=lambda kv: -kv[1])[: args.top]:
        print(f"| {name} | {micros / 1000:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
