"""Fuzzing the front end through the real CLI (issue "Reliability").

Mutated and random YAML and structured slugs text (broken syntax, unknown
names, wrong types, primes in the wrong place, huge or negative ranges, empty
files, binary bytes, deep nesting, very long lines) goes to ``check`` and, for
a share of the examples, ``synth``. Whatever the input, the answer is either

* exit 2 with a first stderr line ``<path>:<line>:<column>: error: ...`` that
  names a place inside the file, and (for ``synth``) no output file; or
* a correct verdict (exit 0 or 1): the monolithic solver agrees with the one
  ``auto`` picked, the brute-force oracle of ``tests/explicit.py`` agrees on
  specs of at most 64 states, ``synth`` agrees with ``check`` and its strategy
  passes :func:`gr1split.output.verify.verify`.

Never a traceback, never exit 3.

The default run is small enough for CI; for a long run set
``GR1SPLIT_FUZZ_EXAMPLES`` (the total over the tests of this file), e.g.
``GR1SPLIT_FUZZ_EXAMPLES=3000 .venv/bin/python -m pytest tests/test_fuzz.py``.
"""

from __future__ import annotations

import ast
import json
import os
import re
import tempfile
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, assume, event, given, note, settings
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context

import gr1split
from gr1split.cli import main
from gr1split.errors import SpecError
from gr1split.lang import formula as formula_lib
from gr1split.lang import read_yaml as reader_yaml
from gr1split.output.verify import load_strategy, verify
from tests import explicit
from tests.conftest import CORPUS
from tests.test_cli import SINGLETON, UNREALIZABLE
from tests.to_explicit import explicit_game

TOTAL_EXAMPLES = int(os.environ.get("GR1SPLIT_FUZZ_EXAMPLES", "300"))
# State bits above which an example is skipped: the fuzzer is for the front end.
MAX_STATE_BITS = 16
# Specs this small are also solved by the brute-force oracle.
MAX_ORACLE_STATES = 64


def fuzz_settings(share: float):
    return settings(
        max_examples=max(10, int(TOTAL_EXAMPLES * share)),
        deadline=None,
        database=None,
        suppress_health_check=[
            HealthCheck.too_slow,
            HealthCheck.filter_too_much,
            HealthCheck.data_too_large,
            HealthCheck.large_base_example,
        ],
    )


# ------------------------------------------------------------------ seeds

YAML_SEEDS = [
    UNREALIZABLE,  # y must copy x, and the environment may keep x false
    """\
env_vars:
  x: bool
sys_vars:
  y: bool
  n: "0..3"
sys_safety:
  - "y' <-> !y"
  - "n' = n | n' = n + 1"
sys_prog: ["y"]
""",
    """\
# a request and a grant
env_vars:
  req: bool
  k: [0, 2]
sys_vars:
  grant: bool
env_init: "!req & k = 0"
sys_init: []
env_safety:
  - "k' = k | k' = k + 1 | (k = 2 & k' = 0)"
sys_safety: |
  grant' -> req
env_prog: ["k = 2"]
sys_prog:
  - "req -> grant"
  - 'grant \\/ !req'
""",
    """\
env_vars: {d: "-1..1"}
sys_vars: {c: "-2..2"}
env_init: d = 0
sys_safety: ["c' = d' | c' = d' + 1"]   # follow d
env_prog: [d = 1]
sys_prog: ["c >= 1", "c <= -1 | d != 1"]
""",
    SINGLETON,  # singleton guarantees: the decomposed solver takes it
    """\
env_vars:
  a: bool
sys_vars:
  b: bool
  c: bool
env_init: TRUE
sys_init: "!b && !c"
sys_safety:
  - "b' ^ c' -> a"
  - "(a <-> b) || c --> !c'"
env_prog: "a"
sys_prog: "a & (b' <-> !b)"
""",
    """\
env_vars: {}
sys_vars:
  m: "0..5"
sys_safety: "m' = m + 1 | m = 5 & m' = 0"
sys_prog:
  - "m = 5"
  - "m - 2 = 1"
""",
]

