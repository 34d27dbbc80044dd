"""Write a :class:`Spec` in another input format: YAML, structured slugs or gr1c.

The game is the same in every output: the same variables in the same order,
with the same domains, and every formula with the same meaning, fully
parenthesised (so no reader's precedence matters; gr1c's ``&`` and ``|``
share one level). What a target cannot say is expanded exactly:

- a bit of a slugsin integer (``x@1``) becomes the ranges of values whose
  stored offset ``x - lo`` has that bit set: ``(x >= 2 & x <= 3) | ...``;
- for gr1c, which compares a variable only with a number, any other
  comparison becomes the disjunction, over the values of the variables it
  reads, of those that make it hold; ``^`` becomes ``!(a <-> b)``; and a range
  ``lo..hi`` with ``0 < lo`` is declared ``[0,hi]`` with ``x >= lo`` added where
  DESIGN section 1 puts the domain (initial conditions, and the owner's
  transitions for ``x'``).

An expansion past :data:`MAX_TERMS` terms, or what gr1c cannot say at all (a
negative lower bound, a primed variable in a goal), is a :class:`SpecError`
naming the formula or the declaration (exit 2).
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

from gr1split.errors import SpecError, UsageError
from gr1split.lang.formula import (
    COMPARISONS,
    Binary,
    Bit,
    Const,
    Formula,
    Name,
    Node,
    Num,
    Unary,
    names,
)
from gr1split.lang.formula import evaluate as evaluate_tree
from gr1split.lang.read_slugs import SECTION_HEADERS
from gr1split.lang.spec import SECTIONS, Spec, Variable

TARGETS = ("yaml", "slugs", "gr1c")
EXTENSIONS = {"yaml": ".yaml", "slugs": ".structuredslugs", "gr1c": ".spc"}
# The most terms (values or assignments) one expanded atom may produce.
MAX_TERMS = 4096

_GR1C_SECTIONS = {
    "env_init": ("ENVINIT", ""),
    "env_safety": ("ENVTRANS", "[]"),
    "env_prog": ("ENVGOAL", "[]<>"),
    "sys_init": ("SYSINIT", ""),
    "sys_safety": ("SYSTRANS", "[]"),
    "sys_prog": ("SYSGOAL", "[]<>"),
}


def write_spec(spec: Spec, target: str) -> str:
    """The text of ``spec`` in ``target`` (one of :data:`TARGETS`)."""
    if target == "yaml":
        return _yaml(spec)
    if target == "slugs":
        return _slugs(spec)
    if target == "gr1c":
        return _gr1c(spec)
    raise ValueError(f"unknown target {target!r}; expected one of {TARGETS}")


def target_for(path: str | None) -> str:
    """The target named by an output file's extension (a UsageError when none does)."""
    suffix = Path(path).suffix.lower() if path and path != "-" else ""
    for target, extension in EXTENSIONS.items():
        if suffix == extension or (target == "yaml" and suffix == ".yml"):
            return target
    raise UsageError(
        "say which format to write with --to yaml|slugs|gr1c (or an -o file ending in "
        + ", ".join(EXTENSIONS.values()) + ")"
    )


def _header(spec: Spec) -> str:
    return f"# converted by gr1split from {spec.source}\n"


# ---- YAML and structured slugs: gr1split's formula language --------------------


def _yaml(spec: Spec) -> str:
    out = [_header(spec)]
    for key, variables in (("env_vars", spec.env_vars), ("sys_vars", spec.sys_vars)):
        out.append(f"{key}:" + ("\n" if variables else " {}\n"))
        for v in variables.values():
            domain = "bool" if v.is_bool else json.dumps(f"{v.lo}..{v.hi}")
            out.append(f"  {json.dumps(v.name)}: {domain}\n")
    printer = _Printer(spec, "gr1split")
    for section in SECTIONS:
        formulas = spec.section(section)
        out.append(f"{section}:" + ("\n" if formulas else " []\n"))
        for formula in formulas:
            out.append(f"  - {json.dumps(printer.text(formula), ensure_ascii=False)}\n")
    return "".join(out)


