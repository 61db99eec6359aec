"""The neighbour build's per-cell minimum image (cell_list._axis_shift) against the per-candidate rule.

Where ``_axis_shift`` declares a cell uniform, ``(xi - xj) - shift`` must equal, bit for bit, what the
per-candidate code computes (``d = xi - xj``; ``d - L * rint(d / L)`` if ``|d| > L / 2``) for every
``xj`` in the cell's extent, the ends and the values one ulp inside them included; near ``|d| = L / 2``,
where the two branches meet, the cells are drawn on purpose.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphframe.neighbours.cell_list import _axis_shift


def _per_candidate(xi, xj, half, length):
    d = xi - xj
    if abs(d) > half:
        d = d - length * np.rint(d / length)
    return d


@pytest.mark.parametrize("length", [1.0, 0.7, 1.8, 3.0e3])
def test_uniform_cells_give_the_per_candidate_minimum_image(length):
    rng = np.random.default_rng(int(length * 10))
    half = 0.5 * length
    uniform = {True: 0, False: 0}
    for _ in range(3000):
        xi = rng.uniform(0.0, length)
        if rng.random() < 0.5:  # a cell whose d-range reaches |d| = L/2
            lo_c = xi - half * rng.choice([-1, 1]) - rng.uniform(-0.05, 0.05) * length
        else:
            lo_c = rng.uniform(0.0, length)
        lo_c = min(max(lo_c, 0.0), np.nextafter(length, 0.0))
        hi_c = min(lo_c + rng.uniform(0.0, 0.1) * length, np.nextafter(length, 0.0))
        ok, shift = _axis_shift(xi, lo_c, hi_c, half, length, True)
        uniform[bool(ok)] += 1
        if not ok:
            continue
        xs = np.concatenate([[lo_c, hi_c, np.nextafter(lo_c, np.inf), np.nextafter(hi_c, -np.inf)],
                             rng.uniform(lo_c, hi_c, 20)])
        for xj in xs[(xs >= lo_c) & (xs <= hi_c)]:
            want = _per_candidate(xi, xj, half, length)
            got = (xi - xj) - shift
            assert got == want and np.signbit(got) == np.signbit(want), (xi, xj, lo_c, hi_c, shift)
    assert uniform[True] > 1000 and uniform[False] > 50  # both outcomes exercised


def test_open_axis_is_always_uniform_without_shift():
    assert _axis_shift(0.3, -5.0, 7.0, np.inf, 1.0, False) == (True, 0.0)
