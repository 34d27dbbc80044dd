"""Errors that gr1split reports to the user, each with the place it comes from.

An input error is a :class:`SpecError`: it names the file, the line and the
column (both 1-based), shows the offending text, and makes the CLI exit with
status 2. Anything else that stops a run (a time or memory limit, a worker that
died) is a :class:`RunError`, exit status 3.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Location:
    """A place in an input file: 1-based line and column."""

    source: str
    line: int
    column: int

    def shifted(self, offset: int) -> Location:
        """The location ``offset`` characters further along the same line."""
        return Location(self.source, self.line, self.column + offset)

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.column}"


def place(source: str, text: str, offset: int) -> tuple[Location, str]:
    """Where character ``offset`` of ``text`` (the whole file ``source``) is, and its line."""
    start = text.rfind("\n", 0, offset) + 1
    end = text.find("\n", offset)
    line = text[start:] if end < 0 else text[start:end]
    return Location(source, text.count("\n", 0, offset) + 1, offset - start + 1), line


# A line of the offending text longer than this is cut short when shown.
SHOWN_WIDTH = 200


class SpecError(Exception):
    """A problem with the input spec, at a known place."""

    def __init__(self, message: str, where: Location, text: str | None = None):
        super().__init__(message)
        self.message = message
        self.where = where
        self.text = text

    def __str__(self) -> str:
        head = f"{self.where}: error: {self.message}"
        if self.text is None or not self.text.strip():
            return head
        shown = [
            line if len(line) <= SHOWN_WIDTH else line[:SHOWN_WIDTH] + " ..."
            for line in self.text.splitlines()
        ]
        return "\n    ".join([head, *shown])


class UsageError(Exception):
    """A request the command line cannot carry out as asked (exit status 2)."""


class RunError(Exception):
    """A run that could not finish: a limit was hit or a worker failed."""


@dataclass(frozen=True)
class SpecWarning:
    """A remark about legal but suspicious input (printed, never fatal)."""

    message: str
    where: Location

    def __str__(self) -> str:
        return f"{self.where}: warning: {self.message}"
