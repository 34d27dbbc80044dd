"""Many specs in one run, for CI: ``gr1split check SPEC...`` and ``synth SPEC... -o DIR/``.

A batch is a list of spec files (a directory stands for every spec file under
it, searched recursively by the extensions of :mod:`gr1split.lang.loader`, in
sorted order; ``-`` is standard input, at most once). Each spec is one task
of :func:`gr1split.run.isolated.run_isolated`: with two specs or more, every spec
runs in a forked worker of its own, ``--jobs`` at a time, and plays its
decomposed games in-process; a lone spec runs in this process as a single
``check`` would, its games fanned out over the pool. A spec that crashes its
worker fails alone.

Every spec has an expected verdict: the manifest's (``--expect-from``), else
its own (``expect:`` in YAML, ``# expect:`` in structured slugs), else
realizable. Its :class:`Report` says ``pass`` (the verdict expected),
``fail`` (another verdict), ``error`` (bad input, or a run that could not
finish) or ``skipped`` (not finished when ``--fail-fast`` stopped the batch).
Reports come in the order the specs were given, whatever order they finish
in. The exit status of the batch (:func:`exit_status`): 3 if any spec could
not be run to its end, else 2 if any is bad input, else 1 if any verdict is
not the expected one, else 0.
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

from gr1split.errors import Location, RunError, SpecError, UsageError
from gr1split.lang.spec import VERDICTS, expected_verdict

STATUSES = ("pass", "fail", "error", "skipped")
# A spec's worker reports its games' progress at most this often.
PROGRESS_INTERVAL_SECONDS = 0.2


@dataclass(frozen=True)
class Entry:
    """One spec of the batch."""

    path: str  # as the reports name it ("<stdin>" for standard input)
    spec_format: str | None  # None: from the extension
    name: str  # its name below the folder searched (a file given: its file name)
    stdin: bytes | None = None  # standard input's content, read before any worker starts

    @property
    def argument(self) -> str:
        """What the loader reads: the path, or ``-``."""
        return "-" if self.stdin is not None else self.path


def collect(arguments: list[str], spec_format: str | None) -> list[Entry]:
    """The batch's specs: files as given, directories searched, ``-`` once.

    ``spec_format`` applies to standard input and to the files named
    explicitly; a file found in a directory is read by its extension.
    """
    if arguments.count("-") > 1:
        raise UsageError("'-' (standard input) may be given only once")
    entries = []
    for argument in arguments:
        if argument == "-":
            entries.append(Entry("<stdin>", spec_format, "stdin", sys.stdin.buffer.read()))
        elif os.path.isdir(argument):
            found = _spec_files(argument)
            if not found:
                from gr1split.lang.loader import spec_extensions

                raise UsageError(f"no spec file ({', '.join(spec_extensions())}) "
                                 f"under the directory {argument}")
            for relative in found:
                entries.append(Entry(os.path.join(argument, *relative), None, "/".join(relative)))
        else:
            entries.append(Entry(argument, spec_format, Path(argument).name))
    return entries


def _spec_files(folder: str) -> list[tuple[str, ...]]:
    """Every spec file under ``folder`` (hidden files and folders left out), as path parts."""
    from gr1split.lang.loader import spec_extensions

    extensions = tuple(spec_extensions())
    found = []
    for root, folders, files in os.walk(folder):
        folders[:] = [f for f in folders if not f.startswith(".")]
        parts = Path(os.path.relpath(root, folder)).parts
        parts = () if parts == (".",) else parts
        found += [(*parts, f) for f in files
                  if f.lower().endswith(extensions) and not f.startswith(".")]
    return sorted(found)


def read_manifest(path: str) -> dict[str, str]:
    """Expected verdicts from a ``path<TAB>verdict`` manifest, by the spec's real path.

    Further tab-separated fields are ignored; blank lines and lines that
    start with ``#`` are skipped, and so is a first line ``file<TAB>verdict``
    or ``path<TAB>verdict`` (a header). A relative path is relative to the
    manifest's folder. A malformed line is an input error at its place.
    """
    from gr1split.lang.loader import decode

    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise SpecError(f"cannot read the manifest: {exc.strerror}", Location(path, 1, 1)) from None
    folder = os.path.dirname(os.path.abspath(path))
    expected: dict[str, str] = {}
    first: dict[str, Location] = {}
    for number, line in enumerate(decode(data, path).splitlines(), start=1):
        fields = line.rstrip("\r").split("\t")
        if not line.strip() or line.startswith("#"):
            continue
        if number == 1 and fields[0] in ("file", "path") and fields[1:2] == ["verdict"]:
            continue
        if len(fields) < 2 or not fields[0]:
            raise SpecError("a manifest line is path<TAB>verdict", Location(path, number, 1),
                            line)
        where = Location(path, number, len(fields[0]) + 2)
        verdict = expected_verdict(fields[1].strip(), where, line)
        key = os.path.realpath(os.path.join(folder, fields[0]))
        if key in expected:
            raise SpecError(f"{fields[0]} is listed twice (first at {first[key]})",
                            Location(path, number, 1), line)
        expected[key], first[key] = verdict, Location(path, number, 1)
    return expected


@dataclass(frozen=True)
class Job:
    """What every spec of the batch is asked."""

    command: str  # "check" or "synth"
    options: dict  # the keywords of gr1split.solve.Options, progress left out
    output_format: str = "json"  # synth: a format of gr1split.output.writers


@dataclass
class Outcome:
    """What a worker found for one spec (it crosses back to the parent, pickled)."""

    seconds: float  # reading, solving and, for synth, rendering
    verdict: str | None = None  # one of VERDICTS; None when it failed
    expect: str | None = None  # what the spec says it expects
    result: dict | None = None  # the check's --json object
    warnings: list[str] = field(default_factory=list)
    detail: list[str] = field(default_factory=list)  # what -v shows
    error: dict | None = None  # {"kind": "input" or "run", "message", "file", "line", ...}
    strategy: str | None = None  # synth: the rendered strategy


class _Relay:
    """The solver's progress sink in a worker: its games' reports, a few a second."""

    def __init__(self, send: Callable):
        self._send = send
        self._last = 0.0

    def game(self, name: str, status: str, ring: int, nodes: int) -> None:
        now = time.monotonic()
        if now - self._last >= PROGRESS_INTERVAL_SECONDS:
            self._last = now
            self._send((name, status, ring, nodes))


def solve_entry(entry: Entry, job: Job, send: Callable) -> Outcome:
    """Read, solve and (synth) render one spec; its errors become the outcome's."""
    from gr1split import solve
    from gr1split.lang import loader

    started = time.perf_counter()
    outcome = Outcome(0.0)
    try:
        spec = loader.load_spec(entry.argument, entry.spec_format, entry.stdin)
        outcome.expect = spec.expect
        outcome.warnings = [str(w) for w in spec.warnings]
        relay = _Relay(send)
        if job.command == "synth":
            from gr1split.output import writers

            synthesized = solve.synthesize(spec, progress=relay, **job.options)
            result = synthesized.check
            if synthesized.automaton is not None:
                outcome.strategy = writers.render(synthesized.automaton, job.output_format)
        else:
            result = solve.check(spec, progress=relay, **job.options)
        outcome.verdict = VERDICTS[0] if result.realizable else VERDICTS[1]
        outcome.result = result.to_json()
        outcome.detail = [f"note: {note}" for note in result.notes] + [
            f"{result.method}: {outcome.verdict} in {result.seconds:.3f} s "
            f"({result.bdd_nodes} BDD nodes)"]
    except SpecError as exc:
        where = exc.where
        outcome.error = {"kind": "input", "message": exc.message, "file": where.source,
                         "line": where.line, "column": where.column, "text": str(exc)}
    except UsageError as exc:
        outcome.error = {"kind": "input", "message": str(exc)}
    except (RunError, MemoryError) as exc:
        outcome.error = {"kind": "run", "message": str(exc) or "out of memory"}
    except Exception as exc:
        outcome.error = {"kind": "run", "text": traceback.format_exc(),
                         "message": f"internal error (please report it with the spec): "
                                    f"{type(exc).__name__}: {exc}"}
    outcome.seconds = time.perf_counter() - started
    return outcome


