"""The Dask transport (``--scheduler``): the same answers as a run in this process.

A real ``dask.distributed.LocalCluster`` on loopback, two worker processes of
one thread each, runs the games. ``check`` and ``synth`` through it must give
the verdicts and the byte-identical strategy files of the same run with
``jobs=1``, on the bundled specs, the corner cases of DESIGN section 3 and
random decomposable specs; a worker killed mid-game must be retried, one
killed twice on the same game must end the run, and so must a scheduler that
does not answer. (The reference runs in-process, not in the local pool:
other tests hold the pool to the in-process answers, and a pool forked here,
in a process with the cluster's scheduler and a used client, once reported a
worker lost mid-game, about one run in a thousand; see the README's Tests.)

Needs the ``dask`` extra (``pip install 'gr1split[dask]'``): without it every
test but the missing-extra ones skips.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.game.decompose import GameSpec, detect, play
from gr1split.game.encode import encode_spec as encode
from gr1split.output.writers import to_json
from gr1split.run import cluster as remote
from gr1split.run.pool import longest_first
from tests.randspec import specs
from tests.test_decompose import CORNERS

ROOT = Path(__file__).resolve().parent.parent
BUNDLED = sorted((ROOT / "specs").glob("*.*"))
try:
    import distributed  # noqa: F401

    HAVE_DASK = True
except ImportError:
    HAVE_DASK = False
needs_dask = pytest.mark.skipif(
    not HAVE_DASK, reason="dask.distributed is not installed (pip install 'gr1split[dask]')"
)
INITS = ["forall-exists", "all"]
# A second scheduler finds the HTTP port of the first taken and picks another.
# eager_pool: games go to the cluster (or the pool) at once, however small.
pytestmark = [pytest.mark.filterwarnings("ignore:Port .* is already in use:UserWarning"),
              pytest.mark.usefixtures("eager_pool"), pytest.mark.serial]


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes of one thread on 127.0.0.1, no dashboard.

    The scheduler runs in this process, and its INFO lines (a client came, a
    client went: dozens a test) are kept out of the captured log, where a
    failure's own traceback would drown in them."""
    distributed = pytest.importorskip("distributed")
    chatty = logging.getLogger("distributed")
    level = chatty.level
    chatty.setLevel(logging.WARNING)
    local = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address=None)
    try:
        yield local
    finally:
        local.close()
        chatty.setLevel(level)


@pytest.fixture(scope="module")
def observer(cluster):
    """A client of the test's own, which hears the tasks' events."""
    import distributed

    client = distributed.Client(cluster.scheduler_address, set_as_default=False)
    yield client
    client.close()


def same_verdict(spec, scheduler: str, init: str) -> None:
    """check through the cluster and locally must agree."""
    there = gr1split.check(spec, method="decompose", init=init, scheduler=scheduler)
    here = gr1split.check(spec, method="decompose", init=init, jobs=1)
    assert there.realizable == here.realizable
    assert there.workers == min(2, len(there.decomposition.states))


def same_answers(spec, scheduler: str, init: str = "forall-exists") -> None:
    """check and synthesize, through the cluster and locally, must agree exactly."""
    same_verdict(spec, scheduler, init)
    synthesized = gr1split.synthesize(spec, method="decompose", init=init, scheduler=scheduler)
    local = gr1split.synthesize(spec, method="decompose", init=init, jobs=1)
    if local.automaton is None:
        assert synthesized.automaton is None
    else:
        assert to_json(synthesized.automaton) == to_json(local.automaton)


@needs_dask
@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.name)
def test_bundled_specs(cluster, path):
    spec = gr1split.load_spec(path)
    same_answers(spec, cluster.scheduler_address, "forall-exists")
    same_verdict(spec, cluster.scheduler_address, "all")  # (synth takes 1 s more each)


@needs_dask
@pytest.mark.parametrize("name", list(CORNERS))
def test_corner_cases(cluster, name):
    text, expected = CORNERS[name]
    spec = gr1split.parse_spec(text, "yaml", "corner.yaml")
    for init in INITS:
        result = gr1split.check(spec, method="decompose", init=init,
                                scheduler=cluster.scheduler_address)
        assert result.realizable == expected[init]
        same_answers(spec, cluster.scheduler_address, init)


@needs_dask
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(singleton_goals=True), st.sampled_from(INITS))
def test_random_decomposable_specs(cluster, random_spec, init):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    same_answers(spec, cluster.scheduler_address, init)


@needs_dask
def test_each_worker_builds_a_spec_once(cluster):
    """The second run of a spec finds it built in every worker; the results
    match a game played here, and the strategy comes back by variable name."""
    spec = gr1split.load_spec(ROOT / "specs" / "grid_8x8_n4.yaml")
    game = encode(spec)
    states = detect(game).states
    chain = [GameSpec(t, "forall-exists") for t in range(len(states))]
    remote.play_on_cluster(game, chain, True, cluster.scheduler_address)
    results, workers, records = remote.play_on_cluster(game, chain, True,
                                                       cluster.scheduler_address)
    assert workers == 2
    assert [r["built"] for r in records] == [0.0] * len(chain)
    assert os.getpid() not in {r["pid"] for r in records}
    for which, there in zip(chain, results):
        here = play(game, states, which, strategy=True)
        assert (there.won, there.iterations) == (here.won, here.iterations)
        assert there.moves == here.moves and there.region == here.region


