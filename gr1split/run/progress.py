"""A live view of a run on standard error: which game, which ring, how big the BDDs are.

The solvers report through a sink with one method, ``game(name, status,
ring, nodes)``; :class:`LiveProgress` draws the latest report of every game
with rich, a few times a second, and only when standard error is a terminal
(the CLI decides). :class:`NoProgress` is the silent sink.

A batch of specs reports through :class:`NoBatchProgress`'s methods (a spec
started, a game of it moved, it ended); :class:`LiveBatchProgress` shows one
line per running spec and the count of specs done and failed.
"""

from __future__ import annotations

import threading


class NoProgress:
    """The sink that shows nothing."""

    def game(self, name: str, status: str, ring: int, nodes: int) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class LiveProgress(NoProgress):
    """A rich table of games on standard error, redrawn in place."""

    def __init__(self, console):
        from rich.live import Live

        self._rows: dict[str, tuple[str, int, int]] = {}
        self._lock = threading.Lock()
        self._live = Live(get_renderable=self._table, console=console, transient=True,
                          refresh_per_second=4)

    def game(self, name: str, status: str, ring: int, nodes: int) -> None:
        with self._lock:
            self._rows[name] = (status, ring, nodes)

    def _table(self):
        from rich.table import Table

        table = Table(box=None, show_header=True, header_style="bold")
        for column in ("game", "status", "ring", "BDD nodes"):
            table.add_column(column, justify="left" if column in ("game", "status") else "right")
        with self._lock:
            rows = list(self._rows.items())
        for name, (status, ring, nodes) in rows:
            table.add_row(name, status, str(ring), f"{nodes:,}")
        return table

    def __enter__(self):
        self._live.start()
        return self

    def __exit__(self, *exc) -> None:
        self._live.stop()


class NoBatchProgress:
    """The silent sink of a batch: which spec started, how its games go, when it ended."""

    def started(self, index: int, name: str) -> None:
        pass

    def game(self, index: int, name: str, status: str, ring: int, nodes: int) -> None:
        pass

    def finished(self, index: int, failed: bool) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class LiveBatchProgress(NoBatchProgress):
    """One live line per running spec (its latest game and ring), and the count so far."""

    def __init__(self, console, total: int):
        import time

        from rich.live import Live

        self._clock = time.monotonic
        self._total = total
        self._done = self._failed = 0
        self._running: dict[int, list] = {}  # index: [name, started, latest game report]
        self._lock = threading.Lock()
        self._live = Live(get_renderable=self._view, console=console, transient=True,
                          refresh_per_second=4)

    def started(self, index: int, name: str) -> None:
        with self._lock:
            self._running[index] = [name, self._clock(), ""]

    def game(self, index: int, name: str, status: str, ring: int, nodes: int) -> None:
        with self._lock:
            if index in self._running:
                self._running[index][2] = f"game {name} {status}, ring {ring}, {nodes:,} nodes"

    def finished(self, index: int, failed: bool) -> None:
        with self._lock:
            self._running.pop(index, None)
            self._done += 1
            self._failed += failed

    def _view(self):
        from rich.table import Table

        table = Table(box=None, show_header=False)
        for justify in ("left", "right", "left"):
            table.add_column(justify=justify)
        now = self._clock()
        with self._lock:
            rows = sorted(self._running.values(), key=lambda row: row[1])
            count = f"{self._done}/{self._total} done, {self._failed} failed"
        for name, started, latest in rows:
            table.add_row(name, f"{now - started:.1f} s", latest)
        table.add_row(count, "", "")
        return table

    def __enter__(self):
        self._live.start()
        return self

    def __exit__(self, *exc) -> None:
        self._live.stop()
