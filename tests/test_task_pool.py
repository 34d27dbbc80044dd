"""gr1split.run.tasks.TaskPool on forked workers, and the symbolic verifier's use of it."""

from __future__ import annotations

import os
import signal
import tempfile

import pytest

import gr1split
from gr1split.cli import _verifier_fan_out
from gr1split.outfile import scratch_folder, write_scratch
from gr1split.output import symbolic_verify
from gr1split.output.controller_file import load_controller
from gr1split.output.symbolic import write_symbolic
from gr1split.run.supervise import GameFailed, WorkerLost
from gr1split.run.tasks import TaskPool
from gr1split.solve import synthesize_symbolic
from tests.conftest import SPECS


def test_parts_read_bdds_built_before_the_fork_and_answer_in_order():
    from dd import autoref

    bdd = autoref.BDD()
    bdd.declare("a", "b", "c")
    u = bdd.add_expr(r"a \/ (b /\ ~ c)")
    cubes = [bdd.add_expr(e) for e in ("a", "~ a", "b", "c", r"~ a /\ ~ b")]

    def count(k: int) -> tuple[int, int]:
        return int(bdd.count(u & cubes[k], nvars=3)), os.getpid()

    with TaskPool(count, jobs=2, capacity=len(cubes)) as pool:
        answers = pool.map(range(len(cubes)))
    assert [n for n, _ in answers] == [int(bdd.count(u & c, nvars=3)) for c in cubes]
    pids = {pid for _, pid in answers}
    assert os.getpid() not in pids  # played in the workers, not here


def test_one_job_runs_here():
    with TaskPool(lambda k: (k, os.getpid()), jobs=1) as pool:
        assert pool.map([1, 2]) == [(1, os.getpid()), (2, os.getpid())]


def test_a_part_that_raises_names_itself():
    def task(k: int) -> int:
        if k == 3:
            raise ValueError("three")
        return k

    with pytest.raises(GameFailed, match=r"part 3 failed in a worker: ValueError: three"):
        with TaskPool(task, jobs=2, capacity=3) as pool:
            pool.map([1, 2, 3], names=["part 1", "part 2", "part 3"])


def test_a_long_reason_is_cut_to_fit_the_answer_pipe():
    def task(k: int) -> int:
        if k == 2:
            raise ValueError("é" * 100_000)
        return k

    with pytest.raises(GameFailed) as failed:
        with TaskPool(task, jobs=2, capacity=2) as pool:
            pool.map([1, 2], names=["part 1", "part 2"])
    message = str(failed.value)
    assert message.startswith("part 2 failed in a worker: ValueError: éé")
    assert message.endswith("é [...]")
    # forked.REASON_BYTES: the message in the pipe is then one atomic write
    assert len(message.encode()) < 1_100


def test_a_worker_that_dies_stops_the_map():
    def task(k: int) -> int:
        if k == 1:
            os.kill(os.getpid(), signal.SIGKILL)
        return k

    with pytest.raises(WorkerLost, match=r"the worker running value 1 \(pid \d+\) died"):
        with TaskPool(task, jobs=2, capacity=2) as pool:
            pool.map([0, 1], names=["value 0", "value 1"])


def test_a_worker_killed_in_a_task_leaves_no_scratch_folder(tmp_path, monkeypatch):
    """A task's scratch folders lie inside the pool's, which the parent removes.

    A worker terminated in the middle of a task (the teardown's SIGTERM, the
    kernel's SIGKILL) runs no cleanup of its own.
    """
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temporary))

    def task(k: int) -> int:
        with scratch_folder() as folder:
            write_scratch(os.path.join(folder, "root.dddmp"), b"half a file")
            if k == 1:
                os.kill(os.getpid(), signal.SIGKILL)
        return k

    with pytest.raises(WorkerLost):
        with TaskPool(task, jobs=2, capacity=2) as pool:
            pool.map([0, 1], names=["value 0", "value 1"])
    assert list(temporary.iterdir()) == []


def strategy_file(tmp_path, name: str, broken=None):
    spec = gr1split.load_spec(SPECS / name)
    strategy = synthesize_symbolic(spec, jobs=1).strategy
    if broken is not None:
        strategy = broken(strategy)
    path = tmp_path / "s.json"
    with path.open("w") as stream:
        write_symbolic(strategy, stream)
    return spec, path


def forked(jobs: int, calls: list):
    """The CLI's fan-out on ``jobs`` workers, recording the names of each batch."""
    fan_out = _verifier_fan_out(jobs)

    def run(task, items, names):
        calls.append(names)
        return fan_out(task, items, names)
    return run


def both_ways(controller_of):
    """The verdict through two forked workers, the same in-process, and the workers' batches."""
    calls: list = []
    verdict = symbolic_verify.verify_symbolic(controller_of(), fan_out=forked(2, calls))
    return verdict, symbolic_verify.verify_symbolic(controller_of()), calls


def by_value(values) -> list[str]:
    """The batch of the search by memory value (symbolic_verify._correct_by_memory_values),
    in value order (it comes longest first: sort it to compare)."""
    return [f"the states with memory {v}" for v in values]