SLUGS_SEEDS = [
    """\
[INPUT]
x

[OUTPUT]
y

[SYS_TRANS]
y' <-> !y

[SYS_LIVENESS]
y
""",
    """\
# a counter that follows the input
[INPUT]
c:0...3

[OUTPUT]
d:0...4
ok

[ENV_INIT]
c = 0

[ENV_TRANS]
c' = c | c' = c + 1 | c = 3 & c' = 0

[SYS_TRANS]
d' = c' + 1
ok' <-> (d' > c')

[ENV_LIVENESS]
c = 3

[SYS_LIVENESS]
d = 4
""",
    """\
[INPUT]
a
b

[OUTPUT]
g

[SYS_INIT]
!g

[SYS_TRANS]
| ! a g'
& 1 | b' ! b'

[ENV_LIVENESS]
a
! a

[SYS_LIVENESS]
g
!g
""",
    """\
[INPUT]
e:-2...1

[OUTPUT]
s:-1...2

[SYS_TRANS]
s' = -e'
s' >= -1 -> s' <= 2

[SYS_LIVENESS]
s = 2 | e != -2
""",
]


def corpus_seeds(suffix: str) -> list[str]:
    """The project's own corpus (tests/corpus/, all small) in one format."""
    return [p.read_text() for p in sorted(CORPUS.glob(f"*{suffix}"))]


ALL_YAML_SEEDS = YAML_SEEDS + corpus_seeds(".yaml")
ALL_SLUGS_SEEDS = SLUGS_SEEDS + corpus_seeds(".structuredslugs")

# ------------------------------------------------------------------ material for mutations

TOKENS = [
    "'", "''", "[]", "<>", "->", "-->", "<->", "(", ")", ":", "...", "..", ".", "-", "!",
    "~", "*", "&", "&&", "|", "||", "^", "/\\", "\\/", "=", "==", "!=", "<", "<=", ">",
    ">=", "+", "#", '"', "\t", " ", "  ", "\n", "\r", "\r\n", "\\", "@", "`", "%", "$",
    ",", ";", "{", "}", "[", "]", "? ", "- ", ": ", "---", "&a ", "*a", "!!str ", "!x",
    "! ", "|\n", ">\n", "~", "null", "bool", "boolean", "yes", "on", "0..3", "0...3",
    "[0, 1]", "3..1", "x", "y", "n", "x'", "y'", "n'", "zz", "TRUE", "FALSE", "true",
    "X", "G", "F", "U", "next", "always", "0", "1", "-1", "13", "1a", "[INPUT]",
    "[OUTPUT]", "[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]", "[SYS_TRANS]",
    "[ENV_LIVENESS]", "[SYS_LIVENESS]", "[input]", "[FOO]", "env_vars:", "sys_vars:",
    "env_init:", "sys_init:", "env_safety:", "sys_safety:", "env_prog:", "sys_prog:",
    "sys_progs:", "%YAML 1.1\n", "\u2028", "\x85", "\ufeff", "\x0b", "\x0c", "\x1c",
    "\u00e9", "\u00b2", "\u0663", "\u212a", "\U0001f600", "\u200b",
]
NAMES = ["x", "y", "n", "c", "d", "e", "s", "g", "a", "b", "m", "k", "req", "grant", "zz",
         "X", "G", "next", "TRUE", "FALSE", "true", "env_vars", "_q", "x.y", "x'", "y''"]
NUMBERS = [
    str(10**40), "-" + str(10**40), "-1", "-7", "0", "2", "3", "100", str(2**20),
    str(2**31), str(2**32 - 1), str(2**32), str(2**64), "007", "-0", "1" * 5000,
    "-" + "9" * 4400, "99999999999999999999",
]
BINARY = [
    b"\x00", b"\xff", b"\xfe", b"\x01", b"\x07", b"\x1b", b"\x7f", b"\x80", b"\xc3\x28",
    b"\xe2\x82", b"\xed\xa0\x80", b"\xef\xbb\xbf", b"\xc2\x85", b"\xe2\x80\xa8",
    b"\x00" * 10, bytes(range(256)),
]
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")
_NUMBER = re.compile(r"\d+")


def _position(draw, text: str) -> int:
    return draw(st.integers(0, len(text)))


@st.composite
def delete_span(draw, text):
    i = _position(draw, text)
    j = draw(st.integers(i, min(len(text), i + 12)))
    return text[:i] + text[j:]


@st.composite
def insert_token(draw, text):
    i = _position(draw, text)
    return text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]


