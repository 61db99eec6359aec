"""Threaded passes over several per-particle fields at once, for the parts of a step that were serial on
several threads: the blow-up guard's scan for non-finite values and the step's backup copies
(:meth:`sphframe.simulation.Simulation.check_finite`, :meth:`~sphframe.simulation.Simulation._run`).

Each is **one** parallel region for all the fields (not one per field): a ``prange`` over ``nchunks``
contiguous ranges of entries, each thread doing its range of every field.  Their results are those of the
serial code they replace, exactly:

* :func:`first_nonfinite_fields` returns the field (in the order given) and the row of the first
  non-finite entry in C order, as scanning the fields one after the other with
  ``simulation._first_nonfinite`` does (each range is scanned in order; the first range with a hit gives
  the answer);
* :func:`copy_fields` copies entry by entry (``np.copyto`` of each field);
* :func:`add_chunk_buffers` adds the per-chunk buffers of the buffered symmetric pair loops into their
  fields, for each entry in chunk order (what pass 3 of ``_loop_k_symb`` did inside each loop,
  :func:`sphframe.compile.codegen._buffered_loop_lines`): one compiled function shared by every loop.

docs/performance.md, "Two threads at 40 000, session 9".
"""
from __future__ import annotations

import numba
import numpy as np

from . import runtime as _runtime
from .flags import JIT, PARALLEL


@numba.njit(**JIT)
def first_nonfinite_range(flat, k0, k1):
    """Index of the first non-finite entry of ``flat[k0:k1]``, or -1: blocks of 8 entries summed as
    ``a_k * 0`` (0 for a finite entry, NaN for an infinite or NaN one) in four independent sums, a
    block searched entry by entry only when its sum is not 0 (the scan of ``simulation._first_nonfinite``
    on a range)."""
    nb = k1 - (k1 - k0) % 8
    for b in range(k0, nb, 8):
        s0 = flat[b] * 0.0 + flat[b + 4] * 0.0
        s1 = flat[b + 1] * 0.0 + flat[b + 5] * 0.0
        s2 = flat[b + 2] * 0.0 + flat[b + 6] * 0.0
        s3 = flat[b + 3] * 0.0 + flat[b + 7] * 0.0
        if (s0 + s1) + (s2 + s3) != 0.0:
            for k in range(b, b + 8):
                if not np.isfinite(flat[k]):
                    return k
    for k in range(nb, k1):
        if not np.isfinite(flat[k]):
            return k
    return -1


@numba.njit(**PARALLEL)
def first_nonfinite_fields(arrays, nchunks):
    """``(f, i)``: the first field ``arrays[f]`` (a tuple of 2-D C-contiguous float arrays, one row per
    particle) holding a non-finite entry, and the row of its first one in C order; ``(-1, -1)`` if all
    are finite.  One ``prange`` over ``nchunks`` ranges of every field's entries."""
    m = len(arrays)
    nc = max(nchunks, 1)
    found = np.empty((nc, m), np.int64)
    for c in numba.prange(nc):
        for f in range(m):
            flat = arrays[f].reshape(-1)
            size = flat.shape[0]
            found[c, f] = first_nonfinite_range(flat, (size * c) // nc, (size * (c + 1)) // nc)
    for f in range(m):
        for c in range(nc):
            k = found[c, f]
            if k >= 0:
                return f, k // max(arrays[f].shape[1], 1)
    return -1, -1


@numba.njit(**PARALLEL)
def copy_fields(dsts, srcs, nchunks):
    """``dsts[f][:] = srcs[f]`` for every field (tuples of 1-D C-contiguous float arrays of equal sizes
    pairwise), in one ``prange`` over ``nchunks`` ranges of every field's entries."""
    nc = max(nchunks, 1)
    for c in numba.prange(nc):
        for f in range(len(dsts)):
            d = dsts[f]
            s = srcs[f]
            size = d.shape[0]
            for k in range((size * c) // nc, (size * (c + 1)) // nc):
                d[k] = s[k]


@numba.njit(**PARALLEL)
def _add_buffers(vs, ws, m, nchunks):
    """``vs[f][k] += ws[f][t, k]`` for t = 0 .. m - 1 in that order for every entry k, field after field
    (``vs``: the fields as flat vectors, ``ws``: their buffers as ``(copies, entries)``, tuples of float64 C
    arrays), in one ``prange`` over ``nchunks`` contiguous ranges of entries (each range's loops contiguous,
    the tuple read once per range and field)."""
    nc = max(nchunks, 1)
    for c in numba.prange(nc):
        for f in range(len(vs)):
            v = vs[f]
            w = ws[f]
            size = v.shape[0]
            k0 = (size * c) // nc
            k1 = (size * (c + 1)) // nc
            for t in range(m):
                for k in range(k0, k1):
                    v[k] += w[t, k]


def chunk_buffers(field, nt):
    """The per-chunk buffers of one field for a buffered symmetric loop on ``nt`` chunks: an uninitialised
    ``(max(nt - 1, 1),) + field.shape`` float64 array (chunk t > 0 zeroes ``[t - 1]`` itself)."""
    return np.empty((max(nt - 1, 1),) + field.shape)


def add_chunk_buffers(fields, buffers, m):
    """``field += buffers[0] + ... + buffers[m - 1]`` for each field and its buffers, entry by entry in
    that order (as ``for t: field += buffer[t]``): one parallel region for all the fields
    (:func:`_add_buffers`), or NumPy where a field is not a float64 C-contiguous array."""
    if m <= 0 or not fields or fields[0].shape[0] == 0:
        return
    if not (threaded_ok(fields) and threaded_ok(buffers)):
        for f, b in zip(fields, buffers):
            for t in range(m):
                f += b[t]
        return
    _add_buffers(tuple(f.reshape(-1) for f in fields), tuple(b.reshape(b.shape[0], -1) for b in buffers), m,
                 _runtime.threads())


def rows_2d(a):
    """``a`` as a 2-D C-contiguous array with one row per particle (a view where ``a`` is C-contiguous)."""
    return np.ascontiguousarray(a).reshape(a.shape[0], -1)


def threaded_ok(arrays) -> bool:
    """Whether :func:`first_nonfinite_fields`, :func:`copy_fields` and :func:`_add_buffers` take these arrays:
    all float64 and C-contiguous (one compiled signature per number of fields)."""
    return all(a.dtype == np.float64 and a.flags.c_contiguous for a in arrays)