def test_a_correct_strategy_is_searched_and_checked_by_memory_value(tmp_path, monkeypatch):
    """One task per memory value, each searching its states from its entries; the same
    verdict and count as the rings in-process, and nothing else fanned out."""
    monkeypatch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
    spec, path = strategy_file(tmp_path, "grid_8x8_n4.yaml")
    verdict, reference, calls = both_ways(lambda: load_controller(str(path), spec))
    assert verdict == reference and verdict.ok and verdict.by_memory
    assert len(calls) == 1 and sorted(calls[0]) == by_value(range(4))
    assert calls[0][0] == "the states with memory 0"  # where the initial states are


def test_an_entry_no_run_reaches_leaves_the_loop_to_the_rings(tmp_path, monkeypatch):
    """An edge from an unreachable state that changes the memory makes its target an
    entry of the next value; no live block enters it, so the search cannot tell R̂ = R,
    and the rings and the certificate decide (the same verdict and count)."""
    from dataclasses import replace

    monkeypatch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
    spec, path = strategy_file(tmp_path, "grid_8x8_n4.yaml")
    controller = load_controller(str(path), spec)
    game, bdd = controller.game, controller.game.bdd
    loop = symbolic_verify._ClosedLoop(controller)
    _, reached = loop.rings(controller.initial & game.env_init)
    memory = controller.memory
    cube = {v: symbolic_verify._value_cube(bdd, memory, v) for v in (0, 1)}
    # A reachable state with memory 1 that no memory change enters, and an unreachable
    # state with memory 0 from which the environment may move there.
    changed_into = bdd.let(loop.to_current, bdd.exist(loop.current, loop.changing))
    target = bdd.cube(bdd.pick(reached & cube[1] & ~changed_into, care_vars=loop.current))
    into = bdd.let(loop.to_next, target)
    may_move_there = bdd.exist(loop.next, game.env_trans & into)
    source = bdd.pick(game.domain & cube[0] & ~reached & may_move_there, care_vars=loop.current)
    edge = bdd.cube(source) & into
    assert edge & loop.moves == bdd.false
    verdict, reference, calls = both_ways(lambda: replace(controller, step=controller.step | edge))
    assert verdict == reference and verdict.ok and verdict.by_memory
    assert verdict.reachable == int(bdd.count(reached, nvars=len(loop.current)))
    assert sorted(calls[0]) == by_value(range(4)) and calls[1][0] == "inputs and safety"


def test_the_certificate_fans_out_its_fixpoints_by_memory_value(tmp_path, monkeypatch):
    """When the search by memory value steps aside (here: no entry state allowed), the
    rings run here and the certificate fans out one part per reachable memory value,
    largest first; the same verdict as in-process."""
    monkeypatch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "ENTRY_STATES", 0)
    spec, path = strategy_file(tmp_path, "grid_8x8_n4.yaml")
    verdict, reference, calls = both_ways(lambda: load_controller(str(path), spec))
    assert verdict == reference and verdict.ok and verdict.by_memory
    assert len(calls) == 1 and calls[0][0] == "inputs and safety"
    assert sorted(calls[0][1:]) == [f"memory value {v}" for v in range(4)]


def test_a_violation_found_in_a_worker_is_reported_as_in_process(tmp_path, monkeypatch):
    """Inputs and safety go to the workers with the fixpoints; a failure there is
    computed again in the parent, for the same violation and run."""
    from tests.test_symbolic import broken

    monkeypatch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
    spec, path = strategy_file(tmp_path, "grid_8x8_n4.yaml", lambda s: broken(s, "flip", 0))
    verdict, reference, calls = both_ways(lambda: load_controller(str(path), spec))
    # The search by memory value fails its checks; the certificate's plan holds.
    assert sorted(calls[0]) == by_value(range(4)) and calls[1][0] == "inputs and safety"
    assert verdict == reference and verdict.failed == "safety" and verdict.run


def test_a_fair_stay_found_in_a_worker_leaves_the_verdict_to_the_full_check(tmp_path,
                                                                              monkeypatch):
    from tests.test_symbolic import broken

    monkeypatch.setattr(symbolic_verify, "FAN_OUT_NODES", 0)
    monkeypatch.setattr(symbolic_verify, "BY_VALUE_NODES", 0)
    spec, path = strategy_file(tmp_path, "grid_8x8_n4.yaml", lambda s: broken(s, "freeze", 0))
    calls: list = []
    verdict = symbolic_verify.verify_symbolic(load_controller(str(path), spec),
                                              fan_out=forked(2, calls))
    assert calls  # the certificate got as far as its fixpoints, and one was not empty
    assert not verdict.ok and verdict.failed == "liveness" and verdict.run
    assert not verdict.by_memory


def test_small_strategies_stay_in_process(tmp_path):
    spec, path = strategy_file(tmp_path, "grid_5x5_n2.yaml")
    calls: list = []
    verdict = symbolic_verify.verify_symbolic(load_controller(str(path), spec),
                                              fan_out=forked(2, calls))
    assert verdict.ok and verdict.by_memory and calls == []


def test_cli_verify_takes_jobs(run_cli, tmp_path):
    path = tmp_path / "s.json"
    assert run_cli("synth", "-j", "1", str(SPECS / "grid_5x5_n2.yaml"), "--format", "bdd",
                   "-o", str(path))[0] == 0
    code, out, _ = run_cli("verify", "-j", "2", str(SPECS / "grid_5x5_n2.yaml"), str(path))
    assert code == 0 and out.startswith("ok")