@st.composite
def replace_span(draw, text):
    i = _position(draw, text)
    j = draw(st.integers(i, min(len(text), i + 6)))
    return text[:i] + draw(st.sampled_from(TOKENS + NAMES)) + text[j:]


@st.composite
def insert_character(draw, text):
    i = _position(draw, text)
    return text[:i] + draw(st.characters(codec="utf-8")) + text[i:]


@st.composite
def line_edit(draw, text):
    lines = text.split("\n")
    i = draw(st.integers(0, len(lines) - 1))
    j = draw(st.integers(0, len(lines) - 1))
    kind = draw(st.sampled_from(["swap", "duplicate", "delete", "move", "indent", "dedent"]))
    if kind == "swap":
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "duplicate":
        lines.insert(j, lines[i])
    elif kind == "delete":
        del lines[i]
    elif kind == "move":
        lines.insert(j, lines.pop(i))
    elif kind == "indent":
        lines[i] = draw(st.sampled_from([" ", "  ", "\t", "    "])) + lines[i]
    else:
        lines[i] = lines[i].lstrip()
    return "\n".join(lines)


@st.composite
def replace_word(draw, text):
    words = list(_WORD.finditer(text))
    if not words:
        return text
    m = draw(st.sampled_from(words))
    return text[:m.start()] + draw(st.sampled_from(NAMES + TOKENS)) + text[m.end():]


@st.composite
def replace_number(draw, text):
    numbers = list(_NUMBER.finditer(text))
    if not numbers:
        return text
    m = draw(st.sampled_from(numbers))
    return text[:m.start()] + draw(st.sampled_from(NUMBERS)) + text[m.end():]


@st.composite
def add_prime(draw, text):
    words = list(_WORD.finditer(text))
    if not words:
        return text
    m = draw(st.sampled_from(words))
    return text[:m.end()] + draw(st.sampled_from(["'", "''", " '", "'x"])) + text[m.end():]


@st.composite
def line_endings(draw, text):
    """Windows or old Mac line breaks, or a byte order mark at the start."""
    kind = draw(st.sampled_from(["\r\n", "\r", "bom"]))
    return "\ufeff" + text if kind == "bom" else text.replace("\n", kind)


@st.composite
def truncate(draw, text):
    return text[:_position(draw, text)]


NESTING_DEPTHS = st.one_of(
    st.sampled_from([10, 60, 100, 200, 300, 500, 1000, 3000, 10000]), st.integers(1, 2000)
)


@st.composite
def deep_nesting(draw, text):
    """A word wrapped in many parentheses, negations or a long chain; or YAML nesting."""
    n = draw(NESTING_DEPTHS)
    words = list(_WORD.finditer(text))
    kind = draw(st.sampled_from(
        ["parens", "unbalanced", "not", "polish", "minus", "and", "or", "implies", "plus",
         "eq", "flow", "block"]
    ))
    if kind in ("flow", "block") or not words:
        i = _position(draw, text)
        if kind == "block":
            nested = "".join("\n" + "  " * d + "- " for d in range(min(n, 2000)))
        else:
            nested = draw(st.sampled_from(["[" * n + "]" * n, "{a: " * n + "}" * n, "[" * n]))
        return text[:i] + nested + text[i:]
    m = draw(st.sampled_from(words))
    w = m.group(0)
    new = {
        "parens": "(" * n + w + ")" * n,
        "unbalanced": "(" * n + w,
        "not": "!" * n + w,
        "polish": "! " * n + w,
        "minus": "-" * n + w,
        "and": " & ".join([w] * n),
        "or": " | ".join([w] * n),
        "implies": " -> ".join([w] * n),
        "plus": " + ".join([w] * n),
        "eq": " = ".join([w] * n),
    }[kind]
    return text[:m.start()] + new + text[m.end():]


@st.composite
def long_line(draw, text):
    i = _position(draw, text)
    filler = draw(st.sampled_from([
        "a" * 100_000, "x & " * 25_000, "#" + "z" * 100_000, " " * 100_000,
        '"' + "y" * 100_000 + '"', "9" * 100_000, "(x | " * 20_000, "é" * 100_000,
    ]))
    return text[:i] + filler + text[i:]


