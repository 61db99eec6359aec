r"""Outcome of a binary drop collision: coalescence, reflexive separation or stretching separation.

The classes are those of Ashgriz & Poo (1990, J. Fluid Mech. 221, 183):

* **coalescence**: one body remains;
* **reflexive separation**: the drops merge, then the merged body separates again *back along the
  impact axis*: the fragment that carries most of drop A's particles ends up on A's side of the
  other fragment, as seen along the relative velocity;
* **stretching separation**: the drops graze and the parts that do not overlap go on, stretching
  the region of contact until it breaks: drop A's fragment ends up *beyond* B's along the relative
  velocity.

:func:`classify_collision` reads one frame (the last one of a run, say): the connected components of
the graph linking particles closer than ``link`` (:func:`sphframe.analysis.drops.clusters`); components
with less than ``min_fraction`` of the particles (vapour, satellites) are left out.  One fragment left
is coalescence.  Otherwise the two largest fragments, :math:`F_A` (the one with more of A's particles)
and :math:`F_B`, are compared along the unit relative velocity
:math:`\hat u = (\mathbf u_A - \mathbf u_B)/|\mathbf u_A - \mathbf u_B|` of the drops before impact:

.. math:: s = (\mathbf x_{cm}^{F_A} - \mathbf x_{cm}^{F_B}) \cdot \hat u

:math:`s < 0` (A's fragment still behind B's, where A came from) is reflexive separation, :math:`s > 0`
(A's fragment has passed B's) stretching separation; fragments that separate more than 60 degrees
off the impact axis, :math:`|s| < |\mathbf x^{F_A} - \mathbf x^{F_B}|/2` (a head-on merged drop that
spreads across the axis and splits sideways, not one of Ashgriz & Poo's classes), are
``lateral_separation``.  Whether the fragments are moving apart,
:math:`(\mathbf v^{F_A} - \mathbf v^{F_B})\cdot(\mathbf x^{F_A} - \mathbf x^{F_B}) > 0`, is returned as
``receding`` (two fragments still approaching are a collision that has not finished).  The offset
across the axis, :math:`a = (\mathbf x_{cm}^{F_A} - \mathbf x_{cm}^{F_B}) \cdot \hat n` with
:math:`\hat n` the unit normal to :math:`\hat u` (:math:`\hat n = (-\hat u_y, \hat u_x)` in 2D; in 3D
:math:`|\Delta\mathbf x - s\hat u|`, unsigned), is returned as ``across``: with :math:`s` it says
where the fragments lie, not only which class the 60-degree rule gives.

**The whole trajectory** (:func:`classify_history`, :class:`CollisionTracker`, the study metric
``collision``).  One frame cannot tell a merged body that will split again from a coalescence, nor
the direction in which a pair of fragments broke apart from the one it has turned to since (a
rotating pair that split at 72 degrees off the axis reads "reflexive" a few dozen time units later).
So the frames of the run are sampled (every ``every`` time units) and each frame is reduced to its
bodies (:func:`frame_bodies`: the fragments with at least ``min_fraction`` of the particles, their
mass, their number of A's particles, centre of mass and velocity).  Between consecutive frames every
change of the number of bodies is an **event**: ``merge`` (to one body), ``pinch_off`` (from one body
to two or more), ``break_up`` / ``join`` (between two or more).  A pinch-off carries the split of the
two largest fragments' offset along and across :math:`\hat u` *at that frame*, and its class by the
rules above.  The **provisional outcome** of each frame is

* ``coalescence`` while one body remains after a merge (or one body from the start);
* after a merge, while two or more bodies exist: the class of the pinch-off that began this
  separated period;
* before any merge, ``no_merge`` (the drops never became one body: a miss or a bounce) once the two
  largest bodies recede, :math:`\Delta\mathbf v\cdot\Delta\mathbf x > 0`, else still approaching.

The run's outcome is the last frame's provisional outcome **if it has held without a break for at
least ``settle_time``** up to the last frame (``settled``; ``t_settled`` = the start of that run of
frames + ``settle_time``); otherwise, or while the drops are still approaching, it is
``undetermined``.  ``settle_time`` is stated by the caller; :data:`SETTLE_TIME` (used by the study
metric) is 60 time units, about one n = 2 oscillation period of the merged drop of the map
(:math:`2\pi\sqrt{\rho R_m^3/(6\sigma)}` = 60.7 for :math:`R_m = \sqrt2\,7.06`,
:math:`\rho = 1.834`, :math:`\sigma = 3.27`, the 2D capillary frequency
:math:`\omega_n^2 = n(n^2-1)\sigma/(\rho R^3)`): a merged body that has not split within one period
of its fundamental mode is called coalesced.  That choice is a stated convention, not a proof that
nothing changes later.
"""
from __future__ import annotations

import math

