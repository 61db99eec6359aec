"""The threaded guard scan and backup copies (sphframe.compile.rowwise) give the serial code's answers."""
import numpy as np
import pytest

from sphframe import simulation as S
from sphframe.compile import rowwise, runtime


def _serial_first(fields, names):
    for name in names:
        a = fields[name]
        i = int(S._first_nonfinite(np.ascontiguousarray(a).reshape(a.shape[0], -1)))
        if i >= 0:
            return name, i
    return None, -1


@pytest.mark.parametrize("nchunks", [1, 2, 3, 7])
def test_first_nonfinite_fields_matches_the_serial_scan(nchunks):
    rng = np.random.default_rng(3)
    n = 101
    names = ["x", "v", "T"]  # (three fields: the guard test's signature, one compile)
    for trial in range(40):
        fields = {"x": rng.normal(size=(n, 2)), "v": rng.normal(size=(n, 3)), "T": rng.normal(size=(n, 2, 2))}
        for _ in range(trial % 4):  # 0 to 3 bad entries anywhere
            name = names[rng.integers(len(names))]
            flat = fields[name].reshape(-1)
            flat[rng.integers(flat.size)] = [np.nan, np.inf, -np.inf][rng.integers(3)]
        arrays = tuple(rowwise.rows_2d(fields[k]) for k in names)
        f, i = rowwise.first_nonfinite_fields(arrays, nchunks)
        got = (names[f], int(i)) if f >= 0 else (None, -1)
        assert got == _serial_first(fields, names)


def test_guard_takes_the_threaded_scan_with_the_serial_answer(monkeypatch):
    monkeypatch.setattr(S, "PARALLEL_REDUCTION_MIN", 0)
    rng = np.random.default_rng(5)
    fields = {"x": rng.normal(size=(50, 2)), "v": rng.normal(size=(50, 2)), "rho": rng.normal(size=50)}
    names = ["x", "v", "rho"]
    with runtime.pinned(1):
        assert S._nonfinite_threaded(fields, names, 50) is None  # one thread: the serial scan
    fields["v"][17, 1] = np.nan
    fields["rho"][3] = np.inf
    with runtime.pinned(2):
        assert S._nonfinite_threaded(fields, names, 50) == ("v", 17) == _serial_first(fields, names)
        fields["v"][17, 1] = 0.0
        assert S._nonfinite_threaded(fields, names, 50) == ("rho", 3)
        fields["rho"][3] = 1.0
        assert S._nonfinite_threaded(fields, names, 50) == (None, -1)


def test_backup_copies_threaded_equal_copyto(monkeypatch):
    monkeypatch.setattr(S, "PARALLEL_REDUCTION_MIN", 0)
    rng = np.random.default_rng(6)
    fields = {"x": rng.normal(size=(37, 2)), "v": rng.normal(size=(37, 3)), "rho": rng.normal(size=37)}
    backup = {k: np.zeros_like(a) for k, a in fields.items()}
    with runtime.pinned(2):
        S._copy_backup(backup, fields, 37)
    for k in fields:
        assert np.array_equal(backup[k], fields[k])
    for nchunks in (1, 2, 5):
        dst = tuple(np.zeros(a.size) for a in fields.values())
        rowwise.copy_fields(dst, tuple(a.reshape(-1) for a in fields.values()), nchunks)
        assert all(np.array_equal(d, a.reshape(-1)) for d, a in zip(dst, fields.values()))


def test_chunk_buffers_summed_as_numpy_in_chunk_order():
    rng = np.random.default_rng(8)
    n = 53
    for m in (1, 2, 3):
        fields = [rng.normal(size=n), rng.normal(size=(n, 2)), rng.normal(size=(n, 2, 2))]
        buffers = [rng.normal(size=(m,) + f.shape) for f in fields]
        want = [f.copy() for f in fields]
        for f, b in zip(want, buffers):
            for t in range(m):  # each entry: + b[0], then + b[1], ... (the loop's order)
                f += b[t]
        with runtime.pinned(3):  # three ranges of entries, whatever numba runs them on
            rowwise.add_chunk_buffers(fields, buffers, m)
        assert all(np.array_equal(f, w) for f, w in zip(fields, want))
    f32 = [np.ones(n, np.float32)]  # not float64: the NumPy fallback, the same sums
    rowwise.add_chunk_buffers(f32, [np.full((1, n), 0.5)], 1)
    assert np.array_equal(f32[0], np.full(n, 1.5, np.float32))
