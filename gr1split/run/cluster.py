"""Running the decomposed games on a ``dask.distributed`` cluster (``--scheduler``).

The local pool (:mod:`gr1split.run.pool`) forks workers that inherit the encoded
game; a remote worker shares no memory with the parent, so here a task
travels with what it needs: the spec text and format, the BDD backend and
reordering mode, and which game to play (:class:`GameSpec`). Each worker
process parses and encodes a spec once and keeps the game for the later tasks
of the same spec (a small table, :data:`CACHED_GAMES` entries, in
:func:`_play_remote`). The answer is the :class:`GameResult` with its
strategy and region, for ``synth``, as plain data by variable name
(:mod:`gr1split.game.bddio`), which the parent rebuilds in its own manager; both
sides encode the same spec, so the names agree whatever order each manager
has reached.

Dispatch is joblib's ``dask`` backend, one game per Dask task, all submitted at
once; Dask's scheduler hands them to idle workers in chain order. Each run
opens its own ``distributed.Client`` (milliseconds) and closes it at the end,
which releases exactly that run's tasks. A worker process plays one game at a
time (BDD managers are not thread-safe): start workers with one thread each
and as many processes as cores (``dask worker ADDRESS --nworkers N --nthreads 1``).

Faults:

- a worker lost mid-task (killed, out of memory) is retried by Dask: the
  scheduler reschedules the tasks it was running;
- a task that raised is run once more (``retries=1`` on submit, which joblib's
  backend passes through to ``Client.submit``);
- a game that fails a second time, either way, ends the run with
  :class:`ClusterError` (a :class:`RunError`, exit 3) naming the game and the
  scheduler. A task's every start is reported to the parent as a Dask event
  (topic :data:`TOPIC`), so the parent counts attempts itself: Dask's own
  limit for lost workers (``distributed.scheduler.allowed-failures``, 3 by
  default) is the scheduler's setting, not the client's; when it is lower
  (0: no retry at all) Dask's ``KilledWorker`` error ends the run sooner, the
  same way;
- a scheduler that cannot be reached within :data:`CONNECT_TIMEOUT_SECONDS`
  is a :class:`ClusterError` too.

A chain game that is lost decides the verdict (``W = B``): the run stops
there, the other games are released on the cluster (those running finish,
unread) and reported as cancelled, and the parent plays the blocking game
itself, as with the local pool.

Dask is an optional extra (``pip install 'gr1split[dask]'``); without it,
asking for a scheduler raises :class:`ExtraMissing` (a usage error, exit 2).
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import threading
import time
import uuid
import warnings
from collections import OrderedDict

from gr1split.errors import RunError, UsageError
from gr1split.game.decompose import GameResult, GameSpec
from gr1split.game.encode import SymbolicGame

# How long to wait for the scheduler to answer before giving up (exit 3).
CONNECT_TIMEOUT_SECONDS = 5.0
# How long to wait for a first worker on a scheduler that has none yet.
WORKER_WAIT_SECONDS = 30.0
# Runs of one game that may fail before the run ends: the first failure is retried.
ATTEMPTS = 2
# The Dask event topic on which tasks report their start and their rings.
TOPIC = "gr1split-games"
# Least seconds between two ring reports of one game (they travel to the parent).
RING_REPORT_SECONDS = 0.25
# Games a worker process keeps encoded, most recently used first.
CACHED_GAMES = 4


class ExtraMissing(UsageError):
    """``--scheduler`` was given but dask.distributed is not installed (exit 2)."""


class ClusterError(RunError):
    """The cluster could not be reached, or a game failed there twice (exit 3)."""


def _distributed():
    """The ``distributed`` module, or :class:`ExtraMissing` saying how to get it."""
    try:
        import distributed
        import joblib._dask  # noqa: F401  (registers joblib's "dask" backend)
    except ImportError:
        raise ExtraMissing(
            "--scheduler needs dask.distributed, which is not installed: "
            "pip install 'gr1split[dask]'"
        ) from None
    return distributed


# ---------------------------------------------------------------- the parent

def connect(address: str):
    """A new ``distributed.Client`` for ``address``, or :class:`ClusterError` quickly.

    Each run has its own client (a few milliseconds to open): closing it
    releases exactly that run's tasks on the cluster, whatever else runs there.
    """
    distributed = _distributed()
    try:
        return distributed.Client(address, timeout=CONNECT_TIMEOUT_SECONDS,
                                  set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {reason}") from None


def run_on_cluster(game: SymbolicGame, chain: list[GameSpec], strategy: bool,
                   scheduler: str, progress) -> tuple[list[GameResult], int]:
    """Play ``chain`` on the Dask cluster at ``scheduler``.

    Returns the results in the order of ``chain`` (strategies and regions, when
    asked for and won, rebuilt in ``game.bdd``) and the number of workers used.
    """
    results, workers, _ = play_on_cluster(game, chain, strategy, scheduler, progress)
    return results, workers


def play_on_cluster(game: SymbolicGame, chain: list[GameSpec], strategy: bool,
                    scheduler: str, progress=None):
    """:func:`run_on_cluster`, with each task's record: worker, pid, build seconds.

    The third value lists, per game played to the end, a dict with ``game``
    (its name), ``worker`` (address), ``pid``, ``built`` (seconds the worker
    spent parsing and encoding the spec for this task; 0 when it had it) and
    ``seconds`` (the game itself), for the scaling model.
    """
    from gr1split.run.progress import NoProgress

    progress = progress or NoProgress()
    spec = game.spec
    if not spec.text or spec.format not in ("yaml", "slugs"):
        raise ValueError("a spec sent to a cluster needs its text and format "
                         "(load it with gr1split.load_spec or parse_spec)")
    distributed = _distributed()
    client = connect(scheduler)
    quiet = _NoTracebacks()
    for name in _NOISY_LOGGERS:
        logging.getLogger(name).addFilter(quiet)
    try:
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_SECONDS)
            workers = len(client.scheduler_info()["workers"])
        except (OSError, TimeoutError, distributed.TimeoutError) as exc:
            raise ClusterError(
                f"the Dask scheduler at {scheduler} has no worker "
                f"(waited {WORKER_WAIT_SECONDS:g} s): {exc}"
            ) from None
        run = uuid.uuid4().hex
        attempts = _Attempts(client, run, chain, scheduler, progress)
        client.subscribe_topic(TOPIC, attempts.on_event)
        manager = game.manager
        task = _Task(spec.text, spec.format, manager.backend, manager.reorder,
                     manager.max_memory or 0, strategy, run)
        played = _dispatch(client, task, chain, attempts, scheduler, progress)
    finally:
        # Releases this run's tasks: those not started never run, the results
        # of those running are dropped.
        try:
            client.close(timeout=CONNECT_TIMEOUT_SECONDS)
        except Exception:
            pass  # the scheduler is gone: nothing to release
        for name in _NOISY_LOGGERS:
            logging.getLogger(name).removeFilter(quiet)
    results = []
    for slot, which in enumerate(chain):
        answer = played.get(slot)
        if answer is None:
            results.append(GameResult(which, False, None, 0.0, 0, cancelled=True))
            continue
        result = answer["result"]
        result.unpack(game.bdd)
        results.append(result)
    records = [{k: v for k, v in played[s].items() if k != "result"}
               | {"game": chain[s].name, "seconds": played[s]["result"].seconds}
               for s in sorted(played)]
    return results, min(workers, len(chain)), records


def _dispatch(client, task, chain: list[GameSpec], attempts, scheduler: str,
              progress) -> dict[int, dict]:
    """Submit every game through joblib's dask backend; collect until done or lost."""
    from joblib import Parallel, delayed, parallel_config

    from gr1split.run.supervise import GameFailed

    distributed = _distributed()
    played: dict[int, dict] = {}
    try:
        with parallel_config(backend=_backend(), client=client, retries=ATTEMPTS - 1,
                             wait_for_workers_timeout=WORKER_WAIT_SECONDS):
            answers = Parallel(n_jobs=-1, batch_size=1, pre_dispatch="all",
                               return_as="generator_unordered")(
                delayed(_play_remote)(*task.arguments(slot, which))
                for slot, which in enumerate(chain)
            )
            for answer in answers:
                slot, result = answer["slot"], answer["result"]
                played[slot] = answer
                progress.game(result.game.name, "done", 0, answer["nodes"])
                if not result.won:
                    break  # the chain fails: W = B, the other games are not needed
            if len(played) < len(chain):
                with warnings.catch_warnings():  # joblib counts the games left out
                    warnings.simplefilter("ignore", UserWarning)
                    answers.close()
    except distributed.client.FutureCancelledError as exc:
        if attempts.failure is None:
            if client.status != "running":
                raise ClusterError(f"lost the connection to the Dask scheduler at "
                                   f"{scheduler}") from None
            raise ClusterError(f"the games on the Dask cluster at {scheduler} were "
                               f"cancelled there ({exc})") from None
    except GameFailed as exc:  # a game raised in a worker, and again when retried
        raise ClusterError(f"{exc}; it failed twice on the Dask cluster at {scheduler}") from None
    except distributed.KilledWorker as exc:
        name = attempts.name_of(exc.task)
        raise ClusterError(
            f"game {name} failed on the Dask cluster at {scheduler}: its worker "
            f"was lost {exc.allowed_failures + 1} times (killed, or out of memory)"
        ) from None
    except RunError:
        raise  # the time limit, from the parent's own alarm
    except (OSError, TimeoutError, distributed.TimeoutError) as exc:
        raise ClusterError(f"lost the Dask scheduler at {scheduler}: {exc}") from None
    except Exception as exc:
        reason = f"{type(exc).__name__}: {exc}"
        if isinstance(exc, ImportError) and "gr1split" in str(exc):
            reason += " (is gr1split installed on the workers?)"
        raise ClusterError(f"a game failed on the Dask cluster at {scheduler}: "
                           f"{reason}") from None
    if attempts.failure is not None:
        raise ClusterError(attempts.failure)
    return played


