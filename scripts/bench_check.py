"""Benchmark `gr1split check`: conformance specs, slugs' basicEvasion, gridworlds.

Every figure is a whole-process run of the installed ``gr1split`` command (as
the ``slugs_seconds_here`` column of the conformance suite is for slugs), the
median of ``--repeat`` runs; the verdict of every run is compared with the
expected one and a disagreement stops the benchmark.

Three tables:

1. conformance specs: our median against slugs' recorded seconds;
2. ``slow/basicEvasion`` (one run; slugs needs about 270 s here);
3. gridworlds of the paper: monolithic, decomposed with 1 job, with 2 jobs,
   with the ratios monolithic / decomposed(2) and decomposed(1) / decomposed(2).

Usage::

    .venv/bin/python scripts/bench_check.py [--repeat 5] [--skip-evasion] [--grids 14,20,24]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFORMANCE = Path(os.environ.get("GR1SPLIT_CONFORMANCE", ROOT.parent / "shared" / "conformance"))
GR1SPLIT = str(Path(sys.executable).parent / "gr1split")
sys.path.insert(0, str(ROOT / "scripts"))


def run_check(spec: Path, *args: str) -> tuple[float, bool, dict]:
    """One whole-process ``gr1split check --json``: (seconds, realizable, json)."""
    started = time.perf_counter()
    done = subprocess.run(
        [GR1SPLIT, "check", "--json", "-q", *args, str(spec)], capture_output=True, text=True
    )
    seconds = time.perf_counter() - started
    if done.returncode not in (0, 1):
        raise SystemExit(f"gr1split failed on {spec}: {done.stderr}")
    data = json.loads(done.stdout)
    return seconds, data["realizable"], data


def median_check(spec: Path, repeat: int, *args: str) -> tuple[float, bool, dict]:
    runs = [run_check(spec, *args) for _ in range(repeat)]
    verdicts = {r[1] for r in runs}
    if len(verdicts) != 1:
        raise SystemExit(f"verdicts differ between runs on {spec}")
    return statistics.median(r[0] for r in runs), runs[0][1], runs[-1][2]


def conformance(repeat: int) -> list[str]:
    rows = ["| spec | verdict | gr1split s (median) | slugs s (recorded) |", "|---|---|---|---|"]
    for line in (CONFORMANCE / "expected.tsv").read_text().splitlines()[1:]:
        name, verdict, slugs_seconds = line.split("\t")[:3]
        if name.startswith("slow/"):
            continue
        seconds, realizable, _ = median_check(CONFORMANCE / name, repeat)
        if ("realizable" if realizable else "unrealizable") != verdict:
            raise SystemExit(f"DISAGREEMENT on {name}: expected {verdict}")
        rows.append(f"| {name} | {verdict} | {seconds:.3f} | {slugs_seconds} |")
    return rows


def evasion() -> list[str]:
    rows = [
        "| spec | reorder | verdict | gr1split s | slugs s (recorded) |",
        "|---|---|---|---|---|",
    ]
    spec = CONFORMANCE / "slow" / "basicEvasion.structuredslugs"
    for mode in ("auto", "always", "never"):
        seconds, realizable, _ = run_check(spec, "--reorder", mode)
        if not realizable:
            raise SystemExit("DISAGREEMENT on basicEvasion: expected realizable")
        rows.append(f"| slow/basicEvasion | {mode} | realizable | {seconds:.1f} | 271.84 |")
    return rows


def grids(sizes: list[int], goals: int, density: float, repeat: int) -> list[str]:
    from gridworld import gridworld, to_yaml

    rows = [
        "| grid | goals | monolithic s | decomposed 1 job s | decomposed 2 jobs s "
        "| mono / dec2 | dec1 / dec2 |",
        "|---|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as folder:
        for size in sizes:
            spec = Path(folder) / f"grid_{size}.yaml"
            spec.write_text(to_yaml(gridworld(size, density, goals, 1)))
            mono, v1, _ = median_check(spec, repeat, "--method", "monolithic")
            dec1, v2, _ = median_check(spec, repeat, "--method", "decompose", "--jobs", "1")
            dec2, v3, _ = median_check(spec, repeat, "--method", "decompose", "--jobs", "2")
            if not v1 == v2 == v3:
                raise SystemExit(f"DISAGREEMENT on grid {size}: {v1} {v2} {v3}")
            rows.append(
                f"| {size}x{size} d{density} | {goals} | {mono:.3f} | {dec1:.3f} | {dec2:.3f} "
                f"| {mono / dec2:.2f} | {dec1 / dec2:.2f} |"
            )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-evasion", action="store_true")
    parser.add_argument("--skip-conformance", action="store_true")
    parser.add_argument("--grids", default="14,20,24")
    parser.add_argument("--goals", type=int, default=6)
    parser.add_argument("--density", type=float, default=0.1)
    args = parser.parse_args()
    print(f"# gr1split check benchmark, {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores\n")
    if not args.skip_conformance:
        print("\n".join(conformance(args.repeat)) + "\n")
    if args.grids:
        sizes = [int(s) for s in args.grids.split(",")]
        print("\n".join(grids(sizes, args.goals, args.density, args.repeat)) + "\n")
    if not args.skip_evasion:
        print("\n".join(evasion()) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
