r"""Halo exchange, migration, global reductions and the gather for output: one run on several ranks.

Layout.  Every rank holds the particles it *owns* and its *ghosts* (copies of particles owned by other
ranks within the halo width ``W`` of its slab), together in one set of field arrays **ordered by global
id** (the particle's index in the serial run).  The neighbour lists are sorted by index
(:mod:`sphframe.neighbours.cell_list`) and the fused loops skip pairs beyond the kernel support, so every
owned particle sees exactly the serial neighbours in the serial order: the pair sums, and with the exact
reductions below the whole trajectory, are bit for bit those of the serial run.

Halo.  Before each loop the owners send the fields that loop reads and that change during a run
(positions, evolved states, fields some operation or boundary writes; static fields such as the mass
travel only with migration), point to point (``Isend``/``Irecv``) and only between ranks that share
ghosts.  A loop after which solid boundaries set their particles' values (``CompiledLoop.before``) gets
the fields those boundaries read before ``prepare`` and what they wrote after it.

Width.  ``W = r_c (1 + s)`` with ``r_c`` the largest cut-off of all pair loops (the kernel support and any
longer range, such as the vdW cohesion range ``H = 2h``) and ``s = max(run.neighbour_skin, HALO_SKIN)``,
and, with the relative list test (:attr:`Exchange.RELATIVE_LISTS`), at least the largest displacement that
test allows plus :attr:`Exchange.HALO_MARGIN` (:func:`relative_halo_skin`: 0.725 + 0.1 at the default skin
0.15).  Ghost sets stay valid while no two particles together moved more than ``s r_c`` since the last
migration; before every step :meth:`Exchange.before_step` checks the global maximum displacement (plus
twice the last step's ``v_max dt`` as a margin) and migrates when that is reached, and also when some
rank's neighbour list is about to be rebuilt (:meth:`Exchange._list_due`): a migration drops the lists, so
migrating at a rebuild the serial run makes anyway keeps the ranks' list builds at the serial count.

Lists.  The first local lists are built by :meth:`Exchange.distribute`, before the time loop (as a serial
run builds its first in ``initialise``), and every list a rank builds has the ghosts' rows emptied
(:meth:`Exchange.local_list`): a ghost's rates are never used, so the pair loops evaluate the serial pairs.
A list is reused as in a serial run (``Simulation._list_valid``: the classic rule, then the relative test of
:mod:`sphframe.neighbours.validity`), each rank testing its own rows, owned and ghosts: every pair with an
owned side closer than ``r_c`` has both particles on the rank while the halo is valid, and the test covers
every pair of the rank's rows.  The ranks decide together at the step top whether to migrate: each rank's
prediction for its lists (the classic rule, then the relative test at a cut-off widened by the step's
drift) travels in the step-top ``Allreduce`` (a global OR), and all ranks migrate, re-select their
halos and rebuild when one of them expects a rebuild.  A prediction that errs (a list that fails at the
evaluation after the step top kept it) costs that rank a local rebuild, never a wrong pair.  A list the
step top's test kept is not tested again at the evaluation while no particle has moved more than the
widening since (:meth:`Exchange.list_kept`), so a rank runs the test once per step, as a serial run.

Migration.  Each owner computes its particles' new owners (rebalancing the slabs first when the
imbalance exceeds :attr:`Exchange.REBALANCE`) and the ranks that need them as ghosts, and sends the
rows (every per-particle field, with the global id) with one ``alltoall``.  Solid boundaries (walls) are
particles like the fluid: each rank keeps its own contiguous run of their global ids and the boundary's
per-particle arrays are cut to it.

Reductions.  The adaptive time step uses the global maxima of ``|v|``, ``c``, ``|dv/dt|`` and each
operation's diffusivity and the global minimum of each operation's own limit (``Allreduce``), over
owned particles only, so ``dt`` is the serial one exactly; they travel in the one ``Allreduce`` of the
step top that also carries the migration check's maximum displacement and speed (computed through the
owned indices by :mod:`.kernels`, without copying the rows).  The blow-up guard runs on each rank's owned
particles (through the index array; the serial checks run on copies of the owned rows only to name a
failure), the outcomes are ``allgather``-ed, and every rank raises the same error, naming the particle
by its global id.  The total energy is a global sum (for the energy-drift guard).

Reference for the scheme: the ghost/halo decomposition of parallel particle codes, e.g. S. Plimpton,
"Fast parallel algorithms for short-range molecular dynamics", J. Comput. Phys. 117 (1995) 1-19.
"""
from __future__ import annotations

import copy
import math
import re
import time as _time
from collections.abc import Mapping

import numpy as np

from ..errors import SimulationError
from ..neighbours.validity import SIDE_FACTOR, list_still_valid
from .decomposition import RCB, Slabs, slab_axis
from .gather import gather_full
from .kernels import (merge_rows, owned_all_finite, owned_list_displacement, owned_max, owned_max_norm,
                      owned_half_list, owned_max_norm2, owned_min_max, owned_rows_list,
                      owned_step_top)


