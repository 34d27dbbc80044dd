"""``gr1split core``: every core is unrealizable and every subset one smaller realizable.

The verdicts that judge a core come from the explicit solver
(tests/explicit.py, sharing no code with gr1split) on random specs, and on
the conformance suite's unrealizable specs from the monolithic solver on each
sub-spec encoded afresh (not the sub-games the search itself builds).
"""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split import core as core_module
from gr1split.core import find_core
from tests.conftest import CONFORMANCE, conformance_rows
from tests.explicit import realizable
from tests.randspec import Const, build, specs

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
GUARANTEES = ("sys_init", "sys_safety", "sys_prog")


def explicit_without(random_spec, dropped) -> object:
    """The explicit game of the random spec with the ``dropped`` guarantees TRUE."""
    trees = {name: [Const(True) if (name, i) in dropped else t for i, t in enumerate(formulas)]
             for name, formulas in random_spec.trees.items()}
    game = random_spec.game
    return build(game.env_vars, game.sys_vars, trees).game


def assert_minimal_core(random_spec, result, init: str) -> None:
    elements = [(name, i) for name in GUARANTEES for i in range(len(random_spec.trees[name]))]
    core = set(result.core)
    assert result.core == [e for e in elements if e in core]  # spec order, no repeats
    outside = {e for e in elements if e not in core}
    assert not realizable(explicit_without(random_spec, outside), init)
    for element in result.core:
        assert realizable(explicit_without(random_spec, outside | {element}), init), element
    # Deletion alone found it: the minimality check took no further drop.
    assert result.checks <= 1 + len(elements) + len(result.core)


def several_guarantees(random_spec) -> bool:
    return sum(len(random_spec.trees[name]) for name in GUARANTEES) >= 3


@SETTINGS
@given(specs(max_safety=3), st.sampled_from(["forall-exists", "all"]))
def test_random_cores_are_minimal(random_spec, init):
    assume(several_guarantees(random_spec))
    assume(not realizable(random_spec.game, init))
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    assert_minimal_core(random_spec, find_core(spec, init=init, jobs=1), init)


@SETTINGS
@given(specs(singleton_goals=True, max_safety=3), st.sampled_from(["forall-exists", "all"]))
def test_random_cores_of_singleton_goals(random_spec, init):
    # The sub-games decompose wherever the kept goals are singletons.
    assume(not realizable(random_spec.game, init))
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    assert_minimal_core(random_spec, find_core(spec, init=init, method="auto", jobs=1), init)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(transition_goals=True, max_safety=3))
def test_random_cores_of_transition_goals(random_spec):
    assume(several_guarantees(random_spec))
    assume(not realizable(random_spec.game, "forall-exists"))
    spec = gr1split.parse_spec(random_spec.structured_slugs(), "slugs", "random.structuredslugs")
    assert_minimal_core(random_spec, find_core(spec, jobs=1), "forall-exists")


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(max_safety=3))
def test_the_pool_gives_the_same_core(random_spec):
    assume(several_guarantees(random_spec))
    assume(not realizable(random_spec.game, "forall-exists"))
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    alone = find_core(spec, jobs=1)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(core_module, "POOL_WORTH_SECONDS", 0.0)
        pooled = find_core(spec, jobs=2)
    assert pooled.width == 2
    assert pooled.core == alone.core


def test_a_realizable_spec_has_no_core():
    spec = gr1split.load_spec("specs/grid_5x5_n2.yaml")
    assert find_core(spec).core is None


CLI_SPEC = """\
env_vars: {e: bool}
sys_vars: {s: bool, t: "0..3"}
sys_init: "t = 0"
sys_safety:
  - "s' -> e'"
  - "t' >= t"
sys_prog: ["s", "t = 2", "t = 0"]
"""


def test_cli_prints_the_core(tmp_path, run_cli):
    path = tmp_path / "spec.yaml"
    path.write_text(CLI_SPEC)
    status, out, err = run_cli("core", str(path))
    assert status == 0
    # t never decreases, yet must be 2 and 0 infinitely often (s' -> e' is
    # dropped first: the rest stays unrealizable).
    assert out.splitlines() == [f"{path}:6: sys_safety[1]: t' >= t",
                                f"{path}:7: sys_prog[1]: t = 2", f"{path}:7: sys_prog[2]: t = 0"]
    assert "core of 3 of 6 guarantees" in err
    # Without t' >= t the other core: the environment keeps e false, so s
    # never holds.
    path.write_text(CLI_SPEC.replace("  - \"t' >= t\"\n", ""))
    status, out, _ = run_cli("core", "--json", str(path))
    assert status == 0
    assert json.loads(out) == {"core": [
        {"section": "sys_safety", "index": 0, "line": 5, "formula": "s' -> e'"},
        {"section": "sys_prog", "index": 0, "line": 6, "formula": "s"},
    ]}


def test_cli_exit_status_on_realizable_and_bad_input(tmp_path, run_cli):
    status, out, err = run_cli("core", "specs/grid_5x5_n2.yaml")
    assert status == 1 and out == "" and "realizable, so it has no unrealizable core" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("env_vars: {e: bool}\nsys_vars: {s: bool}\nsys_prog: ['q']\n")
    status, out, err = run_cli("core", str(bad))
    assert status == 2 and out == "" and f"{bad}:3:" in err


UNREALIZABLE = ([r for r in conformance_rows() if r[2] == "unrealizable"]
                if CONFORMANCE.is_dir() else [])


@pytest.mark.conformance
@pytest.mark.parametrize(("name", "init", "verdict"), UNREALIZABLE,
                         ids=[f"{r[0]}[{r[1]}]" for r in UNREALIZABLE])
def test_conformance_unrealizable_specs_have_a_core(name, init, verdict):
    spec = gr1split.load_spec(CONFORMANCE / name)
    result = find_core(spec, init=init, jobs=1)
    assert result.core
    outside = set(spec.guarantees()) - set(result.core)

    def fresh(dropped) -> bool:
        return gr1split.check(spec.without(dropped), init=init, method="monolithic",
                              vacuity=False).realizable

    assert not fresh(outside)
    for element in result.core:
        assert fresh(outside | {element}), element


@pytest.mark.serial
def test_the_dask_cluster_gives_the_same_core(tmp_path, run_cli):
    # Each remote worker parses and encodes the spec from its text, once.
    distributed = pytest.importorskip("distributed")
    path = tmp_path / "spec.yaml"
    path.write_text(CLI_SPEC)
    local = run_cli("core", "--json", str(path))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        remote = run_cli("core", "--json", "--scheduler", cluster.scheduler_address, str(path))
    assert remote[:2] == local[:2]
    assert "batches of up to 2" in remote[2]