import numpy as np

#: outcome names and the numeric codes a study records
OUTCOMES = {"coalescence": 0, "reflexive_separation": 1, "stretching_separation": 2, "lateral_separation": 3,
            "no_merge": 4, "undetermined": 5}
#: the study metric's settle time (time units; see the module docstring)
SETTLE_TIME = 60.0


def classify_collision(x, v, m, in_a, u_rel, link, min_fraction=0.1):
    """Classify one frame of a two-drop collision (see the module docstring).

    ``x`` (N, d), ``v`` (N, d), ``m`` (N,): the particles of both drops; ``in_a``: boolean mask of drop
    A's particles; ``u_rel``: A's velocity minus B's before the impact; ``link``: particles closer than
    this belong to one body (about twice the particle spacing).  Returns a dict: ``outcome`` (a key of
    :data:`OUTCOMES`), ``code``, ``n_fragments`` (fragments with at least ``min_fraction`` of the
    particles), ``separation`` (s, 0 for coalescence), ``across`` (a, the offset across the impact
    axis, 0 for coalescence), ``receding`` (bool), ``largest_fraction``.
    """
    x, v, m = np.asarray(x, float), np.asarray(v, float), np.asarray(m, float)
    in_a = np.asarray(in_a, bool)
    from .drops import clusters  # here, so that importing this module (SETTLE_TIME) does not load numba

    labels = clusters(x, link)
    counts = np.bincount(labels)
    big = np.flatnonzero(counts >= min_fraction * len(x))
    big = big[np.argsort(-counts[big])]
    out = {"n_fragments": int(len(big)), "largest_fraction": float(counts.max() / len(x)),
           "separation": 0.0, "across": 0.0, "receding": False}
    if len(big) < 2:
        out.update(outcome="coalescence", code=OUTCOMES["coalescence"])
        return out
    f1, f2 = (labels == big[0]), (labels == big[1])
    if in_a[f1].mean() < in_a[f2].mean():
        f1, f2 = f2, f1
    u = np.asarray(u_rel, float)
    u = u / np.linalg.norm(u)

    def cm(sel, q):
        return (m[sel, None] * q[sel]).sum(0) / m[sel].sum()

    dx = cm(f1, x) - cm(f2, x)
    dv = cm(f1, v) - cm(f2, v)
    s = float(dx @ u)
    if len(u) == 2:
        across = float(dx @ np.array([-u[1], u[0]]))
    else:
        across = float(np.linalg.norm(dx - s * u))
    if abs(s) < 0.5 * float(np.linalg.norm(dx)):  # more than 60 degrees off the impact axis: sideways
        kind = "lateral_separation"
    else:
        kind = "stretching_separation" if s > 0 else "reflexive_separation"
    out.update(outcome=kind, code=OUTCOMES[kind], separation=s, across=across,
               receding=bool(dv @ dx > 0))
    return out


def frame_bodies(x, v, m, in_a, link, min_fraction=0.1) -> list:
    """The bodies of one frame, largest first: the connected components of the graph linking particles
    closer than ``link`` with at least ``min_fraction`` of the particles.  Each is a dict: ``n``
    (particles), ``n_a`` (of them drop A's), ``mass``, ``cm`` and ``v`` (centre of mass and its velocity),
    ``ekin`` (the kinetic energy of its particles about its centre of mass, :math:`\\tfrac12\\sum m|\\mathbf v -
    \\mathbf v_{cm}|^2`)."""
    x, v, m = np.asarray(x, float), np.asarray(v, float), np.asarray(m, float)
    in_a = np.asarray(in_a, bool)
    from .drops import clusters

    labels = clusters(x, link)
    counts = np.bincount(labels)
    big = np.flatnonzero(counts >= min_fraction * len(x))
    big = big[np.argsort(-counts[big], kind="stable")]
    out = []
    for b in big:
        sel = labels == b
        M = float(m[sel].sum())
        vb = (m[sel, None] * v[sel]).sum(0) / M
        out.append({"n": int(sel.sum()), "n_a": int(in_a[sel].sum()), "mass": M,
                    "cm": (m[sel, None] * x[sel]).sum(0) / M, "v": vb,
                    "ekin": 0.5 * float((m[sel, None] * (v[sel] - vb) ** 2).sum())})
    return out