def relative_halo_skin(skin: float) -> float:
    """The largest displacement, as a fraction of the cut-off ``r_c``, that any particle can have made since
    a list's build while :func:`~sphframe.neighbours.validity.list_still_valid` still passes: its part (a)
    needs ``2 max|d| < a - r_c`` with cells of side ``a = SIDE_FACTOR r_list`` and ``r_list = r_c (1 + skin)``,
    so ``2 max|d| < r_c (SIDE_FACTOR (1 + skin) - 1)`` (0.725 r_c at the default skin 0.15).  A halo skin
    ``s`` keeps the ghost sets valid while ``2 max|d| < s r_c`` (the classic argument: a particle farther than
    ``W = r_c (1 + s)`` at the migration is still farther than ``r_c``), so with ``s`` at least this value the
    halo never asks for a migration before the lists' own test does."""
    return SIDE_FACTOR * (1.0 + skin) - 1.0


def make_decomposition(sim, size):
    """The decomposition ``run.decomposition`` names: ``slabs`` (default) along the longest axis, or
    ``rcb`` (recursive coordinate bisection), for the full positions of ``sim``; not yet fitted."""
    kind = getattr(sim.scenario.run, "decomposition", "slabs")
    if kind == "rcb":
        return RCB(size, sim._lo, sim._hi, sim._pmask)
    axis = slab_axis(sim.fields["x"], sim._lo, sim._hi, sim._pmask)
    return Slabs(size, axis, sim._lo[axis], sim._hi[axis], bool(sim._pmask[axis]))


class OwnedView(Mapping):
    """The owned rows of each per-particle field (copied on first access), other fields as they are.

    With ``buffers`` (a dict kept by the :class:`Exchange` until the local particle set changes) the
    rows are gathered into the same preallocated array of each field every time (``np.take(out=)``)
    instead of a fresh ``a[own]``: benchmarks/mpi_profile.py measured the fresh copies at 6.5 ms per
    step on a 52 000-particle rank.  A view's arrays are valid until the next view of the same fields."""

    def __init__(self, fields, own, n, buffers=None):
        self._f, self._own, self._n, self._c = fields, own, n, {}
        self._b = buffers

    def __getitem__(self, k):
        if k not in self._c:
            a = self._f[k]
            if a.ndim and a.shape[0] == self._n:
                if self._b is None:
                    a = a[self._own]
                else:
                    buf = self._b.get(k)
                    if buf is None or buf.dtype != a.dtype or buf.shape[1:] != a.shape[1:]:
                        buf = self._b[k] = np.empty((len(self._own),) + a.shape[1:], a.dtype)
                    a = np.take(a, self._own, axis=0, out=buf)
            self._c[k] = a
        return self._c[k]

    def __iter__(self):
        return iter(self._f)

    def __len__(self):
        return len(self._f)


class _Proxy:
    """The simulation seen through other fields / particle count (everything else delegated)."""

    def __init__(self, sim, fields, n, **extra):
        self.__dict__.update(_sim=sim, fields=fields, n=n, **extra)

    def __getattr__(self, name):
        return getattr(self._sim, name)


