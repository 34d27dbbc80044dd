"""The symbolic game: a spec encoded over BDDs (DESIGN section 1).

An integer variable ``x`` in ``lo..hi`` is stored as the unsigned offset
``x - lo`` in ``b = (hi - lo).bit_length()`` bits named ``x@0 .. x@(b-1)``
(least significant first); a Boolean is one bit named after itself. Every
bit has a next-state copy, its name primed (``x@0'``). Bits are declared
most significant first, each current bit beside its next copy.

Integer terms are encoded exactly, as two's-complement bit vectors wide enough
for the term's whole value range (interval arithmetic decides the width), so
``x + 1 = 4`` constrains ``x`` whatever width ``x`` is stored in, and nothing
wraps around.

Domain constraints follow DESIGN section 1: ``x'`` in range is conjoined to the
environment's transitions, ``y'`` in range to the system's, and the initial
conditions are read inside the domains.
"""

from __future__ import annotations

from dataclasses import dataclass

from gr1split.game.bdd import Manager, make_manager
from gr1split.lang.formula import Binary, Bit, Name, Node, Num, Unary
from gr1split.lang.spec import Spec, Variable

_COMPARISONS = frozenset(("=", "!=", "<", "<=", ">", ">="))


@dataclass
class SymInt:
    """An integer term: two's-complement bits (LSB first) and its value range."""

    bits: list
    lo: int
    hi: int


def width_for(lo: int, hi: int) -> int:
    """Bits of a two's-complement vector that holds every value in lo..hi."""
    positive = hi.bit_length() if hi > 0 else 0
    negative = (-lo - 1).bit_length() if lo < 0 else 0
    return 1 + max(positive, negative)


def bit_name(variable: Variable, index: int) -> str:
    return variable.name if variable.is_bool else f"{variable.name}@{index}"


def bit_count(variable: Variable) -> int:
    return 1 if variable.is_bool else (variable.hi - variable.lo).bit_length()