CHEAP_MUTATIONS = [
    delete_span, insert_token, replace_span, insert_character, line_edit, replace_word,
    replace_number, add_prime, truncate,
]
HEAVY_MUTATIONS = [line_endings, deep_nesting, long_line]
# The cheap, local mutations come more often than the heavy ones.
WEIGHTED = CHEAP_MUTATIONS * 3 + HEAVY_MUTATIONS


@st.composite
def mutated(draw, seeds):
    """A seed with one to four mutations, then possibly a few binary bytes."""
    text = draw(st.sampled_from(seeds))
    for _ in range(draw(st.sampled_from([1, 1, 1, 2, 2, 3, 4]))):
        text = draw(draw(st.sampled_from(WEIGHTED))(text))
    data = text.encode("utf-8", errors="surrogatepass")
    if draw(st.integers(0, 9)) == 0:
        i = draw(st.integers(0, len(data)))
        data = data[:i] + draw(st.sampled_from(BINARY)) + data[i:]
    return data


# ------------------------------------------------------------------ random files

def _formula_soup():
    return st.lists(st.sampled_from(TOKENS + NAMES + NUMBERS[:6]), max_size=12).map(" ".join)


_ATOMS = ["x", "y", "x'", "y'", "n = 1", "n' = n + 1", "n' != n", "TRUE", "FALSE",
          "m < 2", "m' >= n - 1"]


def _formula():
    """A random formula over x, y (bool) and n, m (ints), mostly well typed."""
    return st.recursive(
        st.sampled_from(_ATOMS),
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from(["&", "|", "^", "->", "<->", "&&", "\\/"]),
                      inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
            inner.map(lambda f: f"!{f}"),
        ),
        max_leaves=6,
    )


# The atoms each section may use (x, n: env; y, m: sys), as DESIGN section 1 allows.
_LEGAL_ATOMS = {
    "env_init": ["x", "!x", "n = 0", "n <= 1", "TRUE"],
    "sys_init": ["y", "x <-> y", "m = n - 1", "m != 2", "FALSE"],
    "env_safety": ["x' | y", "n' = n | n' = n + 1", "n' != 3 - m", "x' -> !x", "n = 3"],
    "sys_safety": ["y' <-> x'", "m' = m + 1", "m' <= n'", "y' ^ y", "m' = 0 | x"],
    "env_prog": ["x", "n = 3", "!x & n != 1", "x' <-> !x"],
    "sys_prog": ["y", "m = 2", "y & m = 0", "m + n = 4", "y' & !y"],
}
_SECTION_NAMES = {"env_init": "[ENV_INIT]", "sys_init": "[SYS_INIT]",
                  "env_safety": "[ENV_TRANS]", "sys_safety": "[SYS_TRANS]",
                  "env_prog": "[ENV_LIVENESS]", "sys_prog": "[SYS_LIVENESS]"}


def _legal_formula(section: str):
    return st.recursive(
        st.sampled_from(_LEGAL_ATOMS[section]),
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from(["&", "|", "->", "<->"]), inner)
            .map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
            inner.map(lambda f: f"!({f})"),
        ),
        max_leaves=4,
    )


@st.composite
def well_formed(draw, ext: str):
    """A valid spec over x, n (env) and y, m (sys) with random legal formulas."""
    sections = {s: draw(st.lists(_legal_formula(s), max_size=2)) for s in _LEGAL_ATOMS}
    if ext == ".yaml":
        lines = ["env_vars:", "  x: bool", '  n: "0..3"', "sys_vars:", "  y: bool",
                 "  m: [0, 2]"]
        for section, formulas in sections.items():
            lines.append(f"{section}: [" + ", ".join(json.dumps(f) for f in formulas) + "]")
    else:
        lines = ["[INPUT]", "x", "n:0...3", "[OUTPUT]", "y", "m:0...2"]
        for section, formulas in sections.items():
            lines.append(_SECTION_NAMES[section])
            lines.extend(formulas)
    return "\n".join(lines) + "\n"


_DOMAINS = ["bool", "0..3", "0..1", "-1..1", "3..1", "[0, 2]", "[1]", "7", "", "~", "int",
            '"0..2"', "0...3", "{}", "[]", str(10**40)]