def pair_offset(bodies, u_rel) -> dict:
    r"""The two largest bodies of a frame (:func:`frame_bodies`, at least two): :math:`F_A` is the one with
    the larger share of drop A's particles.  Returns ``separation`` (s) and ``across`` (a) of
    :math:`\mathbf x^{F_A} - \mathbf x^{F_B}` along and across :math:`\hat u` (module docstring),
    ``angle`` (degrees off the impact axis, 0-90), ``outcome`` (the separation class by the 60-degree rule
    and the sign of s), ``receding`` and ``a_share`` (the fraction of :math:`F_A`'s particles that are A's: 1 when
    the original drops came apart whole, 0.5 when each fragment is half of each drop)."""
    f1, f2 = bodies[0], bodies[1]
    if f1["n_a"] / f1["n"] < f2["n_a"] / f2["n"]:
        f1, f2 = f2, f1
    u = np.asarray(u_rel, float)
    u = u / np.linalg.norm(u)
    dx, dv = f1["cm"] - f2["cm"], f1["v"] - f2["v"]
    s = float(dx @ u)
    across = float(dx @ np.array([-u[1], u[0]])) if len(u) == 2 else float(np.linalg.norm(dx - s * u))
    if abs(s) < 0.5 * float(np.linalg.norm(dx)):
        kind = "lateral_separation"
    else:
        kind = "stretching_separation" if s > 0 else "reflexive_separation"
    return {"separation": s, "across": across, "angle": float(np.degrees(np.arctan2(abs(across), abs(s)))),
            "outcome": kind, "receding": bool(dv @ dx > 0), "a_share": f1["n_a"] / f1["n"]}


def classify_history(times, frames, u_rel, settle_time) -> dict:
    """Classify a collision from its whole sampled trajectory (the rules: module docstring).

    ``times`` (T,) increasing; ``frames``: per time the list of :func:`frame_bodies`; ``u_rel``: A's
    velocity minus B's before the impact; ``settle_time``: how long the last provisional outcome must have
    held, up to the last frame, to be called.  Returns a dict: ``outcome`` (a key of :data:`OUTCOMES`,
    ``undetermined`` when not settled), ``code``, ``provisional`` (the last frame's provisional outcome,
    also when not settled), ``settled``, ``held_since`` (first time of the last unbroken run of that
    provisional outcome), ``held`` (its length up to the last frame), ``t_settled`` (held_since +
    settle_time, NaN when not settled), ``events`` (list of dicts: ``t``, ``kind``, ``bodies_before``,
    ``bodies_after``, and for two or more bodies after it the :func:`pair_offset` of that frame),
    ``n_merges``, ``n_pinch_offs``, ``t_first_merge`` (NaN: never), ``pinch`` (the pinch-off that began
    the last separated period, None otherwise), ``last`` (the :func:`pair_offset` of the last frame, None
    with one body), ``n_fragments`` (bodies in the last frame), ``settle_time``."""
    t = np.asarray(times, float)
    if len(t) == 0 or len(frames) != len(t):
        raise ValueError("classify_history needs one list of bodies per time, and at least one time")
    events, prov = [], []
    merged, current, pinch = False, None, None
    for k, bodies in enumerate(frames):
        n = len(bodies)
        if k > 0 and n != len(frames[k - 1]):
            n0 = len(frames[k - 1])
            kind = "merge" if n == 1 else ("pinch_off" if n0 == 1 else ("break_up" if n > n0 else "join"))
            ev = {"t": float(t[k]), "kind": kind, "bodies_before": n0, "bodies_after": n}
            if n >= 2:
                ev.update(pair_offset(bodies, u_rel))
            events.append(ev)
        if n == 1:
            merged, current, pinch = True, None, None
            prov.append("coalescence")
        elif n == 0:  # nothing big enough left (all vapour): nothing to call
            prov.append("undetermined")
        else:
            off = pair_offset(bodies, u_rel)
            if not merged:
                prov.append("no_merge" if off["receding"] else "approaching")
            else:
                if current is None:  # the frame of the pinch-off that begins this separated period
                    current = off["outcome"]
                    pinch = dict(off, t=float(t[k]))
                prov.append(current)
    last = prov[-1]
    k0 = len(prov) - 1
    while k0 > 0 and prov[k0 - 1] == last:
        k0 -= 1
    held = float(t[-1] - t[k0])
    settled = last in OUTCOMES and last != "undetermined" and held >= settle_time - 1e-9 * max(1.0, settle_time)
    outcome = last if settled else "undetermined"
    merges = [e for e in events if e["kind"] == "merge"]
    if len(frames[0]) == 1:
        merges = [{"t": float(t[0])}] + merges
    return {"outcome": outcome, "code": OUTCOMES[outcome], "provisional": last, "settled": bool(settled),
            "held_since": float(t[k0]), "held": held, "t_settled": float(t[k0] + settle_time) if settled else float("nan"),
            "events": events, "n_merges": len(merges), "n_pinch_offs": sum(e["kind"] == "pinch_off" for e in events),
            "t_first_merge": merges[0]["t"] if merges else float("nan"),
            "pinch": pinch if len(frames[-1]) >= 2 and merged else None,
            "last": pair_offset(frames[-1], u_rel) if len(frames[-1]) >= 2 else None,
            "n_fragments": len(frames[-1]), "settle_time": float(settle_time)}