# Where the client's event loop logs the tracebacks of its callbacks.
_NOISY_LOGGERS = ("distributed.client", "tornado.application")


_BACKEND = "gr1split-dask"


@functools.cache
def _backend() -> str:
    """joblib's dask backend, registered under a name of ours, never run in-process.

    joblib runs the tasks in the calling process, not on the cluster, when the
    backend says it has one worker thread in all (a one-worker cluster). Here
    they must travel, so this subclass never says fewer than two; the value
    only sizes joblib's batches and dispatch-ahead, both fixed here anyway.
    """
    from joblib import register_parallel_backend
    from joblib._dask import DaskDistributedBackend

    class AlwaysRemote(DaskDistributedBackend):
        def effective_n_jobs(self, n_jobs):
            return max(2, super().effective_n_jobs(n_jobs))

    register_parallel_backend(_BACKEND, AlwaysRemote)
    return _BACKEND


class _NoTracebacks(logging.Filter):
    """Drops the tracebacks the client's event loop logs while a run is on
    (a vanished scheduler gives a few): the run's own error says what went
    wrong, and the CLI shows no tracebacks. Messages without one pass."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.exc_info


def _cancel_all(client) -> None:
    """Cancel every future of this run's client, which makes joblib raise."""
    from distributed import Future

    try:
        keys = list(client.futures)
        if keys:
            client.cancel([Future(key, client) for key in keys])
    except Exception:
        pass  # the scheduler is gone, or the run is being torn down: nothing to free


