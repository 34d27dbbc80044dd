"""Read gr1split's YAML spec format (DESIGN section 6) into a :class:`Spec`.

The file is composed into YAML nodes, not constructed into Python objects, so
that every value keeps its line and column and so that YAML 1.1's traps never
reach the spec: a key ``on``, ``off``, ``yes`` or ``no`` stays a name (PyYAML
would read it as a Boolean), and a formula that YAML swallowed (``- !x`` is a
tag, ``- *x`` an alias, ``- [x]`` a list) is reported with the advice to quote
it.
"""

from __future__ import annotations

import re

import yaml

from gr1split.errors import Location, SpecError, SpecWarning
from gr1split.formula import Formula, parse
from gr1split.spec import SECTIONS, Spec, Variable, build_spec, make_variable

_KNOWN_KEYS = ("env_vars", "sys_vars") + SECTIONS
_RANGE = re.compile(r"^\s*(-?\d+)\s*\.\.\s*(-?\d+)\s*$")
_STANDARD_TAG = "tag:yaml.org,2002:"


def read_yaml(text: str, source: str) -> Spec:
    """Parse YAML spec text; ``source`` names the file in messages."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, text, source) from None
    if root is None:
        raise SpecError(
            "empty spec: expected a mapping with 'env_vars' and 'sys_vars'",
            Location(source, 1, 1),
        )
    reader = _Reader(source)
    mapping = reader.mapping(root, "the spec")
    for key, (key_node, _) in mapping.items():
        if key not in _KNOWN_KEYS:
            raise SpecError(
                f"unknown key {key!r}; the keys are {', '.join(_KNOWN_KEYS)}",
                reader.where(key_node),
            )
    variables: list[Variable] = []
    for owner in ("env", "sys"):
        key = f"{owner}_vars"
        if key not in mapping:
            raise SpecError(f"missing key {key!r}", reader.where(root))
        variables.extend(reader.variables(mapping[key][1], owner, variables))
    sections = {
        name: reader.formulas(mapping[name][1], name) for name in SECTIONS if name in mapping
    }
    return build_spec(source, variables, sections, reader.warnings)


def _yaml_error(exc: yaml.YAMLError, text: str, source: str) -> SpecError:
    """Turn PyYAML's error into ours, with advice for the usual formula traps."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if mark is not None:
        where = Location(source, mark.line + 1, mark.column + 1)
    elif isinstance(exc, yaml.reader.ReaderError):
        before = text[: exc.position]
        where = Location(source, before.count("\n") + 1, exc.position - before.rfind("\n"))
    else:
        where = Location(source, 1, 1)
    problem = getattr(exc, "problem", None) or str(exc)
    message = f"YAML syntax: {problem}"
    if "alias" in problem or "anchor" in problem or "tag" in problem:
        message += " (a formula that starts with '*', '&' or '!' must be quoted)"
    line = text.splitlines()[where.line - 1] if where.line <= len(text.splitlines()) else None
    return SpecError(message, where, line)


class _Reader:
    """Walks YAML nodes, checking shapes and keeping locations."""

    def __init__(self, source: str):
        self.source = source
        self.warnings: list[SpecWarning] = []

    def where(self, node: yaml.Node) -> Location:
        return Location(self.source, node.start_mark.line + 1, node.start_mark.column + 1)

    def mapping(self, node: yaml.Node, what: str) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """A mapping node as {key text: (key node, value node)}; keys are names."""
        if not isinstance(node, yaml.MappingNode):
            raise SpecError(f"{what} must be a mapping (name: value)", self.where(node))
        result: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise SpecError(f"a key of {what} must be a plain name", self.where(key_node))
            key = key_node.value
            if key in result:
                first = self.where(result[key][0])
                raise SpecError(
                    f"{key!r} appears twice in {what} (first at {first})", self.where(key_node)
                )
            result[key] = (key_node, value_node)
        return result

    def variables(self, node: yaml.Node, owner: str, others: list[Variable]) -> list[Variable]:
        if _is_null(node):
            return []
        declared = {v.name: v for v in others}
        result = []
        for name, (key_node, value_node) in self.mapping(node, f"{owner}_vars").items():
            lo, hi = self.domain(value_node, name)
            variable = make_variable(name, owner, lo, hi, self.where(key_node), declared)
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
                return int(match.group(1)), int(match.group(2))
        elif isinstance(node, yaml.SequenceNode) and len(node.value) == 2:
            items = node.value
            if all(isinstance(i, yaml.ScalarNode) and re.fullmatch(r"-?\d+", i.value.strip())
                   for i in items):
                return int(items[0].value), int(items[1].value)
        raise SpecError(
            f"the domain of {name!r} must be bool, \"lo..hi\" or [lo, hi]", self.where(node)
        )

    def formulas(self, node: yaml.Node, section: str) -> list[Formula]:
        """A section: one formula, a list of formulas, or empty."""
        if _is_null(node):
            return []
        if isinstance(node, yaml.SequenceNode):
            return [self.formula(item, section) for item in node.value]
        return [self.formula(node, section)]

    def formula(self, node: yaml.Node, section: str) -> Formula:
        if not isinstance(node, yaml.ScalarNode):
            kind = "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"
            raise SpecError(
                f"{section}: expected a formula, but YAML read {kind} here; "
                "quote the formula, e.g. \"[]<> x\" becomes \"x\"",
                self.where(node),
            )
        if not node.tag.startswith(_STANDARD_TAG):
            raise SpecError(
                f"{section}: YAML read {node.tag!r} as a tag, not as part of a formula; "
                f"quote the formula: \"{(node.tag + ' ' + node.value).strip()}\"",
                self.where(node),
            )
        where = self.where(node)
        if node.style in ('"', "'"):
            where = where.shifted(1)
        elif node.style in ("|", ">"):
            where = Location(self.source, where.line + 1, where.column)
        formula, warnings = parse(node.value, where)
        self.warnings.extend(warnings)
        return formula


def _is_null(node: yaml.Node) -> bool:
    return (
        isinstance(node, yaml.ScalarNode)
        and node.tag == _STANDARD_TAG + "null"
        and node.value in ("", "~", "null", "Null", "NULL")
    ) or (isinstance(node, (yaml.SequenceNode, yaml.MappingNode)) and not node.value)