class CollisionTracker:
    """Samples a two-drop collision run every ``every`` time units into :func:`frame_bodies` (a
    ``progress`` callback of :meth:`Simulation.run`, the observer of the ``collision`` study metric), and
    classifies the trajectory with :func:`classify_history`.  Drop A is the first particle group, B the
    second; ``link`` defaults to 2.5 times the run's particle spacing; ``u_rel`` to the groups'
    initial-condition velocities (else their centre-of-mass velocities when the tracker is made).  A run
    that reorders its storage (``run.reorder: cells``) is read in particle-id order."""

    def __init__(self, sim=None, every=0.5, link=None, min_fraction=0.1, u_rel=None, in_a=None):
        self.every, self.min_fraction = float(every), float(min_fraction)
        self.times, self.frames, self.ekin = [], [], []
        self.link, self.u_rel, self.in_a, self.sel = link, u_rel, in_a, None
        self._next = -np.inf
        if sim is not None:
            self._setup(sim)
            self(sim)

    def _setup(self, sim):
        (_, oa, na), (_, ob, nb) = sim.groups[:2]
        n = len(sim.fields["x"])
        self.sel = np.zeros(n, bool)
        self.sel[oa:oa + na] = True
        self.sel[ob:ob + nb] = True
        in_a = np.zeros(n, bool)
        in_a[oa:oa + na] = True
        self.in_a = in_a[self.sel]
        if self.link is None:
            dp = getattr(sim.context, "dp", None) or 1.0
            self.link = 2.5 * float(dp)
        if self.u_rel is None:
            self.u_rel = _initial_relative_velocity(sim, oa, na, ob, nb)

    def __call__(self, sim, *args) -> None:
        """Record the frame when at least ``every`` has passed since the last record."""
        if self.sel is None:
            self._setup(sim)
        if sim.time < self._next:
            return
        f = sim.fields
        x, v, m = f["x"], f["v"], f["m"]
        if getattr(sim, "_ids", None) is not None:  # inside a run with run.reorder: cells, row k holds particle ids[k]
            ids = sim.particle_ids
            inv = np.empty_like(ids)
            inv[ids] = np.arange(len(ids))
            x, v, m = x[inv], v[inv], m[inv]
        self.record(sim.time, x[self.sel], v[self.sel], m[self.sel])

    def record_now(self, sim) -> None:
        """Record the present state unless it is the last one recorded (e.g. at the end of a run)."""
        if not self.times or sim.time > self.times[-1]:
            self._next = -np.inf
            self(sim)

    def record(self, t, x, v, m) -> None:
        """One sample: the bodies of the frame, and the kinetic energy of their particles in the bodies'
        centre-of-mass frame (``ekin``: each body's own :func:`frame_bodies` ``ekin`` plus
        :math:`\\tfrac12 M_b|\\mathbf v_b - \\mathbf v_{cm}|^2`; vapour and fragments under ``min_fraction``, which
        fly off fast, are left out)."""
        self.times.append(float(t))
        bodies = frame_bodies(x, v, m, self.in_a, self.link, self.min_fraction)
        self.frames.append(bodies)
        if bodies:
            M = sum(b["mass"] for b in bodies)
            vcm = sum(b["mass"] * b["v"] for b in bodies) / M
            self.ekin.append(sum(b["ekin"] + 0.5 * b["mass"] * float((b["v"] - vcm) @ (b["v"] - vcm)) for b in bodies))
        else:
            self.ekin.append(float("nan"))
        self._next = float(t) + self.every * (1.0 - 1e-9)

    def result(self, settle_time=SETTLE_TIME) -> dict:
        return classify_history(self.times, self.frames, self.u_rel, settle_time)


def run_until_settled(sim, tracker, max_steps=None, settle_time=None, chunk=None):
    """Run a two-drop collision until its outcome has settled (the ``collision`` study metric's runner).

    The run advances in chunks that end on the scenario's output times (``chunk``, default
    ``output.every``, else 5), the times where its steps land anyway (:meth:`Simulation.run` shortens the
    step to each output time), so the trajectory is the same as that of one run to the same time.  After
    each chunk the present state is recorded in ``tracker`` (a :class:`CollisionTracker`, which also samples
    during the chunk as the run's ``progress``) and the trajectory is classified
    (:func:`classify_history`); the run stops at the first chunk end at which the outcome has held for
    ``settle_time`` (default :data:`SETTLE_TIME`, read when called), or at ``run.end_time`` (the longest a
    case may run; then the outcome may be ``undetermined``), or after ``max_steps`` steps in all (default
    ``run.max_steps``).  So a case's end time follows from its trajectory: for the map it is
    t_settled rounded up to the next output time.  Returns the run's :class:`~sphframe.simulation.RunStats`
    (accumulated over the chunks)."""
    settle = SETTLE_TIME if settle_time is None else float(settle_time)
    run, out = sim.scenario.run, sim.scenario.output
    end = run.end_time
    limit = run.max_steps if max_steps is None else max_steps
    if end is None:  # no end time to bound the run: one run as without a runner
        return sim.run(max_steps=limit, progress=tracker)
    every = float(chunk or out.every or 5.0)
    s0 = sim.stats.steps
    k = math.floor(sim.time / every + 1e-9)
    while True:
        k += 1
        left = None if limit is None else int(limit) - (sim.stats.steps - s0)
        if left is not None and left <= 0:
            break
        sim.run(end_time=min(float(end), k * every), max_steps=left, progress=tracker)
        tracker.record_now(sim)
        if classify_history(tracker.times, tracker.frames, tracker.u_rel, settle)["settled"]:
            break
        if sim.time >= float(end) * (1 - 1e-12):
            break
    return sim.stats


