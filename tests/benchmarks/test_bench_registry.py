"""Every benchmark of the package is run by ``mecanum bench``: a module that registers
benchmarks but is missing from :data:`mecanum.benchmarks.MODULES` is skipped silently by
:func:`mecanum.benchmarks.runner.run` (which runs the listed modules' benchmarks only), so its
figures and ``--json`` keys vanish from the page without an error.
"""

from __future__ import annotations

import importlib

from mecanum import benchmarks


def test_every_registered_benchmark_of_the_package_is_in_a_listed_module():
    for name in benchmarks.MODULES:
        importlib.import_module(name)
    package = [f for f in benchmarks.REGISTRY if f.__module__.startswith("mecanum.benchmarks.")]
    left_out = sorted({f"{f.__module__}.{f.__name__}" for f in package
                       if f.__module__ not in benchmarks.MODULES})  # fmt: skip
    assert not left_out, left_out


def test_the_whole_run_benchmarks_come_after_the_runs_they_reuse():
    # realtime_factor and simulate_command reuse the measurements of rk4_vs_naive
    for name in benchmarks.MODULES:
        importlib.import_module(name)
    order = [f.__name__ for f in benchmarks.REGISTRY if f.__module__ in benchmarks.MODULES]
    assert order.index("rk4_vs_naive") < order.index("realtime_factor")
    assert order.index("rk4_vs_naive") < order.index("simulate_command")
