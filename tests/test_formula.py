"""The formula language of DESIGN section 6: precedence, associativity, spellings, values."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.errors import Location, SpecError
from gr1split.lang.formula import (
    COMPILED_NESTING,
    Binary,
    Bit,
    Const,
    Name,
    Num,
    Unary,
    compile_tree,
    evaluate,
    forbidden,
    guard,
    names,
    parse,
    specialize,
)
from gr1split.output.predicates import Predicate, conjunctions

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


EVALUATED = [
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
]


@pytest.mark.parametrize(("text", "expected"), EVALUATED)
def test_evaluate(text, expected):
    result = value(text, STATE, NEXT)
    assert result == expected and type(result) is type(expected)


@pytest.mark.parametrize(("text", "expected"), EVALUATED)
def test_compiled_tree_has_the_values_of_evaluate(text, expected):
    formula, _ = parse(text, START)
    compiled = compile_tree(formula.tree, {n: k for k, n in enumerate(STATE)},
                            {n: k for k, n in enumerate(NEXT)})
    result = compiled(tuple(STATE.values()), tuple(NEXT.values()))
    assert result == expected and type(result) is type(expected)
    assert result == evaluate(formula.tree, STATE, NEXT)


def _random_tree(draw, boolean: bool, budget: int):
    here = Location("f", 1, 1)
    if budget <= 1 or draw(st.integers(0, 3)) == 0:
        if boolean:
            kind = draw(st.sampled_from(["const", "name", "bit"]))
            if kind == "const":
                return Const(draw(st.booleans()), here)
            if kind == "bit":
                return Bit("x", draw(st.booleans()), draw(st.integers(0, 3)),
                           draw(st.integers(-2, 2)), here)
            return Name(draw(st.sampled_from(["a", "b"])), draw(st.booleans()), here)
        if draw(st.booleans()):
            return Num(draw(st.integers(-3, 3)), here)
        return Name(draw(st.sampled_from(["x", "y"])), draw(st.booleans()), here)
    if not boolean:
        if draw(st.integers(0, 4)) == 0:
            return Unary("-", _random_tree(draw, False, budget - 1), here)
        return Binary(draw(st.sampled_from(["+", "-"])), _random_tree(draw, False, budget // 2),
                      _random_tree(draw, False, budget // 2), here)
    op = draw(st.sampled_from(["!", "&", "|", "^", "->", "<->", "=", "!=", "<", "<=", ">",
                               ">="]))
    if op == "!":
        return Unary("!", _random_tree(draw, True, budget - 1), here)
    operands = op in ("&", "|", "^", "->", "<->") or (op in ("=", "!=") and draw(st.booleans()))
    return Binary(op, _random_tree(draw, operands, budget // 2),
                  _random_tree(draw, operands, budget // 2), here)


@st.composite
def random_trees(draw):
    return _random_tree(draw, True, draw(st.integers(1, 40)))


@settings(max_examples=300, deadline=None)
@given(random_trees(), st.tuples(st.booleans(), st.booleans(), st.integers(-4, 7),
                                 st.integers(-4, 7)),
       st.tuples(st.booleans(), st.booleans(), st.integers(-4, 7), st.integers(-4, 7)))
def test_compiled_random_trees_agree_with_evaluate(tree, now, then):
    order = {"a": 0, "b": 1, "x": 2, "y": 3}
    compiled = compile_tree(tree, order, order)
    current, nxt = dict(zip(order, now)), dict(zip(order, then))
    assert compiled is not None
    assert compiled(now, then) == evaluate(tree, current, nxt)


@settings(max_examples=300, deadline=None)
@given(random_trees(), st.tuples(st.booleans(), st.booleans(), st.integers(-4, 7),
                                 st.integers(-4, 7)),
       st.tuples(st.booleans(), st.booleans(), st.integers(-4, 7), st.integers(-4, 7)))
def test_specialized_trees_keep_their_values(tree, now, then):
    current, nxt = dict(zip("abxy", now)), dict(zip("abxy", then))
    left = specialize(tree, current)
    expected = evaluate(tree, current, nxt)
    if isinstance(left, (bool, int)):
        assert left == expected
    else:
        assert not any(not name.primed for name in names(left))
        assert evaluate(left, {}, nxt) == expected
        assert left == specialize(left, {})  # nothing left to fold


def test_a_rule_of_another_cell_folds_to_true():
    rule, _ = parse("(x = 3 & y = 4) -> (x' = 3 & y' = 5 | x' = 2 & y' = 4)", START)
    assert specialize(rule.tree, {"x": 3, "y": 5}) is True
    left = specialize(rule.tree, {"x": 3, "y": 4})
    assert left == rule.tree.right
    contradiction, _ = parse("x = 1 & x' = 2 -> FALSE", START)
    assert specialize(contradiction.tree, {"x": 2}) is True
    assert shape(specialize(contradiction.tree, {"x": 1})) == ("!", ("=", "x'", 2))


def test_a_group_of_rules_keeps_only_the_tests_left():
    position = {"x": 0, "y": 1}
    rules = [Predicate(parse(text, START)[0], "sys_safety", position) for text in
             ("x = 0 -> x' = 1", "x = 1 -> x' = 2", "x = 2 -> FALSE & x' = 0", "y' != x'")]
    group, last = conjunctions(rules[:3]), conjunctions(rules[3:])
    assert len(group) == 1 and len(last) == 1 and group[0].cur == (0,)
    assert group[0].at((3,)) is True  # every rule is about another value
    assert callable(group[0].at((1,)))
    assert group[0].at((2,)) is False  # FALSE whatever comes next
    assert group[0].value((1,), (2,)) and not group[0].value((1,), (1,))
    assert not group[0].value((2,), (0,))
    assert len(conjunctions(rules)) == 2


def _tree(text: str):
    return parse(text, START)[0].tree


def test_rules_about_one_cell_and_clauses_forbidding_one_are_recognised():
    assert guard(_tree("(x = 3 & y = 4) -> x' = 3")) == {"x": 3, "y": 4}
    assert guard(_tree("a & !b & 2 = x -> a'")) == {"a": True, "b": False, "x": 2}
    for other in ("x = 1 & x = 2 -> a'", "x' = 1 -> a", "x = 1 | y = 2 -> a'", "x < 1 -> a'",
                  "a", "!(x = 1)"):
        assert guard(_tree(other)) is None, other
    assert forbidden(_tree("!(x' = 1 & a' & y' = 0)")) == {"x": 1, "a": True, "y": 0}
    for other in ("!(x = 1 & y' = 0)", "!(x' = 1 | y' = 0)", "x' != 1", "!(x' = 1 & x' = 2)"):
        assert forbidden(_tree(other)) is None, other


def test_a_group_with_filed_rules_has_the_values_of_its_formulas():
    position = {"a": 0, "x": 1, "y": 2}
    # Two groups: rules reading x, y and a', x', y' (filed by their premise,
    # bodies that forbid values, one rule read everywhere, one FALSE in its
    # cell), and clauses reading a', x', y' alone.
    texts = ["x = 0 & y = 0 -> x' = 1 & y' = 0 | a'", "x = 1 & y = 0 -> !(x' = 1 & y' = 0 & a')",
             "y = 1 & x = 1 -> FALSE & a' & x' = y'", "x = 2 & y = 2 -> !(x' = 2 & !a' & y' = 1)",
             "x + y' != 3 | a' & x' = y", "x = 0 & y = 0 -> !(a' & x' = 0 & y' = 1)",
             "!(a' & x' = 0 & y' = 1)", "!(x' = 2 & y' = 2 & !a')", "!(x' = 1 & y' = 1 & a')",
             "x' != y' | a'"]
    rules = [Predicate(parse(text, START)[0], "sys_safety", position) for text in texts]
    groups = conjunctions(rules)
    bools, ints = (False, True), range(3)
    for group in groups:
        for cur in itertools.product(*(bools if k == 0 else ints for k in group.cur)):
            for nxt in itertools.product(*(bools if k == 0 else ints for k in group.nxt)):
                expected = all(pred.value(cur, nxt) for pred in group.preds)
                assert group.value(cur, nxt) == expected, (cur, nxt)
    assert [len(g.preds) for g in groups] == [6, 4]


def test_a_tree_too_deep_to_compile_is_evaluated_by_walking_it():
    deep = "!(" * COMPILED_NESTING + "a" + ")" * COMPILED_NESTING
    formula, _ = parse(deep, START)
    assert compile_tree(formula.tree, {"a": 0}) is None
    shallow, _ = parse("!(" * 10 + "a" + ")" * 10, START)
    assert compile_tree(shallow.tree, {"a": 0}) is not None
    predicate = Predicate(formula, "sys_safety", {"a": 0})
    assert predicate.value((True,)) is (COMPILED_NESTING % 2 == 0)
    assert predicate.value((False,)) is (COMPILED_NESTING % 2 == 1)
    # A long chain of one operator is written flat: it compiles.
    chain, _ = parse(" & ".join(["a"] * 400), START)
    assert compile_tree(chain.tree, {"a": 0})((True,), ()) is True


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