def collision_tracker(sim) -> CollisionTracker:
    """The ``collision`` study metric's observer: a :class:`CollisionTracker` sampling every 0.5."""
    return CollisionTracker(sim)


def history_from_run(ds, every=None, link=None, min_fraction=0.1, u_rel=None, groups=None) -> CollisionTracker:
    """A :class:`CollisionTracker` filled from the frames of a written run (an :class:`xarray.Dataset` of
    :func:`sphframe.open_run` with positions ``x``, velocities ``v`` and particle groups); ``every``
    (default: every frame) thins the frames; ``link`` defaults to 2.5 times the run's
    ``particle_spacing`` attribute; ``u_rel`` to the two groups' centre-of-mass velocity difference in
    the first frame."""
    from .rotation import group_masks

    a, b = group_masks(ds, groups)
    sel = a | b
    m = np.asarray(ds["m"].values, float)
    m = m[0] if m.ndim == 2 else m
    if link is None:
        link = 2.5 * float(ds.attrs.get("particle_spacing", 1.0))
    x, v = ds["x"].values, ds["v"].values
    if u_rel is None:
        va = (m[a, None] * v[0][a]).sum(0) / m[a].sum()
        vb = (m[b, None] * v[0][b]).sum(0) / m[b].sum()
        u_rel = va - vb
    tr = CollisionTracker(every=0.0 if every is None else every, link=link, min_fraction=min_fraction,
                          u_rel=u_rel, in_a=a[sel])
    tr.sel = sel
    for k, tk in enumerate(np.asarray(ds["time"].values, float)):
        if tk >= tr._next:
            tr.record(tk, x[k][sel], v[k][sel], m[sel])
    return tr


def _initial_relative_velocity(sim, oa, na, ob, nb):
    """A's velocity minus B's from the groups' initial-condition ``velocity`` parameters, else from the
    current centre-of-mass velocities."""
    u_rel = None
    try:
        ics = [g.initial_condition for g in sim.scenario.particles[:2]]
        va, vb = (np.asarray(ic["velocity"], float) for ic in ics)
        u_rel = va - vb
    except Exception:  # noqa: BLE001 - fall back on the current motion
        u_rel = None
    if u_rel is None or not np.linalg.norm(u_rel) > 0:
        m, v = sim.fields["m"], sim.fields["v"]
        va = (m[oa:oa + na, None] * v[oa:oa + na]).sum(0) / m[oa:oa + na].sum()
        vb = (m[ob:ob + nb, None] * v[ob:ob + nb]).sum(0) / m[ob:ob + nb].sum()
        u_rel = va - vb
    return u_rel


