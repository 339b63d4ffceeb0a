"""``python -m bench [--quick] [--json] [--out docs/performance.md]`` (``make bench``).

The thin entry point of the benchmarks, which live in the package so that an installed
mecanum runs them too (``mecanum bench``): :mod:`mecanum.benchmarks`. Its registry is
re-exported here for benchmark scripts kept in this directory.
"""

from mecanum.benchmarks import MODULES, REGISTRY, Result, Row, benchmark, best_time

__all__ = ["MODULES", "REGISTRY", "Result", "Row", "benchmark", "best_time"]
