"""The ``gr1split`` command line: a thin layer over the library API.

Exit status: 0 realizable (or a check that holds), 1 unrealizable (or a check
that fails), 2 bad input or usage, 3 anything else that stopped the run, 130
interrupted. The answer goes to standard output; progress, timings, warnings
and errors go to standard error.
"""

from __future__ import annotations

import functools
import json
import sys

import click

from gr1split.errors import RunError, SpecError, UsageError
from gr1split.version import __version__

EXIT_INPUT = 2
EXIT_RUN = 3
EXIT_INTERRUPTED = 130


class Reporter:
    """Messages to standard error: silenced by ``-q``, detailed by ``-v``."""

    def __init__(self, quiet: bool, verbose: bool):
        self.quiet = quiet
        self.verbose = verbose and not quiet
        self._console = None

    def progress(self):
        """A live progress view on a terminal; nothing otherwise or with -q."""
        from gr1split.run.progress import LiveProgress, NoProgress

        if self.quiet or not sys.stderr.isatty():
            return NoProgress()
        return LiveProgress(self.console)

    @property
    def console(self):
        if self._console is None:
            from rich.console import Console

            self._console = Console(stderr=True, highlight=False, soft_wrap=True)
        return self._console

    def batch_progress(self, total: int):
        """One live line per running spec of a batch on a terminal; nothing otherwise or with -q."""
        from gr1split.run.progress import LiveBatchProgress, NoBatchProgress

        if self.quiet or not sys.stderr.isatty():
            return NoBatchProgress()
        return LiveBatchProgress(self.console, total)

    def info(self, text: str) -> None:
        if not self.quiet:
            self.console.print(text, markup=False)

    def detail(self, text: str) -> None:
        if self.verbose:
            self.console.print(text, markup=False)


def guarded(command):
    """Turn the library's exceptions into messages and exit codes, never tracebacks.

    The exit is raised after the ``try``, from no exception: a traceback
    (of the command's own exit, or of the error it is raised for, as its
    context) holds the frames that hold the command's BDDs, and once
    collected as a cycle (the test runner keeps the exit) their manager
    could be freed before them (dd: "Still N nodes referenced").
    """

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except SystemExit as exc:
            status = exc.code
        except click.ClickException:
            raise  # click reports its own usage errors (exit 2)
        except SpecError as exc:
            click.echo(str(exc), err=True)
            status = EXIT_INPUT
        except UsageError as exc:
            click.echo(f"gr1split: error: {exc}", err=True)
            status = EXIT_INPUT
        except (RunError, MemoryError) as exc:
            click.echo(f"gr1split: error: {exc or 'out of memory'}", err=True)
            status = EXIT_RUN
        except KeyboardInterrupt:
            click.echo("gr1split: interrupted", err=True)
            status = EXIT_INTERRUPTED
        except OSError as exc:
            click.echo(f"gr1split: error: {exc.strerror or exc}"
                       + (f": {exc.filename}" if exc.filename else ""), err=True)
            status = EXIT_RUN
        except Exception:
            # A bug of gr1split's own: show it, but never with status 1, which
            # a pipeline reads as "unrealizable" or "the strategy is wrong".
            import traceback

            traceback.print_exc()
            click.echo("gr1split: internal error (please report it with the spec)", err=True)
            status = EXIT_RUN
        sys.exit(status)

    return wrapper


def spec_options(command, many: bool = False):
    """SPEC (``many``: SPEC..., a batch) and --spec-format, for the commands that read specs."""
    command = click.option(
        "--spec-format",
        type=click.Choice(["yaml", "slugs", "gr1c", "slugsin"]),
        default=None,
        help="Format of SPEC (default: from the extension; needed for '-').",
    )(command)
    if many:
        return click.argument("specs", metavar="SPEC...", nargs=-1, required=True,
                              type=click.Path(allow_dash=True))(command)
    return click.argument("spec", metavar="SPEC", type=click.Path(allow_dash=True))(command)


