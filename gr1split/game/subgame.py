"""The game of a spec with some guarantees dropped, built from the full spec's BDDs.

A core search (DESIGN section 9) checks many sub-specs of one spec: each keeps
every assumption and some of the guarantee formulas (the ``sys_init``,
``sys_safety`` and ``sys_prog`` entries), the others replaced by TRUE
(:meth:`gr1split.lang.spec.Spec.without`). Encoding each sub-spec from its
formulas would repeat the whole encoding every time; here the full spec is
encoded once, and a sub-game conjoins the kept formulas' BDDs
(``SymbolicGame.parts``, ``SymbolicGame.sys_prog``) with the domains, sharing
the manager, the variables and everything the environment owns.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from functools import reduce

from gr1split.game.encode import SymbolicGame
from gr1split.lang.spec import Element


def without_guarantees(game: SymbolicGame, dropped: set[Element]) -> SymbolicGame:
    """The game of ``game.spec.without(dropped)``, with no formula encoded again.

    θs is the conjunction of the kept ``sys_init`` formulas within the domains,
    ρs that of the kept ``sys_safety`` formulas with ``y'`` in range. A dropped
    liveness guarantee is ``[]<> TRUE``, which every play meets: it is left out
    of the liveness list (an empty list is one guarantee TRUE, DESIGN section
    1), of the sub-game's spec likewise, so that a spec whose kept goals are
    singletons still decomposes.
    """
    bdd = game.bdd
    spec = game.spec.without(dropped)
    sub = copy.copy(game)
    sub.parts = dict(game.parts)
    for name in ("sys_init", "sys_safety"):
        sub.parts[name] = [bdd.true if (name, i) in dropped else part
                           for i, part in enumerate(game.parts[name])]
    sub.sys_init = reduce(lambda a, b: a & b, sub.parts["sys_init"], game.sys_domain)
    sub.sys_trans = reduce(lambda a, b: a & b, sub.parts["sys_safety"], game.sys_next_domain)
    kept = [j for j in range(len(spec.sys_prog)) if ("sys_prog", j) not in dropped]
    sub.spec = replace(spec, sys_prog=[spec.sys_prog[j] for j in kept])
    sub.sys_prog = [game.sys_prog[j] for j in kept] or [bdd.true]
    return sub
