"""Random small GR(1) specs for hypothesis, each with its explicit game.

``specs(...)`` draws a :class:`RandomSpec`: a spec as a dict in gr1split's
YAML schema (DESIGN section 6) *and* the matching
:class:`tests.explicit.ExplicitGame`. Both come from one formula tree per
formula (the tiny AST below): the tree is rendered to fully parenthesised
text for the spec, and compiled to a Python evaluator for the game. Nothing
here imports gr1split.

Where variables and primes may appear follows DESIGN sections 1 and 7:

| section    | current vars | primed vars                          |
|------------|--------------|--------------------------------------|
| env_init   | env          | none                                 |
| sys_init   | env, sys     | none                                 |
| env_safety | env, sys     | env                                  |
| sys_safety | env, sys     | env, sys                             |
| env_prog   | env, sys     | env, sys only if transition_goals    |
| sys_prog   | env, sys     | env, sys only if transition_goals    |

Integer arithmetic is exact (Python ints); comparisons that can never hold
(``n + 3 = 1``) are generated on purpose. Literals in the text are never
negative (the syntax has no unary minus): a negative value k is written
``(0 - |k|)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import yaml
from hypothesis import strategies as st

from tests.explicit import Domain, ExplicitGame

# ------------------------------------------------------------------ AST


@dataclass(frozen=True)
class Const:
    value: bool


@dataclass(frozen=True)
class BoolVar:
    name: str
    primed: bool = False


@dataclass(frozen=True)
class Not:
    arg: Formula


BOOL_OPS = ("&", "|", "^", "->", "<->")


@dataclass(frozen=True)
class BinOp:
    op: str  # one of BOOL_OPS
    left: Formula
    right: Formula


@dataclass(frozen=True)
class IntVar:
    name: str
    primed: bool = False


@dataclass(frozen=True)
class IntLit:
    value: int


ARITH_OPS = ("+", "-")


@dataclass(frozen=True)
class Arith:
    op: str  # one of ARITH_OPS
    left: Term
    right: Term


CMP_OPS = ("=", "!=", "<", "<=", ">", ">=")


@dataclass(frozen=True)
class Compare:
    op: str  # one of CMP_OPS
    left: Term
    right: Term


Term = IntVar | IntLit | Arith
Formula = Const | BoolVar | Not | BinOp | Compare


# ------------------------------------------------------------ rendering


def to_text(node: Formula | Term) -> str:
    """DESIGN section 6 syntax; every binary operator in parentheses."""
    match node:
        case Const(value):
            return "TRUE" if value else "FALSE"
        case BoolVar(name, primed) | IntVar(name, primed):
            return name + ("'" if primed else "")
        case IntLit(value):
            return str(value) if value >= 0 else f"(0 - {-value})"
        case Not(arg):  # the argument is an atom or already parenthesised
            return "!" + to_text(arg)
        case BinOp(op, left, right) | Arith(op, left, right) | Compare(op, left, right):
            return f"({to_text(left)} {op} {to_text(right)})"
    raise TypeError(node)


_PY_BOOL = {"&": "and", "|": "or", "^": "!=", "<->": "=="}
_PY_CMP = {"=": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}


def to_python(node: Formula | Term) -> str:
    """A Python expression over ``c`` (current values) and ``n`` (next values)."""
    match node:
        case Const(value):
            return repr(bool(value))
        case BoolVar(name, primed) | IntVar(name, primed):
            return f"{'n' if primed else 'c'}[{name!r}]"
        case IntLit(value):
            return f"({value})"
        case Not(arg):
            return f"(not {to_python(arg)})"
        case BinOp("->", left, right):
            return f"((not {to_python(left)}) or {to_python(right)})"
        case BinOp(op, left, right):
            return f"({to_python(left)} {_PY_BOOL[op]} {to_python(right)})"
        case Arith(op, left, right):
            return f"({to_python(left)} {op} {to_python(right)})"
        case Compare(op, left, right):
            return f"({to_python(left)} {_PY_CMP[op]} {to_python(right)})"
    raise TypeError(node)


def evaluator(node: Formula) -> Callable[[dict, dict], bool]:
    """The formula as a Python function ``(cur, nxt) -> bool``."""
    return eval(f"lambda c, n: bool({to_python(node)})")  # noqa: S307 (our own AST)


def state_evaluator(node: Formula) -> Callable[[dict], bool]:
    """An unprimed formula as a Python function ``(cur) -> bool``."""
    if any(primed for _, primed in variables(node)):
        raise ValueError(f"primed variable in a state formula: {to_text(node)}")
    return eval(f"lambda c: bool({to_python(node)})")  # noqa: S307


def variables(node: Formula | Term) -> set[tuple[str, bool]]:
    """The (name, primed) pairs a formula reads."""
    match node:
        case BoolVar(name, primed) | IntVar(name, primed):
            return {(name, primed)}
        case Const() | IntLit():
            return set()
        case Not(arg):
            return variables(arg)
        case BinOp(_, left, right) | Arith(_, left, right) | Compare(_, left, right):
            return variables(left) | variables(right)
    raise TypeError(node)


def conjunction(parts: list[Formula]) -> Formula:
    """Left-nested ``&`` of the parts (TRUE when there are none)."""
    if not parts:
        return Const(True)
    result = parts[0]
    for part in parts[1:]:
        result = BinOp("&", result, part)
    return result


# ------------------------------------------------------ the spec object

SECTIONS = ("env_init", "sys_init", "env_safety", "sys_safety", "env_prog", "sys_prog")


@dataclass
class RandomSpec:
    """One random spec in both forms.

    - ``spec``: the YAML-schema dict (``env_vars``/``sys_vars`` map a name to
      ``"bool"`` or ``"lo..hi"``; the six formula sections are lists of
      strings, possibly empty);
    - ``game``: the matching ExplicitGame;
    - ``trees``: section name -> the list of formula trees behind ``spec``;
    - ``goal_states``: with ``singleton_goals``, the state tuple (in
      ``tests.explicit.state_names`` order) that each sys_prog formula fixes,
      one per formula (repeats possible); else None.
    """

    spec: dict
    game: ExplicitGame
    trees: dict[str, list[Formula]]
    goal_states: list[tuple] | None = None

    def yaml(self) -> str:
        return to_yaml(self.spec)

    def structured_slugs(self) -> str:
        return to_structured_slugs(self.spec)

    def __repr__(self) -> str:  # what hypothesis prints for a failing example
        goals = f"goal_states: {self.goal_states}\n" if self.goal_states else ""
        return f"RandomSpec(\n{self.yaml()}{goals})"


def domain_text(dom: Domain) -> str:
    return "bool" if dom is None else f"{dom[0]}..{dom[1]}"


def parse_domain_text(text: str) -> Domain:
    if text == "bool":
        return None
    lo, hi = text.split("..")
    return int(lo), int(hi)


def build(
    env_vars: dict[str, Domain],
    sys_vars: dict[str, Domain],
    trees: dict[str, list[Formula]],
    goal_states: list[tuple] | None = None,
) -> RandomSpec:
    """Render formula trees to the spec dict and to the explicit game."""
    for name in SECTIONS:
        trees.setdefault(name, [])
    spec = {
        "env_vars": {v: domain_text(d) for v, d in env_vars.items()},
        "sys_vars": {v: domain_text(d) for v, d in sys_vars.items()},
    }
    for name in SECTIONS:
        spec[name] = [to_text(t) for t in trees[name]]

    def all_of(nodes, compile_one):
        fs = [compile_one(t) for t in nodes]
        if not fs:
            return None
        if len(fs) == 1:
            return fs[0]
        return lambda *args: all(f(*args) for f in fs)

    game = ExplicitGame(env_vars=dict(env_vars), sys_vars=dict(sys_vars))
    game.env_init = all_of(trees["env_init"], state_evaluator) or game.env_init
    game.sys_init = all_of(trees["sys_init"], state_evaluator) or game.sys_init
    game.env_safety = all_of(trees["env_safety"], evaluator) or game.env_safety
    game.sys_safety = all_of(trees["sys_safety"], evaluator) or game.sys_safety
    game.env_prog = [evaluator(t) for t in trees["env_prog"]]
    game.sys_prog = [evaluator(t) for t in trees["sys_prog"]]
    return RandomSpec(spec=spec, game=game, trees=trees, goal_states=goal_states)


# ------------------------------------------------------------- writers


class _Quoted(str):
    """A string to write double-quoted (formulas, ranges)."""


class _QuotingDumper(yaml.SafeDumper):
    """Safe dumper that double-quotes :class:`_Quoted` strings, so that no
    formula is read as a YAML tag (``!x``), alias, boolean or number."""


_QuotingDumper.add_representer(
    _Quoted,
    lambda dumper, value: dumper.represent_scalar(
        "tag:yaml.org,2002:str", str(value), style='"'
    ),
)


def to_yaml(spec: dict) -> str:
    """The spec dict as gr1split YAML: keys and ``bool`` plain, every formula
    and range double-quoted."""

    def quoted(value):
        if isinstance(value, str):
            return value if value == "bool" else _Quoted(value)
        if isinstance(value, list):
            return [quoted(v) for v in value]
        if isinstance(value, dict):
            return {k: quoted(v) for k, v in value.items()}
        return value

    return yaml.dump(
        quoted(spec), Dumper=_QuotingDumper, sort_keys=False,
        default_flow_style=False, allow_unicode=True, width=1 << 16,  # no folding
    )


_SLUGS_SECTIONS = (
    ("ENV_INIT", "env_init"),
    ("SYS_INIT", "sys_init"),
    ("ENV_TRANS", "env_safety"),
    ("SYS_TRANS", "sys_safety"),
    ("ENV_LIVENESS", "env_prog"),
    ("SYS_LIVENESS", "sys_prog"),
)


def to_structured_slugs(spec: dict) -> str:
    """The spec dict as structured slugs (``name`` / ``name:lo...hi``)."""

    def var_line(name: str, dom) -> str:
        dom = _as_domain(dom)
        return name if dom is None else f"{name}:{dom[0]}...{dom[1]}"

    lines = ["[INPUT]"]
    lines += [var_line(v, d) for v, d in spec["env_vars"].items()]
    lines += ["", "[OUTPUT]"]
    lines += [var_line(v, d) for v, d in spec["sys_vars"].items()]
    for header, key in _SLUGS_SECTIONS:
        formulas = spec.get(key) or []
        if isinstance(formulas, str):
            formulas = [formulas]
        lines += ["", f"[{header}]", *formulas]
    return "\n".join(lines) + "\n"


def _as_domain(dom) -> Domain:
    if dom is None or dom == "bool":
        return None
    if isinstance(dom, str):
        return parse_domain_text(dom)
    lo, hi = dom
    return int(lo), int(hi)


# ------------------------------------------------------------ strategies


@dataclass
class Scope:
    """Which variables a formula may read (name -> domain)."""

    cur: dict[str, Domain]
    nxt: dict[str, Domain] = field(default_factory=dict)

    def atoms(self) -> list[tuple[str, Domain, bool]]:
        """(name, domain, primed), the primed ones first (a safety formula
        that reads no primed variable is a deadlock maker)."""
        return [(v, d, True) for v, d in self.nxt.items()] + [
            (v, d, False) for v, d in self.cur.items()
        ]


# domains to draw, weighted by repetition: mostly Booleans and small ranges
_DOMAINS: list[Domain] = [None, None, None, (0, 1), (0, 2), (0, 2), (1, 3), (0, 3)]
_NEGATIVE_DOMAINS: list[Domain] = [(-1, 1), (-2, 0)]


def _size(dom: Domain) -> int:
    return 2 if dom is None else dom[1] - dom[0] + 1


@st.composite
def _declarations(draw, prefix_bool, prefix_int, max_vars, budget, allow_negative):
    """1..max_vars variables whose state count stays within ``budget``."""
    choices = _DOMAINS + (_NEGATIVE_DOMAINS if allow_negative else [])
    count = draw(st.integers(1, max_vars))
    decls: dict[str, Domain] = {}
    for k in range(count):
        fitting = [d for d in choices if _size(d) <= budget]
        if not fitting:
            break
        dom = draw(st.sampled_from(fitting))
        budget //= _size(dom)
        decls[(prefix_bool if dom is None else prefix_int) + str(k)] = dom
    return decls


@st.composite
def _literal_value(draw, dom: Domain) -> int:
    """An integer near the domain, now and then outside it."""
    lo, hi = dom
    if draw(st.integers(0, 4)) == 0:
        return draw(st.integers(lo - 2, hi + 2))
    return draw(st.integers(lo, hi))


@st.composite
def _term(draw, scope: Scope, anchor: tuple[str, Domain, bool]) -> Term:
    """A term to compare with the int variable ``anchor``."""
    # the other side reads another variable, or the anchor with the other
    # prime, never the anchor itself: n < n - 2 and the like are mostly noise
    ints = [a for a in scope.atoms() if a[1] is not None and a[::2] != anchor[::2]]
    kind = draw(st.sampled_from(["lit", "lit", "var", "var+lit", "var-lit", "var+var"]))
    if kind == "lit" or not ints:
        return IntLit(draw(_literal_value(anchor[1])))
    name, dom, primed = draw(st.sampled_from(ints))
    other = IntVar(name, primed)
    if kind == "var":
        return other
    k = draw(st.integers(1, 2))
    if kind == "var+lit":
        return Arith("+", other, IntLit(k))
    if kind == "var-lit":
        return Arith("-", other, IntLit(k))
    name2, _, primed2 = draw(st.sampled_from(ints))
    return Arith(draw(st.sampled_from(ARITH_OPS)), other, IntVar(name2, primed2))


@st.composite
def literal(draw, scope: Scope) -> Formula:
    """A Boolean variable (maybe negated) or a comparison on an int variable."""
    name, dom, primed = draw(st.sampled_from(scope.atoms()))
    if dom is None:
        atom: Formula = BoolVar(name, primed)
        return Not(atom) if draw(st.booleans()) else atom
    left: Term = IntVar(name, primed)
    if draw(st.integers(0, 4)) == 0:  # a sum on the left, now and then
        shift = IntLit(draw(st.integers(1, 3)))
        left = Arith(draw(st.sampled_from(ARITH_OPS)), left, shift)
    op = draw(st.sampled_from(CMP_OPS))
    return Compare(op, left, draw(_term(scope, (name, dom, primed))))


@st.composite
def formula(draw, scope: Scope, depth: int = 2) -> Formula:
    """A random formula tree over ``scope`` of at most ``depth`` operators deep."""
    if depth <= 0:
        kind = draw(st.sampled_from(["lit"] * 9 + ["const"]))
    else:
        kind = draw(st.sampled_from(["lit"] * 3 + ["not"] + ["bin"] * 4 + ["const"]))
    if kind == "const":
        return Const(draw(st.booleans()))
    if kind == "lit":
        return draw(literal(scope))
    if kind == "not":
        return Not(draw(formula(scope, depth - 1)))
    op = draw(st.sampled_from(BOOL_OPS))
    return BinOp(op, draw(formula(scope, depth - 1)), draw(formula(scope, depth - 1)))


@st.composite
def clause(draw, scope: Scope, max_size: int = 3) -> Formula:
    """A disjunction of 1..max_size literals (mostly 2)."""
    size = min(max_size, draw(st.sampled_from([2, 2, 1, 3])))
    lits = [draw(literal(scope)) for _ in range(size)]
    result = lits[0]
    for lit in lits[1:]:
        result = BinOp("|", result, lit)
    return result


def _count(maximum: int) -> st.SearchStrategy[int]:
    """0..maximum, 0 less often than each other value.

    (hypothesis favours the first element of ``sampled_from``: every list of
    choices here starts with the one wanted most.)"""
    return st.sampled_from([k for k in range(1, maximum + 1) for _ in (0, 1)] + [0])


@st.composite
def _step(draw, own: dict[str, Domain]) -> Formula:
    """A move rule on one variable the side controls: an int moves by at
    most one, or only up; a Boolean, once set (or once clear), stays so."""
    name, dom = draw(st.sampled_from(list(own.items())))
    if dom is None:
        latch = BinOp("->", BoolVar(name), BoolVar(name, True))
        unlatch = BinOp("->", Not(BoolVar(name)), Not(BoolVar(name, True)))
        return draw(st.sampled_from([latch, unlatch]))
    now, nxt = IntVar(name), IntVar(name, True)
    by_one = BinOp(
        "&", Compare("<=", nxt, Arith("+", now, IntLit(1))),
        Compare("<=", now, Arith("+", nxt, IntLit(1))),
    )
    return draw(st.sampled_from([by_one, by_one, Compare(">=", nxt, now)]))


@st.composite
def _safety(draw, scope: Scope, now: Scope, own: dict[str, Domain],
            max_safety: int, depth: int):
    """0..max_safety safety formulas: mostly clauses, move rules on the
    side's own variables (``own``) or TRUE, sometimes a random tree, rarely
    FALSE, sometimes a deadlock maker ``(lit | FALSE)`` (no legal move where
    the current-state literal is false)."""
    kinds = (["clause"] * 6 + ["step"] * 6 + ["true"] * 2 + ["tree"] * 2
             + ["deadlock"] * 2 + ["false"])
    result = []
    for _ in range(draw(_count(max_safety))):
        kind = draw(st.sampled_from(kinds))
        if kind == "true":
            result.append(Const(True))
        elif kind == "false":
            result.append(Const(False))
        elif kind == "clause":
            result.append(draw(clause(scope)))
        elif kind == "step":
            result.append(draw(_step(own)))
        elif kind == "tree":
            result.append(draw(formula(scope, depth)))
        else:
            result.append(BinOp("|", draw(literal(now)), Const(False)))
    return result


@st.composite
def _init(draw, scope: Scope):
    """0..1 init formulas: TRUE, a literal, a conjunction, a tree, or FALSE."""
    kinds = ["none"] * 3 + ["true", "lit", "lit", "and", "tree", "false"]
    kind = draw(st.sampled_from(kinds))
    if kind == "none":
        return []
    if kind == "true":
        return [Const(True)]
    if kind == "false":
        return [Const(False)]
    if kind == "lit":
        return [draw(literal(scope))]
    if kind == "and":
        return [conjunction(draw(st.lists(literal(scope), min_size=2, max_size=3)))]
    return [draw(formula(scope, 1))]


def _change(name: str, dom: Domain, change: bool) -> Formula:
    """``name' != name`` (``change``) or ``name' = name``."""
    if dom is None:
        return BinOp("^" if change else "<->", BoolVar(name, True), BoolVar(name))
    return Compare("!=" if change else "=", IntVar(name, True), IntVar(name))


@st.composite
def _prog(draw, env: Scope, sys: Scope, max_prog: int, depth: int, transition: bool,
          assumption: bool):
    """0..max_prog liveness formulas: literals (for an ``assumption`` mostly
    on env vars, which the system cannot block), conjunctions (for a
    guarantee often of an env and a sys literal), clauses, trees; with
    ``transition`` (then ``env`` and ``sys`` have primed variables too) also
    ``v' != v`` / ``v' = v``, alone or with a literal."""
    both = Scope(cur={**env.cur, **sys.cur}, nxt={**env.nxt, **sys.nxt})
    if assumption:
        kinds = ["env-lit"] * 4 + ["lit"] * 2 + ["env&sys", "and", "tree", "clause"]
    else:
        kinds = ["env&sys"] * 3 + ["lit"] * 3 + ["and"] * 2 + ["tree", "clause"]
    if transition:  # first: a formula that mixes x and x' is a real transition goal
        kinds = ["change"] * 4 + kinds
    result = []
    for _ in range(draw(_count(max_prog))):
        kind = draw(st.sampled_from(kinds))
        if kind == "lit":
            result.append(draw(literal(both)))
        elif kind == "env-lit":
            result.append(draw(literal(env)))
        elif kind == "and":
            lits = draw(st.lists(literal(both), min_size=2, max_size=3))
            result.append(conjunction(lits))
        elif kind == "env&sys":
            result.append(BinOp("&", draw(literal(env)), draw(literal(sys))))
        elif kind == "clause":
            result.append(draw(clause(both, 2)))
        elif kind == "change":
            name, dom = draw(st.sampled_from(list(both.cur.items())))
            change = _change(name, dom, draw(st.booleans()))
            if draw(st.booleans()):
                change = BinOp("&", change, draw(literal(both)))
            result.append(change)
        else:
            result.append(draw(formula(both, depth)))
    return result


def _fix_value(name: str, dom: Domain, value) -> Formula:
    if dom is None:
        return BoolVar(name) if value else Not(BoolVar(name))
    return Compare("=", IntVar(name), IntLit(value))


@st.composite
def _singleton_goals(draw, env_vars, sys_vars, max_goals: int):
    """1..max_goals sys_prog formulas, each fixing every variable (a single
    state), in a random variable order; a goal state may repeat."""
    decls = {**env_vars, **sys_vars}
    names = list(decls)
    goal_states: list[tuple] = []
    trees = []
    for _ in range(draw(st.integers(1, max_goals))):
        if goal_states and draw(st.integers(0, 3)) == 0:
            state = draw(st.sampled_from(goal_states))
        else:
            state = tuple(
                draw(st.booleans()) if d is None else draw(st.integers(d[0], d[1]))
                for d in decls.values()
            )
        order = draw(st.permutations(range(len(names))))
        fixes = [_fix_value(names[k], decls[names[k]], state[k]) for k in order]
        trees.append(conjunction(fixes))
        goal_states.append(state)
    return trees, goal_states


def specs(
    *,
    max_env_vars: int = 2,
    max_sys_vars: int = 2,
    max_states: int = 64,
    allow_negative: bool = True,
    transition_goals: bool = False,
    singleton_goals: bool = False,
    max_env_prog: int = 2,
    max_sys_prog: int = 3,
    max_safety: int = 2,
    max_depth: int = 2,
) -> st.SearchStrategy[RandomSpec]:
    """Random small GR(1) specs as :class:`RandomSpec`.

    - 1..max_env_vars env and 1..max_sys_vars sys variables, Booleans and
      small ranges (with ``allow_negative``, now and then one like -1..1),
      at most ``max_states`` states in all;
    - inits: 0..1 formulas each; safety: 0..max_safety formulas each (clauses,
      TRUE, trees, rarely FALSE, deadlock makers);
    - env_prog: 0..max_env_prog, sys_prog: 0..max_sys_prog formulas; with
      ``transition_goals`` they may read primed variables;
    - with ``singleton_goals``, sys_prog is 1..max_sys_prog (at most 3)
      single-state conjunctions, maybe repeating a state, and env_prog state
      formulas (never primed), whatever ``transition_goals`` says.
    """

    @st.composite
    def strategy(draw) -> RandomSpec:
        env_vars = draw(
            _declarations("x", "n", max_env_vars, max_states // 2, allow_negative)
        )
        budget = max_states // max(1, _state_count(env_vars))
        sys_vars = draw(_declarations("y", "m", max_sys_vars, budget, allow_negative))
        both = {**env_vars, **sys_vars}
        env_now = Scope(cur=dict(env_vars))
        now = Scope(cur=both)
        env_step = Scope(cur=both, nxt=dict(env_vars))
        step = Scope(cur=both, nxt={**sys_vars, **env_vars})  # own vars first
        # the two halves of a liveness formula's scope
        primes = transition_goals and not singleton_goals
        env_half = Scope(cur=dict(env_vars), nxt=dict(env_vars) if primes else {})
        sys_half = Scope(cur=dict(sys_vars), nxt=dict(sys_vars) if primes else {})
        trees = {
            "env_init": draw(_init(env_now)),
            "sys_init": draw(_init(now)),
            "env_safety": draw(_safety(env_step, now, env_vars, max_safety, max_depth)),
            "sys_safety": draw(_safety(step, now, sys_vars, max_safety, max_depth)),
            "env_prog": draw(
                _prog(env_half, sys_half, max_env_prog, max_depth, primes,
                      assumption=True)
            ),
        }
        goal_states = None
        if singleton_goals:
            trees["sys_prog"], goal_states = draw(
                _singleton_goals(env_vars, sys_vars, max(1, min(3, max_sys_prog)))
            )
        else:
            trees["sys_prog"] = draw(
                _prog(env_half, sys_half, max_sys_prog, max_depth, primes,
                      assumption=False)
            )
        return build(env_vars, sys_vars, trees, goal_states)

    return strategy()


def _state_count(decls: dict[str, Domain]) -> int:
    count = 1
    for dom in decls.values():
        count *= _size(dom)
    return count
