"""Running games: the process pool, the Dask cluster, supervision and progress.

Owns how the decomposed games are played: the local fork pool with its
hand-over policy (``pool``), the Dask transport (``cluster``), the watchdog,
time limit and failure reports (``supervise``), what a pool worker does
around its tasks so that a pool's teardown cannot hang (``forked``) and the
live progress view (``progress``). It may import :mod:`gr1split.game`, :mod:`gr1split.lang` and
the base modules; never :mod:`gr1split.output`.
"""
