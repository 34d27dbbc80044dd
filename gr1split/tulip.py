"""TuLiP adapter: gr1split as a solver for ``tulip.spec.GRSpec`` (``gr1split[tulip]``).

:func:`is_realizable` and :func:`synthesize` take what ``tulip.synth.is_realizable``
and ``tulip.synth.synthesize`` take and return what they return: a ``bool``,
and a ``tulip.transys.MealyMachine`` built by TuLiP's own
``synth.strategy2mealy`` (or None when unrealizable)::

    from gr1split import tulip as gr1split_tulip
    ctrl = gr1split_tulip.synthesize(spec)      # instead of synth.synthesize(spec)

The settings are those gr1c and slugs support through TuLiP: ``moore=False``
(Mealy: the system sees the next input), ``plus_one=False`` (the spec reads
assumptions -> guarantees), and ``qinit`` ``\\A \\E`` (gr1split's
``--init forall-exists``: for every initial input satisfying env_init some
initial output satisfying sys_init wins) or ``\\A \\A`` (``--init all``: every
state satisfying env_init, which may read both sides, wins; sys_init must be
empty, as TuLiP says). Any other setting is a ``ValueError`` naming it.

Variables: ``'boolean'``, integer ranges ``(lo, hi)``, and string enumerations
``['a', 'b', ...]``, which TuLiP itself numbers 0, 1, ... (``GRSpec.str_to_int``)
and ``strategy2mealy`` maps back to the strings. Formulas are read from
TuLiP's own parse trees: ``X`` and ``'`` become next values; a formula
gr1split cannot say (``*``, a temporal operator inside a formula) is a
``ValueError`` naming it.
"""

from __future__ import annotations

from gr1split.errors import Location, SpecError
from gr1split.lang.formula import Binary, Const, Formula, Name, Node, Num, Unary
from gr1split.lang.spec import SECTIONS, Spec, Variable, build_spec, make_variable

QINIT = {r"\A \E": "forall-exists", r"\A \A": "all"}
_LOGIC = {"&": "&", "&&": "&", "|": "|", "||": "|", "^": "^", "->": "->", "<->": "<->"}
_COMPARE = {"=": "=", "==": "=", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}
_ARITHMETIC = ("+", "-")


def is_realizable(spec, **options) -> bool:
    """Whether the GRSpec ``spec`` is realizable (``tulip.synth.is_realizable``).

    Keyword options are those of :func:`gr1split.check` (``method``, ``jobs``, ...).
    """
    import gr1split

    init = init_mode(spec)
    return gr1split.check(to_spec(spec), init=init, **options).realizable


def synthesize(spec, rm_deadends: bool = True, **options):
    """A ``MealyMachine`` realizing ``spec``, or None (``tulip.synth.synthesize``).

    gr1split's strategy is handed to TuLiP in gr1c's JSON automaton, read by
    ``tulip.interfaces.gr1c.load_aut_json`` and made a machine by
    ``tulip.synth.strategy2mealy``, exactly as TuLiP does for gr1c; with
    ``rm_deadends`` (TuLiP's default) its dead ends are removed.
    """
    import gr1split
    from gr1split.output.peer_formats import to_gr1c_json

    init = init_mode(spec)
    result = gr1split.synthesize(to_spec(spec), init=init, **options)
    if result.automaton is None:
        return None
    if not result.automaton.states:
        return _machine_without_nodes(spec)
    from tulip import synth
    from tulip.interfaces import gr1c

    machine = synth.strategy2mealy(gr1c.load_aut_json(to_gr1c_json(result.automaton)), spec)
    if rm_deadends:
        machine.remove_deadends()
    return machine


def init_mode(spec) -> str:
    """gr1split's init mode for the spec's settings; a ValueError for any other."""
    if spec.moore:
        raise ValueError(
            "moore=True is not supported: gr1split, like gr1c and slugs, synthesizes "
            "Mealy strategies (the system reads the next input); set spec.moore = False"
        )
    if spec.plus_one:
        raise ValueError(
            "plus_one=True is not supported: gr1split, like gr1c and slugs, reads a spec "
            "as assumptions -> guarantees; set spec.plus_one = False"
        )
    if spec.qinit not in QINIT:
        raise ValueError(
            f"qinit = {spec.qinit!r} is not supported: gr1split, like gr1c and slugs, "
            r"decides '\A \E' (--init forall-exists) and '\A \A' (--init all)"
        )
    if spec.qinit == r"\A \A" and any(f.strip() not in ("", "TRUE", "True") for f in spec.sys_init):
        raise ValueError(
            r"qinit = '\A \A' reads env_init only (over both sides' variables), and "
            "sys_init must be empty, as in TuLiP: move the sys_init formulas to env_init"
        )
    return QINIT[spec.qinit]


