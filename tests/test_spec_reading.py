"""The fast paths of spec reading give what the careful paths give.

libyaml's events make the same node tree as PyYAML's composer, a formula
written verbatim on one line is located as the character walk locates it, and
the tokenizer's tokens spell the formula back.
"""

from __future__ import annotations

import string

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.errors import Location, SpecError
from gr1split.lang import read_yaml
from gr1split.lang.formula import tokenize
from tests.conftest import CORPUS, SPECS

YAML_FILES = sorted([*SPECS.glob("*.yaml"), *CORPUS.glob("*.yaml")])
# The same files as other editors and habits write them.
VARIANTS = {
    "as is": lambda t: t,
    "CRLF": lambda t: t.replace("\n", "\r\n"),
    "CR": lambda t: t.replace("\n", "\r"),
    "a non-ASCII comment first": lambda t: "# é, ü, 漢字\n" + t,
    "trailing blanks": lambda t: t.replace("\n", "  \n"),
}

needs_libyaml = pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML without libyaml")


def shape(node):
    """A node tree as nested tuples: kinds, values, styles and every mark's index.

    The reader places everything by a mark's character index, never by its
    line and column (libyaml ends a text without a final line break one line
    further down).
    """
    if node is None:
        return None
    marks = (node.start_mark.index, node.end_mark.index)
    if isinstance(node, yaml.ScalarNode):
        return ("scalar", node.value, node.style, marks)
    if isinstance(node, yaml.SequenceNode):
        return ("sequence", [shape(item) for item in node.value], marks)
    return ("mapping", [(shape(k), shape(v)) for k, v in node.value], marks)


def composed_by_pyyaml(text: str):
    return read_yaml._compose(text, read_yaml._Reader(text, "spec.yaml"))


def test_there_are_files_to_compare():
    assert len(YAML_FILES) >= 10


@needs_libyaml
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: p.name)
def test_libyaml_composes_the_same_tree(path, variant):
    text = VARIANTS[variant](path.read_text(encoding="utf-8"))
    assert shape(read_yaml._compose_with_libyaml(text)) == shape(composed_by_pyyaml(text))


@needs_libyaml
@pytest.mark.parametrize("text", [
    "a: &x 1\nb: *x\n",  # an anchor and an alias
    "a: !tag 1\n",
    "a: 1\n---\nb: 2\n",  # two documents
    "\ufeffa: 1\n",  # a byte-order mark
    "a: [" * 30 + "]" * 30 + "\n",  # deep nesting
    "a: 1\n b: 2\n",  # a YAML error
    "a: 1 \t\n",  # a tab: PyYAML refuses it there, libyaml would not
    "a: 1\u2028",
])
def test_what_a_spec_never_has_goes_to_pyyaml(text):
    with pytest.raises(read_yaml._Unusual):
        read_yaml._compose_with_libyaml(text)


def test_a_yaml_error_is_reported_by_pyyaml_as_before(tmp_path):
    path = tmp_path / "tab.yaml"
    path.write_text("env_vars: {} \t\nsys_vars: {}\n")
    with pytest.raises(SpecError) as caught:
        gr1split.load_spec(str(path))
    assert "found character '\\t' that cannot start any token" in caught.value.message
    assert (caught.value.where.line, caught.value.where.column) == (1, 14)


def test_without_libyaml_the_spec_is_the_same(monkeypatch):
    path = SPECS / "grid_5x5_n2.yaml"
    fast = gr1split.load_spec(str(path))
    monkeypatch.setattr(yaml, "__with_libyaml__", False)
    careful = gr1split.load_spec(str(path))
    for name in ("env_init", "sys_init", "env_safety", "sys_safety", "env_prog", "sys_prog"):
        assert [(f.text, f.where) for f in fast.section(name)] == \
               [(f.text, f.where) for f in careful.section(name)]


def scalars(node):
    if isinstance(node, yaml.ScalarNode):
        yield node
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            yield from scalars(item)
    elif isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            yield from scalars(key)
            yield from scalars(value)


