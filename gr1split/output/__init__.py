"""Output: the explicit automaton, its writers, and the independent verifier.

Owns what leaves the solver: the explicit strategy automaton enumerated from a
symbolic strategy (``automaton``), the JSON and DOT writers (``writers``), and
the verifier of DESIGN section 5, which shares no code with the fixpoints:
reading a strategy file (``strategy_file``), evaluating formulas on explicit
states (``predicates``), strongly connected parts and fair cycles (``graph``)
and the checks themselves (``verify``). The strategy never enumerated: as
BDD relations in dd's JSON format (``symbolic``), as an AIGER controller
(``circuit``, ``aiger_format``), and their symbolic check (``controller_file``
reads either form, ``symbolic_verify`` checks it; no code shared with the
fixpoints either). It may import :mod:`gr1split.game`,
:mod:`gr1split.lang` and the base modules; never :mod:`gr1split.run`.
"""