@st.composite
def random_yaml(draw):
    """A YAML spec assembled from random keys, domains and formulas."""
    lines = []
    keys = draw(st.lists(st.sampled_from(
        ["env_vars", "sys_vars", "env_init", "sys_init", "env_safety", "sys_safety",
         "env_prog", "sys_prog", "env_var", "extra"]), max_size=9))
    for key in ["env_vars", "sys_vars"] + keys:
        if key.endswith("_vars"):
            lines.append(f"{key}:")
            if draw(st.booleans()):  # the variables the formulas use, as in _ATOMS
                proper = {"env_vars": ["x: bool", 'n: "0..3"'],
                          "sys_vars": ["y: bool", "m: [0, 2]"]}
                lines.extend("  " + d for d in proper[key])
                continue
            names = draw(st.lists(st.sampled_from(["x", "y", "n", "m", "on", "TRUE", "1"]),
                                  max_size=3))
            for name in names:
                lines.append(f"  {name}: {draw(st.sampled_from(_DOMAINS))}")
            continue
        formulas = draw(st.lists(st.one_of(_formula(), _formula_soup()), max_size=3))
        style = draw(st.sampled_from(["flow", "block", "plain", "literal"]))
        if style == "flow":
            lines.append(f"{key}: [" + ", ".join(json.dumps(f) for f in formulas) + "]")
        elif style == "block":
            lines.append(f"{key}:")
            lines.extend(f"  - '{f}'" for f in formulas)
        elif style == "plain":
            lines.append(f"{key}: {formulas[0] if formulas else ''}")
        else:
            lines.append(f"{key}: |")
            lines.extend(f"  {f}" for f in formulas[:1])
    return "\n".join(lines).encode("utf-8", errors="surrogatepass")


@st.composite
def random_slugs(draw):
    """A structured slugs spec assembled from random sections, declarations, formulas."""
    lines = []
    if draw(st.booleans()):  # the variables the formulas use, as in _ATOMS
        lines += ["[INPUT]", "x", "n:0...3", "[OUTPUT]", "y", "m:0...2"]
    for _ in range(draw(st.integers(0, 8))):
        lines.append(draw(st.sampled_from(
            ["[INPUT]", "[OUTPUT]", "[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]", "[SYS_TRANS]",
             "[ENV_LIVENESS]", "[SYS_LIVENESS]", "[OTHER]", "[]"])))
        for _ in range(draw(st.integers(0, 3))):
            lines.append(draw(st.one_of(
                st.sampled_from(["x", "y", "n:0...3", "m:0...1", "n:3...1", "x:0..3",
                                 "y:" + str(10**40), "bad name", "n:-1...-1", "TRUE"]),
                _formula(), _formula_soup(),
            )))
    return "\n".join(lines).encode("utf-8", errors="surrogatepass")


def random_file(ext: str):
    structured = random_yaml() if ext == ".yaml" else random_slugs()
    valid = well_formed(ext)
    return st.one_of(
        valid.map(str.encode),
        valid.flatmap(lambda text: mutated([text])),
        st.just(b""),
        st.sampled_from([b"\n", b"   \n\t\n", b"# only a comment\n", b"\xef\xbb\xbf", b"---\n",
                         b"...\n", b"[INPUT]\n", b"{}", b"[]", b"null", b"- x\n", b"x"]),
        st.binary(max_size=400),
        st.text(max_size=400).map(lambda t: t.encode("utf-8", errors="surrogatepass")),
        st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=400)
        .map(str.encode),
        st.lists(st.sampled_from(TOKENS + NAMES), max_size=60).map(
            lambda ts: "".join(ts).encode("utf-8", errors="surrogatepass")),
        structured,
        structured.flatmap(lambda data: mutated([data.decode("utf-8", errors="replace")])),
    )


# ------------------------------------------------------------------ running the CLI

def invoke(*args: str):
    result = CliRunner().invoke(main, list(args), catch_exceptions=True)
    output = result.stdout + result.stderr
    detail = f"exit {result.exit_code}; stderr: {result.stderr[:2000]!r}"
    assert "Traceback" not in output, detail
    if result.exception is not None:
        assert isinstance(result.exception, SystemExit), (
            f"{type(result.exception).__name__}: {result.exception}; {detail}"
        )
    assert result.exit_code in (0, 1, 2), detail
    return result


_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_UNKNOWN_NAME = re.compile(r"error: unknown name ('[^']*')")