def impact_energies(times, ekin, t_merge, window=None, half_width=2.5) -> dict:
    r"""The kinetic energy budget of the impact, from a tracker's samples of :math:`E_k` (the kinetic energy of
    the bodies' particles in their centre-of-mass frame, :meth:`CollisionTracker.record`; the long-range cohesion
    speeds the drops up before they touch):
    ``ekin_start`` (the first sample); ``ekin_impact``, the largest :math:`E_k` up to the first merge
    ``t_merge`` + ``half_width`` (the approach's peak); ``ekin_compressed``, the first minimum after the
    merge (within ``window``, default :data:`SETTLE_TIME`, about one n = 2 period of the merged drop) that is
    the smallest sample within ``half_width`` on either side (so that the
    sampling's small wiggles do not count): the most compressed state, where the kinetic energy of the
    approach has gone into surface energy, internal energy and heat; ``t_compressed``; ``ekin_rebound``,
    the first such maximum after it (within ``window``): the re-extension, which the surface tension drives;
    ``t_rebound``.  NaN where there is no merge or no such extremum.  ``ekin_rebound / ekin_impact`` is the
    share of the impact's kinetic energy that it gives back as motion; an inviscid balance (Ashgriz & Poo
    1990) compares such a kinetic energy with the surface energy to decide on a separation."""
    nan = float("nan")
    window = SETTLE_TIME if window is None else float(window)
    out = {"ekin_start": float(ekin[0]) if len(ekin) else nan, "ekin_impact": nan, "ekin_compressed": nan,
           "t_compressed": nan, "ekin_rebound": nan, "t_rebound": nan}
    t, e = np.asarray(times, float), np.asarray(ekin, float)
    if len(e) < 3 or not np.isfinite(t_merge):
        return out
    out["ekin_impact"] = float(np.nanmax(e[t <= t_merge + half_width]))

    def extremum(after, sign):  # the first sample after `after` (within window) that is the extreme of its +-half_width
        for k in np.flatnonzero((t > after) & (t <= after + window)):
            near = e[(t >= t[k] - half_width) & (t <= t[k] + half_width)]
            if t[k] + half_width <= t[-1] and sign * e[k] >= (sign * near).max():
                return k
        return None

    k1 = extremum(t_merge, -1.0)
    if k1 is None:
        return out
    out.update(ekin_compressed=float(e[k1]), t_compressed=float(t[k1]))
    k2 = extremum(t[k1], 1.0)
    if k2 is not None:
        out.update(ekin_rebound=float(e[k2]), t_rebound=float(t[k2]))
    return out


def collision_metric(sim, tracker=None) -> dict:
    """Study metric (``sphframe study --metric collision``): classify a finished two-group collision run
    from its whole trajectory (:class:`CollisionTracker`, sampled every 0.5 during the run, plus the last
    state; :func:`classify_history` with :data:`SETTLE_TIME`).  Drop A is the first group, B the second;
    the relative velocity before the impact is read from the groups' initial-condition ``velocity``
    parameters (else the centre-of-mass velocities); ``link`` is 2.5 times the initial particle spacing.
    Without a tracker only the last state is known, which cannot settle anything: ``undetermined``.

    Recorded: ``outcome`` (code of :data:`OUTCOMES`), ``settled`` (1/0), ``provisional`` (the last frame's
    provisional outcome's code, NaN while approaching), ``t_settled``, ``held`` (how long that outcome had
    held at the end), ``t_merge`` (first merge), ``merges``, ``pinch_offs``, ``t_pinch``,
    ``separation``, ``across`` and ``angle`` of the pinch-off that began the last separated period (NaN
    without one), ``last_frame_outcome`` (the one-frame :func:`classify_collision` of the last state, as
    the metric gave before), ``end_separation``, ``end_across``, ``receding`` (of the last state) and
    ``n_fragments`` (bodies in the last state); ``a_share`` (A's share of its fragment at the deciding
    pinch-off), ``other_events`` (break-ups and joins) and the impact's kinetic energies
    (:func:`impact_energies`)."""
    if tracker is None:
        tracker = CollisionTracker()
    tracker.record_now(sim)
    r = tracker.result(SETTLE_TIME)
    f = sim.fields
    last = classify_collision(f["x"][tracker.sel], f["v"][tracker.sel], f["m"][tracker.sel], tracker.in_a,
                              tracker.u_rel, link=tracker.link, min_fraction=tracker.min_fraction)
    pinch = r["pinch"] or {}
    nan = float("nan")
    en = impact_energies(tracker.times, tracker.ekin, r["t_first_merge"])
    return {"outcome": float(r["code"]), "settled": float(r["settled"]),
            "provisional": float(OUTCOMES[r["provisional"]]) if r["provisional"] in OUTCOMES else nan,
            "t_settled": r["t_settled"], "held": r["held"], "t_merge": r["t_first_merge"],
            "merges": float(r["n_merges"]), "pinch_offs": float(r["n_pinch_offs"]),
            "t_pinch": pinch.get("t", nan), "separation": pinch.get("separation", nan),
            "across": pinch.get("across", nan), "angle": pinch.get("angle", nan),
            "last_frame_outcome": float(last["code"]), "end_separation": last["separation"],
            "end_across": last["across"], "receding": float(last["receding"]), "n_fragments": float(r["n_fragments"]),
            "a_share": pinch.get("a_share", nan),
            "other_events": float(sum(e["kind"] in ("break_up", "join") for e in r["events"])), **en}


# -- Ashgriz & Poo (1990) boundaries ------------------------------------------------------------------------
# Copied from /work/shared/reference/ashgriz_poo.py (the project's reference script), which states the
# formulas "as recalled (verify against the paper)": they reproduce the well-known head-on threshold
# We ~ 19 for equal drops.  3D volume fractions; for 2D drops the comparison is qualitative.


