"""Schedules of the threaded symmetric pair loops: row chunks for the per-thread buffers (the default,
:func:`row_chunks`), and coloured blocks of rows (``SPHFRAME_SYMMETRIC_THREADS=colour``,
:func:`colour_blocks`, below).

The symmetric variant of a pair loop visits every pair once, on the half neighbour list (row ``i``
holds the ``j > i``), and adds the pair's contribution to both ``i`` and ``j``.  Run in parallel over
``i`` two threads would write the same particle.  :func:`colour_blocks` cuts the rows into contiguous
**blocks** and gives each block a **colour** such that no two blocks of one colour write a common
block: block ``b`` writes the particles of its own rows and every ``j`` of their neighbour rows, so
its *write set* is the set of blocks holding any of those; blocks of one colour have disjoint write
sets.  The loop then runs colour after colour, the blocks of one colour in a ``prange`` (one block,
its rows in ascending order, per iteration), so no particle is ever written by two threads at once.

Choice of the blocks: the rows are particles in storage order.  Where that order is local (a lattice
numbered row by row, or ``run.reorder: cells``), row ``i``'s neighbours ``j`` lie in ``(i, i + R]`` for a
*reach* ``R`` of about (rows of the lattice within the cut-off) x (particles per lattice row), except
across a periodic boundary.  Blocks of ``s = R_90 + 1`` rows, ``R_90`` the 90th percentile of the reach
over a sample of rows, then mostly write themselves and the next block, and an alternating colouring
with 2 colours results (an even number of blocks: with periodic wraps the blocks form a ring, which
an odd count would colour with 3).  The colouring is greedy (first fit, block by block in order, on bitmasks
of at most :data:`MAX_COLOURS` colours) over the **exact** write sets: a row whose first and last
neighbours are in the same or adjacent blocks writes exactly those (its ``j`` are sorted); a longer
row (a periodic wrap) is scanned.  So the schedule is race-free whatever the particle order; a poor
order only costs parallelism (more colours, fewer blocks per colour).  If more than
:data:`MAX_COLOURS` colours would be needed, the whole list is one block (serial, still correct).

The schedule depends on the list only, not on the number of threads: a threaded symmetric loop gives
the same bits on any number of threads (and run after run).  It is not bit-identical to the serial
symmetric loop: a particle ``k`` near the start of a block receives the contributions of the pairs
(i, k) with ``i`` in the previous block when that block runs, which may be *after* its own block (the
colour of the previous block may be higher), so its sum adds the same terms in another order.
Cost: one pass over the rows (two reads each) plus the scanned wrap rows, and a pass over the blocks;
computed on every call of a threaded symmetric loop (no cached state that a reused list could make stale).
"""
from __future__ import annotations

import numba
import numpy as np

from .flags import JIT

#: greedy colouring on 64-bit masks: more colours than this make the list one serial block
MAX_COLOURS = 62
#: rows sampled to estimate the reach of the rows
SAMPLE_ROWS = 1024
#: smallest block (rows)
MIN_BLOCK = 16


