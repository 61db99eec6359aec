"""The serial step reductions and updates used on one thread give exactly the threaded ones' values.

``_max_norm`` / ``_max_displacement`` (time step, neighbour-list validity), the integrators'
``axpy`` / ``assign_axpy`` and the guard's blocked non-finite scan are compared with the threaded
variants and with a naive NumPy reference, NaN and infinite entries included (the threaded max
passes NaN rows over; the serial one must do the same, or a run with ``guard_every > 1`` would
take another time step).
"""
from __future__ import annotations

import numpy as np
import pytest

from sphframe.builtin.integrators import _ops
from sphframe.simulation import (_first_nonfinite, _max_displacement_par, _max_displacement_ser,
                                 _max_norm_par, _max_norm_ser)


def _cases(seed=0, count=80):
    rng = np.random.default_rng(seed)
    out = [np.zeros((0, 2)), np.array([[3.0, 4.0]]), np.array([[np.nan, 0.0], [5.0, 5.0]]),
           np.array([[np.nan, 0.0], [np.nan, 1.0]]), np.array([[np.inf, 0.0], [1.0, 1.0]])]
    for _ in range(count):
        a = rng.normal(size=(int(rng.integers(1, 40)), int(rng.integers(1, 4))))
        a[rng.random(a.shape) < rng.random() * 0.3] = rng.choice([np.nan, np.inf, -np.inf])
        out.append(a)
    return out


def _same(u, v):
    return u == v or (u != u and v != v)


@pytest.mark.parametrize("a", _cases())
def test_serial_maxima_equal_threaded(a):
    assert _same(_max_norm_par(a), _max_norm_ser(a))
    x0 = np.random.default_rng(1).normal(size=a.shape)
    box = np.full(a.shape[1], 2.0)
    per = np.arange(a.shape[1]) % 2 == 0
    assert _same(_max_displacement_par(a, x0, box, per), _max_displacement_ser(a, x0, box, per))
    finite = np.isfinite(a).all(axis=1) if a.size else np.zeros(0, bool)
    if finite.all() and a.shape[0]:
        assert _max_norm_ser(a) == np.sqrt(np.max(np.sum(a * a, axis=1)))


@pytest.mark.parametrize("a", [c for c in _cases(2, 40) if c.size])
def test_blocked_nonfinite_scan_finds_the_first_row(a):
    bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
    assert _first_nonfinite(np.ascontiguousarray(a)) == (int(bad[0]) if bad.size else -1)


def test_blocked_scan_every_position():
    for n in (1, 7, 8, 9, 17, 64):
        for k in range(n):
            a = np.ones(n)
            a[k] = np.nan
            assert _first_nonfinite(a) == k


def test_serial_and_threaded_updates_are_identical():
    rng = np.random.default_rng(3)
    y, x = rng.normal(size=(1000, 2)), rng.normal(size=(1000, 2))
    a, b = y.copy(), y.copy()
    _ops._axpy_ser(a, 0.37, x)
    _ops._axpy_par(b, 0.37, x)
    assert np.array_equal(a, b) and np.array_equal(a, y + 0.37 * x)
    c, d = np.empty_like(y), np.empty_like(y)
    _ops._assign_axpy_ser(c, y, -1.3, x)
    _ops._assign_axpy_par(d, y, -1.3, x)
    assert np.array_equal(c, d) and np.array_equal(c, y + -1.3 * x)
