"""The formula language of DESIGN section 6: lexer, parser, syntax tree, evaluator.

Precedence, high to low: unary (``!`` ``~`` and unary ``-``), arithmetic
(``+`` ``-``), comparison (``= != < <= > >=``), ``&``, ``|``, ``^``, ``->``,
``<->``. Every binary operator is left-associative, ``->`` included (as slugs
and gr1c parse it); a chained ``->`` without parentheses gets a warning,
because a reader of TLA+ or TuLiP expects the other reading.

The parser knows nothing of declarations: it builds a tree whose names are
plain strings. :mod:`gr1split.lang.spec` resolves names and checks types.

Explicit values, for the checkers of explicit automata: :func:`evaluate`
walks a tree, :func:`compile_tree` writes it as one Python expression with
the same values, and :func:`specialize` folds the current state's values
into it, leaving a tree over the primed names.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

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

_CANONICAL = dict(_OPERATORS)
# The next token at a position, after any whitespace: a word (a letter or
# "_", then letters, digits, "_" and "."), ASCII digits, or an operator,
# longest first.
_TOKEN = re.compile(
    r"\s*(?:(?P<word>[^\W\d][\w.]*)|(?P<number>[0-9]+)|(?P<op>"
    + "|".join(re.escape(spelling) for spelling, _ in _OPERATORS)
    + "))"
)

BOOLEAN_OPERATORS = ("&", "|", "^", "->", "<->")
COMPARISONS = ("=", "!=", "<", "<=", ">", ">=")
ARITHMETIC = ("+", "-")

# Binary operator levels, loosest first.
_LEVELS = [("<->",), ("->",), ("^",), ("|",), ("&",), COMPARISONS, ARITHMETIC]

_PRECEDENCE = {op: level for level, ops in enumerate(_LEVELS) for op in ops}

TEMPORAL_WORDS = ("X", "G", "F", "U", "W", "R", "next", "always", "eventually")

# How deep a formula's syntax tree may be (every solver and checker walks it
# recursively), and how many parentheses may nest (the parser recurses on them).
MAX_DEPTH = 500
MAX_PARENTHESES = 100
# The most digits an integer literal or bound may have (Python refuses to turn
# integers of more than 4300 digits to and from text).
MAX_DIGITS = 1000

# Maps an offset in a formula's text to its place in the file.
Locator = Callable[[int], Location]


class Token(NamedTuple):  # a tuple: a formula has dozens, a per-cell spec 100,000s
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
class Bit:
    """Bit ``index`` (0: least significant) of the stored offset ``name - lo``.

    An integer variable in ``lo..hi`` is stored in ``(hi - lo).bit_length()``
    bits; slugs' low-level format names them ``x@0.lo.hi``, ``x@1``, ... and
    its formulas read them one by one (:mod:`gr1split.lang.read_slugsin`).
    """

    name: str
    primed: bool
    index: int
    lo: int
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


Node = Const | Num | Name | Bit | Unary | Binary


@dataclass(frozen=True)
class Formula:
    """One formula as written: its text, where it starts, and its tree."""

    text: str
    where: Location
    tree: Node


def text_locator(text: str, start: Location) -> Locator:
    """The locator of a formula written verbatim in the file from ``start`` on."""

    breaks = [i for i, ch in enumerate(text) if ch == "\n"]

    def locate(offset: int) -> Location:
        newlines = bisect.bisect_left(breaks, offset)  # the newlines before ``offset``
        if newlines == 0:
            return start.shifted(offset)
        return Location(start.source, start.line + newlines, offset - breaks[newlines - 1])

    return locate


def integer(digits: str, where: Location, text: str | None = None) -> int:
    """The value of a literal or a bound written as ASCII digits (with an optional '-')."""
    count = len(digits.lstrip("-+"))
    if count > MAX_DIGITS:
        raise SpecError(
            f"integer with {count} digits: at most {MAX_DIGITS} digits are allowed",
            where,
            text,
        )
    return int(digits)


def depth(tree: Node) -> int:
    """The number of nodes on the longest path from the root of ``tree`` to a leaf."""
    deepest = 0
    stack = [(tree, 1)]
    while stack:
        node, level = stack.pop()
        deepest = max(deepest, level)
        if isinstance(node, Unary):
            stack.append((node.arg, level + 1))
        elif isinstance(node, Binary):
            stack.append((node.left, level + 1))
            stack.append((node.right, level + 1))
    return deepest


def check_depth(tree: Node, where: Location, text: str) -> None:
    """Refuse a tree deeper than :data:`MAX_DEPTH` (the solvers walk trees recursively)."""
    found = depth(tree)
    if found > MAX_DEPTH:
        raise SpecError(
            f"formula nested too deeply: its operators nest {found} levels deep, at most "
            f"{MAX_DEPTH}; split it into several formulas (the formulas of a section are a "
            "conjunction) or group a long chain with parentheses",
            where,
            text,
        )


def tokenize(text: str, locate: Locator) -> list[Token]:
    """Split a formula into tokens; an unknown character is an input error.

    One regular expression reads the next token and the whitespace before it
    (a word, a run of digits or an operator of :data:`_OPERATORS`, longest
    first): on a per-cell 30x30 spec, whose 2,444 formulas are most of its
    text, 1.4 s of tokens took 0.5 s that way, against a loop a character.
    """
    tokens = []
    i = 0
    end = len(text)
    match = _TOKEN.match
    while i < end:
        found = match(text, i)
        if found is None:
            rest = text[i:]
            if rest.isspace():
                break
            i += len(rest) - len(rest.lstrip())
            raise SpecError(f"unexpected character {text[i]!r} in formula", locate(i), text)
        kind = found.lastgroup
        i, j = found.span(kind)
        if kind == "word":
            word = found.group(kind)
            if not (word[0].isalpha() or word[0] == "_"):  # the word's class also takes '²'
                raise SpecError(f"unexpected character {word[0]!r} in formula", locate(i), text)
            tokens.append(Token("keyword" if word in ("TRUE", "FALSE") else "name", word, i, word))
        elif kind == "number":
            if j < end and (text[j].isalpha() or text[j] == "_"):
                raise SpecError(
                    f"a name may not start with a digit: {text[i:j + 1]!r}", locate(i), text
                )
            tokens.append(Token("number", found.group(kind), i, found.group(kind)))
        else:
            spelling = found.group(kind)
            tokens.append(Token("op", _CANONICAL[spelling], i, spelling))
        i = j
    tokens.append(Token("end", "", end, ""))
    return tokens


_TEMPORAL_HINT = (
    "temporal operator {op!r} is not allowed inside a formula: the section says "
    "what is temporal (safety formulas hold always, liveness formulas infinitely often)"
)


class _Parser:
    """Precedence climbing over the levels of :data:`_LEVELS`.

    It recurses only on parentheses and on the right operand of a binary
    operator (at most one call per precedence level), never along a chain
    ``a & b & c`` or a run of prefix operators, so that the depth of Python
    recursion stays small; the nesting of parentheses is bounded by
    :data:`MAX_PARENTHESES`.
    """

    def __init__(self, text: str, locate: Locator):
        self.text = text
        self.locate = locate
        self.tokens = tokenize(text, locate)
        self.pos = 0
        self.nesting = 0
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
            check_depth(tree, self.locate(0), self.text)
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

    def binary(self, lowest: int) -> Node:
        """A formula whose binary operators are all at level ``lowest`` or tighter.

        Every operator is left-associative: after an operator of level L the
        right operand takes only tighter operators (level L + 1 on), so the
        next operator at level L or looser joins the tree built so far.
        """
        left = self.unary()
        run_level, run = None, 0  # operators of one level joined in a row
        while True:
            token = self.peek()
            level = _PRECEDENCE.get(token.text) if token.kind == "op" else None
            if level is None or level < lowest:
                return left
            self.advance()
            right = self.operand(level + 1, token)
            left = Binary(token.text, left, right, self.where(token))
            run = run + 1 if level == run_level else 1
            run_level = level
            if token.text == "->" and run == 2:
                self.warnings.append(
                    SpecWarning(
                        "chained '->' without parentheses reads as (a -> b) -> c, "
                        "as in slugs and gr1c; add parentheses to say which you mean",
                        self.where(token),
                    )
                )

    def operand(self, level: int, operator: Token) -> Node:
        """The right operand of a binary operator; none at all is a trailing operator."""
        self.expect_operand(operator)
        return self.binary(level)

    def expect_operand(self, operator: Token) -> None:
        if self.peek().kind == "end":
            raise self.fail(
                f"the formula ends after {operator.spelling!r}: it needs a right operand",
                self.peek(),
            )

    def unary(self) -> Node:
        """Prefix operators (``!`` ``-``, any number of them) and what they apply to."""
        prefixes = []
        while self.peek().kind == "op" and self.peek().text in ("!", "-"):
            token = self.advance()
            self.expect_operand(token)
            prefixes.append(token)
        node = self.primary()
        for token in reversed(prefixes):
            node = Unary(token.text, node, self.where(token))
        return node

    def primary(self) -> Node:
        token = self.advance()
        if token.kind == "keyword":
            return Const(token.text == "TRUE", self.where(token))
        if token.kind == "number":
            return Num(integer(token.text, self.where(token), self.text), self.where(token))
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
            if self.nesting == MAX_PARENTHESES:
                raise self.fail(
                    f"formula nested too deeply: more than {MAX_PARENTHESES} parentheses "
                    "open at once",
                    token,
                )
            self.nesting += 1
            inner = self.binary(0)
            self.nesting -= 1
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
    """Yield every :class:`Name` and :class:`Bit` in a tree, left to right."""
    if isinstance(tree, (Name, Bit)):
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
    if isinstance(tree, Bit):
        return bool(((nxt if tree.primed else current)[tree.name] - tree.lo) >> tree.index & 1)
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


# Nesting of the Python expression :func:`compile_tree` writes, beyond which it
# leaves the tree to :func:`evaluate` (CPython's parser refuses an expression
# nested about 200 parentheses deep).
COMPILED_NESTING = 90


class _TooDeep(Exception):
    pass


def compile_tree(tree: Node, current: dict[str, int], nxt: dict[str, int] | None = None):
    """``tree`` as a Python function ``f(c, n)`` of two tuples, or None.

    ``current`` and ``nxt`` give each unprimed and primed name its position
    in ``c`` and ``n``; then ``f(c, n)`` is ``evaluate(tree, cur, nx)`` for the
    dicts ``cur = {name: c[current[name]]}`` and ``nx`` likewise: the tree
    is written out as one Python expression with the operators of
    :data:`_BINARY` (``a and b`` for ``&``, ``(not a) or b`` for ``->``, ...;
    a chain of one ``&`` or ``|`` is written flat) and compiled once, which
    the explicit checkers call per state or edge instead of walking the tree.
    None when the expression would nest more than :data:`COMPILED_NESTING`
    levels: such a tree is left to :func:`evaluate`.
    """
    positions = {False: current, True: nxt or {}}

    def leaf(node) -> str:
        return f"{'n' if node.primed else 'c'}[{positions[node.primed][node.name]}]"

    def write(node, level: int) -> str:
        if level > COMPILED_NESTING:
            raise _TooDeep
        if isinstance(node, (Const, Num)):
            return f"({node.value!r})"
        if isinstance(node, Name):
            return leaf(node)
        if isinstance(node, Bit):
            return f"((({leaf(node)} - ({node.lo})) >> {node.index} & 1) == 1)"
        if isinstance(node, Unary):
            arg = write(node.arg, level + 1)
            return f"(not {arg})" if node.op == "!" else f"(-{arg})"
        if node.op in _FLAT:
            operands = []
            pending = [node]
            while pending:  # the chain's operands, left to right
                item = pending.pop()
                if isinstance(item, Binary) and item.op == node.op:
                    pending += [item.right, item.left]
                else:
                    operands.append(write(item, level + 1))
            return "(" + f" {_FLAT[node.op]} ".join(operands) + ")"
        a, b = write(node.left, level + 1), write(node.right, level + 1)
        return _WRITTEN[node.op].format(a, b)

    try:
        source = "lambda c, n: " + write(tree, 1)
        return eval(compile(source, "<formula>", "eval"), {})  # noqa: S307 (our own text)
    except (_TooDeep, RecursionError, SyntaxError, MemoryError):
        return None


_FLAT = {"&": "and", "|": "or"}
_WRITTEN = {
    "^": "({} != {})",
    "->": "((not {}) or {})",
    "<->": "({} == {})",
    "=": "({} == {})",
    "!=": "({} != {})",
    "<": "({} < {})",
    "<=": "({} <= {})",
    ">": "({} > {})",
    ">=": "({} >= {})",
    "+": "({} + {})",
    "-": "({} - {})",
}


def specialize(tree: Node, current: dict):
    """``tree`` with each unprimed name given its value in ``current``, folded.

    The partial evaluation the explicit checkers do once per state: the
    result is a value (``bool`` or ``int``) when no primed name is left to
    read, else a tree over the primed names whose value in every next state
    is the tree's. Boolean operators fold on one known operand (``FALSE & p``
    is FALSE, ``TRUE -> p`` is p, ...), so a per-cell rule ``(x = 3 & y = 4)
    -> ...`` is TRUE, with nothing left to evaluate, in every other cell.
    """
    if isinstance(tree, (Const, Num)):
        return tree.value
    if isinstance(tree, Name):
        return tree if tree.primed else current[tree.name]
    if isinstance(tree, Bit):
        if tree.primed:
            return tree
        return bool((current[tree.name] - tree.lo) >> tree.index & 1)
    if isinstance(tree, Unary):
        arg = specialize(tree.arg, current)
        if _known(arg):
            return (not arg) if tree.op == "!" else -arg
        return tree if arg is tree.arg else Unary(tree.op, arg, tree.where)
    op = tree.op
    a = specialize(tree.left, current)
    if op in ("&", "|", "->") and _known(a):
        if op == "&":
            return specialize(tree.right, current) if a else False
        if op == "|":
            return True if a else specialize(tree.right, current)
        return specialize(tree.right, current) if a else True
    b = specialize(tree.right, current)
    if _known(a) and _known(b):
        return _BINARY[op](a, b)
    if op in ("&", "|", "->") and _known(b):  # a is a tree
        if op == "&":
            return a if b else False
        if op == "|":
            return True if b else a
        return True if b else Unary("!", a, tree.where)
    left, right = _as_node(a, tree.left), _as_node(b, tree.right)
    if left is tree.left and right is tree.right:
        return tree  # nothing folded below: the same tree
    return Binary(op, left, right, tree.where)


def _known(value) -> bool:
    return isinstance(value, (bool, int))


def _as_node(value, original: Node) -> Node:
    """``value`` (a folded value or a tree) as a tree, ``original`` itself when it is that."""
    if not _known(value):
        return value
    if isinstance(original, (Const, Num)) and type(original.value) is type(value) \
            and original.value == value:
        return original
    return Const(value, original.where) if isinstance(value, bool) else Num(value, original.where)


def guard(tree: Node) -> dict | None:
    """The current values a rule ``premise -> body`` is about, or None.

    When ``tree`` is an implication whose premise is a conjunction of
    ``x = c`` (``c = x``, and Boolean ``b`` or ``!b``) over unprimed names,
    each name once: ``{x: c, ...}``. The rule is TRUE in every state without
    those values, whatever comes next (a per-cell rule of a gr1c spec is
    about its cell alone). None for any other tree.
    """
    if not (isinstance(tree, Binary) and tree.op == "->"):
        return None
    return _fixed_values(tree.left, primed=False)


def forbidden(tree: Node) -> dict | None:
    """The next values a clause ``!(x' = c & ...)`` forbids together, or None.

    ``{x: c, ...}`` (unprimed names as keys) when ``tree`` negates a
    conjunction of literals of primed names, each name once, as a per-cell
    spec writes its collision clause (one a cell); None for any other tree.
    """
    if not (isinstance(tree, Unary) and tree.op == "!"):
        return None
    return _fixed_values(tree.arg, primed=True)


def _fixed_values(tree: Node, primed: bool) -> dict | None:
    """{name: c} for a conjunction of literals ``x = c``, ``b``, ``!b``, each name once."""
    values: dict = {}
    pending = [tree]
    while pending:
        node = pending.pop()
        if isinstance(node, Binary) and node.op == "&":
            pending += [node.left, node.right]
            continue
        fixed = _fixed_value(node, primed)
        if fixed is None or fixed[0] in values:
            return None
        values[fixed[0]] = fixed[1]
    return values


def _fixed_value(node: Node, primed: bool) -> tuple[str, bool | int] | None:
    """(name, value) for a literal ``x = c`` of a name primed or not, as asked; else None."""
    if isinstance(node, Name) and node.primed == primed:
        return node.name, True
    if isinstance(node, Unary) and node.op == "!" and isinstance(node.arg, Name) \
            and node.arg.primed == primed:
        return node.arg.name, False
    if isinstance(node, Binary) and node.op == "=":
        for a, b in ((node.left, node.right), (node.right, node.left)):
            if isinstance(a, Name) and a.primed == primed and isinstance(b, (Num, Const)):
                return a.name, b.value
    return None
