"""``synth --format gr1c-json|slugs-json``, read back by readers written from the formats' docs.

The two readers below use nothing of gr1split: they follow gr1c's
``doc/formats.md`` (JSON automaton, version 1) and what slugs'
``--explicitStrategy --jsonOutput`` writes (with integers as the bit fields
slugs' compiler names ``x@0.lo.hi``, ``x@1``, ...; the initial nodes first).
Each automaton they read must be the native JSON automaton: the same nodes
(state and memory), the same successors, the same initial nodes.
"""

from __future__ import annotations

import json
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests import randspec
from tests.test_convert import native_files

INITS = ("forall-exists", "all")


def canonical_native(text: str) -> tuple[dict, set]:
    """(state, memory) -> successor keys, and the initial keys, of gr1split's JSON."""
    data = json.loads(text)
    names = [*data["env_vars"], *data["sys_vars"]]
    key = {n["id"]: (tuple(n["state"][v] for v in names), n["memory"]) for n in data["nodes"]}
    graph = {key[n["id"]]: sorted(key[j] for j in n["next"]) for n in data["nodes"]}
    return graph, {key[i] for i in data["initial"]}


def read_gr1c_json(text: str) -> tuple[dict, set]:
    """gr1c's JSON automaton v1: ENV/SYS lists of {name: domain}; nodes by id."""
    data = json.loads(text)
    assert data["version"] == 1
    domains = [next(iter(v.values())) for v in data["ENV"] + data["SYS"]]
    for d in domains:
        assert d == "boolean" or (isinstance(d, list) and len(d) == 2 and d[0] <= d[1])

    def state(values):
        assert len(values) == len(domains)
        return tuple(bool(v) if d == "boolean" else v for v, d in zip(values, domains))

    key = {i: (state(n["state"]), n["mode"]) for i, n in data["nodes"].items()}
    graph = {key[i]: sorted(key[j] for j in n["trans"]) for i, n in data["nodes"].items()}
    initial = {key[i] for i, n in data["nodes"].items() if n["initial"] is True}
    return graph, initial


def read_slugs_json(text: str, initial_count: int) -> tuple[dict, set]:
    """slugs' JSON: bit variables (integers as name@0.lo.hi, name@1, ...), rank, trans.

    slugs marks no node initial; it numbers them first, so the first
    ``initial_count`` nodes are taken as the initial ones.
    """
    data = json.loads(text)
    fields = []  # (name, lo or None for a Boolean, [bit positions])
    for position, bit in enumerate(data["variables"]):
        first = re.fullmatch(r"(.+)@0\.(-?\d+)\.(-?\d+)", bit)
        other = re.fullmatch(r"(.+)@(\d+)", bit)
        if first:
            fields.append((first.group(1), int(first.group(2)), [position]))
        elif other:
            assert fields[-1][0] == other.group(1) and int(other.group(2)) == len(fields[-1][2])
            fields[-1][2].append(position)
        else:
            fields.append((bit, None, [position]))

    def state(bits):
        assert len(bits) == len(data["variables"]) and set(bits) <= {0, 1}
        return tuple(
            bool(bits[ps[0]]) if lo is None else lo + sum(bits[p] << i for i, p in enumerate(ps))
            for _, lo, ps in fields
        )

    nodes = data["nodes"]
    key = {int(i): (state(n["state"]), n["rank"]) for i, n in nodes.items()}
    graph = {key[int(i)]: sorted(key[j] for j in n["trans"]) for i, n in nodes.items()}
    return graph, {key[i] for i in range(initial_count)}


def check_peer_formats(run_cli, spec_path: str, init: str) -> bool:
    """Synthesize in the three JSON formats and compare them; False when unrealizable."""
    outputs = {}
    for fmt in ("json", "gr1c-json", "slugs-json"):
        code, out, err = run_cli("synth", "-q", "--jobs", "1", "--init", init, spec_path,
                                 "--format", fmt)
        assert code in (0, 1), err
        if code == 1:
            return False
        outputs[fmt] = out
    native, initial = canonical_native(outputs["json"])
    assert read_gr1c_json(outputs["gr1c-json"]) == (native, initial)
    assert read_slugs_json(outputs["slugs-json"], len(initial)) == (native, initial)
    return True


@pytest.mark.parametrize("path", native_files(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_native_and_corpus_specs(run_cli, path):
    realized = [check_peer_formats(run_cli, str(path), init) for init in INITS]
    assert realized[0] or not realized[1]  # all is the stricter mode


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(randspec.specs(), st.sampled_from(INITS))
def test_random_specs(run_cli, tmp_path, random_spec, init):
    path = tmp_path / "spec.yaml"
    path.write_text(random_spec.yaml())
    check_peer_formats(run_cli, str(path), init)