class Exchange:
    """The parallel machinery a :class:`~sphframe.simulation.Simulation` calls (``sim.exchange``)."""

    #: rebalance the slabs when max_r n_r / mean - 1 exceeds this (checked at every migration)
    REBALANCE = 0.1
    #: the least halo skin, as a fraction of the largest cut-off
    HALO_SKIN = 0.25
    #: reuse the neighbour lists while the relative displacements allow it (Simulation._list_valid, on
    #: each rank's owned and ghost rows; :meth:`_list_due`); False: the classic rule only (as before)
    RELATIVE_LISTS = True
    #: with the relative test: the halo skin is the largest displacement that test can allow
    #: (:func:`relative_halo_skin`) plus this margin (the drift between a migration and the list's build,
    #: the criterion's ``2 v_max dt``), as a fraction of the largest cut-off
    HALO_MARGIN = 0.1

    def __init__(self, comm, sim):
        from mpi4py import MPI

        self.MPI, self.comm, self.rank, self.size = MPI, comm, comm.rank, comm.size
        self.N, self.dim = sim.n, sim.dim
        self.per_particle = [k for k, a in sim.fields.items() if a.ndim and a.shape[0] == self.N]
        cuts = [lp.cutoff for lp in sim.loops if lp.is_pair]
        if any(b.count for b in sim.boundaries):
            cuts.append(float(sim.kernel.support))
        self.cutoff = max(cuts) if cuts else float(sim.kernel.support)
        self.relative_lists = bool(self.RELATIVE_LISTS and sim.RELATIVE_LIST_TEST and sim.skin > 0.0)
        self.skin = max(float(sim.skin), self.HALO_SKIN)
        if self.relative_lists:
            self.skin = max(self.skin, relative_halo_skin(float(sim.skin)) + self.HALO_MARGIN)
        self.width = self.cutoff * (1.0 + self.skin)
        self._loop_fields(sim)
        self._walls = [(b, copy.copy(b)) for b in sim.boundaries if b.count]
        self._box, self._pmask = sim._box, sim._pmask
        self._token, self._kept = 0, None  # the step tops, and the last one's kept lists (list_kept)
        self.stats = {"halo_exchanges": 0, "halo_messages": 0, "halo_bytes": 0, "halo_time_s": 0.0,
                      "migrations": 0, "migration_time_s": 0.0, "rebalances": 0, "ghosts": 0}

    def _loop_fields(self, sim) -> None:
        """Per loop: the changing fields it reads (``pre``), and per solid boundary what it writes (``post``)."""
        writes_of = {}
        for op in sim.ops:
            writes_of.setdefault(op.name, set()).update(op.writes)
        prepares = set().union(*(set(getattr(b, "prepares", ())) for b in sim.boundaries)) if sim.boundaries else set()
        dynamic = {"x"} | {s for s, _ in sim.evolved} | {r for _, r in sim.evolved} | prepares
        dynamic |= set().union(*(set(op.writes) for op in sim.ops)) if sim.ops else set()
        self.dynamic = dynamic
        self.pre, self.post = [], []
        for lp in sim.loops:
            written = set().union(*(writes_of.get(n, set()) for n in lp.op_names)) if lp.op_names else set()
            reads = [f for f in lp.field_names if f not in written and f in dynamic and f != "x"]
            names = ["x"] + reads if lp.is_pair else []
            post = {}
            for b, _ in lp.before:
                bp = [f for f in getattr(b, "prepares", ()) if f in sim.fields]
                names += [f for f in bp if f not in names]
                post[id(b)] = bp
            self.pre.append(names)
            self.post.append(post)

    # -- layout ------------------------------------------------------------------------------
    def distribute(self, sim) -> None:
        """Cut the full (replicated) arrays of ``sim`` down to this rank's owned particles and ghosts."""
        x = sim.fields["x"]
        self.decomp = make_decomposition(sim, self.size)
        self.decomp.fit_exact(x)
        owner = self.decomp.owner(x)
        keep = np.flatnonzero((owner == self.rank) | self.decomp.near(x, self.rank, self.width))
        rows = {k: sim.fields[k][keep] for k in self.per_particle}
        self._install(sim, keep.astype(np.int64), owner[keep], rows)
        sim.exchange = self
        # the lists of the local set, before the time loop (a serial run builds its first list in
        # ``initialise``, outside the loop too; the full set's list was dropped by _install)
        for cut, half in sorted({(lp.cutoff, sim.half_list(lp)) for lp in sim.loops if lp.is_pair}):
            sim.neighbours(cut, half)  # the lists the loops read (half lists for the symmetric variants)
        # what every rank counted on the full set before (the same everywhere): counted once globally
        self._builds0, self._pairs0 = sim.list_builds, sim.stats.pair_interactions

    def _install(self, sim, gid, owner, rows) -> None:
        """Make ``rows`` (ordered by ``gid``) the simulation's fields; the halo plan; the boundaries' slices."""
        self.gid, self.owner = gid, owner
        self._is_owned = owner == self.rank
        self.own = np.flatnonzero(self._is_owned)
        self._obuf = {}  # the owned-row buffers of OwnedView (this particle set)
        self._hbuf = {}  # the halo exchange's send / receive buffers (this particle set)
        self._top = None  # the step-top global maxima (before_step -> time_step)
        for k in self.per_particle:
            sim.fields[k] = np.ascontiguousarray(rows[k])
        sim.n = len(gid)
        sim._lists.clear()
        x = sim.fields["x"]
        xo = x[self.own]
        self._x0 = xo
        u = self.decomp.coords(xo)
        self.send = {}
        for q in range(self.size):
            if q != self.rank:
                m = self.decomp.near(xo, q, self.width, u=u)
                if m.any():
                    self.send[q] = self.own[m]
        present = np.flatnonzero(np.bincount(owner, minlength=self.size))
        self.recv = {int(q): np.flatnonzero(owner == q) for q in present if q != self.rank}
        self.stats["ghosts"] = int(len(gid) - len(self.own))
        for b, pristine in self._walls:
            self._cut_boundary(b, pristine, gid)

    def _cut_boundary(self, b, pristine, gid) -> None:
        """Give boundary ``b`` this rank's part of ``pristine``: its run of global ids and per-particle arrays."""
        off, cnt = pristine.offset, pristine.count
        j0, j1 = int(np.searchsorted(gid, off)), int(np.searchsorted(gid, off + cnt))
        sel = gid[j0:j1] - off

        def cut(v):
            if isinstance(v, np.ndarray) and v.ndim:
                if v.shape[0] == cnt:
                    return v[sel]
                if v.shape[0] == self.N:
                    return v[gid]
            if isinstance(v, dict) and v and all(isinstance(a, np.ndarray) for a in v.values()):
                return {k: cut(a) for k, a in v.items()}
            return v

        for name, v in vars(pristine).items():
            if name != "force":  # the force of the last evaluation (global: Exchange.wall_force) is kept
                setattr(b, name, cut(v))
        b.offset, b.count = j0, j1 - j0
        if isinstance(getattr(b, "_fluid_rows", None), np.ndarray) and isinstance(getattr(b, "_solid", None), np.ndarray):
            # solid_wall's rows of the fluid (an index array into the full set, of neither length above):
            # this rank's, from its cut solid mask (the penetration push moves these rows)
            b._fluid_rows = np.nonzero(~b._solid)[0]

    def local_list(self, start, idx, half=False):
        """Called by ``Simulation.neighbours`` on every new list; returns ``(start, idx, accounted)``.
        A full list: the rows of the ghosts emptied (their rates are never used: a ghost's fields are the
        owner's, sent before every loop that reads them), so the pair loops evaluate the owned particles'
        pairs only, the serial pair count.  A half list (j > i, the symmetric loops): every pair with an
        owned side kept, whichever row holds it (the pair (ghost k, owned i), k < i, sits in the ghost's
        row), and the pairs of two ghosts dropped.  ``accounted``: the ordered pairs (i, j) with i owned,
        so that the ranks' counts add up to the serial one."""
        if half:
            start, idx, both = owned_half_list(start, idx, self._is_owned)
            return start, idx, int(start[-1]) + both
        start, idx = owned_rows_list(start, idx, self._is_owned)
        return start, idx, int(start[-1])

    # -- halo ----------------------------------------------------------------------------------
    def _halo_plan(self, f, names):
        """Per field its width, and per peer one contiguous send / receive buffer in which each field's rows
        form a contiguous block (so that ``np.take(out=)`` gathers straight into it), kept for this set."""
        key = tuple(names)
        plan = self._hbuf.get(key)
        if plan is None:
            widths = [int(np.prod(f[k].shape[1:])) for k in names]
            cols = sum(widths)
            send = {q: np.empty(len(idx) * cols) for q, idx in self.send.items()}
            recv = {q: np.empty(len(idx) * cols) for q, idx in self.recv.items()}
            plan = self._hbuf[key] = (widths, send, recv)
        return plan

    def _exchange(self, sim, names) -> None:
        """Owners send ``names`` of the particles that are ghosts elsewhere; ghosts receive them."""
        if not names or (not self.send and not self.recv):
            return
        t0 = _time.perf_counter()
        MPI, f = self.MPI, sim.fields
        widths, sbuf, rbuf = self._halo_plan(f, names)
        reqs = []
        for q, buf in rbuf.items():
            reqs.append(self.comm.Irecv(buf, source=q, tag=7))
        for q, idx in self.send.items():
            buf, c, n = sbuf[q], 0, len(idx)
            for k, w in zip(names, widths):
                a = f[k].reshape(f[k].shape[0], w)
                np.take(a if a.dtype == buf.dtype else a.astype(buf.dtype), idx, axis=0,
                        out=buf[c:c + n * w].reshape(n, w), mode="clip")
                c += n * w
            reqs.append(self.comm.Isend(buf, dest=q, tag=7))
            self.stats["halo_bytes"] += buf.nbytes
        MPI.Request.Waitall(reqs)
        for q, buf in rbuf.items():
            idx = self.recv[q]
            c, n = 0, len(idx)
            for k, w in zip(names, widths):
                a = f[k]
                a[idx] = buf[c:c + n * w].reshape((n,) + a.shape[1:]).astype(a.dtype, copy=False)
                c += n * w
        self.stats["halo_exchanges"] += 1
        self.stats["halo_messages"] += len(self.send)
        self.stats["halo_time_s"] += _time.perf_counter() - t0

    def before_loop(self, sim, k: int) -> None:
        """Called by ``Simulation.evaluate`` before loop ``k`` (and before its boundaries' ``prepare``)."""
        self._exchange(sim, self.pre[k])

    def after_prepare(self, sim, k: int, b) -> None:
        """Called after boundary ``b`` set its particles' values for loop ``k``: send those to the ghosts."""
        self._exchange(sim, self.post[k].get(id(b), []))

    # -- migration -----------------------------------------------------------------------------
    def before_step(self, sim, backup: dict) -> dict:
        """Called at the top of every step: migrate when the ghost sets may run out; returns ``backup``
        (the run's copy of the state before a step), re-allocated when the local particle set changed.

        The one ``Allreduce`` of the step top also carries the maxima of :meth:`time_step` (the state
        does not change between here and the time step, and a migration only moves owned rows between
        ranks, so the global maxima are the same after it): one collective per step instead of two."""
        MPI = self.MPI
        f = sim.fields
        x = f["x"]
        dt = sim.dt or 0.0
        self._token += 1  # a new step top: the lists kept by the last one (list_kept) are tested again
        # (keyed by the cut-off, or ("half", cut-off) for the symmetric loops' lists: c.cutoff is the cut-off)
        lists = [(c.cutoff, c) for c in sim._lists.values() if c.radius > c.cutoff and c.x0.shape == x.shape]
        first = lists[0][1].x0 if lists and self.ALIGN_MIGRATION else x
        disp, vmax, dl = owned_step_top(x, self._x0, first, f["v"], self.own, sim._box, sim._pmask)
        vals = [disp, vmax, self._list_due(sim, lists, dl, vmax * dt) if self.ALIGN_MIGRATION else 0.0]
        fixed = sim.integrator.params.dt.fixed is not None
        if not fixed:
            vals += self._step_values(sim, vmax)
        d = np.array(vals, float)
        self.comm.Allreduce(MPI.IN_PLACE, d, op=MPI.MAX)
        self._top = None if fixed else (sim.step, d[3:])
        if 2.0 * (d[0] + 2.0 * d[1] * dt) < self.skin * self.cutoff and not d[2] >= 1.0:
            return backup
        self.migrate(sim)
        self._top = None if fixed else (sim.step, d[3:])  # _install reset it; the maxima still hold
        return {k: sim.fields[k].copy() for k in backup}

    #: migrate also when some rank's neighbour list is about to be rebuilt (:meth:`_list_due`)
    ALIGN_MIGRATION = True
    #: the prediction's margin: this many times the last step's ``v_max dt`` of drift before the evaluation
    LIST_MARGIN = 1.25

    def _list_due(self, sim, lists, d0, vdt) -> float:
        """How close this rank's neighbour lists are to their rebuild at this step's evaluation:
        ``max 2 (d + LIST_MARGIN v_max dt) / (radius - cutoff)`` over the cached lists, with ``d`` the owned
        particles' displacement since the list's build (>= 1: due); where that classic rule says due and
        :attr:`relative_lists` is on, the relative test of :func:`~sphframe.neighbours.validity.list_still_valid`
        on the rank's rows decides instead (:attr:`RELATIVE_VALID` if it keeps the list, else 1).

        A migration drops the lists, so its rebuild comes on top of the lists' own rebuilds unless the two
        coincide: migrating at the step whose evaluation would rebuild a list anyway (all ranks together:
        the value travels in the step-top ``Allreduce``) makes every migration's rebuild one the serial run
        makes too.  The halo criterion stays in force on its own (the ghost sets' validity never depends on
        this prediction).  ``lists``: the cached lists ``(cutoff, list)`` with a skin; ``d0``: the displacement
        since the first one's build (computed in the step-top pass)."""
        best = 0.0
        x = sim.fields["x"]
        for k, (cut, c) in enumerate(lists):
            d = d0 if k == 0 else owned_list_displacement(x, c.x0, self.own, sim._box, sim._pmask)
            due = 2.0 * (d + self.LIST_MARGIN * vdt) / (c.radius - cut)
            if due >= 1.0 and self.relative_lists:
                # the relative test of Simulation._list_valid on this rank's rows (owned and ghosts; the
                # ghosts' positions are those of the last halo exchange, drifted since), at the cut-off
                # widened by twice the predicted drift: a pair that comes closer than ``cut`` by the
                # evaluation is closer than that now
                margin = self.LIST_MARGIN * vdt
                if list_still_valid(x, c.x0, sim._box, sim._pmask, cut + 2.0 * margin, c.radius):
                    due = self.RELATIVE_VALID
                    self._keep(c, x, margin)
                else:
                    due = 1.0
            best = max(best, due)
        return best

    def _keep(self, c, x, margin) -> None:
        """Remember that list ``c`` passed the relative test at the step top's positions ``x`` with the cut-off
        widened by ``2 margin`` (for :meth:`list_kept`); the positions are copied once per step."""
        if self._kept is None or self._kept[0] != self._token:
            buf = self.__dict__.get("_x_top")
            if buf is None or buf.shape != x.shape:
                buf = self._x_top = np.empty_like(x)
            np.copyto(buf, x)
            self._kept = (self._token, buf, margin)
        c.kept_at = self._token

    def list_kept(self, c, x) -> bool:
        """Called by ``Simulation._list_valid`` on ranks: whether this step top's relative test already shows
        that list ``c`` holds every pair closer than its cut-off at positions ``x``: it passed at the step top
        with the cut-off widened by ``2 margin``, and no particle has moved more than ``margin`` since (a pair
        closer than the cut-off now was closer than that then).  Saves the test's second pass per step;
        ``False`` leaves the decision to the test itself."""
        k = self._kept
        if k is None or getattr(c, "kept_at", None) != k[0] or k[1].shape != x.shape:
            return False
        from ..simulation import _max_displacement

        return _max_displacement(x, k[1], self._box, self._pmask) <= k[2]

    #: what :meth:`_list_due` reports for a list the relative test keeps (below 1: not due)
    RELATIVE_VALID = 0.5

    def migrate(self, sim) -> None:
        """Send every owned particle to its new owner and to the ranks that need it as a ghost."""
        t0 = _time.perf_counter()
        f = sim.fields
        xo = f["x"][self.own]
        u = self.decomp.coords(xo)
        new_owner = self.decomp.owner(xo, u=u)
        counts = np.bincount(new_owner, minlength=self.size).astype(np.int64)
        self.comm.Allreduce(self.MPI.IN_PLACE, counts, op=self.MPI.SUM)  # what each rank would own now
        if counts.max() > (1.0 + self.REBALANCE) * counts.mean():
            self.decomp.fit_histogram(self.comm, xo)
            self.stats["rebalances"] += 1
            new_owner = self.decomp.owner(xo, u=u)
        out, keep, keep_owner = [], self.own[:0], new_owner[:0]
        for q in range(self.size):
            sel = (new_owner == q) | self.decomp.near(xo, q, self.width, u=u)
            rows = self.own[sel]
            if q == self.rank:  # what this rank keeps does not travel (nor is it pickled or copied twice)
                keep, keep_owner = rows, new_owner[sel]
                out.append(None)
            else:
                out.append((self.gid[rows], new_owner[sel], {k: f[k][rows] for k in self.per_particle})
                           if len(rows) else None)
        got = [g for g in self.comm.alltoall(out) if g is not None]
        # the new local set: the kept rows (in global-id order already) merged with what arrived
        gid = np.concatenate([self.gid[keep]] + [g[0] for g in got])
        order = np.argsort(gid, kind="stable")
        owner = np.concatenate([keep_owner] + [g[1] for g in got])[order]
        rows = {}
        for k in self.per_particle:
            a = f[k]
            b = np.concatenate([g[2][k] for g in got]) if got else a[:0]
            r = np.empty((len(order),) + a.shape[1:], a.dtype)
            w = int(np.prod(a.shape[1:]))
            merge_rows(r.reshape(len(order), w), a.reshape(a.shape[0], w), keep, b.reshape(len(b), w), order, len(keep))
            rows[k] = r
        self._install(sim, gid[order], owner, rows)
        self.stats["migrations"] += 1
        self.stats["migration_time_s"] += _time.perf_counter() - t0

    # -- reductions ----------------------------------------------------------------------------
    def owned(self, sim) -> OwnedView:
        return OwnedView(sim.fields, self.own, sim.n, self._obuf)

    def _step_values(self, sim, vmax) -> list:
        """This rank's part of the time-step maxima: ``|v|`` (given), ``c``, ``|dv/dt|``, then per
        operation its diffusivity and minus its own limit (so that every entry is a maximum)."""
        own, full = self.own, sim.fields
        c = float(owned_max(full["c"].reshape(-1), own)) if "c" in full and len(own) else 0.0
        vals = [vmax, c, owned_max_norm(full["dvdt"].reshape(full["dvdt"].shape[0], -1), own)]
        f = self.owned(sim)  # the operations' own criteria read the owned rows they need (copied on access)
        for op in sim.ops:
            vals.append(float(op.max_diffusivity(f) or 0.0))
            t = op.max_time_step(f, sim.context)
            vals.append(-float(t) if t else -math.inf)
        return vals

    def time_step(self, sim) -> float:
        """The adaptive time step of ``Simulation.time_step`` from global maxima: the serial value exactly
        (the maxima of this step's :meth:`before_step` reduction, else one ``Allreduce`` of its own)."""
        from ..simulation import _max_norm, adaptive_step

        MPI = self.MPI
        ts = sim.integrator.params.dt
        if ts.fixed is not None:
            return ts.fixed
        top, self._top = self._top, None
        if top is not None and top[0] == sim.step:
            g = top[1]
        else:
            vmax = _max_norm(np.ascontiguousarray(self.owned(sim)["v"]))
            g = np.array(self._step_values(sim, vmax), float)
            self.comm.Allreduce(MPI.IN_PLACE, g, op=MPI.MAX)
        vmax, cmax, amax = g[0], g[1], g[2]
        per_op = []
        for k in range(len(sim.ops)):
            t = -g[4 + 2 * k]
            per_op.append((g[3 + 2 * k], t if math.isfinite(t) else None))
        return adaptive_step(ts, sim.kernel.h, vmax, cmax, amax, per_op, sim.step, sim.time)

    def total_energy(self, sim) -> float:
        """Global sum m (|v|^2 / 2 + U) over owned particles (``Allreduce``)."""
        f = self.owned(sim)
        e = np.array([0.5 * float(np.sum(f["m"] * np.sum(f["v"] * f["v"], axis=1)))
                      + (float(np.sum(f["m"] * f["U"])) if "U" in f else 0.0)])
        self.comm.Allreduce(self.MPI.IN_PLACE, e, op=self.MPI.SUM)
        return float(e[0])

    def wall_force(self, b, rows) -> np.ndarray:
        """The sum over all ranks of ``rows`` (per-particle vectors of boundary ``b``'s local slice) over the
        rows this rank owns: ``SolidWall.force`` on ranks (one ``Allreduce``; collective: every rank calls it
        at every evaluation, ``Simulation._solid`` being the same list everywhere).  Each rank adds its own
        rows, then the ranks' sums are added: the serial sum in another order (equal to rounding, about
        1e-16 of the summed magnitudes; the same value on every rank)."""
        own = self._is_owned[b.offset:b.offset + b.count]
        s = np.ascontiguousarray(np.sum(rows[own], axis=0), dtype=float)
        self.comm.Allreduce(self.MPI.IN_PLACE, s, op=self.MPI.SUM)
        return s

    def check_finite(self, sim) -> None:
        """The blow-up guard on every rank's owned particles; one failure stops all ranks with the same
        error, naming the particle by its global id (the failing particle with the lowest id wins)."""
        from ..simulation import Simulation

        needs_e = getattr(sim.scenario.run, "max_energy_drift", None) is not None and sim._E0 is not None
        e = self.total_energy(sim) if needs_e else None
        mine = None
        try:
            if needs_e or not self._guard_passes(sim):  # else every check passes: no copies of the rows
                view = _Proxy(sim, self.owned(sim), len(self.own), exchange=None, total_energy=lambda *a, **k: e)
                Simulation._check_state(view)  # the checks themselves (no reordering on ranks)
        except SimulationError as exc:
            gid = None
            msg = exc.message
            if exc.particle is not None:
                gid = int(self.gid[self.own[int(exc.particle)]])
                msg = re.sub(rf"\bparticle {int(exc.particle)}\b", f"particle {gid}", msg)
                msg += f" (global particle id {gid}, owned by rank {self.rank})"
            mine = (-1 if gid is None else gid, msg, exc.quantity)
        got = [g for g in self.comm.allgather(mine) if g is not None]
        if got:
            gid, msg, q = min(got, key=lambda g: g[0])
            raise SimulationError(msg, step=sim.step, time=sim.time, particle=None if gid < 0 else gid, quantity=q)

    def deepest_inside(self, phi, rows, limit, x):
        """``SolidWall``'s ``penetration: error`` on ranks (collective: every rank calls it at every drift,
        the boundaries being the same everywhere): of the owned ones among the local fluid rows ``rows``
        whose signed distance ``phi`` to the solid is below ``limit``, the deepest over all ranks, the
        lowest global id among equal depths (what the serial ``argmin`` in id order names).  Returns
        ``(global id, phi, count over all ranks, position, note)``, the same on every rank, so that every
        rank raises the same error (as :meth:`check_finite`; the note names the owner), or ``None``."""
        bad = self._is_owned[rows] & (phi < limit)
        mine = None
        if bad.any():
            k = np.flatnonzero(bad)
            p = phi[k]
            k = k[p == p.min()]
            gids = self.gid[rows[k]]
            j = int(np.argmin(gids))
            mine = (float(phi[k[j]]), int(gids[j]), int(bad.sum()), np.array(x[rows[k[j]]]))
        got = [(g, r) for r, g in enumerate(self.comm.allgather(mine)) if g is not None]
        if not got:
            return None
        (depth, gid, _, xi), rank = min(got, key=lambda t: (t[0][0], t[0][1]))
        count = sum(g[2] for g, _ in got)
        return gid, depth, count, xi, f" (global particle id {gid}, owned by rank {rank})"

    def _guard_passes(self, sim) -> bool:
        """Whether every check of ``Simulation._check_state`` passes on the owned rows, read through the
        index array (no copies): finite guarded fields, density above 0 and below the equation of state's
        bound, temperature above ``run.min_temperature`` (with an energy equation), speed within the limits.
        Conservative: ``True`` only when ``_check_state`` on the owned rows raises nothing (the energy drift,
        a global sum, is left to it); on ``False`` the caller runs ``_check_state`` itself, which names the
        failure."""
        f, own = sim.fields, self.own
        names = self.__dict__.get("_guard_names")
        if names is None:
            names = self._guard_names = list(dict.fromkeys(["x", "v"] + [s for s, _ in sim.evolved]
                                                           + [r for _, r in sim.evolved]))
        for name in names:
            a = f[name]
            if a.size and not owned_all_finite(a.reshape(a.shape[0], -1), own):
                return False
        if "rho" in f and len(own):
            lo, hi = owned_min_max(f["rho"].reshape(-1), own)
            if not lo > 0.0 or (sim._density_limit is not None and not hi < sim._density_limit):
                return False
        tmin = getattr(sim.scenario.run, "min_temperature", 0.0)
        if tmin is not None and sim._energy_equation and "T" in f and len(own):
            lo, _ = owned_min_max(f["T"].reshape(-1), own)
            if not lo > float(tmin):
                return False
        lim, g = sim._speed_limit, sim._speed_growth_limit
        if len(own) and (lim or g):
            s2 = owned_max_norm2(f["v"], own)
            if (lim and s2 > lim ** 2) or (g and s2 > g * g):
                return False
        return True

    # -- output --------------------------------------------------------------------------------
    def gather(self, sim, names) -> dict | None:
        """The full arrays of ``names`` in global-id order on rank 0 (``None`` elsewhere): the owned rows
        of every per-particle field as numpy buffers (``Gatherv``, :func:`~sphframe.parallel.gather.gather_full`;
        before, one pickled ``gather`` of a dict per rank: ``benchmarks/mpi_gather.py``); other fields as they are."""
        f = sim.fields
        per = [k for k in names if f[k].ndim and k in self.per_particle]
        view = self.owned(sim)  # the owned rows, gathered into kept buffers
        full = gather_full(self.comm, self.gid[self.own], {k: view[k] for k in per}, self.N, root=0)
        if full is None:
            return None
        return {k: full[k] if k in full else f[k] for k in names}

    def global_stats(self, sim):
        """The run statistics over all ranks: the sums of the counters (the pairs every rank evaluated on
        the full set before :meth:`distribute` counted once: the serial count), the slowest rank's times."""
        st = copy.copy(sim.stats)
        p0 = getattr(self, "_pairs0", 0)
        a = np.array([st.pair_interactions, st.wall_time, st.loop_time], float)
        s = np.array([st.pair_interactions - p0], np.int64)
        self.comm.Allreduce(self.MPI.IN_PLACE, s, op=self.MPI.SUM)
        self.comm.Allreduce(self.MPI.IN_PLACE, a, op=self.MPI.MAX)
        st.pair_interactions, st.wall_time, st.loop_time = int(s[0]) + p0, float(a[1]), float(a[2])
        return st

    def parallel_attrs(self, sim=None) -> dict:
        """The run's parallel statistics as file attributes (``mpi_*``; collective): ranks, migrations,
        rebalances, halo exchanges, messages and bytes (sums over ranks), halo time (slowest rank),
        ghosts, owned particles and neighbour-list builds since :meth:`distribute` (largest over ranks)."""
        s = self.stats
        builds = sim.list_builds - getattr(self, "_builds0", 0) if sim is not None else 0
        a = np.array([s["halo_messages"], s["halo_bytes"], s["migrations"], s["rebalances"]], float)
        m = np.array([s["halo_time_s"], s["migration_time_s"], s["ghosts"], len(self.own), builds], float)
        self.comm.Allreduce(self.MPI.IN_PLACE, a, op=self.MPI.SUM)
        self.comm.Allreduce(self.MPI.IN_PLACE, m, op=self.MPI.MAX)
        return {"mpi_ranks": self.size, "mpi_decomposition": self.decomp.describe(),
                "mpi_halo_width": self.width, "mpi_halo_exchanges": s["halo_exchanges"],
                "mpi_halo_messages": int(a[0]), "mpi_halo_bytes": float(a[1]),
                "mpi_migrations": s["migrations"], "mpi_rebalances": s["rebalances"],
                "mpi_halo_time_s": round(float(m[0]), 6), "mpi_migration_time_s": round(float(m[1]), 6),
                "mpi_max_ghosts": int(m[2]), "mpi_max_owned": int(m[3]), "mpi_max_list_builds": int(m[4])}

    def global_view(self, sim, full):
        return _Proxy(sim, full, self.N, stats=self.global_stats(sim))

    def finalise(self, sim) -> None:
        """After the run: rank 0 gets the full state back (fields in global-id order, ``n`` = all particles)."""
        full = self.gather(sim, self.per_particle)
        st = self.global_stats(sim)
        self.halo_summary = self.comm.gather(dict(self.stats), root=0)
        if self.rank == 0:
            sim.fields.update(full)
            sim.n = self.N
            sim._lists.clear()
            sim.stats = st
            for b, pristine in self._walls:
                for name, v in vars(pristine).items():
                    if name != "force":  # the last evaluation's (global) force stays
                        setattr(b, name, v)
            sim.exchange = None


