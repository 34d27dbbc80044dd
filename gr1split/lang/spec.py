"""The spec model: variables, the six formula sections, and their checks.

A :class:`Spec` is what both readers (YAML, structured slugs) produce and what
the symbolic encoder consumes. :func:`build_spec` checks every formula against
the declarations and against the table of DESIGN section 1 (which section may
read which variables, primed or not) and the types (a Boolean is never
compared with an integer), so that the encoder can trust its input.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from gr1split.errors import Location, SpecError, SpecWarning
from gr1split.lang.formula import (
    ARITHMETIC,
    BOOLEAN_OPERATORS,
    COMPARISONS,
    TEMPORAL_WORDS,
    Binary,
    Bit,
    Const,
    Formula,
    Name,
    Node,
    Num,
    Unary,
)

SECTIONS = ("env_init", "sys_init", "env_safety", "sys_safety", "env_prog", "sys_prog")
# The system's guarantees, whose formulas are the elements of a core (DESIGN section 9).
GUARANTEE_SECTIONS = ("sys_init", "sys_safety", "sys_prog")

# One formula of a section: (section, 0-based index in that section's list as written).
Element = tuple[str, int]
# What a spec may say it expects of itself (YAML ``expect:``, slugs ``# expect:``).
VERDICTS = ("realizable", "unrealizable")

# Largest number of bits one integer variable may take.
MAX_BITS = 32


@dataclass(frozen=True)
class Variable:
    """A declared variable: Boolean when ``lo`` is None, else ``lo..hi``."""

    name: str
    owner: str  # "env" or "sys"
    lo: int | None
    hi: int | None
    where: Location

    @property
    def is_bool(self) -> bool:
        return self.lo is None

    @property
    def domain(self) -> str | list[int]:
        """The domain as the strategy schema writes it: "bool" or [lo, hi]."""
        return "bool" if self.is_bool else [self.lo, self.hi]

    def values(self) -> list:
        return [False, True] if self.is_bool else list(range(self.lo, self.hi + 1))


@dataclass
class Spec:
    """A GR(1) spec: declarations and the six sections of DESIGN section 1."""

    source: str
    env_vars: dict[str, Variable]
    sys_vars: dict[str, Variable]
    env_init: list[Formula] = field(default_factory=list)
    sys_init: list[Formula] = field(default_factory=list)
    env_safety: list[Formula] = field(default_factory=list)
    sys_safety: list[Formula] = field(default_factory=list)
    env_prog: list[Formula] = field(default_factory=list)
    sys_prog: list[Formula] = field(default_factory=list)
    warnings: list[SpecWarning] = field(default_factory=list)
    text: str = ""  # the spec as read, and its format: what a remote worker re-reads
    format: str = ""
    expect: str | None = None  # the verdict the spec says it expects (one of VERDICTS)

    @property
    def variables(self) -> dict[str, Variable]:
        return {**self.env_vars, **self.sys_vars}

    def section(self, name: str) -> list[Formula]:
        return getattr(self, name)

    def guarantees(self) -> list[Element]:
        """Every guarantee formula, in the order sys_init, sys_safety, sys_prog."""
        return [(name, index) for name in GUARANTEE_SECTIONS
                for index in range(len(self.section(name)))]

    def without(self, dropped) -> Spec:
        """This spec with each guarantee element in ``dropped`` replaced by TRUE.

        Every other formula keeps its place (section, index, line), so an
        element names the same formula in both specs. The result carries no
        text: it is no longer what the file says.
        """
        dropped = set(dropped)
        sections = {}
        for name in GUARANTEE_SECTIONS:
            sections[name] = [
                Formula("TRUE", f.where, Const(True, f.where)) if (name, i) in dropped else f
                for i, f in enumerate(self.section(name))
            ]
        return replace(self, **sections, warnings=list(self.warnings), text="", format="")


_OWNERS = {"env": "environment", "sys": "system"}
_ARTICLES = {"env": "an", "sys": "a"}

# Which variables a section may read: (unprimed owners, primed owners).
_READS = {
    "env_init": ({"env"}, set()),
    "sys_init": ({"env", "sys"}, set()),
    "env_safety": ({"env", "sys"}, {"env"}),
    "sys_safety": ({"env", "sys"}, {"env", "sys"}),
    "env_prog": ({"env", "sys"}, {"env", "sys"}),
    "sys_prog": ({"env", "sys"}, {"env", "sys"}),
}


def expected_verdict(value: str | None, where: Location, text: str | None = None,
                     found: str | None = None) -> str:
    """Check the value of an ``expect`` declaration: one of :data:`VERDICTS`.

    ``found`` says what was written when it is not a plain value (None: the value).
    """
    if value not in VERDICTS:
        raise SpecError(
            f"expect must be {' or '.join(VERDICTS)}, not {found or repr(value)}", where, text
        )
    return value


def make_variable(name: str, owner: str, lo: int | None, hi: int | None,
                  where: Location, others: dict[str, Variable],
                  text: str | None = None) -> Variable:
    """Check one declaration against the others and return the variable.

    ``text`` is the declaration as written, shown with an error.
    """
    if not (name[:1].isalpha() or name[:1] == "_") or not all(
        c.isalnum() or c in "_." for c in name
    ):
        raise SpecError(
            f"{name!r} is not a variable name (letters, digits, '_' and '.', "
            "starting with a letter or '_')",
            where,
            text,
        )
    if name in ("TRUE", "FALSE"):
        raise SpecError(f"{name!r} is a constant, not a variable name", where, text)
    if name in others:
        first = others[name]
        raise SpecError(
            f"variable {name!r} is declared twice (first as {_ARTICLES[first.owner]} "
            f"{_OWNERS[first.owner]} variable at {first.where}); rename one of them",
            where,
            text,
        )
    if lo is not None:
        if lo > hi:
            raise SpecError(
                f"empty range {lo}..{hi} for {name!r}: the lower bound must not exceed "
                "the upper one",
                where,
                text,
            )
        if (hi - lo).bit_length() > MAX_BITS:
            raise SpecError(
                f"range {lo}..{hi} of {name!r} is too large: at most 2**{MAX_BITS} values",
                where,
                text,
            )
    return Variable(name, owner, lo, hi, where)


def build_spec(source: str, variables: list[Variable],
               sections: dict[str, list[Formula]],
               warnings: list[SpecWarning]) -> Spec:
    """Assemble a spec and check every formula (names, primes, types)."""
    env = {v.name: v for v in variables if v.owner == "env"}
    sys = {v.name: v for v in variables if v.owner == "sys"}
    spec = Spec(source, env, sys, warnings=list(warnings))
    for name in SECTIONS:
        formulas = sections.get(name, [])
        for formula in formulas:
            _Checker(spec, name).check(formula)
        setattr(spec, name, list(formulas))
    return spec


class _Checker:
    """Type and scope check of one section's formulas."""

    def __init__(self, spec: Spec, section: str):
        self.spec = spec
        self.section = section
        self.variables = spec.variables
        self.text = ""

    def check(self, formula: Formula) -> None:
        self.text = formula.text
        kind, _ = self.visit(formula.tree)
        if kind != "bool":
            raise SpecError(
                "this formula is an integer term, not a condition "
                "(compare it, e.g. 'n = 1')",
                formula.where,
                formula.text,
            )

    def fail(self, message: str, where: Location) -> SpecError:
        return SpecError(message, where, self.text)

    def visit(self, node: Node) -> tuple[str, tuple[int, int] | None]:
        """Return the node's type ("bool" or "int") and, for ints, its value range."""
        if isinstance(node, Const):
            return "bool", None
        if isinstance(node, Num):
            return "int", (node.value, node.value)
        if isinstance(node, Name):
            return self.visit_name(node)
        if isinstance(node, Bit):
            return self.visit_bit(node)
        if isinstance(node, Unary):
            kind, span = self.visit(node.arg)
            if node.op == "!":
                self.expect(kind, "bool", node.arg, "'!' needs a condition")
                return "bool", None
            self.expect(kind, "int", node.arg, "unary '-' needs an integer term")
            return "int", (-span[1], -span[0])
        assert isinstance(node, Binary)
        left, lspan = self.visit(node.left)
        right, rspan = self.visit(node.right)
        if node.op in BOOLEAN_OPERATORS:
            self.expect(left, "bool", node.left, f"'{node.op}' needs conditions on both sides")
            self.expect(right, "bool", node.right, f"'{node.op}' needs conditions on both sides")
            return "bool", None
        if node.op in ARITHMETIC:
            self.expect(left, "int", node.left, f"'{node.op}' needs integer terms")
            self.expect(right, "int", node.right, f"'{node.op}' needs integer terms")
            if node.op == "+":
                return "int", (lspan[0] + rspan[0], lspan[1] + rspan[1])
            return "int", (lspan[0] - rspan[1], lspan[1] - rspan[0])
        assert node.op in COMPARISONS
        if left == "bool" or right == "bool":
            side = node.left if left == "bool" else node.right
            raise self.fail(
                f"'{node.op}' compares integers, but this side is a condition"
                + (" (for Booleans use '<->' or '^')" if node.op in ("=", "!=") else ""),
                _where(side),
            )
        if not _can_hold(node.op, lspan, rspan):
            self.spec.warnings.append(
                SpecWarning(
                    f"comparison '{node.op}' can never hold for the declared ranges "
                    f"(left side {lspan[0]}..{lspan[1]}, right side {rspan[0]}..{rspan[1]})",
                    node.where,
                )
            )
        return "bool", None

    def visit_name(self, node: Name) -> tuple[str, tuple[int, int] | None]:
        variable = self.in_scope(node)
        if variable.is_bool:
            return "bool", None
        return "int", (variable.lo, variable.hi)

    def visit_bit(self, node: Bit) -> tuple[str, None]:
        """A bit of an integer variable's stored offset: a condition."""
        variable = self.in_scope(node)
        width = (variable.hi - variable.lo).bit_length() if not variable.is_bool else 0
        if variable.is_bool or node.lo != variable.lo or not 0 <= node.index < width:
            raise self.fail(
                f"{node.name!r} has no bit {node.index} with offset {node.lo}", node.where
            )
        return "bool", None

    def in_scope(self, node: Name | Bit) -> Variable:
        """The variable a name reads, checked against the section's scope."""
        variable = self.variables.get(node.name)
        if variable is None:
            hint = ""
            if node.name in TEMPORAL_WORDS:
                hint = " (temporal operators are not allowed inside a formula)"
            elif node.name.lower() in ("true", "false"):
                hint = f" (did you mean {node.name.upper()}?)"
            raise self.fail(f"unknown name {node.name!r}{hint}", node.where)
        unprimed, primed = _READS[self.section]
        allowed = primed if node.primed else unprimed
        if variable.owner not in allowed:
            owner = _OWNERS[variable.owner]
            written = node.name + ("'" if node.primed else "")
            if node.primed and not primed:
                why = f"{self.section} may not prime variables"
            elif node.primed:
                why = f"{self.section} may not prime {owner} variables"
            else:
                why = f"{self.section} may not read {owner} variables"
            article = _ARTICLES[variable.owner]
            raise self.fail(f"{why}: {written!r} is {article} {owner} variable", node.where)
        return variable

    def expect(self, kind: str, wanted: str, node: Node, message: str) -> None:
        if kind != wanted:
            found = "a condition" if kind == "bool" else "an integer term"
            raise self.fail(f"{message}; found {found}", _where(node))


def _where(node: Node) -> Location:
    """The location of a node's leftmost token."""
    while isinstance(node, Binary):
        node = node.left
    return node.where


def _can_hold(op: str, left: tuple[int, int], right: tuple[int, int]) -> bool:
    """Whether a comparison of values in two ranges can hold for some pair."""
    (a, b), (c, d) = left, right
    return {
        "=": a <= d and c <= b,
        "!=": not (a == b == c == d),
        "<": a < d,
        "<=": a <= d,
        ">": b > c,
        ">=": b >= c,
    }[op]
