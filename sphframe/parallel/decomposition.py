r"""Slab domain decomposition weighted by particle count.

The domain is cut along one axis (the one along which the particles extend furthest) into
``P`` slabs :math:`[b_r, b_{r+1})`, rank ``r`` owning the particles whose coordinate lies in its slab.
The cuts are the particle-count quantiles of that coordinate, so every rank owns about ``N / P``
particles: from the exact sorted coordinates when the full set is at hand (start-up), otherwise from a
global histogram (``allreduce`` of ``B`` bins) with linear interpolation inside a bin.  A rebalance
refits the cuts when the imbalance :math:`\max_r n_r / \bar n - 1` exceeds a threshold.

On a periodic axis the first slab starts at ``lo`` and the last ends at ``hi``, and coordinates are
wrapped into the box before the lookup; on a non-periodic axis the outer slabs are unbounded.

A particle is a *ghost* on rank ``q`` when its (minimum-image, on a periodic axis) distance along the
slab axis to ``q``'s slab is below the halo width ``W``: then every pair within ``W`` of an owned
particle of ``q`` has its partner on ``q`` (owned or ghost).

References: the orthogonal slab / recursive bisection decompositions of particle codes, e.g.
J. K. Salmon, PhD thesis, Caltech (1991); SWIFT and PySPH use finer schemes (cells, Zoltan), see
docs/scaling.md for where slabs stop scaling.
"""
from __future__ import annotations

import numpy as np


class Slabs:
    """``P`` slabs along ``axis``; ``cuts`` holds the ``P - 1`` interior boundaries."""

    def __init__(self, size: int, axis: int, lo: float, hi: float, periodic: bool):
        self.size, self.axis = int(size), int(axis)
        self.lo, self.hi, self.periodic = float(lo), float(hi), bool(periodic)
        self.cuts = np.linspace(lo, hi, size + 1)[1:-1]

    # -- geometry ----------------------------------------------------------------------------
    def _u(self, x) -> np.ndarray:
        u = np.asarray(x, float)[:, self.axis]
        if self.periodic:
            L = self.hi - self.lo
            u = self.lo + np.mod(u - self.lo, L)
            u = np.where(u >= self.hi, self.lo, u)
        return u

    def edges(self) -> np.ndarray:
        """``P + 1`` slab edges (``-inf``/``inf`` at the ends of a non-periodic axis)."""
        a, b = (self.lo, self.hi) if self.periodic else (-np.inf, np.inf)
        return np.concatenate([[a], self.cuts, [b]])

    def owner(self, x) -> np.ndarray:
        """The rank owning each position (int64 array)."""
        return np.searchsorted(self.cuts, self._u(x), side="right").astype(np.int64)

    def near(self, x, q: int, width: float) -> np.ndarray:
        """Whether each position is within ``width`` of slab ``q`` along the slab axis (bool array)."""
        u = self._u(x)
        e = self.edges()
        a, b = e[q], e[q + 1]
        d = np.maximum(np.maximum(a - u, u - b), 0.0)
        if self.periodic:
            L = self.hi - self.lo
            for s in (-L, L):
                d = np.minimum(d, np.maximum(np.maximum(a - (u + s), (u + s) - b), 0.0))
        return d < width

    # -- fitting -----------------------------------------------------------------------------
    def fit_exact(self, x) -> None:
        """Cuts at the count quantiles of the full set of positions ``x`` (every rank the same)."""
        u = np.sort(self._u(x))
        n = len(u)
        cuts = []
        for r in range(1, self.size):
            k = (r * n) // self.size
            cuts.append(0.5 * (u[k - 1] + u[k]) if 0 < k < n else (u[-1] if n else self.lo))
        self.cuts = np.asarray(cuts, float)

    def fit_histogram(self, comm, x_owned, bins: int | None = None) -> None:
        """Cuts at the count quantiles of the global histogram of the owned positions (collective)."""
        from mpi4py import MPI

        u = self._u(x_owned)
        if self.periodic:
            a, b = self.lo, self.hi
        else:
            ext = np.array([u.min() if len(u) else np.inf, -(u.max() if len(u) else -np.inf)])
            comm.Allreduce(MPI.IN_PLACE, ext, op=MPI.MIN)
            a, b = float(ext[0]), float(-ext[1])
            if not b > a:
                b = a + 1.0
        bins = bins or max(1024, 64 * self.size)
        h = np.histogram(u, bins=bins, range=(a, b))[0].astype(np.int64)
        comm.Allreduce(MPI.IN_PLACE, h, op=MPI.SUM)
        c = np.concatenate([[0], np.cumsum(h)])
        n = c[-1]
        edges = np.linspace(a, b, bins + 1)
        cuts = []
        for r in range(1, self.size):
            t = r * n / self.size
            k = int(np.searchsorted(c, t, side="left"))
            k = min(max(k, 1), bins)
            lo_c, hi_c = c[k - 1], c[k]
            frac = (t - lo_c) / (hi_c - lo_c) if hi_c > lo_c else 0.5
            cuts.append(edges[k - 1] + frac * (edges[k] - edges[k - 1]))
        self.cuts = np.maximum.accumulate(np.asarray(cuts, float))


def slab_axis(x, lo, hi, periodic) -> int:
    """The axis along which the particles extend furthest (ties: the first)."""
    x = np.asarray(x, float)
    ext = [(hi[d] - lo[d]) if periodic[d] else float(np.ptp(x[:, d])) if len(x) else 0.0
           for d in range(x.shape[1])]
    return int(np.argmax(ext))