def assert_input_error(result, path: str, text: str) -> None:
    """Exit 2, and the first line of stderr names a place inside the file.

    Lines are counted as an editor counts them (``\\n``, ``\\r\\n`` or ``\\r``);
    an unknown name must be found at the place named.
    """
    first = result.stderr.split("\n", 1)[0]
    match = re.match(rf"^{re.escape(path)}:(\d+):(\d+): error: \S", first)
    assert match, f"not a located error: {result.stderr[:2000]!r}"
    line, column = int(match.group(1)), int(match.group(2))
    lines = _LINE_BREAK.split(text)
    assert 1 <= line <= len(lines), f"line {line} of {len(lines)}: {first[:300]!r}"
    width = len(lines[line - 1])
    assert 1 <= column <= width + 1, f"column {column} of {width}: {first[:300]!r}"
    unknown = _UNKNOWN_NAME.search(first)
    if unknown and "\\" not in lines[line - 1]:  # a YAML escape is no longer the name
        name = ast.literal_eval(unknown.group(1))
        found = lines[line - 1][column - 1:]
        assert found.startswith(name), f"{name!r} is not at {line}:{column}: {found[:50]!r}"


def state_bits(spec) -> int:
    return sum(1 if v.is_bool else max(1, (v.hi - v.lo).bit_length())
               for v in spec.variables.values())


def oracle(spec) -> bool:
    """The brute-force verdict (init forall-exists) with the spec's formulas evaluated."""
    return explicit.realizable(explicit_game(spec))


def run_example(data: bytes, ext: str, synth: bool) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = str(Path(folder) / f"spec{ext}")
        Path(path).write_bytes(data)
        text = data.decode("utf-8", errors="replace").removeprefix("\ufeff")
        try:
            spec = gr1split.load_spec(path)
        except SpecError:
            spec = None
        except Exception:  # the CLI run below shows it as a failure
            spec = None
        if spec is not None:
            bits = state_bits(spec)
            if bits > MAX_STATE_BITS:  # too slow to solve: not what the fuzzer is for
                event("skipped: too many state bits")
                assume(False)
        result = invoke("check", "-q", "-j", "1", path)
        if currently_in_test_context():
            note(f"check: exit {result.exit_code}")
            event(f"check exit {result.exit_code}")
        if result.exit_code == 2:
            assert_input_error(result, path, text)
        else:
            assert spec is not None
            monolithic = invoke("check", "-q", "--method", "monolithic", path)
            assert monolithic.exit_code == result.exit_code, "monolithic and auto disagree"
            if 2 ** bits <= MAX_ORACLE_STATES:
                expected = 0 if oracle(spec) else 1
                assert result.exit_code == expected, "the brute-force oracle disagrees"
        if not synth:
            return
        out = Path(folder) / "out.json"
        made = invoke("synth", "-q", "-j", "1", path, "-o", str(out))
        assert made.exit_code == result.exit_code, "synth and check disagree"
        if made.exit_code != 0:
            assert not out.exists(), "a failed synth wrote its output"
            if made.exit_code == 2:
                assert_input_error(made, path, text)
            return
        data = load_strategy(str(out), spec)
        verdict = verify(spec, data)
        assert verdict.ok, verdict.problem


# ------------------------------------------------------------------ the tests

@fuzz_settings(0.3)
@given(data=mutated(ALL_YAML_SEEDS), synth=st.integers(0, 3).map(lambda k: k == 0))
def test_mutated_yaml(data, synth):
    run_example(data, ".yaml", synth)


@fuzz_settings(0.3)
@given(data=mutated(ALL_SLUGS_SEEDS), synth=st.integers(0, 3).map(lambda k: k == 0))
def test_mutated_slugs(data, synth):
    run_example(data, ".structuredslugs", synth)


@fuzz_settings(0.2)
@given(data=random_file(".yaml"), synth=st.integers(0, 3).map(lambda k: k == 0))
def test_random_yaml(data, synth):
    run_example(data, ".yaml", synth)


@fuzz_settings(0.2)
@given(data=random_file(".structuredslugs"), synth=st.integers(0, 3).map(lambda k: k == 0))
def test_random_slugs(data, synth):
    run_example(data, ".structuredslugs", synth)


# ------------------------------------------------------------------ what the fuzzer found
# Each of these once ended in a traceback or named the wrong place.

