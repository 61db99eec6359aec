"""A built simulation: allocated fields, compiled loops, the time loop.

Built by :func:`sphframe.scenario.build.build_simulation` from a validated scenario.  It reports
what it compiled (:attr:`Simulation.compiled_terms`, :attr:`Simulation.loop_source`) and what it
allocated (:attr:`Simulation.allocated_fields`).
"""
from __future__ import annotations

import contextlib
import math
import time as _time
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import njit, prange

from .compile.flags import JIT, PARALLEL
from .compile import runtime as _runtime
from .compile import rowwise as _rowwise
from .compile.runtime import available_threads, symmetric_enabled as _symmetric_enabled
from .errors import SimulationError
from .interrupt import check as _interrupt_check
from .neighbours.cell_list import INDEX_DTYPE, build_neighbour_list
from .neighbours.order import cell_order, inverse_permutation
from .neighbours.validity import list_still_valid


@njit(**PARALLEL)
def _max_norm_par(a):
    n = a.shape[0]
    best = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for d in range(a.shape[1]):
            s += a[i, d] * a[i, d]
        best[i] = s
    return math.sqrt(best.max()) if n else 0.0


@njit(**JIT)
def _max_norm_ser(a):
    """:func:`_max_norm_par` on one thread, without the temporary array: the same value, NaN rows
    included (numba's ``max`` keeps an entry only if it is larger, so NaN rows are passed over)."""
    if a.shape[0] == 0:
        return 0.0
    best = -np.inf
    for i in range(a.shape[0]):
        s = 0.0
        for d in range(a.shape[1]):
            s += a[i, d] * a[i, d]
        if s > best:
            best = s
    return math.sqrt(best)


@njit(**PARALLEL)
def _max_displacement_par(x, x0, box, periodic):
    n = x.shape[0]
    best = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for d in range(x.shape[1]):
            e = x[i, d] - x0[i, d]
            if periodic[d] and abs(e) > 0.5 * box[d]:  # |e| <= L/2: rint(e/L) is (+-)0, e unchanged
                e -= box[d] * np.rint(e / box[d])
            s += e * e
        best[i] = s
    return math.sqrt(best.max()) if n else 0.0


@njit(**JIT)
def _max_displacement_ser(x, x0, box, periodic):
    """:func:`_max_displacement_par` on one thread, without the temporary array (the same value, as
    :func:`_max_norm_ser`).  Both take the minimum image only where ``|e| > L/2``: below, ``rint(e/L)``
    is a zero (``e/L`` is at most 0.5 in magnitude, which rounds to even) and ``e - L * (+-0)`` is ``e``
    up to the sign of a zero, which ``e * e`` drops: the same value without a division per entry."""
    if x.shape[0] == 0:
        return 0.0
    best = -np.inf
    for i in range(x.shape[0]):
        s = 0.0
        for d in range(x.shape[1]):
            e = x[i, d] - x0[i, d]
            if periodic[d] and abs(e) > 0.5 * box[d]:  # as in _max_displacement_par: no division
                e -= box[d] * np.rint(e / box[d])
            s += e * e
        if s > best:
            best = s
    return math.sqrt(best)


#: below this many particles the reductions of the step (time step, list check) run serially
PARALLEL_REDUCTION_MIN = 32768


def _nonfinite_threaded(fields, names, n):
    """The guard's scan for non-finite values in one threaded pass over all of ``names``
    (:func:`sphframe.compile.rowwise.first_nonfinite_fields`): ``(name, row)`` of the first non-finite entry
    (``(None, -1)`` if none), the answer of the serial scan field by field; ``None`` where the serial scan
    runs: one thread, fewer than :data:`PARALLEL_REDUCTION_MIN` particles, or a field not float64."""
    t = _runtime.threads()
    if t == 1 or n < PARALLEL_REDUCTION_MIN:
        return None
    arrays = [_rowwise.rows_2d(fields[k]) for k in names]
    if not arrays or not _rowwise.threaded_ok(arrays) or any(a.shape[0] != n for a in arrays):
        return None
    f, i = _rowwise.first_nonfinite_fields(tuple(arrays), t)
    return (names[f], int(i)) if f >= 0 else (None, -1)


def _copy_backup(backup, fields, n):
    """The step's backup copies ``np.copyto(backup[k], fields[k])``, in one threaded pass
    (:func:`sphframe.compile.rowwise.copy_fields`) on several threads from :data:`PARALLEL_REDUCTION_MIN`
    particles (float64 C-contiguous fields of the backup's shapes; else ``np.copyto``)."""
    if backup and n >= PARALLEL_REDUCTION_MIN and _runtime.threads() > 1:
        src = [fields[k] for k in backup]
        dst = list(backup.values())
        if (_rowwise.threaded_ok(src) and _rowwise.threaded_ok(dst)
                and all(a.shape == b.shape for a, b in zip(src, dst))):
            _rowwise.copy_fields(tuple(a.reshape(-1) for a in dst), tuple(a.reshape(-1) for a in src),
                                 _runtime.threads())
            return
    for k, a in backup.items():
        np.copyto(a, fields[k])


