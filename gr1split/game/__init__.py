"""The game: BDD backend, symbolic encoding, fixpoints, decomposition, strategies.

Owns the symbolic side of DESIGN sections 1 to 4 and 7: the BDD manager
(``bdd``) and the plain data that carries BDDs between processes (``bddio``),
the encoding of a spec as a symbolic game (``encode``), the general GR(1)
fixpoint and the attractors (``fixpoints``), the singleton decomposition and
its games (``decompose``), and the ring strategies (``strategy``). It may
import :mod:`gr1split.lang` and the base modules, never running or output.
"""
