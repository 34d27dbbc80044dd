"""Strategies: every synthesized automaton passes the independent verifier.

The verifier (gr1split/output/verify.py) works on the explicit automaton alone, with
the spec's formulas evaluated on explicit states; it shares no fixpoint with
the solvers. Hand-broken strategies are caught in tests/test_verify.py.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.output.verify import verify
from gr1split.output.writers import to_dot, to_json
from gr1split.solve import synthesize
from tests.conftest import CONFORMANCE, CORPUS, SPECS, conformance_rows
from tests.explicit import solve
from tests.randspec import specs

pytestmark = pytest.mark.usefixtures("eager_pool")

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
REALIZABLE = [(n, i) for n, i, v in conformance_rows() if v == "realizable"]


def synthesized_ok(spec, init, method="auto", jobs=1):
    result = synthesize(spec, method=method, init=init, jobs=jobs)
    assert result.automaton is not None
    data = json.loads(to_json(result.automaton))
    verdict = verify(spec, data, init=init)
    assert verdict.ok, verdict.problem
    return result, data


@pytest.mark.conformance
@pytest.mark.parametrize("method", ["monolithic", "auto"])
@pytest.mark.parametrize(("name", "init"), REALIZABLE, ids=[f"{n}[{i}]" for n, i in REALIZABLE])
def test_conformance_strategies_verify(name, init, method):
    synthesized_ok(gr1split.load_spec(CONFORMANCE / name), init, method)


@pytest.mark.parametrize("path", sorted(SPECS.glob("*.yaml")), ids=lambda p: p.name)
@pytest.mark.parametrize("method", ["monolithic", "decompose"])
def test_bundled_strategies_verify(path, method):
    synthesized_ok(gr1split.load_spec(path), "forall-exists", method, jobs=2)


@SETTINGS
@given(specs(), st.sampled_from(["forall-exists", "all"]))
def test_random_strategies_verify(random_spec, init):
    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    result = synthesize(spec, method="monolithic", init=init)
    assert (result.automaton is not None) == expected[init]
    if result.automaton is not None:
        verdict = verify(spec, json.loads(to_json(result.automaton)), init=init)
        assert verdict.ok, verdict.problem


@SETTINGS
# One example in three plays in the pool (each of those forks one; the pool's
# own tests are in test_schedule, the listing of edges in test_successors).
@given(specs(singleton_goals=True), st.sampled_from(["forall-exists", "all"]),
       st.sampled_from([1, 1, 2]))
def test_random_decomposed_strategies_verify(random_spec, init, jobs):
    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    result = synthesize(spec, method="decompose", init=init, jobs=jobs)
    assert (result.automaton is not None) == expected[init]
    if result.automaton is not None:
        verdict = verify(spec, json.loads(to_json(result.automaton)), init=init)
        assert verdict.ok, verdict.problem


@SETTINGS
@given(specs(transition_goals=True))
def test_random_transition_goal_strategies_verify(random_spec):
    _, expected = solve(random_spec.game)
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    result = synthesize(spec, init="forall-exists")
    assert (result.automaton is not None) == expected["forall-exists"]
    if result.automaton is not None:
        verdict = verify(spec, json.loads(to_json(result.automaton)))
        assert verdict.ok, verdict.problem


@pytest.mark.parametrize("render", [to_json, to_dot], ids=["json", "dot"])
def test_same_output_for_any_jobs_and_run(render):
    spec = gr1split.load_spec(SPECS / "grid_8x8_n4.yaml")
    texts = {render(synthesize(spec, jobs=jobs).automaton) for jobs in (1, 2, 2)}
    assert len(texts) == 1
    monolithic = {render(synthesize(spec, method="monolithic").automaton) for _ in range(2)}
    assert len(monolithic) == 1


def test_cli_synth_writes_file_and_verify_accepts(run_cli, tmp_path):
    out = tmp_path / "strategy.json"
    code, stdout, _ = run_cli("synth", "-q", str(SPECS / "grid_5x5_n2.yaml"), "-o", str(out))
    assert code == 0 and stdout == ""
    data = json.loads(out.read_text())
    assert data["format"] == "gr1split-strategy" and data["version"] == 1
    assert [n["id"] for n in data["nodes"]] == list(range(len(data["nodes"])))
    code, _, _ = run_cli("verify", str(SPECS / "grid_5x5_n2.yaml"), str(out))
    assert code == 0


@pytest.mark.parametrize(("method", "suffix", "said"), [
    ("decompose", "json", "; solve with the strategies "),
    ("decompose", "aag", "; solve with the strategies "),
    ("monolithic", "json", " s, strategy "),
    ("monolithic", "aag", " s, strategy "),
])
def test_cli_synth_times_the_strategy_where_it_is_built(run_cli, tmp_path, method, suffix,
                                                         said):
    """Decomposed games build their strategies in the solve: no strategy time of
    their own; the monolithic solver's comes after the verdict."""
    out = tmp_path / f"s.{suffix}"
    code, _, err = run_cli("synth", "--method", method, "-j", "1",
                           str(SPECS / "grid_5x5_n2.yaml"), "-o", str(out))
    assert code == 0 and said in err, err
    if method == "decompose":
        assert ", strategy " not in err and ("relations " in err) == (suffix == "aag"), err


def test_cli_synth_unrealizable_writes_nothing(run_cli, tmp_path):
    out = tmp_path / "strategy.json"
    code, stdout, stderr = run_cli(
        "synth", str(CORPUS / "chain_unreal.yaml"), "-o", str(out)
    )
    assert code == 1 and "unrealizable" in stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_dot_renders_with_graphviz(tmp_path):
    spec = gr1split.load_spec(SPECS / "grid_5x5_n2.yaml")
    dot = to_dot(synthesize(spec).automaton)
    rendered = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True)
    assert rendered.returncode == 0, rendered.stderr
    assert rendered.stdout.count("<g id=\"node") >= 175