class SymbolicGame:
    """A spec over BDDs: the predicates of DESIGN section 1 and the quantifiers.

    Attributes hold BDDs over current bits (``env_init``, ``sys_init``,
    ``domain``), over current and next bits (``env_trans`` is ρe with the
    ranges of ``x'``; ``sys_trans`` is ρs with the ranges of ``y'``), and the
    liveness lists ``env_prog`` (φi) and ``sys_prog`` (ψj), where an empty list
    in the spec is one formula TRUE. ``parts`` keeps, per safety and initial
    section, the BDD of each formula in spec order (the section is their
    conjunction with the domains): what :mod:`gr1split.game.subgame` and
    :mod:`gr1split.game.vacuity` read element by element.
    """

    def __init__(self, spec: Spec, manager: Manager | None = None):
        self.spec = spec
        self.manager = manager or make_manager()
        self.bdd = self.manager.bdd
        self.bits: dict[str, list[str]] = {}
        self._cubes: dict[tuple[str, bool, int], object] = {}  # see value_cube
        self._variables = spec.variables
        for variable in spec.variables.values():
            names = [bit_name(variable, i) for i in range(bit_count(variable))]
            self.bits[variable.name] = names
            for name in reversed(names):
                self.bdd.declare(name, name + "'")
                self.manager.pair(name, name + "'")
        self.env_bits = [b for v in spec.env_vars for b in self.bits[v]]
        self.sys_bits = [b for v in spec.sys_vars for b in self.bits[v]]
        self.state_bits = self.env_bits + self.sys_bits
        self.env_next = [b + "'" for b in self.env_bits]
        self.sys_next = [b + "'" for b in self.sys_bits]
        # Output bits, most significant first within each variable: fixing them
        # to 0 in this order picks the least output in value order.
        self.sys_bits_msb_first = [b for v in spec.sys_vars for b in reversed(self.bits[v])]
        self.sys_next_msb_first = [b + "'" for b in self.sys_bits_msb_first]
        self.to_next = {b: b + "'" for b in self.state_bits}
        self.to_current = {b + "'": b for b in self.state_bits}

        true = self.bdd.true
        self.env_domain = self.conjoin(self.in_range(v, False) for v in spec.env_vars.values())
        self.sys_domain = self.conjoin(self.in_range(v, False) for v in spec.sys_vars.values())
        self.domain = self.env_domain & self.sys_domain
        self.env_next_domain = self.conjoin(self.in_range(v, True) for v in spec.env_vars.values())
        self.sys_next_domain = self.conjoin(self.in_range(v, True) for v in spec.sys_vars.values())

        self.parts: dict[str, list] = {}
        self.env_init = self._section("env_init") & self.env_domain
        self.sys_init = self._section("sys_init") & self.sys_domain
        self.env_trans = self._section("env_safety") & self.env_next_domain
        self.sys_trans = self._section("sys_safety") & self.sys_next_domain
        self.env_prog = [self.formula(f.tree) for f in spec.env_prog] or [true]
        self.sys_prog = [self.formula(f.tree) for f in spec.sys_prog] or [true]
        self.env_blocked = ~self.env_trans
        self.transition_assumptions = any(self.uses_next(u) for u in self.env_prog)
        self.manager.encoding_done()

    # -- building -----------------------------------------------------------

    def conjoin(self, parts) -> object:
        """The conjunction of ``parts``, in pairs: each AND joins two of similar size."""
        parts = list(parts)
        if not parts:
            return self.bdd.true
        while len(parts) > 1:
            paired = [a & b for a, b in zip(parts[::2], parts[1::2])]
            if len(parts) % 2:
                paired.append(parts[-1])
            parts = paired
        return parts[0]

    def _section(self, name: str):
        parts = []
        for f in self.spec.section(name):
            parts.append(self.formula(f.tree))
            self.manager.watch()
        self.parts[name] = parts
        return self.conjoin(parts)

    def in_range(self, variable: Variable, primed: bool):
        """The bits of ``variable`` encode a value inside its range."""
        if variable.is_bool:
            return self.bdd.true
        size = variable.hi - variable.lo
        bits = [self.bit(b, primed) for b in self.bits[variable.name]]
        # le = (bits <= size), built from the least significant bit up.
        le = self.bdd.true
        for i, bit in enumerate(bits):
            le = (~bit | le) if (size >> i) & 1 else (~bit & le)
        return le

    def bit(self, name: str, primed: bool):
        return self.bdd.var(name + "'" if primed else name)

    def formula(self, tree: Node):
        """The BDD of a (type-checked) Boolean formula."""
        kind = type(tree)
        if kind is Binary:  # the common node first: per-cell specs have thousands
            op = tree.op
            if op in _COMPARISONS:
                cube = self.value_cube(tree)
                if cube is not None:
                    return cube if op == "=" else ~cube
                return self.compare(op, self.term(tree.left), self.term(tree.right))
            a, b = self.formula(tree.left), self.formula(tree.right)
            if op == "&":
                return a & b
            if op == "|":
                return a | b
            if op == "->":
                return ~a | b
            if op == "^":
                return self.bdd.apply("xor", a, b)
            return self.bdd.apply("equiv", a, b)  # <->
        if kind is Unary:
            return ~self.formula(tree.arg)
        if kind is Name:
            return self.bit(tree.name, tree.primed)
        if kind is Bit:
            return self.bit(self.bits[tree.name][tree.index], tree.primed)
        return self.bdd.true if tree.value else self.bdd.false  # Const

    def value_cube(self, tree: Binary):
        """``x = c`` or ``c = x`` (also under ``!=``) as the cube of x's bits, else None.

        The stored offset ``x - lo`` equals ``c - lo`` (FALSE when no bit
        pattern holds that): inside x's domain the set :meth:`compare` builds
        (outside it, on bit patterns past ``hi``, the arithmetic may wrap; no
        predicate of the game reads those). Per-cell specs are thousands of
        these; each cube is built once.
        """
        if tree.op not in ("=", "!="):
            return None
        left, right = tree.left, tree.right
        if type(left) is Num:
            left, right = right, left
        if not (type(left) is Name and type(right) is Num):
            return None
        key = (left.name, left.primed, right.value)
        cube = self._cubes.get(key)
        if cube is not None:
            return cube
        variable = self._variables[left.name]
        if variable.is_bool:
            return None
        offset = right.value - variable.lo
        names = self.bits[left.name]
        if 0 <= offset < 2 ** len(names):
            cube = self.conjoin(
                self.bit(name, left.primed) if (offset >> i) & 1
                else ~self.bit(name, left.primed)
                for i, name in enumerate(names)
            )
        else:
            cube = self.bdd.false
        self._cubes[key] = cube
        return cube

    def term(self, tree: Node) -> SymInt:
        """The bit vector of a (type-checked) integer term."""
        if isinstance(tree, Num):
            return self.constant(tree.value)
        if isinstance(tree, Name):
            variable = self._variables[tree.name]
            unsigned = [self.bit(b, tree.primed) for b in self.bits[tree.name]]
            offset = SymInt(unsigned + [self.bdd.false], 0, variable.hi - variable.lo)
            return self.add(offset, self.constant(variable.lo))
        if isinstance(tree, Unary):
            return self.negate(self.term(tree.arg))
        assert isinstance(tree, Binary)
        left, right = self.term(tree.left), self.term(tree.right)
        if tree.op == "+":
            return self.add(left, right)
        return self.add(left, self.negate(right))

    def constant(self, value: int) -> SymInt:
        width = width_for(value, value)
        bits = [self.bdd.true if (value >> i) & 1 else self.bdd.false for i in range(width)]
        return SymInt(bits, value, value)

    @staticmethod
    def extend(term: SymInt, width: int) -> list:
        """Sign-extend a term's bits to ``width``."""
        return term.bits + [term.bits[-1]] * (width - len(term.bits))

    def add(self, a: SymInt, b: SymInt) -> SymInt:
        """Ripple-carry sum, exact: the width holds the whole sum range."""
        lo, hi = a.lo + b.lo, a.hi + b.hi
        width = max(width_for(lo, hi), len(a.bits), len(b.bits))
        carry = self.bdd.false
        bits = []
        for x, y in zip(self.extend(a, width), self.extend(b, width)):
            half = self.bdd.apply("xor", x, y)
            bits.append(self.bdd.apply("xor", half, carry))
            carry = (x & y) | (carry & half)
        return SymInt(bits[: width_for(lo, hi)], lo, hi)

    def negate(self, a: SymInt) -> SymInt:
        """Two's-complement negation, widened so that -lo fits."""
        width = max(width_for(-a.hi, -a.lo), len(a.bits))
        # ~a is -a - 1, in the same width as a.
        inverted = SymInt([~bit for bit in self.extend(a, width)], -a.hi - 1, -a.lo - 1)
        return self.add(inverted, self.constant(1))

    def compare(self, op: str, a: SymInt, b: SymInt):
        """The comparison ``a op b``, read off the bits of ``a - b``."""
        difference = self.add(a, self.negate(b))
        zero = self.conjoin(~bit for bit in difference.bits)
        negative = difference.bits[-1]
        return {
            "=": zero,
            "!=": ~zero,
            "<": negative,
            "<=": negative | zero,
            ">": ~(negative | zero),
            ">=": ~negative,
        }[op]

    # -- the game's operators ----------------------------------------------

    def prime(self, u):
        """``u`` read on the next state (current bits renamed to next bits)."""
        return self.bdd.let(self.to_next, u)

    def cpre_transition(self, p):
        """cpreT(P) = { s | ∀x'. ρe(s, x') → ∃y'. ρs(s, x', y') ∧ P(s, x', y') }."""
        exists_y = self.manager.and_exists(self.sys_trans, p, self.sys_next)
        return self.manager.or_forall(self.env_blocked, exists_y, self.env_next)

    def cpre(self, z):
        """cpre(Z) = cpreT(Z'): the system can force the next state into Z."""
        return self.cpre_transition(self.prime(z))

    def initially_winning(self, winning, init: str) -> bool:
        """DESIGN section 1's realizability test of the initial condition.

        ``forall-exists``: ∀x. θe(x) → ∃y. θs(x, y) ∧ (x, y) ∈ W.
        ``all``: every state with θe ∧ θs is in W.
        """
        if init == "all":
            return (self.env_init & self.sys_init & ~winning) == self.bdd.false
        exists_y = self.manager.and_exists(self.sys_init, winning, self.sys_bits)
        return self.manager.or_forall(~self.env_init, exists_y, self.env_bits) == self.bdd.true

    def uses_next(self, u) -> bool:
        """Whether a BDD reads any next-state bit (a transition formula)."""
        return any(name.endswith("'") for name in self.bdd.support(u))


def encode_spec(spec: Spec, *, bdd: str | None = None, reorder: str = "auto",
                max_memory: int | None = None) -> SymbolicGame:
    """Encode a spec as a symbolic game on a fresh manager."""
    return SymbolicGame(spec, make_manager(bdd, max_memory, reorder))
