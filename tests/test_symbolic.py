"""Symbolic strategies, AIGER controllers and the symbolic verifier.

Every symbolic strategy and circuit is checked against the explicit automaton
of the same spec, step by step on random environment runs: the relation read
back with dd (``bdd.load``, as README.md shows) and the circuit simulated by
py-aiger (an independent reader and simulator of AIGER), never by
gr1split's own reader. The symbolic verifier must accept them, and on
hand-broken strategies it must agree with the explicit verifier
(gr1split/output/verify.py) run on the broken strategy's automaton.
"""

from __future__ import annotations

import io
import json
import random
import re
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.errors import SpecError
from gr1split.game.strategy import least_output
from gr1split.output import controller_file, symbolic_verify
from gr1split.output.aiger_format import (
    AigerError,
    AndInverterGraph,
    _binary_ands,
    _write_binary_ands,
    read_aiger,
    write_aiger,
)
from gr1split.output.automaton import Automaton
from gr1split.output.controller_file import load_controller
from gr1split.output.symbolic import write_symbolic
from gr1split.output.symbolic_verify import _without_copies, verify_symbolic
from gr1split.output.verify import verify
from gr1split.output.writers import to_json
from gr1split.solve import synthesize, synthesize_symbolic
from tests.conftest import CONFORMANCE, SPECS, conformance_rows
from tests.randspec import specs

