"""Wall pressure of a 2D dam break against the measured series of Lobovsky et al. (2014).

The experiment (Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias 2014, J. Fluids Struct. 48,
407): a column H = 300 mm high and 600 mm long released in a tank 1610 mm long; pressure sensor 2 on the
downstream wall, 15 mm above the floor; the median and the 2.5 % / 97.5 % percentiles over 100 repeats,
bundled as :func:`sphframe.probes.references.lobovsky2014` (means over 1 ms blocks of the 20 kHz
series).  Everything here is dimensionless: :math:`t^* = t\\sqrt{g/H}`, :math:`p^* = p/(\\rho g H)`.

The comparison (:func:`compare_p2`), on a simulated pressure series p(t) (NaN where no fluid is within
the kernel's reach of the probe: counted as p = 0, a dry sensor reads ~0):

- the simulated series is averaged over the data's own blocks (the bin of width
  :math:`\\Delta t^*_b` round each tabulated time, ``block`` of them together: ``block = 1`` is the data's
  1 ms mean, ``block = 5`` a 5 ms mean of both the simulation and the data);
- ``arrival``: the first block time with :math:`p^* >` :data:`ARRIVAL` (0.5; the median crosses it at
  t* = 2.468, the 2.5-97.5 % band at 2.445-2.496);
- ``peak``, ``t_peak``: the largest block mean for :math:`t^* \\le` :data:`FIRST_IMPACT` (4.0: the first
  impact and the run-up along the wall, before the plunging wave's second rise at t* ~ 6);
- ``rms``: the RMS of :math:`p^*_{sim} - p^*_{median}` over the blocks inside the run, ``rms_impact`` the
  same over :math:`2 \\le t^* \\le 4`; ``in_band``: the fraction of blocks with the simulation inside
  the [2.5 %, 97.5 %] band.

:class:`PressureProbe` samples one Shepard-interpolated point pressure after every step
(:func:`sphframe.probes.sampling.interpolate`, the ``point`` probe's function), the observer of the
``dam_break_pressure`` study metric (:func:`lobovsky_pressure_metric`).
"""
from __future__ import annotations

import numpy as np

#: the arrival threshold on p* and the end of the first impact in t*
ARRIVAL = 0.5
FIRST_IMPACT = 4.0


def block_means(t, y, centres, width):
    """Means of the samples ``y(t)`` over the bins ``[c - width/2, c + width/2)`` round each of ``centres``
    (uniformly spaced by ``width``); NaN for a bin with no sample.  NaN samples count as 0."""
    t = np.asarray(t, float)
    y = np.nan_to_num(np.asarray(y, float), nan=0.0)
    centres = np.asarray(centres, float)
    k = np.floor((t - (centres[0] - 0.5 * width)) / width + 1e-9).astype(np.int64)
    ok = (k >= 0) & (k < len(centres))
    s = np.bincount(k[ok], weights=y[ok], minlength=len(centres))
    n = np.bincount(k[ok], minlength=len(centres))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, s / np.maximum(n, 1), np.nan)


def _coarsen(a, block):
    n = (len(a) // block) * block
    return a[:n].reshape(-1, block).mean(axis=1)


def compare_p2(t, p, H=0.3, g=9.81, rho=997.0, block=1, data=None) -> dict:
    """Numbers of a simulated sensor-2 series ``p(t)`` (SI, or any units with ``H``, ``g``, ``rho`` in the
    same) against the bundled median and band (module docstring).  ``block``: how many of the data's
    1 ms blocks are averaged together.  Returns ``{arrival_sim, arrival_exp, peak_sim, t_peak_sim,
    peak_exp, t_peak_exp, rms, rms_impact, in_band, t_end}`` (t* and p*)."""
    from ..probes.references import lobovsky2014

    d = lobovsky2014() if data is None else data
    ts = np.asarray(t, float) * np.sqrt(g / H)
    ps = np.asarray(p, float) / (rho * g * H)
    te = d["t_star"]
    width = float((te[-1] - te[0]) / (len(te) - 1))  # the blocks are uniform; t* is rounded to 1e-4
    sim = block_means(ts, ps, te, width)
    if block > 1:
        te, sim = _coarsen(te, block), _coarsen(sim, block)
        med, lo, hi = (_coarsen(d[c], block) for c in ("median", "p2_5", "p97_5"))
    else:
        med, lo, hi = d["median"], d["p2_5"], d["p97_5"]
    inside = np.isfinite(sim)
    te, sim, med, lo, hi = te[inside], sim[inside], med[inside], lo[inside], hi[inside]

    def arrival(y):
        hit = y > ARRIVAL
        return float(te[np.argmax(hit)]) if hit.any() else np.nan

    w = te <= FIRST_IMPACT
    ks, ke = int(np.argmax(sim[w])), int(np.argmax(med[w]))
    imp = (te >= 2.0) & (te <= FIRST_IMPACT)
    return dict(arrival_sim=arrival(sim), arrival_exp=arrival(med), peak_sim=float(sim[w][ks]),
                t_peak_sim=float(te[w][ks]), peak_exp=float(med[w][ke]), t_peak_exp=float(te[w][ke]),
                rms=float(np.sqrt(np.mean((sim - med) ** 2))),
                rms_impact=float(np.sqrt(np.mean((sim[imp] - med[imp]) ** 2))) if imp.any() else np.nan,
                in_band=float(np.mean((sim >= lo) & (sim <= hi))), t_end=float(te[-1]))


class PressureProbe:
    """Progress callback: the Shepard-interpolated fluid pressure at ``position`` after every step
    (:func:`sphframe.probes.sampling.interpolate` over the scenario's own groups, as the ``point`` probe)."""

    def __init__(self, sim, position=(1.61, 0.015)):
        self.position = [float(c) for c in position]
        self.t: list[float] = []
        self.p: list[float] = []

    def __call__(self, sim, *args) -> None:
        from ..probes import sampling

        from .dam_break import _fluid_rows

        f, fl = sim.fields, _fluid_rows(sim)  # in the current storage order (rows may be reordered in a run)
        r = sampling.interpolate([self.position], f["x"][fl], f["m"][fl], f["rho"][fl], f["p"][fl], sim.kernel)
        self.t.append(float(sim.time))
        self.p.append(float(r[0]))


def pressure_probe(sim) -> PressureProbe:
    return PressureProbe(sim)


def lobovsky_pressure_metric(sim, probe: PressureProbe) -> dict:
    """The ``dam_break_pressure`` study metric: :func:`compare_p2` of the pressure at sensor 2 (x = 1.61 m,
    y = 0.015 m) recorded after every step, averaged over the data's 1 ms blocks, with the EOS's rho0 and
    g = 9.81, H = 0.3 (SI scene, ``scenarios/dam_break_2d_lobovsky.yaml``): ``p2_arrival_error`` (t*),
    ``p2_peak_error`` (p*, sim - median), ``p2_t_peak_error`` (t*), ``p2_rms`` and ``p2_rms_impact`` (p*)."""
    rho = float(getattr(getattr(sim.eos, "params", None), "rho0", 997.0))
    c = compare_p2(probe.t, probe.p, rho=rho)
    return {"p2_arrival_error": c["arrival_sim"] - c["arrival_exp"], "p2_peak_error": c["peak_sim"] - c["peak_exp"],
            "p2_t_peak_error": c["t_peak_sim"] - c["t_peak_exp"], "p2_rms": c["rms"], "p2_rms_impact": c["rms_impact"]}
