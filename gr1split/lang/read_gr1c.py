"""Read gr1c's spec language (``.spc``) into a :class:`Spec`, as gr1c 0.13 reads it.

A file is a sequence of sections, each ended by ``;``, whose keyword starts a
line: ``ENV:`` and ``SYS:`` declare variables (``x`` Boolean, ``x [0,n]`` the
integers 0..n; gr1c knows no other lower bound), ``ENVINIT:`` and
``SYSINIT:`` hold a formula (at most one section each), ``ENVTRANS:`` and
``SYSTRANS:`` a list ``[] f & [] g ...``, ``ENVGOAL:`` and ``SYSGOAL:`` a list
``[]<> f & []<> g ...``; an absent or empty section is TRUE (an empty
``SYSGOAL:;`` is the one goal ``[]<>True``, and, as in gr1c, replaces the goals
read before it). ``#`` comments run to the end of the line.

Formulas: ``True`` ``False``, a variable, ``x op n`` with ``op`` one of
``= != < <= > >=`` and ``n`` a number (gr1c compares a variable only with a
number), ``x'`` (a next value, in the transition sections only), ``!``,
``&``, ``|``, ``->``, ``<->`` and parentheses. As gr1c's Bison grammar says
(``%left '&' '|' '!'`` on one line), ``&`` and ``|`` have the *same*
precedence and associate to the left, so ``a | b & c`` is ``(a | b) & c``;
``!`` takes the smallest formula after it; ``->`` is looser and ``<->``
loosest, both left-associative. ``&`` followed on the same line by ``[]`` or
``[]<>`` is gr1c's separator between the list's formulas.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from gr1split.errors import Location, SpecError, SpecWarning
from gr1split.lang.formula import (
    MAX_PARENTHESES,
    Binary,
    Const,
    Formula,
    Name,
    Node,
    Num,
    Unary,
    check_depth,
    integer,
)
from gr1split.lang.spec import Spec, Variable, build_spec, make_variable

_KEYWORDS = {
    "ENV:": "env",
    "SYS:": "sys",
    "ENVINIT:": "env_init",
    "SYSINIT:": "sys_init",
    "ENVTRANS:": "env_safety",
    "SYSTRANS:": "sys_safety",
    "ENVGOAL:": "env_prog",
    "SYSGOAL:": "sys_prog",
}
# gr1c's scanner, rule by rule (flex takes the longest match, then the first rule).
_TOKEN = re.compile(
    r"(?P<space>[ \t\r]+)"
    r"|(?P<newline>\n)"
    r"|(?P<comment>#[^\n]*)"
    r"|(?P<and_goal>&[ \t]*\[\]<>)"
    r"|(?P<and_safety>&[ \t]*\[\])"
    r"|(?P<goal>\[\]<>)"
    r"|(?P<safety>\[\])"
    r"|(?P<op><->|->|<=|>=|!=|<>|[()&|!=';,<>\[\]])"
    r"|(?P<number>[0-9]+(?:\.[0-9]+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.]*:?)"
)
_COMPARISONS = ("=", "!=", "<", "<=", ">", ">=")
# Binary operators, loosest first; '&' and '|' share one level.
_LEVELS = {"<->": 0, "->": 1, "&": 2, "|": 2}


@dataclass(frozen=True)
class _Token:
    kind: str  # "keyword", "name", "number", "op", "and_goal", "and_safety", "goal",
    # "safety", "end"
    text: str
    where: Location


def read_gr1c(text: str, source: str) -> Spec:
    """Parse gr1c spec text; ``source`` names the file in messages."""
    return _Parser(text, source).spec()


class _Parser:
    def __init__(self, text: str, source: str):
        self.source = source
        self.lines = text.split("\n")
        self.tokens = list(self._scan(text))
        self.pos = 0
        self.nesting = 0
        self.warnings: list[SpecWarning] = []

    # -- scanning -----------------------------------------------------------

    def _scan(self, text: str):
        """gr1c's tokens; the end is placed just after the last one, where a ';' is missing."""
        line, start, at_line_start = 1, 0, True
        i = 0
        end = Location(self.source, 1, 1)
        while i < len(text):
            match = _TOKEN.match(text, i)
            where = Location(self.source, line, i - start + 1)
            if match is None:
                raise SpecError(f"unexpected character {text[i]!r}", where, self.line_of(where))
            kind, spelled = match.lastgroup, match.group(0)
            i = match.end()
            if kind == "newline":
                line, start, at_line_start = line + 1, i, True
                continue
            if kind in ("space", "comment"):
                continue
            if kind == "name" and spelled.endswith(":"):
                if spelled in _KEYWORDS and not at_line_start:
                    raise SpecError(
                        f"section keyword {spelled} after other text on its line: gr1c reads "
                        "a section keyword only at the start of a line",
                        where,
                        self.line_of(where),
                    )
                if spelled in _KEYWORDS:
                    kind = "keyword"
                elif at_line_start:  # a section keyword misspelled
                    raise SpecError(
                        f"unknown section keyword {spelled!r}: gr1c's sections are "
                        f"{', '.join(_KEYWORDS)}",
                        where,
                        self.line_of(where),
                    )
                else:
                    # gr1c's scanner sees a name, then ':', which no rule takes.
                    spelled = spelled[:-1]
                    i -= 1
            if kind == "number" and "." in spelled:
                raise SpecError(
                    f"{spelled!r} is not an integer (gr1c would read it as "
                    f"{spelled.split('.')[0]})",
                    where,
                    self.line_of(where),
                )
            at_line_start = False
            end = where.shifted(len(spelled))
            yield _Token(kind, spelled, where)
        yield _Token("end", "", end)

    def line_of(self, where: Location) -> str:
        return self.lines[where.line - 1] if where.line <= len(self.lines) else ""

    # -- helpers ------------------------------------------------------------

    def peek(self) -> _Token:
        return self.tokens[self.pos]

    def advance(self) -> _Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def at(self, kind: str, text: str | None = None) -> bool:
        token = self.peek()
        return token.kind == kind and (text is None or token.text == text)

    def fail(self, message: str, token: _Token) -> SpecError:
        return SpecError(message, token.where, self.line_of(token.where))

    @staticmethod
    def describe(token: _Token) -> str:
        return "the end of the file" if token.kind == "end" else repr(token.text)

    def expect(self, text: str, what: str) -> _Token:
        token = self.advance()
        if token.kind != "op" or token.text != text:
            raise self.fail(f"expected {what}, found {self.describe(token)}", token)
        return token

    # -- sections -----------------------------------------------------------

    def spec(self) -> Spec:
        variables: list[Variable] = []
        declared: dict[str, Variable] = {}
        sections: dict[str, list[Formula]] = {}
        seen_init: dict[str, _Token] = {}
        if self.at("end"):
            raise SpecError(
                "empty spec: expected sections such as ENV:, SYS: and SYSGOAL:",
                Location(self.source, 1, 1),
            )
        while not self.at("end"):
            head = self.advance()
            if head.kind != "keyword":
                raise self.fail(
                    f"expected a section such as ENV:, SYS: or SYSGOAL: at the start of a "
                    f"line, found {self.describe(head)}",
                    head,
                )
            section = _KEYWORDS[head.text]
            if section in ("env", "sys"):
                self.declarations(section, variables, declared)
            elif section in ("env_init", "sys_init"):
                if section in seen_init:
                    raise self.fail(
                        f"duplicate {head.text} (the first is at {seen_init[section].where})",
                        head,
                    )
                seen_init[section] = head
                sections[section] = [] if self.at("op", ";") else [self.formula(False)]
            else:
                found = self.wrapped_list(section)
                if section == "sys_prog" and not found:
                    if sections.get(section):
                        self.warnings.append(SpecWarning(
                            "an empty SYSGOAL: section replaces the goals read before it "
                            "with []<>True, as gr1c reads it",
                            head.where,
                        ))
                    sections[section] = []
                else:
                    sections.setdefault(section, []).extend(found)
            self.expect(";", f"';' to end the {head.text} section")
        return build_spec(self.source, variables, sections, self.warnings)

    def declarations(self, owner: str, variables: list[Variable],
                     declared: dict[str, Variable]) -> None:
        """``name`` or ``name [0, n]``, until the section's ';'."""
        while self.at("name"):
            token = self.advance()
            if token.text in ("True", "False"):
                raise self.fail(f"{token.text!r} is a constant, not a variable name", token)
            lo = hi = None
            if self.at("op", "["):
                bracket = self.advance()
                lo = self.number("the lower bound 0")
                self.expect(",", "',' between the bounds")
                hi = self.number("the upper bound")
                self.expect("]", "']' to close the range")
                if lo.value != 0:
                    raise SpecError(
                        f"gr1c ranges are [0,n]: the lower bound of {token.text!r} must be 0",
                        bracket.where,
                        self.line_of(bracket.where),
                    )
                lo, hi = 0, hi.value
            variable = make_variable(token.text, owner, lo, hi, token.where, declared,
                                     self.line_of(token.where))
            declared[variable.name] = variable
            variables.append(variable)

    def number(self, what: str) -> Num:
        token = self.advance()
        if token.kind != "number":
            raise self.fail(f"expected {what} (a number), found {self.describe(token)}", token)
        return Num(integer(token.text, token.where, self.line_of(token.where)), token.where)

    def wrapped_list(self, section: str) -> list[Formula]:
        """``[] f & [] g ...`` (transitions) or ``[]<> f & []<> g ...`` (goals)."""
        goal = section.endswith("prog")
        first, joiner = ("goal", "and_goal") if goal else ("safety", "and_safety")
        wrapper = "[]<>" if goal else "[]"
        if self.at("op", ";"):
            return []
        formulas = []
        token = self.advance()
        while True:
            if token.kind != first:
                raise self.fail(
                    f"expected '{wrapper}' before each formula of this section, found "
                    f"{self.describe(token)}",
                    token,
                )
            formulas.append(self.formula(primes=not goal))
            if not self.at(joiner):
                return formulas
            token = _Token(first, wrapper, self.advance().where)

    # -- formulas -----------------------------------------------------------

    def formula(self, primes: bool) -> Formula:
        """One formula, up to the section's ';' or the next '& []' separator."""
        start = self.peek()
        tree = self.binary(0, primes)
        end = self.peek()
        text = self.source_text(start.where, end.where)
        check_depth(tree, start.where, text)
        return Formula(text, start.where, tree)

    def source_text(self, start: Location, end: Location) -> str:
        """The text from ``start`` up to (not including) ``end``, comments dropped."""
        if start.line == end.line:
            return self.lines[start.line - 1][start.column - 1:end.column - 1].strip()
        parts = [self.lines[start.line - 1][start.column - 1:]]
        parts += self.lines[start.line:end.line - 1]
        parts.append(self.lines[end.line - 1][:end.column - 1])
        return " ".join(p.split("#", 1)[0].strip() for p in parts).strip()

    def binary(self, lowest: int, primes: bool) -> Node:
        left = self.unary(primes)
        while True:
            token = self.peek()
            level = _LEVELS.get(token.text) if token.kind == "op" else None
            if level is None or level < lowest:
                return left
            self.advance()
            right = self.binary(level + 1, primes)
            left = Binary(token.text, left, right, token.where)

    def unary(self, primes: bool) -> Node:
        prefixes = []
        while self.at("op", "!"):
            prefixes.append(self.advance())
        node = self.primary(primes)
        for token in reversed(prefixes):
            node = Unary("!", node, token.where)
        return node

    def primary(self, primes: bool) -> Node:
        token = self.advance()
        if token.kind == "name":
            if token.text in ("True", "False"):
                return Const(token.text == "True", token.where)
            primed = self.at("op", "'")
            if primed:
                quote = self.advance()
                if not primes:
                    raise self.fail(
                        "a primed variable is allowed only in ENVTRANS and SYSTRANS", quote
                    )
            name = Name(token.text, primed, token.where)
            if self.peek().kind == "op" and self.peek().text in _COMPARISONS:
                op = self.advance()
                value = self.advance()
                if value.kind != "number":
                    raise self.fail(
                        f"gr1c compares a variable only with a number; found "
                        f"{self.describe(value)} after '{op.text}'",
                        value,
                    )
                number = Num(integer(value.text, value.where, self.line_of(value.where)),
                             value.where)
                return Binary(op.text, name, number, op.where)
            return name
        if token.kind == "op" and token.text == "(":
            if self.nesting == MAX_PARENTHESES:
                raise self.fail(
                    f"formula nested too deeply: more than {MAX_PARENTHESES} parentheses "
                    "open at once",
                    token,
                )
            self.nesting += 1
            inner = self.binary(0, primes)
            self.nesting -= 1
            closing = self.advance()
            if closing.kind != "op" or closing.text != ")":
                raise self.fail(
                    f"unbalanced '(' at column {token.where.column}: expected ')', found "
                    f"{self.describe(closing)}",
                    closing,
                )
            return inner
        if token.kind == "number":
            raise self.fail(
                f"gr1c compares a variable with a number, written variable first: "
                f"found {token.text!r} here",
                token,
            )
        if token.kind in ("safety", "goal", "and_safety", "and_goal") or token.text == "<>":
            raise self.fail(
                f"temporal operator {token.text!r} inside a formula: gr1c allows '[]' and "
                "'[]<>' only before each formula of a section",
                token,
            )
        raise self.fail(f"expected a formula, found {self.describe(token)}", token)