@dataclass
class Report:
    """What the batch says of one spec."""

    entry: Entry
    status: str  # one of STATUSES
    seconds: float = 0.0
    expected: str | None = None
    outcome: Outcome | None = None
    error: dict | None = None
    written: str | None = None  # synth: the strategy file

    @property
    def failed(self) -> bool:
        return self.status in ("fail", "error")

    @property
    def verdict(self) -> str | None:
        return self.outcome.verdict if self.outcome else None

    def line(self) -> str:
        """The one line of standard output for this spec."""
        path = self.entry.path
        if self.status == "error":
            error = self.error
            if error.get("file") == path:
                return f"{path}:{error['line']}:{error['column']}: error: {error['message']}"
            return f"{path}: error: {error['message']}"
        if self.status == "skipped":
            return f"{path}: skipped (--fail-fast)"
        text = f"{path}: {self.verdict}"
        if self.status == "fail":
            text += f" (expected {self.expected}): FAIL"
        if self.written is not None:
            text += f" -> {self.written}"
        return text

    def json(self) -> dict:
        """The JSON Lines object: the check's ``--json`` object with path, expectation, status."""
        if self.status == "error":
            return {"path": self.entry.path, "status": "error", "error": self.error}
        if self.status == "skipped":
            return {"path": self.entry.path, "status": "skipped"}
        return {"path": self.entry.path, **self.outcome.result, "expected": self.expected,
                "status": self.status}


