"""The spec language: formulas, the spec model, the readers and the loader.

Owns everything between a file on disk and a checked :class:`~gr1split.lang.spec.Spec`:
the formula parser and evaluator (``formula``), the spec model with its scope
and type checks (``spec``), one reader per input format (``read_yaml``,
``read_slugs``) and the loader that picks a reader (``loader``). It imports
only :mod:`gr1split.errors` and :mod:`gr1split.version`; nothing here knows
about BDDs, games or output.
"""