def batch_options(command):
    """The options of a batch of specs (see gr1split.batch), shared by check and synth."""
    options = [
        click.option("--junit", "junit", type=click.Path(dir_okay=False),
                     default=None, metavar="FILE",
                     help="Also write a JUnit XML report of the batch to FILE."),
        click.option("--expect-from", type=click.Path(dir_okay=False), default=None,
                     metavar="FILE",
                     help="Expected verdicts from a manifest of path<TAB>verdict lines."),
        click.option("--fail-fast", is_flag=True,
                     help="Stop the batch at the first failure or error."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def _is_batch(specs: tuple[str, ...], junit, expect_from, fail_fast,
              directory_output: bool = False) -> bool:
    """Whether the command runs as a batch rather than exactly as for one spec."""
    import os

    return (len(specs) > 1 or any(os.path.isdir(s) for s in specs) or junit is not None
            or expect_from is not None or fail_fast or directory_output)


def _run_batch(command: str, specs, spec_format, report: Reporter, options: dict, *,
               as_json: bool = False, junit=None, expect_from=None, fail_fast: bool = False,
               output_dir: str | None = None, output_format: str = "json") -> int:
    """Run a batch (gr1split.batch): one line (or JSON object) per spec; the batch's status."""
    import time

    from gr1split import batch
    from gr1split.outfile import write_output
    from gr1split.run.pool import default_jobs

    started, clock = time.time(), time.perf_counter()
    entries = batch.collect(list(specs), spec_format)
    targets = None
    if output_dir is not None:
        targets = batch.strategy_files(entries, output_dir, output_format)
        batch.make_output_dir(output_dir)
    expectations = batch.read_manifest(expect_from) if expect_from is not None else None
    job = batch.Job(command, options, output_format)
    jobs = options["jobs"] or default_jobs()
    reports = []
    with report.batch_progress(len(entries)) as progress:
        for done in batch.run(entries, job, jobs, expectations, fail_fast, targets, progress):
            reports.append(done)
            for warning in done.outcome.warnings if done.outcome else []:
                report.info(warning)
            for line in done.outcome.detail if done.outcome else []:
                report.detail(f"{done.entry.path}: {line}")
            click.echo(json.dumps(done.json()) if as_json else done.line())
    seconds = time.perf_counter() - clock
    counts = {status: sum(r.status == status for r in reports) for status in batch.STATUSES}
    report.info(f"{len(reports)} spec{'' if len(reports) == 1 else 's'} in {seconds:.3f} s: "
                f"{counts['pass']} passed, {counts['fail']} failed, {counts['error']} with "
                f"errors, {counts['skipped']} skipped")
    if junit is not None:
        settings = {key: str(value) for key, value in options.items() if value is not None}
        write_output(junit, batch.junit_report(reports, command, seconds, started, settings))
    return batch.exit_status(reports)


class MemorySize(click.ParamType):
    """A size in bytes, with an optional K, M or G suffix (powers of 1024)."""

    name = "size"
    _UNITS = {"": 1, "K": 1024, "M": 1024**2, "G": 1024**3}

    def convert(self, value, param, ctx):
        if isinstance(value, int):
            return value
        text = str(value).strip().upper().removesuffix("B")
        unit = text[-1:] if text[-1:] in "KMG" else ""
        number = text[: len(text) - len(unit)]
        try:
            size = int(float(number) * self._UNITS[unit])
        except ValueError:
            self.fail(f"{value!r} is not a size such as 512M or 4G", param, ctx)
        if size < 16 * 1024**2:
            self.fail("the memory limit must be at least 16M", param, ctx)
        return size


init_option = click.option(
    "--init",
    type=click.Choice(["forall-exists", "all"]),
    default="forall-exists",
    show_default=True,
    help="forall-exists: for every initial input some initial output wins; "
    "all: every initial state must win.",
)


def run_options(command):
    """The options of any solving run: init mode, BDD manager, limits, messages."""
    options = [
        init_option,
        click.option(
            "--bdd",
            type=click.Choice(["cudd", "autoref"]),
            default=None,
            help="BDD backend (default: cudd, falling back to autoref).",
        ),
        click.option(
            "--reorder",
            type=click.Choice(["auto", "always", "never"]),
            default="auto",
            show_default=True,
            help="CUDD's dynamic variable reordering; auto: on once the BDDs grow large.",
        ),
        click.option(
            "--timeout",
            type=click.FloatRange(min=0, min_open=True),
            default=None,
            metavar="SECONDS",
            help="Stop after SECONDS (exit 3), workers and all.",
        ),
        click.option(
            "--max-memory",
            type=MemorySize(),
            default=None,
            metavar="SIZE",
            help="Memory limit for CUDD, e.g. 512M or 4G (exit 3 when exceeded).",
        ),
        click.option("-q", "--quiet", is_flag=True, help="No progress or timings on stderr."),
        click.option("-v", "--verbose", is_flag=True, help="Per-guarantee and per-game detail."),
    ]
    return _apply(options, command)


def _apply(options: list, command):
    """Decorate ``command`` with ``options``, listed in --help in this order."""
    for option in reversed(options):
        command = option(command)
    return command


vacuity_option = click.option(
    "--vacuity/--no-vacuity",
    default=True,
    show_default=True,
    help="Warn when the spec is realizable for a trivial reason or a guarantee says nothing.",
)


def jobs_option(work: str):
    """``--jobs``: worker processes for ``work``."""
    return click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
                        help=f"Worker processes for {work} "
                        "(default: $GR1SPLIT_JOBS, else the CPU count).")


def solver_options(command):
    """The options that choose how the game is solved: the run's, and how the
    decomposed games are played."""
    options = [
        click.option(
            "--method",
            type=click.Choice(["auto", "monolithic", "decompose"]),
            default="auto",
            show_default=True,
            help="auto: decompose when every guarantee is a singleton, else monolithic.",
        ),
        jobs_option("the decomposed games"),
        click.option(
            "--scheduler",
            envvar="GR1SPLIT_SCHEDULER",
            default=None,
            metavar="ADDRESS",
            help="Run the decomposed games on this dask.distributed scheduler "
            "(tcp://host:port; also $GR1SPLIT_SCHEDULER). Needs gr1split[dask].",
        ),
    ]
    return run_options(_apply(options, command))


def _solve(solver, report: Reporter, spec, spec_format: str | None, options: dict):
    """Load SPEC (unless already loaded), report its warnings, and run ``solver``
    on it with the live view.

    ``options`` are the :func:`solver_options` as click passes them, the
    keywords of :class:`gr1split.solve.Options`.
    """
    from gr1split.lang import loader

    parsed = loader.load_spec(spec, spec_format) if isinstance(spec, str) else spec
    for warning in parsed.warnings:
        report.info(str(warning))
    with report.progress() as progress:
        return solver(parsed, progress=progress, **options)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="gr1split")