@pytest.mark.parametrize("variant", ["as is", "CRLF", "a non-ASCII comment first"])
@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: p.name)
def test_verbatim_formulas_are_located_as_the_walk_locates_them(path, variant):
    text = VARIANTS[variant](path.read_text(encoding="utf-8"))
    reader = read_yaml._Reader(text, "spec.yaml")
    fast_ones = 0
    for node in scalars(composed_by_pyyaml(text)):
        start = node.start_mark.index
        raw = text[start:node.end_mark.index]
        j = 1 if node.style in ('"', "'") else raw.find("\n") + 1 if node.style else 0
        offsets = read_yaml._offsets_by_walk(node.value, raw, j)
        locate = reader.locator(node)
        for offset in range(len(node.value) + 3):  # and past the end
            walked = reader.location(start + offsets[min(offset, len(offsets) - 1)])
            assert locate(offset) == walked, (node.value, offset)
        fast_ones += raw.startswith(node.value, j) and "\n" not in node.value
    assert fast_ones > 0


def no_place(offset: int) -> Location:
    return Location("f", 1, offset + 1)


FORMULA_CHARACTERS = st.sampled_from(
    list(string.ascii_letters[:6] + string.digits[:3] + " \t_.'()!~&|^+-<>=[]/\\#$")
    + ["²", "é", "٣", "漢", "\u00a0", "TRUE", "x1", "1x", "<->", "<-->", "-->", "&&", "/\\"]
)


@settings(max_examples=400, deadline=None)
@given(st.lists(FORMULA_CHARACTERS, max_size=12).map("".join))
def test_tokens_spell_the_formula_back(text):
    try:
        tokens = tokenize(text, no_place)
    except SpecError as error:  # then it names a character the text has, where it is
        column = error.where.column
        assert 1 <= column <= len(text)
        return
    assert tokens[-1].kind == "end" and tokens[-1].offset == len(text)
    at = 0
    for token in tokens[:-1]:
        assert text[at:token.offset].isspace() or at == token.offset
        assert text.startswith(token.spelling, token.offset)
        at = token.offset + len(token.spelling)
    assert text[at:].strip() == ""


@pytest.mark.parametrize("text, kinds", [
    ("x' <-> !y", ["name", "op", "op", "op", "name", "end"]),
    ("a <--> b", ["name", "op", "name", "end"]),
    ("TRUE & x.y_2 = 10", ["keyword", "op", "name", "op", "number", "end"]),
    ("  ", ["end"]),
])
def test_tokens(text, kinds):
    assert [t.kind for t in tokenize(text, no_place)] == kinds


@pytest.mark.parametrize("text, message, column", [
    ("x = ²", "unexpected character '²'", 5),
    ("x & 2y", "a name may not start with a digit: '2y'", 5),
    ("x  $", "unexpected character '$'", 4),
    ("é3 & ٣", "unexpected character '٣'", 6),
])
def test_token_errors(text, message, column):
    with pytest.raises(SpecError) as caught:
        tokenize(text, no_place)
    assert message in caught.value.message
    assert caught.value.where.column == column


YAML_PIECES = st.sampled_from([
    "a", "b1", "x'", " ", "  ", "\n", "\r\n", ":", ": ", "- ", "-", "[", "]", "{", "}", ",",
    "#", "'", '"', "\\", "!", "&", "*", "|", ">", "?", "%", "@", "`", "\t", "é", "\u2028",
    "env_vars:", "sys_vars:", "x: 0..3", "'a & b'", '"a\\\\/b"', "...", "---", "~", "null",
])


@needs_libyaml
@settings(max_examples=3000, deadline=None)
@given(st.lists(YAML_PIECES, max_size=14).map("".join))
def test_what_both_parsers_read_they_read_the_same(text):
    """libyaml reads a few malformed texts that PyYAML refuses (a block
    scalar's header with a comment glued to it, ``|#``); what both read
    must give one tree."""
    try:
        fast = read_yaml._compose_with_libyaml(text)
        careful = composed_by_pyyaml(text)
    except (read_yaml._Unusual, SpecError):
        return
    assert shape(fast) == shape(careful)
