"""A conjunctively partitioned system transition relation against the monolithic one.

cpre needs ``∃y'. ρs(s, x', y') ∧ P(s, x', y')``. Monolithic: ρs is one BDD
(gr1split's encoding) and the step is one ``and_exists``. Partitioned: the
sys_safety formulas (and the ranges of y') are conjoined, in spec order,
into clusters of at most ``--threshold`` nodes, and the step is

    R := P;  for each cluster c_j in turn:  R := ∃q_j. (R ∧ c_j)

where q_j are the next bits no later cluster mentions (early quantification).
Both are timed on the same work, each in its own process (so that neither
reuses the other's entries in CUDD's cache): every chain game of the
decomposition played to its fixpoint (no early exit); the fixpoints' sizes
must agree.

Usage: .venv/bin/python scripts/bench_partition.py SPEC... [--threshold 2000,10000,50000]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import gr1split  # noqa: E402
from gr1split.game.decompose import detect  # noqa: E402
from gr1split.game.encode import encode_spec  # noqa: E402


def clusters(game, threshold: int) -> list:
    """The sys_safety formulas and the ranges of y', conjoined in order, up to ``threshold`` nodes
    a cluster."""
    out = []
    current = game.bdd.true
    for part in [*game.parts["sys_safety"], game.sys_next_domain]:
        joined = current & part
        if current != game.bdd.true and len(joined) > threshold:
            out.append(current)
            joined = part
        current = joined
    out.append(current)
    return out


def schedule(game, parts: list) -> list[list[str]]:
    """Per cluster, the next bits to quantify right after it (no later cluster reads them)."""
    later: set[str] = set()
    quantify: list[list[str]] = []
    for part in reversed(parts):
        quantify.append([b for b in game.sys_next if b not in later])
        later |= game.bdd.support(part)
    quantify.reverse()
    done: set[str] = set()
    for bits in quantify:
        bits[:] = [b for b in bits if b not in done]
        done |= set(bits)
    return quantify


def attractors(path: str, threshold: int) -> dict:
    """Play every chain game to its fixpoint with ∃y' one way (threshold 0: monolithic)."""
    spec = gr1split.load_spec(path)
    game = encode_spec(spec, reorder="never")
    states = detect(game).states
    parts = clusters(game, threshold) if threshold else [game.sys_trans]
    plan = schedule(game, parts)
    manager, bdd = game.manager, game.bdd
    seconds = 0.0
    steps = 0
    sizes = []
    for target in states:
        # The attractor A({s_t}) with state assumptions (DESIGN section 2's form).
        y = bdd.false
        while True:
            yold = y
            unless = target | game.cpre(y)
            y = bdd.false
            for assumption in game.env_prog:
                x = bdd.true
                while True:
                    xold = x
                    started = time.perf_counter()
                    a = game.prime(x)
                    for c, bits in zip(parts, plan):
                        a = manager.and_exists(a, c, bits)
                    seconds += time.perf_counter() - started
                    steps += 1
                    cpre = manager.or_forall(game.env_blocked, a, game.env_next)
                    x = unless | (~assumption & cpre)
                    if x == xold:
                        break
                y = y | x
            if y == yold:
                break
        sizes.append(bdd.count(y, nvars=len(game.state_bits)))
    return {"seconds": seconds, "steps": steps, "sizes": sizes, "clusters": len(parts),
            "largest": max(len(c) for c in parts), "formulas": len(game.parts["sys_safety"]),
            "nodes": len(game.sys_trans)}


def run(path: str, threshold: int) -> dict:
    """:func:`attractors` in a fresh process."""
    out = subprocess.run([sys.executable, __file__, path, "--one", str(threshold)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def measure(path: str, threshold: int) -> str:
    mono, part = run(path, 0), run(path, threshold)
    assert mono["sizes"] == part["sizes"] and mono["steps"] == part["steps"]
    return (f"| {Path(path).name} | {mono['formulas']} | {mono['nodes']} | {threshold} | "
            f"{part['clusters']} (largest {part['largest']}) | {mono['steps']} | "
            f"{mono['seconds']:.2f} | {part['seconds']:.2f} | "
            f"{part['seconds'] / mono['seconds']:.2f} |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="+")
    parser.add_argument("--threshold", default="2000,10000,50000")
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)  # the child's threshold
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(attractors(args.specs[0], args.one)))
        return 0
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| spec | sys_safety formulas | ρs nodes | threshold | clusters | ∃y' steps "
          "| monolithic s | partitioned s | partitioned / monolithic |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in args.specs:
        for threshold in map(int, args.threshold.split(",")):
            print(measure(path, threshold), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
