"""The compiled shortest round-trip formatter against Python's own ``repr``, byte for byte.

:mod:`mecanum.io._shortest` (Ryū) must write exactly what ``float.__repr__`` (David Gay's
shortest ``dtoa``) writes: the CSV files' bytes, their SHA-256 in the sidecar and every
golden output depend on it. ``repr`` is the independent reference here; the values cover
every binary exponent's boundaries, subnormals, random bit patterns, short decimals (the
exact-quotient paths of the algorithm) and the layout switches of ``repr`` (positional up to
16 digits before the point and 4 zeros after it, exponent form beyond).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from mecanum.io import _shortest_build, results
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv

#: Random values per family (the whole file costs about 1 s; 2·10⁷ more were compared once,
#: all equal — docs/performance.md).
N_RANDOM = 100_000


@pytest.fixture(scope="module")
def formatter():
    """The installed compiled module if it is current, else the same kernels through the JIT."""
    module = _shortest_build.current_module()
    if module is not None:
        return module.format_rows
    from mecanum.io import _shortest

    return _shortest.format_rows


def _texts(format_rows, values) -> list[str]:
    data = np.ascontiguousarray(values, dtype=np.float64).reshape(-1, 1)
    out = np.empty(data.size * (_shortest_build.MAX_CHARS + 1), dtype=np.uint8)
    n = format_rows(data.view(np.uint64), out)
    return out[:n].tobytes().decode("ascii").split("\n")[:-1]


def _assert_repr(format_rows, values):
    values = np.asarray(values, dtype=np.float64)
    got = _texts(format_rows, values)
    want = [repr(v) for v in values.tolist()]
    wrong = [(w, g) for w, g in zip(want, got, strict=True) if w != g]
    assert not wrong, f"{len(wrong)} of {values.size} differ from repr, e.g. {wrong[:3]}"


SPECIAL = [
    0.0, -0.0, 1.0, -1.0, 0.1, 0.2, 0.3, 1 / 3, 2 / 3, 0.5, 2.5, 100.0, 1e-4, 1e-5, 1.5e-5,
    9.999e-5, 1e15, 1e16, 1e17, 1234567890123456.0, 12345678901234567.0, 9999999999999998.0,
    9007199254740993.0, 1e22, 1e23, 1e100, 1e-100, 1e300, 1e308, 5e-324, 1e-323,
    2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
    -2.2250738585072014e-308, float("nan"), float("inf"), float("-inf"), -float("nan"),
]  # fmt: skip


def test_special_values(formatter):
    _assert_repr(formatter, SPECIAL)


def test_the_longest_text_fits_the_stated_bound(formatter):
    texts = _texts(formatter, [-2.2250738585072014e-308, -1.2345678901234567e-300])
    assert max(len(t) for t in texts) == _shortest_build.MAX_CHARS


def test_every_binary_exponents_boundaries(formatter):
    """Powers of two (where the lower gap halves) and their neighbours, subnormals included."""
    p = 2.0 ** np.arange(-1074, 1024)
    _assert_repr(formatter, np.concatenate([p, np.nextafter(p, 0), np.nextafter(p, np.inf), -p]))


def test_powers_of_ten_and_their_neighbours(formatter):
    t = 10.0 ** np.arange(-323, 309, dtype=float)
    _assert_repr(formatter, np.concatenate([t, np.nextafter(t, 0), np.nextafter(t, np.inf)]))


def test_random_bit_patterns(formatter):
    rng = np.random.default_rng(20261225)
    _assert_repr(formatter, rng.integers(0, 2**64, size=N_RANDOM, dtype=np.uint64).view(np.float64))


def test_subnormals(formatter):
    rng = np.random.default_rng(1)
    _assert_repr(formatter, rng.integers(1, 2**52, size=N_RANDOM // 4, dtype=np.uint64).view(float))


def test_short_decimals_and_small_mantissas(formatter):
    """Values with few significant digits take the exact-quotient (trailing zeros) paths."""
    rng = np.random.default_rng(2)
    n = N_RANDOM // 4
    digits = rng.integers(1, 10 ** rng.integers(1, 17, size=n))
    powers = rng.integers(-30, 30, size=n)
    decimals = [float(f"{d}e{p}") for d, p in zip(digits.tolist(), powers.tolist(), strict=True)]
    mantissas = rng.integers(1, 2**20, size=n) * 2.0 ** rng.integers(-1074, 900, size=n)
    _assert_repr(formatter, np.concatenate([decimals, mantissas]))


def test_what_runs_write(formatter):
    """A time grid, integers, and values of a physical run's magnitudes."""
    rng = np.random.default_rng(3)
    values = [
        np.arange(20_001) * 0.001,
        np.arange(-5_000, 5_000, dtype=float),
        rng.standard_normal(N_RANDOM // 4) * 10.0 ** rng.integers(-12, 6, size=N_RANDOM // 4),
    ]
    _assert_repr(formatter, np.concatenate(values))


def _write(path, columns, monkeypatch, compiled):
    # the sidecar's created_utc is taken from SOURCE_DATE_EPOCH when it is set: two writes that
    # straddle a second must still give the same sidecar
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1766620800")
    monkeypatch.setattr(results, "_FORMATTER", False if compiled else None)
    monkeypatch.setattr(results, "_CHUNK_ROWS", 7)  # several chunks, the last one short
    write_timeseries_csv(path, columns, {"command": "test"})
    return path.read_bytes(), (path.parent / (path.name + ".json")).read_text()


def test_the_csv_writer_writes_the_same_bytes_either_way(tmp_path, monkeypatch):
    if _shortest_build.current_module() is None:
        pytest.skip("the compiled formatter is not built (make kernels)")
    rng = np.random.default_rng(4)
    columns = {
        "t_s": np.arange(30) * 0.1,
        "x_m": rng.standard_normal(30) * 1e-9,
        "odd_m": np.array([np.nan, np.inf, -np.inf, -0.0, 5e-324, 1e16] * 5),
    }
    fast = _write(tmp_path / "fast.csv", columns, monkeypatch, compiled=True)
    assert results._FORMATTER is not None
    plain = _write(tmp_path / "plain.csv", columns, monkeypatch, compiled=False)
    assert fast[0] == plain[0]
    assert fast[1].replace("fast.csv", "plain.csv") == plain[1]  # the same csv_sha256
    back = read_timeseries_csv(tmp_path / "fast.csv")
    for name, column in columns.items():
        assert back[name].tobytes() == np.asarray(column, dtype=float).tobytes()


def test_the_installed_build_is_current():
    """``make install`` (run by ``make test``) builds the formatter for today's source."""
    module = _shortest_build.current_module()
    assert module is not None, (
        "mecanum/io/_shortest_compiled is missing or stale: run 'make kernels'"
    )
    assert module.source_sha256() == _shortest_build.source_sha256()


def test_writing_a_csv_in_a_new_process_loads_no_numba(tmp_path):
    code = (
        "import sys, numpy as np; from mecanum.io import results; "
        f"results.write_timeseries_csv({str(tmp_path / 'a.csv')!r}, "
        "{'t_s': np.arange(5) * 0.1}); "
        "print(results._FORMATTER is not None, 'numba' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.split() == ["True", "False"]


def test_a_large_table_is_formatted_in_two_halves_with_the_same_bytes(monkeypatch):
    if _shortest_build.current_module() is None:
        pytest.skip("the compiled formatter is not built (make kernels)")
    block = np.random.default_rng(5).standard_normal((2001, 30))  # above results._SPLIT_VALUES
    monkeypatch.setattr(results, "_cpus", lambda: 2)
    pieces = results._float_row_pieces(block)
    assert len(pieces) == 2
    want = "".join(",".join(map(repr, row)) + "\n" for row in block.tolist())
    assert b"".join(pieces) == want.encode()


def test_a_failure_formatting_the_second_half_reaches_the_caller(monkeypatch):
    class Failing:
        @staticmethod
        def format_rows(bits, out):
            if bits.shape[0] == 1001:  # the second half, in the other thread
                raise MemoryError("no room for the second half")
            return 0

    monkeypatch.setattr(results, "_FORMATTER", Failing)
    monkeypatch.setattr(results, "_cpus", lambda: 2)
    with pytest.raises(MemoryError, match="second half"):
        results._float_row_pieces(np.zeros((2001, 30)))
