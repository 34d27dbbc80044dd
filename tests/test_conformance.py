"""Every conformance spec (but slow/) gives the verdict slugs, gr1c and omega agree on.

A layer: without ../shared/conformance (or $GR1SPLIT_CONFORMANCE) these tests
are deselected and test_suite_is_there is reported as one skip (tests/conftest.py).
"""

from __future__ import annotations

import pytest

import gr1split
from tests.conftest import CONFORMANCE, conformance_rows

pytestmark = pytest.mark.conformance

ROWS = conformance_rows()


@pytest.mark.parametrize("method", ["monolithic", "auto"])
@pytest.mark.parametrize(("name", "init", "verdict"), ROWS, ids=[f"{r[0]}[{r[1]}]" for r in ROWS])
def test_verdict(name, init, verdict, method):
    spec = gr1split.load_spec(CONFORMANCE / name)
    result = gr1split.check(spec, method=method, init=init, jobs=1)
    assert ("realizable" if result.realizable else "unrealizable") == verdict


def test_suite_is_there():
    # A folder that is there but short (or without its tables) must fail
    # loudly, not pass with few or no rows.
    assert len(ROWS) >= 60, f"{CONFORMANCE} holds only {len(ROWS)} conformance rows"
