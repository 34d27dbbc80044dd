"""The formula language of DESIGN section 6: lexer, parser, syntax tree, evaluator.

Precedence, high to low: unary (``!`` ``~`` and unary ``-``), arithmetic
(``+`` ``-``), comparison (``= != < <= > >=``), ``&``, ``|``, ``^``, ``->``,
``<->``. Every binary operator is left-associative, ``->`` included (as slugs
and gr1c parse it); a chained ``->`` without parentheses gets a warning,
because a reader of TLA+ or TuLiP expects the other reading.

The parser knows nothing of declarations: it builds a tree whose names are
plain strings. :mod:`gr1split.spec` resolves names and checks types.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Union

from gr1split.errors import Location, SpecError, SpecWarning

# Token spellings, longest first, mapped to the canonical operator.
_OPERATORS = [
    ("<-->", "<->"),
    ("<->", "<->"),
    ("-->", "->"),
    ("->", "->"),
    ("&&", "&"),
    ("||", "|"),
    ("/\\", "&"),
    ("\\/", "|"),
    ("!=", "!="),
    ("<=", "<="),
    (">=", ">="),
    ("==", "="),
    ("[]", "[]"),
    ("<>", "<>"),
    ("=", "="),
    ("<", "<"),
    (">", ">"),
    ("!", "!"),
    ("~", "!"),
    ("&", "&"),
    ("|", "|"),
    ("^", "^"),
    ("+", "+"),
    ("-", "-"),
    ("(", "("),
    (")", ")"),
    ("'", "'"),
]

BOOLEAN_OPERATORS = ("&", "|", "^", "->", "<->")
COMPARISONS = ("=", "!=", "<", "<=", ">", ">=")
ARITHMETIC = ("+", "-")

# Binary operator levels, loosest first.
_LEVELS = [("<->",), ("->",), ("^",), ("|",), ("&",), COMPARISONS, ARITHMETIC]

TEMPORAL_WORDS = ("X", "G", "F", "U", "W", "R", "next", "always", "eventually")

# Maps an offset in a formula's text to its place in the file.
Locator = Callable[[int], Location]


@dataclass(frozen=True)
class Token:
    kind: str  # "name", "number", "keyword" (TRUE/FALSE), "op", "end"
    text: str  # the canonical operator for "op", else the source spelling
    offset: int  # index in the formula text
    spelling: str  # the token as written


@dataclass(frozen=True)
class Const:
    value: bool
    where: Location


@dataclass(frozen=True)
class Num:
    value: int
    where: Location


@dataclass(frozen=True)
class Name:
    name: str
    primed: bool
    where: Location


@dataclass(frozen=True)
class Unary:
    op: str  # "!" or "-"
    arg: Node
    where: Location


@dataclass(frozen=True)
class Binary:
    op: str  # one of BOOLEAN_OPERATORS, COMPARISONS or ARITHMETIC
    left: Node
    right: Node
    where: Location


Node = Union[Const, Num, Name, Unary, Binary]


@dataclass(frozen=True)
class Formula:
    """One formula as written: its text, where it starts, and its tree."""

    text: str
    where: Location
    tree: Node


def text_locator(text: str, start: Location) -> Locator:
    """The locator of a formula written verbatim in the file from ``start`` on."""

    def locate(offset: int) -> Location:
        before = text[:offset]
        newlines = before.count("\n")
        if newlines == 0:
            return start.shifted(offset)
        return Location(start.source, start.line + newlines, offset - before.rfind("\n"))

    return locate


def tokenize(text: str, locate: Locator) -> list[Token]:
    """Split a formula into tokens; an unknown character is an input error."""
    tokens = []
    i = 0
    while i < len(text):
        ch = text[i]
        if ch.isspace():
            i += 1
            continue
        if ch.isalpha() or ch == "_":
            j = i + 1
            while j < len(text) and (text[j].isalnum() or text[j] in "_."):
                j += 1
            word = text[i:j]
            kind = "keyword" if word in ("TRUE", "FALSE") else "name"
            tokens.append(Token(kind, word, i, word))
            i = j
            continue
        if ch.isdigit():
            j = i + 1
            while j < len(text) and text[j].isdigit():
                j += 1
            if j < len(text) and (text[j].isalpha() or text[j] == "_"):
                raise SpecError(
                    f"a name may not start with a digit: {text[i:j + 1]!r}", locate(i), text
                )
            tokens.append(Token("number", text[i:j], i, text[i:j]))
            i = j
            continue
        for spelling, op in _OPERATORS:
            if text.startswith(spelling, i):
                tokens.append(Token("op", op, i, spelling))
                i += len(spelling)
                break
        else:
            raise SpecError(f"unexpected character {ch!r} in formula", locate(i), text)
    tokens.append(Token("end", "", len(text), ""))
    return tokens


_TEMPORAL_HINT = (
    "temporal operator {op!r} is not allowed inside a formula: the section says "
    "what is temporal (safety formulas hold always, liveness formulas infinitely often)"
)


class _Parser:
    """Recursive descent over the precedence levels of :data:`_LEVELS`."""

    def __init__(self, text: str, locate: Locator):
        self.text = text
        self.locate = locate
        self.tokens = tokenize(text, locate)
        self.pos = 0
        self.warnings: list[SpecWarning] = []

    def where(self, token: Token) -> Location:
        return self.locate(token.offset)

    def peek(self) -> Token:
        return self.tokens[self.pos]

    def advance(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def at_op(self, op: str) -> bool:
        token = self.peek()
        return token.kind == "op" and token.text == op

    def fail(self, message: str, token: Token) -> SpecError:
        return SpecError(message, self.where(token), self.text)

    def parse(self) -> Node:
        if self.peek().kind == "end":
            raise SpecError("empty formula", self.locate(0), self.text)
        tree = self.binary(0)
        token = self.peek()
        if token.kind == "end":
            return tree
        if token.kind == "op" and token.text == ")":
            raise self.fail("unbalanced ')': there is no '(' for it to close", token)
        if token.kind == "op" and token.text == "<>":
            raise self.fail(
                "unexpected '<>': for 'not equal' write '!='; "
                + _TEMPORAL_HINT.format(op="<>"),
                token,
            )
        if token.kind == "name" and token.text in TEMPORAL_WORDS:
            raise self.fail(_TEMPORAL_HINT.format(op=token.text), token)
        raise self.fail(
            f"expected an operator or the end of the formula, found {self.describe(token)}",
            token,
        )

    @staticmethod
    def describe(token: Token) -> str:
        return "the end of the formula" if token.kind == "end" else repr(token.spelling)

    def binary(self, level: int) -> Node:
        if level == len(_LEVELS):
            return self.unary()
        ops = _LEVELS[level]
        left = self.binary(level + 1)
        chained = 0
        while self.peek().kind == "op" and self.peek().text in ops:
            token = self.advance()
            right = self.operand(level + 1, token)
            left = Binary(token.text, left, right, self.where(token))
            chained += 1
            if token.text == "->" and chained == 2:
                self.warnings.append(
                    SpecWarning(
                        "chained '->' without parentheses reads as (a -> b) -> c, "
                        "as in slugs and gr1c; add parentheses to say which you mean",
                        self.where(token),
                    )
                )
        return left

    def operand(self, level: int, operator: Token) -> Node:
        """The right operand of a binary operator; none at all is a trailing operator."""
        if self.peek().kind == "end":
            raise self.fail(
                f"the formula ends after {operator.spelling!r}: it needs a right operand",
                self.peek(),
            )
        return self.binary(level)

    def unary(self) -> Node:
        token = self.peek()
        if token.kind == "op" and token.text in ("!", "-"):
            self.advance()
            return Unary(token.text, self.operand(len(_LEVELS), token), self.where(token))
        return self.primary()

    def primary(self) -> Node:
        token = self.advance()
        if token.kind == "keyword":
            return Const(token.text == "TRUE", self.where(token))
        if token.kind == "number":
            return Num(int(token.text), self.where(token))
        if token.kind == "name":
            following = self.peek()
            if token.text in TEMPORAL_WORDS and (
                following.kind in ("name", "number", "keyword")
                or (following.kind == "op" and following.text in ("(", "!"))
            ):
                raise self.fail(_TEMPORAL_HINT.format(op=token.text), token)
            primed = self.at_op("'")
            if primed:
                self.advance()
                if self.at_op("'"):
                    raise self.fail("a variable can be primed only once", self.peek())
            return Name(token.text, primed, self.where(token))
        if token.kind == "op" and token.text == "(":
            if self.at_op(")"):
                raise self.fail("empty parentheses: '()' holds no formula", self.peek())
            inner = self.binary(0)
            closing = self.advance()
            if not (closing.kind == "op" and closing.text == ")"):
                raise self.fail(
                    f"unbalanced '(' at column {self.where(token).column}: "
                    f"expected ')', found {self.describe(closing)}",
                    closing,
                )
            if self.at_op("'"):
                raise self.fail(
                    "only a variable can be primed, not a parenthesized formula", self.peek()
                )
            return inner
        if token.kind == "op" and token.text in ("[]", "<>"):
            raise self.fail(_TEMPORAL_HINT.format(op=token.text), token)
        if token.kind == "op" and token.text == "'":
            raise self.fail("a prime must follow a variable name", token)
        raise self.fail(f"expected a formula, found {self.describe(token)}", token)


def parse(text: str, where: Location,
          locate: Locator | None = None) -> tuple[Formula, list[SpecWarning]]:
    """Parse one formula that starts at ``where``; return it with its warnings.

    ``locate`` maps offsets in ``text`` to file places when the text is not
    written verbatim in the file (a YAML scalar with escapes or folded lines);
    by default the text is taken to be verbatim from ``where`` on.
    """
    parser = _Parser(text, locate or text_locator(text, where))
    tree = parser.parse()
    return Formula(text, where, tree), parser.warnings


def names(tree: Node):
    """Yield every :class:`Name` in a tree, left to right."""
    if isinstance(tree, Name):
        yield tree
    elif isinstance(tree, Unary):
        yield from names(tree.arg)
    elif isinstance(tree, Binary):
        yield from names(tree.left)
        yield from names(tree.right)


def evaluate(tree: Node, current: dict, nxt: dict | None = None) -> bool | int:
    """The value of a tree in a state (and, for primed names, a next state).

    Values are Python ``bool`` for Boolean variables and ``int`` for integer
    ones. Arithmetic is exact.
    """
    if isinstance(tree, (Const, Num)):
        return tree.value
    if isinstance(tree, Name):
        return (nxt if tree.primed else current)[tree.name]
    if isinstance(tree, Unary):
        value = evaluate(tree.arg, current, nxt)
        return (not value) if tree.op == "!" else -value
    a = evaluate(tree.left, current, nxt)
    b = evaluate(tree.right, current, nxt)
    return _BINARY[tree.op](a, b)


_BINARY = {
    "&": lambda a, b: a and b,
    "|": lambda a, b: a or b,
    "^": lambda a, b: a != b,
    "->": lambda a, b: (not a) or b,
    "<->": lambda a, b: a == b,
    "=": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
}
