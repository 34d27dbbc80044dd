"""The formula language of DESIGN section 6: precedence, associativity, spellings, values."""

from __future__ import annotations

import pytest

import gr1split
from gr1split.errors import Location, SpecError
from gr1split.lang.formula import Binary, Const, Name, Num, Unary, evaluate, parse

START = Location("f", 1, 1)


def shape(tree):
    """A tree without locations: names as "x" or "x'", operators as tuples."""
    if isinstance(tree, Name):
        return tree.name + ("'" if tree.primed else "")
    if isinstance(tree, (Num, Const)):
        return tree.value
    if isinstance(tree, Unary):
        return (tree.op, shape(tree.arg))
    assert isinstance(tree, Binary)
    return (tree.op, shape(tree.left), shape(tree.right))


def tree_of(text: str):
    formula, _ = parse(text, START)
    return shape(formula.tree)


def warnings_of(text: str) -> list[str]:
    return [w.message for w in parse(text, START)[1]]


PRECEDENCE = [
    ("a | b & c", ("|", "a", ("&", "b", "c"))),
    ("a & b | c", ("|", ("&", "a", "b"), "c")),
    ("a ^ b | c", ("^", "a", ("|", "b", "c"))),
    ("a | b ^ c & d", ("^", ("|", "a", "b"), ("&", "c", "d"))),
    ("a -> b ^ c", ("->", "a", ("^", "b", "c"))),
    ("a <-> b -> c", ("<->", "a", ("->", "b", "c"))),
    ("a -> b <-> c -> d", ("<->", ("->", "a", "b"), ("->", "c", "d"))),
    ("!a & b", ("&", ("!", "a"), "b")),
    ("!!a", ("!", ("!", "a"))),
    ("!(a & b)", ("!", ("&", "a", "b"))),
    ("x = 1 & y", ("&", ("=", "x", 1), "y")),
    ("x < y | x >= 3", ("|", ("<", "x", "y"), (">=", "x", 3))),
    ("x + 1 = y - 2", ("=", ("+", "x", 1), ("-", "y", 2))),
    ("x - 1 + 2 = 0", ("=", ("+", ("-", "x", 1), 2), 0)),
    ("x - -1 != y", ("!=", ("-", "x", ("-", 1)), "y")),
    ("-x + y <= 0", ("<=", ("+", ("-", "x"), "y"), 0)),
    ("x' = x + 1", ("=", "x'", ("+", "x", 1))),
    ("a' & !b'", ("&", "a'", ("!", "b'"))),
    ("TRUE | FALSE", ("|", True, False)),
    ("((a))", "a"),
    ("grid.cell_1 & _x2", ("&", "grid.cell_1", "_x2")),
]


@pytest.mark.parametrize(("text", "expected"), PRECEDENCE, ids=[p[0] for p in PRECEDENCE])
def test_precedence(text, expected):
    assert tree_of(text) == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("a & b & c", ("&", ("&", "a", "b"), "c")),
    ("a | b | c", ("|", ("|", "a", "b"), "c")),
    ("a ^ b ^ c", ("^", ("^", "a", "b"), "c")),
    ("a <-> b <-> c", ("<->", ("<->", "a", "b"), "c")),
    ("x - y - z = 0", ("=", ("-", ("-", "x", "y"), "z"), 0)),
])
def test_left_associative(text, expected):
    assert tree_of(text) == expected
    assert warnings_of(text) == []


def test_chained_implication_is_left_associative_and_warned():
    assert tree_of("a -> b -> c") == ("->", ("->", "a", "b"), "c")
    formula, warnings = parse("a -> b -> c", START)
    assert len(warnings) == 1
    assert "(a -> b) -> c" in warnings[0].message
    assert warnings[0].where == Location("f", 1, 8)  # the second '->'


def test_one_warning_for_a_long_chain():
    assert tree_of("a -> b -> c -> d") == ("->", ("->", ("->", "a", "b"), "c"), "d")
    assert len(warnings_of("a -> b -> c -> d")) == 1


@pytest.mark.parametrize("text", ["a -> (b -> c)", "(a -> b) -> c", "a -> b",
                                  "(a -> b) & (c -> d)"])
def test_no_warning_with_parentheses(text):
    assert warnings_of(text) == []


@pytest.mark.parametrize(("spelled", "canonical"), [
    ("a && b", "a & b"),
    ("a /\\ b", "a & b"),
    ("a || b", "a | b"),
    ("a \\/ b", "a | b"),
    ("~a", "!a"),
    ("~~a & ~b", "!!a & !b"),
    ("a --> b", "a -> b"),
    ("a <--> b", "a <-> b"),
    ("a /\\ b \\/ c", "a & b | c"),
    ("x == 1", "x = 1"),
    ("a&&b||~c-->d<-->e", "a & b | !c -> d <-> e"),
])
def test_alternative_spellings(spelled, canonical):
    assert tree_of(spelled) == tree_of(canonical)


