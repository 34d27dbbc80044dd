"""The TuLiP adapter, against TuLiP's own omega solver and gr1split's verifier.

Realizability must agree with ``tulip.synth.is_realizable(spec, solver='omega')``
on TuLiP-style specs (Booleans, integer ranges, string enumerations; both
supported ``qinit``; random specs too); the MealyMachine that
``gr1split.tulip.synthesize`` returns, stepped with its own ``reaction`` on
every input, is written as a gr1split-strategy file and must pass
``gr1split verify``. Skipped, with the reason shown, where TuLiP is absent.
"""

from __future__ import annotations

import itertools
import json
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests import randspec

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # TuLiP's pkg_resources and cvxopt notices
    tulip = pytest.importorskip(
        "tulip", reason="TuLiP is not installed: pip install -e '.[tulip]' (make test does)"
    )
    from tulip import spec as tulip_spec
    from tulip import synth

from gr1split import tulip as adapter  # noqa: E402
from gr1split.lang.formula import Const, Name, Num, Unary  # noqa: E402
from gr1split.lang.loader import parse_spec  # noqa: E402
from gr1split.lang.spec import SECTIONS  # noqa: E402
from gr1split.lang.write_spec import write_spec  # noqa: E402

QINITS = (r"\A \E", r"\A \A")


def grspec(env_vars, sys_vars, qinit=r"\A \E", **parts):
    spec = tulip_spec.GRSpec(env_vars=env_vars, sys_vars=sys_vars, **parts)
    spec.moore, spec.plus_one, spec.qinit = False, False, qinit
    return spec


def omega_says(spec) -> bool:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return synth.is_realizable(spec.copy(), solver="omega")


# A robot on a ring of three named rooms, a counter, and a door the environment opens.
ROBOT = dict(
    env_vars={"door": "boolean"},
    sys_vars={"room": ["hall", "lab", "office"], "count": (0, 3)},
    env_init=["!door"],
    env_prog=["door"],
    sys_init=['room = "hall"', "count = 0"],
    sys_safety=[
        '(room = "hall") -> X (room = "hall" | room = "lab")',
        '(room = "lab") -> X (room = "lab" | room = "office")',
        '(room = "office") -> X (room = "office" | room = "hall")',
        '(room != "office") & X(room = "office") -> door',
        "count' = count | count' = count + 1 | count' = 0",
    ],
    sys_prog=['room = "office"', "count = 3", 'room = "hall"'],
)

CASES = [
    ("robot", ROBOT, r"\A \E"),
    ("robot, door may stay shut", {**ROBOT, "env_prog": []}, r"\A \E"),
    ("robot, all initial states", {**ROBOT, "env_init": ['!door & room = "hall"'],
                                   "sys_init": []}, r"\A \A"),
    ("robot, all initial states including the office",
     {**ROBOT, "env_init": ["!door"], "sys_init": [],
      "sys_safety": ROBOT["sys_safety"] + ['room = "office" -> door']}, r"\A \A"),
    ("negative range", dict(env_vars={"e": (-2, 1)}, sys_vars={"s": (-2, 1)},
                            sys_safety=["s' = e'", "X e = e | e' = e + 1 | e' = -2"],
                            sys_prog=["s = -2"], env_prog=["e = -2"]), r"\A \E"),
    ("the system must predict", dict(env_vars={"x": "boolean"}, sys_vars={"y": "boolean"},
                                     sys_safety=["y <-> X x"]), r"\A \E"),
]


