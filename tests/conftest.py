"""Shared fixtures: where the conformance specs and the corpus live, and a CLI runner.

The conformance suite (specs of slugs, gr1c and omega with the verdicts those
tools agree on) is not part of this repository: it sits in ``../shared`` beside
the checkout (CI lays a copy there), or wherever ``GR1SPLIT_CONFORMANCE``
points. The tests that need it carry the ``conformance`` mark. When the folder
is not there they are deselected, and one of them stays in the run as a
single skipped test whose reason says so (``-rs`` prints it in the summary): a
lone clone passes on the project's own corpus (tests/corpus/), and never
silently without the conformance layer.
"""

from __future__ import annotations

import gc
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
CORPUS = Path(__file__).resolve().parent / "corpus"

_DEFAULT_CONFORMANCE = ROOT.parent / "shared" / "conformance"
CONFORMANCE = Path(os.environ.get("GR1SPLIT_CONFORMANCE", _DEFAULT_CONFORMANCE))
CONFORMANCE_FOUND = CONFORMANCE.is_dir()
if "GR1SPLIT_CONFORMANCE" in os.environ:
    CONFORMANCE_MISSING = f"GR1SPLIT_CONFORMANCE={CONFORMANCE} is not a folder"
else:
    CONFORMANCE_MISSING = (
        f"../shared/conformance not found beside the checkout (looked in {CONFORMANCE}; "
        "set GR1SPLIT_CONFORMANCE=/path/to/conformance to point elsewhere)"
    )
CONFORMANCE_MISSING += ": the conformance layer did not run"
# The test that stands for the whole layer when it is skipped.
CONFORMANCE_STAND_IN = "test_suite_is_there"


def conformance_rows() -> list[tuple[str, str, str]]:
    """(file, init mode, verdict) for every conformance spec but slow/.

    No rows when the suite is not there; a table that is missing or short in
    a suite that is there fails ``test_conformance.py::test_suite_is_there``.
    """
    rows = []
    expected, probes = CONFORMANCE / "expected.tsv", CONFORMANCE / "probes.tsv"
    if expected.is_file():
        for line in expected.read_text().splitlines()[1:]:
            name, verdict = line.split("\t")[:2]
            if not name.startswith("slow/"):
                rows.append((name, "forall-exists", verdict))
    if probes.is_file():
        for line in probes.read_text().splitlines()[1:]:
            name, forall_exists, every = line.split("\t")
            rows.append((name, "forall-exists", forall_exists))
            rows.append((name, "all", every))
    return rows


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "conformance: needs the conformance suite (../shared/conformance or "
        "$GR1SPLIT_CONFORMANCE); deselected, with one skip saying so, when it is not there",
    )
    config.addinivalue_line(
        "markers",
        "serial: starts a Dask cluster; `make test` runs these after the rest, in one "
        "process, because a cluster's workers miss their start on a machine that two "
        "test processes already load",
    )


def pytest_collection_modifyitems(config, items):
    """Without the conformance suite, keep one skipped stand-in for its tests."""
    if CONFORMANCE_FOUND:
        return
    layer = [item for item in items if item.get_closest_marker("conformance")]
    if not layer:
        return
    stand_in = next((i for i in layer if i.name == CONFORMANCE_STAND_IN), layer[0])
    # First among its skip marks (an empty parameter set brings one too).
    stand_in.add_marker(pytest.mark.skip(reason=CONFORMANCE_MISSING), append=False)
    dropped = {id(i) for i in layer if i is not stand_in}
    config.hook.pytest_deselected(items=[i for i in layer if id(i) in dropped])
    items[:] = [i for i in items if id(i) not in dropped]


@pytest.fixture
def run_cli():
    """Run the click CLI in-process; returns (exit code, stdout, stderr)."""
    from click.testing import CliRunner

    from gr1split.cli import main

    def run(*args: str, input: str | None = None):
        runner = CliRunner()
        result = runner.invoke(main, list(args), input=input, catch_exceptions=False)
        return result.exit_code, result.stdout, result.stderr

    return run


@pytest.fixture(scope="module")
def eager_pool():
    """Hand the decomposed games to the process pool at once, however small.

    Without it, games that finish within the serial budget never reach the
    pool, and the tests with 2 jobs would not exercise it.
    """
    from gr1split.run import pool

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(pool, "SERIAL_BUDGET_SECONDS", 0.0)
        yield


def managers_left_in_cycles(run) -> list[str]:
    """The modules of the BDD managers that ``run()`` leaves only in cyclic garbage.

    ``run()`` goes with the cycle collector off; then one collection with
    ``gc.DEBUG_SAVEALL`` keeps what it found unreachable, to be looked at
    (tests/test_freeing.py says why a manager must never be there).
    """
    import dd.autoref

    from gr1split.game.bdd import cudd_available

    kinds: tuple = (dd.autoref.BDD,)
    if cudd_available():
        import dd.cudd

        kinds += (dd.cudd.BDD,)
    gc.collect()  # what earlier tests left
    enabled = gc.isenabled()
    gc.disable()
    try:
        run()
        gc.set_debug(gc.DEBUG_SAVEALL)
        gc.collect()
        return [type(o).__module__ for o in gc.garbage if isinstance(o, kinds)]
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
        if enabled:
            gc.enable()
        gc.collect()
