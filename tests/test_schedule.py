"""The pool's order: chain games by the distance from their start to their target."""

from __future__ import annotations

import time

import gr1split
from gr1split.game.decompose import GameSpec, detect, state_distance
from gr1split.game.encode import encode_spec
from gr1split.run.pool import longest_first
from tests.conftest import SPECS


def test_longest_first_orders_by_goal_distance():
    spec = gr1split.load_spec(SPECS / "grid_8x8_n4.yaml")
    game = encode_spec(spec)
    states = detect(game).states
    # the goal states' values, read from the spec's own text: rx = a & ry = b & ax = c & ay = d
    values = []
    for formula in spec.sys_prog:
        pairs = dict(part.strip().split(" = ") for part in formula.text.split("&"))
        values.append([int(pairs[name]) for name in spec.variables])
    for t in range(len(states)):
        expected = sum(abs(a - b) for a, b in zip(values[t - 1], values[t]))
        assert state_distance(game, states[t - 1], states[t]) == expected
    chain = [GameSpec(t, "forall-exists") for t in range(len(states))]
    ordered = longest_first(game, states, chain)
    assert sorted(ordered, key=lambda g: g.target) == chain
    distances = [state_distance(game, states[g.target - 1], states[g.target]) for g in ordered]
    assert distances == sorted(distances, reverse=True)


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