@needs_dask
def test_one_worker_cluster_still_gets_the_games():
    """joblib would play the games in-process on a cluster of one thread."""
    import distributed

    spec = gr1split.load_spec(ROOT / "specs" / "grid_5x5_n2.yaml")
    game = encode(spec)
    chain = [GameSpec(t, "forall-exists") for t in range(len(detect(game).states))]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as single:
        results, workers, records = remote.play_on_cluster(game, chain, False,
                                                           single.scheduler_address)
    assert workers == 1 and all(r.won for r in results)
    assert {r["pid"] for r in records} != {os.getpid()}
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in records)


def test_missing_extra_is_a_usage_error(monkeypatch):
    """Without dask.distributed, asking for a scheduler says how to install it."""
    if HAVE_DASK:  # make it look absent
        monkeypatch.setitem(sys.modules, "distributed", None)
        monkeypatch.setitem(sys.modules, "joblib._dask", None)
    spec = gr1split.load_spec(ROOT / "specs" / "grid_5x5_n2.yaml")
    with pytest.raises(remote.ExtraMissing, match=r"gr1split\[dask\]"):
        gr1split.check(spec, method="decompose", scheduler="tcp://127.0.0.1:1")


def test_missing_extra_exits_2(monkeypatch, run_cli):
    if HAVE_DASK:
        monkeypatch.setitem(sys.modules, "distributed", None)
        monkeypatch.setitem(sys.modules, "joblib._dask", None)
    code, out, err = run_cli("check", "--scheduler", "tcp://127.0.0.1:1",
                             str(ROOT / "specs" / "grid_5x5_n2.yaml"))
    assert code == 2 and "gr1split[dask]" in err and out == ""


@needs_dask
def test_unreachable_scheduler_exits_3(monkeypatch, run_cli):
    monkeypatch.setattr(remote, "CONNECT_TIMEOUT_SECONDS", 2.0)
    started = time.perf_counter()
    code, out, err = run_cli("check", "--scheduler", "tcp://127.0.0.1:1",
                             str(ROOT / "specs" / "grid_5x5_n2.yaml"))
    assert code == 3 and out == ""
    assert "tcp://127.0.0.1:1" in err and "cannot reach" in err
    assert time.perf_counter() - started < 10


def _big_grid(seed: int):
    """A 40x40 gridworld with 6 goals: chain 1 takes 1 to 2 s, hundreds of rings.

    Each test takes its own seed: a worker that played a game before has its
    BDD caches warm and may play it again much faster."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from gridworld import gridworld, to_yaml

    return gr1split.parse_spec(to_yaml(gridworld(40, 0.1, 6, seed)), "yaml", "grid40.yaml")


class Killer:
    """Kills the worker process playing slot 0 (the first game handed over) as
    soon as it reports a ring (so surely mid-game), up to ``times`` times;
    counts every game's starts."""

    def __init__(self, observer, times: int):
        self.times = times
        self.starts: dict[int, int] = {}
        self.killed: list[int] = []
        self.observer = observer
        observer.subscribe_topic(remote.TOPIC, self.on_event)

    def on_event(self, event) -> None:
        message = event[1]
        if not isinstance(message, dict):
            return
        slot, pid = message["slot"], message["pid"]
        if message["what"] == "start":
            self.starts[slot] = self.starts.get(slot, 0) + 1
        elif slot == 0 and len(self.killed) < self.times and pid not in self.killed:
            self.killed.append(pid)
            os.kill(pid, signal.SIGKILL)

    def close(self, cluster) -> None:
        """Back to two live workers for the module's next tests.

        The nannies restart the killed workers, in 1 to 3 s here. Now and
        then (one suite run in several) a nanny closes after its worker's
        second kill instead, and no worker comes back: after 20 s the
        cluster gets one more worker (a 60 s wait cost this test 70 s).
        """
        self.observer.unsubscribe_topic(remote.TOPIC)
        try:
            self.observer.wait_for_workers(2, timeout=20)
        except TimeoutError:
            cluster.scale(len(cluster.worker_spec) + 1)
            self.observer.wait_for_workers(2, timeout=60)


@needs_dask
def test_worker_killed_mid_game_is_retried(cluster, observer):
    spec = _big_grid(seed=1)
    killer = Killer(observer, times=1)
    try:
        result = gr1split.check(spec, method="decompose", scheduler=cluster.scheduler_address)
    finally:
        killer.close(cluster)
    assert len(killer.killed) == 1 and killer.starts[0] == 2
    assert result.realizable  # what the local pool says of this grid
    assert [g["won"] for g in result.games] == [True] * 6


@needs_dask
def test_game_that_fails_twice_ends_the_run(cluster, observer):
    spec = _big_grid(seed=2)
    killer = Killer(observer, times=2)
    try:
        with pytest.raises(gr1split.RunError) as caught:
            gr1split.check(spec, method="decompose", scheduler=cluster.scheduler_address)
    finally:
        killer.close(cluster)
    message = str(caught.value)
    game = encode(spec)
    states = detect(game).states
    first = longest_first(game, states, [GameSpec(t, "forall-exists") for t in range(6)])[0]
    assert f"game {first.name} failed twice" in message
    assert cluster.scheduler_address in message
    assert killer.starts[0] == 3
