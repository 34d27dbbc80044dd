"""Importing dependencies without the optional packages they would load for nothing.

dd loads networkx for graph exports, joblib loads numpy to pass arrays to
workers; gr1split uses neither feature, and together they cost about 0.2 s
of a run that starts a pool. Each import below hides the optional package
while its dependency loads (the dependency then does without it), unless
one of them is loaded already, and makes it importable again after.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager


@contextmanager
def _hidden(name: str, wanted: str):
    """Inside the block ``import name`` raises ImportError (unless either module is loaded)."""
    if wanted in sys.modules or name in sys.modules:
        yield
        return
    sys.modules[name] = None  # makes `import name` raise ImportError
    try:
        yield
    finally:
        del sys.modules[name]


def import_dd() -> None:
    """Import dd without networkx, which dd only needs for its graph exports.

    ``dd._utils`` imports networkx when it can (about 80 ms of a 0.1 s
    import here) and falls back when the import fails.

    dd keeps the ImportError it caught, to raise if an export is asked for.
    Its traceback is dropped here: through the frames' callers it held every
    local of the call that first imported dd for the life of the process
    (reading a 40x40 controller circuit: 3 million gate BDDs, and the checks
    after it took 41 s instead of 33 s).
    """
    with _hidden("networkx", "dd"):
        import dd._utils
    error = getattr(dd._utils, "_nx_error", None)
    if isinstance(error, BaseException):
        error.__traceback__ = None


def import_joblib() -> None:
    """Import joblib without numpy, which joblib needs only for numpy arguments.

    joblib imports numpy when it can, to pass arrays to workers through
    memory maps (it leaves its memory-map reducers out without it);
    gr1split's tasks and answers hold no arrays. With numpy installed
    (TuLiP's test extra brings it), that was about half of joblib's import:
    0.22–0.26 s against 0.09–0.14 s without it, paid by every run that
    starts a pool.
    """
    with _hidden("numpy", "joblib"):
        import joblib  # noqa: F401
