"""What ``gr1split core`` costs on a spec of 30 guarantees, and what encoding once saves.

The spec is a gridworld (scripts/gridworld.py) whose robot, besides the
walls it shares with the agent, is kept out of the cells around its first
goal cell a_1 by extra ``sys_safety`` clauses: that goal is walled off for
the robot alone, so the spec is unrealizable, and its core is the movement
clause, the clauses (and real walls) around a_1 and the goal. The size,
density and seed are drawn so that the spec has exactly 30 guarantee
formulas (1 ``sys_init``, the ``sys_safety`` clauses, the ``sys_prog``
goals).

Measured in one run, medians of ``--repeat``:

- one ``check`` of the spec (encoding included);
- ``find_core`` with 1 job and with 2 (the pool), its checks and batches;
- one candidate check as the search makes it (a sub-game conjoined from the
  full encoding) against the same sub-spec encoded afresh and solved.

Usage: .venv/bin/python scripts/bench_core.py [--size 20] [--repeat 3] [--write SPEC.yaml]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from functools import partial
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from gridworld import make_world, to_yaml, world_spec  # noqa: E402

import gr1split  # noqa: E402
from gr1split import core  # noqa: E402
from gr1split.game.encode import encode_spec  # noqa: E402
from gr1split.game.subgame import without_guarantees  # noqa: E402

GUARANTEES = 30
GOALS = 4


def walled_off_spec(size: int, density: float, seed: int) -> dict:
    """The gridworld with the robot kept out of the free cells around a_1."""
    world = make_world(size, density, GOALS, seed)
    spec = world_spec(world)
    (gx, gy), _ = world.goals[0]
    walls = set(world.walls)
    around = [(gx + dx, gy + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    ring = [(x, y) for x, y in around
            if 0 <= x < size and 0 <= y < size and (x, y) not in walls]
    if world.robot_start in ring + [(gx, gy)]:
        raise ValueError("the robot starts inside the ring")
    spec["sys_safety"] += [f"!(rx' = {x} & ry' = {y})" for x, y in ring]
    return spec


def count_guarantees(spec: dict) -> int:
    return sum(len(spec[key]) for key in ("sys_init", "sys_safety", "sys_prog"))


def bench_spec(size: int) -> tuple[dict, str]:
    """The first (walls, seed) in a fixed order that gives 30 guarantees on this grid."""
    for walls in range(10, 30):
        for seed in range(1, 20):
            try:
                spec = walled_off_spec(size, walls / size**2, seed)
            except ValueError:
                continue
            if count_guarantees(spec) == GUARANTEES:
                return spec, f"{size}x{size}, {walls} walls, seed {seed}"
    raise SystemExit(f"no {size}x{size} instance with 30 guarantees")


def median_seconds(function, repeat: int):
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=20, help="grid side (default 20)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--write", metavar="SPEC.yaml", help="also write the spec there")
    args = parser.parse_args()
    data, described = bench_spec(args.size)
    text = to_yaml(data, f"bench_core: gridworld {described}, goal a_1 walled off for the robot")
    if args.write:
        Path(args.write).write_text(text)
    spec = gr1split.parse_spec(text, "yaml", "bench_core.yaml")
    print(f"spec: gridworld {described}; {len(spec.guarantees())} guarantees")

    check_seconds, result = median_seconds(lambda: gr1split.check(spec, jobs=1), args.repeat)
    print(f"check: {'realizable' if result.realizable else 'unrealizable'} "
          f"({result.method}) in {check_seconds:.3f} s")
    for jobs in (1, 2):
        seconds, found = median_seconds(partial(core.find_core, spec, jobs=jobs), args.repeat)
        print(f"core, {jobs} job{'s' * (jobs > 1)}: {len(found.core)} of {found.elements} in "
              f"{seconds:.3f} s ({found.checks} checks, {found.batches} batches of up to "
              f"{found.width}; {seconds / check_seconds:.1f} checks' time)")
    print("core:", ", ".join(f"{s}[{i}]" for s, i in found.core))

    # One candidate of the search: the spec without its first half of sys_safety.
    dropped = {("sys_safety", i) for i in range(len(spec.sys_safety) // 2)}
    game = encode_spec(spec)
    job = core.CoreJob("bench", "", "", None, "auto", None, "forall-exists", "auto")
    sub_seconds, _ = median_seconds(
        lambda: core._realizable(without_guarantees(game, dropped), job), args.repeat)
    fresh_seconds, _ = median_seconds(
        lambda: core._realizable(encode_spec(spec.without(dropped)), job), args.repeat)
    print(f"one candidate check: sub-game of the full encoding {sub_seconds:.3f} s, "
          f"encoded afresh {fresh_seconds:.3f} s ({fresh_seconds / sub_seconds:.1f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
