"""Shared fixtures: where the conformance specs live, and a CLI runner."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# The conformance suite sits in ../shared beside the checkout (CI lays a copy there).
CONFORMANCE = Path(os.environ.get("GR1SPLIT_CONFORMANCE", ROOT.parent / "shared" / "conformance"))
SPECS = ROOT / "specs"
CORPUS = Path(__file__).resolve().parent / "corpus"


def conformance_rows() -> list[tuple[str, str, str]]:
    """(file, init mode, verdict) for every conformance spec but slow/."""
    rows = []
    for line in (CONFORMANCE / "expected.tsv").read_text().splitlines()[1:]:
        name, verdict = line.split("\t")[:2]
        if not name.startswith("slow/"):
            rows.append((name, "forall-exists", verdict))
    for line in (CONFORMANCE / "probes.tsv").read_text().splitlines()[1:]:
        name, forall_exists, every = line.split("\t")
        rows.append((name, "forall-exists", forall_exists))
        rows.append((name, "all", every))
    return rows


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
