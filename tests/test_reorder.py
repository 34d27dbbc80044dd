"""The reordering policies: same verdicts as the explicit solver, same strategy bytes.

Variable order must change nothing but speed. The random specs are far too
small for CUDD to reorder by itself (it first sifts at about 4,000 nodes), so
the ``sifting`` fixture makes every policy that has dynamic reordering on sift
for real at every ring and after every encoded formula, and brings the
``auto`` policy's thresholds down to zero, so that ``auto`` switches on as
soon as the encoding is done.
"""

from __future__ import annotations

import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.game import bdd as bdd_module
from gr1split.game.bdd import REORDER_MODES, make_manager
from tests.conftest import ROOT, SPECS
from tests.explicit import solve
from tests.randspec import specs

pytestmark = [
    pytest.mark.usefixtures("eager_pool"),
    pytest.mark.skipif(not bdd_module.cudd_available(), reason="dd.cudd is not installed"),
]

SETTINGS = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                         HealthCheck.function_scoped_fixture]
)


@pytest.fixture
def sifting(monkeypatch):
    """Sift whenever a manager with reordering on is watched; count the siftings."""
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_NODES", 0)
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_GROWTH", 0)
    watch = bdd_module.Manager.watch
    siftings = {mode: 0 for mode in REORDER_MODES}

    def sifting_watch(self):
        watch(self)
        if self.reordering:
            self.bdd.reorder()
            siftings[self.reorder] += 1

    monkeypatch.setattr(bdd_module.Manager, "watch", sifting_watch)
    return siftings


@SETTINGS
@given(specs(), st.sampled_from(REORDER_MODES))
def test_every_policy_matches_explicit(sifting, random_spec, reorder):
    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, method="monolithic", init=init, reorder=reorder)
        assert result.realizable == expected[init], (init, reorder)


@SETTINGS
@given(specs(singleton_goals=True), st.sampled_from(REORDER_MODES), st.sampled_from([1, 2]))
def test_every_policy_matches_explicit_decomposed(sifting, random_spec, reorder, jobs):
    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, method="decompose", init=init, reorder=reorder, jobs=jobs)
        assert result.realizable == expected[init], (init, reorder, jobs)


def _cells_gridworld(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    from gridworld import gridworld, to_yaml

    path = tmp_path / "grid_cells.yaml"
    path.write_text(to_yaml(gridworld(6, 0.1, 3, 2, "cells")))
    return path


@pytest.mark.parametrize("method", ["decompose", "monolithic"])
def test_strategy_bytes_do_not_depend_on_the_policy(sifting, run_cli, tmp_path, method):
    """synth with each --reorder value writes the same bytes, siftings or not."""
    for spec in (SPECS / "grid_5x5_n2.yaml", _cells_gridworld(tmp_path)):
        written = {}
        for reorder in REORDER_MODES:
            out = tmp_path / f"{spec.stem}-{reorder}.json"
            code, _, stderr = run_cli("synth", "-q", "--method", method, "--jobs", "1",
                                      "--reorder", reorder, "-o", str(out), str(spec))
            assert code == 0, stderr
            written[reorder] = out.read_bytes()
        assert len(set(written.values())) == 1, spec.name
    assert sifting["always"] > 0 and sifting["auto"] > 0 and sifting["never"] == 0


def test_auto_waits_for_growth_past_the_encoding(monkeypatch):
    """auto: nothing while encoding below the guard; on past max(nodes, growth x encoded)."""
    manager = make_manager("cudd", reorder="auto")
    bdd = manager.bdd
    bdd.declare(*(f"v{i}" for i in range(24)))
    # x0 = x12, x1 = x13, ...: exponential in this order (2^12 nodes and more)
    kept = bdd.true
    for i in range(12):
        kept &= bdd.apply("equiv", bdd.var(f"v{i}"), bdd.var(f"v{i + 12}"))
    size = manager.node_count()
    assert size > 4000
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_NODES", 10)
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_GROWTH", 4)
    manager.watch()  # still encoding: only the encoding guard counts
    assert not manager.reordering
    manager.baseline_nodes = size // 4 + 1  # 4x that is past the size now
    manager.watch()
    assert not manager.reordering
    manager.baseline_nodes = size // 4 - 1
    manager.watch()
    assert manager.reordering and manager.bdd.configure()["reordering"]
    del kept


def test_never_and_always_ignore_the_growth():
    for reorder, on in (("never", False), ("always", True)):
        manager = make_manager("cudd", reorder=reorder)
        manager.baseline_nodes = 0
        manager.watch()
        assert manager.reordering is on


def test_auto_counts_the_rings_the_general_solver_holds_as_results(monkeypatch):
    """auto's growth is measured from each goal's start in the general solver.

    It keeps every goal's rings for the next Z iteration while it solves
    the next goal; those rings are results, not a game outgrowing its
    encoding. On the 14x14 gridworld (six goals, monolithic) they take the
    live nodes past 1.5x the encoding, which no single goal's fixpoint does.
    """
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_NODES", 0)
    monkeypatch.setattr(bdd_module, "AUTO_REORDER_GROWTH", 1.5)
    fired = []
    switch = bdd_module.Manager.set_reordering

    def recorded(self, enabled):
        fired.append(enabled)
        switch(self, enabled)

    monkeypatch.setattr(bdd_module.Manager, "set_reordering", recorded)
    spec = gr1split.load_spec(SPECS / "grid_14x14_n6.yaml")
    assert gr1split.check(spec, method="monolithic", reorder="auto", vacuity=False).realizable
    assert fired == [False]  # set once, off, when the manager was made
