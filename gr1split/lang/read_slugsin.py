"""Read slugs' low-level format (``.slugsin``) into a :class:`Spec`, as slugs reads it.

The sections are those of structured slugs (``[INPUT]`` ... ``[SYS_LIVENESS]``,
exact and case-sensitive); a line whose first non-blank character is ``#`` is
a comment (slugs knows no comment after text). A variable line is one name;
a formula line is one formula in Polish notation over whitespace-separated
tokens: ``!`` (one operand), ``&`` ``|`` ``^`` (two), the constants ``1`` and
``0``, a variable or a primed variable (``a'``), and the buffers of slugs:
``$ n f0 ... f(n-1)`` is the value of ``f(n-1)``, and inside the formulas of
the innermost buffer ``? i`` is the value of its element ``i`` (one already
read). The lines of a section are a conjunction.

Integer variables are written as slugs' compiler writes them: ``x: lo...hi``
becomes the bits ``x@0.lo.hi``, ``x@1``, ..., ``x@(b-1)`` with
``b = (hi - lo).bit_length()``, least significant first, holding ``x - lo``.
Such a group is read back as the one integer variable ``x`` in ``lo..hi``
(declared where its first bit is), and each bit in a formula as a
:class:`~gr1split.lang.formula.Bit` of it. The values past ``hi`` that the
bits could hold are outside the domain, as slugs' compiler makes them with
its "Variable limits" lines.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

from gr1split.errors import Location, SpecError
from gr1split.lang.formula import Binary, Bit, Const, Formula, Name, Node, Unary, check_depth
from gr1split.lang.read_slugs import SECTION_HEADERS
from gr1split.lang.spec import SECTIONS, Spec, Variable, build_spec, make_variable

_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_FIRST_BIT = re.compile(r"^(.+)@0\.(-?[0-9]+)\.(-?[0-9]+)$")
_OTHER_BIT = re.compile(r"^(.+)@([1-9][0-9]*)$")
_COUNT = re.compile(r"^[0-9]+$")
# A buffer's formulas may share subformulas (``? i`` twice); spelled out as
# trees, a formula may hold at most this many nodes.
MAX_TREE_NODES = 1_000_000


def read_slugsin(text: str, source: str) -> Spec:
    """Parse slugsin text; ``source`` names the file in messages."""
    lines: dict[str, list[tuple[str, Location]]] = {k: [] for k in SECTION_HEADERS.values()}
    current = None
    for number, raw in enumerate(_LINE_BREAK.split(text), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        where = Location(source, number, len(raw) - len(raw.lstrip()) + 1)
        if stripped.startswith("["):
            if stripped not in SECTION_HEADERS:
                raise SpecError(
                    f"unknown section {stripped}; the sections are {', '.join(SECTION_HEADERS)}",
                    where,
                    raw,
                )
            current = SECTION_HEADERS[stripped]
        elif current is None:
            raise SpecError(
                "text before the first section header: start with a header such as [INPUT]",
                where,
                raw,
            )
        else:
            lines[current].append((stripped, where))
    if current is None:
        raise SpecError(
            "empty spec: expected sections such as [INPUT], [OUTPUT] and [SYS_LIVENESS]",
            Location(source, 1, 1),
        )
    variables, atoms = _declarations(lines)
    sections = {
        name: [_formula(line, where, atoms) for line, where in lines[name]]
        for name in SECTIONS
    }
    return build_spec(source, variables, sections, [])


@dataclass
class _Integer:
    """An integer variable gathered from its bit lines."""

    name: str
    owner: str
    lo: int
    hi: int
    where: Location
    text: str
    bits: dict[int, Location] = field(default_factory=dict)


def _declarations(lines) -> tuple[list[Variable], dict[str, Node]]:
    """The variables, and what each bit name (and its primed form) reads as."""
    order: list[tuple[str, str, str, Location, str]] = []  # (kind, name, owner, where, line)
    integers: dict[str, _Integer] = {}
    others: list[tuple[str, int, Location, str, str]] = []
    for owner in ("env", "sys"):
        for line, where in lines[owner]:
            first, other = _FIRST_BIT.match(line), _OTHER_BIT.match(line)
            if first:
                name, lo, hi = first.group(1), int(first.group(2)), int(first.group(3))
                if name in integers:
                    raise SpecError(
                        f"the first bit of {name!r} is declared twice (first at "
                        f"{integers[name].where})",
                        where,
                        line,
                    )
                integers[name] = _Integer(name, owner, lo, hi, where, line, {0: where})
                order.append(("int", name, owner, where, line))
            elif other:
                others.append((other.group(1), int(other.group(2)), where, line, owner))
            else:
                order.append(("bool", line, owner, where, line))
    for name, index, where, line, owner in others:
        group = integers.get(name)
        if group is None:
            raise SpecError(
                f"bit {index} of {name!r} without its first bit: slugs' compiler declares "
                f"an integer as {name}@0.lo.hi, {name}@1, ...",
                where,
                line,
            )
        if group.owner != owner or index in group.bits:
            raise SpecError(
                f"bit {index} of {name!r} is declared twice or in the other variable section "
                f"(its first bit is at {group.where})",
                where,
                line,
            )
        group.bits[index] = where
    variables: list[Variable] = []
    declared: dict[str, Variable] = {}
    atoms: dict[str, Node] = {}
    for kind, name, owner, where, line in order:
        if kind == "bool":
            variable = make_variable(name, owner, None, None, where, declared, line)
            atoms[name] = Name(name, False, where)
            atoms[name + "'"] = Name(name, True, where)
        else:
            group = integers[name]
            variable = make_variable(name, owner, group.lo, group.hi, where, declared, line)
            _check_bits(group)
            for index in group.bits:
                spelled = f"{name}@0.{group.lo}.{group.hi}" if index == 0 else f"{name}@{index}"
                atoms[spelled] = Bit(name, False, index, group.lo, where)
                atoms[spelled + "'"] = Bit(name, True, index, group.lo, where)
        declared[name] = variable
        variables.append(variable)
    return variables, atoms


def _check_bits(group: _Integer) -> None:
    """An integer's bits are exactly 0..b-1, b the width of ``hi - lo``."""
    width = (group.hi - group.lo).bit_length()
    if width == 0:
        raise SpecError(
            f"{group.text!r} declares the range {group.lo}..{group.hi}, which needs no bit",
            group.where,
            group.text,
        )
    extra = sorted(i for i in group.bits if i >= width)
    if extra:
        raise SpecError(
            f"bit {extra[0]} of {group.name!r} is past the {width} bits of "
            f"{group.lo}..{group.hi}",
            group.bits[extra[0]],
        )
    missing = [i for i in range(width) if i not in group.bits]
    if missing:
        raise SpecError(
            f"{group.name!r} in {group.lo}..{group.hi} needs {width} bits, "
            f"but {group.name}@{missing[0]} is not declared",
            group.where,
            group.text,
        )