aiger = pytest.importorskip("aiger", reason="py-aiger (the test extra) is not installed")

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[
    HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
REALIZABLE = ([(n, i) for n, i, v in conformance_rows() if v == "realizable"]
              if CONFORMANCE.is_dir() else [])
needs_conformance = pytest.mark.conformance


# ------------------------------------------------------------ reading back


def values_of(spec, assignment: dict, primed: str = "") -> tuple:
    """The value tuple (env then sys variables) of a bit assignment, from the header's rule."""
    out = []
    for name, v in spec.variables.items():
        bits = [name] if v.is_bool else [f"{name}@{i}" for i in range((v.hi - v.lo).bit_length())]
        number = sum(1 << i for i, b in enumerate(bits) if assignment[b + primed])
        out.append(bool(number) if v.is_bool else v.lo + number)
    return tuple(out)


def bits_of(spec, values: tuple, primed: str = "", only=None) -> dict:
    out = {}
    for (name, v), value in zip(spec.variables.items(), values):
        if only is not None and name not in only:
            continue
        if v.is_bool:
            out[name + primed] = bool(value)
        else:
            for i in range((v.hi - v.lo).bit_length()):
                out[f"{name}@{i}{primed}"] = bool((value - v.lo) >> i & 1)
    return out


class LoadedStrategy:
    """A symbolic strategy file read back with dd's own loader, stepped as README.md does.

    With ``public_loader`` the file goes through ``bdd.load``, exactly as
    README.md shows. Otherwise through the same parser (``dd._copy._load_json``)
    with its node table in memory: ``bdd.load`` keeps that table in a shelve
    file, and takes 6.6 s instead of 1.8 s on the 28k nodes of fastslow_ICRA.
    """

    def __init__(self, path, spec, tmp_path, monkeypatch, public_loader: bool = False):
        import dd._copy
        import dd.autoref

        self.spec = spec
        self.header = json.loads(path.read_text())["gr1split"]
        self.bdd = dd.autoref.BDD()
        if public_loader:
            monkeypatch.chdir(tmp_path)  # bdd.load keeps its shelve in the working folder
            self.roots = self.bdd.load(str(path))
        else:
            with path.open() as stream:
                self.roots = dd._copy._load_json(stream, self.bdd, False, {})
        self.memory_bits = self.header["memory"]["bits"]

    def memory(self, assignment: dict, primed: str = "") -> int:
        return sum(1 << i for i, b in enumerate(self.memory_bits) if assignment[b + primed])

    def memory_bits_of(self, value: int) -> dict:
        return {b: bool(value >> i & 1) for i, b in enumerate(self.memory_bits)}

    def initial(self, state: tuple) -> list[int]:
        u = self.bdd.let(bits_of(self.spec, state), self.roots["initial"])
        return [self.memory(a) for a in self.bdd.pick_iter(u, care_vars=self.memory_bits)]

    def initial_outputs(self, inputs: tuple) -> list[tuple]:
        env_bits = bits_of(self.spec, inputs + (0,) * 99, only=self.spec.env_vars)
        u = self.bdd.exist(self.memory_bits, self.bdd.let(env_bits, self.roots["initial"]))
        sys_bits = [b for v in self.header["sys_vars"].values() for b in v["bits"]]
        return [values_of(self.spec, {**env_bits, **a})
                for a in self.bdd.pick_iter(u, care_vars=sys_bits)]

    def step(self, state: tuple, memory: int, inputs: tuple) -> tuple[tuple, int]:
        """The answer and the next memory at (state, memory) on the next inputs."""
        env = set(self.spec.env_vars)
        fixed = {**bits_of(self.spec, state), **self.memory_bits_of(memory),
                 **bits_of(self.spec, inputs + (0,) * 99, "'", only=env)}
        answer = self.bdd.let(fixed, self.roots["strategy"])
        picks = list(self.bdd.pick_iter(answer))
        assert len(picks) == 1, "the output must be determined"
        after = {**fixed, **picks[0]}
        update = self.bdd.let(after, self.roots["memory_update"])
        memories = list(self.bdd.pick_iter(update,
                                            care_vars=[b + "'" for b in self.memory_bits]))
        assert len(memories) == 1, "the memory update must be determined"
        return values_of(self.spec, after, "'"), self.memory(memories[0], "'")


def random_runs(automaton: Automaton, rng: random.Random, runs: int = 4, steps: int = 12):
    """Random walks of the automaton: lists of node ids from an initial node."""
    for _ in range(runs):
        if not automaton.initial:
            return
        node = rng.choice(automaton.initial)
        walk = [node]
        for _ in range(steps):
            if not automaton.next[node]:
                break
            node = rng.choice(automaton.next[node])
            walk.append(node)
        yield walk


def check_symbolic_file_matches(spec, init, automaton, path, tmp_path, monkeypatch, rng,
                                public_loader=False):
    loaded = LoadedStrategy(path, spec, tmp_path, monkeypatch, public_loader)
    n_env = len(spec.env_vars)
    for walk in random_runs(automaton, rng):
        first = walk[0]
        state, memory = automaton.states[first], automaton.memory[first]
        assert loaded.initial(state) == [memory]
        if init == "forall-exists":
            assert loaded.initial_outputs(state[:n_env]) == [state]
        for node in walk[1:]:
            expected = automaton.states[node]
            state, memory = loaded.step(state, memory, expected[:n_env])
            assert (state, memory) == (expected, automaton.memory[node])
    loaded.roots.clear()


def check_circuit_matches(spec, init, automaton, text: bytes, rng, runs: int = 4):
    circuit = aiger.parse(text)
    env_names = set(spec.env_vars)
    n_env = len(spec.env_vars)
    initial_by_state = {automaton.states[u]: u for u in automaton.initial}
    for walk in random_runs(automaton, rng, runs):
        simulator = circuit.simulator()
        next(simulator)
        inputs = automaton.states[walk[0]][:n_env]
        outputs, _ = simulator.send(bits_of(spec, inputs + (0,) * 99, only=env_names))
        state = values_of(spec, {**outputs, **bits_of(spec, inputs + (0,) * 99, only=env_names)})
        # The circuit picks its first output: the automaton's initial node for the input
        # (forall-exists), or one of the initial nodes (all).
        assert state in initial_by_state
        node = initial_by_state[state]
        if init == "forall-exists":
            assert node == walk[0]
        for _ in walk[1:]:
            if not automaton.next[node]:
                break
            node = rng.choice(automaton.next[node])
            inputs = automaton.states[node][:n_env]
            outputs, _ = simulator.send(bits_of(spec, inputs + (0,) * 99, only=env_names))
            state = values_of(spec, {**outputs,
                                     **bits_of(spec, inputs + (0,) * 99, only=env_names)})
            assert state == automaton.states[node]


def searched(path, spec, init: str = "forall-exists"):
    """The file's verdict with the search by memory value on, whatever the size (in-process).

    Large strategies (``symbolic_verify.BY_VALUE_NODES``) are searched and
    checked value by value in workers; here every one is, in this process.
    It must give the rings' verdict and count, deciding alone or stepping aside.
    """
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
        patch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
        return verify_symbolic(load_controller(str(path), spec), init,
                               fan_out=symbolic_verify._here)


def symbolic_matches_explicit(spec, init, tmp_path, monkeypatch, method="auto", seed=0,
                              public_loader=False):
    """Both forms of the symbolic strategy against the automaton; both verify."""
    rng = random.Random(seed)
    explicit = synthesize(spec, method=method, init=init, jobs=1)
    symbolic = synthesize_symbolic(spec, circuit=True, method=method, init=init, jobs=1)
    assert (explicit.automaton is None) == (symbolic.strategy is None)
    if explicit.automaton is None:
        return
    automaton = explicit.automaton
    path = tmp_path / "s.json"
    with path.open("w") as stream:
        write_symbolic(symbolic.strategy, stream)
    check_symbolic_file_matches(spec, init, automaton, path, tmp_path, monkeypatch, rng,
                                public_loader)
    verdict = verify_symbolic(load_controller(str(path), spec), init)
    assert verdict.ok, (verdict.problem, verdict.run)
    assert verdict.reachable == len(automaton.states)
    # The memory certificate proves every strategy of ours that has a memory
    # (and a reachable state): it is what makes the check fast, not skipped.
    has_memory = symbolic.strategy.memory_values >= 2 and verdict.reachable > 0
    assert verdict.by_memory == has_memory
    # It steps aside, for one, on an entry no run reaches (a goal that only
    # unreachable states arrive at).
    assert searched(path, spec, init) == verdict
    for binary in (False, True):
        buffer = io.BytesIO()
        write_aiger(symbolic.circuit, buffer, binary)
        # The same graph in both forms: the binary one gets the four walks,
        # the ASCII one a walk of its own (py-aiger's simulation is slow).
        check_circuit_matches(spec, init, automaton, buffer.getvalue(), rng, 4 if binary else 1)
    # Both forms hold the same circuit (py-aiger just simulated each); the
    # symbolic check reads the binary one here, .aag files in the tests below.
    circuit_path = tmp_path / "c.aig"
    circuit_path.write_bytes(buffer.getvalue())
    verdict = verify_symbolic(load_controller(str(circuit_path), spec), init)
    assert verdict.ok, (verdict.problem, verdict.run)
    assert verdict.by_memory == has_memory
    if init == "forall-exists":
        assert verdict.reachable == len(automaton.states)


@needs_conformance
@pytest.mark.parametrize(("name", "init"), REALIZABLE, ids=[f"{n}[{i}]" for n, i in REALIZABLE])
def test_conformance_symbolic_strategies(name, init, tmp_path, monkeypatch):
    symbolic_matches_explicit(gr1split.load_spec(CONFORMANCE / name), init, tmp_path,
                              monkeypatch)


@pytest.mark.parametrize("method", ["monolithic", "decompose"])
def test_bundled_symbolic_strategy(method, tmp_path, monkeypatch):
    symbolic_matches_explicit(gr1split.load_spec(SPECS / "grid_5x5_n2.yaml"), "forall-exists",
                              tmp_path, monkeypatch, method, public_loader=True)


@pytest.mark.parametrize("init", ["forall-exists", "all"])
def test_the_circuit_built_on_dd_autoref_matches(init):
    """The circuit builder reads BDD edges by their integer ids, which each backend
    writes its own way (dd.autoref's are signed)."""
    spec = gr1split.load_spec(SPECS / "grid_5x5_n2.yaml")
    automaton = synthesize(spec, init=init, jobs=1).automaton
    symbolic = synthesize_symbolic(spec, circuit=True, init=init, jobs=1, bdd="autoref")
    assert symbolic.strategy.game.manager.backend == "autoref"
    buffer = io.BytesIO()
    write_aiger(symbolic.circuit, buffer, True)
    check_circuit_matches(spec, init, automaton, buffer.getvalue(), random.Random(0))


@SETTINGS
@given(specs(), st.sampled_from(["forall-exists", "all"]), st.integers(0, 9))
def test_random_symbolic_strategies(tmp_path_factory, random_spec, init, seed):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    with pytest.MonkeyPatch.context() as patch:
        symbolic_matches_explicit(spec, init, tmp_path_factory.mktemp("r"), patch, "monolithic",
                                  seed)


@SETTINGS
@given(specs(singleton_goals=True), st.sampled_from(["forall-exists", "all"]))
def test_random_decomposed_symbolic_strategies(tmp_path_factory, random_spec, init):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    with pytest.MonkeyPatch.context() as patch:
        symbolic_matches_explicit(spec, init, tmp_path_factory.mktemp("r"), patch, "decompose")


# ------------------------------------------------------------ broken strategies


def broken(strategy, how: str, bit: int):
    """The strategy with one output bit flipped, or its memory update dropped or frozen,
    or ("lazy") replaced by the least safe answer, ignoring the goals."""
    game = strategy.game
    bdd = game.bdd
    if how == "lazy":
        strategy.strategy = least_output(game, game.env_trans & game.sys_trans,
                                         game.sys_next_msb_first)
        how = "freeze"
    if how == "flip":
        name = game.sys_next[bit % len(game.sys_next)]
        strategy.strategy = bdd.let({name: ~bdd.var(name)}, strategy.strategy)
        strategy.memory_update = bdd.let({name: ~bdd.var(name)}, strategy.memory_update)
    elif how == "drop":
        strategy.memory_update = bdd.false
    else:  # freeze: the memory never moves on
        same = bdd.true
        for b in strategy.memory_bits:
            same &= bdd.apply("equiv", bdd.var(b), bdd.var(b + "'"))
        strategy.memory_update = strategy.strategy & same
    return strategy


def explicit_automaton(strategy) -> Automaton:
    """The automaton of a (possibly broken) symbolic strategy, by brute force."""
    game = strategy.game
    bdd = game.bdd
    spec = game.spec
    auto = Automaton({n: v.domain for n, v in spec.env_vars.items()},
                     {n: v.domain for n, v in spec.sys_vars.items()})
    index: dict = {}
    memory_of = lambda a, p="": sum(1 << i for i, b in enumerate(strategy.memory_bits)  # noqa: E731
                                    if a[b + p])

    def node(state, memory):
        if (state, memory) not in index:
            index[(state, memory)] = len(auto.states)
            auto.states.append(state)
            auto.memory.append(memory)
            auto.next.append([])
        return index[(state, memory)]

    care = game.state_bits + strategy.memory_bits
    for a in bdd.pick_iter(strategy.initial & game.env_init, care_vars=care):
        auto.initial.append(node(values_of(spec, a), memory_of(a)))
    moves = strategy.strategy & strategy.memory_update & game.env_trans
    done = 0
    while done < len(auto.states):
        here = {**bits_of(spec, auto.states[done]),
                **{b: bool(auto.memory[done] >> i & 1)
                   for i, b in enumerate(strategy.memory_bits)}}
        after = bdd.let(here, moves)
        care = game.env_next + game.sys_next + [b + "'" for b in strategy.memory_bits]
        auto.next[done] = [node(values_of(spec, a, "'"), memory_of(a, "'"))
                           for a in bdd.pick_iter(after, care_vars=care)]
        done += 1
    return auto


@settings(SETTINGS, max_examples=150)
@given(specs(), st.sampled_from(["flip", "drop", "freeze", "lazy"]), st.integers(0, 5))
def test_broken_strategies_agree_with_the_explicit_verifier(tmp_path_factory, random_spec, how,
                                                            bit):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    result = synthesize_symbolic(spec, method="monolithic", jobs=1)
    if result.strategy is None:
        event("unrealizable")
        return
    strategy = broken(result.strategy, how, bit)
    path = tmp_path_factory.mktemp("b") / "broken.json"
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    symbolic = verify_symbolic(load_controller(str(path), spec))
    assert searched(path, spec) == symbolic
    try:
        explicit = verify(spec, json.loads(to_json(explicit_automaton(strategy))))
    except SpecError as exc:  # an output outside its domain: the file cannot even hold it
        assert "is not" in str(exc), exc
        # Symbolically the answer is outside the domains: a broken edge
        # (safety), or, when the state has no answer inside them, a legal
        # input left unanswered (inputs). Either way it is rejected.
        assert not symbolic.ok and symbolic.failed in ("safety", "inputs"), symbolic
        return
    assert symbolic.ok == explicit.ok, (symbolic.problem, explicit.problem)
    event(f"{how}: {'still correct' if symbolic.ok else 'caught by ' + symbolic.failed}")
    if not symbolic.ok:
        assert symbolic.run


GRID = SPECS / "grid_5x5_n2.yaml"

THREE_GOALS = """\
env_vars: {x: bool}
sys_vars: {y: [0, 2]}
env_prog: [x, "!x"]
sys_prog: ["y = 0 & x", "y = 1 & x", "y = 2 & !x"]
"""


@pytest.mark.parametrize("method", ["monolithic", "decompose"])
def test_a_memory_that_means_something_else_is_judged_without_the_certificate(method,
                                                                             tmp_path):
    spec = gr1split.parse_spec(THREE_GOALS, "yaml", "three.yaml")
    strategy = synthesize_symbolic(spec, method=method, jobs=1).strategy
    assert strategy.memory_bits == ["@memory@0", "@memory@1"]
    path = tmp_path / "s.json"
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    assert verify_symbolic(load_controller(str(path), spec)).by_memory
    # Swapping the two memory bits renumbers the values 1 <-> 2: the strategy
    # is as correct, but its memory now steps 0 -> 2 -> 1 -> 0, which the
    # certificate does not accept. The full check must still prove it.
    bdd = strategy.game.bdd
    swap = {"@memory@0": "@memory@1", "@memory@1": "@memory@0",
            "@memory@0'": "@memory@1'", "@memory@1'": "@memory@0'"}
    for root in ("strategy", "memory_update", "initial"):
        setattr(strategy, root, bdd.let(swap, getattr(strategy, root)))
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    verdict = verify_symbolic(load_controller(str(path), spec))
    assert verdict.ok and not verdict.by_memory, verdict
    assert searched(path, spec) == verdict
    # And a memory that never moves on is caught by the full check.
    strategy = broken(strategy, "freeze", 0)
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    verdict = verify_symbolic(load_controller(str(path), spec))
    assert not verdict.ok and verdict.failed == "liveness" and verdict.run, verdict


@pytest.mark.parametrize(("how", "failed"), [("flip", {"safety", "liveness", "init"}),
                                              ("drop", {"inputs"}), ("freeze", {"liveness"})])
def test_hand_broken_symbolic_file_is_caught(how, failed, tmp_path):
    spec = gr1split.load_spec(GRID)
    strategy = broken(synthesize_symbolic(spec, jobs=1).strategy, how, 0)
    path = tmp_path / "broken.json"
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    verdict = verify_symbolic(load_controller(str(path), spec))
    assert not verdict.ok and verdict.failed in failed, verdict
    assert verdict.run


def test_a_strategy_that_drops_the_start_of_an_initial_input_is_caught(tmp_path):
    spec = gr1split.parse_spec(THREE_GOALS, "yaml", "three.yaml")  # x starts free
    strategy = synthesize_symbolic(spec, jobs=1).strategy
    game, bdd = strategy.game, strategy.game.bdd
    # An environment bit that takes both values on the initial inputs: the
    # strategy keeps the starts where it is 0 only.
    bit = next(b for b in game.env_bits
               if strategy.initial & bdd.var(b) != bdd.false
               and strategy.initial & ~bdd.var(b) != bdd.false)
    strategy.initial = strategy.initial & ~bdd.var(bit)
    path = tmp_path / "no-start.json"
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    verdict = verify_symbolic(load_controller(str(path), spec))
    assert not verdict.ok and verdict.failed == "init", verdict
    assert "an initial input allowed by env_init has no initial state" in verdict.problem
    assert f"{bit}=1" in verdict.problem


@pytest.mark.parametrize("name", ["s.json", "s.aag", "s.aig"])
def test_a_file_written_for_another_text_of_the_spec_is_noted(tmp_path, run_cli, name):
    spec = tmp_path / "grid.yaml"
    spec.write_text(GRID.read_text())
    strategy = tmp_path / name
    form = ["--format", "bdd"] if name.endswith(".json") else []
    code, _, err = run_cli("synth", "-q", *form, str(spec), "-o", str(strategy))
    assert code == 0, err
    code, out, err = run_cli("verify", str(spec), str(strategy))
    assert code == 0 and "sha256" not in err, err
    spec.write_text(GRID.read_text() + "# edited\n")  # the same game, another text
    code, out, err = run_cli("verify", str(spec), str(strategy))
    assert (code, out) == (0, "ok\n") and "the strategy is correct" in err, (out, err)
    assert "note: the file was written for a spec with another text (sha256 differs)" in err


def aag_lines(spec) -> list[str]:
    result = synthesize_symbolic(spec, circuit=True, jobs=1)
    buffer = io.BytesIO()
    write_aiger(result.circuit, buffer, binary=False)
    return buffer.getvalue().decode().splitlines()


def test_hand_broken_circuits_are_caught(tmp_path, run_cli):
    spec = gr1split.load_spec(GRID)
    lines = aag_lines(spec)
    _, _, n_in, n_latch, n_out, _ = lines[0].split()
    n_in, n_latch, n_out = int(n_in), int(n_latch), int(n_out)
    first_output = 1 + n_in + n_latch
    flipped = lines.copy()
    flipped[first_output] = str(int(flipped[first_output]) ^ 1)
    memory_latch = 1 + n_in + n_latch - 2  # the last memory latch, before "initialised"
    frozen = lines.copy()
    lit = frozen[memory_latch].split()[0]
    frozen[memory_latch] = f"{lit} {lit}"
    for name, text, failed in (("flipped.aag", flipped, ("init", "safety", "liveness")),
                               ("frozen.aag", frozen, ("liveness",))):
        path = tmp_path / name
        path.write_text("\n".join(text) + "\n")
        verdict = verify_symbolic(load_controller(str(path), spec))
        assert not verdict.ok and verdict.failed in failed, verdict
        code, out, _ = run_cli("verify", str(GRID), str(path))
        assert code == 1 and out.startswith("violation:") and "step 0:" in out


def test_state_copies_are_dropped_only_when_they_are_copies(tmp_path):
    """The checks leave out latches named after state bits when they equal
    those bits inductively; a misnamed latch keeps the full loop."""
    spec = gr1split.load_spec(GRID)
    lines = aag_lines(spec)
    symbols = [i for i, line in enumerate(lines) if line.startswith("l")]
    state = next(i for i in symbols if " state:" in lines[i])
    other = next(i for i in symbols if " state:" not in lines[i])
    swapped = lines.copy()
    swapped[state] = lines[state].split()[0] + " " + lines[other].split(" ", 1)[1]
    swapped[other] = lines[other].split()[0] + " " + lines[state].split(" ", 1)[1]
    counts = []
    for name, text, dropped in (("ours.aag", lines, True), ("swapped.aag", swapped, False)):
        path = tmp_path / name
        path.write_text("\n".join(text) + "\n")
        controller = load_controller(str(path), spec)
        lean = _without_copies(controller)
        assert (len(lean.bits) < len(controller.bits)) == dropped, name
        verdict = verify_symbolic(controller)
        assert verdict.ok, (name, verdict.problem)
        counts.append(verdict.reachable)
    assert counts[0] == counts[1]


def test_copies_that_differ_only_on_forbidden_inputs_are_still_dropped(tmp_path):
    """A latch may leave its bit's value on an input ρe forbids: the equality is then
    not implied by the step but still inductive on the loop's moves."""
    spec = gr1split.load_spec(GRID)
    path = tmp_path / "c.aag"
    path.write_text("\n".join(aag_lines(spec)) + "\n")
    controller = load_controller(str(path), spec)
    game, bdd = controller.game, controller.game.bdd
    copy = next(iter(controller.copies))

    def flipped(step):
        return bdd.let({copy + "'": ~bdd.var(copy + "'")}, step)

    odd = replace(controller, step=(controller.step & game.env_trans)
                  | (flipped(controller.step) & ~game.env_trans))
    assert odd.step != controller.step
    assert len(_without_copies(odd).bits) < len(odd.bits)
    verdict, reference = verify_symbolic(odd), verify_symbolic(controller)
    assert verdict.ok and verdict.reachable == reference.reachable > 0, verdict.problem
    # Flipped on the legal inputs, the latch is no copy: the copies are kept.
    legal = replace(controller, step=flipped(controller.step & game.env_trans))
    assert len(_without_copies(legal).bits) == len(controller.bits)


# ------------------------------------------------------------ the files and the CLI


def test_cli_writes_each_form_and_verify_accepts_it(run_cli, tmp_path):
    for name, more in (("s.json", ["--format", "bdd"]), ("c.aag", []), ("c.aig", [])):
        path = tmp_path / name
        code, out, err = run_cli("synth", "--jobs", "1", str(GRID), "-o", str(path), *more)
        assert code == 0 and out == "", err
        assert ("AND gates" in err and "latches" in err) if name != "s.json" else "BDD nodes" in err
        code, out, err = run_cli("verify", str(GRID), str(path))
        assert (code, out) == (0, "ok\n"), err
    assert (tmp_path / "c.aig").read_bytes().startswith(b"aig ")
    assert (tmp_path / "c.aag").read_bytes().startswith(b"aag ")
    ascii_text = (tmp_path / "c.aag").read_bytes()
    binary = read_aiger((tmp_path / "c.aig").read_bytes())
    assert binary.ands == read_aiger(ascii_text).ands


def test_header_documents_the_encoding(tmp_path, run_cli):
    path = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", "--format", "bdd", str(GRID), "-o", str(path))
    header = json.loads(path.read_text())["gr1split"]
    assert header["format"] == "gr1split-symbolic-strategy" and header["version"] == 1
    assert header["env_vars"]["ax"] == {"domain": [0, 4], "bits": ["ax@0", "ax@1", "ax@2"]}
    assert header["memory"] == {"values": 2, "bits": ["@memory@0"]}
    assert len(header["spec"]["sha256"]) == 64


def test_readme_example_loads_and_steps(tmp_path, monkeypatch):
    """The README's few lines: load the file with dd and step the strategy once."""
    import dd.autoref as _bdd

    spec = gr1split.load_spec(GRID)
    path = tmp_path / "s.json"
    with path.open("w") as stream:
        write_symbolic(synthesize_symbolic(spec, jobs=1).strategy, stream)
    monkeypatch.chdir(tmp_path)
    readme = (SPECS.parent / "README.md").read_text()
    example = readme.split("<!-- symbolic-example -->")[1].split("```python")[1].split("```")[0]
    namespace = {"_bdd": _bdd}
    exec(compile(example, "README.md", "exec"), namespace)
    explicit = synthesize(spec, jobs=1).automaton
    names = explicit.names
    pairs = list(zip(explicit.states, explicit.memory))
    start = pairs.index((tuple(namespace["state"][n] for n in names), namespace["memory"]))
    successor = tuple(namespace["answer"][n] for n in names)
    after = [v for v in explicit.next[start] if explicit.states[v] == successor]
    assert after and explicit.memory[after[0]] == namespace["next_memory"]
    namespace.clear()  # the example's function holds the namespace: free dd's nodes now


@pytest.mark.parametrize(("key", "value", "words"), [
    ("memory", 5, "the memory encoding of the header is not values N with bits"),
    ("memory", {"values": "two"}, "the memory encoding of the header is not values N with bits"),
    ("spec", "grid.yaml", None),  # names no digest: noted, still checked
], ids=["memory not an object", "memory values not a number", "spec not an object"])
def test_a_malformed_header_is_an_input_error(tmp_path, run_cli, key, value, words):
    path = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", "--format", "bdd", str(GRID), "-o", str(path))
    data = json.loads(path.read_text())
    data["gr1split"][key] = value
    path.write_text(json.dumps(data))
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert "Traceback" not in err and "internal error" not in err, err
    if words is None:
        assert code == 0 and "sha256 differs" in err, err
    else:
        assert (code, out) == (2, "") and f"{path}:1:1: error: {words}" in err, err


def test_verify_rejects_a_file_for_another_spec(tmp_path, run_cli):
    for name, more in (("s.json", ["--format", "bdd"]), ("c.aag", [])):
        run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(tmp_path / name), *more)
    code, _, err = run_cli("verify", str(SPECS / "grid_8x8_n4.yaml"), str(tmp_path / "s.json"))
    assert code == 2 and "differ from the spec's" in err, err
    other = tmp_path / "other.yaml"
    other.write_text("env_vars: {a: bool}\nsys_vars: {b: bool}\n")
    code, _, err = run_cli("verify", str(other), str(tmp_path / "c.aag"))
    assert code == 2 and "inputs must be named" in err, err


