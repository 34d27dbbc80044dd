"""Generate the gridworld GR(1) benchmark of the paper (section VII).

A robot (the system) and an agent (the environment) move on a t x t grid with
static walls. Each turn the agent moves first, one step to a 4-neighbour cell
or staying put, never into a wall or off the grid; the robot, having seen the
agent's move, then does the same and must not end in the agent's cell. For n
goal pairs (a_i, b_i) the agent must visit each b_i infinitely often
(env liveness) and the robot must be at a_i while the agent is at b_i
infinitely often (sys liveness). Each guarantee fixes all four variables, so
it is a singleton, the case gr1split decomposes.

Variables: agent ``ax, ay`` (inputs), robot ``rx, ry`` (outputs), each in
``0..t-1``; ``x`` is the column and ``y`` the row.

Walls are drawn from ``random.Random(seed)`` with the given density (fraction
of all cells), skipping any cell whose removal would split the free cells, so
the free cells stay 4-connected. Goal cells a_1..a_n, b_1..b_n are 2n
distinct free cells; the two start cells are distinct free cells.

Two styles write the same game (``--style``): ``arith`` (the default) with
arithmetic moves and one clause per wall; ``cells`` cell by cell, as
region-based robotics front ends and gr1c specs do: per agent one rule
``(x = 3 & y = 4) -> (next cell is that cell or a free 4-neighbour)`` for each
free cell, and the collision as one clause per free cell.

Usage::

    python scripts/gridworld.py --size 14 --density 0.3 --goals 6 --seed 1
    python scripts/gridworld.py --size 5 --density 0.1 --goals 2 --seed 1 \\
        --format yaml -o specs/grid_5x5_n2
    python scripts/gridworld.py --size 20 --density 0.1 --goals 6 --seed 1 --style cells

The same arguments always give byte-identical files. From another script::

    sys.path.insert(0, "scripts")
    from gridworld import gridworld, to_yaml, to_structured_slugs
"""

from __future__ import annotations

import argparse
import json
import random
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

Cell = tuple[int, int]
"""A grid cell as (x, y): column, row."""

Spec = dict[str, Any]
"""A spec in the YAML schema of DESIGN.md section 6."""

FORMULA_KEYS = (
    "env_init",
    "sys_init",
    "env_safety",
    "sys_safety",
    "env_prog",
    "sys_prog",
)

SLUGS_SECTIONS = {
    "env_vars": "INPUT",
    "sys_vars": "OUTPUT",
    "env_init": "ENV_INIT",
    "sys_init": "SYS_INIT",
    "env_safety": "ENV_TRANS",
    "sys_safety": "SYS_TRANS",
    "env_prog": "ENV_LIVENESS",
    "sys_prog": "SYS_LIVENESS",
}

PROJECT_ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Gridworld:
    """One instance: the grid, its walls, the goals and the start cells."""

    size: int
    walls: tuple[Cell, ...]
    """Wall cells, sorted."""
    goals: tuple[tuple[Cell, Cell], ...]
    """Pairs (a_i, b_i): the robot must be at a_i while the agent is at b_i."""
    agent_start: Cell
    robot_start: Cell


def make_world(size: int, density: float, goals: int, seed: int) -> Gridworld:
    """Draw a random instance; raise ValueError on impossible parameters."""
    if size < 2:
        raise ValueError(f"size must be at least 2, not {size}")
    if not 0 <= density < 1:
        raise ValueError(f"density must be in [0, 1), not {density}")
    if goals < 1:
        raise ValueError(f"goals must be at least 1, not {goals}")
    wall_count = round(density * size * size)
    free_count = size * size - wall_count
    if free_count < 2 * goals:
        raise ValueError(
            f"{free_count} free cells cannot hold {goals} goal pairs"
            " of distinct cells"
        )
    rng = random.Random(seed)
    walls = _draw_walls(size, wall_count, rng)
    free = sorted(set(_cells(size)) - walls)
    goal_cells = rng.sample(free, 2 * goals)
    agent_start, robot_start = rng.sample(free, 2)
    return Gridworld(
        size=size,
        walls=tuple(sorted(walls)),
        goals=tuple(zip(goal_cells[:goals], goal_cells[goals:])),
        agent_start=agent_start,
        robot_start=robot_start,
    )