def _max_norm(a):
    """Largest row norm ``max_i |a_i|`` of a (N, dim) array (0 for N = 0)."""
    if a.shape[0] < PARALLEL_REDUCTION_MIN or numba.get_num_threads() == 1:
        return _max_norm_ser(a)
    return _max_norm_par(a)


def _max_displacement(x, x0, box, periodic):
    """Largest minimum-image displacement ``max_i |x_i - x0_i|`` (0 for N = 0)."""
    if x.shape[0] < PARALLEL_REDUCTION_MIN or numba.get_num_threads() == 1:
        return _max_displacement_ser(x, x0, box, periodic)
    return _max_displacement_par(x, x0, box, periodic)


@njit(**JIT)
def _first_nonfinite(a):
    """Row (particle) of the first non-finite entry of ``a`` in C order, or -1 (no temporary mask).

    Scans blocks of 8 entries with four independent sums of ``a_k * 0`` (0 for a finite entry,
    NaN for an infinite or NaN one), which the CPU overlaps, and searches a block entry by entry
    only when its sum is not 0: the same answer as testing every entry in turn
    (:func:`sphframe.compile.rowwise.first_nonfinite_range` over all entries).
    """
    flat = a.reshape(-1)
    per = flat.size // a.shape[0] if a.shape[0] else 1
    k = _rowwise.first_nonfinite_range(flat, 0, flat.size)
    return k // per if k >= 0 else -1


@njit(**JIT)
def _first_nonpositive(a):
    """Index of the first entry of ``a`` that is not > 0 (NaN included), or -1."""
    for k in range(a.shape[0]):
        if not (a[k] > 0.0):
            return k
    return -1


@njit(**JIT)
def _first_not_above(a, lo):
    """Index of the first entry of ``a`` that is not > lo (NaN included), or -1."""
    for k in range(a.shape[0]):
        if not (a[k] > lo):
            return k
    return -1


@njit(**JIT)
def _fastest(v):
    """(i, |v_i|^2) of the first particle with the largest speed (as ``argmax`` of the squares)."""
    best = -1.0
    ib = 0
    for i in range(v.shape[0]):
        s = 0.0
        for d in range(v.shape[1]):
            s += v[i, d] * v[i, d]
        if s > best:
            best = s
            ib = i
    return ib, best


def adaptive_step(ts, h, vmax, cmax, amax, per_op, step, time) -> float:
    """The adaptive time step from the scene's maxima: the smallest of the CFL limit
    ``cfl h / (c_max + v_max)``, the force limit ``force sqrt(h / a_max)``, per operation
    ``viscous h^2 / D_max`` and the operation's own limit (``per_op``: ``(D_max, dt_max)`` pairs, either
    falsy when absent), and ``ts.max``.  One implementation for the serial run and the MPI ranks
    (:meth:`sphframe.parallel.exchange.Exchange.time_step`, which passes global maxima)."""
    limits = []
    if cmax + vmax > 0:
        limits.append(ts.cfl * h / (cmax + vmax))
    if amax > 0:
        limits.append(ts.force * math.sqrt(h / amax))
    for d, t in per_op:
        if d:
            limits.append(ts.viscous * h * h / d)
        if t:
            limits.append(t)
    if ts.max is not None:
        limits.append(ts.max)
    if not limits:
        raise SimulationError("no criterion limits the adaptive time step (no sound speed, motion or force); "
                              "give integrator.dt a fixed value or a 'max'", step=step, time=time)
    return min(limits)


@dataclass
class _CachedList:
    start: np.ndarray
    idx: np.ndarray
    x0: np.ndarray
    radius: float
    #: the cut-off the list covers (radius = cutoff * (1 + skin), at most half a periodic box)
    cutoff: float = 0.0
    #: the ordered pairs (i, j) of owned particles i that a loop over this list accounts for
    accounted: int = 0
    #: the classic reuse rule (max displacement) has failed: only the relative test is run (Simulation._list_valid)
    beyond_classic: bool = False


@dataclass
class RunStats:
    """Counters and times of a run; :meth:`as_attrs` is what the output's global attributes hold.

    ``loop_time`` is the time of the step loop *without* the time numba spent compiling inside it
    (``compile_time``: on a first run, sphframe's own functions compile during the first step), so
    that the throughput figures measure the computation.  The time loop adds each interval it
    measured as ``loop_time += now - start``; the assignment takes out the compile time inside
    ``[now - added, now]``, from the process's compile clock (:mod:`sphframe.compile.progress`)."""

    steps: int = 0
    evaluations: int = 0
    pair_interactions: int = 0
    wall_time: float = 0.0
    loop_time: float = 0.0
    first_step_wall: float | None = None
    build_time: float = 0.0
    compile_time: float = 0.0

    def __setattr__(self, name, value):
        if name == "loop_time" and "loop_time" in self.__dict__:
            added = value - self.__dict__["loop_time"]
            if added > 0:
                from .compile.progress import seconds_within

                now = _time.perf_counter()
                c = min(added, seconds_within(now - added, now))
                object.__setattr__(self, "compile_time", self.compile_time + c)
                value -= c
        object.__setattr__(self, name, value)

    def as_attrs(self, n_particles: int) -> dict:
        """The run statistics as netCDF attributes: counts as 64-bit integers (the pair count of a long
        run passes 2**31), times in seconds, throughputs per second of ``loop_time`` (compiling excluded)."""
        wt = max(self.loop_time, 1e-300)
        return {
            "run_steps": np.int64(self.steps),
            "run_evaluations": np.int64(self.evaluations),
            "run_wall_time_s": round(self.wall_time, 6),
            "run_loop_time_s": round(self.loop_time, 6),
            "run_compile_time_s": round(self.compile_time, 6),
            "run_pair_interactions": np.int64(self.pair_interactions),
            "run_pair_interactions_per_s": float(self.pair_interactions / wt) if self.loop_time else 0.0,
            "run_particle_steps_per_s": float(n_particles * self.steps / wt) if self.loop_time else 0.0,
        }