@pytest.mark.parametrize(("line", "named"), [
    ('"2": [0, "F", 99999999],', "'2'"),  # an edge to no earlier node
    ('"2": [999, "F", "T"],', "'2'"),  # a level no variable has
    ('"2": [0, "F"],', "'2'"),  # not a triple
    ('"1": [0, "F", "T"],', "'1'"),  # 1 is TRUE's number
    ('"x2": [0, "F", "T"],', "'x2'"),  # not a number
    ('"+2": [0, "F", "T"],', "'+2'"),  # a number, but not as the writer writes one
])
def test_verify_rejects_a_bad_node(tmp_path, run_cli, line, named):
    path = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path), "--format", "bdd")
    lines = path.read_text().splitlines()
    first = next(k for k, line in enumerate(lines) if line.startswith('"2": '))
    lines[first] = line
    path.write_text("\n".join(lines) + "\n")
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and f"bad node {named}" in err and "Traceback" not in err, err
    assert f"{path}:{first + 1}:1: " in err and f"\n    {line}" in err, err  # its line, shown


def _renumbered(text: str, start: int) -> str:
    """A bdd strategy file with its nodes from ``start`` on numbered 1000 up, as
    dd's own dump numbers them (by pointer, not 2, 3, ... in file order)."""

    def number(edge: str) -> str:
        if edge.startswith('"'):
            return edge
        n = int(edge)
        moved = abs(n) + 1000 if abs(n) >= start else abs(n)
        return str(-moved if n < 0 else moved)

    def line(text_line: str) -> str:
        node = re.fullmatch(r'"(\d+)": \[(\d+), ([^,]+), ([^\]]+)\],', text_line)
        if node:
            key, level, low, high = node.groups()
            return f'"{number(key)}": [{level}, {number(low)}, {number(high)}],'
        if text_line.startswith('"roots"'):
            roots = json.loads("{" + text_line + "}")["roots"]
            return '"roots": ' + json.dumps({k: int(number(str(v))) for k, v in roots.items()})
        return text_line

    return "\n".join(line(x) for x in text.splitlines()) + "\n"