def _cells(size: int) -> list[Cell]:
    return [(x, y) for x in range(size) for y in range(size)]


def _draw_walls(size: int, count: int, rng: random.Random) -> set[Cell]:
    """Pick `count` wall cells, in random order, keeping the free cells connected.

    A cell is skipped while walling it would disconnect the free cells, and
    retried on the next pass (walling other cells can turn it into a dead
    end). Each pass walls at least one cell: a connected set of two or more
    cells has a leaf of a spanning tree, which is no cut cell.
    """
    candidates = rng.sample(_cells(size), size * size)
    walls: set[Cell] = set()
    free = set(candidates)
    while len(walls) < count:
        for cell in candidates:
            if len(walls) == count:
                break
            if cell in free and _connected(free - {cell}):
                free.remove(cell)
                walls.add(cell)
    return walls


def _connected(cells: set[Cell]) -> bool:
    """Whether `cells` is non-empty and 4-connected."""
    if not cells:
        return False
    start = next(iter(cells))
    seen = {start}
    frontier = [start]
    while frontier:
        x, y = frontier.pop()
        for neighbour in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if neighbour in cells and neighbour not in seen:
                seen.add(neighbour)
                frontier.append(neighbour)
    return len(seen) == len(cells)


def wall_off(world: Gridworld) -> Gridworld:
    """The same instance with one goal pair made impossible (``--unrealizable``).

    The robot's cell a_i of the last pair that allows it is walled in: its
    free 4-neighbours become walls. That pair must leave every other goal
    cell, both start cells and the rest of the free cells connected, so the
    agent can still meet all its assumptions, while the robot can never be at
    a_i: the spec is unrealizable.
    """
    walls = set(world.walls)
    keep = {world.agent_start, world.robot_start, *(c for pair in world.goals for c in pair)}
    for a, _ in reversed(world.goals):
        x, y = a
        ring = {c for c in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1))
                if 0 <= c[0] < world.size and 0 <= c[1] < world.size and c not in walls}
        rest = set(_cells(world.size)) - walls - ring - {a}
        if a not in (world.agent_start, world.robot_start) and not ring & keep and (
                _connected(rest)):
            return Gridworld(world.size, tuple(sorted(walls | ring)), world.goals,
                             world.agent_start, world.robot_start)
    raise ValueError("no goal pair can be walled off in this instance")


STYLES = ("arith", "cells")
"""How motion is written: ``arith`` with arithmetic moves (``x' = x + 1``),
``cells`` one rule per free cell, as region-based front ends and gr1c specs do."""


def world_spec(world: Gridworld, style: str = "arith") -> Spec:
    """The GR(1) spec of an instance, in the YAML schema, written in ``style``.

    Both styles give the same game on every cell an agent can reach: ``arith``
    moves by arithmetic and forbids each wall cell; ``cells`` has one
    implication per free cell listing that cell and its free 4-neighbours
    (walls are excluded by those rules) and the collision as one clause per
    free cell.
    """
    if style not in STYLES:
        raise ValueError(f"style must be one of {STYLES}, not {style!r}")
    domain = f"0..{world.size - 1}"
    if style == "arith":
        agent = _movement("ax", "ay", world.walls)
        robot = _movement("rx", "ry", world.walls)
        collision = ["!(rx' = ax' & ry' = ay')"]
    else:
        free = _free_cells(world)
        agent = _cell_movement("ax", "ay", free)
        robot = _cell_movement("rx", "ry", free)
        collision = [f"!({_at_next('rx', 'ry', c)} & {_at_next('ax', 'ay', c)})" for c in free]
    return {
        "env_vars": {"ax": domain, "ay": domain},
        "sys_vars": {"rx": domain, "ry": domain},
        "env_init": [_at("ax", "ay", world.agent_start)],
        "sys_init": [_at("rx", "ry", world.robot_start)],
        "env_safety": agent,
        "sys_safety": [*robot, *collision],
        "env_prog": [_at("ax", "ay", b) for _, b in world.goals],
        "sys_prog": [
            f"{_at('rx', 'ry', a)} & {_at('ax', 'ay', b)}" for a, b in world.goals
        ],
    }