def main():
    """GR(1) synthesis for reactive specs, with the singleton decomposition.

    \b
    Examples:
      gr1split check specs/grid_5x5_n2.yaml
      gr1split check --json --jobs 2 specs/grid_14x14_n6.yaml
    """


@main.command()
@functools.partial(spec_options, many=True)
@solver_options
@vacuity_option
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object instead of a line (a batch: one a spec, JSON Lines).")
@click.option("--explain", is_flag=True,
              help="On an unrealizable spec, say why on stderr (with --json, also as "
              "\"explanation\"): the failing goal-chain link, the guarantee the environment "
              "keeps false, a forced deadlock. One spec only.")
@batch_options
@guarded
def check(specs, spec_format, quiet, verbose, as_json, explain, junit, expect_from, fail_fast,
          **options):
    """Decide whether SPEC is realizable.

    Prints 'realizable' (exit 0) or 'unrealizable' (exit 1).

    Several SPECs (or a directory, searched for spec files) are a batch: one
    line 'path: verdict' a spec, in the order given; exit 3 if a spec could not
    be run, else 2 if one is bad input, else 1 if a verdict is not the expected
    one (expect: in the spec, or --expect-from; else realizable), else 0.

    \b
    Example:
      gr1split check --init all specs/grid_8x8_n4.structuredslugs
      gr1split check --junit report.xml specs/
    """
    from gr1split import solve
    from gr1split.lang import loader

    report = Reporter(quiet, verbose)
    if _is_batch(specs, junit, expect_from, fail_fast):
        if explain:
            raise UsageError("--explain takes one spec, not a batch")
        sys.exit(_run_batch("check", specs, spec_format, report, options, as_json=as_json,
                            junit=junit, expect_from=expect_from, fail_fast=fail_fast))
    (spec,) = specs
    parsed = loader.load_spec(spec, spec_format)
    result = _solve(solve.check, report, parsed, spec_format, options)
    for warning in result.warnings:
        report.info(str(warning))
    for note in result.notes:
        report.info(f"note: {note}")
    for goal in result.decomposition.goals:
        if goal.states is None:
            kind = "transition goal"
        elif goal.singleton:
            kind = "singleton" + (f" (same state as {goal.same_as + 1})"
                                  if goal.same_as is not None else "")
        else:
            kind = f"{goal.states} states"
        report.detail(f"guarantee {goal.index + 1}: {kind}: {goal.text}")
    for game in result.games:
        report.detail(
            f"game {game['game']}: {'won' if game['won'] else 'lost'} in "
            f"{game['seconds']:.3f} s, {game['iterations']} iterations"
        )
    report.info(
        f"{result.method}: {'realizable' if result.realizable else 'unrealizable'} in "
        f"{result.seconds:.3f} s (backend {result.backend_seconds:.3f} s, "
        f"encode {result.encode_seconds:.3f} s, "
        f"solve {result.solve_seconds:.3f} s, {result.bdd_nodes} BDD nodes)"
    )
    out = result.to_json()
    if explain and not result.realizable:
        from gr1split.explain import explain as account

        told = account(parsed, result, **options)
        for line in told.lines:
            click.echo(f"explanation: {line}", err=True)
        out["explanation"] = told.data
    if as_json:
        click.echo(json.dumps(out))
    else:
        click.echo("realizable" if result.realizable else "unrealizable")
    sys.exit(0 if result.realizable else 1)


