"""The encoder's shortcut for ``x = c``: inside the domains, the bit-vector comparison."""

from __future__ import annotations

import pytest

import gr1split
from gr1split.game.encode import SymbolicGame
from gr1split.lang.formula import Binary, Name, Num

SPEC = """
env_vars:
  x: "-3..4"
sys_vars:
  y: "2..7"
  b: bool
env_init: []
sys_init: []
env_safety: []
sys_safety: []
env_prog: []
sys_prog: []
"""


@pytest.fixture(scope="module")
def game():
    return SymbolicGame(gr1split.parse_spec(SPEC, "yaml", "cubes.yaml"))


@pytest.mark.parametrize("name", ["x", "y"])
@pytest.mark.parametrize("primed", [False, True])
@pytest.mark.parametrize("op", ["=", "!="])
def test_value_cube_equals_the_arithmetic_comparison(game, name, primed, op):
    domain = game.prime(game.domain) if primed else game.domain
    for value in range(-8, 14):  # inside the range, outside it, beyond the bits
        variable, constant = Name(name, primed, None), Num(value, None)
        arithmetic = game.compare(op, game.term(variable), game.term(constant))
        for tree in (Binary(op, variable, constant, None), Binary(op, constant, variable, None)):
            cube = game.formula(tree)
            assert cube & domain == arithmetic & domain, (name, primed, op, value)
            if op == "=":
                variable_range = game.spec.variables[name]
                inside = variable_range.lo <= value <= variable_range.hi
                assert (cube & domain != game.bdd.false) == inside, value


def test_no_shortcut_for_orders_or_booleans(game):
    x = Name("x", False, None)
    assert game.value_cube(Binary("<", x, Num(1, None), None)) is None
    assert game.value_cube(Binary("=", x, Name("x", True, None), None)) is None
    assert game.value_cube(Binary("=", Name("b", False, None), Num(1, None), None)) is None