def _at(vx: str, vy: str, cell: Cell) -> str:
    return f"{vx} = {cell[0]} & {vy} = {cell[1]}"


def _at_next(vx: str, vy: str, cell: Cell) -> str:
    return f"{vx}' = {cell[0]} & {vy}' = {cell[1]}"


def _movement(vx: str, vy: str, walls: Iterable[Cell]) -> list[str]:
    """One step to a 4-neighbour or none, and never into a wall.

    The grid bounds are the variables' domains. Decrements are written as
    ``v' + 1 = v``, which needs no negative numbers.
    """
    stay = f"{vx}' = {vx} & {vy}' = {vy}"
    moves = [
        stay,
        f"{vx}' = {vx} + 1 & {vy}' = {vy}",
        f"{vx}' + 1 = {vx} & {vy}' = {vy}",
        f"{vx}' = {vx} & {vy}' = {vy} + 1",
        f"{vx}' = {vx} & {vy}' + 1 = {vy}",
    ]
    step = " | ".join(f"({move})" for move in moves)
    return [step, *(f"!({vx}' = {x} & {vy}' = {y})" for x, y in walls)]


def _free_cells(world: Gridworld) -> list[Cell]:
    walls = set(world.walls)
    return [cell for cell in _cells(world.size) if cell not in walls]