def output_options(what: str, formats=("json", "dot"), more_help: str = "",
                   batch: bool = False):
    """-o and --format (one of ``formats``), for a command that writes ``what``;
    with ``batch``, -o may also name the folder DIR/ of a batch's files."""
    return lambda command: _apply([
        click.option(
            "-o",
            "--output",
            type=click.Path(dir_okay=batch, allow_dash=True),
            default=None,
            help=f"Where to write the {what} (default: standard output)"
            + ("; a batch: the directory DIR/ for DIR/NAME.json or .dot." if batch else "."),
        ),
        click.option(
            "--format",
            "output_format",
            type=click.Choice(formats),
            default=None,
            help="Output format (default: from the extension of -o, else json)"
            + (f"; {more_help}" if more_help else "."),
        ),
    ], command)


@main.command()
@functools.partial(spec_options, many=True)
@solver_options
@vacuity_option
@output_options("strategy", ("json", "dot", "gr1c-json", "slugs-json", "bdd", "aiger"),
                "with -o .aag/.aig: aiger. bdd and aiger never enumerate the strategy.",
                batch=True)
@click.option(
    "--max-nodes",
    type=click.IntRange(min=1),
    default=1_000_000,
    show_default=True,
    help="The explicit formats: stop (exit 3) when the automaton passes this many nodes.",
)
@batch_options
@guarded
def synth(specs, spec_format, quiet, verbose, output, output_format, max_nodes, junit,
          expect_from, fail_fast, **options):
    """Synthesize a winning strategy for SPEC.

    json (schema gr1split-strategy, version 1) and dot write the explicit
    automaton, gr1c-json and slugs-json the automata gr1c -t json and slugs
    --jsonOutput write; bdd writes the strategy's BDDs in dd's JSON dump
    format with a gr1split header; aiger writes a controller circuit (binary
    when -o ends in .aig). When SPEC is unrealizable, exits 1 and writes
    nothing.

    Several SPECs (or a directory, or -o DIR/ with the slash) are a batch, as
    for check: each realizable spec's strategy goes to DIR/NAME.json (or
    .dot, ...), NAME the spec's file name without its extension (with it when
    two specs share a name); a batch writes the explicit formats.

    \b
    Example:
      gr1split synth specs/grid_5x5_n2.yaml -o strategy.json
      gr1split synth specs/grid_5x5_n2.yaml --format dot | dot -Tpng > strategy.png
      gr1split synth specs/grid_14x14_n6.yaml -o controller.aig
      gr1split synth specs/ -o strategies/
    """
    import time

    from gr1split import solve
    from gr1split.outfile import output as open_output
    from gr1split.output import writers

    report = Reporter(quiet, verbose)
    if _is_batch(specs, junit, expect_from, fail_fast, (output or "").endswith("/")):
        if output is None or output == "-":
            raise UsageError("synth with several specs writes one file each: give -o DIR/")
        fmt = writers.format_for(None, output_format)
        if fmt in writers.SYMBOLIC_FORMATS:
            raise UsageError(f"a batch writes explicit strategies, not --format {fmt}: "
                             "synthesize such specs one at a time")
        sys.exit(_run_batch("synth", specs, spec_format, report,
                            {**options, "max_nodes": max_nodes}, junit=junit,
                            expect_from=expect_from, fail_fast=fail_fast, output_dir=output,
                            output_format=fmt))
    (spec,) = specs
    _refuse_a_directory(output)
    fmt = writers.format_for(output, output_format)
    if fmt in writers.SYMBOLIC_FORMATS:
        _synth_symbolic(report, spec, spec_format, output, fmt, options)
        return
    result = _solve(functools.partial(solve.synthesize, max_nodes=max_nodes), report, spec,
                    spec_format, options)
    _report_synth(report, spec, result.check, result.automaton is None)
    started = time.perf_counter()
    with open_output(output) as stream:
        writers.write(result.automaton, fmt, stream)
    report.info(
        f"{result.check.method}: strategy with {len(result.automaton.states)} nodes; "
        f"{_solve_timings(result.check, result.strategy_seconds)}, "
        f"enumerate {result.enumerate_seconds:.3f} s, "
        f"write {time.perf_counter() - started:.3f} s"
    )


