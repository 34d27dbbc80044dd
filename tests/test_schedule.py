"""The pool's order: chain games by the distance from their start to their target."""

from __future__ import annotations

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
