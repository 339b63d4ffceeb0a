"""Time variants of the batch kernel side by side, and each of its stage loops alone.

A variant is a copy of ``src/mecanum/simulate/_batch_kernels.py`` with one change. The
"side by side" figures of docs/performance.md's batch section come from ``ab``, the
per-loop cycle counts from ``loops`` and ``clock``:

    python tools/batch_variants.py ab BASE.py VARIANT.py [...] [--threads 2] [--rounds 150]
    python tools/batch_variants.py loops BASE.py [VARIANT.py ...] [--repeats 30]
    python tools/batch_variants.py clock

``ab``: every variant's ``rk4_batch`` on the batch benchmark's design study (2,000 robots,
``--steps`` RK4 steps of 1 ms), in ``--rounds`` rounds, the variants in a new random order in
every round and each call after 10 ms idle. Prints each variant's best rate and its speed
against the first: the median over the rounds of the paired ratio, with a bootstrap 95 %
interval. Before timing, each variant's final states are compared with the first's.

``loops``: each stage loop of ``_advance`` (the ``for j in range(CHUNK):`` statements of its
body) compiled alone inside a loop of 20,000 passes over one block, and the whole step the same
way; the best of ``--repeats`` interleaved repeats, in cycles per 4 robot-steps (one AVX2
vector) at the clock that ``clock`` measures. One thread.

``clock``: the clock of a busy core, from a chain of dependent fused multiply-adds (4 cycles
each on Zen 3 and on Intel cores since Skylake; ``--fma-latency`` for others).

Timings are of this machine at this moment: compare variants within one run only. Each
variant compiles on first use (numba caches it beside its file, or in NUMBA_CACHE_DIR).
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import sys
import textwrap
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

#: Passes of a stage loop over its block per timed call of ``loops`` (about 3 ms a call).
LOOP_PASSES = 20_000
#: Idle time before each timed call of ``ab`` [s]: lets the other variant's threads sleep.
IDLE_S = 0.01


def _load(path: Path, index: int) -> types.ModuleType:
    """The variant at ``path`` as a module of its own (cached compilation, as in the package)."""
    name = f"batch_variant_{index}_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _bootstrap(values: np.ndarray, rng: np.random.Generator, draws: int = 1000) -> tuple:
    """The median of ``values`` and a bootstrap 95 % interval of it."""
    medians = [np.median(values[rng.integers(0, values.size, values.size)]) for _ in range(draws)]
    return (
        float(np.median(values)),
        float(np.percentile(medians, 2.5)),
        float(np.percentile(medians, 97.5)),
    )


def ab(paths: list[Path], threads: int, rounds: int, steps: int) -> None:
    import numba

    from mecanum.benchmarks import batch as bench

    numba.set_num_threads(threads)
    modules = [_load(p, k) for k, p in enumerate(paths)]
    args, _ = bench._capture_kernel_arguments(bench.design_study(), bench.design_voltages(), steps)
    finals = []
    for m in modules:
        state = args[0].copy()
        m.rk4_batch(state, *args[1:])  # compiles, or loads the cached code
        finals.append(state)
    for path, final in zip(paths, finals, strict=True):
        diff = np.max(np.abs(final - finals[0])) / np.max(np.abs(finals[0]))
        print(f"{path.name}: final states against {paths[0].name}: {diff:.3g} relative")
    rng = np.random.default_rng(1)
    times = np.zeros((rounds, len(modules)))
    for r in range(rounds):
        for k in rng.permutation(len(modules)):
            state = args[0].copy()
            time.sleep(IDLE_S)
            start = time.perf_counter()
            modules[k].rk4_batch(state, *args[1:])
            times[r, k] = time.perf_counter() - start
    work = args[0].shape[1] * steps
    for k, path in enumerate(paths):
        median, low, high = _bootstrap(times[:, 0] / times[:, k], rng)
        print(f"{path.name:24s} best {work / times[:, k].min():.4g} robot-steps/s, "
              f"{median:.4f}× {paths[0].name} [{low:.4f}, {high:.4f}]")  # fmt: skip


def _loop_module(path: Path, index: int) -> tuple[types.ModuleType, int]:
    """The variant with ``_loop0`` … and ``_full``: each stage loop of ``_advance``, and the
    whole step, run ``n`` times in one compiled call; and the number of stage loops."""
    source = path.read_text(encoding="utf-8")
    advance = next(
        node for node in ast.parse(source).body
        if isinstance(node, ast.FunctionDef) and node.name == "_advance"
    )  # fmt: skip
    body = advance.body[1:] if isinstance(advance.body[0], ast.Expr) else advance.body
    first = next(k for k, node in enumerate(body) if isinstance(node, ast.For))
    preamble = [ast.get_source_segment(source, node) for node in body[:first]]
    loops = [ast.get_source_segment(source, node) for node in body[first:]
             if isinstance(node, ast.For)]  # fmt: skip
    args = ", ".join(a.arg for a in advance.args.args)
    generated = []
    for k, loop in enumerate(loops):
        generated.append(f"@njit(error_model='numpy', fastmath=_CONTRACT)\n"
                         f"def _loop{k}({args}, n):")  # fmt: skip
        generated += [textwrap.indent(line, "    ") for line in preamble]
        generated.append("    for _ in range(n):")
        generated.append(textwrap.indent(textwrap.dedent("    " + loop), " " * 8))
    generated.append(f"@njit(error_model='numpy')\ndef _full({args}, n):")
    generated.append(f"    for _ in range(n):\n        _advance({args})")
    # compiled afresh: a cache keyed on this generated text's file would not be kept anyway
    text = source.replace("cache=True", "cache=False") + "\n\n" + "\n".join(generated) + "\n"
    module = types.ModuleType(f"batch_loops_{index}_{path.stem}")
    sys.modules[module.__name__] = module
    # the variant is a kernel file the caller names, run as code as an import would run it
    exec(compile(text, str(path), "exec"), module.__dict__)
    return module, len(loops)


def loops(paths: list[Path], repeats: int, ghz: float) -> None:
    built = [_loop_module(p, k) for k, p in enumerate(paths)]
    m0 = built[0][0]
    rng = np.random.default_rng(0)
    st = rng.uniform(0.1, 1.0, m0.N_STATE * m0.CHUNK)
    pa = rng.uniform(0.1, 1.0, m0.N_PARAM * m0.CHUNK) * 1e-3
    sg = rng.uniform(0.1, 1.0, m0.N_SEGMENT * m0.CHUNK) * 1e-3
    calls = []
    for k, (module, count) in enumerate(built):
        wk = rng.uniform(0.1, 1.0, module.N_WORK * module.CHUNK) * 1e-3
        names = [f"_loop{q}" for q in range(count)] + ["_full"]
        calls += [(k, name, getattr(module, name), wk) for name in names]
    for _, _, func, wk in calls:
        func(st.copy(), pa, sg, wk.copy(), 1e-3, 10)  # compiled outside the timing
    best: dict[tuple[int, str], float] = {}
    order = np.arange(len(calls))
    for _ in range(repeats):
        rng.shuffle(order)
        for i in order:
            k, name, func, wk = calls[i]
            state, work = st.copy(), wk.copy()
            start = time.perf_counter()
            func(state, pa, sg, work, 1e-3, LOOP_PASSES)
            elapsed = time.perf_counter() - start
            best[(k, name)] = min(best.get((k, name), np.inf), elapsed)
    vectors = m0.CHUNK // 4
    for k, path in enumerate(paths):
        cycles = {name: best[(kk, name)] * ghz * 1e9 / LOOP_PASSES / vectors
                  for kk, name, _, _ in calls if kk == k}  # fmt: skip
        stages = [c for name, c in cycles.items() if name != "_full"]
        print(f"{path.name:24s} " + " ".join(f"{c:6.1f}" for c in stages)
              + f" | sum {sum(stages):6.1f} | whole step {cycles['_full']:6.1f}"
              + f"  (cycles per 4 robot-steps at {ghz:.2f} GHz)")  # fmt: skip


def clock(fma_latency: float) -> float:
    """The clock [GHz] of a busy core, from a chain of dependent FMAs."""
    from numba import njit

    @njit(fastmath={"contract"})
    def chain(n, x):
        for _ in range(n):
            x = x * 0.9999999 + 1e-9  # one FMA, each waiting for the one before
        return x

    chain(10, 1.0)
    n = 200_000_000
    best = np.inf
    for _ in range(5):
        start = time.perf_counter()
        chain(n, 1.0)
        best = min(best, time.perf_counter() - start)
    return fma_latency * n / best / 1e9


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_ab = sub.add_parser("ab", help="the variants' rk4_batch side by side")
    p_ab.add_argument("paths", nargs="+", type=Path)
    p_ab.add_argument("--threads", type=int, default=2)
    p_ab.add_argument("--rounds", type=int, default=150)
    p_ab.add_argument("--steps", type=int, default=200)
    p_loops = sub.add_parser("loops", help="each stage loop of _advance alone")
    p_loops.add_argument("paths", nargs="+", type=Path)
    p_loops.add_argument("--repeats", type=int, default=30)
    p_loops.add_argument("--ghz", type=float, help="the clock (default: measured, as clock)")
    for p in (p_loops, sub.add_parser("clock", help="the clock of a busy core")):
        p.add_argument("--fma-latency", type=float, default=4.0)
    args = parser.parse_args(argv)
    if args.command == "ab":
        ab(args.paths, args.threads, args.rounds, args.steps)
    elif args.command == "loops":
        ghz = args.ghz or clock(args.fma_latency)
        loops(args.paths, args.repeats, ghz)
    else:
        print(f"{clock(args.fma_latency):.3f} GHz")
    return 0


if __name__ == "__main__":
    sys.exit(main())