def _write_automaton(automaton, render, output: str | None, output_format: str | None,
                     missing: str) -> float:
    """Write ``render(automaton, format)`` to ``output`` and return the seconds it took;
    with no automaton, say ``missing`` and exit 1, writing nothing."""
    import time

    from gr1split.outfile import write_output
    from gr1split.output import writers

    if automaton is None:
        click.echo(f"gr1split: {missing}", err=True)
        sys.exit(1)
    started = time.perf_counter()
    write_output(output, render(automaton, writers.format_for(output, output_format)))
    return time.perf_counter() - started


@main.command()
@spec_options
@run_options
@output_options("counter-strategy")
@guarded
def counter(spec, spec_format, quiet, verbose, output, output_format, **options):
    """Write the environment's counter-strategy for an unrealizable SPEC.

    Writes JSON (schema gr1split-counterstrategy, version 1) or Graphviz DOT:
    the environment's input at every node, one successor per legal system
    answer, and the memory (guarantee kept false, assumption worked towards,
    ring). When SPEC is realizable, exits 1 and writes nothing. Computed in
    one process: the same file for any machine or worker count.

    \b
    Example:
      gr1split counter spec.yaml -o counter.json
      gr1split verify --counter spec.yaml counter.json
    """
    from gr1split import explain
    from gr1split.output import counter_automaton

    report = Reporter(quiet, verbose)
    result = _solve(explain.counter_strategy, report, spec, spec_format, options)
    for note in result.notes:
        report.info(f"note: {note}")
    written = _write_automaton(result.automaton, counter_automaton.render, output,
                               output_format, f"{spec}: realizable, no counter-strategy written")
    report.info(
        f"counter-strategy with {len(result.automaton.states)} nodes; "
        f"encode {result.encode_seconds:.3f} s, fixpoint {result.solve_seconds:.3f} s "
        f"({result.rings} rings), enumerate {result.enumerate_seconds:.3f} s, "
        f"write {written:.3f} s"
    )


def _refuse_a_directory(output: str | None) -> None:
    """A single spec's -o must not be a directory (click's own message, as before batches)."""
    import os

    if output is not None and os.path.isdir(output):
        context = click.get_current_context()
        param = next(p for p in context.command.params if p.name == "output")
        click.Path(dir_okay=False, allow_dash=True).convert(output, param, context)


def _solve_seconds(check) -> float:
    """A check's time to its verdict: backend start, encoding and solving."""
    return check.backend_seconds + check.encode_seconds + check.solve_seconds


def _solve_timings(check, strategy_seconds: float, relations: bool = False) -> str:
    """The solve's and the strategy's seconds, as a synthesis reports them.

    The decomposed games build their strategies as they are played (in the
    workers, when they are), so their time is the solve's, and
    ``strategy_seconds`` holds only the union of the strategy's relations
    over the memory values (``relations``, for ``--format bdd|aiger``); the
    monolithic solver's strategy comes after its verdict, timed on its own.
    """
    solved = _solve_seconds(check)
    if check.method != "decompose":
        return f"solve {solved:.3f} s, strategy {strategy_seconds:.3f} s"
    text = f"solve with the strategies {solved:.3f} s"
    return text + (f", relations {strategy_seconds:.3f} s" if relations else "")


