"""Read gr1split's YAML spec format (DESIGN section 6) into a :class:`Spec`.

The file is composed into YAML nodes, not constructed into Python objects, so
that every value keeps its line and column and so that YAML 1.1's traps never
reach the spec: a key ``on``, ``off``, ``yes`` or ``no`` stays a name (PyYAML
would read it as a Boolean). A formula that YAML would swallow is reported
with the advice to quote it: a spec uses no tags, anchors or aliases, so
``- !x``, ``- ! x`` (YAML drops the lone ``!``), ``- &a x`` and ``- *x`` are
all errors, and so is ``- [x]``, a list where a formula belongs.
"""

from __future__ import annotations

import bisect
import difflib
import re

import yaml

from gr1split.errors import Location, SpecError, SpecWarning
from gr1split.lang.formula import Formula, Locator, integer, parse
from gr1split.lang.spec import (
    SECTIONS,
    Spec,
    Variable,
    build_spec,
    expected_verdict,
    make_variable,
)

_KNOWN_KEYS = ("env_vars", "sys_vars") + SECTIONS + ("expect",)
_RANGE = re.compile(r"^\s*(-?[0-9]+)\s*\.\.\s*(-?[0-9]+)\s*$")
_INTEGER = re.compile(r"^\s*-?[0-9]+\s*$")
# Line breaks as an editor counts them. PyYAML also breaks lines at U+0085,
# U+2028 and U+2029, so places are computed from a mark's character index,
# never from its line and column.
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
# Lists and mappings nested deeper than this are refused before PyYAML's
# composer (which recurses on them) runs out of stack; a spec needs three.
MAX_NESTING = 20
_NULLS = ("", "~", "null", "Null", "NULL")
# Characters on which libyaml and PyYAML may disagree: a tab (PyYAML refuses
# "a: 1<TAB>", libyaml reads 1), Unicode line breaks, a byte-order mark,
# control characters. A text with any of them is read by PyYAML alone.
_NOT_PLAIN = re.compile("[\t\x85\u2028\u2029\ufeff\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")

# What YAML makes of the start of a plain value that begins a formula.
_INDICATORS = {
    "!": "a tag",
    "&": "an anchor",
    "*": "an alias",
    "[]": "an empty list",
    "@": "a reserved character",
    "`": "a reserved character",
}
# The start of the value on a line: indentation, "- " items, and a "key: ".
_VALUE_START = re.compile(r"^\s*(?:-\s+)*(?:[^\s:#'\"][^:#]*:\s+)?(?:-\s+)*")
# Characters of a scalar's source that may have no counterpart in its value:
# folded whitespace, escape backslashes and doubled quotes.
_SKIPPED = " \t\r\n\\'\""