@dataclass
class _Pending:
    """An operator or buffer waiting for its operands, while reading left to right."""

    token: str  # "!", "&", "|", "^" or "$"
    where: Location
    wanted: int
    operands: list[Node] = field(default_factory=list)


def _formula(line: str, where: Location, atoms: dict[str, Node]) -> Formula:
    """One Polish-notation line, read left to right with an explicit stack.

    A finished operand goes to the innermost pending operator or buffer; a
    buffer's finished elements are what ``? i`` recalls inside it.
    """
    tokens = [(m.group(0), where.shifted(m.start())) for m in re.finditer(r"\S+", line)]
    stack: list[_Pending] = []
    result = None
    position = 0
    while position < len(tokens):
        if result is not None:
            token, place = tokens[position]
            raise SpecError(
                f"stray text after a complete formula: {token!r}", place, line
            )
        token, place = tokens[position]
        position += 1
        node = None
        if token in ("&", "|", "^"):
            stack.append(_Pending(token, place, 2))
        elif token == "!":
            stack.append(_Pending(token, place, 1))
        elif token in ("$", "?"):
            count, position = _number_after(tokens, position, token, place, line)
            if token == "$":
                if count == 0:
                    raise SpecError("a buffer '$ 0' holds no formula", place, line)
                stack.append(_Pending("$", place, count))
            else:
                buffer = next((p for p in reversed(stack) if p.token == "$"), None)
                if buffer is None:
                    raise SpecError("'?' recalls a buffer element outside any '$' buffer",
                                    place, line)
                if count >= len(buffer.operands):
                    raise SpecError(
                        f"'? {count}' recalls an element of the buffer at column "
                        f"{buffer.where.column} that is not stored yet (it has "
                        f"{len(buffer.operands)})",
                        place,
                        line,
                    )
                node = buffer.operands[count]
        elif token in ("0", "1"):
            node = Const(token == "1", place)
        else:
            atom = atoms.get(token)
            if atom is None:
                raise SpecError(f"unknown variable {token!r}", place, line)
            node = replace(atom, where=place)
        while node is not None:
            if not stack:
                result, node = node, None
                break
            top = stack[-1]
            top.operands.append(node)
            if len(top.operands) < top.wanted:
                node = None
                break
            stack.pop()
            node = _finish(top)
    if result is None:
        top = stack[-1] if stack else None
        what = "an empty formula" if top is None else (
            f"{top.token!r} at column {top.where.column} needs {top.wanted} operands, "
            f"found {len(top.operands)}"
        )
        raise SpecError(f"premature end of line: {what}", where.shifted(len(line)), line)
    _check_size(result, where, line)
    check_depth(result, where, line)
    return Formula(line, where, result)


def _number_after(tokens, position: int, token: str, place: Location, line: str):
    if position == len(tokens) or not _COUNT.match(tokens[position][0]):
        found = "the end of the line" if position == len(tokens) else repr(tokens[position][0])
        raise SpecError(
            f"{token!r} must be followed by a number (separated by a space), found {found}",
            place,
            line,
        )
    return int(tokens[position][0]), position + 1


def _finish(pending: _Pending) -> Node:
    if pending.token == "$":
        return pending.operands[-1]
    if pending.token == "!":
        return Unary("!", pending.operands[0], pending.where)
    return Binary(pending.token, *pending.operands, pending.where)


def _check_size(tree: Node, where: Location, line: str) -> None:
    """Refuse a formula whose buffers spell out past :data:`MAX_TREE_NODES` nodes."""
    sizes: dict[int, int] = {}
    order = [tree]
    seen = set()
    while order:  # post-order over distinct nodes
        node = order[-1]
        children = [c for c in _children(node) if id(c) not in sizes]
        if id(node) in seen or not children:
            order.pop()
            sizes[id(node)] = 1 + sum(sizes[id(c)] for c in _children(node))
            continue
        seen.add(id(node))
        order.extend(children)
    if sizes[id(tree)] > MAX_TREE_NODES:
        raise SpecError(
            f"formula too large: its buffers spell out {sizes[id(tree)]} nodes, at most "
            f"{MAX_TREE_NODES}",
            where,
            line,
        )


def _children(node: Node) -> tuple[Node, ...]:
    if isinstance(node, Unary):
        return (node.arg,)
    if isinstance(node, Binary):
        return (node.left, node.right)
    return ()
