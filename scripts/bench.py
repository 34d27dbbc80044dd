"""Benchmark the paper's two gridworld series: gr1split (several ways) against omega.

For every instance, in one run and back to back, these solvers each decide
realizability in a fresh process:

- ``mono``: ``gr1split check --method monolithic`` (the GR(1) fixpoint);
- ``dec1``: ``gr1split check --method decompose --jobs 1``;
- ``dec2``: ``gr1split check --method decompose --jobs 2`` (what a plain
  ``gr1split check`` runs here, with the default ``--reorder auto``);
- ``never`` and ``always``: ``dec2`` with ``--reorder never`` / ``always``,
  to measure the ``auto`` reordering policy against both fixed ones;
- ``synth``: ``gr1split synth -o FILE`` with ``dec2``'s options (the
  strategy written as JSON), to measure synth against check;
- ``omega``: ``scripts/omega_game.py``, the same game translated for omega's
  GR(1) solver (``omega.games.gr1.solve_streett_game``, the solver TuLiP
  users run), with Mealy turns, ``\\A \\E`` initial semantics and the
  integer ranges as explicit constraints (see that module).

The series are those of the paper (section VII): **Fig. 4** varies the grid
size t (wall density 0.1, 6 goals); **Fig. 5** fixes a 14x14 grid with wall
density 0.3 and varies the number n of goals. Instances come from
``scripts/gridworld.py`` with seeds 1..S, each written in both styles
(``--styles``): ``arith`` (arithmetic moves) and ``cells`` (one rule per
free cell, as gr1c specs and region-based front ends write motion). Both
styles are the same game, so every verdict must agree across styles too.
omega runs on the ``arith`` files only (``--omega-styles``).

Per run the parent records the wall time (from start to reaping the
process) and the peak resident size of the whole process tree: the largest
sum of RSS over the process and all its descendants, sampled every 20 ms,
and never less than the largest single-process ``ru_maxrss`` that ``wait4``
reports (which catches peaks shorter than a sample). RSS sums count pages
shared by forked workers once per process, so the tree figure is an upper
estimate of what the tree really holds.

Every run also records the verdict. All solvers must agree on every
instance (every repeat, both styles): on a disagreement, or a solver that fails
(exit status other than 0/1, unreadable output), the benchmark writes what
it has, keeps the spec as ``DISAGREEMENT-*.yaml`` / ``FAILED-*.yaml`` in
the output folder, prints a loud message and exits with status 3. A
timeout is recorded as such (it is no verdict, so it cannot disagree).

Each run also records its CPU seconds (user + system of the process and
the children it reaped, from ``wait4``): a parallel run whose wall time is
not below its CPU time got no parallelism (on a busy machine, say).

Outputs (default folder ``scripts/results/``): ``bench-MODE.md`` (tables of
medians and ratios per series and style: the solvers, then the reordering
policies with auto / best fixed, synth / check and the encoding's share of
a check; the targets of the issues evaluated, the machine and its load
average), ``bench-MODE.json`` (every run; ``bench-MODE.partial.json``
while the benchmark runs), ``fig4-MODE.png`` and ``fig5-MODE.png`` (median
time against t and n, log scale, min-max bars, one line per solver, one
panel per style, as the paper's Fig. 4 and Fig. 5). The table is printed too. ``--from-json`` redoes
the tables and plots of an earlier run without running anything.

Usage::

    make bench                                   # quick mode, installs the extra
    .venv/bin/python scripts/bench.py --mode quick   # about 3 min on 2 cores
    .venv/bin/python scripts/bench.py --mode full    # about 2 hours
    make bench BENCH_ARGS='--mode full'
    .venv/bin/python scripts/bench.py --fig4 8,14 --fig5 6 --seeds 2 --repeat 3
    .venv/bin/python scripts/bench.py --solvers dec1,dec2 --fig4 30 --fig5 12
    .venv/bin/python scripts/bench.py --solvers dec2,never,always --styles cells
    .venv/bin/python scripts/bench.py --from-json scripts/results/bench-full.json

Needs the ``bench`` extra (omega, matplotlib, psutil): omega's release
builds only with an older setuptools, hence the build constraint that
``make bench`` passes (``scripts/bench-constraints.txt``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = ROOT / "scripts"
sys.path.insert(0, str(SCRIPTS))

GR1SPLIT = str(Path(sys.executable).parent / "gr1split")
OMEGA_DRIVER = str(SCRIPTS / "omega_game.py")

SOLVERS = ("mono", "dec1", "dec2", "never", "always", "synth", "omega")
LABELS = {
    "mono": "monolithic",
    "dec1": "decomposed, 1 job",
    "dec2": "decomposed, 2 jobs",
    "never": "dec2, --reorder never",
    "always": "dec2, --reorder always",
    "synth": "synth (dec2)",
    "omega": "omega",
}
EXPECTED_METHOD = {
    "mono": "monolithic",
    "dec1": "decompose",
    "dec2": "decompose",
    "never": "decompose",
    "always": "decompose",
}
STYLES = ("arith", "cells")

MODES = {
    # Fig. 4: (sizes, density, goals); Fig. 5: (goal counts, size, density)
    "quick": dict(
        fig4=[8, 10, 14],
        fig5=[2, 4, 6],
        seeds=1,
        repeat=1,
        omega_timeout=60.0,
        timeout=120.0,
    ),
    "full": dict(
        fig4=[8, 10, 14, 18, 20, 22, 24, 26, 30],
        fig5=[2, 4, 6, 8, 10, 12, 14],
        seeds=3,
        repeat=2,
        omega_timeout=300.0,
        timeout=900.0,
    ),
}
FIG4_DENSITY, FIG4_GOALS = 0.1, 6
FIG5_SIZE, FIG5_DENSITY = 14, 0.3
SAMPLE_SECONDS = 0.02


class BenchFailure(Exception):
    """A disagreement or a failed solver: the benchmark must stop loudly."""


# ------------------------------------------------------------ measuring


class _TreeSampler:
    """Sums the RSS of a process and its descendants; keeps the maximum.

    On Linux it reads /proc directly and classifies each new pid once (its
    parent never changes while both live), which costs far less per sample
    than a full process-table scan; elsewhere it asks psutil.
    """

    def __init__(self, root: int):
        self.root = root
        self.peak = 0
        self.samples = 0
        self._tree = {root}
        self._others: set[int] = set()
        self._page = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096
        self._linux = Path("/proc/self/statm").exists()

    def _ppid(self, pid: int) -> int | None:
        try:
            text = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return None
        # the command name may hold spaces and parentheses: split after it
        return int(text[text.rindex(")") + 2 :].split()[1])

    def _rss(self, pid: int) -> int:
        try:
            return int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * self._page
        except (OSError, IndexError, ValueError):
            return 0

    def sample(self) -> None:
        if self._linux:
            pids = {int(p) for p in os.listdir("/proc") if p.isdigit()}
            self._tree &= pids | {self.root}
            self._others &= pids
            new = sorted(pids - self._tree - self._others)
            # a child may be newer (larger pid) than its parent's sibling:
            # classify until nothing changes
            changed = True
            while changed and new:
                changed = False
                rest = []
                for pid in new:
                    ppid = self._ppid(pid)
                    if ppid in self._tree:
                        self._tree.add(pid)
                        changed = True
                    else:
                        rest.append((pid, ppid))
                new = [pid for pid, _ in rest]
            self._others.update(new)
            total = sum(self._rss(pid) for pid in self._tree)
        else:  # pragma: no cover - not this machine
            import psutil

            try:
                proc = psutil.Process(self.root)
                procs = [proc, *proc.children(recursive=True)]
            except psutil.Error:
                return
            total = 0
            for p in procs:
                try:
                    total += p.memory_info().rss
                except psutil.Error:
                    pass
        self.samples += 1
        self.peak = max(self.peak, total)


@dataclass
class Measured:
    seconds: float
    returncode: int | None
    stdout: str
    stderr: str
    peak_rss: int  # bytes
    timed_out: bool
    cpu_seconds: float = 0.0  # user + system of the process and its reaped children


def run_measured(command: list[str], timeout: float) -> Measured:
    """Run `command` in a fresh process group; time it and sample its tree."""
    env = dict(os.environ)
    env.pop("GR1SPLIT_JOBS", None)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        started = time.perf_counter()
        proc = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=err,
            start_new_session=True,
            env=env,
        )
        sampler = _TreeSampler(proc.pid)
        done = threading.Event()
        timed_out = threading.Event()

        def watch() -> None:
            deadline = started + timeout
            while not done.is_set():
                sampler.sample()
                if time.perf_counter() > deadline:
                    timed_out.set()
                    try:
                        os.killpg(proc.pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    return
                done.wait(SAMPLE_SECONDS)

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - started
        done.set()
        watcher.join()
        proc.returncode = os.waitstatus_to_exitcode(status)
        # kill stragglers (a worker left behind by a killed parent)
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        out.seek(0)
        err.seek(0)
        # ru_maxrss is in KiB on Linux
        single = usage.ru_maxrss * (1 if sys.platform == "darwin" else 1024)
        return Measured(
            seconds=seconds,
            returncode=proc.returncode,
            stdout=out.read().decode("utf-8", "replace"),
            stderr=err.read().decode("utf-8", "replace"),
            peak_rss=max(sampler.peak, single),
            timed_out=timed_out.is_set(),
            cpu_seconds=usage.ru_utime + usage.ru_stime,
        )


def command_for(solver: str, spec: Path) -> list[str]:
    if solver == "omega":
        return [sys.executable, OMEGA_DRIVER, "--json", str(spec)]
    if solver == "synth":
        strategy = str(spec.with_suffix(".strategy.json"))
        return [GR1SPLIT, "synth", "-q", "--method", "decompose", "--jobs", "2",
                "-o", strategy, str(spec)]
    base = [GR1SPLIT, "check", "--json", "-q"]
    if solver == "mono":
        return [*base, "--method", "monolithic", "--jobs", "1", str(spec)]
    if solver in ("never", "always"):
        return [*base, "--reorder", solver, "--method", "decompose", "--jobs", "2", str(spec)]
    jobs = {"dec1": "1", "dec2": "2"}[solver]
    return [*base, "--method", "decompose", "--jobs", jobs, str(spec)]


# ------------------------------------------------------------- the runs


@dataclass
class Run:
    series: str  # fig4 | fig5
    point: int  # t for fig4, n for fig5
    size: int
    density: float
    goals: int
    seed: int
    repeat: int
    solver: str
    seconds: float | None  # None when skipped
    peak_rss: int | None
    realizable: bool | None  # None on timeout or skip
    status: str  # ok | timeout | skipped
    detail: dict[str, Any] = field(default_factory=dict)
    style: str = "arith"  # how scripts/gridworld.py wrote the instance


def instance_name(size: int, density: float, goals: int, seed: int, style: str) -> str:
    from gridworld import instance_stem

    return instance_stem(size, density, goals, seed, style)


def parse_verdict(solver: str, spec: Path, m: Measured) -> tuple[bool, dict]:
    """The verdict of a finished run; BenchFailure on anything unexpected."""
    where = f"{LABELS[solver]} on {spec.name}"
    if m.returncode not in (0, 1):
        raise BenchFailure(f"{where} exited with status {m.returncode}:\n{m.stderr[-2000:]}")
    if solver == "synth":
        return _synth_verdict(where, spec, m)
    try:
        data = json.loads(m.stdout)
    except json.JSONDecodeError:
        raise BenchFailure(f"{where}: output is not JSON: {m.stdout[:500]!r}") from None
    realizable = data.get("realizable")
    if not isinstance(realizable, bool):
        raise BenchFailure(f"{where}: no Boolean 'realizable' in {m.stdout[:500]!r}")
    if realizable != (m.returncode == 0):
        raise BenchFailure(f"{where}: exit status {m.returncode} but realizable={realizable}")
    if solver in EXPECTED_METHOD and data.get("method") != EXPECTED_METHOD[solver]:
        raise BenchFailure(
            f"{where}: ran method {data.get('method')!r}, not {EXPECTED_METHOD[solver]!r}"
        )
    keep = (
        "method",
        "seconds",
        "backend_seconds",
        "encode_seconds",
        "solve_seconds",
        "games",
        "workers",
        "import_seconds",
        "bdd_backend",
        "bdd",
    )
    return realizable, {k: data[k] for k in keep if k in data}


def _synth_verdict(where: str, spec: Path, m: Measured) -> tuple[bool, dict]:
    """synth's verdict is its exit status; a realizable spec leaves a strategy file."""
    strategy = spec.with_suffix(".strategy.json")
    if m.returncode == 1:
        if strategy.exists():
            raise BenchFailure(f"{where}: unrealizable, yet a strategy was written")
        return False, {}
    try:
        nodes = len(json.loads(strategy.read_text(encoding="utf-8"))["nodes"])
    except (OSError, ValueError, KeyError, TypeError):
        raise BenchFailure(f"{where}: realizable, but no readable strategy file") from None
    strategy.unlink()
    return True, {"strategy_nodes": nodes}