class GatheredWriter:
    """A :class:`~sphframe.output.writer.FrameWriter` on rank 0 fed with gathered frames; every rank
    calls it (collectively), in the same order, with the same ``frames`` / ``last_step``."""

    def __init__(self, exchange, writer, probes=None):
        self.ex, self.writer = exchange, writer
        state = None
        if writer is not None:
            samples = writer.probes.samples if writer.probes is not None else None
            state = (list(writer.fields), list(writer.dynamic), writer.frames, writer.last_step, writer.restarted,
                     samples)
        self.fields, self.dynamic, self.frames, self.last_step, self.restarted, samples = exchange.comm.bcast(state,
                                                                                                              root=0)
        #: this rank's probe recorder of the full scene (rank 0: the writer's), sampled collectively
        self.probes = writer.probes if writer is not None else probes
        self._forced_at = None
        self.sampler = None
        if self.probes is not None:
            from .probes import ProbeSampler

            self.probes.samples = samples  # a restart's file fixes it (ProbeRecorder.attach, rank 0)
            self.sampler = ProbeSampler(exchange, self.probes)

    def _on_root(self, fn):
        err = None
        if self.ex.rank == 0:
            try:
                fn()
            except BaseException as exc:  # reported on every rank, raised on rank 0 as it is
                err = exc
        msg = self.ex.comm.bcast(None if err is None else f"{type(err).__name__}: {err}", root=0)
        if err is not None:
            raise err
        if msg is not None:
            from ..output.writer import OutputError

            raise OutputError(f"rank 0 could not write the output ({msg})")

    def write_frame(self, sim) -> None:
        """Gather a frame and write it (collective), as ``FrameWriter.write_frame``: the probes' first sample
        with the first frame of a new run; nothing when the probe buffer forced a frame at this very step."""
        if self._forced_at is not None and self._forced_at == sim.step == self.last_step:
            return
        if self.sampler is not None and self.frames == 0 and not self.restarted and self.probes.last_step != sim.step:
            self.sampler.sample(sim)  # the initial state (rank 0's writer then finds it sampled)
        full = self.ex.gather(sim, self.dynamic)  # the static fields (m, tag) were written with the header
        self._on_root(lambda: self.writer.write_frame(_Proxy(sim, full, self.ex.N)))
        if self.sampler is not None:
            self.sampler.frame_written(sim.step)
        self.frames += 1
        self.last_step = sim.step

    def after_step(self, sim) -> None:
        """``FrameWriter.after_step`` on every rank: sample the probes when due (collective); write a frame
        when their buffer is full before the next one."""
        pr = self.probes
        if pr is None or not pr.due(sim):
            return
        self.sampler.sample(sim)
        if pr.full():
            sim.check_finite()
            self.write_frame(sim)
            self._forced_at = sim.step

    def finish(self, sim, status: str) -> None:
        view = self.ex.global_view(sim, None)
        attrs = self.ex.parallel_attrs(sim)
        if self.sampler is not None and self.ex.rank == 0:  # the rows the probe samples gathered to rank 0
            st = self.sampler.stats
            attrs.update(mpi_probe_samples=st["samples"],
                         mpi_probe_rows_per_sample=round(st["rows"] / max(st["samples"], 1), 1))

        def done():
            from ..output.writer import set_attrs

            if self.writer.ds is not None and self.writer.broken is None:
                self.writer._guard(set_attrs, self.writer.ds, attrs)
            self.writer.finish(view, status)

        self._on_root(done)

    def close(self, status=None):
        if self.writer is not None:
            self.writer.close(status)
