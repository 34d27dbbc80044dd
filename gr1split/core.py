"""A minimal unrealizable core of a spec's guarantees (DESIGN section 9): :func:`find_core`.

The elements are the guarantee formulas, each ``sys_init``, ``sys_safety``
and ``sys_prog`` entry one element (:meth:`gr1split.lang.spec.Spec.guarantees`).
A core is a set C of them such that the spec keeping only C (the other
guarantees replaced by TRUE, every assumption kept) is unrealizable, and
keeping any one element fewer is realizable.

The search is deletion: walk the elements in spec order and drop each one
for good when the spec without it (and without those dropped before) stays
unrealizable. Its checks are independent realizability questions, so they
run in batches over the pool or the cluster (:class:`gr1split.run.tasks.TaskPool`):
a batch of width w asks at once about dropping the next 1, 2, ..., w
candidates on top of those dropped so far, and keeps the longest run of
drops that stay unrealizable and keeps the candidate after it. That is
exactly the trace of one-by-one deletion, so the core does not depend on
``jobs``.

Realizability is monotone in the guarantees: dropping a ``sys_safety`` or
``sys_prog`` formula, or under ``--init forall-exists`` a ``sys_init``
formula, can only help the system. Under ``--init all`` a ``sys_init``
formula works the other way (dropping it enlarges the set of initial states
that must win), so deletion, which tries the ``sys_init`` formulas first,
always drops them there, and the rest is monotone. Either way the elements
deletion keeps are each needed, and the result is one-fewer minimal. It is
checked all the same, all its checks in one batch: should a drop still leave
the spec unrealizable, it is taken and the check repeated.

Each check is a sub-game of the full spec's encoding
(:func:`gr1split.game.subgame.without_guarantees`): every process encodes
the spec once (the parent before its pool forks, a Dask worker on its first
task) and keeps it in :data:`_GAMES`.
"""

from __future__ import annotations

import functools
import hashlib
import time
import uuid
from collections import OrderedDict
from dataclasses import dataclass

from gr1split.game.decompose import detect
from gr1split.game.encode import SymbolicGame, encode_spec
from gr1split.game.fixpoints import solve_gr1
from gr1split.game.subgame import without_guarantees
from gr1split.lang.spec import Element, Spec
from gr1split.run.pool import solve_decomposed
from gr1split.run.tasks import TaskPool
from gr1split.solve import Options, choose_method, guarded_run

# Batches pay for a pool only when one check takes at least this long (a
# batch's round trip through the pool costs a few milliseconds; starting the
# pool, once a search, about 0.1 to 0.2 s).
POOL_WORTH_SECONDS = 0.05
# Full spec encodings a process keeps, most recently used last.
CACHED_GAMES = 4

_GAMES: OrderedDict[str, SymbolicGame] = OrderedDict()


@dataclass(frozen=True)
class CoreJob:
    """What every check of one search needs: the spec as text, and how to solve.

    ``key`` names the encoding in each process's :data:`_GAMES`.
    """

    key: str
    text: str
    format: str
    backend: str | None
    reorder: str
    max_memory: int | None
    init: str
    method: str


def check_without(job: CoreJob, dropped: frozenset[Element]) -> bool:
    """Whether the spec with the guarantees ``dropped`` replaced by TRUE is realizable.

    The task of the :class:`TaskPool`: on a remote worker the first call parses and
    encodes the spec from ``job``; later calls reuse the encoding.
    """
    return _realizable(without_guarantees(_encoded(job), set(dropped)), job)


def _encoded(job: CoreJob) -> SymbolicGame:
    game = _GAMES.get(job.key)
    if game is None:
        from gr1split.lang.loader import parse_spec

        game = encode_spec(parse_spec(job.text, job.format, "<remote spec>"), bdd=job.backend,
                           reorder=job.reorder, max_memory=job.max_memory)
        _remember(job.key, game)
    _GAMES.move_to_end(job.key)
    return game


def _remember(key: str, game: SymbolicGame) -> None:
    _GAMES[key] = game
    while len(_GAMES) > CACHED_GAMES:
        _GAMES.popitem(last=False)


def _realizable(game: SymbolicGame, job: CoreJob) -> bool:
    """The verdict of ``check`` on a (sub-)game, played in this process.

    ``decompose`` is honoured where the sub-game decomposes (dropping goals
    can leave none, which does not) and is ``auto`` elsewhere.
    """
    decomposition = detect(game)
    if decomposition.decomposable and job.method != "monolithic":
        return solve_decomposed(game, decomposition.states, job.init, 1).realizable
    return solve_gr1(game, job.init).realizable


