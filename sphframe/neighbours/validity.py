"""When a Verlet neighbour list can be reused: a test on the particles' *relative* displacements.

A list built at positions ``x0`` with radius ``R`` (the cut-off ``c`` plus the skin) holds every pair
closer than ``R`` then.  The classic rule (Verlet 1967; Allen & Tildesley 1987, sec. 5.3.1) reuses it
while ``2 max_i |d_i| < R - c``, with ``d_i`` the displacement of particle i since the build: a pair
(i, j) outside the list (``r0 >= R``) is now at ``r >= r0 - |d_i - d_j| >= R - 2 max|d| > c``.  In a
smooth flow neighbours move nearly together, and ``|d_i - d_j|`` stays far below ``2 max|d|`` long
after the classic rule has asked for a new list.  :func:`list_still_valid` bounds ``|d_i - d_j|``
for every pair that could matter instead:

* a grid of cells of side at least ``a`` (``a = 1.5 R``, :data:`SIDE_FACTOR`) is laid over ``x0``; a
  pair with ``r0 < a - delta`` has its particles in neighbouring cells (at most one apart along every
  axis; ``delta = 1e-9 a``: the round-off of a cell index, a few ulps, is far below it);
* (a) every pair with ``r0 >= a - delta`` is still farther than ``c`` if ``2 max|d| < a - delta - c``
  (with ``a = 1.5 R`` this allows 4.8 times the classic displacement at the default skin 0.15);
* (b) for two neighbouring cells A, B, every ``d_i - d_j`` (i in A, j in B) lies in the box
  ``[min_A d - max_B d, max_A d - min_B d]`` (per axis; ``min_A d`` the smallest displacement
  component in A), whose largest norm bounds ``|d_i - d_j|``; if it is below ``R - c`` for every such
  cell pair, the pairs of (a)'s complement outside the list are farther than ``c`` too.

So every pair closer than ``c`` is in the list while the test passes: the lists are as good as
rebuilt ones.  The loops take only the pairs inside their cut-off from a list, in the list's
(ascending) order, so *when* a list is rebuilt never changes a result; only the count of candidate
pairs visited (``stats.pair_interactions``) differs.  Displacements are minimum images of
``x - x0`` on periodic axes (the wrap moves a particle by a box length).  Where the grid would have
more than ``4 N + 64`` cells (particles far apart on an open axis) the test gives up (False: rebuild).
The bound and the comparisons carry a relative margin of 1e-9 for their own round-off.

Cost: one pass over the particles (their displacement and cell) and a few over the cells (sliding
minima and maxima over the 3**dim cells around each); it runs only when the classic rule fails
(Taylor-Green, 40 000 particles: about 0.5 ms, against 25 ms for a list build; docs/performance.md).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sphframe.compile.flags import JIT, PARALLEL
from sphframe.compile.runtime import threads as _threads

__all__ = ["list_still_valid"]

#: relative margin of the test (cell faces, the bound's own round-off)
MARGIN = 1e-9
#: the test gives up beyond this many cells per particle (plus CELLS_EXTRA)
CELLS_PER_PARTICLE = 4
CELLS_EXTRA = 64
#: side of the cells of the test, as a fraction of the list radius
SIDE_FACTOR = 1.5


@njit(**JIT)
def _grid(x0, side_min, box, periodic):
    """Cells of side >= ``side_min`` over ``x0``: ``(ncell per axis, side, origin, total)``;
    periodic axes: ``floor(L / side_min)`` cells of ``L / n`` from 0 (indices taken modulo n)."""
    n, dim = x0.shape
    nc = np.empty(dim, np.int64)
    side = np.empty(dim)
    org = np.empty(dim)
    total = 1.0
    for k in range(dim):
        if periodic[k]:
            m = max(1.0, math.floor(box[k] / side_min))
            side[k] = box[k] / m
            org[k] = 0.0
        else:
            lo = np.inf
            hi = -np.inf
            for i in range(n):
                lo = min(lo, x0[i, k])
                hi = max(hi, x0[i, k])
            side[k] = side_min
            org[k] = lo
            m = math.floor((hi - lo) / side_min) + 1.0
        total *= m
        nc[k] = np.int64(min(m, 2.0 ** 40))
    return nc, side, org, total


@njit(**JIT)
def _cell_id(x0, i, nc, org, inv, periodic):
    """Cell ``c0 + n0 (c1 + n1 c2)`` of ``x0[i]``: ``floor((v - org) / side)`` per axis (wrapped on a
    periodic axis, clipped on an open one; its rounding moves a particle by one cell only within ulps
    of a face, far inside ``delta``)."""
    cid = 0
    mul = 1
    for k in range(x0.shape[1]):
        q = np.int64(math.floor((x0[i, k] - org[k]) * inv[k]))
        if q < 0 or q >= nc[k]:
            q = q % nc[k] if periodic[k] else min(max(q, 0), nc[k] - 1)
        cid += mul * q
        mul *= nc[k]
    return cid


@njit(**JIT)
def _flush(lo, hi, cid, l0, l1, l2, h0, h1, h2):
    dim = lo.shape[1]
    lo[cid, 0] = min(lo[cid, 0], l0)
    hi[cid, 0] = max(hi[cid, 0], h0)
    if dim > 1:
        lo[cid, 1] = min(lo[cid, 1], l1)
        hi[cid, 1] = max(hi[cid, 1], h1)
    if dim > 2:
        lo[cid, 2] = min(lo[cid, 2], l2)
        hi[cid, 2] = max(hi[cid, 2], h2)


@njit(**JIT)
def _ranges_rows(x, x0, box, periodic, nc, org, inv, i0, i1, lo, hi):
    """The particles ``i0 .. i1 - 1`` into the ranges ``lo, hi`` (:func:`_displacement_ranges`);
    returns their largest squared displacement.  Consecutive particles of one cell (the common
    case) are gathered in registers and stored once."""
    dim = x.shape[1]
    cur = -1
    l0 = l1 = l2 = np.inf
    h0 = h1 = h2 = -np.inf
    d2max = 0.0
    for i in range(i0, i1):
        cid = _cell_id(x0, i, nc, org, inv, periodic)
        if cid != cur:
            if cur >= 0:
                _flush(lo, hi, cur, l0, l1, l2, h0, h1, h2)
            cur = cid
            l0 = l1 = l2 = np.inf
            h0 = h1 = h2 = -np.inf
        s = 0.0
        for k in range(dim):
            d = x[i, k] - x0[i, k]
            if periodic[k] and abs(d) > 0.5 * box[k]:
                d -= box[k] * np.rint(d / box[k])
            s += d * d
            if k == 0:
                l0 = min(l0, d)
                h0 = max(h0, d)
            elif k == 1:
                l1 = min(l1, d)
                h1 = max(h1, d)
            else:
                l2 = min(l2, d)
                h2 = max(h2, d)
        d2max = max(d2max, s)
    if cur >= 0:
        _flush(lo, hi, cur, l0, l1, l2, h0, h1, h2)
    return d2max


@njit(**JIT)
def _inverse_sides(side, nc):
    """``1 / side`` per axis and the number of cells of the grid ``nc``."""
    inv = np.empty(side.shape[0])
    ncell = 1
    for k in range(side.shape[0]):
        inv[k] = 1.0 / side[k]
        ncell *= nc[k]
    return inv, ncell


@njit(**JIT)
def _displacement_ranges(x, x0, box, periodic, nc, side, org):
    """Per cell of ``x0`` (:func:`_cell_id`) and axis, the smallest and largest displacement
    component, and the largest squared displacement: ``(lo, hi, d2max)``, ``lo, hi`` arrays
    ``(cells, dim)``, ``inf, -inf`` in an empty cell."""
    n, dim = x.shape
    inv, ncell = _inverse_sides(side, nc)
    lo = np.full((ncell, dim), np.inf)
    hi = np.full((ncell, dim), -np.inf)
    d2max = _ranges_rows(x, x0, box, periodic, nc, org, inv, 0, n, lo, hi)
    return lo, hi, d2max


@njit(**PARALLEL)
def _displacement_ranges_par(x, x0, box, periodic, nc, side, org, nchunk):
    """:func:`_displacement_ranges` on threads: ``nchunk`` contiguous ranges of particles, each
    into its own copy of the cells' ranges, then the copies merged cell by cell.  Minima and
    maxima are exact whatever the order, so the ranges and ``d2max`` are the serial ones (up to
    the sign of a zero range end, which the bound's differences and squares do not see)."""
    n, dim = x.shape
    inv, ncell = _inverse_sides(side, nc)
    lo_t = np.full((nchunk, ncell, dim), np.inf)
    hi_t = np.full((nchunk, ncell, dim), -np.inf)
    d2_t = np.zeros(nchunk)
    for t in prange(nchunk):
        d2_t[t] = _ranges_rows(x, x0, box, periodic, nc, org, inv, (t * n) // nchunk,
                               ((t + 1) * n) // nchunk, lo_t[t], hi_t[t])
    lo = np.empty((ncell, dim))
    hi = np.empty((ncell, dim))
    for c in prange(ncell):
        for k in range(dim):
            a = lo_t[0, c, k]
            b = hi_t[0, c, k]
            for t in range(1, nchunk):
                a = min(a, lo_t[t, c, k])
                b = max(b, hi_t[t, c, k])
            lo[c, k] = a
            hi[c, k] = b
    d2max = 0.0
    for t in range(nchunk):
        d2max = max(d2max, d2_t[t])
    return lo, hi, d2max


@njit(**JIT)
def _window(lo, hi, inner, m, outer, per):
    """Sliding minimum of ``lo`` and maximum of ``hi`` over offsets -1..1 along one grid axis of
    ``m`` cells (cell ``a + inner (c + m b)``), wrapped if ``per`` else clipped at the ends."""
    wlo = lo.copy()
    whi = hi.copy()
    dim = lo.shape[1]
    for b in range(outer):
        for c in range(m):
            for o in (-1, 1):
                q = c + o
                if per:
                    q %= m
                elif q < 0 or q >= m:
                    continue
                for a in range(inner):
                    t = a + inner * (c + m * b)
                    u = a + inner * (q + m * b)
                    for k in range(dim):
                        wlo[t, k] = min(wlo[t, k], lo[u, k])
                        whi[t, k] = max(whi[t, k], hi[u, k])
    return wlo, whi


@njit(**JIT)
def _pairs_bound(lo, hi, nc, periodic):
    """Square of a bound on ``|d_i - d_j|`` over the pairs of neighbouring cells (at most one apart
    along every axis): per cell A and axis k, ``max(hi_A - min lo, max hi - lo_A)`` with the minimum and
    maximum over the 3**dim cells around A (sliding windows, axis by axis: the stencil is a box), summed
    in squares over the axes (at least the largest ``|d_i - d_j|``, i in A, j around it)."""
    dim = nc.shape[0]
    wlo = lo
    whi = hi
    inner = 1
    for k in range(dim):
        outer = lo.shape[0] // (inner * nc[k])
        wlo, whi = _window(wlo, whi, inner, nc[k], outer, periodic[k])
        inner *= nc[k]
    worst = 0.0
    for t in range(lo.shape[0]):
        if not lo[t, 0] <= hi[t, 0]:
            continue  # empty cell
        s = 0.0
        for k in range(dim):
            g = max(hi[t, k] - wlo[t, k], whi[t, k] - lo[t, k])
            s += g * g
        worst = max(worst, s)
    return worst


def _tests(x0, box, periodic, cutoff, radius, dmax, ranges):
    """Parts (a) and (b) of the test on the displacement ranges that ``ranges(nc, side, org)`` gives
    (``lo, hi, d2max`` per cell of the grid of ``x0``): shared by the serial and the threaded test,
    which differ only in that pass.  Python calling numba functions: a serial numba function that calls
    a parallel one cannot be cached safely (numba issue #8578)."""
    a = radius * SIDE_FACTOR
    reach = a * (1.0 - MARGIN)
    if dmax >= 0.0 and not 2.0 * dmax * (1.0 + MARGIN) < reach - cutoff:  # (a), dmax known
        return False
    nc, side, org, total = _grid(x0, a, box, periodic)
    if not total <= CELLS_PER_PARTICLE * x0.shape[0] + CELLS_EXTRA:
        return False
    lo, hi, d2max = ranges(nc, side, org)
    if not 2.0 * math.sqrt(d2max) * (1.0 + MARGIN) < reach - cutoff:  # (a)
        return False
    worst = math.sqrt(_pairs_bound(lo, hi, nc, periodic))
    return worst * (1.0 + MARGIN) + MARGIN * radius < radius - cutoff  # (b)


def _still_valid(x, x0, box, periodic, cutoff, radius, dmax):
    """The test with the serial pass over the particles (:func:`_displacement_ranges`)."""
    return _tests(x0, box, periodic, cutoff, radius, dmax,
                  lambda nc, side, org: _displacement_ranges(x, x0, box, periodic, nc, side, org))


def _still_valid_threaded(x, x0, box, periodic, cutoff, radius, dmax, nthreads):
    """The test with the pass over the particles on threads (:func:`_displacement_ranges_par`): the
    same tests on the same values."""
    return _tests(x0, box, periodic, cutoff, radius, dmax,
                  lambda nc, side, org: _displacement_ranges_par(x, x0, box, periodic, nc, side, org, nthreads))


#: below this many particles the test runs on one thread whatever the run's thread count
PARALLEL_MIN_PARTICLES = 8192


def list_still_valid(x, x0, box, periodic, cutoff, radius, dmax=None) -> bool:
    """Whether a list of radius ``radius`` built at ``x0`` still holds every pair closer than
    ``cutoff`` at ``x`` (module docstring); ``dmax``: the largest displacement ``max_i |x_i - x0_i|``
    (minimum image) where the caller knows it (it saves the pass over the particles when (a) fails
    already), else None.  ``box``: the periodic lengths (1 elsewhere),
    ``periodic``: bool per axis.  False when it cannot tell (then rebuild).  On a run of several
    threads (:func:`sphframe.compile.runtime.threads`) and from :data:`PARALLEL_MIN_PARTICLES`
    particles on, the pass over the particles runs on them (the same answer)."""
    if x.shape[0] == 0 or x.shape != x0.shape:
        return False
    d = -1.0 if dmax is None else float(dmax)
    if x.shape[0] >= PARALLEL_MIN_PARTICLES:
        t = _threads()
        if t > 1:
            return bool(_still_valid_threaded(x, x0, box, periodic, float(cutoff), float(radius), d, t))
    return bool(_still_valid(x, x0, box, periodic, float(cutoff), float(radius), d))