def _report_synth(report: Reporter, spec: str, check, unrealizable: bool) -> None:
    """The warnings and notes of a synthesis; exit 1 when there is no strategy to write."""
    for warning in check.warnings:
        report.info(str(warning))
    for note in check.notes:
        report.info(f"note: {note}")
    if unrealizable:
        click.echo(f"gr1split: {spec}: unrealizable, no strategy written", err=True)
        sys.exit(1)


def _synth_symbolic(report: Reporter, spec: str, spec_format, output, fmt: str,
                    options: dict) -> None:
    """synth --format bdd|aiger: the strategy's BDDs or its circuit, never enumerated."""
    import time

    from gr1split import solve
    from gr1split.outfile import output as open_output

    result = _solve(functools.partial(solve.synthesize_symbolic, circuit=fmt == "aiger"),
                    report, spec, spec_format, options)
    _report_synth(report, spec, result.check, result.strategy is None)
    started = time.perf_counter()
    timings = _solve_timings(result.check, result.strategy_seconds, relations=True)
    if fmt == "bdd":
        from gr1split.output.symbolic import write_symbolic

        with open_output(output) as stream:
            nodes = write_symbolic(result.strategy, stream)
        size = f"{nodes} BDD nodes, {result.strategy.memory_values} memory values"
    else:
        from gr1split.output.aiger_format import write_aiger

        binary = output is not None and output.lower().endswith(".aig")
        graph = result.circuit
        with open_output(output, binary=True) as stream:
            write_aiger(graph, stream, binary)
        size = (f"{len(graph.inputs)} inputs, {len(graph.latches)} latches, "
                f"{len(graph.outputs)} outputs, {len(graph.ands)} AND gates")
        timings += f", circuit {result.circuit_seconds:.3f} s"
    report.info(f"{result.check.method}: {fmt} strategy with {size}; {timings}, "
                f"write {time.perf_counter() - started:.3f} s")


@main.command()
@spec_options
@click.argument("strategy", metavar="STRATEGY", type=click.Path(dir_okay=False))
@init_option
@click.option("--counter", "is_counter", is_flag=True,
              help="STRATEGY is a counter-strategy (gr1split-counterstrategy): check "
              "that it wins for the environment.")
@click.option(
    "--bdd",
    type=click.Choice(["cudd", "autoref"]),
    default=None,
    help="BDD backend of the symbolic check (default: cudd, falling back to autoref).",
)
@jobs_option("the symbolic check's memory certificate and the explicit check's "
             "liveness searches, on large strategies")
@click.option("-q", "--quiet", is_flag=True, help="No summary on stderr.")
@guarded
def verify(spec, spec_format, strategy, init, is_counter, bdd, jobs, quiet):
    """Check STRATEGY (json, symbolic json, .aag or .aig) against SPEC.

    An explicit automaton (synth --format json) is checked node by node:
    every initial input has an initial node, every node answers every legal
    input, every edge obeys the system's safety and the domains, and no fair
    cycle misses a guarantee. A symbolic strategy (--format bdd) or a circuit
    (--format aiger) is checked on BDDs, the closed loop of spec and strategy
    with a fair-cycle fixpoint, never enumerated. With --counter, STRATEGY is
    a counter-strategy: a legal input at every node, one successor per legal
    system answer, every assumption met and some guarantee missed forever on
    every infinite play. Exit 0 when all hold, 1 with the first violation
    (and, symbolically, the run to it) when not. Uses no fixpoint of the
    solver.

    \b
    Example:
      gr1split synth specs/grid_5x5_n2.yaml -o s.json
      gr1split verify specs/grid_5x5_n2.yaml s.json
      gr1split synth specs/grid_5x5_n2.yaml -o s.aig
      gr1split verify specs/grid_5x5_n2.yaml s.aig
      gr1split verify --counter spec.yaml counter.json
    """
    from gr1split.lang import loader
    from gr1split.output.controller_file import is_symbolic_strategy

    report = Reporter(quiet, False)
    parsed = loader.load_spec(spec, spec_format)
    if is_counter:
        from gr1split.output import verify_counter as verifier

        checked = verifier.read_counter(strategy, parsed)
        verdict = verifier.verify_counter(parsed, checked, init=init, source=strategy)
        what = "counter-strategy"
    elif is_symbolic_strategy(strategy):
        sys.exit(_verify_symbolically(parsed, spec, strategy, init, bdd, jobs, report))
    else:
        from gr1split.output import verify as verifier

        checked = verifier.read_strategy(strategy, parsed)
        verdict = verifier.verify(parsed, checked, init=init, source=strategy,
                                  fan_out=_verifier_fan_out(jobs))
        what = "strategy"
    if verdict.ok:
        click.echo("ok")
        report.info(f"{strategy}: the {what} is correct for {spec}")
        sys.exit(0)
    click.echo(f"violation: {verdict.problem}")
    sys.exit(1)