@dataclass
class CoreResult:
    """The core found (None: the spec is realizable), and what it took."""

    core: list[Element] | None
    elements: int  # guarantee formulas in the spec
    checks: int  # sub-specs checked
    batches: int  # rounds of checks
    width: int  # checks a batch asks at once
    seconds: float

    def to_json(self, spec: Spec) -> dict:
        """The ``--json`` object of ``gr1split core``."""
        return {"core": [
            {"section": section, "index": index,
             "line": spec.section(section)[index].where.line,
             "formula": spec.section(section)[index].text}
            for section, index in self.core or []
        ]}


class _Checks:
    """Realizability of sub-specs, each asked once, in batches over ``pool``."""

    def __init__(self, job: CoreJob):
        self.task = functools.partial(check_without, job)
        self.pool = TaskPool(self.task)  # in-process, until the search starts one
        self.known: dict[frozenset, bool] = {}
        self.batches = 0

    def realizable(self, candidates: list[frozenset]) -> list[bool]:
        todo = list(dict.fromkeys(c for c in candidates if c not in self.known))
        if todo:
            first = len(self.known) + 1
            answers = self.pool.map(todo, [f"core check {first + k}" for k in range(len(todo))])
            self.known.update(zip(todo, answers))
            self.batches += 1
        return [self.known[c] for c in candidates]


def find_core(spec: Spec, **options) -> CoreResult:
    """A minimal unrealizable subset of ``spec``'s guarantees (module docstring).

    Keyword options are the fields of :class:`gr1split.solve.Options`
    (``progress`` is not used). The core lists (section, index) pairs in
    spec order; ``core`` is None when the spec is realizable.
    """
    settings = Options(**options)
    with guarded_run(settings):
        return _search(spec, settings)


def _search(spec: Spec, settings: Options) -> CoreResult:
    from gr1split.run.pool import default_jobs

    started = time.perf_counter()
    if settings.scheduler is not None and not (spec.text and spec.format):
        raise ValueError("a spec sent to a cluster needs its text and format "
                         "(load it with gr1split.load_spec or parse_spec)")
    game = encode_spec(spec, bdd=settings.bdd, reorder=settings.reorder,
                       max_memory=settings.max_memory)
    choose_method(settings.method, detect(game), [], spec)  # refuses decompose where unfit
    key = (hashlib.sha256("\0".join([spec.format, spec.text]).encode()).hexdigest()
           if spec.text else uuid.uuid4().hex)
    key += f"/{game.manager.backend}/{settings.reorder}/{settings.max_memory}"
    job = CoreJob(key, spec.text, spec.format, game.manager.backend, settings.reorder,
                  settings.max_memory, settings.init, settings.method)
    _remember(key, game)

    elements = spec.guarantees()
    checks = _Checks(job)
    full_started = time.perf_counter()
    if checks.realizable([frozenset()])[0]:
        return CoreResult(None, len(elements), 1, 1, 1, time.perf_counter() - started)
    one_check = time.perf_counter() - full_started
    jobs = settings.jobs or default_jobs()
    parallel = settings.scheduler is not None or (jobs > 1 and one_check >= POOL_WORTH_SECONDS)
    width = jobs if parallel else 1
    with TaskPool(checks.task, jobs=width, scheduler=settings.scheduler,
                  capacity=max(width, len(elements))) as pool:
        checks.pool = pool
        dropped = _deletion(checks, elements, width)
        while True:  # the one-fewer minimality, all in one batch
            core = [e for e in elements if e not in dropped]
            answers = checks.realizable([dropped | {e} for e in core])
            spare = next((e for e, ok in zip(core, answers) if not ok), None)
            if spare is None:
                break
            dropped |= {spare}
    return CoreResult(core, len(elements), len(checks.known), checks.batches, width,
                      time.perf_counter() - started)


def _deletion(checks: _Checks, elements: list[Element], width: int) -> frozenset:
    """One-by-one deletion in spec order, ``width`` prefixes a batch; the elements dropped."""
    dropped: frozenset = frozenset()
    queue = list(elements)
    while queue:
        batch = queue[:width]
        candidates = [dropped | frozenset(batch[:k + 1]) for k in range(len(batch))]
        answers = checks.realizable(candidates)
        # The drops that stay unrealizable, up to the first that does not.
        taken = next((k for k, ok in enumerate(answers) if ok), len(batch))
        if taken:
            dropped = candidates[taken - 1]
        # batch[taken], when there is one, is kept: the spec without it is realizable.
        queue = queue[taken + 1:] if taken < len(batch) else queue[len(batch):]
    return dropped
