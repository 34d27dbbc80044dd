"""Read structured slugs (``.structuredslugs``, DESIGN section 6) into a :class:`Spec`.

Sections ``[INPUT]`` ``[OUTPUT]`` declare variables (``name`` or
``name:lo...hi``); ``[ENV_INIT]`` ``[SYS_INIT]`` ``[ENV_TRANS]``
``[SYS_TRANS]`` ``[ENV_LIVENESS]`` ``[SYS_LIVENESS]`` hold one formula a line,
and a section may appear more than once. ``#`` starts a comment.

Like slugs' own compiler, a line that is a well-formed formula in slugs'
internal Polish notation over Boolean variables (``| ! a b'``: operators
``| & !``, constants ``1 0``) is read as such; every other line is infix.

A comment line ``# expect: realizable`` (or ``unrealizable``) states the
verdict the spec expects of itself (:attr:`Spec.expect`), at most once.
"""

from __future__ import annotations

import re

from gr1split.errors import Location, SpecError, SpecWarning
from gr1split.lang.formula import (
    Binary,
    Const,
    Formula,
    Name,
    Node,
    Unary,
    check_depth,
    integer,
    parse,
)
from gr1split.lang.spec import Spec, Variable, build_spec, expected_verdict, make_variable

SECTION_HEADERS = {
    "[INPUT]": "env",
    "[OUTPUT]": "sys",
    "[ENV_INIT]": "env_init",
    "[SYS_INIT]": "sys_init",
    "[ENV_TRANS]": "env_safety",
    "[SYS_TRANS]": "sys_safety",
    "[ENV_LIVENESS]": "env_prog",
    "[SYS_LIVENESS]": "sys_prog",
}
_HEADER = re.compile(r"^\[[^\[\]]+\]$")  # not "[]", the temporal operator
_NAME = re.compile(r"^[^:\s]+$")
_RANGE = re.compile(r"^\s*(-?[0-9]+)\s*\.\.\.\s*(-?[0-9]+)\s*$")
# Line breaks as editors and YAML count them (str.splitlines would also break at
# form feeds and other separators, numbering lines unlike an editor).
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
# A comment line that states the expected verdict: "# expect: unrealizable".
_EXPECT = re.compile(r"^\s*#\s*expect\s*:\s*")


def read_slugs(text: str, source: str) -> Spec:
    """Parse structured slugs text; ``source`` names the file in messages."""
    lines: dict[str, list[tuple[str, Location]]] = {key: [] for key in SECTION_HEADERS.values()}
    current = None
    expect: tuple[str, Location] | None = None
    for number, raw in enumerate(_LINE_BREAK.split(text), start=1):
        content = raw.split("#", 1)[0]
        stripped = content.strip()
        if not stripped:
            declared = _EXPECT.match(raw)
            if declared:
                where = Location(source, number, declared.end() + 1)
                if expect is not None:
                    raise SpecError(f"a second expect line (the first is at {expect[1]})",
                                    where, raw)
                expect = (expected_verdict(raw[declared.end():].rstrip(), where, raw), where)
            continue
        where = Location(source, number, len(content) - len(content.lstrip()) + 1)
        if _HEADER.match(stripped):
            header = stripped.upper()
            if header not in SECTION_HEADERS:
                raise SpecError(
                    f"unknown section {stripped}; the sections are {', '.join(SECTION_HEADERS)}",
                    where,
                    raw,
                )
            current = SECTION_HEADERS[header]
            continue
        if current is None:
            raise SpecError(
                "text before the first section header: start with a header such as [INPUT]",
                where,
                raw,
            )
        lines[current].append((stripped, where))
    if current is None:
        raise SpecError(
            "empty spec: expected sections such as [INPUT], [OUTPUT] and [SYS_LIVENESS]",
            Location(source, 1, 1),
        )

    variables: list[Variable] = []
    declared: dict[str, Variable] = {}
    for owner in ("env", "sys"):
        for line, where in lines[owner]:
            variable = _declaration(line, owner, where, declared)
            declared[variable.name] = variable
            variables.append(variable)

    booleans = {v.name for v in variables if v.is_bool}
    warnings: list[SpecWarning] = []
    sections: dict[str, list[Formula]] = {}
    for section in ("env_init", "sys_init", "env_safety", "sys_safety", "env_prog", "sys_prog"):
        formulas = []
        for line, where in lines[section]:
            polish = _polish(line, where, booleans)
            if polish is not None:
                check_depth(polish, where, line)
                formulas.append(Formula(line, where, polish))
                continue
            formula, found = parse(line, where)
            warnings.extend(found)
            formulas.append(formula)
        sections[section] = formulas
    spec = build_spec(source, variables, sections, warnings)
    spec.expect = expect[0] if expect else None
    return spec


def _declaration(line: str, owner: str, where: Location,
                 declared: dict[str, Variable]) -> Variable:
    """A variable line: ``name`` (Boolean) or ``name:lo...hi``."""
    head, colon, domain = line.partition(":")
    name = head.rstrip()
    if not _NAME.match(name):
        raise SpecError(
            "a variable line is 'name' (Boolean) or 'name:lo...hi', one variable a line",
            where,
            line,
        )
    if not colon:
        return make_variable(name, owner, None, None, where, declared, line)
    match = _RANGE.match(domain)
    if not match:
        raise SpecError(
            f"the domain of {name!r} must be lo...hi with three dots, e.g. {name}:0...13",
            where.shifted(len(head) + 1 + len(domain) - len(domain.lstrip())),
            line,
        )
    bounds = where.shifted(len(head) + 1)
    lo, hi = (integer(match.group(k), bounds, line) for k in (1, 2))
    return make_variable(name, owner, lo, hi, where, declared, line)


def _polish(line: str, where: Location, booleans: set[str]) -> Node | None:
    """The tree of a Polish-notation line, or None when the line is not one.

    Read right to left with a stack, as slugs checks it: a line is Polish when
    every token is an operator, a constant or a (primed) Boolean variable and
    exactly one formula is left on the stack.
    """
    tokens = []
    for match in re.finditer(r"\S+", line):
        tokens.append((match.group(0), where.shifted(match.start())))
    stack: list[Node] = []
    for token, place in reversed(tokens):
        if token in ("|", "&"):
            if len(stack) < 2:
                return None
            left, right = stack.pop(), stack.pop()
            stack.append(Binary(token, left, right, place))
        elif token == "!":
            if not stack:
                return None
            stack.append(Unary("!", stack.pop(), place))
        elif token in ("0", "1"):
            stack.append(Const(token == "1", place))
        else:
            name = token[:-1] if token.endswith("'") else token
            if name not in booleans:
                return None
            stack.append(Name(name, token.endswith("'"), place))
    return stack[0] if len(stack) == 1 else None
