"""Every command frees its BDD manager by reference counting, never in a cycle collection.

Python's cycle collector frees the objects of a reference cycle in any
order. A dd.cudd manager freed before BDDs that refer to it makes dd raise
``AssertionError: Still N nodes referenced upon shutdown`` wherever that
collection happens to run (once, in joblib's collect before it forks a
pool, failing an unrelated test). So no command may leave a manager in
cyclic garbage: each test below runs commands with the collector off, then
collects with ``gc.DEBUG_SAVEALL`` and looks for managers among what it
found unreachable.
"""

from __future__ import annotations

import pytest

from gr1split.game.bdd import cudd_available
from tests.conftest import SPECS, managers_left_in_cycles

pytestmark = pytest.mark.skipif(not cudd_available(), reason="dd.cudd is not available")

SPEC = str(SPECS / "grid_5x5_n2.yaml")


@pytest.mark.parametrize("args", [
    ["check", "-q", SPEC],
    ["check", "-q", "--method", "monolithic", SPEC],
    ["synth", "-q", SPEC, "-o", "{tmp}/s.json"],
    ["synth", "-q", "--format", "bdd", SPEC, "-o", "{tmp}/s.bdd.json"],
    ["synth", "-q", SPEC, "-o", "{tmp}/s.aag"],
    ["synth", "-q", "--method", "monolithic", SPEC, "-o", "{tmp}/m.aig"],
], ids=["check", "check-monolithic", "synth-json", "synth-bdd", "synth-aag", "synth-aig"])
def test_a_command_leaves_no_manager_in_a_cycle(run_cli, tmp_path, args):
    args = [a.format(tmp=tmp_path) for a in args]
    codes = []
    assert managers_left_in_cycles(lambda: codes.append(run_cli(*args)[0])) == []
    assert codes == [0]


@pytest.mark.parametrize("name", ["s.bdd.json", "s.aag"])
def test_verify_leaves_no_manager_in_a_cycle(run_cli, tmp_path, name):
    target = str(tmp_path / name)
    assert run_cli("synth", "-q", SPEC, "-o", target,
                   *(["--format", "bdd"] if name.endswith(".json") else []))[0] == 0
    codes = []
    assert managers_left_in_cycles(lambda: codes.append(run_cli("verify", SPEC, target)[0])) == []
    assert codes == [0]


def test_the_probe_finds_a_manager_held_by_a_cycle():
    """The check itself can fail: a manager in a cycle of its own is found."""
    from gr1split.game.bdd import make_manager

    def leave_a_cycle():
        holder: dict = {"manager": make_manager("cudd").bdd}
        holder["self"] = holder

    assert managers_left_in_cycles(leave_a_cycle) == ["dd.cudd"]