def ashgriz_poo_reflexive_we(x, size_ratio=1.0):
    r"""Weber number above which Ashgriz & Poo (1990, JFM 221, 183) predict reflexive separation:

    .. math:: We_r = \frac{3\,[7(1+\Delta^3)^{2/3} - 4(1+\Delta^2)]\,\Delta(1+\Delta^3)^2}{\Delta^6\eta_1 + \eta_2},\quad
              \eta_1 = 2(1-\xi)^2(1-\xi^2)^{1/2} - 1,\ \eta_2 = 2(\Delta-\xi)^2(\Delta^2-\xi^2)^{1/2} - \Delta^3,\
              \xi = x(1+\Delta)/2

    (:math:`We = \rho U^2 d_s/\sigma`, U the relative velocity, :math:`x = 2b/(d_L + d_s)`, :math:`\Delta = d_s/d_L`).
    Negative values (x above about 0.25 for equal drops) mean the criterion does not apply (no reflexive
    separation).  Reference: Ashgriz & Poo (1990) eq. for reflexive separation, as in
    /work/shared/reference/ashgriz_poo.py."""
    D = size_ratio
    x = np.asarray(x, float)
    xi = 0.5 * x * (1 + D)
    eta1 = 2 * (1 - xi) ** 2 * np.sqrt(1 - xi**2) - 1
    eta2 = 2 * (D - xi) ** 2 * np.sqrt(np.maximum(D**2 - xi**2, 0)) - D**3
    return 3 * (7 * (1 + D**3) ** (2 / 3) - 4 * (1 + D**2)) * D * (1 + D**3) ** 2 / (D**6 * eta1 + eta2)


def ashgriz_poo_stretching_we(x, size_ratio=1.0):
    r"""Weber number above which Ashgriz & Poo (1990) predict stretching separation:

    .. math:: We_s = \frac{4(1+\Delta^3)^2\,[3(1+\Delta)(1-x)(\Delta^3\phi_s + \phi_l)]^{1/2}}
              {\Delta^2\,[(1+\Delta^3) - (1-x^2)(\phi_s + \Delta^3\phi_l)]},\qquad \tau = (1-x)(1+\Delta)

    with :math:`\phi_s = 1 - (2\Delta-\tau)^2(\Delta+\tau)/(4\Delta^3)` for :math:`\tau > \Delta`, else
    :math:`\tau^2(3\Delta-\tau)/(4\Delta^3)`, and :math:`\phi_l = 1 - (2-\tau)^2(1+\tau)/4` for
    :math:`\tau > 1`, else :math:`\tau^2(3-\tau)/4` (infinite at x = 0).  Reference: as
    :func:`ashgriz_poo_reflexive_we`."""
    D = size_ratio
    x = np.asarray(x, float)
    tau = (1 - x) * (1 + D)
    phi_s = np.where(tau > D, 1 - (2 * D - tau) ** 2 * (D + tau) / (4 * D**3), tau**2 * (3 * D - tau) / (4 * D**3))
    phi_l = np.where(tau > 1, 1 - (2 - tau) ** 2 * (1 + tau) / 4, tau**2 * (3 - tau) / 4)
    num = 4 * (1 + D**3) ** 2 * np.sqrt(3 * (1 + D) * (1 - x) * (D**3 * phi_s + phi_l))
    den = D**2 * ((1 + D**3) - (1 - x**2) * (phi_s + D**3 * phi_l))
    with np.errstate(divide="ignore", invalid="ignore"):
        return num / den


def study_cases(study):
    """The cases of a study dataset, one dict per case (repeat 0): the index ``sel`` (for ``isel``) and the value
    of every coordinate along the varied dimensions (``values``: the dimension coordinates and the coordinates
    of keys that change with them, e.g. the 42 cells of ``--vary @scenarios/studies/collision_map_cells.yaml``)."""
    import itertools

    vdims = [d for d in study["outcome"].dims if d != "repeat"]
    coords = [c for c in study.coords if c != "repeat" and study[c].dims and set(study[c].dims) <= set(vdims)]
    out = []
    for combo in itertools.product(*[range(study.sizes[d]) for d in vdims]):
        sel = dict(zip(vdims, combo))
        vals = {c: study[c].isel({d: sel[d] for d in study[c].dims}).values.item() for c in coords}
        out.append({"sel": {**sel, "repeat": 0} if "repeat" in study["outcome"].dims else sel, "values": vals})
    return out


