"""Benchmark `gr1split counter` against `gr1split check` on unrealizable gridworlds.

Each instance is a gridworld of ``scripts/gridworld.py --unrealizable`` (one
robot goal cell walled in). Every figure is a whole-process run of the
installed ``gr1split`` command, the median of ``--repeat`` runs:

- ``check``: ``gr1split check --json`` (default jobs), which must answer unrealizable;
- ``counter``: ``gr1split counter -o FILE``, which must exit 0; its own report
  on stderr splits the time into the fixpoint and the enumeration of the
  automaton (medians too);
- every counter-strategy written is checked once with ``gr1split verify --counter``.

The ratio ``counter / check`` is the figure the issue bounds (at most 2).

Usage::

    .venv/bin/python scripts/bench_counter.py [--repeat 3] [--grids 8:0.1:4,14:0.1:6]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GR1SPLIT = str(Path(sys.executable).parent / "gr1split")
sys.path.insert(0, str(ROOT / "scripts"))
DEFAULT_GRIDS = "8:0.1:4,14:0.1:6,14:0.3:6,20:0.1:6"
REPORT = re.compile(r"counter-strategy with (\d+) nodes; encode ([\d.]+) s, "
                    r"fixpoint ([\d.]+) s \(\d+ rings\), enumerate ([\d.]+) s")


def timed(*args: str) -> tuple[float, subprocess.CompletedProcess]:
    started = time.perf_counter()
    done = subprocess.run([GR1SPLIT, *args], capture_output=True, text=True)
    return time.perf_counter() - started, done


def instance(folder: Path, size: int, density: float, goals: int, repeat: int) -> str:
    from gridworld import make_world, to_yaml, wall_off, world_spec

    spec = folder / f"grid_{size}_{density}_{goals}.yaml"
    spec.write_text(to_yaml(world_spec(wall_off(make_world(size, density, goals, 1)))))
    out = folder / "counter.json"
    checks, counters, fixpoints, enumerations, nodes = [], [], [], [], 0
    for _ in range(repeat):
        seconds, done = timed("check", "--json", "-q", str(spec))
        if done.returncode != 1:
            raise SystemExit(f"check did not answer unrealizable on {spec}: {done.stderr}")
        checks.append(seconds)
        seconds, done = timed("counter", str(spec), "-o", str(out))
        report = REPORT.search(done.stderr)
        if done.returncode != 0 or report is None:
            raise SystemExit(f"counter failed on {spec}: {done.stderr}")
        counters.append(seconds)
        nodes = int(report.group(1))
        fixpoints.append(float(report.group(2)) + float(report.group(3)))
        enumerations.append(float(report.group(4)))
    _, done = timed("verify", "--counter", "-q", str(spec), str(out))
    if done.returncode != 0:
        raise SystemExit(f"the counter-strategy of {spec} does not verify: {done.stdout}")
    check, counter = statistics.median(checks), statistics.median(counters)
    return (f"| {size}x{size} d{density} | {goals} | {check:.3f} | {counter:.3f} "
            f"| {statistics.median(fixpoints):.3f} | {statistics.median(enumerations):.3f} "
            f"| {nodes} | {counter / check:.2f} |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--grids", default=DEFAULT_GRIDS,
                        help="size:density:goals, comma-separated (default: %(default)s)")
    args = parser.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# gr1split counter benchmark, {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores, "
          f"load average {load:.1f} at the start\n")
    print("| grid (walled) | goals | check s | counter s | counter: encode + fixpoint s "
          "| counter: enumerate s | nodes | counter / check |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for item in args.grids.split(","):
            size, density, goals = item.split(":")
            print(instance(Path(folder), int(size), float(density), int(goals), args.repeat),
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