def _cell_movement(vx: str, vy: str, free: list[Cell]) -> list[str]:
    """One rule per free cell: stay, or step to a free 4-neighbour."""
    cells = set(free)
    rules = []
    for x, y in free:
        targets = [(x, y), (x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]
        step = " | ".join(f"({_at_next(vx, vy, t)})" for t in targets if t in cells)
        rules.append(f"({_at(vx, vy, (x, y))}) -> ({step})")
    return rules


def gridworld(size: int, density: float, goals: int, seed: int, style: str = "arith") -> Spec:
    """The spec of the instance drawn with these parameters, written in ``style``."""
    return world_spec(make_world(size, density, goals, seed), style)


def instance_stem(size: int, density: float, goals: int, seed: int,
                  style: str = "arith") -> str:
    """The file name (no suffix) of an instance: ``grid_TxT_dD_nN_sS[_cells]``."""
    stem = f"grid_{size}x{size}_d{density}_n{goals}_s{seed}"
    return stem if style == "arith" else f"{stem}_{style}"


def describe(world: Gridworld, density: float, seed: int, style: str = "arith") -> str:
    """A comment for the files: generator, parameters, map and goals."""
    lines = [
        "generated by scripts/gridworld.py"
        f" --size {world.size} --density {density}"
        f" --goals {len(world.goals)} --seed {seed}"
        + ("" if style == "arith" else f" --style {style}"),
        "robot (rx, ry) is the system, agent (ax, ay) the environment;"
        " x is the column, y the row",
        "map, y = 0 on top: # wall, . free, A agent start, R robot start",
    ]
    walls = set(world.walls)
    marks = {world.agent_start: "A", world.robot_start: "R"}
    for y in range(world.size):
        row = (
            "#" if (x, y) in walls else marks.get((x, y), ".")
            for x in range(world.size)
        )
        lines.append("  " + " ".join(row))
    lines.append("goals, robot cell (x, y) while agent cell (x, y):")
    lines.extend(f"  {a} while {b}" for a, b in world.goals)
    return "\n".join(lines)


def _comment(text: str) -> str:
    return "".join(f"# {line}".rstrip() + "\n" for line in text.splitlines())


def _formulas(spec: Spec, key: str) -> list[str]:
    value = spec.get(key, [])
    return [value] if isinstance(value, str) else list(value)


def to_yaml(spec: Spec, comment: str = "") -> str:
    """The spec as gr1split YAML, formulas double-quoted; `comment` on top.

    Variable domains are ``bool`` or ``"lo..hi"`` strings.
    """
    out = [_comment(comment) + "\n"] if comment else []
    for key in ("env_vars", "sys_vars"):
        out.append(f"{key}:\n")
        for name, domain in spec[key].items():
            value = domain if domain == "bool" else json.dumps(domain)
            out.append(f"  {name}: {value}\n")
    for key in FORMULA_KEYS:
        formulas = _formulas(spec, key)
        if not formulas:
            out.append(f"{key}: []\n")
            continue
        out.append(f"{key}:\n")
        # A JSON string is a valid YAML double-quoted scalar.
        out.extend(f"  - {json.dumps(formula)}\n" for formula in formulas)
    return "".join(out)


def to_structured_slugs(spec: Spec, comment: str = "") -> str:
    """The spec as structured slugs; `comment` on top.

    Variable domains are ``bool`` or ``"lo..hi"`` strings.
    """
    sections = [_comment(comment).rstrip("\n")] if comment else []
    for key in ("env_vars", "sys_vars"):
        lines = [f"[{SLUGS_SECTIONS[key]}]"]
        for name, domain in spec[key].items():
            if domain == "bool":
                lines.append(name)
            else:
                low, high = domain.split("..")
                lines.append(f"{name}:{low}...{high}")
        sections.append("\n".join(lines))
    for key in FORMULA_KEYS:
        sections.append("\n".join([f"[{SLUGS_SECTIONS[key]}]", *_formulas(spec, key)]))
    return "\n\n".join(sections) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Write a random gridworld GR(1) instance (paper section VII).",
        epilog="example: python scripts/gridworld.py --size 14 --density 0.3"
        " --goals 6 --seed 1",
    )
    parser.add_argument("--size", type=int, required=True, help="grid side t")
    parser.add_argument(
        "--density", type=float, required=True, help="fraction of cells that are walls"
    )
    parser.add_argument(
        "--goals", type=int, required=True, help="number n of goal pairs"
    )
    parser.add_argument("--seed", type=int, required=True, help="random seed")
    parser.add_argument(
        "--unrealizable",
        action="store_true",
        help="wall in one robot goal cell (the spec becomes unrealizable; file suffix _u)",
    )
    parser.add_argument(
        "--format",
        choices=("yaml", "slugs", "both"),
        default="both",
        help="which files to write (default: both)",
    )
    parser.add_argument(
        "--style",
        choices=STYLES,
        default="arith",
        help="arith: arithmetic moves (default); cells: one rule per free cell",
    )
    parser.add_argument(
        "-o",
        "--output",
        metavar="PATH_PREFIX",
        help="write PATH_PREFIX.yaml and/or PATH_PREFIX.structuredslugs"
        " (default: specs/grid_TxT_dD_nN_sS in the project)",
    )
    args = parser.parse_args(argv)
    try:
        world = make_world(args.size, args.density, args.goals, args.seed)
        if args.unrealizable:
            world = wall_off(world)
    except ValueError as error:
        parser.error(str(error))
    prefix = args.output or str(
        PROJECT_ROOT
        / "specs"
        / (instance_stem(args.size, args.density, args.goals, args.seed, args.style)
           + ("_u" if args.unrealizable else ""))
    )
    spec = world_spec(world, args.style)
    comment = describe(world, args.density, args.seed, args.style)
    if args.unrealizable:
        first, rest = comment.split("\n", 1)
        comment = f"{first} --unrealizable (a robot goal cell walled in)\n{rest}"
    outputs = []
    if args.format in ("yaml", "both"):
        outputs.append((Path(prefix + ".yaml"), to_yaml(spec, comment)))
    if args.format in ("slugs", "both"):
        outputs.append(
            (Path(prefix + ".structuredslugs"), to_structured_slugs(spec, comment))
        )
    for path, text in outputs:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8", newline="\n")
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