@pytest.mark.parametrize("start", [2, 40])
def test_verify_reads_nodes_numbered_as_dd_numbers_them(tmp_path, run_cli, start):
    """From the first id out of the writer's run on, the reader keys nodes by id."""
    path = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path), "--format", "bdd")
    text = path.read_text()
    renumbered = _renumbered(text, start)
    assert f'"{start + 1000}": ' in renumbered and f'"{start}": ' not in renumbered
    path.write_text(renumbered)
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert (code, out) == (0, "ok\n"), err
    moved = start + 1005  # a node past the run: its level is no variable's
    path.write_text(re.sub(rf'^"{moved}": .*$', f'"{moved}": [999, "F", "T"],', renumbered,
                           count=1, flags=re.M))
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and f"bad node '{moved}'" in err and "Traceback" not in err, err


def test_the_writers_layout_is_read_without_the_json_parser_and_checked(tmp_path, run_cli):
    """gr1split's own files take the line reader; any other layout, the JSON parser."""
    path = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path), "--format", "bdd")
    text = path.read_text()
    members, lines = controller_file._writer_layout(text)
    data = json.loads(text)
    assert members == {k: data[k] for k in ("gr1split", "level_of_var", "roots")}
    assert json.loads("{" + lines.rstrip(",\n") + "}") == {
        k: v for k, v in data.items() if k not in members}
    # A line that is no node line, between two that are: the parser decides (not JSON),
    # and names where it stopped, the next line, which wants a ':' after "x".
    broken = text.replace('\n"3": [', '\n"x"\n"3": [', 1)
    path.write_text(broken)
    code, _, err = run_cli("verify", str(GRID), str(path))
    number = broken.splitlines().index('"x"') + 2
    assert code == 2 and "Expecting ':'" in err and f"{path}:{number}:1: " in err, err
    # The same file laid out otherwise (as json.dump writes it) is read by the parser.
    other = json.dumps(data, indent=1)
    assert controller_file._writer_layout(other) is None
    path.write_text(other)
    assert run_cli("verify", str(GRID), str(path))[:2] == (0, "ok\n")
    # Not JSON, in the writer's layout but for the comma that ends the members' line.
    lines = text.splitlines()
    lines[1] = lines[1].rstrip(",")
    path.write_text("\n".join(lines) + "\n")
    code, _, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and "not JSON" in err and "Traceback" not in err, err
    # Not JSON either: a number JSON does not write (a leading zero).
    path.write_text(text.replace('"3": [', '"3": [0', 1))
    code, _, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and "not JSON" in err, err


