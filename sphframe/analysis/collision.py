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
(A's fragment has passed B's) stretching separation.  Whether the fragments are moving apart,
:math:`(\mathbf v^{F_A} - \mathbf v^{F_B})\cdot(\mathbf x^{F_A} - \mathbf x^{F_B}) > 0`, is returned as
``receding`` (two fragments still approaching are a collision that has not finished).
"""
from __future__ import annotations

import numpy as np

from .drops import clusters

#: outcome names and the numeric codes a study records
OUTCOMES = {"coalescence": 0, "reflexive_separation": 1, "stretching_separation": 2}


def classify_collision(x, v, m, in_a, u_rel, link, min_fraction=0.1):
    """Classify one frame of a two-drop collision (see the module docstring).

    ``x`` (N, d), ``v`` (N, d), ``m`` (N,): the particles of both drops; ``in_a``: boolean mask of drop
    A's particles; ``u_rel``: A's velocity minus B's before the impact; ``link``: particles closer than
    this belong to one body (about twice the particle spacing).  Returns a dict: ``outcome`` (a key of
    :data:`OUTCOMES`), ``code``, ``n_fragments`` (fragments with at least ``min_fraction`` of the
    particles), ``separation`` (s, 0 for coalescence), ``receding`` (bool), ``largest_fraction``.
    """
    x, v, m = np.asarray(x, float), np.asarray(v, float), np.asarray(m, float)
    in_a = np.asarray(in_a, bool)
    labels = clusters(x, link)
    counts = np.bincount(labels)
    big = np.flatnonzero(counts >= min_fraction * len(x))
    big = big[np.argsort(-counts[big])]
    out = {"n_fragments": int(len(big)), "largest_fraction": float(counts.max() / len(x)),
           "separation": 0.0, "receding": False}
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
    kind = "stretching_separation" if s > 0 else "reflexive_separation"
    out.update(outcome=kind, code=OUTCOMES[kind], separation=s, receding=bool(dv @ dx > 0))
    return out


def collision_metric(sim) -> dict:
    """Study metric (``sphframe study --metric collision``): classify the last state of a finished
    two-group collision run.  Drop A is the first group, B the second; the relative velocity before
    the impact is read from the groups' initial-condition ``velocity`` parameters (else the current
    centre-of-mass velocities); ``link`` is 2.5 times the initial particle spacing."""
    (_, oa, na), (_, ob, nb) = sim.groups[:2]
    x, v, m = sim.fields["x"], sim.fields["v"], sim.fields["m"]
    sel = np.zeros(len(x), bool)
    sel[oa:oa + na] = True
    sel[ob:ob + nb] = True
    in_a = np.zeros(len(x), bool)
    in_a[oa:oa + na] = True
    u_rel = None
    try:
        ics = [g.initial_condition for g in sim.scenario.particles[:2]]
        va, vb = (np.asarray(ic["velocity"], float) for ic in ics)
        u_rel = va - vb
    except Exception:  # noqa: BLE001 - fall back on the current motion
        u_rel = None
    if u_rel is None or not np.linalg.norm(u_rel) > 0:
        va = (m[oa:oa + na, None] * v[oa:oa + na]).sum(0) / m[oa:oa + na].sum()
        vb = (m[ob:ob + nb, None] * v[ob:ob + nb]).sum(0) / m[ob:ob + nb].sum()
        u_rel = va - vb
    dp = getattr(sim.context, "dp", None) or 1.0
    r = classify_collision(x[sel], v[sel], m[sel], in_a[sel], u_rel, link=2.5 * dp)
    return {"outcome": float(r["code"]), "n_fragments": float(r["n_fragments"]), "separation": r["separation"],
            "receding": float(r["receding"])}