def _verify_symbolically(parsed, spec: str, strategy: str, init: str, bdd: str | None,
                         jobs: int | None, report: Reporter) -> int:
    """The symbolic check of ``verify``, printed; its exit status."""
    from gr1split.output import symbolic_verify
    from gr1split.output.controller_file import load_controller

    controller = load_controller(strategy, parsed, bdd)
    for note in controller.notes:
        report.info(f"note: {note}")
    verdict = symbolic_verify.verify_symbolic(controller, init, _verifier_fan_out(jobs))
    if verdict.ok:
        click.echo("ok")
        report.info(f"{strategy}: the strategy is correct for {spec} "
                    f"({verdict.reachable} reachable states with their memory)")
        return 0
    click.echo(f"violation: {verdict.problem}")
    for k, state in enumerate(verdict.run):
        click.echo(f"  step {k}: {state}")
    return 1


def _verifier_fan_out(jobs: int | None):
    """The verifiers' fan-out (see verify_symbolic and verify): ``jobs`` forked workers."""
    from gr1split.run.pool import default_jobs
    from gr1split.run.tasks import TaskPool

    def fan_out(task, items: list, names: list) -> list:
        with TaskPool(task, jobs=jobs or default_jobs(), capacity=len(items)) as pool:
            return pool.map(items, names)

    return fan_out


@main.command()
@spec_options
@solver_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of lines.")
@guarded
def core(spec, spec_format, quiet, verbose, as_json, **options):
    """Print a minimal unrealizable subset of SPEC's guarantees.

    Each sys_init, sys_safety and sys_prog formula is one element: the spec
    keeping only the elements printed (and every assumption) is
    unrealizable, and keeping any one fewer is realizable. Exit 0 when a
    core is printed, 1 when SPEC is realizable (there is no core).

    \b
    Example:
      gr1split core --json --jobs 2 spec.yaml
    """
    from gr1split.core import find_core
    from gr1split.lang import loader

    report = Reporter(quiet, verbose)
    parsed = loader.load_spec(spec, spec_format)
    for warning in parsed.warnings:
        report.info(str(warning))
    options.pop("progress", None)
    result = find_core(parsed, **options)
    if result.core is None:
        click.echo(f"gr1split: {spec}: realizable, so it has no unrealizable core", err=True)
        sys.exit(1)
    report.info(
        f"core of {len(result.core)} of {result.elements} guarantees: {result.checks} "
        f"checks in {result.batches} batches of up to {result.width}, {result.seconds:.3f} s"
    )
    if as_json:
        click.echo(json.dumps(result.to_json(parsed)))
        return
    for section, index in result.core:
        formula = parsed.section(section)[index]
        click.echo(f"{formula.where.source}:{formula.where.line}: {section}[{index}]: "
                   f"{formula.text}")


@main.command()
@spec_options
@click.option(
    "--to",
    "target",
    type=click.Choice(["yaml", "slugs", "gr1c"]),
    default=None,
    help="Target format (default: from the extension of -o).",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, allow_dash=True),
    default=None,
    help="Where to write the converted spec (default: standard output).",
)
@click.option("-q", "--quiet", is_flag=True, help="No warnings on stderr.")
@guarded
def convert(spec, spec_format, target, output, quiet):
    """Write SPEC, the same game, in another format.

    What the target cannot say is expanded exactly (per value); an expansion
    too large, or a formula gr1c cannot say at all, is an error (exit 2)
    naming it.

    \b
    Example:
      gr1split convert spec.spc --to yaml -o spec.yaml
      gr1split convert specs/grid_5x5_n2.yaml --to gr1c | gr1c -r
    """
    from gr1split.lang import loader, write_spec
    from gr1split.outfile import write_output

    report = Reporter(quiet, False)
    target = target or write_spec.target_for(output)
    parsed = loader.load_spec(spec, spec_format)
    for warning in parsed.warnings:
        report.info(str(warning))
    write_output(output, write_spec.write_spec(parsed, target))
