"""A parsed spec as an :class:`tests.explicit.ExplicitGame`, for the brute-force oracle.

The only gr1split code the translation uses is the reader (the spec it is
given) and :func:`gr1split.lang.formula.evaluate` on the parsed formula
trees, as the strategy checker does; the domains come from the declarations.
Nothing of the encoder or the solvers is involved, so the oracle's verdict
is independent of them.
"""

from __future__ import annotations

from gr1split.lang.formula import evaluate
from gr1split.lang.spec import Spec, Variable
from tests.explicit import Domain, ExplicitGame


def domains(variables: dict[str, Variable]) -> dict[str, Domain]:
    """name -> None (Boolean) or (lo, hi)."""
    return {name: None if v.is_bool else (v.lo, v.hi) for name, v in variables.items()}


def explicit_game(spec: Spec) -> ExplicitGame:
    """The spec's game with its formulas evaluated on explicit states."""

    def all_of(formulas):
        trees = [f.tree for f in formulas]
        return lambda cur, nxt=None: all(evaluate(t, cur, nxt) for t in trees)

    def each(formulas):
        return [(lambda t: lambda cur, nxt: bool(evaluate(t, cur, nxt)))(f.tree)
                for f in formulas]

    return ExplicitGame(
        env_vars=domains(spec.env_vars),
        sys_vars=domains(spec.sys_vars),
        env_init=all_of(spec.env_init),
        sys_init=all_of(spec.sys_init),
        env_safety=all_of(spec.env_safety),
        sys_safety=all_of(spec.sys_safety),
        env_prog=each(spec.env_prog),
        sys_prog=each(spec.sys_prog),
    )
