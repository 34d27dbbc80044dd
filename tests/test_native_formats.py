"""gr1c's and slugs' own input languages, read as their tools read them.

The reference is ``conformance/native/``: gr1c's and slugs' example files,
unmodified, with the verdict their own tool gives in both init modes. On a
lone clone the readers are tested by the ``.spc`` and ``.slugsin`` specs of
``tests/corpus/`` (tests/test_corpus.py): each pins down one reading (gr1c's
precedence, slugs' buffers and integer bits) by a verdict that the other
reading would flip. The tests below pin down single readings directly.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

import gr1split
from gr1split.lang.formula import Binary, Bit, Const, Name, Num, Unary, evaluate
from gr1split.lang.loader import parse_spec
from tests.conftest import CONFORMANCE

NATIVE = CONFORMANCE / "native"
INITS = ("forall-exists", "all")


def table(folder: Path) -> list[tuple[str, str, str]]:
    """(file, init mode, verdict) rows of a folder's expected.tsv."""
    rows = []
    for line in (folder / "expected.tsv").read_text().splitlines()[1:]:
        name, forall_exists, every = line.split("\t")[:3]
        rows += [(name, "forall-exists", forall_exists), (name, "all", every)]
    return rows


def verdict(path: Path, init: str) -> str:
    result = gr1split.check(gr1split.load_spec(path), init=init, jobs=1)
    return "R" if result.realizable else "U"


NATIVE_ROWS = ([pytest.param(*row, id=f"{row[0]}[{row[1]}]") for row in table(NATIVE)]
               if NATIVE.is_dir() else [])


@pytest.mark.conformance
@pytest.mark.parametrize(("name", "init", "expected"), NATIVE_ROWS)
def test_native_file_gets_its_tools_verdict(name, init, expected):
    assert verdict(NATIVE / name, init) == expected


@pytest.mark.conformance
def test_native_table_covers_every_file():
    listed = {row[0] for row in table(NATIVE)}
    present = {f"{p.parent.name}/{p.name}" for p in NATIVE.glob("*/*") if p.suffix != ".tsv"}
    assert listed == present and len(listed) >= 29


# ---- gr1c: the shape of what is read ---------------------------------------------


def shape(node):
    if isinstance(node, Const):
        return node.value
    if isinstance(node, Num):
        return node.value
    if isinstance(node, Name):
        return node.name + ("'" if node.primed else "")
    if isinstance(node, Unary):
        return ("!", shape(node.arg))
    return (node.op, shape(node.left), shape(node.right))


def gr1c(body: str):
    return parse_spec("ENV: a b c;\nSYS: y [0,3];\n" + body, "gr1c")


@pytest.mark.parametrize(("formula", "expected"), [
    ("a | b & c", ("&", ("|", "a", "b"), "c")),
    ("a & b | c", ("|", ("&", "a", "b"), "c")),
    ("!a & b", ("&", ("!", "a"), "b")),
    ("!!a | b", ("|", ("!", ("!", "a")), "b")),
    ("a -> b -> c", ("->", ("->", "a", "b"), "c")),
    ("a <-> b -> c", ("<->", "a", ("->", "b", "c"))),
    ("a & b -> c | a", ("->", ("&", "a", "b"), ("|", "c", "a"))),
    ("!y = 2", ("!", ("=", "y", 2))),
    ("y >= 1 & y != 3", ("&", (">=", "y", 1), ("!=", "y", 3))),
    ("(a | b) & (True | False)", ("&", ("|", "a", "b"), ("|", True, False))),
])
def test_gr1c_precedence(formula, expected):
    assert shape(gr1c(f"SYSINIT: {formula};").sys_init[0].tree) == expected


def test_gr1c_wrapped_lists_split_at_and_box():
    spec = gr1c("SYSTRANS: [] a -> y' = 1 & [] (y < 3)\n  & []y' > 0;\n"
                "ENVGOAL: []<>a & b & []<> !c;\nSYSGOAL:;\n")
    assert [shape(f.tree) for f in spec.sys_safety] == [
        ("->", "a", ("=", "y'", 1)), ("<", "y", 3), (">", "y'", 0)]
    assert [shape(f.tree) for f in spec.env_prog] == [("&", "a", "b"), ("!", "c")]
    assert spec.sys_prog == []  # SYSGOAL:; is []<>True


def test_gr1c_empty_goal_section_replaces_the_goals_before_it():
    spec = gr1c("SYSGOAL: []<>a;\nSYSGOAL:;\n")
    assert spec.sys_prog == [] and "replaces the goals" in spec.warnings[0].message


def test_gr1c_ranges_and_declaration_order():
    spec = parse_spec("SYS: p q [0,5];\nENV: r;\nSYS: s;\n", "gr1c")
    assert [(v.name, v.owner, v.lo, v.hi) for v in spec.variables.values()] == [
        ("r", "env", None, None), ("p", "sys", None, None), ("q", "sys", 0, 5),
        ("s", "sys", None, None)]


# ---- slugsin: buffers and integer bits -------------------------------------------


def slugsin(declarations: str, line: str):
    spec = parse_spec(f"{declarations}\n[SYS_TRANS]\n{line}\n", "slugsin")
    return spec, spec.sys_safety[0].tree


def test_slugs_documented_buffer_is_x_plus_one_at_most_two():
    # slugs' doc/input_formats.md: this buffer is x + 1 <= 2 for x: 0...3.
    spec, tree = slugsin(
        "[OUTPUT]\nx@0.0.3\nx@1",
        "$ 5 ^ 1 x@0.0.3 & 1 x@0.0.3 ^ x@1 ? 1 & x@1 ? 1 & ! ? 3 | & ! ? 2 1 & | 1 ! ? 2 "
        "| & ! ? 0 0 & | 0 ! ? 0 1",
    )
    assert list(spec.variables) == ["x"] and spec.variables["x"].hi == 3
    assert [bool(evaluate(tree, {"x": x})) for x in range(4)] == [x + 1 <= 2 for x in range(4)]


def test_nested_buffers_recall_their_own_elements():
    _, tree = slugsin("[INPUT]\nx\n[OUTPUT]\ny", "$ 3 ^ x y' ! ? 0 & ? 1 $ 2 | x 0 ! ? 0")
    for x, y in itertools.product([False, True], repeat=2):
        assert evaluate(tree, {"x": x, "y": False}, {"x": False, "y": y}) == (not x and not y)


def test_integer_bits_hold_the_offset_from_lo():
    spec, tree = slugsin("[INPUT]\nn@0.-2.3\nn@1\nn@2\n[OUTPUT]\nb", "& ! n@0.-2.3 n@2'")
    n = spec.variables["n"]
    assert (n.owner, n.lo, n.hi) == ("env", -2, 3)
    assert isinstance(tree.right, Bit) and tree.right.primed
    for now, nxt in itertools.product(range(-2, 4), repeat=2):
        expected = (now + 2) % 2 == 0 and (nxt + 2) >= 4
        assert evaluate(tree, {"n": now}, {"n": nxt}) == expected


def test_slugsin_shares_no_state_between_lines():
    spec = parse_spec("[INPUT]\na\n[SYS_TRANS]\n$ 1 a\n$ 1 ! a\n", "slugsin")
    assert [shape(f.tree) for f in spec.sys_safety] == ["a", ("!", "a")]


def test_binary_is_read_as_written():
    _, tree = slugsin("[INPUT]\na\nb", "^ a | b ! a")
    assert isinstance(tree, Binary) and shape(tree) == ("^", "a", ("|", "b", ("!", "a")))