def test_locations_of_nodes():
    formula, _ = parse("a &\n  (x' = 3)", Location("f", 4, 7))
    tree = formula.tree
    assert tree.where == Location("f", 4, 9)  # the '&'
    assert tree.left.where == Location("f", 4, 7)
    assert tree.right.left.where == Location("f", 5, 4)  # x' on the next line
    assert tree.right.right.where == Location("f", 5, 9)


@pytest.mark.parametrize(("text", "column", "fragment"), [
    ("a b", 3, "expected an operator"),
    ("a &", 4, "ends after '&'"),
    ("(a", 3, "unbalanced '('"),
    ("a)", 2, "unbalanced ')'"),
    ("", 1, "empty formula"),
    ("a # b", 3, "unexpected character '#'"),
    ("[]a", 1, "temporal operator '[]'"),
    ("X a", 1, "temporal operator 'X'"),
])
def test_syntax_errors(text, column, fragment):
    with pytest.raises(SpecError) as caught:
        parse(text, START)
    assert caught.value.where == Location("f", 1, column)
    assert fragment in caught.value.message
    assert caught.value.text == text


def test_temporal_word_as_a_variable_name():
    # A variable may be called X: only "X" followed by a formula is the temporal operator.
    assert tree_of("X & G' | F = 2") == ("|", ("&", "X", "G'"), ("=", "F", 2))


def value(text: str, current: dict, nxt: dict | None = None):
    formula, _ = parse(text, START)
    return evaluate(formula.tree, current, nxt)


STATE = {"a": True, "b": False, "x": 3, "y": -2}
NEXT = {"a": False, "b": True, "x": 4, "y": 0}


@pytest.mark.parametrize(("text", "expected"), [
    ("a", True),
    ("!a", False),
    ("a & b", False),
    ("a | b", True),
    ("a ^ b", True),
    ("a ^ a", False),
    ("b -> a", True),
    ("a -> b", False),
    ("b -> b", True),
    ("a <-> b", False),
    ("b <-> b", True),
    ("a | b & b", True),  # a | (b & b); (a | b) & b would be False
    ("b & b | a", True),
    ("b -> b -> b", False),  # (b -> b) -> b; b -> (b -> b) would be True
    ("a <-> b -> b", True),  # a <-> (b -> b)
    ("x = 3", True),
    ("x + 1 = 4", True),
    ("x + y = 1", True),
    ("x - y = 5", True),
    ("-y = 2", True),
    ("x - -y = 1", True),
    ("x != 3", False),
    ("y < 0 & x <= 3 & x > 2 & x >= 3", True),
    ("x' = x + 1", True),
    ("y' - y = 2", True),
    ("a' | !b'", False),
    ("a' <-> b", True),
    ("TRUE & !FALSE", True),
    ("x + 2", 5),
    ("x - y - 1", 4),
])
def test_evaluate(text, expected):
    result = value(text, STATE, NEXT)
    assert result == expected and type(result) is type(expected)


def test_evaluate_is_exact():
    # No wrap-around: 13 + 5 is 18 even if x is stored in 4 bits.
    assert value("x + 5 = 18", {"x": 13}) is True
    assert value("x + 5 = 2", {"x": 13}) is False


YAML_BOOLEAN_NAMES = """\
env_vars:
  on: bool
  off: "0..3"
sys_vars:
  yes: bool
  no: bool
  y: bool
  n: "0..3"
env_init: [on, off = 0]
sys_init: "!yes & no"
env_safety: ["off' = off | off' = off + 1 | off = 3"]
sys_safety:
  - yes' <-> on'
  - no' <-> !on'
  - y' <-> yes
  - n' = off'
env_prog: [on, "!on"]
sys_prog: [yes, no]
"""


def test_yaml_boolean_words_stay_names():
    spec = gr1split.parse_spec(YAML_BOOLEAN_NAMES, "yaml", "spec.yaml")
    assert list(spec.env_vars) == ["on", "off"]
    assert list(spec.sys_vars) == ["yes", "no", "y", "n"]
    assert spec.env_vars["on"].is_bool and spec.env_vars["off"].domain == [0, 3]
    assert shape(spec.env_init[0].tree) == "on"
    assert shape(spec.sys_init[0].tree) == ("&", ("!", "yes"), "no")
    assert shape(spec.sys_prog[0].tree) == "yes"


def test_yaml_boolean_words_check_fine(run_cli, tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(YAML_BOOLEAN_NAMES)
    code, out, err = run_cli("check", "-q", str(path))
    assert (code, out, err) == (0, "realizable\n", "")


@pytest.mark.parametrize("word", ["true", "false", "True", "null", "y", "n", "On", "OFF"])
def test_more_yaml_words_stay_names(word):
    spec = gr1split.parse_spec(
        f"env_vars:\n  {word}: bool\nsys_vars: {{}}\nenv_prog: [{word}]\n", "yaml"
    )
    assert list(spec.env_vars) == [word]
    assert shape(spec.env_prog[0].tree) == word
