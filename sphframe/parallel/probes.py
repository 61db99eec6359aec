r"""The scenario's probes (:mod:`sphframe.probes`) in a run on several MPI ranks.

A sample is collective: every rank picks, among the particles it owns, the *candidates* each gauge can
read; rank 0 gathers their rows (numpy buffers, :func:`~sphframe.parallel.gather.gather_rows`, in
global-id order) and runs the serial measurement (:meth:`ProbeRecorder.measure
<sphframe.probes.recorder.ProbeRecorder.measure>`) on them, its group masks cut to the gathered ids
(:meth:`~sphframe.probes.recorder.ProbeRecorder.restricted`).  The candidates of a gauge contain every
particle the serial function keeps after its own selection, and the serial function applies that
selection again to the same values in the same (global-id) order, so it sums the same arrays in the same
order: each sample is the serial one bit for bit (tested, ``tests/mpi/test_probes_mpi.py``).  Candidates:

* ``point`` (:func:`~sphframe.probes.sampling.interpolate`): the fluid particles with
  :math:`|\mathbf r - \mathbf r_j| < r_s (1 + 10^{-9})` (minimum image in a periodic scene; ``interpolate``
  keeps :math:`|\cdot| < r_s`, :math:`r_s` the kernel support);
* ``height`` (:func:`~sphframe.probes.sampling.surface_height`): the fluid particles within
  :math:`r_s (1 + 10^{-9})` of the vertical line (what ``surface_height`` keeps, with :math:`r_s`);
* ``front``: on each rank the group's particle farthest along the axis (the serial maximum is the
  maximum of these);
* ``force`` (:func:`~sphframe.probes.sampling.pair_force`): every particle of the body (the gauge's
  selection), and the fluid particles in the box of any block of ``PAIR_FORCE_BLOCK`` body particles
  (in global-id order: the serial blocks) widened by :math:`r_s`, the set ``pair_force`` itself takes
  for each block (the body's positions reach every rank first, ``Allgatherv``).  In a periodic scene
  ``pair_force`` reads every fluid particle: all of them are candidates.

The schedule (``due``), the buffer's fill and the forced frames are those of the serial recorder: every
rank keeps a :class:`~sphframe.probes.recorder.ProbeRecorder` of the full scene, built before the
particles are distributed (rank 0's is its file writer's, which holds the samples; the others hold
placeholders, so that every rank knows when the buffer is full).
"""
from __future__ import annotations

import numpy as np

from ..probes.sampling import PAIR_FORCE_BLOCK, _diff
from .gather import gather_rows

#: the fields a probe measurement reads (those the scene has)
READS = ("x", "v", "m", "rho", "p")
#: the relative margin of the distance tests (a superset is harmless: the serial test runs again)
MARGIN = 1e-9


def _norm(d):
    return np.sqrt(np.einsum("ij,ij->i", d, d))


class ProbeSampler:
    """Samples the probes of ``recorder`` (this rank's) collectively, through ``exchange``."""

    def __init__(self, exchange, recorder):
        self.ex, self.rec = exchange, recorder
        self.stats = {"samples": 0, "rows": 0}

    def _near_body(self, sim, sel, x, gid, mi) -> np.ndarray:
        """The owned rows in the box of some block of the body's particles (all of them when periodic)."""
        if mi is not None:
            return np.ones(len(x), bool)
        _, got = gather_rows(self.ex.comm, gid[sel], {"x": x[sel]}, root=None)
        xb, sup = got["x"], float(sim.kernel.support)
        near = np.zeros(len(x), bool)
        for b in range(0, len(xb), PAIR_FORCE_BLOCK):
            blk = xb[b:b + PAIR_FORCE_BLOCK]
            lo, hi = blk.min(axis=0) - sup, blk.max(axis=0) + sup
            near |= np.all((x >= lo) & (x <= hi), axis=1)
        return near

    def candidates(self, sim) -> np.ndarray:
        """The local rows (owned, ascending) whose values some gauge may read (collective for force gauges)."""
        ex, rec = self.ex, self.rec
        own = ex.own
        gid = ex.gid[own]
        x = sim.fields["x"][own]
        fl = rec._fluid[gid]
        mi = sim.minimum_image if np.any(sim.periodic_mask) else None
        reach = float(sim.kernel.support) * (1.0 + MARGIN)
        keep = np.zeros(len(own), bool)
        for g in rec.spec.gauges:
            if g.kind == "point":
                keep |= fl & (_norm(_diff(np.asarray(g.position, float)[None, :], x, mi)) < reach)
            elif g.kind == "height":
                axis = rec.dim - 1 if g.axis is None else g.axis
                d = _diff(np.asarray(g.position, float)[None, :], x, mi)
                d[:, axis] = 0.0
                keep |= fl & (_norm(d) < reach)
            elif g.kind == "front":
                k = np.flatnonzero(rec._sel[g.name][gid])
                if len(k):
                    keep[k[np.argmax(x[k, g.axis])]] = True
            elif g.kind == "force":
                sel = rec._sel[g.name][gid]
                keep |= sel | (fl & self._near_body(sim, sel, x, gid, mi))
        return own[keep]

    def sample(self, sim) -> None:
        """One sample of every gauge (collective): rank 0's recorder gets the values, the others a placeholder."""
        from .exchange import _Proxy

        rows = self.candidates(sim)
        f = sim.fields
        got = gather_rows(self.ex.comm, self.ex.gid[rows], {k: f[k][rows] for k in READS if k in f}, root=0)
        vals = None
        if got is not None:
            ids, sub = got
            vals = self.rec.restricted(ids).measure(_Proxy(sim, sub, len(ids)))
            self.stats["rows"] += len(ids)
        self.rec.buffer.append((float(sim.time), int(sim.step), vals))
        self.rec.last_step = sim.step
        self.stats["samples"] += 1

    def frame_written(self, step: int) -> None:
        """After a frame at ``step``: drop the buffered samples it took (rank 0's recorder did it itself)."""
        if self.ex.rank != 0:
            self.rec.buffer = [b for b in self.rec.buffer if b[1] > step]
