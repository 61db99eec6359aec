"""Storage orders of the particles for memory locality: cells (row-major) and the Morton curve.

:func:`cell_order` sorts the particles by the row-major number of their cell (axis 0 fastest) on a
grid of side ``cell`` spanning them, stably (particles of one cell keep their relative order); this is
the order ``run.reorder: cells`` applies, with cells of about one particle spacing (a third of the
cut-off): the storage then runs along rows one particle high, the order of a lattice numbered row by
row, and the neighbours of a particle lie in a few contiguous stretches of every array, visited in
the same spatial pattern from one particle to the next (the pair loop's in-support branch stays
predictable).  Measured (benchmarks/locality.py, Taylor-Green, 40 000 particles, a loaded machine): a
shuffled storage makes the step 2.2-2.7x slower than the lattice order; sorted this way it comes back
to 1.16-1.25x of it, sorted on cells of the whole list radius (random order inside each) only to 1.9x.
The Morton curve was 1.3x slower than the lattice order itself.

:func:`morton_order` returns the permutation that sorts particles along the Z-order (Morton)
curve of a grid of cells of side ``cell``: the cell coordinates ``c_k = floor((x_k - lo_k) / cell)``
(clipped to ``[0, 2**b - 1]`` with ``b = 62 // dim`` bits per axis) are bit-interleaved into one
integer key, and the particles are sorted by (key, index) (a stable sort, so particles in one cell
keep their relative order and the permutation is a deterministic function of the positions).
Particles close in space are then close in memory: a pair loop that gathers the fields of the
neighbours ``j`` of ``i`` reads a few compact stretches of every array instead of rows of the
lattice far apart, which keeps them in the L1/L2 caches.

Reference: G. M. Morton, "A computer oriented geodetic data base and a new technique in file
sequencing", IBM technical report (1966); M. S. Warren and J. K. Salmon, "A parallel hashed
oct-tree N-body algorithm", Supercomputing '93 (1993) 12-21 (Morton keys for particle locality);
see also D. Rapaport, *The Art of Molecular Dynamics Simulation*, 2nd ed. (2004), sec. 17.5
(cell-ordered particle storage).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from sphframe.compile.flags import JIT

__all__ = ["cell_keys", "cell_order", "morton_keys", "morton_order", "inverse_permutation"]


@njit(**JIT)
def _spread(v, dim):
    """The bits of ``v`` spread out ``dim`` apart (bit k goes to bit k * dim)."""
    out = np.int64(0)
    nb = 62 // dim
    for k in range(nb):
        out |= ((v >> k) & 1) << (k * dim)
    return out


@njit(**JIT)
def morton_keys(x, lo, cell):
    """Morton key of every particle's cell (int64 array, shape (N,)); non-finite coordinates get
    the last cell of their axis."""
    n, dim = x.shape
    nb = 62 // dim
    top = (np.int64(1) << nb) - 1
    keys = np.empty(n, np.int64)
    inv = 1.0 / cell
    for i in range(n):
        key = np.int64(0)
        for d in range(dim):
            u = (x[i, d] - lo[d]) * inv
            if u >= 0.0:
                c = np.int64(min(u, float(top)))
            elif u < 0.0:
                c = np.int64(0)
            else:  # NaN
                c = top
            key |= _spread(c, dim) << d
        keys[i] = key
    return keys


def morton_order(x, lo, cell) -> np.ndarray:
    """Permutation ``p`` (int64) such that ``x[p]`` runs along the Morton curve of cells of side
    ``cell`` measured from ``lo``; ties (one cell) keep ascending index order."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape[0] == 0:
        return np.zeros(0, np.int64)
    keys = morton_keys(x, np.ascontiguousarray(lo, dtype=np.float64), float(cell))
    return np.argsort(keys, kind="stable").astype(np.int64)


def inverse_permutation(p) -> np.ndarray:
    """``q`` with ``q[p[k]] = k``."""
    q = np.empty_like(p)
    q[p] = np.arange(p.shape[0], dtype=p.dtype)
    return q


#: the grid of :func:`cell_keys` starts this fraction of a cell (1/pi) below the lowest particle, so
#: that the rows of a lattice whose spacing is the cell side lie inside cells, not on their faces
#: (where round-off would split one row between two cells), as in the cell list
_SHIFT = 0.3183098861837907


@njit(**JIT)
def cell_keys(x, cell):
    """Row-major key of every particle's cell (axis 0 fastest), on a grid of side ``cell`` spanning
    the particles, ``floor((x - min x) / cell + 1/pi)`` per axis (int64 array, shape (N,));
    non-finite coordinates get the last cell of their axis."""
    n, dim = x.shape
    mn = np.full(dim, np.inf)
    mx = np.full(dim, -np.inf)
    for i in range(n):
        for d in range(dim):
            v = x[i, d]
            if np.isfinite(v):
                mn[d] = min(mn[d], v)
                mx[d] = max(mx[d], v)
    ncell = np.ones(dim, np.int64)
    for d in range(dim):
        if mx[d] >= mn[d]:
            ncell[d] = np.int64(min((mx[d] - mn[d]) / cell + _SHIFT, 2.0 ** (60 // dim))) + 1
    keys = np.empty(n, np.int64)
    for i in range(n):
        key = np.int64(0)
        stride = np.int64(1)
        for d in range(dim):
            v = x[i, d]
            c = ncell[d] - 1
            if np.isfinite(v):
                c = np.int64(min((v - mn[d]) / cell + _SHIFT, float(ncell[d] - 1)))
            key += c * stride
            stride *= ncell[d]
        keys[i] = key
    return keys


def cell_order(x, cell) -> np.ndarray:
    """Permutation ``p`` (int64) such that ``x[p]`` runs through the cells of side ``cell`` (a grid
    spanning the particles, axis 0 fastest, as the cell list numbers its cells), particles of one
    cell keeping their relative order (a stable sort)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape[0] == 0:
        return np.zeros(0, np.int64)
    keys = cell_keys(x, float(cell))
    return np.argsort(keys, kind="stable").astype(np.int64)
