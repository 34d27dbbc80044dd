"""Solve a gr1split spec with omega's GR(1) solver (the benchmark's peer).

omega (PyPI ``omega``, the GR(1) back end that TuLiP users run) reads a
TLA+-like syntax and treats integer ranges only as hints for bit widths, so
this module translates a spec dict in gr1split's YAML schema (DESIGN.md
section 6) into an ``omega.symbolic.temporal.Automaton`` with the semantics
of DESIGN.md section 1:

- Mealy turns (``aut.moore = False``): the system sees ``x'`` before it
  picks ``y'``;
- plain stepwise implication (``aut.plus_one = False``): ``cpre(Z)`` is
  ``\\A x': EnvNext => \\E y': SysNext /\\ Z'``, as in slugs and gr1c;
- "for every initial input some initial output" (``aut.qinit = '\\A \\E'``);
- every integer range as an explicit constraint: ``x \\in lo..hi`` in the
  environment's init and ``x' \\in lo..hi`` in its action (an assumption),
  the same for system variables in the system's init and action (a
  guarantee);
- each assumption ``[]<> p`` as the persistence set ``~p`` in
  ``aut.win['<>[]']`` and each guarantee ``[]<> q`` as ``q`` in
  ``aut.win['[]<>']`` (TuLiP's convention); no assumption means one
  persistence set FALSE, no guarantee one goal TRUE.

The formula translator covers the operators that ``scripts/gridworld.py``
emits and a few more: ``TRUE FALSE ! ~ & && /\\ | || \\/ ^ -> <->``,
comparisons ``= != < <= > >=``, ``+`` and ``-`` between integer terms,
integer literals, variables and primed variables, and parentheses, with the
precedence of DESIGN.md section 6 (``->`` left-associative). Anything else
(unary minus, a name that is not declared, a prime in an init or
liveness formula, ...) raises ``TranslationError``: the benchmark must not
compare against a game that differs from ours.

Command line (what ``scripts/bench.py`` runs in a fresh process)::

    .venv/bin/python scripts/omega_game.py SPEC.yaml [--json]

prints ``realizable``/``unrealizable`` (or one JSON object with the verdict
and the seconds spent translating and solving) and exits 0 when realizable,
1 when not, 2 on a spec it cannot translate.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from typing import Any

# The spec dict and its formula keys, as the generator writes them (this
# script runs from scripts/, so its sibling module is importable).
from gridworld import FORMULA_KEYS, Spec


class TranslationError(ValueError):
    """A spec or formula that this translator does not cover."""


# ---------------------------------------------------------------- formulas

_TOKEN = re.compile(
    r"""\s*(?:
      (?P<num>\d+)
    | (?P<name>[A-Za-z_][A-Za-z0-9_.]*)
    | (?P<op><->|<-->|->|-->|/\\|\\/|&&|\|\||!=|<=|>=|[!~&|=<>+\-()'^])
    )""",
    re.VERBOSE,
)

_CANONICAL = {
    "<-->": "<->",
    "-->": "->",
    "/\\": "&",
    "&&": "&",
    "\\/": "|",
    "||": "|",
    "~": "!",
}


def _tokens(text: str) -> list[tuple[str, str, int]]:
    """(kind, value, column) triples; kind is num, name or op."""
    out = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None or match.end() == pos:
            raise TranslationError(
                f"cannot read {text[pos:].strip()!r} at column {pos + 1} of {text!r}"
            )
        kind = match.lastgroup
        value = match.group(kind)
        if kind == "op":
            value = _CANONICAL.get(value, value)
        out.append((kind, value, match.start(kind) + 1))
        pos = match.end()
    return out


class _Parser:
    """Recursive descent over DESIGN.md section 6; returns omega text.

    Every subformula comes back fully parenthesised, so omega's own
    precedence rules never matter. ``kind`` of a result is ``bool`` or
    ``int``, checked where an operator needs one or the other.
    """

    def __init__(self, text: str, names: dict[str, str], allow_prime: bool):
        self.text = text
        self.tokens = _tokens(text)
        self.pos = 0
        self.names = names  # variable -> "bool" | "int"
        self.allow_prime = allow_prime

    def error(self, message: str) -> TranslationError:
        if self.pos < len(self.tokens):
            where = f"column {self.tokens[self.pos][2]}"
        else:
            where = "the end"
        return TranslationError(f"{message} at {where} of {self.text!r}")

    def peek(self) -> str | None:
        if self.pos < len(self.tokens):
            kind, value, _ = self.tokens[self.pos]
            return value if kind == "op" else kind
        return None

    def take(self) -> tuple[str, str, int]:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def expect(self, op: str) -> None:
        if self.peek() != op:
            raise self.error(f"expected {op!r}")
        self.pos += 1

    def parse(self) -> str:
        if not self.tokens:
            raise TranslationError("empty formula")
        result = self.boolean(self.iff())
        if self.pos != len(self.tokens):
            raise self.error("unexpected token")
        return result

    def boolean(self, term: tuple[str, str]) -> str:
        kind, text = term
        if kind != "bool":
            raise self.error(f"an integer term {text} where a formula is needed")
        return text

    def integer(self, term: tuple[str, str]) -> str:
        kind, text = term
        if kind != "int":
            raise self.error(f"a formula {text} where an integer term is needed")
        return text

    def binary(self, op: str, sub, omega_op: str) -> tuple[str, str]:
        left = sub()
        while self.peek() == op:
            self.pos += 1
            right = sub()
            left = ("bool", f"({self.boolean(left)} {omega_op} {self.boolean(right)})")
        return left

    def iff(self):
        return self.binary("<->", self.implies, "<=>")

    def implies(self):
        # left-associative, as DESIGN.md section 6 says (slugs, gr1c)
        return self.binary("->", self.xor, "=>")

    def xor(self):
        left = self.disjunction()
        while self.peek() == "^":
            self.pos += 1
            right = self.disjunction()
            left = ("bool", f"(~ ({self.boolean(left)} <=> {self.boolean(right)}))")
        return left

    def disjunction(self):
        return self.binary("|", self.conjunction, "\\/")

    def conjunction(self):
        return self.binary("&", self.comparison, "/\\")

    def comparison(self):
        left = self.arithmetic()
        op = self.peek()
        if op in ("=", "!=", "<", "<=", ">", ">="):
            self.pos += 1
            right = self.arithmetic()
            if left[0] == "bool" and right[0] == "bool" and op in ("=", "!="):
                text = f"({left[1]} <=> {right[1]})"
                return ("bool", text if op == "=" else f"(~ {text})")
            omega_op = {"=": "=", "!=": "#"}.get(op, op)
            text = f"({self.integer(left)} {omega_op} {self.integer(right)})"
            if self.peek() in ("=", "!=", "<", "<=", ">", ">="):
                raise self.error("chained comparison")
            return ("bool", text)
        return left

    def arithmetic(self):
        left = self.unary()
        while self.peek() in ("+", "-"):
            op = self.take()[1]
            right = self.unary()
            left = ("int", f"({self.integer(left)} {op} {self.integer(right)})")
        return left

    def unary(self):
        if self.peek() == "!":
            self.pos += 1
            return ("bool", f"(~ {self.boolean(self.unary())})")
        if self.peek() == "-":
            raise self.error("unary minus is not covered by this translator")
        return self.atom()

    def atom(self):
        nxt = self.peek()
        if nxt is None:
            raise self.error("unexpected end")
        if nxt == "(":
            self.pos += 1
            inner = self.iff()
            self.expect(")")
            return inner
        kind, value, _ = self.take()
        if kind == "num":
            return ("int", value)
        if kind == "name":
            if value in ("TRUE", "FALSE"):
                return ("bool", value)
            if value not in self.names:
                self.pos -= 1
                raise self.error(f"unknown name {value!r}")
            name = value
            if self.peek() == "'":
                if not self.allow_prime(name):
                    raise self.error(f"a prime on {name!r} is not allowed here")
                self.pos += 1
                name += "'"
            return (self.names[value], name)
        self.pos -= 1
        raise self.error(f"unexpected {value!r}")


def translate(text: str, names: dict[str, str], allow_prime=lambda name: False) -> str:
    """One formula of ours as omega text; raise TranslationError if not covered.

    `names` maps each declared variable to ``"bool"`` or ``"int"``;
    `allow_prime(name)` says whether ``name'`` may appear.
    """
    return _Parser(text, names, allow_prime).parse()


# ---------------------------------------------------------------- the game


def _domain(name: str, value: Any) -> tuple[int, int] | str:
    if value == "bool":
        return "bool"
    if isinstance(value, str):
        match = re.fullmatch(r"\s*(-?\d+)\s*\.\.\s*(-?\d+)\s*", value)
        if match is None:
            raise TranslationError(f"variable {name}: cannot read domain {value!r}")
        low, high = int(match.group(1)), int(match.group(2))
    elif isinstance(value, (list, tuple)) and len(value) == 2:
        low, high = int(value[0]), int(value[1])
    else:
        raise TranslationError(f"variable {name}: cannot read domain {value!r}")
    if low > high:
        raise TranslationError(f"variable {name}: empty range {low}..{high}")
    return (low, high)


def _formulas(spec: Spec, key: str) -> list[str]:
    value = spec.get(key)
    if value is None:
        return []
    if isinstance(value, str):
        return [value]
    return [str(f) for f in value]


def omega_texts(spec: Spec) -> dict[str, Any]:
    """The translated game as text: domains, init, action, win lists.

    Keys: ``env_vars``, ``sys_vars`` (name -> domain), ``env_init``,
    ``sys_init``, ``env_action``, ``sys_action`` (one omega formula each,
    range constraints included), ``persistence`` (the ``<>[]`` list) and
    ``recurrence`` (the ``[]<>`` list).
    """
    unknown = set(spec) - {"env_vars", "sys_vars", *FORMULA_KEYS}
    if unknown:
        raise TranslationError(f"unknown keys {sorted(unknown)}")
    env = {n: _domain(n, d) for n, d in (spec.get("env_vars") or {}).items()}
    sys_ = {n: _domain(n, d) for n, d in (spec.get("sys_vars") or {}).items()}
    if set(env) & set(sys_):
        raise TranslationError(f"declared twice: {sorted(set(env) & set(sys_))}")
    kinds = {n: ("bool" if d == "bool" else "int") for n, d in {**env, **sys_}.items()}

    def conj(parts: list[str]) -> str:
        return " /\\ ".join(parts) if parts else "TRUE"

    def ranges(domains, primed: bool) -> list[str]:
        tick = "'" if primed else ""
        return [f"({n}{tick} \\in {d[0]}..{d[1]})" for n, d in domains.items() if d != "bool"]

    def tr(key: str, allow_prime, names=kinds) -> list[str]:
        out = []
        for formula in _formulas(spec, key):
            try:
                out.append(translate(formula, names, allow_prime))
            except TranslationError as error:
                raise TranslationError(f"{key}: {error}") from None
        return out

    no_prime = lambda name: False  # noqa: E731
    env_kinds = {n: k for n, k in kinds.items() if n in env}
    return {
        "env_vars": env,
        "sys_vars": sys_,
        "env_init": conj(ranges(env, False) + tr("env_init", no_prime, env_kinds)),
        "sys_init": conj(ranges(sys_, False) + tr("sys_init", no_prime)),
        "env_action": conj(ranges(env, True) + tr("env_safety", lambda name: name in env)),
        "sys_action": conj(ranges(sys_, True) + tr("sys_safety", lambda name: True)),
        "persistence": [f"(~ {p})" for p in tr("env_prog", no_prime)] or ["FALSE"],
        "recurrence": tr("sys_prog", no_prime) or ["TRUE"],
    }


def automaton(spec: Spec):
    """The spec as an ``omega.symbolic.temporal.Automaton`` (see the module doc)."""
    from omega.symbolic import temporal as trl

    texts = omega_texts(spec)
    aut = trl.Automaton()
    aut.declare_variables(**texts["env_vars"], **texts["sys_vars"])
    aut.varlist["env"] = list(texts["env_vars"])
    aut.varlist["sys"] = list(texts["sys_vars"])
    aut.init["env"] = texts["env_init"]
    aut.init["sys"] = texts["sys_init"]
    aut.action["env"] = texts["env_action"]
    aut.action["sys"] = texts["sys_action"]
    aut.win["<>[]"] = aut.bdds_from(*texts["persistence"])
    aut.win["[]<>"] = aut.bdds_from(*texts["recurrence"])
    aut.qinit = r"\A \E"
    aut.moore = False
    aut.plus_one = False
    return aut


def solve(spec: Spec) -> dict[str, Any]:
    """Translate, solve with ``omega.games.gr1``; verdict and timings."""
    import contextlib
    import io

    started = time.perf_counter()
    from omega.games import gr1

    imported = time.perf_counter()
    aut = automaton(spec)
    encoded = time.perf_counter()
    z, _, _ = gr1.solve_streett_game(aut)
    # is_realizable prints an explanation when the answer is no.
    with contextlib.redirect_stdout(io.StringIO()):
        realizable = bool(gr1.is_realizable(z, aut))
    solved = time.perf_counter()
    return {
        "realizable": realizable,
        "solver": "omega.games.gr1.solve_streett_game",
        "bdd": type(aut.bdd).__module__,
        "import_seconds": round(imported - started, 6),
        "encode_seconds": round(encoded - imported, 6),
        "solve_seconds": round(solved - encoded, 6),
    }


def load(path: Path) -> Spec:
    import yaml

    with open(path, encoding="utf-8") as handle:
        data = yaml.safe_load(handle)
    if not isinstance(data, dict):
        raise TranslationError(f"{path}: not a YAML mapping")
    return data


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Decide a gr1split YAML spec with omega's GR(1) solver."
    )
    parser.add_argument("spec", type=Path, help="a spec in gr1split's YAML schema")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--show", action="store_true", help="print the translated game and stop")
    args = parser.parse_args(argv)
    try:
        spec = load(args.spec)
        if args.show:
            print(json.dumps(omega_texts(spec), indent=2))
            return 0
        result = solve(spec)
    except TranslationError as error:
        print(f"omega_game: {error}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result))
    else:
        print("realizable" if result["realizable"] else "unrealizable")
    return 0 if result["realizable"] else 1


if __name__ == "__main__":
    sys.exit(main())
