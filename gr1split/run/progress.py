"""A live view of a run on standard error: which game, which ring, how big the BDDs are.

The solvers report through a sink with one method, ``game(name, status,
ring, nodes)``; :class:`LiveProgress` draws the latest report of every game
with rich, a few times a second, and only when standard error is a terminal
(the CLI decides). :class:`NoProgress` is the silent sink.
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