SLUGS_HEAD = "[INPUT]\nx\nn:0...3\n[OUTPUT]\ny\n[SYS_LIVENESS]\n"
YAML_HEAD = 'env_vars: {x: bool, n: "0..3"}\nsys_vars: {y: bool}\n'


def located(tmp_path, name: str, data: str | bytes, line: int, column: int, words: str):
    """Check ``data``: exit 2, the error at ``line:column``, with ``words`` in it."""
    path = tmp_path / name
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    result = invoke("check", "-q", str(path))
    assert result.exit_code == 2, result.stderr[:500]
    first = result.stderr.split("\n", 1)[0]
    assert first.startswith(f"{path}:{line}:{column}: error: "), first[:300]
    assert words in first, first[:300]
    return result.stderr


@pytest.mark.parametrize(("name", "text", "line", "column"), [
    ("s.structuredslugs", SLUGS_HEAD + "n = " + "7" * 5000, 7, 5),
    ("s.structuredslugs", "[INPUT]\nx:0..." + "7" * 5000 + "\n", 2, 3),
    ("s.yaml", YAML_HEAD + "sys_prog: n = " + "7" * 5000, 3, 15),
    ("s.yaml", 'env_vars: {x: "0..' + "7" * 5000 + '"}\nsys_vars: {}\n', 1, 15),
    ("s.yaml", "env_vars: {x: [0, " + "7" * 5000 + "]}\nsys_vars: {}\n", 1, 19),
])
def test_integers_with_thousands_of_digits(tmp_path, name, text, line, column):
    # Python refuses int() of more than 4300 digits: this was a ValueError.
    located(tmp_path, name, text, line, column, "at most 1000 digits")


def _column(text: str, line: int, formula: str) -> int:
    """Where the error about ``formula`` is: its first "(" past the limit, or its start."""
    start = text.split("\n")[line - 1].index(formula) + 1
    if formula.startswith("(" * (formula_lib.MAX_PARENTHESES + 1)):
        return start + formula_lib.MAX_PARENTHESES
    return start


@pytest.mark.parametrize("formula", [
    "(" * 5000 + "y" + ")" * 5000,
    "(" * 5000 + "y",
    "!" * 5000 + "y",
    "-" * 5000 + "n = 0",
    " & ".join(["y"] * 20000),
    " + ".join(["n"] * 20000) + " = 0",
])
def test_deep_formulas_are_refused(tmp_path, formula):
    # These were RecursionErrors in the parser, the checker or the encoder.
    for name, text, line in [("s.structuredslugs", SLUGS_HEAD + formula, 7),
                             ("s.yaml", YAML_HEAD + f'sys_prog: ["{formula}"]', 3)]:
        stderr = located(tmp_path, name, text, line, _column(text, line, formula),
                         "nested too deeply")
        assert len(stderr.split("\n")[1]) < 300  # the shown text is cut short


@pytest.mark.parametrize("formula", ["! " * 20000 + "y", "& y " * 20000 + "y"])
def test_deep_polish_formulas_are_refused(tmp_path, formula):
    # slugs' Polish notation is read with a stack, into a tree too deep for the rest
    located(tmp_path, "s.structuredslugs", SLUGS_HEAD + formula, 7, 1, "nested too deeply")


@pytest.mark.parametrize("ext", [".yaml", ".structuredslugs"])
def test_formulas_at_the_depth_limit_are_solved(tmp_path, ext):
    """A chain as deep as allowed goes through check, synth and verify."""
    limit = formula_lib.MAX_DEPTH
    guarantee = " & ".join(["y"] * (limit - 1)) + " & n != 7"  # a chain `limit` deep
    safety = "!" * (limit - 4) + "(y' <-> !y)"  # an even number of '!', `limit - 1` deep
    if ext == ".yaml":
        text = YAML_HEAD + f'sys_safety: ["{safety}"]\nsys_prog: ["{guarantee}"]\n'
    else:
        text = f"[INPUT]\nx\nn:0...3\n[OUTPUT]\ny\n[SYS_TRANS]\n{safety}\n" \
               f"[SYS_LIVENESS]\n{guarantee}\n"
    run_example(text.encode(), ext, synth=True)
    path = tmp_path / f"s{ext}"
    path.write_text(text)
    assert invoke("check", "-q", str(path)).exit_code == 0
    deeper = text.replace(guarantee, "y & " + guarantee)
    path.write_text(deeper)
    assert invoke("check", "-q", str(path)).exit_code == 2