# y = a AND b as a binary file: header, output line, gate 6 as deltas 6-4, 4-2, symbols.
TINY_AIG = b"aig 3 2 0 1 1\n6\n\x02\x02i0 a\ni1 b\no0 y\n"


def test_binary_reader_reads_a_hand_written_circuit():
    circuit = read_aiger(TINY_AIG)
    assert circuit.ands == [(6, 4, 2)] and circuit.outputs == [6]
    assert (circuit.input_names, circuit.output_names) == (["a", "b"], ["y"])
    # A delta of two bytes: 130 = 0x82 0x01 (7 bits a byte, least significant first).
    wide = b"aig 66 65 0 1 1\n132\n\x82\x01\x00"
    assert read_aiger(wide).ands == [(132, 2, 2)]


def test_mux_makes_the_gates_ite_makes_in_the_same_order():
    """The circuit builder's inline multiplexer against ite, on every literal triple
    over four inputs and their constants (folded or not), from a graph with gates."""
    literals = range(10)
    for c in literals:
        for t in literals:
            for e in literals:
                graphs = [AndInverterGraph(inputs=list("abcd"), latches=[]) for _ in range(2)]
                for graph in graphs:
                    graph.ite(2, 4, 6)  # a gate made before, for the lookups to find
                assert graphs[0].mux(c, t, e) == graphs[1].ite(c, t, e), (c, t, e)
                assert graphs[0].ands == graphs[1].ands, (c, t, e)