@dataclass
class CompiledLoop:
    function: object
    is_pair: bool
    cutoff: float
    field_names: list
    const_args: list
    op_names: list
    #: (solid boundary, fields complete at this point): boundaries that set their particles' values first
    before: list = field(default_factory=list)
    #: the loop has a symmetric variant (each pair once; codegen.symmetric_plan): on one thread it runs
    #: that one and gets the half neighbour list (j > i)
    symmetric: bool = False


class Simulation:
    def __init__(self, *, scenario, resolved, dim, kernel, eos, terms, integrator, boundaries, fields, specs,
                 ops, loops, evolved, bounds, periodic, output_fields, context, registry, loop_source, groups,
                 host_ops=()):
        self.scenario = scenario
        self.resolved = resolved
        self.dim = dim
        self.kernel = kernel
        self.eos = eos
        self.terms = terms
        self.integrator = integrator
        self.boundaries = boundaries
        self.fields = fields
        self.specs = specs
        self.ops = ops
        self.loops: list[CompiledLoop] = loops
        self.evolved = evolved
        self.bounds = bounds
        self.periodic = periodic
        self.output_fields = output_fields
        self.context = context
        self.registry = registry
        self.loop_source = loop_source
        self.groups = groups
        self.host_ops = list(host_ops)
        self.time = 0.0
        self.step = 0
        self.dt = None
        self.stats = RunStats()
        self.n = fields["x"].shape[0]
        self._lo = np.array([b[0] for b in bounds], float) if bounds is not None else np.zeros(dim)
        self._hi = np.array([b[1] for b in bounds], float) if bounds is not None else np.ones(dim)
        self._pmask = np.array(periodic, dtype=np.bool_)
        self._box = np.where(self._pmask, self._hi - self._lo, 1.0)
        self._post_drift = [b for b in boundaries]
        self._solid = [b for b in boundaries if b.count]
        #: boundaries that act once per step after the integrator (``after_step``: open boundaries)
        self._stepped = [b for b in boundaries if callable(getattr(b, "after_step", None))]
        #: Verlet skin as a fraction of each cut-off: lists are built with cutoff*(1+skin) and reused
        #: until some particle has moved more than half the skin
        self.skin = float(getattr(scenario.run, "neighbour_skin", 0.0))
        self._lists: dict[float, _CachedList] = {}
        self.list_builds = 0

    #: the parallel machinery (:class:`sphframe.parallel.exchange.Exchange`) of a run on several MPI
    #: ranks: halo exchange before each loop, migration at the top of a step, global reductions for the
    #: time step and the guard; ``None`` in a serial run (then none of it runs)
    exchange = None

    # -- reports -------------------------------------------------------------------------
    @property
    def compiled_terms(self) -> list[str]:
        """Names of every operation compiled into the loops (terms and the equation of state),
        then the host-side operations."""
        return [f"{op.kind}:{op.name}" for op in self.ops] + [f"{op.kind}:{op.name}" for op in self.host_ops]

    @property
    def allocated_fields(self) -> list[str]:
        return sorted(self.fields)

    @property
    def n_particles(self) -> int:
        return self.n

    # -- geometry ----------------------------------------------------------------------------
    @property
    def box(self) -> np.ndarray:
        """Length of the domain along each axis where it is periodic, 1.0 along the others (so that
        ``box`` can divide); float array of length ``dim``."""
        return self._box

    @property
    def periodic_mask(self) -> np.ndarray:
        """Which axes are periodic: bool array of length ``dim`` (``periodic`` is the same as a tuple)."""
        return self._pmask

    def minimum_image(self, dx) -> np.ndarray:
        """Separations ``dx`` (shape ``(..., dim)``) wrapped to the nearest periodic image:
        :math:`dx_a - L_a\\,\\mathrm{rint}(dx_a / L_a)` on periodic axes, unchanged on the others."""
        dx = np.asarray(dx, dtype=float)
        return np.where(self._pmask, dx - self._box * np.rint(dx / self._box), dx)

    # -- evaluation ----------------------------------------------------------------------
    def neighbours(self, cutoff: float, half: bool = False):
        """CSR neighbour list covering ``cutoff`` (with the Verlet skin, reused while valid); ``half``:
        only the neighbours j > i (:func:`~sphframe.neighbours.cell_list.build_neighbour_list`), kept
        under the key ``("half", cutoff)`` beside the full lists."""
        x = self.fields["x"]
        key = ("half", cutoff) if half else cutoff
        c = self._lists.get(key)
        if c is not None and c.x0.shape == x.shape:
            if self.skin > 0.0 and self._list_valid(c, x, cutoff):
                return c.start, c.idx
        radius = cutoff * (1.0 + self.skin)
        if self._pmask.any():  # the skin may not take the list beyond half of a periodic box
            radius = max(cutoff, min(radius, 0.5 * float(self._box[self._pmask].min())))
        self._lists.pop(key, None)  # free the stale list before building its successor (peak memory)
        c = None  # ... and this reference to it (it held the old list through the build: +312 B/particle)
        start, idx = build_neighbour_list(x, radius, self._lo, self._hi, self._pmask, half=half)
        # the ordered pairs (i, j) a loop over this list accounts for: a half list holds each pair once
        accounted = int(start[-1]) * (2 if half else 1)
        if self.exchange is not None:  # MPI: the pairs of ghosts only dropped (Exchange.local_list)
            start, idx, accounted = self.exchange.local_list(start, idx, half)
        self.list_builds += 1
        self._lists[key] = _CachedList(start, idx, x.copy(), radius, cutoff, accounted)
        return start, idx

    def _list_valid(self, c, x, cutoff) -> bool:
        """Whether the cached list ``c`` still holds every pair closer than ``cutoff``: no particle has
        moved half the skin (the classic rule), or the relative displacements of the particles that could
        matter are below the skin (:func:`~sphframe.neighbours.validity.list_still_valid`; the loops take
        the same pairs from a reused list as from a new one, so the results do not change).  On MPI ranks
        both run on the rank's rows, owned and ghosts (``Exchange.relative_lists``; the halo is wide
        enough for what the test allows, and the ranks migrate together when one's test fails)."""
        relative = self.RELATIVE_LIST_TEST and (self.exchange is None or self.exchange.relative_lists)
        if relative and self.exchange is not None and self.exchange.list_kept(c, x):
            return True  # the step top's test covers these positions (Exchange.list_kept)
        if not (relative and c.beyond_classic):
            d = _max_displacement(x, c.x0, self._box, self._pmask)
            if 2.0 * d < c.radius - cutoff:
                return True
            if not relative:
                return False
            c.beyond_classic = True  # from now on the test alone, one pass (it is exact by itself)
            return list_still_valid(x, c.x0, self._box, self._pmask, cutoff, c.radius, d)
        return list_still_valid(x, c.x0, self._box, self._pmask, cutoff, c.radius)

    #: reuse a list while the relative displacements allow it (:meth:`_list_valid`); False: the classic rule only
    RELATIVE_LIST_TEST = True

    @staticmethod
    def half_list(lp) -> bool:
        """Whether pair loop ``lp`` runs a symmetric variant now (it has them, and
        :func:`~sphframe.compile.runtime.symmetric_enabled`: the serial one on one thread, a threaded one on
        several unless ``SPHFRAME_SYMMETRIC_THREADS=0``), and so reads the half list (j > i) of its cut-off."""
        return lp.symmetric and _symmetric_enabled()

    def neighbours_within(self, radius: float):
        """A CSR neighbour list covering at least ``radius``: the tightest valid cached one, else a new one."""
        for cut in sorted(k for k in self._lists if not isinstance(k, tuple)):  # full lists only
            if cut >= radius:
                return self.neighbours(cut)
        return self.neighbours(radius)

    # -- particle order (locality) ------------------------------------------------------------
    #: with run.reorder: cells, the particles are sorted by cell after this many neighbour-list builds
    REORDER_EVERY_BUILDS = 8
    #: ... on a row-major grid of cells of side (smallest cut-off) / this: about one particle spacing for
    #: a support of 3h, so the storage runs along rows one particle high, as a lattice numbered row by
    #: row (benchmarks/locality.py, 40 000 particles: a shuffled storage sorted on cells of the list radius
    #: stayed 1.9x slower than the lattice order, on cells of a third of the cut-off 1.16-1.25x)
    REORDER_CELLS_PER_CUTOFF = 3.0
    #: global id of the particle in every storage slot while reordered (None: storage is id order)
    _ids = None
    _order_builds = None
    _order_backup = None

    @property
    def particle_ids(self) -> np.ndarray:
        """The id of the particle each row of :attr:`fields` holds now (``arange(n)`` unless reordered)."""
        return np.arange(self.n) if self._ids is None else self._ids.copy()

    def _reorder_allowed(self) -> bool:
        """``run.reorder: cells``, and nothing holds per-particle state outside :attr:`fields` that a
        permutation would leave behind: no solid walls, no host-side operations, and an integrator and
        boundaries that declare themselves reorderable (``Integrator.reorderable``,
        ``Boundary.reorderable()``: the built-in leapfrog/RK schemes, periodic, free with ``leave: keep``)."""
        if (getattr(self.scenario.run, "reorder", "none") != "cells" or self.n < 2 or self._solid or self.host_ops
                or self.exchange is not None):  # on MPI ranks the local rows stay in global-id order
            return False
        if not getattr(self.integrator, "reorderable", False):
            return False
        return all(b.reorderable() for b in self.boundaries)

    def _maybe_reorder(self) -> None:
        """At the start of a step: sort the particles by cell (row-major, cells of a third of the smallest
        cut-off) if due (first step of a run, after a frame, every :attr:`REORDER_EVERY_BUILDS` list
        builds).  The cached lists are dropped (rebuilt next)."""
        if self._order_builds is not None and self.list_builds - self._order_builds < self.REORDER_EVERY_BUILDS:
            return
        ok = self.__dict__.get("_reorder_ok")
        if ok is None:
            ok = self._reorder_ok = self._reorder_allowed()
        if not ok:
            return
        cuts = [lp.cutoff for lp in self.loops if lp.is_pair]
        if not cuts:
            return
        self._permute(cell_order(self.fields["x"], min(cuts) / self.REORDER_CELLS_PER_CUTOFF))
        self._order_builds = self.list_builds

    def _permute(self, p) -> None:
        """Reorder the storage: row ``k`` of every per-particle field (and of the step's backup) becomes
        row ``p[k]``; the ids follow; the neighbour lists are dropped."""
        n = self.n
        for group in (self.fields, self._order_backup or {}):
            for a in group.values():
                if a.ndim and a.shape[0] == n:
                    a[...] = a[p]
        self._ids = p.copy() if self._ids is None else self._ids[p]
        self._lists.clear()

    def _restore_order(self) -> None:
        """Put the particles back in id order (before a frame is written, at the end of a run)."""
        if self._ids is not None:
            self._permute(inverse_permutation(self._ids))
            self._ids = None
            self._order_builds = None

    def evaluate(self) -> None:
        """Compute every rate and derived field from the current state, on numba's current thread count
        (inside :meth:`run` that is :meth:`threads`; from the API wrap the call in :meth:`on_threads` to
        evaluate with the loop variant a run calls)."""
        f = self.fields
        x = f["x"]
        lists = {}
        empty = self._empty_list()
        for k, lp in enumerate(self.loops):
            if self.exchange is not None:
                self.exchange.before_loop(self, k)
            for b, ready in lp.before:
                b.prepare(self, ready)
                if self.exchange is not None:
                    self.exchange.after_prepare(self, k, b)
            if lp.is_pair:
                half = self.half_list(lp)
                key = (lp.cutoff, half)
                if key not in lists:
                    lists[key] = self.neighbours(lp.cutoff, half)
                start, idx = lists[key]
                self.stats.pair_interactions += self._lists[("half", lp.cutoff) if half else lp.cutoff].accounted
            else:
                start, idx = empty
            lp.function(x, self._box, start, idx, *[f[k] for k in lp.field_names], *lp.const_args)
        for b in self._solid:
            b.after_evaluate(self)
        self.stats.evaluations += 1

    def _empty_list(self):
        """The empty CSR list the particle-only loops get (allocated once per particle count)."""
        e = self.__dict__.get("_empty")
        if e is None or e[0].shape[0] != self.n + 1:
            e = self._empty = (np.zeros(self.n + 1, np.int64), np.zeros(0, INDEX_DTYPE))
        return e

    def after_drift(self) -> None:
        for b in self._post_drift:
            b.apply(self)

    # -- time step -----------------------------------------------------------------------
    def time_step(self) -> float:
        if self.exchange is not None:
            return self.exchange.time_step(self)
        ts = self.integrator.params.dt
        if ts.fixed is not None:
            return ts.fixed
        f, h = self.fields, self.kernel.h
        vmax = _max_norm(f["v"])
        cmax = float(f["c"].max()) if "c" in f and self.n else 0.0
        amax = _max_norm(f["dvdt"])
        per_op = [(op.max_diffusivity(f), op.max_time_step(f, self.context)) for op in self.ops]
        return adaptive_step(ts, h, vmax, cmax, amax, per_op, self.step, self.time)

    # -- guard -----------------------------------------------------------------------------
    #: the speed guard's growth rule: stop when max|v| exceeds SPEED_GROWTH times the scene's velocity
    #: scale V(t) = max(initial max|v|, M * initial max c, |g| (t - t0)), with M = MACH_SCALE for a barotropic
    #: (weakly compressible) equation of state, whose c0 is chosen >= 10 x the flow speed, and M = 1 for a
    #: caloric one (a compressible gas or fluid may move at the sound speed); |g| (t - t0) is the free-fall
    #: speed reached since the run's first frame (t0), so the rule does not depend on run.end_time: the same
    #: trajectory passes or fails whatever the end time. See docs/stability.md.
    SPEED_GROWTH = 2.0
    MACH_SCALE = 0.1
    #: references of the guard taken at the run's first frame (a restart sets them from the file's frame 0)
    guard_reference = None

    def _raise_guard(self, msg, i, name):
        raise SimulationError(msg, step=self.step, time=self.time, particle=i, quantity=name)

    def check_finite(self) -> None:
        """The blow-up guard: non-finite state, non-positive density, density at or beyond the EOS bound,
        non-positive temperature where an energy equation runs, a runaway speed, total-energy drift.

        While the particles are reordered (``run.reorder``), a failure is reported as in id order: the
        order is restored and the check repeated, so the particle named is its id and the first one found
        is the one the run without reordering names."""
        if self.exchange is not None:
            return self.exchange.check_finite(self)
        try:
            self._check_state()
        except SimulationError:
            if self._ids is None:
                raise
            self._restore_order()
            self._check_state()
            raise

    def _check_state(self) -> None:
        """The checks of :meth:`check_finite`, on the fields in their storage order."""
        names = self.__dict__.get("_guard_names")
        if names is None:
            names = self._guard_names = list(dict.fromkeys(["x", "v"] + [s for s, _ in self.evolved]
                                                           + [r for _, r in self.evolved]))
        bad = _nonfinite_threaded(self.fields, names, self.n)  # None: the serial scan below
        for name in names:
            a = self.fields[name]
            if bad is not None:
                i = bad[1] if name == bad[0] else -1
            else:  # (always as 2-D rows: one compiled signature for every field's shape)
                i = int(_first_nonfinite(np.ascontiguousarray(a).reshape(a.shape[0], -1))) if a.size else -1
            if i >= 0:
                raise SimulationError(
                    f"non-finite {name} ({self.specs[name].description}) at particle {i}: {a[i]!r}; the run is "
                    f"unstable (try a smaller time step, or check the physics parameters)",
                    step=self.step, time=self.time, particle=i, quantity=name)
        if "rho" in self.fields:
            rho = self.fields["rho"]
            i = int(_first_nonpositive(rho.reshape(-1))) if rho.size else -1
            if i >= 0:
                raise SimulationError(f"non-positive density rho = {float(rho[i]):.6g} at particle {i}; the run is unstable "
                                      f"(try a smaller time step)", step=self.step, time=self.time, particle=i,
                                      quantity="rho")
            lim = self._density_limit
            if lim is not None and rho.size:
                i = int(np.argmax(rho))
                if not float(rho[i]) < lim:
                    self._raise_guard(f"density rho = {float(rho[i]):.6g} at particle {i} reached the bound "
                                      f"{lim:.6g} of the equation of state '{self.eos.name}' (for van der Waals 1/b, "
                                      f"where the pressure diverges); the run is unstable (try a smaller time step "
                                      f"or a lower density)", i, "rho")
        tmin = getattr(self.scenario.run, "min_temperature", 0.0)
        if tmin is not None and self._energy_equation and "T" in self.fields and self.fields["T"].size:
            T = self.fields["T"].reshape(-1)
            i = int(_first_not_above(T, float(tmin)))
            if i >= 0:
                what = "non-positive temperature" if tmin == 0 else f"temperature at or below run.min_temperature = {tmin:g}:"
                self._raise_guard(f"{what} T = {float(T[i]):.6g} at particle {i} (the energy equation drove the "
                                  f"internal energy below that of T = {tmin:g}); the run is unstable (try a smaller "
                                  f"time step, or a dissipative correction; run.min_temperature: null turns this "
                                  f"check off)", i, "T")
        v = self.fields["v"]
        if v.shape[0] and (self._speed_limit or self._speed_growth_limit is not None):
            i, s2 = _fastest(v)
            i = int(i)
            if self._speed_limit and s2 > self._speed_limit ** 2:
                raise SimulationError(
                    f"particle {i} moves at {np.sqrt(s2):.3g}, beyond the speed limit {self._speed_limit:.3g} "
                    f"(run.speed_limit); the run is unstable (try a smaller time step)", step=self.step,
                    time=self.time, particle=i, quantity="v")
            g = self._speed_growth_limit
            if g is not None and self._gravity_scale:
                g = max(g, self.SPEED_GROWTH * self._gravity_scale * (self.time - self._t0))
            if g and s2 > g * g:
                self._raise_guard(f"particle {i} moves at {np.sqrt(s2):.3g}, more than {self.SPEED_GROWTH:g} times "
                                  f"the scene's velocity scale {g / self.SPEED_GROWTH:.3g} (the largest of the initial "
                                  f"max |v|, c0 / 10 for a weakly compressible fluid or c0, and the free-fall speed "
                                  f"|g| t since the first frame); the run is unstable (try a smaller "
                                  f"time step; set run.speed_limit to replace this rule)", i, "v")
        drift = self.scenario.run.max_energy_drift if hasattr(self.scenario.run, "max_energy_drift") else None
        if drift is not None and self._E0 is not None:
            e = self.total_energy()
            rel = abs(e - self._E0) / max(abs(self._E0), 1e-300)
            if not rel <= drift:
                self._raise_guard(f"the total energy (kinetic + internal) drifted by {rel:.3g} relative to its "
                                  f"initial value {self._E0:.6g}, beyond run.max_energy_drift = {drift:g}",
                                  None, "energy")

    def total_energy(self, v=None, U=None, m=None) -> float:
        """sum m (|v|^2 / 2 + U): kinetic plus internal energy (U where the scene has it)."""
        f = self.fields
        v = f["v"] if v is None else v
        m = f["m"] if m is None else m
        U = (f["U"] if "U" in f else None) if U is None else U
        e = 0.5 * float(np.sum(m * np.sum(v * v, axis=1)))
        if U is not None:
            e += float(np.sum(m * U))
        return e

    def body_acceleration(self) -> np.ndarray | None:
        """The scene's uniform body acceleration: the sum of the terms' :meth:`Term.body_acceleration`
        (gravity), a ``dim`` vector, or None when no term declares one."""
        from .components.term import total_body_acceleration

        return total_body_acceleration(self.terms, self.dim)

    def _init_speed_limit(self) -> None:
        """Set the guard's references: the speed limits, the EOS density bound and the initial energy."""
        ref = self.guard_reference or {}
        v0 = ref.get("v", self.fields["v"])
        c0a = ref.get("c", self.fields.get("c"))
        c0 = float(c0a.max()) if c0a is not None and np.size(c0a) else 0.0
        vmax0 = _max_norm(np.ascontiguousarray(v0, dtype=np.float64)) if np.size(v0) else 0.0
        lim = self.scenario.run.speed_limit
        if lim is None:
            lim = 100.0 * max(c0, vmax0)
            mach = self.MACH_SCALE if (self.eos is not None and not type(self.eos).caloric) else 1.0
            g = self.body_acceleration()
            self._gravity_scale = float(np.linalg.norm(g)) if g is not None else 0.0
            self._t0 = float(ref.get("t0", self.time))
            self._velocity_scale = max(vmax0, mach * c0)
            on = self._velocity_scale > 0 or self._gravity_scale > 0
            self._speed_growth_limit = self.SPEED_GROWTH * self._velocity_scale if on else None
        else:
            self._speed_growth_limit = None  # an explicit run.speed_limit replaces the automatic rules
            self._gravity_scale = 0.0
        self._speed_limit = lim or None
        dl = getattr(self.eos, "density_limit", None) if self.eos is not None else None
        self._density_limit = dl() if callable(dl) else None
        self._energy_equation = any(s == "U" for s, _ in self.evolved)
        self._E0 = None
        if getattr(self.scenario.run, "max_energy_drift", None) is not None:
            self._E0 = self.total_energy(v=ref.get("v"), U=ref.get("U"), m=ref.get("m"))

    # -- the time loop --------------------------------------------------------------------
    _speed_limit = None
    _speed_growth_limit = None
    _gravity_scale = 0.0
    _t0 = 0.0
    _density_limit = None
    _energy_equation = False
    _E0 = None

    def initialise(self) -> None:
        """The first evaluation, the guard's references and the integrator's start, on the run's thread
        count (:meth:`threads`, as in :meth:`run`): so that a first evaluation outside the time loop (a
        restart, ``validate --compile``, an MPI run's full set, the API) calls the loop variant the run
        calls and does not compile another one."""
        with self.on_threads():
            self.evaluate()
            self._init_speed_limit()
            self.integrator.start(self)

    #: below this many particles a run uses one thread unless run.threads says otherwise: the
    #: start-up of a parallel region costs more than it saves on small scenes
    SERIAL_BELOW = 4000

    def threads(self) -> int:
        """The run's thread count: ``run.threads``, else 1 below :attr:`SERIAL_BELOW` particles and all of
        numba's threads above; at most :func:`available_threads` (the pool numba can use)."""
        most = available_threads()
        t = self.scenario.run.threads
        if t is None:
            t = 1 if self.n < self.SERIAL_BELOW else most
        return max(1, min(int(t), most))

    @contextlib.contextmanager
    def on_threads(self):
        """numba on :meth:`threads` threads within the block (the previous count restored after), and the
        count pinned for the loops' choice of variant (:func:`sphframe.compile.runtime.pinned`).  :meth:`run`
        and :meth:`initialise` use it; so can a caller of :meth:`evaluate` (``with sim.on_threads():``)."""
        import numba

        t = self.threads()
        previous = numba.get_num_threads()
        numba.set_num_threads(t)
        try:
            with _runtime.pinned(t):
                yield
        finally:
            numba.set_num_threads(previous)

    def run(self, end_time=None, max_steps=None, writer=None, progress=None) -> RunStats:
        """Advance to ``end_time`` (or ``max_steps`` more steps), writing frames to ``writer``."""
        with self.on_threads():
            try:
                return self._run(end_time, max_steps, writer, progress)
            finally:
                self._restore_order()  # a reordered storage is never seen outside the time loop
                self._order_backup = None

    def _run(self, end_time, max_steps, writer, progress) -> RunStats:
        """The time loop of :meth:`run`: steps, the finiteness guard, the frames, and the output of a failed run."""
        run = self.scenario.run
        end_time = run.end_time if end_time is None else end_time
        max_steps = run.max_steps if max_steps is None else max_steps
        out = self.scenario.output
        t0 = _time.perf_counter()
        if self.step == 0 and self.stats.evaluations == 0:
            self.initialise()
        # the output schedule is exact: frame k is due at k * every, computed from the integer k (never
        # accumulated), so a restart, which recomputes k from the time, reproduces it bit for bit
        k_out = next_out = None
        if out.every is not None:
            k_out = math.floor(self.time / out.every + 1e-9)
            next_out = (k_out + 1) * out.every
        backup = self._order_backup = {k: self.fields[k].copy() for k in self._saved_fields(writer)}
        steps_here = 0
        min_dt = self.integrator.params.dt.min
        guard_every = run.guard_every
        loop_start = _time.perf_counter()
        b_time, b_step = self.time, self.step
        checked = None  # the step the guard last passed
        try:
            if writer is not None and writer.frames == 0:
                self.check_finite()  # a written frame is always a good one
                checked = self.step
                self._write_frame(writer)
            while self.time < end_time * (1 - 1e-12) and (max_steps is None or steps_here < max_steps):
                _interrupt_check()  # a signal whose raise was lost (sphframe.interrupt.pending) stops here
                if self.exchange is not None:  # migration (may change the local particle set)
                    backup = self.exchange.before_step(self, backup)
                self._maybe_reorder()
                dt = self._next_dt(end_time, next_out, min_dt)
                _copy_backup(backup, self.fields, self.n)
                b_time, b_step = self.time, self.step
                self._advance(dt, t0)
                steps_here += 1
                if writer is not None and getattr(writer, "probes", None) is not None:
                    writer.after_step(self)  # the scenario's probes (sphframe.probes), when due
                if self.step % guard_every == 0:
                    self.check_finite()
                    checked = self.step
                due, k_out, next_out = self._frame_due(k_out, next_out)
                if writer is not None and due:
                    if checked != self.step:
                        self.check_finite()
                        checked = self.step
                    self._write_frame(writer)
                if progress is not None:
                    progress(self, end_time, max_steps, steps_here)
            if checked != self.step:  # the end of a run is checked whatever guard_every says
                self.check_finite()
                checked = self.step
        except SimulationError as exc:
            self.stats.loop_time += _time.perf_counter() - loop_start
            self.stats.wall_time += _time.perf_counter() - t0
            if writer is not None:
                self._finish_failed(writer, exc, backup, checked, b_time, b_step)
            raise
        self.stats.loop_time += _time.perf_counter() - loop_start
        self.stats.wall_time += _time.perf_counter() - t0
        if writer is not None:
            if writer.last_step != self.step:
                self._write_frame(writer)
            writer.finish(self, status="complete")
        return self.stats

    def _next_dt(self, end_time, next_out, min_dt) -> float:
        """The next step's dt: the integrator's, refused below ``dt.min``, shortened to the next frame and the end."""
        dt = self.time_step()
        if not (dt >= min_dt) or not math.isfinite(dt):
            raise SimulationError(
                f"the time step collapsed to {dt:.3g} (below integrator.dt.min = {min_dt:g}); the run is "
                f"unstable", step=self.step, time=self.time, quantity="dt")
        if next_out is not None and self.time + dt > next_out - 1e-12 * max(1.0, next_out):
            dt = next_out - self.time
        if self.time + dt > end_time:
            dt = end_time - self.time
        return dt

    def _advance(self, dt, t0) -> None:
        """One step of ``dt``: the integrator, the host operations' ``after_step``, time, step and stats."""
        self.integrator.step(self, dt)
        for op in self.host_ops:
            op.after_step(self)
        self.dt = dt
        self.time += dt
        self.step += 1
        for b in self._stepped:
            b.after_step(self)
        self.stats.steps += 1
        if self.stats.first_step_wall is None:
            self.stats.first_step_wall = _time.perf_counter() - t0

    def _frame_due(self, k_out, next_out):
        """Whether a frame is due after this step (``output.every`` or ``every_steps``), and the next schedule."""
        out = self.scenario.output
        due = False
        if next_out is not None and self.time >= next_out - 1e-9 * max(1.0, out.every):
            due = True
            k_out += 1
            next_out = (k_out + 1) * out.every
        elif out.every_steps is not None and self.step % out.every_steps == 0:
            due = True
        return due, k_out, next_out

    def _write_frame(self, writer) -> None:
        """Write a frame, the particles in id order (a reordered storage is put back first)."""
        self._restore_order()
        writer.write_frame(self)

    def _finish_failed(self, writer, exc, backup, checked, b_time, b_step) -> None:
        """Close the output of a failed run, its last frame the state before the failing step if it is finite."""
        # the state before the failing step: keep it as the last frame if the guard passes it
        # (with guard_every > 1 it was not checked when it was reached)
        if checked != self.step and self.step != b_step:
            for k, a in backup.items():
                np.copyto(self.fields[k], a)
            self.time, self.step = b_time, b_step
        good = checked == self.step
        if not good:
            try:
                self.check_finite()
                good = True
            except SimulationError:
                good = False
        if good and writer.last_step != self.step:
            self._write_frame(writer)
        writer.finish(self, status=f"failed: {exc}")

    def _saved_fields(self, writer) -> list[str]:
        names = {"x", "v"} | {s for s, _ in self.evolved}
        if writer is not None:
            names |= set(writer.fields)
        return sorted(n for n in names if n in self.fields)