class _Attempts:
    """The parent's count of each game's starts, from the tasks' events.

    Runs on the client's event loop. A game that starts for the
    (:data:`ATTEMPTS` + 1)-th time has failed :data:`ATTEMPTS` times (its
    workers were lost): the run ends, by cancelling the futures, which makes
    joblib raise in the waiting thread.
    """

    def __init__(self, client, run: str, chain: list[GameSpec], scheduler: str, progress):
        self.client = client
        self.run = run
        self.names = [which.name for which in chain]
        self.scheduler = scheduler
        self.progress = progress
        self.starts = [0] * len(chain)
        self.keys: dict[str, str] = {}
        self.failure: str | None = None

    def name_of(self, key) -> str:
        return self.keys.get(str(key), "(unknown)")

    def on_event(self, event) -> None:
        message = event[1]
        if not isinstance(message, dict) or message.get("run") != self.run:
            return  # another run's (every subscriber hears every event)
        slot = message["slot"]
        name = self.names[slot]
        if message["what"] == "ring":
            self.progress.game(name, "running", message["ring"], message["nodes"])
            return
        self.keys[str(message["key"])] = name
        self.starts[slot] += 1
        self.progress.game(name, "running", 0, 0)
        if self.starts[slot] > ATTEMPTS and self.failure is None:
            self.failure = (
                f"game {name} failed twice on the Dask cluster at {self.scheduler}: "
                "its worker was lost (killed, or out of memory)"
            )
            # Not on the event loop, which this runs on: the client's blocking
            # calls would only hand back a coroutine here.
            threading.Thread(target=_cancel_all, args=(self.client,), daemon=True).start()


