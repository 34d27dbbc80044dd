"""The environment's winning region and counter-strategies (DESIGN section 9), on random specs.

The first test of any counter-strategy code: the set
``μZ. OR_j νY. AND_i μX. epre((¬ψj ∨ Z') ∧ (φi ∨ X') ∧ Y')`` is exactly the
complement of W, state by state, where W comes from tests/explicit.py (which
shares no code with gr1split), on random specs with state goals, transition
goals and singleton goals. Then every counter-strategy of an unrealizable
random spec (the verdict cross-checked with the explicit solver, both init
modes) passes the independent check of ``verify --counter``, and hand-broken
copies of it fail.
"""

from __future__ import annotations

import copy
import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.game.counter import env_winning, forced_deadlock
from gr1split.game.encode import encode_spec
from gr1split.output.automaton import StateCodec
from gr1split.output.counter_automaton import to_json
from gr1split.output.verify_counter import verify_counter
from tests.explicit import INIT_MODES, Arena, solve, states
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


# ----------------------------------------------------------- counter-strategies


def counter_for(random_spec, init: str):
    """(explicit verdict, parsed spec, counter result) for a random spec."""
    from gr1split.explain import counter_strategy

    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    result = counter_strategy(spec, init=init)
    assert result.realizable == expected[init], init
    return spec, result


def broken_copies(data: dict):
    """Hand-broken copies of a counter-strategy file: each must be rejected.

    One successor removed; one node playing another input (its successors
    still hold the old one); one successor pointing at a node with another
    input; and, under forall-exists, one initial node dropped.
    """
    nodes = data["nodes"]
    with_successors = [node for node in nodes if node["next"]]
    if not with_successors:
        return
    victim = with_successors[0]["id"]
    broken = copy.deepcopy(data)
    broken["nodes"][victim]["next"].pop()
    yield "missing successor", broken
    broken = copy.deepcopy(data)
    played = broken["nodes"][victim]["input"]
    name = next(iter(played))
    domain = data["env_vars"][name]
    if domain == "bool":
        played[name] = not played[name]
    else:
        played[name] = domain[0] if played[name] != domain[0] else domain[1]
    if played[name] != data["nodes"][victim]["input"][name]:
        yield "wrong input", broken
    target = nodes[victim]["next"][0]
    strangers = [node["id"] for node in nodes if node["state"] != nodes[target]["state"]
                 and node["state"] not in [nodes[v]["state"] for v in nodes[victim]["next"]]]
    if strangers:
        broken = copy.deepcopy(data)
        broken["nodes"][victim]["next"][0] = strangers[0]
        yield "wrong successor", broken


def assert_counter_verifies(random_spec, init: str) -> bool:
    """The counter-strategy passes verify --counter and its broken copies fail."""
    spec, result = counter_for(random_spec, init)
    if result.realizable:
        return False
    data = json.loads(to_json(result.automaton))
    verdict = verify_counter(spec, data, init=init)
    assert verdict.ok, verdict.problem
    for what, broken in broken_copies(data):
        verdict = verify_counter(spec, broken, init=init)
        assert not verdict.ok, what
    if init == "forall-exists" and len(data["initial"]) > 0:
        broken = copy.deepcopy(data)
        broken["initial"].pop()
        assert not verify_counter(spec, broken, init=init).ok, "initial node dropped"
    return True


COUNTER_SETTINGS = settings(max_examples=100, deadline=None,
                            suppress_health_check=[HealthCheck.too_slow])


@COUNTER_SETTINGS
@given(specs(), st.sampled_from(INIT_MODES))
def test_counter_strategies_verify_state_goals(random_spec, init):
    assert_counter_verifies(random_spec, init)


@COUNTER_SETTINGS
@given(specs(transition_goals=True), st.sampled_from(INIT_MODES))
def test_counter_strategies_verify_transition_goals(random_spec, init):
    assert_counter_verifies(random_spec, init)


@COUNTER_SETTINGS
@given(specs(singleton_goals=True), st.sampled_from(INIT_MODES))
def test_counter_strategies_verify_singleton_goals(random_spec, init):
    assert_counter_verifies(random_spec, init)
