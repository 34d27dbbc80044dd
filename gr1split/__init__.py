"""gr1split: GR(1) synthesis that splits singleton-liveness games.

The library API, which the CLI itself uses::

    import gr1split
    spec = gr1split.load_spec("specs/grid_5x5_n2.yaml")
    result = gr1split.check(spec)          # method="auto", init="forall-exists"
    print(result.realizable, result.method)
"""

from gr1split.errors import RunError, SpecError
from gr1split.lang.loader import load_spec, parse_spec
from gr1split.solve import CheckResult, SynthResult, check, synthesize
from gr1split.version import __version__

__all__ = [
    "__version__",
    "CheckResult",
    "RunError",
    "SpecError",
    "SynthResult",
    "check",
    "load_spec",
    "parse_spec",
    "synthesize",
]
