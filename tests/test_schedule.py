"""The pool's order: chain games by the distance from their start to their target."""

from __future__ import annotations

import time

import gr1split
from gr1split.game.decompose import GameSpec, detect, state_distance
from gr1split.game.encode import encode_spec
from gr1split.run.pool import longest_first
from tests.conftest import SPECS


def test_longest_first_puts_the_races_the_system_trails_first():
    """Games whose system part is farther from the target than the environment's go
    first (they take another ring), each group by the states' distance, largest first."""
    spec = gr1split.load_spec(SPECS / "grid_14x14_n6.yaml")
    game = encode_spec(spec)
    states = detect(game).states
    # the goal states' values, read from the spec's own text: rx = a & ry = b & ax = c & ay = d
    values = []
    for formula in spec.sys_prog:
        pairs = dict(part.strip().split(" = ") for part in formula.text.split("&"))
        values.append({name: int(pairs[name]) for name in spec.variables})

    def distance(t: int, names) -> int:
        return sum(abs(values[t - 1][name] - values[t][name]) for name in names)

    for t in range(len(states)):
        for names in (spec.variables, spec.sys_vars, spec.env_vars):
            assert state_distance(game, states[t - 1], states[t], names) == distance(t, names)
        assert state_distance(game, states[t - 1], states[t]) == distance(t, spec.variables)
    chain = [GameSpec(t, "forall-exists") for t in range(len(states))]
    ordered = longest_first(game, states, chain)
    assert sorted(ordered, key=lambda g: g.target) == chain
    keys = [(distance(g.target, spec.sys_vars) > distance(g.target, spec.env_vars),
             distance(g.target, spec.variables)) for g in ordered]
    assert keys == sorted(keys, reverse=True)
    assert len({trails for trails, _ in keys}) == 2  # the spec has games of both kinds


def test_the_blocking_game_beside_the_chain_cancels_nothing(monkeypatch):
    """With the vacuity test on, the pool plays B beside the chain: B lost is no chain failure."""
    from gr1split.run import pool

    real_play = pool.play

    def play(game, states, which, **kwargs):
        if which.target is not None:
            time.sleep(0.3)  # the chain games end after B
        return real_play(game, states, which, **kwargs)

    spec = gr1split.load_spec(SPECS / "grid_8x8_n4.yaml")
    alone = gr1split.check(spec, method="monolithic", jobs=1)
    monkeypatch.setattr(pool, "SERIAL_BUDGET_SECONDS", 0.0)
    monkeypatch.setattr(pool, "play", play)  # forked workers inherit the patch
    result = gr1split.check(spec, jobs=2)
    assert result.method == "decompose" and result.workers == 2
    assert result.realizable == alone.realizable is True
    assert not any(game["cancelled"] for game in result.games)
    assert result.warnings == alone.warnings