def to_spec(grspec) -> Spec:
    """The gr1split spec of a GRSpec: its variables in order, its formulas read
    from TuLiP's parse trees (string values numbered as TuLiP numbers them)."""
    spec = grspec.copy()
    spec.str_to_int()
    variables: list[Variable] = []
    declared: dict[str, Variable] = {}
    for owner, table in (("env", spec.env_vars), ("sys", spec.sys_vars)):
        for name, domain in table.items():
            where = Location(f"<GRSpec {owner}_vars>", 1, 1)
            lo, hi = _bounds(name, domain)
            try:
                variable = make_variable(name, owner, lo, hi, where, declared)
            except SpecError as exc:
                raise ValueError(str(exc)) from None
            declared[name] = variable
            variables.append(variable)
    sections = {}
    for section in SECTIONS:
        target = "sys_init" if section == "env_init" and spec.qinit == r"\A \A" else section
        for index, text in enumerate(getattr(spec, section)):
            where = Location(f"<GRSpec {section}[{index}]>", 1, 1)
            tree = _Reader(text, where).read(spec.ast(spec._bool_int[text]), primed=False)
            sections.setdefault(target, []).append(Formula(text, where, tree))
    try:
        return build_spec("<GRSpec>", variables, sections, [])
    except SpecError as exc:
        raise ValueError(str(exc)) from None


def _bounds(name: str, domain) -> tuple[int | None, int | None]:
    if domain in ("boolean", "bool"):
        return None, None
    if isinstance(domain, tuple) and len(domain) == 2:
        return int(domain[0]), int(domain[1])
    if isinstance(domain, list) and domain:
        return 0, len(domain) - 1
    raise ValueError(f"variable {name!r}: unknown domain {domain!r}")


class _Reader:
    """A TuLiP parse tree (``tulip.spec.ast`` nodes) as a gr1split formula tree."""

    def __init__(self, text: str, where: Location):
        self.text, self.where = text, where

    def fail(self, what: str) -> ValueError:
        return ValueError(f"{self.where}: formula {self.text!r}: {what}")

    def read(self, node, primed: bool) -> Node:
        kind, where = node.type, self.where
        if kind == "var":
            return Name(node.value, primed, where)
        if kind == "num":
            return Num(int(node.value), where)
        if kind == "bool":
            return Const(str(node.value).lower() == "true", where)
        operator, operands = node.operator, node.operands
        if operator == "X":
            if primed:
                raise self.fail("a variable can be primed only once")
            return self.read(operands[0], primed=True)
        if operator in ("!", "-") and len(operands) == 1:
            return Unary(operator, self.read(operands[0], primed), where)
        if len(operands) == 2:
            op = _LOGIC.get(operator) or _COMPARE.get(operator)
            if op is None and operator in _ARITHMETIC:
                op = operator
            if op is not None:
                left, right = (self.read(o, primed) for o in operands)
                return Binary(op, left, right, where)
        if operator in ("G", "F", "U", "W", "R", "[]", "<>"):
            raise self.fail(f"temporal operator {operator!r} inside a formula: the "
                            "section says what is temporal")
        raise self.fail(f"gr1split cannot read the operator {operator!r}")


def _machine_without_nodes(spec):
    """The machine of a spec realizable only because no initial state exists.

    TuLiP's ``strategy2mealy`` refuses an empty strategy; this machine has
    only the initial state ``Sinit``, and no reaction.
    """
    from tulip import transys

    machine = transys.MealyMachine()
    machine.add_inputs(transys.machines.create_machine_ports(spec.env_vars))
    machine.add_outputs(transys.machines.create_machine_ports(spec.sys_vars))
    machine.states.add("Sinit")
    machine.states.initial.add("Sinit")
    return machine