class _Task:
    """What every task of one run carries, whichever game it plays."""

    def __init__(self, text: str, spec_format: str, backend: str, reorder: str,
                 max_memory: int, strategy: bool, run: str):
        self.text = text
        self.format = spec_format
        self.backend = backend
        self.reorder = reorder
        self.max_memory = max_memory
        self.strategy = strategy
        self.run = run

    def arguments(self, slot: int, which: GameSpec) -> tuple:
        from gr1split.version import __version__

        return (self.text, self.format, self.backend, self.reorder, self.max_memory, which,
                self.strategy, self.run, slot, __version__)


# ---------------------------------------------------------------- the worker

# Games this worker process has built: digest -> (game, goal states).
_GAMES: OrderedDict[str, tuple[SymbolicGame, list]] = OrderedDict()
# BDD managers are not thread-safe: one game at a time per worker process.
_PLAYING = threading.Lock()


def _play_remote(spec_text: str, spec_format: str, backend: str, reorder: str,
                 max_memory: int, which: GameSpec, strategy: bool, run: str = "", slot: int = 0,
                 version: str | None = None) -> dict:
    """A Dask task: play game ``which`` of the spec, building the game if need be.

    Returns a dict of picklable data: ``result`` (the :class:`GameResult`,
    with ``moves`` the exported [region, moves] when a strategy was asked
    for and won, and ``region`` None), ``slot``, ``nodes``, ``worker``,
    ``pid`` and ``built`` (seconds spent building the game; 0 when cached).
    """
    from gr1split.game.decompose import play
    from gr1split.run.supervise import GameFailed, describe_failure
    from gr1split.version import __version__

    worker = _worker()
    if worker is not None and run:
        worker.log_event(TOPIC, {"run": run, "slot": slot, "what": "start",
                                 "key": worker.get_current_task(), "pid": os.getpid()})
    if version is not None and version != __version__:
        raise GameFailed(f"game {which.name}: the worker has gr1split {__version__}, "
                         f"the parent {version}")
    with _PLAYING:
        try:
            started = time.perf_counter()
            game, states, fresh = _built(spec_text, spec_format, backend, reorder, max_memory)
            built = time.perf_counter() - started if fresh else 0.0
            last = [0.0]

            def on_ring(ring: int) -> None:
                now = time.perf_counter()
                if worker is not None and run and now - last[0] >= RING_REPORT_SECONDS:
                    last[0] = now
                    worker.log_event(TOPIC, {"run": run, "slot": slot, "what": "ring",
                                             "ring": ring, "nodes": game.manager.node_count(),
                                             "pid": os.getpid()})

            result = play(game, states, which, strategy=strategy, on_ring=on_ring)
            result.pack(game.manager)
            nodes = game.manager.node_count()
        except Exception as exc:
            raise GameFailed(f"game {which.name} failed in a worker: "
                             f"{describe_failure(exc)}") from None
    return {"slot": slot, "result": result, "nodes": nodes, "built": built,
            "worker": worker.address if worker is not None else "", "pid": os.getpid()}


def _worker():
    """The Dask worker running this task, or None outside one."""
    try:
        from distributed import get_worker

        return get_worker()
    except (ImportError, ValueError):
        return None


def _built(spec_text: str, spec_format: str, backend: str, reorder: str, max_memory: int):
    """(game, goal states, built anew?) of a spec: from this process's table, or built.

    ``max_memory`` is CUDD's limit in bytes (0: none), as the parent was given it.
    """
    digest = hashlib.sha256(
        "\0".join([spec_format, backend, reorder, str(max_memory), spec_text]).encode()
    ).hexdigest()
    if digest in _GAMES:
        _GAMES.move_to_end(digest)
        return (*_GAMES[digest], False)
    from gr1split.game.decompose import detect
    from gr1split.game.encode import encode_spec
    from gr1split.lang.loader import parse_spec

    spec = parse_spec(spec_text, spec_format, "<remote spec>")
    game = encode_spec(spec, bdd=backend, reorder=reorder, max_memory=max_memory or None)
    entry = (game, detect(game).states)
    _GAMES[digest] = entry
    while len(_GAMES) > CACHED_GAMES:
        _GAMES.popitem(last=False)
    return (*entry, True)