def test_binary_gates_read_back_with_deltas_of_one_to_five_bytes():
    """The writer's varints, read back: deltas from 1 byte (< 2**7) to 5 (>= 2**28)."""
    first_lhs = 2 * 2**29
    ands = [(first_lhs - 2, 2), (2**7 + 1, 2**7), (first_lhs, first_lhs - 300),
            (2**14 + 3, 1), (2**21 + 5, 2**14), (2**28 + 1, 2), (2, 2), (first_lhs, 2**21)]
    stream = io.BytesIO()
    _write_binary_ands(ands, first_lhs, stream)
    read, end = _binary_ands(stream.getvalue(), 0, first_lhs - 2, len(ands))
    assert read == [(first_lhs + 2 * k, a, b) for k, (a, b) in enumerate(ands)]
    assert end == len(stream.getvalue())


@pytest.mark.parametrize(("data", "message"), [
    (b"aig 3 2 0 1 1\n6\n\x02", "end early"),
    (b"aig 3 2 0 1 1\n6\n\x00\x02", "lhs > rhs0 >= rhs1"),
    (b"aig 3 2 0 1 1\n6\n\x02\x07", "lhs > rhs0 >= rhs1"),
    (b"aig 4 2 0 1 1\n6\n\x02\x02", "M = I + L + A"),
    (b"aig 3 2 0 1 1\n8\n\x02\x02", "literal 8 is used but never defined"),
], ids=["truncated", "self-loop", "negative operand", "wrong M", "undefined output"])
def test_binary_reader_rejects_malformed_files(data, message):
    with pytest.raises(AigerError, match=re.escape(message)):
        read_aiger(data)