@pytest.mark.parametrize(("parts", "qinit"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_realizability_agrees_with_omega(parts, qinit):
    spec = grspec(qinit=qinit, **parts)
    assert adapter.is_realizable(spec) == omega_says(spec)


def test_the_cases_have_both_verdicts():
    verdicts = {adapter.is_realizable(grspec(qinit=q, **p)) for _, p, q in CASES}
    assert verdicts == {True, False}


def machine_as_strategy(machine, spec) -> dict:
    """The machine stepped by ``reaction`` on every input, as a gr1split-strategy file.

    With ``\\A \\E`` the initial nodes are the reactions of ``Sinit`` to each
    input; with ``\\A \\A`` the environment picks the whole initial state, so
    they are all of ``Sinit``'s successors (``reaction`` refuses the choice).
    """
    inputs, outputs = list(spec.env_vars), list(spec.sys_vars)
    domains = {**spec.env_vars, **spec.sys_vars}

    def number(name, value):  # string values as TuLiP numbers them
        domain = domains[name]
        return domain.index(value) if isinstance(domain, list) else (
            bool(value) if domain == "boolean" else value)

    choices = [sorted(machine.inputs[n], key=str) for n in inputs]
    ids, states, successors = {}, [], []

    def node(target, label) -> int:
        state = {n: number(n, label[n]) for n in inputs + outputs}
        if target not in ids:
            ids[target] = len(states)
            states.append(state)
            successors.append(None)
        assert states[ids[target]] == state  # a node's edges in carry its state
        return ids[target]

    def react(source):
        found = []
        for values in itertools.product(*choices):
            given_inputs = dict(zip(inputs, values))
            try:
                target, out = machine.reaction(source, given_inputs)
            except ValueError:
                continue  # no transition for this input: the verifier decides if that is legal
            found.append(node(target, {**given_inputs, **out}))
        return found

    if spec.qinit == r"\A \A":
        initial = [node(t, label) for _, t, label in machine.edges(["Sinit"], data=True)]
    else:
        initial = react("Sinit")
    done = 0
    while done < len(states):
        source = next(t for t, i in ids.items() if i == done)
        successors[done] = react(source)
        done += 1
    declared = {n: "bool" if d == "boolean" else [0, len(d) - 1] if isinstance(d, list)
                else list(d) for n, d in domains.items()}
    return {
        "format": "gr1split-strategy", "version": 1,
        "env_vars": {n: declared[n] for n in inputs},
        "sys_vars": {n: declared[n] for n in outputs},
        "initial": initial,
        "nodes": [{"id": i, "state": s, "memory": 0, "next": n}
                  for i, (s, n) in enumerate(zip(states, successors))],
    }


def verified(run_cli, tmp_path, spec, machine) -> bool:
    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(write_spec(adapter.to_spec(spec), "yaml"))
    strategy_file = tmp_path / "strategy.json"
    strategy_file.write_text(json.dumps(machine_as_strategy(machine, spec)))
    init = adapter.QINIT[spec.qinit]
    code, out, err = run_cli("verify", "-q", "--init", init, str(spec_file), str(strategy_file))
    assert code in (0, 1), err
    return code == 0


@pytest.mark.parametrize(("parts", "qinit"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_machine_satisfies_the_spec(run_cli, tmp_path, parts, qinit):
    spec = grspec(qinit=qinit, **parts)
    machine = adapter.synthesize(spec)
    assert (machine is None) == (not omega_says(spec))
    if machine is not None:
        assert isinstance(machine, tulip.transys.MealyMachine)
        assert verified(run_cli, tmp_path, spec, machine)


def tulip_text(tree) -> str:
    """A gr1split formula tree in TuLiP's syntax (which has no '^')."""
    if isinstance(tree, Const):
        return "TRUE" if tree.value else "FALSE"
    if isinstance(tree, Num):
        return str(tree.value)
    if isinstance(tree, Name):
        return tree.name + ("'" if tree.primed else "")
    if isinstance(tree, Unary):
        return f"(! {tulip_text(tree.arg)})"
    left, right = tulip_text(tree.left), tulip_text(tree.right)
    if tree.op == "^":
        return f"(! ({left} <-> {right}))"
    return f"({left} {tree.op} {right})"


def random_grspec(random_spec, qinit: str):
    """A random spec as a GRSpec, its ranges stated as formulas.

    TuLiP gives omega no type invariant: there a variable may leave its
    declared range (``m0 = 3`` for ``m0`` in 0..2), where gr1c, slugs and
    gr1split keep it inside (DESIGN section 1). Stating each range in the
    owner's init and safety makes the two readings one.
    """
    spec = parse_spec(random_spec.yaml(), "yaml")
    parts = {k: [tulip_text(f.tree) for f in spec.section(k)] for k in SECTIONS}
    domains = {"env": {}, "sys": {}}
    for v in spec.variables.values():
        domains[v.owner][v.name] = "boolean" if v.is_bool else (v.lo, v.hi)
        if not v.is_bool:
            parts[f"{v.owner}_init"].append(f"({v.lo} <= {v.name}) & ({v.name} <= {v.hi})")
            parts[f"{v.owner}_safety"].append(f"({v.lo} <= {v.name}') & ({v.name}' <= {v.hi})")
    if qinit == r"\A \A":  # TuLiP reads every initial condition from env_init then
        parts["env_init"] += parts.pop("sys_init")
    return grspec(domains["env"], domains["sys"], qinit=qinit, **parts)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(randspec.specs(max_states=32), st.sampled_from(QINITS))
def test_random_specs(run_cli, tmp_path, random_spec, qinit):
    spec = random_grspec(random_spec, qinit)
    realizable = adapter.is_realizable(spec)
    assert realizable == omega_says(spec)
    if realizable:
        machine = adapter.synthesize(spec, rm_deadends=False)
        assert verified(run_cli, tmp_path, spec, machine)


@pytest.mark.parametrize(("setting", "value", "fragment"), [
    ("moore", True, "moore=True"),
    ("plus_one", True, "plus_one=True"),
    ("qinit", r"\E \A", r"qinit = '\\E \\A'"),
    ("qinit", r"\E \E", r"qinit = '\\E \\E'"),
])
def test_unsupported_settings(setting, value, fragment):
    spec = grspec(**ROBOT)
    setattr(spec, setting, value)
    for call in (adapter.is_realizable, adapter.synthesize):
        with pytest.raises(ValueError, match=fragment.replace("\\\\", "\\\\\\\\")):
            call(spec)


def test_all_init_wants_env_init_only():
    with pytest.raises(ValueError, match="sys_init must be empty"):
        adapter.is_realizable(grspec(qinit=r"\A \A", **ROBOT))


def test_formula_gr1split_cannot_read():
    spec = grspec({"x": (0, 3)}, {"y": (0, 3)}, sys_safety=["y * 2 = x"])
    with pytest.raises(ValueError, match=r"sys_safety\[0\].*operator '\*'"):
        adapter.is_realizable(spec)
