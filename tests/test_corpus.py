"""The project's own corpus (tests/corpus/): each spec's verdict in both init modes.

``tests/corpus/expected.tsv`` has one row a file: ``file``, the verdict under
``--init forall-exists`` and under ``--init all`` (``realizable`` or
``unrealizable``), and ``corner``, the comma-separated tags of the semantic
corners the file pins down (each file's header comment says why its verdict
is what it is). Every verdict is checked three ways: by gr1split's solvers
(monolithic, auto, and the decomposition on 1 and 2 jobs where it applies),
by the brute-force oracle of tests/explicit.py on the spec translated by
tests/to_explicit.py, and, for the realizable ones, by the strategy passing
the independent verifier.

A reader for a new format adds its files and rows, and its extension to
``FORMATS``; the tests pick them up.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pytest

import gr1split
from gr1split.output.verify import verify
from gr1split.output.writers import to_json
from gr1split.solve import synthesize
from tests import explicit
from tests.conftest import CORPUS
from tests.to_explicit import explicit_game

TABLE = CORPUS / "expected.tsv"
COLUMNS = ["file", "forall_exists", "all", "corner"]
INIT_MODES = {"forall-exists": "forall_exists", "all": "all"}
VERDICTS = {"realizable": True, "unrealizable": False}
# The input formats the corpus holds, by file extension.
FORMATS = {".yaml": "yaml", ".structuredslugs": "slugs", ".spc": "gr1c", ".slugsin": "slugsin"}
# Explicit states a corpus spec may have: the brute-force oracle stays quick.
MAX_STATES = 200

# Every tag the corner column may use. All of them must occur in the table.
CORNERS = {
    "init_modes_disagree": "forall-exists and --init all give different verdicts",
    "env_deadlock": "the environment has no legal input in some state (a system win)",
    "sys_deadlock": "some legal input leaves the system no legal output (a loss)",
    "transition_goal": "a primed guarantee, read on transitions (DESIGN section 7)",
    "transition_assumption": "a primed assumption, read on transitions",
    "width_edge": "an integer at the edge of its range and of its bit width",
    "negative_range": "a range with negative values",
    "overflow": "arithmetic that would overflow a naive bit width",
    "empty_sections": "sections given but empty (TRUE; empty liveness = one TRUE)",
    "repeated_goals": "the same guarantee listed twice",
    "unreachable_goal": "a guarantee the system can never reach again",
    "goal_return": "a single singleton goal that must be returned to",
    "blocking_only": "the system wins only by making the environment fail an assumption",
    "env_init_unsat": "env_init is unsatisfiable (vacuously realizable)",
    "sys_init_unsat": "sys_init is unsatisfiable, for some or every initial input",
    "mealy_copy": "y' = x': the system sees the new input (Mealy turns)",
    "sys_init_reads_env": "sys_init mentions environment variables",
    "range_enforcement": "a value just outside a declared range must not be used",
    "attractor_mix": "reaching a goal and blocking mixed input by input (DESIGN section 3)",
    "singleton": "every guarantee is a singleton: auto runs the decomposed solver",
    "gr1c_precedence": "gr1c's operator levels: & and | on one, -> left-associative, <-> loosest",
    "gr1c_layout": "gr1c's layout: comments, repeated sections, [lo,hi] ranges",
    "slugsin_integers": "slugsin integer bits x@0.lo.hi, x@1 read as one integer in lo..hi",
    "slugsin_buffers": "slugsin's $ n buffers and ? i references",
}


@dataclass(frozen=True)
class Row:
    name: str
    verdicts: dict[str, bool]  # init mode -> realizable
    corners: frozenset[str]

    @property
    def path(self) -> Path:
        return CORPUS / self.name


def read_table() -> list[Row]:
    lines = TABLE.read_text().splitlines()
    assert lines[0].split("\t") == COLUMNS, f"{TABLE}: header must be {COLUMNS}"
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        cells = line.split("\t")
        assert len(cells) == len(COLUMNS), f"{TABLE}:{number}: {len(cells)} columns"
        name, *verdicts, corners = cells
        for word in verdicts:
            assert word in VERDICTS, f"{TABLE}:{number}: verdict {word!r}"
        rows.append(Row(
            name,
            {mode: VERDICTS[word] for mode, word in zip(INIT_MODES, verdicts)},
            frozenset(c for c in corners.split(",") if c),
        ))
    return rows


ROWS = read_table()
BY_INIT = [(row, init) for row in ROWS for init in INIT_MODES]
SINGLETON = [(row, init) for row, init in BY_INIT if "singleton" in row.corners]
REALIZABLE = [(row, init) for row, init in BY_INIT if row.verdicts[init]]


def by_init_id(case) -> str:
    row, init = case
    return f"{row.name}[{init}]"


def expected_word(row: Row, init: str) -> str:
    return "realizable" if row.verdicts[init] else "unrealizable"


def word(realizable: bool) -> str:
    return "realizable" if realizable else "unrealizable"


# ------------------------------------------------------------ the table itself


def test_table_lists_every_file_and_only_files():
    files = {p.name for p in CORPUS.iterdir() if p.name != TABLE.name}
    listed = [row.name for row in ROWS]
    assert len(listed) == len(set(listed)), "a file is listed twice"
    assert set(listed) - files == set(), "listed but not in tests/corpus"
    assert files - set(listed) == set(), "in tests/corpus but not in expected.tsv"


def test_every_file_is_in_a_known_format():
    for row in ROWS:
        assert row.path.suffix in FORMATS, row.name
        assert gr1split.load_spec(row.path).format == FORMATS[row.path.suffix]


def test_every_corner_is_covered_and_every_tag_known():
    used = set().union(*(row.corners for row in ROWS))
    assert used - set(CORNERS) == set(), "unknown corner tags"
    assert set(CORNERS) - used == set(), "corners no corpus file covers"
    for row in ROWS:
        assert row.corners, f"{row.name} names no corner"


def test_both_verdicts_and_both_disagreements_occur():
    for init in INIT_MODES:
        assert {row.verdicts[init] for row in ROWS} == {True, False}, init
    pairs = {(row.verdicts["forall-exists"], row.verdicts["all"]) for row in ROWS}
    assert pairs == {(True, True), (False, False), (True, False), (False, True)}
    disagree = {row.name for row in ROWS if len(set(row.verdicts.values())) == 2}
    tagged = {row.name for row in ROWS if "init_modes_disagree" in row.corners}
    assert tagged == disagree


def test_formats_each_hold_both_verdicts():
    for suffix in FORMATS:
        verdicts = {v for row in ROWS if row.path.suffix == suffix for v in row.verdicts.values()}
        assert verdicts == {True, False}, suffix


@pytest.mark.parametrize("row", ROWS, ids=lambda row: row.name)
def test_header_says_which_corner(row):
    first = row.path.read_text().splitlines()[0]
    assert first.startswith("# Corner: "), f"{row.name} starts {first!r}"


# ------------------------------------------------------------ gr1split's verdicts


@pytest.mark.parametrize("method", ["monolithic", "auto"])
@pytest.mark.parametrize("case", BY_INIT, ids=by_init_id)
def test_verdict(case, method):
    row, init = case
    spec = gr1split.load_spec(row.path)
    result = gr1split.check(spec, method=method, init=init, jobs=1)
    assert word(result.realizable) == expected_word(row, init)


@pytest.mark.parametrize("row", ROWS, ids=lambda row: row.name)
def test_singleton_tag_is_what_auto_decomposes(row):
    result = gr1split.check(gr1split.load_spec(row.path), jobs=1)
    assert (result.method == "decompose") == ("singleton" in row.corners), result.notes


@pytest.mark.usefixtures("eager_pool")
@pytest.mark.parametrize("jobs", [1, 2])
@pytest.mark.parametrize("case", SINGLETON, ids=by_init_id)
def test_decomposed_verdict(case, jobs):
    row, init = case
    spec = gr1split.load_spec(row.path)
    result = gr1split.check(spec, method="decompose", init=init, jobs=jobs)
    assert result.method == "decompose"
    assert word(result.realizable) == expected_word(row, init)


# ------------------------------------------------------------ the independent checks


@pytest.mark.parametrize("row", ROWS, ids=lambda row: row.name)
def test_explicit_solver_confirms(row):
    game = explicit_game(gr1split.load_spec(row.path))
    assert len(explicit.states(game)) <= MAX_STATES, "too large for the corpus"
    _, verdicts = explicit.solve(game)
    for init in INIT_MODES:
        assert word(verdicts[init]) == expected_word(row, init), init


@pytest.mark.parametrize("method", ["monolithic", "auto"])
@pytest.mark.parametrize("case", BY_INIT, ids=by_init_id)
def test_strategy(case, method):
    """A realizable spec's strategy passes the verifier; an unrealizable one has none."""
    row, init = case
    spec = gr1split.load_spec(row.path)
    result = synthesize(spec, method=method, init=init, jobs=1)
    if not row.verdicts[init]:
        assert result.automaton is None
        return
    assert result.automaton is not None
    verdict = verify(spec, json.loads(to_json(result.automaton)), init=init)
    assert verdict.ok, verdict.problem


def test_a_broken_strategy_is_caught():
    # The strategy check above is not vacuous: in mealy_copy.yaml's strategy,
    # a node entered after the input x' true, with y turned false (y' no longer
    # copies x'), is rejected.
    spec = gr1split.load_spec(CORPUS / "mealy_copy.yaml")
    data = json.loads(to_json(synthesize(spec, method="monolithic").automaton))
    entered = {target for node in data["nodes"] for target in node["next"]}
    node = next(n for n in data["nodes"] if n["id"] in entered and n["state"]["x"])
    assert node["state"]["y"] is True
    node["state"]["y"] = False
    assert verify(spec, data).ok is False