def test_verify_reads_ascii_gates_in_any_order(tmp_path, run_cli):
    """An ASCII file may list a gate before its operands: the same circuit with
    its AND lines reversed verifies, and with one gate's operand made itself
    (a cycle) is refused."""
    path = tmp_path / "c.aag"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path))
    lines = path.read_text().splitlines()
    _, m, i, latches, o, a = lines[0].split()
    first = 1 + int(i) + int(latches) + int(o)
    gates = lines[first:first + int(a)]
    assert len(gates) > 2
    path.write_text("\n".join([*lines[:first], *reversed(gates), *lines[first + int(a):]]) + "\n")
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert code == 0 and out == "ok\n" and "is correct" in err, (out, err)
    lhs, rhs0, rhs1 = gates[-1].split()
    gates[-1] = f"{lhs} {lhs} {rhs1}"  # the last gate reads itself
    path.write_text("\n".join([*lines[:first], *gates, *lines[first + int(a):]]) + "\n")
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and "Traceback" not in err, err


def test_verify_names_the_line_of_a_bad_circuit_line_or_byte(tmp_path, run_cli):
    """An ASCII circuit's line that does not read is named by its number and shown;
    a symbolic strategy that is not UTF-8, by the line and column of the byte."""
    path = tmp_path / "c.aag"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path))
    lines = path.read_text().splitlines()
    for number, bad, said in [(2, "x y", "bad input line"), (1, "aag 1 2", "AIGER header"),
                              (lines.index("c") + 1, "q7 junk", "bad symbol line")]:
        changed = list(lines)
        changed[number - 1] = bad
        if said == "bad symbol line":  # before the comments, one symbol line more
            changed.insert(number - 1, bad)
        path.write_text("\n".join(changed) + "\n")
        code, out, err = run_cli("verify", str(GRID), str(path))
        assert code == 2 and said in err and "Traceback" not in err, err
        assert f"{path}:{number}:1: " in err and f"\n    {bad}" in err, err
    strategy = tmp_path / "s.json"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(strategy), "--format", "bdd")
    text = strategy.read_bytes()
    at = text.index(b'\n"3": [') + 3  # line 4 (after "{", the members and node 2), column 3
    strategy.write_bytes(text[:at] + b"\xff" + text[at + 1:])
    code, out, err = run_cli("verify", str(GRID), str(strategy))
    assert code == 2 and "not UTF-8" in err and f"{strategy}:4:3: " in err, err


