"""The environment's winning region (DESIGN section 9) against the explicit solver.

The first test of any counter-strategy code: the set
``μZ. OR_j νY. AND_i μX. epre((¬ψj ∨ Z') ∧ (φi ∨ X') ∧ Y')`` is exactly the
complement of W, state by state, where W comes from tests/explicit.py (which
shares no code with gr1split), on random specs with state goals, transition
goals and singleton goals.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

import gr1split
from gr1split.game.counter import env_winning, forced_deadlock
from gr1split.game.encode import encode_spec
from gr1split.output.automaton import StateCodec
from tests.explicit import Arena, states
from tests.randspec import specs

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def state_set(game, u) -> set[tuple]:
    """The states (value tuples, inside the domains) of a BDD over current bits."""
    codec = StateCodec(game)
    return {codec.values(a, False)
            for a in game.bdd.pick_iter(u & game.domain, care_vars=game.state_bits)}


def assert_complement(random_spec) -> None:
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    game = encode_spec(spec)
    arena = Arena(random_spec.game)
    winning = arena.to_set(arena.winning())
    everything = set(states(random_spec.game))
    result = env_winning(game)
    assert result.complete
    assert state_set(game, result.region) == everything - winning
    # The rings grow and end at the region.
    z = result.rings.z
    assert all(state_set(game, z[r - 1]) <= state_set(game, z[r]) for r in range(1, len(z)))
    assert z[-1] == result.region


@SETTINGS
@given(specs())
def test_env_region_is_the_complement_of_w_state_goals(random_spec):
    assert_complement(random_spec)


@SETTINGS
@given(specs(transition_goals=True))
def test_env_region_is_the_complement_of_w_transition_goals(random_spec):
    assert_complement(random_spec)


@SETTINGS
@given(specs(singleton_goals=True))
def test_env_region_is_the_complement_of_w_singleton_goals(random_spec):
    assert_complement(random_spec)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_forced_deadlock_is_the_explicit_attractor(random_spec):
    """μX. epre(X') against a brute-force attractor to stuck states."""
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    game = encode_spec(spec)
    arena = Arena(random_spec.game)
    forced = 0
    while True:
        grown = forced
        for k, moves in enumerate(arena.moves):
            if any(ys & ~forced == 0 for ys in moves):  # some input: every answer inside
                grown |= 1 << k
        if grown == forced:
            break
        forced = grown
    rings = forced_deadlock(game)
    assert state_set(game, rings[-1]) == arena.to_set(forced)