def run(entries: list[Entry], job: Job, jobs: int, expectations: dict[str, str] | None = None,
        fail_fast: bool = False, targets: list[str] | None = None,
        progress=None) -> Iterator[Report]:
    """Solve every entry; yield the reports in the entries' order as soon as each is known.

    ``expectations`` are a manifest's (:func:`read_manifest`), ``targets``
    where synth writes each strategy (:func:`strategy_files`), ``progress`` a sink of
    :mod:`gr1split.run.progress` (``started``, ``game``, ``finished``).
    """
    from gr1split.run.isolated import run_isolated
    from gr1split.run.progress import NoBatchProgress

    progress = progress or NoBatchProgress()
    fork = len(entries) > 1
    if fork:
        _preload(job)
        job = replace(job, options={**job.options, "jobs": 1})
    reports: list[Report | None] = [None] * len(entries)
    shown = 0
    tasks = run_isolated(
        lambda entry, send: solve_entry(entry, job, send), entries, jobs, fork=fork,
        on_start=lambda index: progress.started(index, entries[index].path),
        on_message=lambda index, message: progress.game(index, *message),
    )
    try:
        for done in tasks:
            entry = entries[done.index]
            if done.failure is not None:
                report = Report(entry, "error", done.seconds,
                                error={"kind": "run", "message": done.failure})
            else:
                report = _judge(entry, done.value, expectations or {})
                if targets is not None and done.value.strategy is not None:
                    _write_strategy(report, targets[done.index])
            reports[done.index] = report
            progress.finished(done.index, report.failed)
            while shown < len(entries) and reports[shown] is not None:
                yield reports[shown]
                shown += 1
            if fail_fast and report.failed:
                break
    finally:
        tasks.close()
    for entry, report in zip(entries[shown:], reports[shown:]):
        yield report or Report(entry, "skipped")


def _preload(job: Job) -> None:
    """Import what every worker needs before the first fork, so none imports it again."""
    import gr1split.lang.read_slugs  # noqa: F401
    import gr1split.lang.read_yaml  # noqa: F401
    import gr1split.solve  # noqa: F401
    from gr1split.game.bdd import cudd_available

    cudd_available()
    if job.command == "synth":
        import gr1split.output.writers  # noqa: F401