def _slugs(spec: Spec) -> str:
    out = [_header(spec)]
    for header, variables in (("[INPUT]", spec.env_vars), ("[OUTPUT]", spec.sys_vars)):
        out.append(f"{header}\n")
        for v in variables.values():
            out.append(f"{v.name}\n" if v.is_bool else f"{v.name}:{v.lo}...{v.hi}\n")
        out.append("\n")
    printer = _Printer(spec, "gr1split")
    for header, section in SECTION_HEADERS.items():
        if section in ("env", "sys"):
            continue
        out.append(f"{header}\n")
        for formula in spec.section(section):
            out.append(printer.text(formula) + "\n")
        out.append("\n")
    return "".join(out)


# ---- gr1c ------------------------------------------------------------------


def _gr1c(spec: Spec) -> str:
    out = [_header(spec)]
    floors: dict[str, list[str]] = {s: [] for s in SECTIONS}  # the x >= lo constraints
    for keyword, variables in (("ENV", spec.env_vars), ("SYS", spec.sys_vars)):
        declared = []
        for v in variables.values():
            declared.append(_gr1c_declaration(v, floors))
        out.append(f"{keyword}:{''.join(' ' + d for d in declared)};\n")
    out.append("\n")
    printer = _Printer(spec, "gr1c")
    for section, (keyword, wrapper) in _GR1C_SECTIONS.items():
        texts = []
        for formula in spec.section(section):
            if section.endswith("prog") and any(n.primed for n in names(formula.tree)):
                raise SpecError(
                    "gr1c cannot say this goal: it primes a variable (a slugs transition "
                    "goal), and gr1c's goals read the current state only",
                    formula.where,
                    formula.text,
                )
            texts.append(printer.text(formula))
        texts += floors[section]
        if not texts:
            out.append(f"{keyword}:;\n")
        elif wrapper:
            body = "\n  & ".join(f"{wrapper}{t}" for t in texts)
            out.append(f"{keyword}:\n    {body};\n")
        else:
            out.append(f"{keyword}: {' & '.join(texts)};\n")
    return "".join(out)


def _gr1c_declaration(v: Variable, floors: dict[str, list[str]]) -> str:
    if v.name in ("True", "False"):
        raise SpecError(f"gr1c cannot declare {v.name!r}: it is gr1c's constant", v.where)
    if v.is_bool:
        return v.name
    if v.lo < 0:
        raise SpecError(
            f"gr1c cannot declare {v.name!r} in {v.lo}..{v.hi}: gr1c's ranges are [0,n], "
            "and a negative value has no place in them",
            v.where,
        )
    if v.lo > 0:
        init = "env_init" if v.owner == "env" else "sys_init"
        step = "env_safety" if v.owner == "env" else "sys_safety"
        floors[init].append(f"({v.name} >= {v.lo})")
        floors[step].append(f"({v.name}' >= {v.lo})")
    return f"{v.name} [0,{v.hi}]"


# ---- printing trees --------------------------------------------------------


