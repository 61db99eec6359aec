"""Cell-linked-list neighbour search (1D, 2D, 3D; periodic on any subset of the axes).

:func:`build_neighbour_list` returns, for every particle ``i``, all ``j != i`` whose
minimum-image distance from ``i`` is strictly less than the cut-off, as CSR arrays
``(start, idx)``: the neighbours of ``i`` are ``idx[start[i]:start[i + 1]]``, sorted ascending.

Algorithm
---------
1. *Grid.*  The domain is cut into cells whose side is at least the cut-off, so every
   neighbour of a particle lies in its own cell or in one of the (up to) 3**dim cells
   around it.

   * Periodic axis ``k`` (length ``L = hi - lo``, which must be at least twice the cut-off
     so that at most one image of a particle can be within reach): ``floor(L / cutoff)``
     cells of side ``L / ncell``.  Positions are wrapped for the cell assignment only
     (``x == hi`` and round-off just outside the box are handled), and the cells ``-1`` and
     ``ncell`` are the cells ``ncell - 1`` and ``0``.
   * Non-periodic axis: cells of side ``cutoff``; the grid spans the actual particle extent
     on that axis (the cells of ``min(x)`` .. ``max(x)``, recomputed on every call).

   The cell of a particle is ``floor(u)`` with ``u = (x - base) / side + s`` (``base = lo``
   on periodic axes, ``0`` otherwise, so the round-off of ``u`` depends only on the
   particle's own coordinate, not on a far-away outlier; the fixed shift ``s = 1/pi`` keeps
   lattices whose spacing divides the cut-off off the cell faces).  Round-off can still put
   two particles that are just closer than the cut-off into cells two apart, when one of
   them lies within a few ulps of a face: such a particle also searches the second cell
   beyond that face (``ext`` flags), which makes the search exact without widening the
   cells.  Along every axis the neighbouring cell offsets are de-duplicated, so a periodic
   axis with one or two cells never visits a cell twice.

2. *Binning.*  If the dense grid has at most ``4 N + 64`` cells, the particles are
   bucket-sorted by cell (a counting sort: the classic head/chain cell list in CSR form).
   Otherwise (far-away particles make the grid huge) a sorted-key variant is used: the
   occupied cell coordinates of every axis are first compressed (occupied cells one or two
   apart keep that distance, larger gaps shrink to two, the periodic wrap is kept), then
   every particle gets a linear int64 cell key
   (in 3D a two-level key: the rank of the occupied ``(cx, cy)`` column, then ``cz``), the
   particles are argsorted by key, and the neighbouring cells are found by binary search
   (``np.searchsorted``).  Memory is O(N) in both variants and both give identical lists
   (``method="dense"`` / ``"sorted"`` force one of them).  The sorted-key code is compiled
   only by the runs that take it: Python calls its set-up (:func:`_sorted_lookup`) only when
   the dense grid is refused, and the passes pick their cell lookup by the argument types
   (``skeys is None`` for the dense grid, :func:`_cell_span`), so a scene that never leaves the
   dense grid never compiles ``np.unique``, the merge sort or the binary search (about 18 s of
   CPU of a cold first run of the seed scene, docs/performance.md).

3. *Gather, two passes.*  In parallel over the particles (``prange``), every ``i`` scans
   the candidates in its neighbouring cells and tests
   ``sum_k dx_k**2 < cutoff**2`` with ``dx = x_i - x_j`` and, on periodic axes,
   ``dx -= L * rint(dx / L)`` (the same operations, in the same order, as the pair loops).
   On the dense grid the extent of every cell is known (min and max of each coordinate over
   its particles); where it shows that every candidate of a cell takes the same branch of the
   minimum image (the rule for that is exact, :func:`_axis_shift`), the cell is scanned with a
   constant shift and no branch per candidate.  A half list (``j > i``) passes over a cell whose
   particles are all ``j < i`` without looking at them.  The passes are compiled for the
   number of axes (a constant in their code, from the type of a tag array).
   The first pass only counts, a prefix sum gives ``start``, the second pass collects each
   ``i``'s neighbours in a scratch buffer (branch-free stores), sorts them and writes them to
   ``i``'s own slice of ``idx`` (no write conflicts, no atomics).  Below
   ``PARALLEL_MIN_PARTICLES`` particles, and whenever the run is on one thread
   (:func:`sphframe.compile.runtime.threads`), a single serial pass does both (``idx`` grows as it
   is filled; identical lists).  Full and half lists take the same passes.  Total cost is
   O(N) for a bounded number of particles per cell.

References
----------
* R. W. Hockney and J. W. Eastwood, *Computer Simulation Using Particles*,
  Adam Hilger, Bristol, 1988 (chaining-mesh / cell-linked lists).
* J. J. Monaghan, "Smoothed particle hydrodynamics", *Annu. Rev. Astron. Astrophys.* 30
  (1992) 543-574.
* J. M. Dominguez, A. J. C. Crespo, M. Gomez-Gesteira, J. C. Marongiu, "Neighbour lists in
  smoothed particle hydrodynamics", *Int. J. Numer. Meth. Fluids* 67 (2011) 2026-2042.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from sphframe.compile.flags import JIT, PARALLEL
from sphframe.compile.runtime import threads as _threads

__all__ = ["build_neighbour_list", "pair_count"]

#: the dense cell grid is used while it has at most DENSE_FACTOR * N + DENSE_EXTRA cells
DENSE_FACTOR = 4
DENSE_EXTRA = 64

#: below this many particles the two passes run single-threaded (same code, same results):
#: the thread start-up and barrier of a parallel region cost more than they save there
PARALLEL_MIN_PARTICLES = 2048

#: on one thread (small N, or numba set to one thread) count and fill in a single pass
#: (:func:`_one_pass`) instead of the two passes the threaded build needs
ONE_PASS_ON_ONE_THREAD = True

_METHODS = {"auto": 0, "dense": 1, "sorted": 2}

#: dtype of the neighbour indices ``idx`` (``start`` stays int64: the pair count can pass 2**31).
#: int32 halves the largest array of a run (36 neighbours per particle in 2D: 144 instead of
#: 288 B per particle); it limits one list to fewer than 2**31 particles.
INDEX_DTYPE = np.int32
MAX_PARTICLES = 2 ** 31 - 1

# The cell of a particle is floor(u), u = x / side + _GRID_SHIFT (periodic axes: measured
# from lo and wrapped).  The shift (1/pi) keeps lattices whose spacing divides the cut-off off
# the cell faces.  A computed u can be off by a few ulps of (|x| + |lo| + |hi| + 2 L) / side;
# a particle closer to a face than _TOL_ULPS of those ulps also searches the second cell
# beyond that face, so no pair closer than the cut-off is missed, without a global safety
# margin on the cell side (which would have to grow with the coordinates of far particles).
_GRID_SHIFT = 0.3183098861837907
_TOL_ULPS = 64.0
_EPS = float(np.finfo(np.float64).eps)
_EXT_LOW = 1   # also search cell c - 2
_EXT_HIGH = 2  # also search cell c + 2

_FILL_BLOCK = 256  # particles per parallel task of the fill pass (one scratch buffer each)

_OK = 0
_NONFINITE = 1
_TOO_MANY_CELLS = 2

#: most cells ``method="dense"`` may allocate when forced
_DENSE_FORCED_MAX = 2.0 ** 32


# ----------------------------------------------------------------------------- kernels
@njit(**JIT)
def _minmax(a, b):
    return (a, b) if a <= b else (b, a)


@njit(**JIT)
def _axis_cells(c, n, per, ext):
    """Distinct cells at offsets -1..+1 from cell ``c`` (and -2 / +2 where ``ext`` says so)
    along an axis of ``n`` cells, wrapped if periodic.

    Returns ``(count, v0, .., v4)`` with ``v0 < v1 < ..`` (ascending: particles numbered in
    cell order then come out of the gather already sorted, making the final sort linear).
    """
    big = np.int64(1) << 62  # unused slots, sorted last
    cnt = 0
    v0 = big
    v1 = big
    v2 = big
    v3 = big
    v4 = big
    o_lo = -2 if ext & _EXT_LOW else -1
    o_hi = 2 if ext & _EXT_HIGH else 1
    for o in range(o_lo, o_hi + 1):
        v = c + o
        if per:
            while v < 0:
                v += n
            while v >= n:
                v -= n
        elif v < 0 or v >= n:
            continue
        if v == v0 or v == v1 or v == v2 or v == v3:
            continue  # a short periodic axis: this cell is already in
        if cnt == 0:
            v0 = v
        elif cnt == 1:
            v1 = v
        elif cnt == 2:
            v2 = v
        elif cnt == 3:
            v3 = v
        else:
            v4 = v
        cnt += 1
    # bubble-sort network on the five slots
    v0, v1 = _minmax(v0, v1)
    v1, v2 = _minmax(v1, v2)
    v2, v3 = _minmax(v2, v3)
    v3, v4 = _minmax(v3, v4)
    v0, v1 = _minmax(v0, v1)
    v1, v2 = _minmax(v1, v2)
    v2, v3 = _minmax(v2, v3)
    v0, v1 = _minmax(v0, v1)
    v1, v2 = _minmax(v1, v2)
    v0, v1 = _minmax(v0, v1)
    return cnt, v0, v1, v2, v3, v4


@njit(**JIT)
def _pick(q, v0, v1, v2, v3, v4):
    if q == 0:
        return v0
    if q == 1:
        return v1
    if q == 2:
        return v2
    if q == 3:
        return v3
    return v4


def _span_dense(aa, bb, cc, n, three, cell_start, skeys, ukeys):
    cid = aa + n[0] * (bb + n[1] * cc)
    return cell_start[cid], cell_start[cid + 1]


def _span_sorted(aa, bb, cc, n, three, cell_start, skeys, ukeys):
    key = aa + n[0] * bb
    if three:
        p = np.searchsorted(ukeys, key)
        if p == ukeys.shape[0] or ukeys[p] != key:
            return 0, 0  # no particle in that (x, y) column
        key = p + ukeys.shape[0] * cc
    s = np.searchsorted(skeys, key)
    e = s
    while e < skeys.shape[0] and skeys[e] == key:
        e += 1
    return s, e


def _cell_span(aa, bb, cc, n, three, cell_start, skeys, ukeys):
    """Range ``s, e`` of cell ``(aa, bb, cc)`` in the cell-sorted particles (``s == e``: empty).

    In jitted code the implementation is chosen by the argument types (:func:`_ol_cell_span`),
    so the dense grid's runs never compile the sorted keys' binary search (numba compiles every
    branch of a function it types, taken or not); this body serves ``NUMBA_DISABLE_JIT=1``.
    """
    return (_span_dense if skeys is None else _span_sorted)(aa, bb, cc, n, three, cell_start, skeys, ukeys)


@overload(_cell_span, jit_options=JIT)
def _ol_cell_span(aa, bb, cc, n, three, cell_start, skeys, ukeys):
    return _span_dense if isinstance(skeys, types.NoneType) else _span_sorted


def _occupancy_dense(cell_start, skeys):
    maxocc = 1
    for c in range(cell_start.shape[0] - 1):
        maxocc = max(maxocc, cell_start[c + 1] - cell_start[c])
    return maxocc


def _occupancy_sorted(cell_start, skeys):
    maxocc = 1
    run = 0
    for t in range(skeys.shape[0]):
        run = run + 1 if t > 0 and skeys[t] == skeys[t - 1] else 1
        maxocc = max(maxocc, run)
    return maxocc


def _max_occupancy(cell_start, skeys):
    """Most particles in one cell (at least 1); chosen by the argument types like :func:`_cell_span`."""
    return (_occupancy_dense if skeys is None else _occupancy_sorted)(cell_start, skeys)


@overload(_max_occupancy, jit_options=JIT)
def _ol_max_occupancy(cell_start, skeys):
    return _occupancy_dense if isinstance(skeys, types.NoneType) else _occupancy_sorted


@njit(**JIT)
def _axis_shift(xi, lo_c, hi_c, half, length, periodic):
    """``(uniform, shift)``: whether the minimum image of ``d = xi - x_j`` along one axis takes the
    same branch for every ``x_j`` in ``[lo_c, hi_c]`` (a cell's extent), and then the amount
    ``L * rint(d / L)`` it subtracts (0.0 where ``|d| <= L / 2``, the branch not taken).

    Exact, not a bound with a margin: ``fl(xi - x_j)`` is monotone in ``x_j``, so every ``d`` lies in
    ``[fl(xi - hi_c), fl(xi - lo_c)]``; the branch ``|d| > L / 2`` and ``rint(fl(d / L))`` are
    monotone in ``d``, so when both ends agree every ``d`` in between does.  ``d - shift`` is then
    the value the per-candidate code computes, bit for bit (``d - 0.0 == d``, signed zeros too).
    """
    if not periodic:
        return True, 0.0
    dlo = xi - hi_c
    dhi = xi - lo_c
    if dlo >= -half and dhi <= half:
        return True, 0.0
    if dlo > half or dhi < -half:
        k = np.rint(dlo / length)
        if k == np.rint(dhi / length):
            return True, length * k
    return False, 0.0


def _shifts_dense(cbox, cid, dim, xi, half, box, per):
    ok, s0 = _axis_shift(xi[0], cbox[cid, 0], cbox[cid, 1], half[0], box[0], per[0])
    s1 = s2 = 0.0
    if ok and dim > 1:
        ok, s1 = _axis_shift(xi[1], cbox[cid, 2], cbox[cid, 3], half[1], box[1], per[1])
    if ok and dim > 2:
        ok, s2 = _axis_shift(xi[2], cbox[cid, 4], cbox[cid, 5], half[2], box[2], per[2])
    return ok, s0, s1, s2


def _shifts_none(cbox, cid, dim, xi, half, box, per):
    return False, 0.0, 0.0, 0.0


def _cell_shifts(cbox, cid, dim, xi, half, box, per):
    """``(uniform, s0, s1, s2)``: :func:`_axis_shift` on every axis for the cell ``cid`` of the
    dense grid (``cbox``: the cells' extents, :func:`_cell_bounds`); never uniform for the sorted
    keys (``cbox is None``).  Chosen by the argument types like :func:`_cell_span`."""
    return (_shifts_none if cbox is None else _shifts_dense)(cbox, cid, dim, xi, half, box, per)


@overload(_cell_shifts, jit_options=JIT)
def _ol_cell_shifts(cbox, cid, dim, xi, half, box, per):
    return _shifts_none if isinstance(cbox, types.NoneType) else _shifts_dense


@njit(**JIT)
def _scan_uniform(s, e, cnt, xs, order, dtag, xi, sh, cut2, write, out):
    """Candidates ``s .. e - 1`` of a cell whose minimum image is the constant shift ``sh`` per
    axis (:func:`_cell_shifts`): no branch per candidate, the same ``r2`` as :func:`_scan_each`.
    ``dtag.ndim`` is the number of axes (a constant of the compiled code)."""
    dim = dtag.ndim
    for t in range(s, e):
        d = (xi[0] - xs[t, 0]) - sh[0]
        r2 = d * d
        if dim > 1:
            d = (xi[1] - xs[t, 1]) - sh[1]
            r2 += d * d
        if dim > 2:
            d = (xi[2] - xs[t, 2]) - sh[2]
            r2 += d * d
        # branch-free (the hit rate is ~30-50 %, a branch would mispredict)
        if write:
            out[cnt] = order[t]
        cnt += r2 < cut2
    return cnt


@njit(**JIT)
def _scan_each(s, e, cnt, xs, order, dtag, xi, half, box, cut2, write, out):
    """Candidates ``s .. e - 1``, the minimum image tested for each: the same operations, in the
    same order, as the pair loops' (``|d| <= L / 2`` gives ``rint(d / L) == 0`` exactly, 0.5
    rounding to even, so the division is only done beyond ``L / 2``: bit-identical to always
    applying it)."""
    dim = dtag.ndim
    for t in range(s, e):
        d = xi[0] - xs[t, 0]
        if abs(d) > half[0]:
            d = d - box[0] * np.rint(d / box[0])
        r2 = d * d
        if dim > 1:
            d = xi[1] - xs[t, 1]
            if abs(d) > half[1]:
                d = d - box[1] * np.rint(d / box[1])
            r2 += d * d
        if dim > 2:
            d = xi[2] - xs[t, 2]
            if abs(d) > half[2]:
                d = d - box[2] * np.rint(d / box[2])
            r2 += d * d
        if write:
            out[cnt] = order[t]
        cnt += r2 < cut2
    return cnt


@njit(**JIT)
def _visit(i, x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys,
           order, cbox, write, out, jmin=0):
    """Number of candidates ``j >= jmin`` of particle ``i`` (i itself included if ``i >= jmin``)
    with ``r2 < cut2`` (``jmin = i + 1``: the half list's ``j > i``; 0: all).

    If ``write``, they are stored, unordered, in ``out[:count]``; the stores are branch-free,
    so ``out`` needs room for ``count + 1`` entries.  ``xs = x[order]``: the candidates of a
    cell are read contiguously.  Where a cell's extent (``cbox``, dense grid) shows that the
    minimum image is the same for all its candidates, they are scanned without a branch each
    (:func:`_scan_uniform`), else one by one (:func:`_scan_each`): the same lists.
    """
    dim = dtag.ndim  # a constant of the compiled code (dtag's type): the axis tests below fold away
    three = dim == 3
    xi = (x[i, 0], x[i, 1] if dim > 1 else 0.0, x[i, 2] if dim > 2 else 0.0)
    bx = (box[0], box[1] if dim > 1 else 1.0, box[2] if dim > 2 else 1.0)
    pr = (per[0], per[1] if dim > 1 else False, per[2] if dim > 2 else False)
    half = (0.5 * bx[0] if pr[0] else np.inf, 0.5 * bx[1] if pr[1] else np.inf,
            0.5 * bx[2] if pr[2] else np.inf)
    na, a0, a1, a2, a3, a4 = _axis_cells(coords[i, 0], n[0], pr[0], ext[i, 0])
    # np.int64(0), not 0: a literal 0 would type the callees (_pick, and through cnt the scans) for
    # Literal[int](0) besides int64, a second compilation of each on a cold start
    zero = np.int64(0)
    nb, b0, b1, b2, b3, b4 = nc, c0, c1, c2, c3, c4 = 1, zero, zero, zero, zero, zero
    if dim > 1:
        nb, b0, b1, b2, b3, b4 = _axis_cells(coords[i, 1], n[1], pr[1], ext[i, 1])
    if dim > 2:
        nc, c0, c1, c2, c3, c4 = _axis_cells(coords[i, 2], n[2], pr[2], ext[i, 2])
    cnt = zero
    for qc in range(nc):
        cc = _pick(qc, c0, c1, c2, c3, c4)
        for qb in range(nb):
            bb = _pick(qb, b0, b1, b2, b3, b4)
            for qa in range(na):
                aa = _pick(qa, a0, a1, a2, a3, a4)
                s, e = _cell_span(aa, bb, cc, n, three, cell_start, skeys, ukeys)
                # a half list: the j < jmin of the cell (a prefix: ascending j inside every cell)
                # are neither stored nor measured; a cell of j < jmin only is passed over whole
                if s == e or order[e - 1] < jmin:
                    continue
                while order[s] < jmin:
                    s += 1
                ok, s0, s1, s2 = _cell_shifts(cbox, aa + n[0] * (bb + n[1] * cc), dim, xi, half, bx, pr)
                if ok:
                    cnt = _scan_uniform(s, e, cnt, xs, order, dtag, xi, (s0, s1, s2), cut2, write, out)
                else:
                    cnt = _scan_each(s, e, cnt, xs, order, dtag, xi, half, bx, cut2, write, out)
    return cnt


@njit(**PARALLEL)
def _count_pass(x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys,
                order, cbox, half=False):
    """First pass: the number of neighbours of every particle (``half``: of the ``j > i`` only)."""
    counts = np.empty(x.shape[0], np.int64)
    dummy = np.empty(0, np.int64)
    for i in prange(x.shape[0]):
        # a full row minus i itself: always a candidate (r2 == 0) of its own cell, visited exactly
        # once; a half row (j >= i + 1) never holds i
        jmin = i + 1 if half else 0
        counts[i] = _visit(i, x, xs, coords, ext, n, per, box, cut2, dtag, cell_start,
                           skeys, ukeys, order, cbox, False, dummy, jmin) - (0 if half else 1)
    return counts


@njit(**JIT)
def _count_serial(x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys,
                  ukeys, order, cbox, half=False):
    """:func:`_count_pass` without threads (small N: no thread start-up and barrier)."""
    counts = np.empty(x.shape[0], np.int64)
    dummy = np.empty(0, np.int64)
    for i in range(x.shape[0]):
        jmin = i + 1 if half else 0
        counts[i] = _visit(i, x, xs, coords, ext, n, per, box, cut2, dtag, cell_start,
                           skeys, ukeys, order, cbox, False, dummy, jmin) - (0 if half else 1)
    return counts


@njit(**JIT)
def _sort_small(a, m):
    """Sort ``a[:m]`` (distinct particle indices) in place, ascending.

    Up to 64 entries an insertion sort.  Beyond, a natural merge sort: the gather yields one
    ascending run per visited cell (the cells in ascending order, the particles of a cell in
    index order), so the adjacent runs are merged pairwise through a scratch buffer, passes
    until one run is left (O(m log(runs)); an already sorted buffer costs one scan).  Hand-written
    rather than ``ndarray.sort``: numba's quicksort costs about 2 s of compile on a cold start,
    and a buffer of distinct integers has only one sorted order, so the lists are the same.
    """
    if m <= 64:
        for q in range(1, m):
            v = a[q]
            r = q - 1
            while r >= 0 and a[r] > v:
                a[r + 1] = a[r]
                r -= 1
            a[r + 1] = v
        return
    nrun = 1
    for q in range(1, m):
        if a[q] < a[q - 1]:
            nrun += 1
    if nrun == 1:
        return
    src = a
    dst = np.empty(m, a.dtype)
    flips = 0
    while nrun > 1:
        nrun = 0
        i = 0
        while i < m:
            j = i + 1  # first run: src[i:j]
            while j < m and src[j - 1] <= src[j]:
                j += 1
            k = j  # second run: src[j:k] (empty at the end)
            if k < m:
                k += 1
                while k < m and src[k - 1] <= src[k]:
                    k += 1
            p = i
            q = j
            w = i
            while p < j and q < k:
                if src[q] < src[p]:
                    dst[w] = src[q]
                    q += 1
                else:
                    dst[w] = src[p]
                    p += 1
                w += 1
            while p < j:
                dst[w] = src[p]
                p += 1
                w += 1
            while q < k:
                dst[w] = src[q]
                q += 1
                w += 1
            nrun += 1
            i = k
        src, dst = dst, src
        flips += 1
    if flips % 2 == 1:  # the result is in the scratch buffer
        for q in range(m):
            a[q] = src[q]


@njit(**JIT)
def _prefix_sum(counts):
    """``start`` (CSR offsets), the uninitialised ``idx`` and a scratch buffer size."""
    npart = counts.shape[0]
    start = np.empty(npart + 1, np.int64)
    start[0] = 0
    maxcount = 0
    for i in range(npart):
        start[i + 1] = start[i] + counts[i]
        maxcount = max(maxcount, counts[i])
    # the scratch holds the neighbours and i itself, plus one slot for the branch-free store
    return start, np.empty(start[npart], INDEX_DTYPE), maxcount + 2


@njit(**JIT)
def _fill_range(i0, i1, buf, start, idx, x, xs, coords, ext, n, per, box, cut2,
                dtag, cell_start, skeys, ukeys, order, cbox, half):
    """Fill the slices of particles ``i0 .. i1 - 1``: collect in ``buf``, sort, drop i
    (``half``: only the ``j > i``, as :func:`_one_pass`)."""
    for i in range(i0, i1):
        m = _visit(i, x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys,
                   ukeys, order, cbox, True, buf, i + 1 if half else 0)
        _sort_small(buf, m)
        w = start[i]
        for q in range(m):
            if buf[q] != i:
                idx[w] = buf[q]
                w += 1


@njit(**PARALLEL)
def _fill_pass(x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys,
               order, cbox, counts, half=False):
    """Prefix sum of the counts, then second pass: every i fills (and sorts) its own slice.

    The prange runs over blocks of ``_FILL_BLOCK`` particles, one scratch buffer per block.
    """
    start, idx, nbuf = _prefix_sum(counts)
    npart = x.shape[0]
    nblock = (npart + _FILL_BLOCK - 1) // _FILL_BLOCK
    for b in prange(nblock):
        buf = np.empty(nbuf, np.int64)
        _fill_range(b * _FILL_BLOCK, min(npart, (b + 1) * _FILL_BLOCK), buf, start, idx, x, xs,
                    coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys, order, cbox, half)
    return start, idx


@njit(**JIT)
def _fill_serial(x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys,
                 order, cbox, counts, half=False):
    """:func:`_fill_pass` without threads."""
    start, idx, nbuf = _prefix_sum(counts)
    _fill_range(0, x.shape[0], np.empty(nbuf, np.int64), start, idx, x, xs, coords, ext, n, per,
                box, cut2, dtag, cell_start, skeys, ukeys, order, cbox, half)
    return start, idx


@njit(**JIT)
def _one_pass(x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys, ukeys,
              order, cbox, half=False):
    """Count and fill in one serial pass (one thread): every particle's neighbours are appended
    to ``idx``, which grows as needed, so the candidates are scanned once instead of twice.
    ``half``: only the neighbours ``j > i`` (each pair once; the rows of the full list from their
    first ``j > i`` on, for the symmetric pair loops).

    Gives exactly the lists of the two passes (the same visit, sort and order).  The scratch
    buffer is sized by the largest number of candidates a particle can have: the fullest cell
    times the (at most 5 per axis) cells searched, and never more than N + 2.
    """
    npart, dim = x.shape
    maxocc = _max_occupancy(cell_start, skeys)
    ncells = 5 ** dim
    nbuf = min(maxocc * ncells, npart) + 2
    start = np.empty(npart + 1, np.int64)
    start[0] = 0
    buf = np.empty(nbuf, np.int64)
    # first size of idx: the mean count of a sample spread evenly over the particles, plus 4 %
    # (growing idx later holds the old and the new array at once: at 10^6 particles that was the
    # peak memory of a run; the first particles alone, one corner of the domain, are no sample)
    nsamp = max(1, min(1024, npart // 16))
    tot = 0
    for s in range(nsamp):
        # (True and np.int64(0), not False and 0: the literals would compile _visit a second time)
        tot += _visit((s * npart) // nsamp, x, xs, coords, ext, n, per, box, cut2, dtag,
                      cell_start, skeys, ukeys, order, cbox, True, buf, np.int64(0)) - 1
    if half:
        tot //= 2
    idx = np.empty(max(64, int(1.04 * tot / nsamp * npart) + 2 * nbuf), INDEX_DTYPE)
    w = 0
    for i in range(npart):
        m = _visit(i, x, xs, coords, ext, n, per, box, cut2, dtag, cell_start, skeys,
                   ukeys, order, cbox, True, buf, i + 1 if half else 0)
        if w + m > idx.shape[0]:  # grow to the size extrapolated from the particles so far
            est = int(1.05 * w / (i + 1) * npart) + 2 * m + 64
            grown = np.empty(max(est, w + m, (3 * idx.shape[0]) // 2), INDEX_DTYPE)
            for q in range(w):  # (a loop, not a slice copy: no shape-error message code compiled)
                grown[q] = idx[q]
            idx = grown
        _sort_small(buf, m)
        for q in range(m):
            if buf[q] != i:
                idx[w] = buf[q]
                w += 1
        start[i + 1] = w
    if idx.shape[0] > w + w // 16 + 64:  # no more than ~6 % slack kept
        return start, idx[:w].copy()
    return start, idx[:w]


@njit(**JIT)
def _compress_axis(ucell, k, periodic, ncell, coords):
    """Renumber the occupied cells of axis ``k``; returns the new number of cells.

    Occupied cells one or two apart keep that distance, larger gaps shrink to two (so cells
    within the search reach of each other, at most 2 with the face extension, stay so, and
    the others only become extra candidates).  On a periodic axis the wrap from the last to
    the first occupied cell is kept the same way (one step iff they are cells ``ncell - 1``
    and ``0``).
    """
    col = ucell[:, k].copy()
    vals = np.unique(col)
    m = vals.shape[0]
    comp = np.empty(m, np.int64)
    comp[0] = 0
    for q in range(1, m):
        comp[q] = comp[q - 1] + (1 if vals[q] - vals[q - 1] == 1.0 else 2)
    pos = np.searchsorted(vals, col)
    for i in range(col.shape[0]):
        coords[i, k] = comp[pos[i]]
    if periodic and vals[0] == 0.0 and vals[m - 1] == ncell - 1.0:
        return comp[m - 1] + 1
    if periodic:
        return comp[m - 1] + 2
    return comp[m - 1] + 1


@njit(**JIT)
def _particle_cells(x, cutoff, lo, hi, periodic):
    """Cell of every particle (as floats), its search extension flags, the box and the grid size:
    ``(finite, box, ncf, cmin, ucell, ext)``; ``finite`` is False at the first non-finite coordinate."""
    npart, dim = x.shape
    # np.empty and loops, not np.zeros / np.ones: fewer numba library functions to compile
    box = np.empty(dim)
    ncf = np.empty(dim)
    cmin = np.empty(dim)
    for k in range(dim):
        box[k] = 0.0
        ncf[k] = 1.0
        cmin[k] = 0.0
    ucell = np.empty((npart, dim))  # cell indices as floats: no int64 overflow for far particles
    ext = np.empty((npart, dim), np.int8)  # every entry is set below

    # ---- cell of every particle, search extension flags, grid size
    for k in range(dim):
        per = periodic[k]
        if per:
            length = hi[k] - lo[k]
            box[k] = length
            nck = max(np.floor(length / cutoff), 1.0)
            side = length / nck
            base = lo[k]
            scale = abs(lo[k]) + abs(hi[k]) + 2.0 * length
        else:
            nck = 0.0
            side = cutoff
            base = 0.0
            scale = 0.0
        lowest = np.inf
        highest = -np.inf
        for i in range(npart):
            v = x[i, k]
            if not np.isfinite(v):
                return False, box, ncf, cmin, ucell, ext
            u = (v - base) / side + _GRID_SHIFT
            if per and (u < 0.0 or u >= nck):
                u = u - nck * np.floor(u / nck)
                if u < 0.0 or u >= nck:  # round-off: u == nck is the cell of lo
                    u = 0.0
            c = np.floor(u)
            f = u - c
            tol = _TOL_ULPS * _EPS * ((abs(v) + scale) / side + 2.0)
            e = 0
            if f < tol:
                e |= _EXT_LOW
            if f > 1.0 - tol:
                e |= _EXT_HIGH
            ext[i, k] = e
            ucell[i, k] = c
            lowest = min(lowest, c)
            highest = max(highest, c)
        if per:
            ncf[k] = nck
        else:  # the grid spans the particles: cells floor(u_min) .. floor(u_max)
            cmin[k] = lowest
            ncf[k] = highest - lowest + 1.0
    return True, box, ncf, cmin, ucell, ext


@njit(**JIT)
def _ones3():
    """``np.ones(3, np.int64)`` (without numba's np.ones to compile)."""
    n = np.empty(3, np.int64)
    n[0] = n[1] = n[2] = 1
    return n


@njit(**JIT)
def _dense_lookup(x, ncf, cmin, ucell):
    """The dense grid: ``(xs, coords, n, cell_start, order)``, the particles bucket-sorted by
    cell (a stable counting sort: ascending i inside every cell)."""
    npart, dim = x.shape
    coords = np.empty((npart, dim), np.int64)
    n = _ones3()
    order = np.empty(npart, np.int64)
    for k in range(dim):
        n[k] = np.int64(ncf[k])
    for i in range(npart):
        for k in range(dim):
            coords[i, k] = np.int64(ucell[i, k] - cmin[k])
    ncell = n[0] * n[1] * n[2]
    cell_start = np.empty(ncell + 1, np.int64)
    for c in range(ncell + 1):
        cell_start[c] = 0
    cid = np.empty(npart, np.int64)
    for i in range(npart):
        c = coords[i, 0]
        if dim > 1:
            c += n[0] * coords[i, 1]
        if dim > 2:
            c += n[0] * n[1] * coords[i, 2]
        cid[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    cursor = cell_start[:-1].copy()
    for i in range(npart):  # stable counting sort: ascending i inside every cell
        order[cursor[cid[i]]] = i
        cursor[cid[i]] += 1
    return _cell_sorted(x, order), coords, n, cell_start, order


@njit(**JIT)
def _sorted_lookup(x, ncf, ucell, periodic):
    """The sorted-key fallback: ``(xs, coords, n, skeys, ukeys, order)`` (module docstring, 2.).

    A function of its own, called from Python only when the dense grid is refused: the numba
    library code it needs (``np.unique``, a merge-sort ``argsort``, ``searchsorted``) is then
    compiled only by the runs that take this path (about 18 s of a cold first step otherwise).
    """
    npart, dim = x.shape
    coords = np.empty((npart, dim), np.int64)
    n = _ones3()
    for k in range(dim):
        n[k] = _compress_axis(ucell, k, periodic[k], ncf[k], coords)
    key = coords[:, 0].copy()
    if dim > 1:
        key += n[0] * coords[:, 1]
    if dim == 3:
        ukeys = np.unique(key)
        key = np.searchsorted(ukeys, key).astype(np.int64) + ukeys.shape[0] * coords[:, 2]
    else:
        ukeys = np.empty(0, np.int64)
    order = np.argsort(key, kind="mergesort").astype(np.int64)  # stable, as the dense sort
    return _cell_sorted(x, order), coords, n, key[order], ukeys, order


@njit(**JIT)
def _cell_bounds(xs, cell_start):
    """Extent of every cell of the dense grid: ``cbox[c, 2k], cbox[c, 2k + 1]`` = min and max of
    axis ``k`` over the particles of cell ``c`` (``inf, -inf`` for an empty cell), from the
    cell-sorted positions ``xs``.  :func:`_axis_shift` uses it to decide the minimum image of a
    whole cell at once.  ``2 dim`` floats per cell: a few bytes per particle."""
    ncell = cell_start.shape[0] - 1
    dim = xs.shape[1]
    cbox = np.empty((ncell, 2 * dim))
    for c in range(ncell):
        for k in range(dim):
            lo_c = np.inf
            hi_c = -np.inf
            for t in range(cell_start[c], cell_start[c + 1]):
                lo_c = min(lo_c, xs[t, k])
                hi_c = max(hi_c, xs[t, k])
            cbox[c, 2 * k] = lo_c
            cbox[c, 2 * k + 1] = hi_c
    return cbox


@njit(**JIT)
def _cell_sorted(x, order):
    """``x[order]``, the positions in cell order (the candidates of a cell read contiguously)."""
    npart, dim = x.shape
    xs = np.empty_like(x)
    for t in range(npart):
        for k in range(dim):
            xs[t, k] = x[order[t], k]
    return xs


def _setup(x, cutoff, lo, hi, periodic, method):
    """Grid, cell of every particle, cell lookup tables and the cell-sorted positions.

    Returns ``(status, lookup)``; ``lookup`` are the arguments of the two passes after ``x``:
    ``(xs, coords, ext, n, periodic, box, cut2, dtag, cell_start, skeys, ukeys, order, cbox)``, with
    ``skeys = ukeys = None`` for the dense grid and ``cell_start = cbox = None`` for the sorted keys
    (``cbox``: the extent of every cell of the dense grid, :func:`_cell_bounds`).
    The passes branch on ``skeys is None``, which numba resolves when it compiles them (dead
    branch pruning on a ``None`` argument): each lookup kind compiles only its own branch, and
    the numba library code of the sorted one (``searchsorted``) only in the runs that need it.
    (The parallel passes are called from Python, not from a jitted function: a cached serial
    function that calls parallel ones can crash when loaded from numba's cache, numba issue #8578.)
    """
    npart, dim = x.shape
    finite, box, ncf, cmin, ucell, ext = _particle_cells(x, cutoff, lo, hi, periodic)
    if not finite:
        return _NONFINITE, None
    total = 1.0
    for k in range(dim):
        total *= float(ncf[k])
    if method == 1 and not total <= _DENSE_FORCED_MAX:
        return _TOO_MANY_CELLS, None
    if method == 1 or (method == 0 and total <= DENSE_FACTOR * npart + DENSE_EXTRA):
        xs, coords, n, cell_start, order = _dense_lookup(x, ncf, cmin, ucell)
        skeys = ukeys = None
        cbox = _cell_bounds(xs, cell_start)
    else:
        xs, coords, n, skeys, ukeys, order = _sorted_lookup(x, ncf, ucell, periodic)
        cell_start = cbox = None
    # dtag: an empty array with one axis per dimension: the passes are compiled for its type, so
    # the number of axes is a constant in their code (a 2D scene compiles, and runs, 2D code)
    dtag = np.empty((0,) * dim)
    return _OK, (xs, coords, ext, n, periodic, box, cutoff * cutoff, dtag, cell_start, skeys, ukeys,
                 order, cbox)


# ----------------------------------------------------------------------------- public API
def _axis_array(a, dim, name, dtype):
    a = np.ascontiguousarray(a, dtype=dtype)
    if a.shape != (dim,):
        raise ValueError(f"{name} must have shape ({dim},) to match x, got {a.shape}")
    return a


def build_neighbour_list(x, cutoff, lo, hi, periodic, *, method="auto", half=False):
    """All neighbours within ``cutoff`` (strictly closer), as CSR arrays ``(start, idx)``.

    Parameters
    ----------
    x : float64 array (N, dim), dim in 1, 2, 3
        Positions.  On periodic axes they are expected in ``[lo, hi)``; ``x == hi`` and values
        slightly outside (round-off) are wrapped.  On other axes they can be anywhere.
    cutoff : float > 0
    lo, hi : float64 arrays (dim,)
        Domain bounds, used only on periodic axes (``L = hi - lo >= 2 * cutoff`` required).
    periodic : bool array (dim,)
    half : bool, keyword only
        Only the neighbours ``j > i`` of every ``i`` (each pair once, as the symmetric pair loops
        use it): row ``i`` of the half list is the part ``j > i`` of row ``i`` of the full list.
        Built like the full list: the two threaded passes on several threads, one serial pass on
        one (identical lists).
    method : {"auto", "dense", "sorted"}, keyword only
        Cell lookup: "auto" uses the dense grid while it has at most ``4 N + 64`` cells and the
        sorted-key search otherwise; the other two force one of them (for tests/benchmarks).
        All give identical results.

    Returns
    -------
    start : int64 (N + 1,)
    idx : int32 (M,) (:data:`INDEX_DTYPE`)
        The neighbours of ``i`` are ``idx[start[i]:start[i + 1]]``: every ``j != i`` with
        minimum-image distance ``< cutoff`` (minimum image ``dx -= L * rint(dx / L)`` on the
        periodic axes only), in ascending order of ``j``.  Each pair appears twice (i->j, j->i).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2 or not 1 <= x.shape[1] <= 3:
        raise ValueError(f"x must have shape (N, dim) with dim in 1, 2, 3, got {x.shape}")
    dim = x.shape[1]
    lo = _axis_array(lo, dim, "lo", np.float64)
    hi = _axis_array(hi, dim, "hi", np.float64)
    periodic = _axis_array(periodic, dim, "periodic", np.bool_)
    cutoff = float(cutoff)
    if not (np.isfinite(cutoff) and cutoff > 0.0):
        raise ValueError(f"the neighbour cut-off must be a finite positive number, got {cutoff}")
    try:
        mcode = _METHODS[method]
    except KeyError:
        raise ValueError(f"method must be one of {sorted(_METHODS)}, got {method!r}") from None
    for k in range(dim):
        if periodic[k]:
            length = float(hi[k] - lo[k])
            if not (np.isfinite(length) and length >= 2.0 * cutoff):
                raise ValueError(
                    f"periodic axis {k} has length {length}, which must be at least twice "
                    f"the neighbour cut-off {cutoff}")
    if x.shape[0] > MAX_PARTICLES:
        raise ValueError(f"a neighbour list holds at most {MAX_PARTICLES} particles (int32 indices), "
                         f"got {x.shape[0]}")
    if x.shape[0] == 0:
        return np.zeros(1, np.int64), np.empty(0, INDEX_DTYPE)
    status, lookup = _setup(x, cutoff, lo, hi, periodic, mcode)
    if status == _NONFINITE:
        raise ValueError("particle positions must be finite (found nan or inf)")
    if status == _TOO_MANY_CELLS:
        raise ValueError(f"method='dense' would need more than {_DENSE_FORCED_MAX:.0f} cells "
                         "for these particles; use method='auto'")
    half = bool(half)
    if x.shape[0] >= PARALLEL_MIN_PARTICLES and not (ONE_PASS_ON_ONE_THREAD and _threads() == 1):
        counts = _count_pass(x, *lookup, half)
        return _fill_pass(x, *lookup, counts, half)
    if ONE_PASS_ON_ONE_THREAD:
        return _one_pass(x, *lookup, half)
    counts = _count_serial(x, *lookup, half)
    return _fill_serial(x, *lookup, counts, half)


def pair_count(start) -> int:
    """Number of (i, j) entries of a neighbour list, ``start[-1]`` (= ``len(idx)``).

    Every unordered pair is listed twice (as i->j and j->i), so the number of distinct pairs
    is ``pair_count(start) // 2``.
    """
    start = np.asarray(start)
    return int(start[-1]) if start.shape[0] else 0