class Bench:
    def __init__(self, args: argparse.Namespace, folder: Path, partial: Path):
        self.args = args
        self.folder = folder
        self.partial = partial  # every run so far, rewritten after each instance
        self.runs: list[Run] = []
        self.omega_gave_up: dict[str, int] = {}  # series -> point of first timeout
        self.omega_styles = set(args.omega_styles)

    def log(self, text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    def warm_up(self, spec: Path) -> None:
        """One untimed run of each solver: fills the page cache and .pyc files."""
        for solver in self.args.solvers:
            run_measured(command_for(solver, spec), self.args.timeout)

    def instance(
        self, series: str, point: int, size: int, density: float, goals: int, seed: int
    ) -> None:
        """Every solver on the instance in every style; the verdicts must all agree."""
        from gridworld import gridworld, to_yaml

        specs = {}
        for style in self.args.styles:
            name = instance_name(size, density, goals, seed, style)
            specs[style] = self.folder / f"{name}.yaml"
            specs[style].write_text(to_yaml(gridworld(size, density, goals, seed, style), name))
        verdicts: dict[str, bool] = {}
        for repeat in range(self.args.repeat):
            # rotate the order so no solver always runs first (or last), and
            # reverse it every other repeat so none always runs right after
            # the same one (a slow `always` run before each synth, say)
            chosen = tuple((style, solver) for style in specs for solver in self.args.solvers)
            shift = (seed + repeat) % len(chosen)
            order = chosen[shift:] + chosen[:shift]
            for style, solver in order[::-1] if repeat % 2 else order:
                run = self.one(series, point, size, density, goals, seed, repeat, solver,
                               specs[style], style)
                self.runs.append(run)
                if run.realizable is not None:
                    verdicts[f"{style} {solver}#{repeat}"] = run.realizable
            if len(set(verdicts.values())) > 1:
                listing = ", ".join(
                    f"{k}: {'realizable' if v else 'unrealizable'}"
                    for k, v in sorted(verdicts.items())
                )
                kept = []
                for spec in specs.values():
                    kept.append(self.args.output / f"DISAGREEMENT-{spec.name}")
                    shutil.copyfile(spec, kept[-1])
                raise BenchFailure(
                    f"the solvers DISAGREE on {spec.stem} ({listing}); the specs are kept as "
                    + ", ".join(map(str, kept))
                )
        for spec in specs.values():
            spec.unlink()
        self.partial.write_text(
            json.dumps({"runs": [asdict(r) for r in self.runs]}) + "\n", encoding="utf-8"
        )

    def one(self, series, point, size, density, goals, seed, repeat, solver, spec,
            style) -> Run:
        base = dict(
            series=series,
            point=point,
            size=size,
            density=density,
            goals=goals,
            seed=seed,
            repeat=repeat,
            solver=solver,
            style=style,
        )
        if solver == "omega" and style not in self.omega_styles:
            return Run(**base, seconds=None, peak_rss=None, realizable=None, status="skipped",
                       detail={"reason": f"omega runs on the {', '.join(self.omega_styles)}"
                               " style only (--omega-styles)"})
        gave_up = self.omega_gave_up.get((series, style), point)
        if solver == "omega" and point > gave_up:
            return Run(
                **base,
                seconds=None,
                peak_rss=None,
                realizable=None,
                status="skipped",
                detail={
                    "reason": f"omega timed out at {gave_up} in this series"
                },
            )
        timeout = self.args.omega_timeout if solver == "omega" else self.args.timeout
        m = run_measured(command_for(solver, spec), timeout)
        if m.timed_out:
            self.log(f"  {series} {point} seed {seed} {style} {solver}:"
                     f" TIMEOUT after {timeout:.0f} s")
            if solver == "omega" and not self.args.omega_keep_going:
                self.omega_gave_up.setdefault((series, style), point)
            return Run(
                **base,
                seconds=m.seconds,
                peak_rss=m.peak_rss,
                realizable=None,
                status="timeout",
                detail={"timeout": timeout},
            )
        try:
            realizable, detail = parse_verdict(solver, spec, m)
        except BenchFailure:
            shutil.copyfile(spec, self.args.output / f"FAILED-{spec.name}")
            raise
        self.log(
            f"  {series} {point:>2} seed {seed} {style:>5} {solver:>6}: {m.seconds:7.3f} s"
            f" (cpu {m.cpu_seconds:6.2f})"
            f" {m.peak_rss / 2**20:6.1f} MiB"
            f" {'realizable' if realizable else 'unrealizable'}"
        )
        detail["cpu_seconds"] = round(m.cpu_seconds, 3)
        return Run(
            **base,
            seconds=m.seconds,
            peak_rss=m.peak_rss,
            realizable=realizable,
            status="ok",
            detail=detail,
        )

    def series(self) -> None:
        a = self.args
        for point in a.fig4:
            self.log(f"Fig. 4: {point}x{point}, density {FIG4_DENSITY}, {FIG4_GOALS} goals")
            for seed in range(1, a.seeds + 1):
                self.instance("fig4", point, point, FIG4_DENSITY, FIG4_GOALS, seed)
        for point in a.fig5:
            self.log(f"Fig. 5: {FIG5_SIZE}x{FIG5_SIZE}, density {FIG5_DENSITY}, {point} goals")
            for seed in range(1, a.seeds + 1):
                self.instance("fig5", point, FIG5_SIZE, FIG5_DENSITY, point, seed)


# ------------------------------------------------------------ reporting


@dataclass
class Cell:
    """The median of one solver at one point, and what qualifies it."""

    value: float | None  # seconds (a lower bound when `bounded`)
    bounded: bool  # some runs timed out: the true median is at least value
    runs: int
    timeouts: int
    skipped: int
    peak_rss: int | None  # max over the point's runs

    def text(self) -> str:
        if self.value is None:
            return "skipped" if self.skipped else "-"
        if self.bounded and self.timeouts * 2 >= self.runs + self.timeouts:
            return f"timeout (>{self.value:.0f})"
        prefix = ">=" if self.bounded else ""
        return f"{prefix}{self.value:.3f}"


def _cell(runs: list[Run]) -> Cell:
    done = [r for r in runs if r.status in ("ok", "timeout")]
    timeouts = sum(r.status == "timeout" for r in runs)
    skipped = sum(r.status == "skipped" for r in runs)
    rss = [r.peak_rss for r in done if r.peak_rss is not None]
    if not done:
        return Cell(None, False, 0, timeouts, skipped, None)
    value = statistics.median(
        r.detail["timeout"] if r.status == "timeout" else r.seconds for r in done
    )
    return Cell(
        value, timeouts > 0, len(done) - timeouts, timeouts, skipped, max(rss) if rss else None
    )


def _pairs(runs: list[Run], top: str, bottom: str) -> tuple[float | None, bool]:
    """Median over instances and repeats of seconds(top) / seconds(bottom).

    A timed-out `top` run counts with its timeout (a lower bound), and the
    result is then marked as one; a skipped or timed-out `bottom` run drops
    the pair.
    """
    index = {(r.seed, r.repeat, r.solver): r for r in runs}
    ratios, bounded = [], False
    for (seed, repeat, solver), r in index.items():
        if solver != top or r.status == "skipped":
            continue
        b = index.get((seed, repeat, bottom))
        if b is None or b.status != "ok":
            continue
        if r.status == "timeout":
            bounded = True
            ratios.append(r.detail["timeout"] / b.seconds)
        else:
            ratios.append(r.seconds / b.seconds)
    if not ratios:
        return None, False
    return statistics.median(ratios), bounded


def _ratio_text(value: tuple[float | None, bool]) -> str:
    ratio, bounded = value
    if ratio is None:
        return "-"
    return f"{'>=' if bounded else ''}{ratio:.2f}"


RATIOS = (
    ("mono", "dec1", "mono / dec1"),
    ("mono", "dec2", "mono / dec2"),
    ("dec1", "dec2", "dec1 / dec2"),
    ("omega", "dec2", "omega / dec2"),
    ("omega", "mono", "omega / mono"),
)


def _best_fixed(runs: list[Run], cpu: bool = False) -> tuple[float | None, bool]:
    """Median over instances and repeats of auto / min(never, always), auto being dec2.

    Each run pairs the three on one instance, back to back. A fixed policy
    that timed out counts with its timeout; auto timing out makes the ratio
    a lower bound. With ``cpu`` the ratio is of CPU seconds (process and
    workers), which a loaded machine disturbs much less than wall time.
    """
    def seconds(r: Run) -> float:
        if r.status == "timeout":
            return r.detail["timeout"]
        return r.detail["cpu_seconds"] if cpu else r.seconds

    index = {(r.seed, r.repeat, r.solver): r for r in runs}
    ratios, bounded = [], False
    for (seed, repeat, solver), auto in index.items():
        if solver != "dec2" or auto.status == "skipped":
            continue
        fixed = [index.get((seed, repeat, policy)) for policy in ("never", "always")]
        if any(f is None or f.status not in ("ok", "timeout") for f in fixed):
            continue
        bounded = bounded or auto.status == "timeout"
        ratios.append(seconds(auto) / min(seconds(f) for f in fixed))
    if not ratios:
        return None, False
    return statistics.median(ratios), bounded


def _encode_share(runs: list[Run]) -> float | None:
    """Median over dec2 runs of encode_seconds / seconds (the in-process check)."""
    shares = [
        r.detail["encode_seconds"] / r.detail["seconds"]
        for r in runs
        if r.solver == "dec2" and r.status == "ok" and r.detail.get("seconds")
    ]
    return statistics.median(shares) if shares else None


RowKey = tuple[str, str, int]
"""(series, style, point)."""


def summary(runs: list[Run]) -> dict[RowKey, dict[str, Any]]:
    rows: dict[RowKey, dict[str, Any]] = {}
    for r in runs:
        rows.setdefault((r.series, r.style, r.point), {"runs": []})["runs"].append(r)
    for row in rows.values():
        row["cells"] = {s: _cell([r for r in row["runs"] if r.solver == s]) for s in SOLVERS}
        row["ratios"] = {label: _pairs(row["runs"], top, bottom) for top, bottom, label in RATIOS}
        row["auto / best fixed"] = _best_fixed(row["runs"])
        row["auto / best fixed, cpu"] = _best_fixed(row["runs"], cpu=True)
        row["synth / check"] = _pairs(row["runs"], "synth", "dec2")
        row["encode share"] = _encode_share(row["runs"])
        verdicts = [r.realizable for r in row["runs"] if r.realizable is not None]
        instances = {(r.seed) for r in row["runs"]}
        row["instances"] = len(instances)
        real = {r.seed for r in row["runs"] if r.realizable}
        row["verdict"] = f"{len(real)}/{len(instances)} real." if verdicts else "-"
    return rows


def _pool(runs: list[Run]) -> str:
    """In how many dec2 runs gr1split started its worker pool (workers > 1)."""
    done = [r for r in runs if r.solver == "dec2" and r.status == "ok"]
    if not done or any("workers" not in r.detail for r in done):
        return "?"
    return f"{sum(r.detail['workers'] > 1 for r in done)}/{len(done)}"


def _mib(value: int | None) -> str:
    return "-" if value is None else f"{value / 2**20:.0f}"


MAIN_SOLVERS = ("mono", "dec1", "dec2", "omega")


def _point_rows(rows, series: str, style: str):
    for (s, st, point), row in sorted(rows.items()):
        if s == series and st == style:
            yield (f"{point}x{point}" if series == "fig4" else str(point)), row


def table(rows, series: str, style: str) -> list[str]:
    """The solvers against each other and omega, with the default reordering."""
    head = "t" if series == "fig4" else "n"
    lines = [
        f"| {head} | inst. | verdict | mono s | dec1 s | dec2 s | omega s | "
        + " | ".join(label for _, _, label in RATIOS)
        + " | dec2 pool | peak RSS MiB mono / dec1 / dec2 / omega |",
        "|" + "---|" * (9 + len(RATIOS)),
    ]
    for label, row in _point_rows(rows, series, style):
        cells = row["cells"]
        lines.append(
            f"| {label} | {row['instances']} | {row['verdict']} | "
            + " | ".join(cells[x].text() for x in MAIN_SOLVERS)
            + " | "
            + " | ".join(_ratio_text(row["ratios"][lab]) for _, _, lab in RATIOS)
            + f" | {_pool(row['runs'])} | "
            + " / ".join(_mib(cells[x].peak_rss) for x in MAIN_SOLVERS)
            + " |"
        )
    return lines


def policy_table(rows, series: str, style: str) -> list[str]:
    """The reordering policies of dec2, synth against check, the encoding's share."""
    head = "t" if series == "fig4" else "n"
    lines = [
        f"| {head} | auto s | never s | always s | auto / best fixed | same, CPU s"
        " | synth s | synth / check | strategy nodes | encode share of check |",
        "|" + "---|" * 10,
    ]
    for label, row in _point_rows(rows, series, style):
        cells = row["cells"]
        nodes = [r.detail["strategy_nodes"] for r in row["runs"]
                 if r.solver == "synth" and "strategy_nodes" in r.detail]
        share = row["encode share"]
        lines.append(
            f"| {label} | "
            + " | ".join(cells[x].text() for x in ("dec2", "never", "always"))
            + f" | {_ratio_text(row['auto / best fixed'])}"
            + f" | {_ratio_text(row['auto / best fixed, cpu'])} | {cells['synth'].text()}"
            + f" | {_ratio_text(row['synth / check'])}"
            + f" | {f'{statistics.median(nodes):.0f}' if nodes else '-'}"
            + f" | {'-' if share is None else f'{share:.0%}'} |"
        )
    return lines


def targets(rows) -> list[str]:
    """The issue's targets, measured: one line each, MET / NOT MET."""
    out = []

    def mark(ok: bool | None) -> str:
        return "n/a" if ok is None else ("MET" if ok else "NOT MET")

    # 1. dec2 >= 1.7x faster than dec1 on 14x14 with n >= 6
    pts = [
        (k, r)
        for k, r in sorted(rows.items())
        if (k[0] == "fig5" and k[2] >= 6) or (k[0] == "fig4" and k[2] == 14)
    ]
    vals = [(k, r["ratios"]["dec1 / dec2"][0]) for k, r in pts]
    vals = [(k, v) for k, v in vals if v is not None]
    ok = all(v >= 1.7 for _, v in vals) if vals else None
    detail = ", ".join(f"{_pt(k)}: {v:.2f}" for k, v in vals) or "no such point run"
    out.append(
        f"- 2 jobs >= 1.7x faster than 1 job on 14x14 with n >= 6:"
        f" **{mark(ok)}** (dec1 / dec2 = {detail})"
    )
    # 2. decomposed faster than monolithic at every point
    for dec in ("dec1", "dec2"):
        vals = [(k, r["ratios"][f"mono / {dec}"][0]) for k, r in sorted(rows.items())]
        vals = [(k, v) for k, v in vals if v is not None]
        ok = all(v > 1 for _, v in vals) if vals else None
        slow = [f"{_pt(k)}: {v:.2f}" for k, v in vals if v <= 1]
        out.append(
            f"- decomposed ({dec}) faster than monolithic at every point:"
            f" **{mark(ok)}**"
            + (
                f" (mono / {dec} <= 1 at {', '.join(slow)})"
                if slow
                else f" (mono / {dec} from {min(v for _, v in vals):.2f}"
                f" to {max(v for _, v in vals):.2f})"
                if vals
                else ""
            )
        )
    # 3. ours >= 5x faster than omega on the paper's 14x14 instances
    pts = [
        (k, r)
        for k, r in sorted(rows.items())
        if k[0] == "fig5" or (k[0] == "fig4" and k[2] == 14)
    ]
    for ours in ("dec2", "dec1", "mono"):
        vals = [
            (
                k,
                r["ratios"][f"omega / {ours}"]
                if f"omega / {ours}" in r["ratios"]
                else _pairs(r["runs"], "omega", ours),
            )
            for k, r in pts
        ]
        vals = [(k, v) for k, v in vals if v[0] is not None]
        ok = all(v[0] >= 5 for _, v in vals) if vals else None
        detail = ", ".join(f"{_pt(k)}: {_ratio_text(v)}" for k, v in vals)
        out.append(
            f"- ours ({ours}) >= 5x faster than omega on the 14x14 points:"
            f" **{mark(ok)}** (omega / {ours} = {detail or 'none run'})"
        )
    out.append(
        "- memory: the peak RSS of the whole process tree is in every row"
        " (last column, the maximum over the row's runs)"
    )
    # issue 11: the reordering policy, synth at the cost of check, the encoding
    out.append(_every(rows, "auto within 1.2x of the better of never and always at every point",
                      lambda k, r: r["auto / best fixed"][0], lambda v: v <= 1.2,
                      "auto / best fixed"))
    out.append(_every(rows, "the same in CPU seconds",
                      lambda k, r: r["auto / best fixed, cpu"][0], lambda v: v <= 1.2,
                      "auto / best fixed (CPU)"))
    out.append(_every(rows, "synth <= 2x check at every point from 14x14 up",
                      lambda k, r: r["synth / check"][0] if k[0] == "fig5" or k[2] >= 14
                      else None, lambda v: v <= 2, "synth / check"))
    out.append(_every(rows, "encoding under 10 % of a check at every point",
                      lambda k, r: r["encode share"], lambda v: v < 0.1, "encode share",
                      percent=True))
    return out


def _every(rows, claim: str, value_of, holds, name: str, percent: bool = False) -> str:
    """One target line: does ``holds`` accept ``value_of`` at every point that has one?"""
    values = [(k, value_of(k, r)) for k, r in sorted(rows.items())]
    values = [(k, v) for k, v in values if v is not None]
    if not values:
        return f"- {claim}: **n/a** (no such point run)"
    shown = (lambda v: f"{v:.0%}") if percent else (lambda v: f"{v:.2f}")
    failing = [f"{_pt(k)}: {shown(v)}" for k, v in values if not holds(v)]
    low, high = min(v for _, v in values), max(v for _, v in values)
    if failing:
        return f"- {claim}: **NOT MET** ({name} fails at {', '.join(failing)})"
    return f"- {claim}: **MET** ({name} from {shown(low)} to {shown(high)})"


def _pt(key: RowKey) -> str:
    series, style, point = key
    return f"{style} t={point}" if series == "fig4" else f"{style} n={point}"


def plot(rows, series: str, path: Path, title: str) -> None:
    """Median time against t or n, one panel per style, one line per solver."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    looks = {
        "mono": ("tab:blue", "o"),
        "dec1": ("tab:orange", "s"),
        "dec2": ("tab:green", "^"),
        "never": ("tab:olive", "v"),
        "always": ("tab:purple", "<"),
        "synth": ("tab:brown", "P"),
        "omega": ("tab:red", "D"),
    }
    styles = [st for st in STYLES if any(k[0] == series and k[1] == st for k in rows)]
    fig, axes = plt.subplots(1, max(len(styles), 1), figsize=(6.4 * max(len(styles), 1), 4.6),
                             dpi=120, sharey=True, squeeze=False)
    for ax, style in zip(axes[0], styles):
        keys = sorted(k for k in rows if k[0] == series and k[1] == style)
        for solver in SOLVERS:
            _plot_solver(ax, rows, keys, solver, *looks[solver])
        ax.set_yscale("log")
        plain = matplotlib.ticker.FuncFormatter(lambda y, _: f"{y:g}")
        # label the minor ticks 2, 3 and 5 of each decade only
        some = matplotlib.ticker.FuncFormatter(
            lambda y, _: f"{y:g}" if f"{y:.0e}"[0] in "235" else "")
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(some)
        ax.tick_params(axis="y", which="minor", labelsize=7)
        ax.set_xlabel("grid size t (t x t)" if series == "fig4"
                      else "number of liveness guarantees n")
        ax.set_ylabel("wall time per run, s (median; bars: min-max)")
        ax.set_title(f"{title}; {style} style", fontsize=9)
        ax.set_xticks([k[2] for k in keys])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _plot_solver(ax, rows, keys, solver: str, colour: str, marker: str) -> None:
    xs, ys, lo, hi, tx, ty = [], [], [], [], [], []
    for key in keys:
        row = rows[key]
        cell = row["cells"][solver]
        if cell.value is None:
            continue
        if cell.bounded:
            tx.append(key[2])
            ty.append(cell.value)
            continue
        times = [r.seconds for r in row["runs"] if r.solver == solver and r.status == "ok"]
        xs.append(key[2])
        ys.append(cell.value)
        lo.append(cell.value - min(times))
        hi.append(max(times) - cell.value)
    if xs:
        ax.errorbar(xs, ys, yerr=[lo, hi], color=colour, marker=marker, capsize=3,
                    label=LABELS[solver])
    if tx:
        ax.scatter(tx, ty, facecolors="none", edgecolors=colour, marker=marker, s=60,
                   label=f"{LABELS[solver]} (timeout, lower bound)")


def _versions() -> str:
    from importlib import metadata

    parts = []
    for name in ("gr1split", "dd", "omega"):
        try:
            parts.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{name} (not installed)")
    return ", ".join(parts) + f", Python {platform.python_version()}"


def _load() -> str:
    if not hasattr(os, "getloadavg"):
        return "?"
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def meta(
    args: argparse.Namespace, elapsed: float, error: str | None, load_start: str
) -> dict[str, Any]:
    """What the report says about the run besides the runs themselves."""
    return {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "cores": os.cpu_count(),
        "versions": _versions(),
        "elapsed": round(elapsed, 1),
        "load_start": load_start,
        "load_end": _load(),
        "command": " ".join(["scripts/bench.py", *sys.argv[1:]]),
        "settings": {
            k: getattr(args, k)
            for k in (
                "mode",
                "fig4",
                "fig5",
                "seeds",
                "repeat",
                "omega_timeout",
                "timeout",
                "omega_keep_going",
                "solvers",
                "styles",
                "omega_styles",
            )
        },
        "error": error,
    }


def report(runs: list[Run], info: dict[str, Any], name: str) -> str:
    rows = summary(runs)
    a = info["settings"]
    error = info["error"]
    lines = [
        f"# gr1split benchmark: {name}",
        "",
        f"{info['date']}, {info['cores']} cores, {info['versions']};"
        f" {info['elapsed']:.0f} s in all; load average {info['load_start']}"
        f" at the start, {info['load_end']} at the end.",
        f"Seeds 1..{a['seeds']}, {a['repeat']} repeat(s) each; timeouts: omega"
        f" {a['omega_timeout']:.0f} s, gr1split {a['timeout']:.0f} s;"
        f" solvers {', '.join(a.get('solvers', SOLVERS))}. Command:"
        f" `{info['command']}`.",
        "",
    ]
    if error:
        lines += ["## BENCHMARK FAILED", "", "```", error, "```", ""]
    lines += [
        "Times are wall seconds of a whole `gr1split check` (or omega driver)"
        " process, start-up included: the median over the seeds and repeats."
        " Ratios are medians of the per-run ratios (each run pairs the four"
        " solvers on one instance, back to back); `>=` marks a lower bound"
        " from a timeout. mono = `--method monolithic`, dec1 / dec2 ="
        " `--method decompose --jobs 1 / 2`, omega = omega's GR(1) solver"
        " (`scripts/omega_game.py`). dec2 pool: in how many dec2 runs"
        " gr1split started its process pool (it plays the games in-process"
        " while they are small). Peak RSS: the whole process tree"
        " (max over the row's runs). Policy tables: auto = dec2 (the default"
        " `--reorder auto`), never / always = dec2 with that `--reorder`;"
        " auto / best fixed is the median of per-run auto / min(never, always),"
        " in wall and in CPU seconds (process and workers; a loaded machine"
        " disturbs CPU seconds far less);"
        " synth = `gr1split synth -o FILE` with dec2's options, synth / check the"
        " median of per-run synth / dec2; encode share = encode_seconds /"
        " seconds of dec2's JSON (in-process: the seconds count loading dd and"
        " starting CUDD, backend_seconds, which encode_seconds does not). Styles:"
        " `arith` = arithmetic moves, `cells` = one rule per free cell"
        " (scripts/gridworld.py --style).",
        "",
        *_series_section(rows, "fig4", name,
                         f"Fig. 4: t x t grid, wall density {FIG4_DENSITY}, {FIG4_GOALS} goals",
                         a.get("styles", ["arith"])),
        *_series_section(rows, "fig5", name,
                         f"Fig. 5: {FIG5_SIZE}x{FIG5_SIZE} grid, wall density {FIG5_DENSITY},"
                         " n goals", a.get("styles", ["arith"])),
        "## Targets (as measured in this run)",
        "",
        *targets(rows),
        "",
    ]
    skipped = sorted(
        {(r.series, r.detail.get("reason", "")) for r in runs if r.status == "skipped"}
    )
    if skipped:
        lines += [
            "omega was skipped on some rows ("
            + "; ".join(f"{s}: {why}" for s, why in skipped)
            + "); `--omega-keep-going` runs it past a timeout, `--omega-styles` on"
            " other styles.",
            "",
        ]
    return "\n".join(lines)


def _series_section(rows, series: str, name: str, title: str, styles) -> list[str]:
    lines = [f"## {title}", ""]
    for style in styles:
        lines += [
            f"### {style} style: the solvers", "", *table(rows, series, style), "",
            f"### {style} style: reordering policies (dec2), synth, encoding", "",
            *policy_table(rows, series, style), "",
        ]
    figure = "Fig. 4" if series == "fig4" else "Fig. 5"
    return lines + [f"![{figure}]({series}-{name}.png)", ""]


def write_outputs(
    runs: list[Run], info: dict[str, Any], folder: Path, name: str, plots: bool
) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    text = report(runs, info, name)
    (folder / f"bench-{name}.md").write_text(text + "\n", encoding="utf-8")
    (folder / f"bench-{name}.json").write_text(
        json.dumps({"name": name, **info, "runs": [asdict(r) for r in runs]}, indent=1) + "\n",
        encoding="utf-8",
    )
    if plots and runs:
        rows = summary(runs)
        plot(
            rows,
            "fig4",
            folder / f"fig4-{name}.png",
            f"Gridworld t x t, wall density {FIG4_DENSITY}, {FIG4_GOALS} goals (cf. paper Fig. 4)",
        )
        plot(
            rows,
            "fig5",
            folder / f"fig5-{name}.png",
            f"Gridworld {FIG5_SIZE}x{FIG5_SIZE}, wall density {FIG5_DENSITY},"
            " n goals (cf. paper Fig. 5)",
        )
    return text


# ------------------------------------------------------------------ main


def _names(text: str) -> list[str]:
    names = [x.strip() for x in text.split(",") if x.strip()]
    bad = sorted(set(names) - set(SOLVERS))
    if bad or not names:
        raise argparse.ArgumentTypeError(f"not solvers: {bad or text!r}")
    return [s for s in SOLVERS if s in names]


def _style_names(text: str) -> list[str]:
    names = [x.strip() for x in text.split(",") if x.strip()]
    bad = sorted(set(names) - set(STYLES))
    if bad or not names:
        raise argparse.ArgumentTypeError(f"not styles: {bad or text!r}")
    return [s for s in STYLES if s in names]


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(",") if x.strip()] if text else []


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Time gr1split (monolithic, decomposed with 1 and 2 jobs) and"
        " omega on the paper's gridworld series (Fig. 4 and Fig. 5).",
        epilog="example: .venv/bin/python scripts/bench.py --mode quick",
    )
    parser.add_argument(
        "--mode",
        choices=sorted(MODES),
        default="quick",
        help="quick (about 3 min on 2 cores, default) or full (about 2 hours)",
    )
    parser.add_argument("--fig4", type=_ints, help="grid sizes t, e.g. 8,10,14")
    parser.add_argument("--fig5", type=_ints, help="goal counts n, e.g. 2,6,12")
    parser.add_argument("--seeds", type=int, help="instances per point (seeds 1..S)")
    parser.add_argument("--repeat", type=int, help="runs per instance and solver")
    parser.add_argument("--omega-timeout", type=float, help="seconds per omega run")
    parser.add_argument("--timeout", type=float, help="seconds per gr1split run")
    parser.add_argument(
        "--solvers",
        type=_names,
        default=list(SOLVERS),
        help="comma-separated subset of " + ",".join(SOLVERS) + " (default: all)",
    )
    parser.add_argument(
        "--styles",
        type=_style_names,
        default=list(STYLES),
        help="comma-separated gridworld styles, arith,cells (default: both)",
    )
    parser.add_argument(
        "--omega-styles",
        type=_style_names,
        default=["arith"],
        help="the styles omega runs on (default: arith; on cells it is very slow)",
    )
    parser.add_argument(
        "--omega-keep-going",
        action="store_true",
        help="run omega on larger points after a timeout too",
    )
    parser.add_argument(
        "--output",
        type=Path,
        default=SCRIPTS / "results",
        help="output folder (default: scripts/results)",
    )
    parser.add_argument(
        "--name", help="output name instead of the mode's (bench-NAME.md, figN-NAME.png)"
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    parser.add_argument(
        "--from-json",
        type=Path,
        metavar="BENCH.json",
        help="run nothing: rewrite the tables and plots of an earlier run from its JSON",
    )
    args = parser.parse_args(argv)
    if args.from_json:
        data = json.loads(args.from_json.read_text(encoding="utf-8"))
        runs = [Run(**r) for r in data.pop("runs")]
        name = args.name or data.pop("name")
        info = {
            k: data[k]
            for k in (
                "date",
                "cores",
                "versions",
                "elapsed",
                "load_start",
                "load_end",
                "command",
                "settings",
                "error",
            )
        }
        print(write_outputs(runs, info, args.output, name, not args.no_plots))
        return 3 if info["error"] else 0
    for key, value in MODES[args.mode].items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    name = args.name or args.mode
    for module in ("omega", "matplotlib"):
        try:
            __import__(module)
        except ImportError:
            parser.error(f"{module} is missing: install the bench extra (make bench does it)")
    if not Path(GR1SPLIT).exists():
        parser.error(f"no gr1split at {GR1SPLIT}: run this with the venv's python")
    args.output.mkdir(parents=True, exist_ok=True)
    load_start = _load()
    started = time.perf_counter()
    error = None
    with tempfile.TemporaryDirectory(prefix="gr1split-bench-") as folder:
        partial = args.output / f"bench-{name}.partial.json"
        bench = Bench(args, Path(folder), partial)
        try:
            from gridworld import gridworld, to_yaml

            warm = Path(folder) / "warm-up.yaml"
            warm.write_text(to_yaml(gridworld(6, 0.1, 2, 1)))
            bench.warm_up(warm)
            bench.series()
        except BenchFailure as failure:
            error = str(failure)
        except KeyboardInterrupt:
            error = "interrupted"
        elapsed = time.perf_counter() - started
        info = meta(args, elapsed, error, load_start)
        text = write_outputs(bench.runs, info, args.output, name, not args.no_plots)
        partial.unlink(missing_ok=True)
    print(text)
    print(
        f"\nwritten: {args.output}/bench-{name}.md, bench-{name}.json"
        + ("" if args.no_plots else f", fig4-{name}.png, fig5-{name}.png"),
        file=sys.stderr,
    )
    if error:
        bar = "!" * 72
        print(f"\n{bar}\nBENCHMARK FAILED: {error}\n{bar}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
