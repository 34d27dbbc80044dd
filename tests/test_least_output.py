"""The least output (gr1split.game.strategy.least_output) in its two forms.

With CUDD the relation is compared with a renamed copy of itself; with
dd.autoref the bits are fixed one at a time. Both must give the same BDD,
on the relations strategies are made of and on arbitrary ones, for next and
for current bits, under every reordering policy.
"""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.game.bdd import SCRATCH_PREFIX, cudd_available
from gr1split.game.encode import encode_spec
from gr1split.game.strategy import _least_bit_by_bit, _least_by_comparison
from gr1split.output.symbolic import write_symbolic
from gr1split.solve import synthesize_symbolic
from tests.conftest import SPECS
from tests.randspec import specs

pytestmark = pytest.mark.skipif(not cudd_available(), reason="dd.cudd is not installed")


def random_set(game, rnd, bits: list[str]):
    """A union of a few random cubes over ``bits``."""
    bdd = game.bdd
    union = bdd.false
    for _ in range(rnd.randint(1, 6)):
        chosen = rnd.sample(bits, rnd.randint(0, len(bits)))
        union |= bdd.cube({b: rnd.random() < 0.5 for b in chosen})
    return union


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.randoms(use_true_random=False),
       st.sampled_from(["auto", "never", "always"]))
def test_both_forms_give_the_same_least_output(random_spec, rnd, reorder):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    game = encode_spec(spec, reorder=reorder)
    every_bit = [*game.state_bits, *game.env_next, *game.sys_next]
    cases = [
        (game.sys_trans & random_set(game, rnd, every_bit), game.sys_next_msb_first),
        (random_set(game, rnd, every_bit), game.sys_next_msb_first),
        (random_set(game, rnd, every_bit), game.sys_bits_msb_first),
        (random_set(game, rnd, every_bit), list(reversed(game.env_next))),
    ]
    for relation, bits in cases:
        least = _least_by_comparison(game, relation, bits)
        assert least == _least_bit_by_bit(game, relation, bits)
        # Nothing of the scratch copies is left in the answer.
        assert not any(v.startswith(SCRATCH_PREFIX) for v in game.bdd.support(least))
        # Each assignment of the other bits keeps exactly one value of ``bits``
        # where the relation had one.
        assert game.bdd.exist(bits, least) == game.bdd.exist(bits, relation)


def test_the_strategy_file_leaves_the_copies_out(tmp_path):
    """Strategies are built with the copies declared; the file lists the spec's bits and
    the memory's, at levels 0, 1, .. (what dd's loader and the verifier read)."""
    spec = gr1split.load_spec(SPECS / "grid_5x5_n2.yaml")
    symbolic = synthesize_symbolic(spec, jobs=1)
    assert symbolic.strategy.game.manager.scratch  # least_output declared its copies
    path = tmp_path / "s.json"
    with path.open("w") as stream:
        write_symbolic(symbolic.strategy, stream)
    levels = json.loads(path.read_text())["level_of_var"]
    assert not any(name.startswith(SCRATCH_PREFIX) for name in levels)
    assert sorted(levels.values()) == list(range(len(levels)))