class _Printer:
    """Fully parenthesised text of formula trees in one dialect.

    ``gr1split``: the language of DESIGN section 6 (YAML, structured slugs).
    ``gr1c``: gr1c's, where a comparison is ``x op n`` only.
    """

    def __init__(self, spec: Spec, dialect: str):
        self.variables = spec.variables
        self.gr1c = dialect == "gr1c"
        self.formula: Formula | None = None

    def text(self, formula: Formula) -> str:
        self.formula = formula
        return self.node(formula.tree)

    def fail(self, message: str) -> SpecError:
        return SpecError(message, self.formula.where, self.formula.text)

    def node(self, tree: Node) -> str:
        if isinstance(tree, Const):
            if self.gr1c:
                return "True" if tree.value else "False"
            return "TRUE" if tree.value else "FALSE"
        if isinstance(tree, Name):
            return self.name(tree)
        if isinstance(tree, Bit):
            return self.bit(tree)
        if isinstance(tree, Unary):
            return f"!{self.node(tree.arg)}"
        if tree.op in COMPARISONS:
            return self.comparison(tree)
        if tree.op == "^" and self.gr1c:
            return f"!({self.node(tree.left)} <-> {self.node(tree.right)})"
        return f"({self.node(tree.left)} {tree.op} {self.node(tree.right)})"

    @staticmethod
    def name(tree: Name | Bit) -> str:
        return tree.name + ("'" if tree.primed else "")

    def term(self, tree: Node) -> str:
        """An integer term (gr1split dialect only); a negative literal as ``(0 - k)``."""
        if isinstance(tree, Num):
            return str(tree.value) if tree.value >= 0 else f"(0 - {-tree.value})"
        if isinstance(tree, Name):
            return self.name(tree)
        if isinstance(tree, Unary):
            return f"(0 - {self.term(tree.arg)})"
        return f"({self.term(tree.left)} {tree.op} {self.term(tree.right)})"

    def comparison(self, tree: Binary) -> str:
        if not self.gr1c:
            return f"({self.term(tree.left)} {tree.op} {self.term(tree.right)})"
        left, right = tree.left, tree.right
        if isinstance(left, Name) and isinstance(right, Num) and right.value >= 0:
            return f"({self.name(left)} {tree.op} {right.value})"
        if isinstance(left, Num) and isinstance(right, Name) and left.value >= 0:
            flipped = {"<": ">", ">": "<", "<=": ">=", ">=": "<="}.get(tree.op, tree.op)
            return f"({self.name(right)} {flipped} {left.value})"
        return self.expanded(tree, "gr1c compares a variable only with a number")

    def bit(self, tree: Bit) -> str:
        """The values of ``x`` whose offset ``x - lo`` has bit ``index`` set, as ranges."""
        variable = self.variables[tree.name]
        size = 1 << tree.index
        runs = []
        start = variable.lo + size  # the first offset with the bit set is 2**index
        while start <= variable.hi:
            runs.append((start, min(start + size - 1, variable.hi)))
            start += 2 * size
        if len(runs) > MAX_TERMS:
            raise self.fail(
                f"this formula reads bit {tree.index} of {tree.name!r}, which holds in "
                f"{len(runs)} separate ranges of values: more than {MAX_TERMS} to spell out"
            )
        return self.ranges(self.name(tree), runs)

    def ranges(self, name: str, runs: list[tuple[int, int]]) -> str:
        """``name`` in one of the ranges ``runs`` (FALSE when there is none)."""
        parts = []
        for a, b in runs:
            if a == b:
                parts.append(self.equals(name, a))
            else:
                parts.append(f"({self.at_least(name, a)} & {self.at_most(name, b)})")
        if not parts:
            return self.node(Const(False, self.formula.where))
        return parts[0] if len(parts) == 1 else "(" + " | ".join(parts) + ")"

    def equals(self, name: str, value: int) -> str:
        return f"({name} = {self.literal(value)})"

    def at_least(self, name: str, value: int) -> str:
        return f"({name} >= {self.literal(value)})"

    def at_most(self, name: str, value: int) -> str:
        return f"({name} <= {self.literal(value)})"

    def literal(self, value: int) -> str:
        return str(value) if value >= 0 else f"(0 - {-value})"

    def expanded(self, tree: Binary, why: str) -> str:
        """A comparison spelled out over the values of what it reads.

        One atom: the ranges of its values where the comparison holds. More:
        the disjunction of the assignments that make it hold.
        """
        atoms = sorted({(n.name, n.primed) for n in names(tree)})
        domains = [self.variables[name].values() for name, _ in atoms]
        count = 1
        for values in domains:
            count *= len(values)
        if count > MAX_TERMS:
            raise self.fail(
                f"{why}, and spelling out this comparison over the values it reads "
                f"takes {count} terms, more than {MAX_TERMS}"
            )
        spelled = [name + ("'" if primed else "") for name, primed in atoms]
        holding = []
        for values in itertools.product(*domains):
            current = {n: v for (n, p), v in zip(atoms, values) if not p}
            nxt = {n: v for (n, p), v in zip(atoms, values) if p}
            if evaluate_tree(tree, current, nxt):
                holding.append(values)
        if len(atoms) == 1:
            return self.ranges(spelled[0], _runs([v for (v,) in holding]))
        if not holding:
            return self.node(Const(False, self.formula.where))
        terms = [
            "(" + " & ".join(self.equals(s, v) for s, v in zip(spelled, values)) + ")"
            for values in holding
        ]
        return terms[0] if len(terms) == 1 else "(" + " | ".join(terms) + ")"


def _runs(values: list[int]) -> list[tuple[int, int]]:
    """Sorted integers grouped into maximal runs of consecutive values."""
    runs: list[tuple[int, int]] = []
    for v in values:
        if runs and runs[-1][1] == v - 1:
            runs[-1] = (runs[-1][0], v)
        else:
            runs.append((v, v))
    return runs