@pytest.mark.parametrize(("nested", "column"), [
    ("[" * 5000 + "]" * 5000, 11 + reader_yaml.MAX_NESTING - 1),  # the 21st node on the path
    ("{a: " * 5000 + "}" * 5000, 11 + 4 * (reader_yaml.MAX_NESTING - 2) + 1),  # its key
])
def test_deep_yaml_is_refused(tmp_path, nested, column):
    # PyYAML's composer recursed into a RecursionError.
    located(tmp_path, "s.yaml", YAML_HEAD + "sys_prog: " + nested, 3, column,
            "YAML nested too deeply")


def test_unicode_digits_are_not_digits(tmp_path):
    # "²".isdigit() is true but int() refuses it: this was a ValueError.
    located(tmp_path, "s.yaml", YAML_HEAD + 'sys_prog: "n = \u00b2"', 3, 16,
            "unexpected character")
    located(tmp_path, "s.structuredslugs", "[INPUT]\nn:0...\u0663\n", 2, 3, "three dots")


@pytest.mark.parametrize(("data", "line", "column", "words"), [
    (b"env_vars: {}\r\nsys_vars: {}\r\nsys_prog: \"\xff\"", 3, 12, "not UTF-8"),
    (b"env_vars: {}\rsys_vars: {}\rsys_prog: \"\x00\"", 3, 12, "NUL"),
    (b"env_vars: {}\n\x00 \xff", 2, 1, "NUL"),  # the first of the two problems
    (b"\xef\xbb\xbfenv_vars: {}\n\xc3\x28", 2, 1, "not UTF-8"),
])
def test_encoding_errors_count_lines_as_editors_do(tmp_path, data, line, column, words):
    located(tmp_path, "s.yaml", data, line, column, words)


@pytest.mark.parametrize("separator", ["\u2028", "\u2029", "\x85"])
def test_yaml_places_ignore_unicode_line_separators(tmp_path, separator):
    # PyYAML breaks lines there, editors do not: places now come from the text itself.
    text = YAML_HEAD + f'sys_safety: "y{separator} & y"\nsys_prog: ["y & zz"]\n'
    located(tmp_path, "s.yaml", text, 4, 17, "unknown name 'zz'")


@pytest.mark.parametrize("separator", ["\x0c", "\x1c", "\u2028"])
def test_slugs_places_ignore_unicode_line_separators(tmp_path, separator):
    # str.splitlines() broke lines there, so every later line number was off.
    text = f"[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\ny'{separator}& x\n[SYS_LIVENESS]\nzz\n"
    located(tmp_path, "s.structuredslugs", text, 8, 1, "unknown name 'zz'")


def test_huge_ranges_and_literals(tmp_path):
    big = 10**40
    located(tmp_path, "s.yaml", f'env_vars: {{x: "0..{big}"}}\nsys_vars: {{}}\n', 1, 12,
            f"range 0..{big} of 'x' is too large: at most 2**32 values")
    located(tmp_path, "s.structuredslugs", f"[INPUT]\nx:-{big}...0\n", 2, 1, "too large")
    # a huge literal is legal: the comparison is false (and warned about)
    path = tmp_path / "ok.yaml"
    path.write_text(YAML_HEAD + f'sys_prog: ["n != {big} & n < {big} + 1"]\n')
    assert invoke("check", "-q", str(path)).exit_code == 0
    path.write_text(YAML_HEAD + f'sys_prog: ["n = {big}"]\n')
    assert invoke("check", "-q", str(path)).exit_code == 1


def test_empty_and_blank_files(tmp_path):
    for name in ("s.yaml", "s.structuredslugs"):
        for data in (b"", b"\n\n", b"   \r\n", b"\xef\xbb\xbf", b"# a comment\n"):
            located(tmp_path, name, data, 1, 1, "empty spec")


@pytest.mark.parametrize(
    ("seed", "ext"),
    [(s, ".yaml") for s in ALL_YAML_SEEDS] + [(s, ".structuredslugs") for s in ALL_SLUGS_SEEDS],
)
def test_seeds_are_valid(seed, ext):
    run_example(seed.encode(), ext, synth=True)
