"""Load a spec from a file, standard input or a string, in any of the four formats."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from gr1split.errors import Location, SpecError
from gr1split.lang.spec import Spec

FORMATS = ("yaml", "slugs", "gr1c", "slugsin")
_EXTENSIONS = {
    ".yaml": "yaml",
    ".yml": "yaml",
    ".structuredslugs": "slugs",
    ".spc": "gr1c",
    ".slugsin": "slugsin",
}
_FORMAT_CHOICE = "--spec-format " + "|".join(FORMATS)


def spec_extensions() -> list[str]:
    """The file extensions of every spec format (what a directory search looks for)."""
    return sorted(_EXTENSIONS)


def format_of(path: str) -> str:
    """The spec format named by a file's extension."""
    fmt = _EXTENSIONS.get(Path(path).suffix.lower())
    if fmt is None:
        raise SpecError(
            f"cannot tell the spec format from the name {path!r}: use "
            f"{', '.join(_EXTENSIONS)}, or {_FORMAT_CHOICE}",
            Location(path, 1, 1),
        )
    return fmt


def decode(data: bytes, source: str) -> str:
    """UTF-8 text of a spec; a NUL or a byte that is not UTF-8 is an input error at its place.

    Of the two, the one that comes first in the file is reported.
    """
    nul = data.find(b"\x00")
    try:
        text = data.decode("utf-8")
        bad = -1
    except UnicodeDecodeError as exc:
        text, bad = None, exc.start
    if nul != -1 and (bad == -1 or nul < bad):
        raise SpecError(
            "the file holds a NUL byte: it is not a text spec", _place(data[:nul], source)
        )
    if bad != -1:
        raise SpecError(
            f"the file is not UTF-8 text (byte 0x{data[bad]:02x})", _place(data[:bad], source)
        )
    return text.removeprefix("\ufeff")


_LINE_BREAK = re.compile(r"\r\n|\r|\n")


def _place(before: bytes, source: str) -> Location:
    """The place just after ``before``, lines counted as an editor counts them."""
    text = before.decode("utf-8", errors="replace").removeprefix("\ufeff")
    breaks = list(_LINE_BREAK.finditer(text))
    start = breaks[-1].end() if breaks else 0
    return Location(source, len(breaks) + 1, len(text) - start + 1)


def parse_spec(text: str, spec_format: str, source: str = "<string>") -> Spec:
    """Parse spec text in the given format (one of :data:`FORMATS`)."""
    if spec_format == "yaml":
        from gr1split.lang.read_yaml import read_yaml as read
    elif spec_format == "slugs":
        from gr1split.lang.read_slugs import read_slugs as read
    elif spec_format == "gr1c":
        from gr1split.lang.read_gr1c import read_gr1c as read
    elif spec_format == "slugsin":
        from gr1split.lang.read_slugsin import read_slugsin as read
    else:
        raise ValueError(f"unknown spec format {spec_format!r}; expected one of {FORMATS}")
    spec = read(text, source)
    spec.text, spec.format = text, spec_format
    return spec


def load_spec(path: str | Path, spec_format: str | None = None,
              stdin: bytes | None = None) -> Spec:
    """Read a spec file (``"-"``: standard input, which needs ``spec_format``).

    ``stdin`` is standard input's content when it was read already.
    """
    path = str(path)
    if path == "-":
        if spec_format is None:
            raise SpecError(
                f"reading a spec from standard input needs {_FORMAT_CHOICE}",
                Location("<stdin>", 1, 1),
            )
        data = sys.stdin.buffer.read() if stdin is None else stdin
        return parse_spec(decode(data, "<stdin>"), spec_format, "<stdin>")
    fmt = spec_format or format_of(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise SpecError(f"cannot read the spec: {exc.strerror}", Location(path, 1, 1)) from None
    return parse_spec(decode(data, path), fmt, path)
