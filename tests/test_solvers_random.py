"""Both symbolic solvers against the brute-force explicit solver, on random specs.

The explicit solver (tests/explicit.py) enumerates states and runs the GR(1)
fixpoint on Python sets; it shares no code with gr1split. Every random spec
goes through gr1split's own readers (YAML, and structured slugs for a share of
them), so the front end is cross-checked too.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

import gr1split
from tests.explicit import solve
from tests.randspec import specs

pytestmark = pytest.mark.usefixtures("eager_pool")

SETTINGS = settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


def parsed(random_spec, slugs: bool):
    if slugs:
        text = random_spec.structured_slugs()
        return gr1split.parse_spec(text, "slugs", "random.structuredslugs")
    return gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")


# Two tests of 100 examples rather than one of 200 drawing the format: pytest-xdist
# can then balance them across its processes (the suite's tail).
@settings(SETTINGS, max_examples=100)
@pytest.mark.parametrize("slugs", [False, True], ids=["yaml", "slugs"])
@given(random_spec=specs())
def test_monolithic_matches_explicit(random_spec, slugs):
    _, expected = solve(random_spec.game)
    spec = parsed(random_spec, slugs)
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, method="monolithic", init=init)
        assert result.realizable == expected[init], init


@SETTINGS
@given(specs(transition_goals=True))
def test_transition_goals_match_explicit(random_spec):
    _, expected = solve(random_spec.game)
    spec = parsed(random_spec, False)
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, method="auto", init=init)
        assert result.realizable == expected[init], init


def decomposed_matches(random_spec, jobs: int) -> None:
    _, expected = solve(random_spec.game)
    spec = parsed(random_spec, False)
    for init in ("forall-exists", "all"):
        decomposed = gr1split.check(spec, method="decompose", init=init, jobs=jobs)
        monolithic = gr1split.check(spec, method="monolithic", init=init)
        assert decomposed.method == "decompose"
        assert decomposed.realizable == monolithic.realizable == expected[init], init


# Each example solves four times (two methods, two init modes); 100 in this
# process and 50 in the pool keep the suite under CI's 10 minutes (make test
# runs it in two processes), as two tests that pytest-xdist can balance.
@settings(SETTINGS, max_examples=100)
@given(specs(singleton_goals=True))
def test_decomposed_matches_monolithic_and_explicit(random_spec):
    decomposed_matches(random_spec, jobs=1)


# Each example forks a pool (about 0.15 s here); the pool has its own tests
# (test_schedule).
@settings(SETTINGS, max_examples=50)
@given(specs(singleton_goals=True))
def test_decomposed_in_the_pool_matches_monolithic_and_explicit(random_spec):
    decomposed_matches(random_spec, jobs=2)