def test_verify_of_a_truncated_circuit_exits_2(tmp_path, run_cli):
    path = tmp_path / "c.aig"
    run_cli("synth", "-q", "--jobs", "1", str(GRID), "-o", str(path))
    path.write_bytes(path.read_bytes()[:200])
    code, out, err = run_cli("verify", str(GRID), str(path))
    assert code == 2 and str(path) in err and "AIGER" in err and "Traceback" not in err, err


def test_max_nodes_stops_json_and_dot_with_exit_3(run_cli, tmp_path):
    for fmt in ("json", "dot"):
        path = tmp_path / f"s.{fmt}"
        code, out, err = run_cli("synth", "--jobs", "1", "--max-nodes", "100", str(GRID),
                                 "-o", str(path))
        assert code == 3 and "--format bdd|aiger" in err and "100" in err, err
        assert not path.exists()
    code, _, err = run_cli("synth", "-q", "--jobs", "1", "--max-nodes", "175", str(GRID),
                           "-o", str(tmp_path / "s.json"))
    assert code == 0, err


def legacy_to_json(automaton) -> str:
    """writers.to_json as it was before it streamed (commit 938d162), for the comparison."""
    head = {"format": "gr1split-strategy", "version": 1, "env_vars": automaton.env_vars,
            "sys_vars": automaton.sys_vars, "initial": automaton.initial}
    lines = [json.dumps(head)[:-1] + ', "nodes": [']
    names = automaton.names
    last = len(automaton.states) - 1
    for i, (state, memory, successors) in enumerate(
        zip(automaton.states, automaton.memory, automaton.next)
    ):
        node = {"id": i, "state": dict(zip(names, state)), "memory": memory, "next": successors}
        lines.append(json.dumps(node) + ("," if i < last else ""))
    lines.append("]}")
    return "\n".join(lines) + "\n"


def test_streamed_json_is_byte_identical_to_the_whole_document(run_cli, tmp_path):
    for spec_path in (GRID, SPECS / "grid_8x8_n4.yaml"):
        path = tmp_path / "s.json"
        code, _, err = run_cli("synth", "-q", "--jobs", "1", str(spec_path), "-o", str(path))
        assert code == 0, err
        automaton = synthesize(gr1split.load_spec(spec_path), jobs=1).automaton
        assert path.read_text() == legacy_to_json(automaton)
    empty = Automaton({"x": "bool"}, {})
    assert to_json(empty) == legacy_to_json(empty)
