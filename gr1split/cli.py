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

    def info(self, text: str) -> None:
        if not self.quiet:
            self.console.print(text, markup=False)

    def detail(self, text: str) -> None:
        if self.verbose:
            self.console.print(text, markup=False)


def guarded(command):
    """Turn the library's exceptions into messages and exit codes, never tracebacks."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except SpecError as exc:
            click.echo(str(exc), err=True)
            sys.exit(EXIT_INPUT)
        except UsageError as exc:
            click.echo(f"gr1split: error: {exc}", err=True)
            sys.exit(EXIT_INPUT)
        except (RunError, MemoryError) as exc:
            click.echo(f"gr1split: error: {exc or 'out of memory'}", err=True)
            sys.exit(EXIT_RUN)
        except KeyboardInterrupt:
            click.echo("gr1split: interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except OSError as exc:
            click.echo(f"gr1split: error: {exc.strerror or exc}"
                       + (f": {exc.filename}" if exc.filename else ""), err=True)
            sys.exit(EXIT_RUN)
        except Exception:
            # A bug of gr1split's own: show it, but never with status 1, which
            # a pipeline reads as "unrealizable" or "the strategy is wrong".
            import traceback

            traceback.print_exc()
            click.echo("gr1split: internal error (please report it with the spec)", err=True)
            sys.exit(EXIT_RUN)

    return wrapper


def spec_options(command):
    """SPEC and --spec-format, shared by every command that reads a spec."""
    command = click.option(
        "--spec-format",
        type=click.Choice(["yaml", "slugs"]),
        default=None,
        help="Format of SPEC (default: from the extension; needed for '-').",
    )(command)
    return click.argument("spec", metavar="SPEC", type=click.Path(allow_dash=True))(command)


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


def solver_options(command):
    """The options that choose how the game is solved."""
    options = [
        click.option(
            "--method",
            type=click.Choice(["auto", "monolithic", "decompose"]),
            default="auto",
            show_default=True,
            help="auto: decompose when every guarantee is a singleton, else monolithic.",
        ),
        init_option,
        click.option(
            "--jobs",
            "-j",
            type=click.IntRange(min=1),
            default=None,
            help="Worker processes for the decomposed games "
            "(default: $GR1SPLIT_JOBS, else the CPU count).",
        ),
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
            "--scheduler",
            envvar="GR1SPLIT_SCHEDULER",
            default=None,
            metavar="ADDRESS",
            help="Run the decomposed games on this dask.distributed scheduler "
            "(tcp://host:port; also $GR1SPLIT_SCHEDULER). Needs gr1split[dask].",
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
    for option in reversed(options):
        command = option(command)
    return command


def _solve(solver, report: Reporter, spec: str, spec_format: str | None, options: dict):
    """Load SPEC, report its warnings, and run ``solver`` on it with the live view.

    ``options`` are the :func:`solver_options` as click passes them, the
    keywords of :class:`gr1split.solve.Options`.
    """
    from gr1split.lang import loader

    parsed = loader.load_spec(spec, spec_format)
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
@spec_options
@solver_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of a line.")
@guarded
def check(spec, spec_format, quiet, verbose, as_json, **options):
    """Decide whether SPEC is realizable.

    Prints 'realizable' (exit 0) or 'unrealizable' (exit 1).

    \b
    Example:
      gr1split check --init all specs/grid_8x8_n4.structuredslugs
    """
    from gr1split import solve

    report = Reporter(quiet, verbose)
    result = _solve(solve.check, report, spec, spec_format, options)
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
        f"{result.seconds:.3f} s (encode {result.encode_seconds:.3f} s, "
        f"solve {result.solve_seconds:.3f} s, {result.bdd_nodes} BDD nodes)"
    )
    if as_json:
        click.echo(json.dumps(result.to_json()))
    else:
        click.echo("realizable" if result.realizable else "unrealizable")
    sys.exit(0 if result.realizable else 1)


@main.command()
@spec_options
@solver_options
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, allow_dash=True),
    default=None,
    help="Where to write the strategy (default: standard output).",
)
@click.option(
    "--format",
    "output_format",
    type=click.Choice(["json", "dot", "bdd", "aiger"]),
    default=None,
    help="Output format (default: from the extension of -o, .aag/.aig: aiger, else json). "
    "bdd and aiger never enumerate the strategy.",
)
@click.option(
    "--max-nodes",
    type=click.IntRange(min=1),
    default=1_000_000,
    show_default=True,
    help="json and dot: stop (exit 3) when the automaton passes this many nodes.",
)
@guarded
def synth(spec, spec_format, quiet, verbose, output, output_format, max_nodes, **options):
    """Synthesize a winning strategy for SPEC.

    json (schema gr1split-strategy, version 1) and dot write the explicit
    automaton; bdd writes the strategy's BDDs in dd's JSON dump format with a
    gr1split header; aiger writes a controller circuit (binary when -o ends
    in .aig). When SPEC is unrealizable, exits 1 and writes nothing.

    \b
    Example:
      gr1split synth specs/grid_5x5_n2.yaml -o strategy.json
      gr1split synth specs/grid_5x5_n2.yaml --format dot | dot -Tpng > strategy.png
      gr1split synth specs/grid_14x14_n6.yaml -o controller.aig
    """
    import time

    from gr1split.outfile import output as open_output
    from gr1split.output import writers

    report = Reporter(quiet, verbose)
    fmt = writers.format_for(output, output_format)
    if fmt in writers.SYMBOLIC_FORMATS:
        _synth_symbolic(report, spec, spec_format, output, fmt, options)
        return
    from gr1split import solve

    result = _solve(functools.partial(solve.synthesize, max_nodes=max_nodes), report, spec,
                    spec_format, options)
    _report_synth(report, spec, result.check, result.automaton is None)
    started = time.perf_counter()
    with open_output(output) as stream:
        writers.write(result.automaton, fmt, stream)
    report.info(
        f"{result.check.method}: strategy with {len(result.automaton.states)} nodes; "
        f"solve {result.check.encode_seconds + result.check.solve_seconds:.3f} s, "
        f"strategy {result.strategy_seconds:.3f} s, "
        f"enumerate {result.enumerate_seconds:.3f} s, "
        f"write {time.perf_counter() - started:.3f} s"
    )


def _report_synth(report: Reporter, spec: str, check, unrealizable: bool) -> None:
    """The notes of a synthesis; exit 1 when there is no strategy to write."""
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
    timings = (f"solve {result.check.encode_seconds + result.check.solve_seconds:.3f} s, "
               f"strategy {result.strategy_seconds:.3f} s")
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
@click.option(
    "--bdd",
    type=click.Choice(["cudd", "autoref"]),
    default=None,
    help="BDD backend of the symbolic check (default: cudd, falling back to autoref).",
)
@click.option("-q", "--quiet", is_flag=True, help="No summary on stderr.")
@guarded
def verify(spec, spec_format, strategy, init, bdd, quiet):
    """Check STRATEGY (json, symbolic json, .aag or .aig) against SPEC.

    An explicit automaton (synth --format json) is checked node by node:
    every initial input has an initial node, every node answers every legal
    input, every edge obeys the system's safety and the domains, and no fair
    cycle misses a guarantee. A symbolic strategy (--format bdd) or a circuit
    (--format aiger) is checked on BDDs, the closed loop of spec and strategy
    with a fair-cycle fixpoint, never enumerated. Exit 0 when all hold, 1
    with the first violation (and the run to it) when not. Uses no fixpoint
    of the solver.

    \b
    Example:
      gr1split synth specs/grid_5x5_n2.yaml -o s.json
      gr1split verify specs/grid_5x5_n2.yaml s.json
      gr1split synth specs/grid_5x5_n2.yaml -o s.aig
      gr1split verify specs/grid_5x5_n2.yaml s.aig
    """
    from gr1split.lang import loader
    from gr1split.output import symbolic_verify

    report = Reporter(quiet, False)
    parsed = loader.load_spec(spec, spec_format)
    if symbolic_verify.is_symbolic_strategy(strategy):
        controller = symbolic_verify.load_controller(strategy, parsed, bdd)
        for note in controller.notes:
            report.info(f"note: {note}")
        verdict = symbolic_verify.verify_symbolic(controller, init)
        if verdict.ok:
            click.echo("ok")
            report.info(f"{strategy}: the strategy is correct for {spec} "
                        f"({verdict.reachable} reachable states with their memory)")
            sys.exit(0)
        click.echo(f"violation: {verdict.problem}")
        for k, state in enumerate(verdict.run):
            click.echo(f"  step {k}: {state}")
        sys.exit(1)
    from gr1split.output import verify as verifier

    data = verifier.load_strategy(strategy, parsed)
    verdict = verifier.verify(parsed, data, init=init, source=strategy)
    if verdict.ok:
        click.echo("ok")
        report.info(f"{strategy}: the strategy is correct for {spec}")
        sys.exit(0)
    click.echo(f"violation: {verdict.problem}")
    sys.exit(1)