def _judge(entry: Entry, outcome: Outcome, expectations: dict[str, str]) -> Report:
    """Compare a spec's verdict with what it is expected to be."""
    if outcome.error is not None:
        return Report(entry, "error", outcome.seconds, outcome=outcome, error=outcome.error)
    expected = None
    if entry.stdin is None:
        expected = expectations.get(os.path.realpath(entry.path))
    expected = expected or outcome.expect or VERDICTS[0]
    status = "pass" if outcome.verdict == expected else "fail"
    return Report(entry, status, outcome.seconds, expected, outcome)


def _write_strategy(report: Report, target: str) -> None:
    """Write a spec's strategy to ``target``; a failure makes the spec a run error."""
    from gr1split.outfile import OutputError, write_output

    try:
        os.makedirs(os.path.dirname(target), exist_ok=True)
        write_output(target, report.outcome.strategy)
    except (OutputError, OSError) as exc:
        message = str(exc) if isinstance(exc, OutputError) else f"cannot write {target}: " \
            f"{exc.strerror or exc}"
        report.status, report.error = "error", {"kind": "run", "message": message}
        return
    report.written = target


def make_output_dir(output_dir: str) -> None:
    """The folder of a batch's strategies, made when missing; a file there is a usage error."""
    if os.path.exists(output_dir) and not os.path.isdir(output_dir):
        raise UsageError(f"-o {output_dir}: a batch writes into a directory, and this is a file")
    try:
        os.makedirs(output_dir, exist_ok=True)
    except OSError as exc:
        from gr1split.outfile import OutputError

        raise OutputError(f"cannot make the directory {output_dir}: {exc.strerror}") from None


def strategy_files(entries: list[Entry], output_dir: str, fmt: str) -> list[str]:
    """Where synth writes each spec's strategy: ``DIR/NAME.SUFFIX`` (``.json``, ``.dot``, ...).

    NAME is the spec's name without its extension (with the folders below a
    directory searched), or with it when two specs share the stem
    (``grid.yaml.json`` beside ``grid.structuredslugs.json``). Two specs that
    would still write one file (the same file given twice) are a usage error.
    """
    from gr1split.output import writers

    stems = [os.path.splitext(entry.name)[0] for entry in entries]
    owners: dict[str, str] = {}
    targets = []
    for entry, stem in zip(entries, stems):
        name = stem if stems.count(stem) == 1 else entry.name
        target = os.path.join(output_dir, f"{name}.{writers.SUFFIXES[fmt]}")
        if target in owners:
            raise UsageError(f"{owners[target]} and {entry.path} would both write {target}: "
                             "give them different names, or run them apart")
        owners[target] = entry.path
        targets.append(target)
    return targets


def exit_status(reports: list[Report]) -> int:
    """3 if a spec could not be run to its end, else 2 for bad input, else 1 for a failure."""
    kinds = {report.error["kind"] for report in reports if report.status == "error"}
    if "run" in kinds:
        return 3
    if "input" in kinds:
        return 2
    return 1 if any(report.status == "fail" for report in reports) else 0


def junit_report(reports: list[Report], command: str, seconds: float, started: float,
                 properties: dict[str, str]) -> bytes:
    """The JUnit XML report of a batch: one test case per spec, named by its path."""
    from gr1split.output import junit

    cases = []
    for report in reports:
        name = report.entry.path
        if report.status == "pass":
            cases.append(junit.Case(name, report.seconds))
        elif report.status == "fail":
            cases.append(junit.Case(name, report.seconds, "failure", "unexpected verdict",
                                    f"{report.verdict}, expected {report.expected}",
                                    report.line()))
        elif report.status == "skipped":
            cases.append(junit.Case(name, 0.0, "skipped", message="not run: --fail-fast "
                                                                  "stopped the batch"))
        else:
            kind = "input error" if report.error["kind"] == "input" else "run error"
            cases.append(junit.Case(name, report.seconds, "error", kind, report.line(),
                                    report.error.get("text", report.line())))
    return junit.render(f"gr1split {command}", f"gr1split.{command}", cases, seconds,
                        properties, started)