@numba.njit(**JIT)
def block_rows(nbr_start, nbr_idx) -> int:
    """The block size ``s``: 1 + the largest *local* reach ``last j - i`` (at most twice the median
    reach; longer rows cross a periodic boundary) over up to :data:`SAMPLE_ROWS` evenly spaced non-empty
    rows, at least :data:`MIN_BLOCK`.  A block then writes itself and the next block only, apart from
    its rows that cross a periodic boundary."""
    n = nbr_start.shape[0] - 1
    m = min(n, SAMPLE_ROWS)
    reach = np.empty(max(m, 1), np.int64)
    cnt = 0
    for k in range(m):
        i = (k * n) // m
        a, e = nbr_start[i], nbr_start[i + 1]
        if e > a:
            reach[cnt] = np.int64(nbr_idx[e - 1]) - i
            cnt += 1
    if cnt == 0:
        return max(n, 1)
    r = np.sort(reach[:cnt])
    med = r[(cnt - 1) // 2]
    top = med
    for k in range(cnt):
        if r[k] <= 2 * med:
            top = r[k]
    return max(MIN_BLOCK, int(top) + 1)


@numba.njit(**JIT)
def _block_of(j, t, s):
    """The block of row ``j``, counting up from block ``t`` (``j >= t * s``): no division (rows of a
    local order reach one or two blocks further)."""
    while (t + 1) * s <= j:
        t += 1
    return t


@numba.njit(**JIT)
def colour_blocks(nbr_start, nbr_idx):
    """``(blocks, order, colours)`` for the half list ``(nbr_start, nbr_idx)`` (rows sorted, ``j > i``):
    block ``b`` is the rows ``blocks[b]:blocks[b + 1]``; colour ``c`` is the blocks
    ``order[colours[c]:colours[c + 1]]``, in ascending order; blocks of one colour write disjoint
    sets of particles (see the module docstring)."""
    n = nbr_start.shape[0] - 1
    s = block_rows(nbr_start, nbr_idx)
    nb = max(1, (n + s - 1) // s)
    if nb > 2 and nb % 2:  # an even count: a ring of blocks (periodic wrap) then takes 2 colours, not 3
        nb -= 1
        s = (n + nb - 1) // nb
    mask = np.zeros(nb, np.uint64)  # the colours that write each block
    stamp = np.full(nb, -1, np.int64)
    touched = np.empty(nb, np.int64)
    colour = np.empty(nb, np.int64)
    ncol = 0
    for b in range(nb):
        nt = 0
        stamp[b] = b
        touched[nt] = b
        nt += 1
        for i in range(b * s, min(n, (b + 1) * s)):
            a, e = nbr_start[i], nbr_start[i + 1]
            if e <= a:
                continue
            j0, j1 = np.int64(nbr_idx[a]), np.int64(nbr_idx[e - 1])
            b0 = _block_of(j0, b, s) if j0 - b * s < 4 * s else j0 // s
            b1 = _block_of(j1, b0, s) if j1 - b0 * s < 4 * s else j1 // s
            if b1 - b0 <= 1:  # sorted row: exactly the blocks b0 and b1
                for t in (b0, b1):
                    if stamp[t] != b:
                        stamp[t] = b
                        touched[nt] = t
                        nt += 1
            else:  # a wrap across a periodic boundary (or a poor order): every j's block
                last = -1
                for p in range(a, e):
                    t = np.int64(nbr_idx[p]) // s
                    if t != last and stamp[t] != b:
                        stamp[t] = b
                        touched[nt] = t
                        nt += 1
                    last = t
        forbidden = np.uint64(0)
        for q in range(nt):
            forbidden |= mask[touched[q]]
        c = 0
        while c < MAX_COLOURS and (forbidden >> np.uint64(c)) & np.uint64(1):
            c += 1
        if c >= MAX_COLOURS:  # too many: one serial block
            return (np.array([0, n], np.int64), np.zeros(1, np.int64), np.array([0, 1], np.int64))
        bit = np.uint64(1) << np.uint64(c)
        for q in range(nt):
            mask[touched[q]] |= bit
        colour[b] = c
        ncol = max(ncol, c + 1)
    blocks = np.empty(nb + 1, np.int64)
    for b in range(nb):
        blocks[b] = b * s
    blocks[nb] = n
    colours = np.zeros(ncol + 1, np.int64)
    for b in range(nb):
        colours[colour[b] + 1] += 1
    for c in range(ncol):
        colours[c + 1] += colours[c]
    fill = colours[:ncol].copy()
    order = np.empty(nb, np.int64)
    for b in range(nb):
        order[fill[colour[b]]] = b
        fill[colour[b]] += 1
    return blocks, order, colours


def empty_schedule():
    """A one-block, one-colour schedule (the argument types of :func:`colour_blocks`' result), for
    compiling a threaded loop at build time."""
    return np.array([0, 0], np.int64), np.zeros(1, np.int64), np.array([0, 1], np.int64)


def row_chunks(nbr_start, nthreads):
    """Row bounds of ``nthreads`` contiguous chunks with about equal numbers of pairs (for the per-thread
    buffers of ``_loop_k_symb``): chunk t is the rows ``bounds[t]:bounds[t + 1]``, the first row whose
    pairs start at or after ``t / nthreads`` of the list.  Plain NumPy (called from the loops' Python entry
    points, once per call): as a compiled function its cold compile (``np.searchsorted``'s generic
    implementation) cost about 0.7 s of CPU on a threaded run's first start, for one search per thread."""
    n = nbr_start.shape[0] - 1
    t = max(1, int(nthreads))
    bounds = np.empty(t + 1, np.int64)
    total = int(nbr_start[n])
    bounds[0] = 0
    for k in range(1, t):
        bounds[k] = max(min(n, int(np.searchsorted(nbr_start, (total * k) // t))), bounds[k - 1])
    bounds[t] = n
    return bounds


def empty_chunks():
    """A two-chunk stand-in of :func:`row_chunks`' result (its type), for compiling at build time."""
    return np.zeros(3, np.int64)