def study_points(study, D, sigma, rho):
    """From a ``sphframe study --metric collision`` dataset whose varied keys include the first group's
    ``velocity`` and ``center`` (coordinates named ``velocity`` and ``center``; the second group moves and
    sits opposite): per case ``(We, x, outcome code, label, panel)`` with :math:`We = \\rho U^2 D/\\sigma`
    (U = 2|u_A|, the relative velocity) and :math:`x = b/D` (b = twice A's centre's offset across the motion).
    The keys may be separate dimensions (a cartesian product) or change together along one dimension (the
    map's cells).  Every other varied key (e.g. ``terms.2.shear_viscosity``; not the second group's keys nor
    ``run.end_time``) names the case's ``panel`` (``"shear_viscosity=0.3"``, several joined by ``", "``;
    ``""`` when the study varies nothing else), so a map can be drawn per value."""
    import json

    pts = []
    for case in study_cases(study):
        vals = case["values"]
        va = np.asarray(json.loads(str(vals["velocity"])), float)
        ca = np.asarray(json.loads(str(vals["center"])), float)
        U = 2.0 * float(np.linalg.norm(va))  # the groups move with opposite velocities
        u = va / np.linalg.norm(va)
        b = 2.0 * abs(float(ca @ np.array([-u[1], u[0]]))) if len(u) == 2 else 2.0 * float(np.linalg.norm(ca - (ca @ u) * u))
        panel = ", ".join(f"{c}={v}" for c, v in vals.items()
                          if not any(w in c for w in ("velocity", "center", "end_time")))
        code = float(study["outcome"].isel(case["sel"]))
        pts.append((rho * U * U * D / sigma, b / D, code, f"U={U:.3g}", panel))
    return pts


def plot_outcome_map(points, path, marks=(), title=None, panel_titles=None):
    """Outcome of each case on the (x, We) plane with the Ashgriz & Poo (1990) boundaries (PNG).
    ``points``: ``(We, x, code, label)``, ``(We, x, code, label, panel)`` or ``(..., panel, from_trajectory)``
    (False: drawn hollow, a class read from the last frame only); one map per distinct ``panel``
    (in the order of first appearance), titled by ``panel_titles[panel]`` (default the panel string);
    ``marks``: ``(We, x, text)`` drawn as stars (e.g. the seed's case) on the first map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    style = {0: ("o", "C2", "coalescence"), 1: ("s", "C0", "reflexive separation"), 2: ("^", "C3", "stretching separation"),
             3: ("D", "C4", "lateral separation (across the impact axis)"), 4: ("v", "C1", "no merge"),
             5: ("P", "0.6", "undetermined (not settled)")}
    panels = []
    for p in points:
        key = p[4] if len(p) > 4 else ""
        if key not in panels:
            panels.append(key)
    panels = panels or [""]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.0 * len(panels) + 3.0, 5.0), squeeze=False, sharey=True)
    xs = np.linspace(0.02, 0.999, 300)
    xr_ = np.linspace(0.0, 0.24, 100)
    wr = ashgriz_poo_reflexive_we(xr_)
    ok = wr > 0
    seen = set()
    for k, (ax, key) in enumerate(zip(axes[0], panels)):
        ax.plot(xs, ashgriz_poo_stretching_we(xs), "k-", lw=1.2,
                label="A&P (1990): stretching separation above" if k == 0 else None)
        ax.plot(xr_[ok], wr[ok], "k--", lw=1.2, label="A&P (1990): reflexive separation above" if k == 0 else None)
        for p in points:
            We, x, code = p[0], p[1], p[2]
            if (p[4] if len(p) > 4 else "") != key:
                continue
            if not np.isfinite(code):
                ax.plot(x, We, "x", color="0.5", ms=8, label=None if "failed" in seen else "failed (the run stopped on a guard)")
                seen.add("failed")
                continue
            mk, col, lab = style[int(code)]
            if len(p) > 5 and not p[5]:  # a one-frame class, not classified from the trajectory
                ax.plot(x, We, mk, color=col, ms=9, mec=col, mfc="none", mew=1.5)
                if "hollow" not in seen:
                    ax.plot([], [], "o", color="0.3", mfc="none", ms=9, label="hollow: last frame only (not rerun)")
                    seen.add("hollow")
                continue
            ax.plot(x, We, mk, color=col, ms=9, mec="k", label=None if lab in seen else lab)
            seen.add(lab)
        if k == 0:
            for We, x, text in marks:
                ax.plot(x, We, "*", color="gold", ms=16, mec="k")
                ax.annotate(text, (x, We), fontsize=8, xytext=(-6, 8), textcoords="offset points", ha="right")
        ax.set_yscale("log")
        ax.set_ylim(0.2, max([100.0] + [1.4 * p[0] for p in points]))
        ax.set_xlim(-0.05, 1.08)
        ax.set_xlabel("impact parameter x = b/D")
        if k == 0:
            ax.set_ylabel(r"We = $\rho U^2 D/\sigma$")
        ax.grid(alpha=0.3, which="both")
        if key or len(panels) > 1:
            ax.set_title((panel_titles or {}).get(key, key), fontsize=9)
    fig.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0 - 2.9 / fig.get_figwidth(), 0.95))
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1.0 - 3.0 / fig.get_figwidth(), 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
