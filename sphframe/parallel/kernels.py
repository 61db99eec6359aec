"""Per-step reductions over a rank's owned rows, without gathering them into temporary arrays.

The owned particles of a rank are scattered through its local arrays (the rows are in global-id
order, ghosts in between), so ``a[own]`` would copy every array it touches on every step.  These
kernels read the rows through the index array instead (benchmarks/mpi_profile.py measured the numpy
version of the displacement check at 11 ms per step on a 52 000-particle rank, loaded machine).
Also here: the in-place compaction that empties the ghosts' rows of a neighbour list
(:func:`owned_rows_list`), the one-pass merge of a migration's kept and received rows
(:func:`merge_rows`) and the scatter of a gathered frame into global-id order (:func:`scatter_rows`).  Each kernel is tested against numpy on the gathered rows
(``tests/mpi/test_owned_reductions.py``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..compile.flags import JIT


@njit(**JIT)
def owned_step_top(x, x0, xl, v, own, box, periodic):
    """One pass over the owned rows for the top of a step: ``(max_k |x[own[k]] - x0[k]|, max_k |v[own[k]]|,
    max_k |x[own[k]] - xl[own[k]]|)`` (``x0`` the owned positions at the last migration, compact; ``xl`` a
    neighbour list's reference positions, a full local array), each displacement the minimum image
    ``e - L rint(e / L)`` on periodic axes (the operations of ``Simulation``'s list check; the wrap is
    skipped where ``|e| <= L / 2``, where it leaves ``e`` as it is), 0 for no rows.  NaN rows are passed
    over, as by ``simulation._max_norm_ser``."""
    bd = -np.inf
    bv = -np.inf
    bl = -np.inf
    for k in range(own.shape[0]):
        i = own[k]
        s = 0.0
        w = 0.0
        q = 0.0
        for d in range(x.shape[1]):
            e = x[i, d] - x0[k, d]
            f = x[i, d] - xl[i, d]
            if periodic[d]:
                if abs(e) > 0.5 * box[d]:
                    e -= box[d] * np.rint(e / box[d])
                if abs(f) > 0.5 * box[d]:
                    f -= box[d] * np.rint(f / box[d])
            s += e * e
            w += v[i, d] * v[i, d]
            q += f * f
        if s > bd:
            bd = s
        if w > bv:
            bv = w
        if q > bl:
            bl = q
    if own.shape[0] == 0:
        return 0.0, 0.0, 0.0
    return math.sqrt(bd), math.sqrt(bv), math.sqrt(bl)


@njit(**JIT)
def owned_list_displacement(x, x0, own, box, periodic):
    """``max_k |x[own[k]] - x0[own[k]]|`` with ``x0`` a full local array (a neighbour list's reference
    positions, ``Simulation._lists``), the minimum image on periodic axes (the operations of the list's
    own check, :func:`sphframe.simulation._max_displacement`); 0 for no rows, NaN rows passed over."""
    best = 0.0
    for k in range(own.shape[0]):
        i = own[k]
        s = 0.0
        for d in range(x.shape[1]):
            e = x[i, d] - x0[i, d]
            if periodic[d] and abs(e) > 0.5 * box[d]:  # (the wrap leaves |e| <= L / 2 as it is)
                e -= box[d] * np.rint(e / box[d])
            s += e * e
        if s > best:
            best = s
    return math.sqrt(best)


@njit(**JIT)
def owned_max(a, own):
    """``a[own].max()`` without the copy: NaN if any owned entry is NaN (numpy's ``max``), ``-inf`` for no rows."""
    best = -np.inf
    for k in range(own.shape[0]):
        v = a[own[k]]
        if v != v:
            return v
        if v > best:
            best = v
    return best


@njit(**JIT)
def owned_max_norm2(a, own):
    """The largest squared row norm ``max_k sum_d a[own[k], d]**2`` (NaN rows passed over; -inf for no rows):
    the ``s2`` of ``simulation._fastest`` on the owned rows."""
    best = -np.inf
    for k in range(own.shape[0]):
        i = own[k]
        s = 0.0
        for d in range(a.shape[1]):
            s += a[i, d] * a[i, d]
        if s > best:
            best = s
    return best


@njit(**JIT)
def owned_max_norm(a, own):
    """``simulation._max_norm_ser(a[own])`` without the copy: the largest row norm, NaN rows passed over,
    0 for no rows."""
    if own.shape[0] == 0:
        return 0.0
    return math.sqrt(owned_max_norm2(a, own))


@njit(**JIT)
def owned_all_finite(a, own):
    """Whether every entry of the owned rows of ``a`` (as 2-D rows) is finite."""
    for k in range(own.shape[0]):
        i = own[k]
        for d in range(a.shape[1]):
            if not np.isfinite(a[i, d]):
                return False
    return True


@njit(**JIT)
def owned_min_max(a, own):
    """``(min, max)`` of ``a[own]`` (1-D), ``(nan, nan)`` if any owned entry is NaN, ``(inf, -inf)`` for no rows."""
    lo, hi = np.inf, -np.inf
    for k in range(own.shape[0]):
        v = a[own[k]]
        if v != v:
            return v, v
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    return lo, hi


def owned_rows_list(start, idx, is_owned):
    """The CSR neighbour list ``(start, idx)`` with the rows of the particles that are not owned
    (``is_owned[i]`` false: the ghosts) emptied, compacted in place: ``start`` is rewritten and a view
    of the front of ``idx`` returned.  The owned rows keep their neighbours (ghosts included) in order."""
    n = _compact_rows(start, idx, is_owned)
    return start, idx[:n]


@njit(**JIT)
def _compact_rows(start, idx, is_owned):
    w = 0
    for i in range(start.shape[0] - 1):
        a, b = start[i], start[i + 1]
        start[i] = w
        if is_owned[i]:
            for p in range(a, b):
                idx[w] = idx[p]
                w += 1
    start[start.shape[0] - 1] = w
    return w


@njit(**JIT)
def merge_rows(out, a, keep, b, order, m):
    """Row ``j`` of ``out`` from the concatenation of ``a[keep]`` (the first ``m`` entries) and ``b``, in
    the order ``order`` (``out[j] = (a[keep] ++ b)[order[j]]``), in one pass, without the concatenation;
    all arrays as 2-D rows."""
    for j in range(order.shape[0]):
        o = order[j]
        if o < m:
            i = keep[o]
            for d in range(out.shape[1]):
                out[j, d] = a[i, d]
        else:
            for d in range(out.shape[1]):
                out[j, d] = b[o - m, d]


@njit(**JIT)
def scatter_rows(out, a, ids):
    """``out[ids[r]] = a[r]`` for every row ``r`` (2-D rows): a gathered frame put in global-id order in one
    pass (numpy's fancy assignment of the same took 1.5-4 ms per field of 99 856 rows on rank 0)."""
    for r in range(ids.shape[0]):
        i = ids[r]
        for d in range(a.shape[1]):
            out[i, d] = a[r, d]


def owned_half_list(start, idx, is_owned):
    """The half CSR list ``(start, idx)`` (each pair once, j > i) with the pairs of two ghosts dropped,
    compacted in place; every pair with an owned side is kept, in order, in the row that held it.
    Returns ``(start, idx view, both)``, ``both`` the number of kept pairs whose two sides are owned."""
    n, both = _compact_half(start, idx, is_owned)
    return start, idx[:n], both


@njit(**JIT)
def _compact_half(start, idx, is_owned):
    w = 0
    both = 0
    for i in range(start.shape[0] - 1):
        a, b = start[i], start[i + 1]
        start[i] = w
        oi = is_owned[i]
        for p in range(a, b):
            j = idx[p]
            if oi or is_owned[j]:
                idx[w] = j
                w += 1
                if oi and is_owned[j]:
                    both += 1
    start[start.shape[0] - 1] = w
    return w, both