def read_yaml(text: str, source: str) -> Spec:
    """Parse YAML spec text; ``source`` names the file in messages."""
    reader = _Reader(text, source)
    try:
        root = _compose_with_libyaml(text)
    except _Unusual:
        root = _compose(text, reader)
    if root is None:
        raise SpecError(
            "empty spec: expected a mapping with the keys 'env_vars' and 'sys_vars'",
            Location(source, 1, 1),
        )
    mapping = reader.mapping(root, "the spec")
    for key, (key_node, _) in mapping.items():
        if key not in _KNOWN_KEYS:
            close = difflib.get_close_matches(key, _KNOWN_KEYS, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise SpecError(
                f"unknown key {key!r}; {hint}the keys are {', '.join(_KNOWN_KEYS)}",
                reader.where(key_node),
                reader.line(key_node),
            )
    variables: list[Variable] = []
    for owner in ("env", "sys"):
        key = f"{owner}_vars"
        if key not in mapping:
            raise SpecError(
                f"missing key {key!r}: declare the {owner} variables "
                f"(write '{key}: {{}}' if there are none)",
                reader.where(root),
            )
        variables.extend(reader.variables(mapping[key][1], owner, variables))
    sections = {
        name: reader.formulas(mapping[name][1], name) for name in SECTIONS if name in mapping
    }
    spec = build_spec(source, variables, sections, reader.warnings)
    if "expect" in mapping:
        spec.expect = reader.expect(mapping["expect"][1])
    return spec


def _compose(text: str, reader: _Reader):
    """The document's node tree as PyYAML's own composer builds it, errors reported."""
    try:
        loader = _Loader(text)
        try:
            return loader.get_single_node()
        finally:
            loader.dispose()
    except _Trap as trap:
        raise reader.trap_error(trap.event) from None
    except _TooDeep as deep:
        mark = deep.event.start_mark
        raise SpecError(
            f"YAML nested too deeply: more than {MAX_NESTING} levels of lists and mappings "
            "(a spec needs at most three)",
            reader.at(mark),
            reader.mark_line(mark),
        ) from None
    except yaml.YAMLError as exc:
        raise reader.yaml_error(exc) from None


class _Unusual(Exception):
    """The text needs :func:`_compose`: libyaml is missing, or the text is not plain."""


def _compose_with_libyaml(text: str):
    """The node tree of :func:`_compose`, from libyaml's events (PyYAML's C parser).

    On a per-cell 30x30 spec (258 KB) PyYAML's Python scanner took 1.25 s,
    libyaml 0.02 s. The marks are the same (character indexes); a plain
    scalar's style is None, as PyYAML's composer has it. Anything a spec
    never has (a tag, an anchor, an alias, a second document, deep nesting)
    or a YAML error raises :class:`_Unusual`, and :func:`_compose` reads the
    text again to say what is wrong; so does a character on which the two
    parsers may disagree (:data:`_NOT_PLAIN`).
    """
    if not yaml.__with_libyaml__ or _NOT_PLAIN.search(text):
        raise _Unusual
    root = None
    open_nodes: list[list] = []  # per open collection: [node, key waiting for its value]
    documents = 0
    try:
        for event in yaml.parse(text, Loader=yaml.CSafeLoader):
            kind = type(event)
            if kind is yaml.ScalarEvent:
                node = yaml.ScalarNode(None, event.value, event.start_mark, event.end_mark,
                                       event.style or None)
            elif kind is yaml.MappingStartEvent:
                node = yaml.MappingNode(None, [], event.start_mark, None)
            elif kind is yaml.SequenceStartEvent:
                node = yaml.SequenceNode(None, [], event.start_mark, None)
            elif kind is yaml.MappingEndEvent or kind is yaml.SequenceEndEvent:
                open_nodes.pop()[0].end_mark = event.end_mark
                continue
            elif kind is yaml.AliasEvent:
                raise _Unusual
            else:  # the stream's and documents' starts and ends
                if kind is yaml.DocumentStartEvent:
                    documents += 1
                    if documents > 1:
                        raise _Unusual
                continue
            if event.anchor is not None or event.tag is not None:
                raise _Unusual
            if not open_nodes:
                root = node
            else:
                parent = open_nodes[-1]
                if type(parent[0]) is yaml.SequenceNode:
                    parent[0].value.append(node)
                elif parent[1] is None:
                    parent[1] = node
                else:
                    parent[0].value.append((parent[1], node))
                    parent[1] = None
            if kind is not yaml.ScalarEvent:
                if len(open_nodes) >= MAX_NESTING - 1:
                    raise _Unusual
                open_nodes.append([node, None])
    except yaml.YAMLError:
        raise _Unusual from None
    return root


class _Trap(Exception):
    """A YAML event that a spec never has: a tag, an anchor or an alias."""

    def __init__(self, event: yaml.Event):
        super().__init__()
        self.event = event


class _TooDeep(Exception):
    """Lists and mappings nested deeper than :data:`MAX_NESTING`."""

    def __init__(self, event: yaml.Event):
        super().__init__()
        self.event = event


class _Loader(yaml.SafeLoader):
    """A composer that stops at a tag, an anchor or an alias, or at deep nesting.

    It checks the events themselves because composing loses them: PyYAML drops
    a lone ``!`` and resolves an alias to its anchor's node.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self.nesting = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or event.anchor is not None or event.tag is not None:
            raise _Trap(event)
        if self.nesting == MAX_NESTING:
            raise _TooDeep(event)
        self.nesting += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.nesting -= 1


def _quoted(formula: str) -> str:
    """A formula as a YAML string that reads back as itself."""
    if "\\" in formula or '"' in formula:
        return "'" + formula.replace("'", "''") + "'"
    return f'"{formula}"'


class _Reader:
    """Walks YAML nodes, checking shapes and keeping locations."""

    def __init__(self, text: str, source: str):
        self.text = text
        self.source = source
        self.lines = _LINE_BREAK.split(text)
        self.line_starts = [0] + [m.end() for m in _LINE_BREAK.finditer(text)]
        self.warnings: list[SpecWarning] = []

    def location(self, index: int) -> Location:
        """The place of character ``index`` of the text."""
        line = bisect.bisect_right(self.line_starts, index)
        return Location(self.source, line, index - self.line_starts[line - 1] + 1)

    def at(self, mark: yaml.Mark) -> Location:
        """The place of a PyYAML mark."""
        return self.location(mark.index)

    def mark_line(self, mark: yaml.Mark) -> str | None:
        """The source line a mark is on."""
        return self.source_line(self.at(mark).line - 1)

    def where(self, node: yaml.Node) -> Location:
        return self.at(node.start_mark)

    def line(self, node: yaml.Node) -> str | None:
        """The source line a node starts on, shown with an error."""
        return self.mark_line(node.start_mark)

    def source_line(self, number: int) -> str | None:
        """Line ``number`` (0-based) of the text; None past its end."""
        return self.lines[number] if number < len(self.lines) else None

    def trap_error(self, event: yaml.Event) -> SpecError:
        mark = event.start_mark
        char = self.text[mark.index]  # "!", "&" or "*": the parser saw a tag, anchor or alias
        if isinstance(event, (yaml.ScalarEvent, yaml.AliasEvent)):
            written = self.text[mark.index:event.end_mark.index]
            advice = f"if it is a formula, quote it: {_quoted(written)}"
        else:
            advice = "a spec uses no YAML tags, anchors or aliases: remove it"
        return SpecError(
            f"YAML reads the leading {char!r} as {_INDICATORS[char]}, not as part of a "
            f"formula; {advice}",
            self.location(mark.index),
            self.mark_line(mark),
        )

    def yaml_error(self, exc: yaml.YAMLError) -> SpecError:
        """Turn PyYAML's error into ours; a formula YAML misread gets the advice to quote it."""
        if isinstance(exc, yaml.reader.ReaderError):
            return SpecError(
                f"the character {chr(exc.character)!r} is not allowed in YAML text; remove it",
                self.location(exc.position),
            )
        problem = getattr(exc, "problem", None) or str(exc)
        marks = [m for m in (getattr(exc, "problem_mark", None), getattr(exc, "context_mark", None))
                 if m is not None]
        for mark in marks:
            line = self.mark_line(mark) or ""
            start = _VALUE_START.match(line).end()
            value = line[start:].split(" #", 1)[0].rstrip()
            lead = next((lead for lead in _INDICATORS if value.startswith(lead)), None)
            if lead is not None:
                return SpecError(
                    f"YAML reads the leading {lead!r} as {_INDICATORS[lead]}, not as part of a "
                    f"formula; if it is a formula, quote it: {_quoted(value)} (YAML: {problem})",
                    Location(self.source, self.at(mark).line, start + 1),
                    line,
                )
        if not marks:
            return SpecError(f"YAML syntax: {problem}", Location(self.source, 1, 1))
        mark, context = marks[0], getattr(exc, "context_mark", None)
        if problem.startswith("but "):  # "expected a single document ... but found another"
            problem = f"{exc.context} {problem}"
        elif context is not None and context is not mark and exc.context:
            place = self.at(context)
            problem += f" ({exc.context} at line {place.line}, column {place.column})"
        return SpecError(
            f"YAML syntax: {problem}",
            self.at(mark),
            self.mark_line(mark),
        )

    def mapping(self, node: yaml.Node, what: str) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """A mapping node as {key text: (key node, value node)}; keys are names."""
        if not isinstance(node, yaml.MappingNode):
            raise SpecError(
                f"{what} must be a mapping (name: value)", self.where(node), self.line(node)
            )
        result: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise SpecError(
                    f"a key of {what} must be a plain name", self.where(key_node),
                    self.line(key_node),
                )
            key = key_node.value
            if key in result:
                first = self.where(result[key][0])
                raise SpecError(
                    f"{key!r} appears twice in {what} (first at {first})",
                    self.where(key_node),
                    self.line(key_node),
                )
            result[key] = (key_node, value_node)
        return result

    def variables(self, node: yaml.Node, owner: str, others: list[Variable]) -> list[Variable]:
        if _is_empty(node, yaml.MappingNode):
            return []
        declared = {v.name: v for v in others}
        result = []
        for name, (key_node, value_node) in self.mapping(node, f"{owner}_vars").items():
            lo, hi = self.domain(value_node, name)
            variable = make_variable(
                name, owner, lo, hi, self.where(key_node), declared, self.line(key_node)
            )
            declared[name] = variable
            result.append(variable)
        return result

    def domain(self, node: yaml.Node, name: str) -> tuple[int | None, int | None]:
        """Read ``bool``, ``"lo..hi"`` or ``[lo, hi]``."""
        if isinstance(node, yaml.ScalarNode):
            if node.value in ("bool", "boolean"):
                return None, None
            match = _RANGE.match(node.value)
            if match:
                where, line = self.where(node), self.line(node)
                return integer(match.group(1), where, line), integer(match.group(2), where, line)
        elif isinstance(node, yaml.SequenceNode) and len(node.value) == 2:
            items = node.value
            if all(isinstance(i, yaml.ScalarNode) and _INTEGER.match(i.value) for i in items):
                lo, hi = (integer(i.value.strip(), self.where(i), self.line(i)) for i in items)
                return lo, hi
        raise SpecError(
            f"the domain of {name!r} must be bool, \"lo..hi\" (e.g. \"0..13\") or [lo, hi]",
            self.where(node),
            self.line(node),
        )

    def expect(self, node: yaml.Node) -> str:
        """The value of ``expect:``: a verdict the spec expects of itself."""
        if isinstance(node, yaml.ScalarNode):
            return expected_verdict(node.value, self.where(node), self.line(node))
        found = "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"
        return expected_verdict(None, self.where(node), self.line(node), found)

    def formulas(self, node: yaml.Node, section: str) -> list[Formula]:
        """A section: one formula, a list of formulas, or empty."""
        if _is_empty(node, yaml.SequenceNode):
            return []
        if isinstance(node, yaml.SequenceNode):
            return [self.formula(item, section) for item in node.value]
        return [self.formula(node, section)]

    def formula(self, node: yaml.Node, section: str) -> Formula:
        if not isinstance(node, yaml.ScalarNode):
            kind = "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"
            raise SpecError(
                f"{section}: expected a formula, but YAML read {kind} here "
                "('[', '{' and ': ' mean that to YAML); write the formula as a quoted string",
                self.where(node),
                self.line(node),
            )
        locate = self.locator(node)
        try:
            formula, warnings = parse(node.value, locate(0), locate)
        except SpecError as exc:
            if node.style == '"' and "\\" in self.text[node.start_mark.index:node.end_mark.index]:
                raise SpecError(
                    f"{exc.message} (in a double-quoted YAML string a backslash starts an "
                    "escape: write /\\ and \\/ in single quotes, or double the backslash)",
                    exc.where,
                    exc.text,
                ) from None
            raise
        self.warnings.extend(warnings)
        return formula

    def locator(self, node: yaml.ScalarNode) -> Locator:
        """Map offsets in a scalar's value to file places.

        The value differs from its source when YAML folded lines, removed
        indentation or quotes, or read escapes: walk both, matching each value
        character to the next source character like it (whitespace matches
        whitespace) and skipping source characters that have no counterpart.
        """
        start = node.start_mark.index
        raw = self.text[start:node.end_mark.index]
        if node.style in ("|", ">"):
            j = raw.find("\n") + 1  # past the header line
        else:
            j = 1 if node.style in ('"', "'") else 0
        value = node.value
        if raw.startswith(value, j) and "\n" not in value and "\r" not in value:
            # Written verbatim on one line (most formulas): _offsets_by_walk
            # would find each character where it is.
            first = self.location(start + j)
            return lambda offset: Location(first.source, first.line,
                                           first.column + min(offset, len(value)))
        offsets = _offsets_by_walk(value, raw, j)
        return lambda offset: self.location(start + offsets[min(offset, len(offsets) - 1)])


def _offsets_by_walk(value: str, raw: str, j: int) -> list[int]:
    """For each character of a scalar's ``value`` (and its end), its index in
    ``raw``, the scalar's source, whose value starts at or after index ``j``."""
    offsets = []
    for ch in value:
        k = j
        while k < len(raw) and not _same(ch, raw[k]) and raw[k] in _SKIPPED:
            k += 1
        if k < len(raw) and _same(ch, raw[k]):
            j = k
        offsets.append(j)
        j += 1
    offsets.append(j)
    return offsets


def _same(value_char: str, source_char: str) -> bool:
    return value_char == source_char or (value_char.isspace() and source_char.isspace())


def _is_empty(node: yaml.Node, collection: type) -> bool:
    """An empty value: nothing, ``~``, ``null``, or an empty ``collection``."""
    if isinstance(node, yaml.ScalarNode):
        return node.style is None and node.value in _NULLS
    return isinstance(node, collection) and not node.value
