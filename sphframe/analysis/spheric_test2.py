"""The 3D dam break of SPHERIC test 2 (Kleefsman et al. 2005) against its measured series: the study metric.

The experiment (Kleefsman, Fekken, Veldman, Iwanowski & Buchner 2005, J. Comput. Phys. 206, 363; MARIN):
water heights H1-H4 and the pressure P1 on the box's face, bundled as
:func:`sphframe.probes.references.spheric_test2` (5-sample block means of the 1 kHz record, ~5 ms apart;
``scenarios/dam_break_3d.yaml`` and docs/engineering.md, "3D dam break").

The comparison (:func:`compare_spheric`), on simulated height series :math:`H_k(t)` and a pressure series
:math:`p_1(t)` (NaN, i.e. no fluid within the kernel's reach, counted as 0: a dry sensor reads ~0):

- heights: ``arrival`` = the first time above :data:`H_ARRIVAL` (0.02 m; for H4, in the reservoir, the first
  time below :data:`H4_ARRIVAL`, 0.3 m), sim - exp (NaN when either never arrives within the run); ``rms`` =
  :math:`\\sqrt{\\langle (H_{sim} - H_{exp})^2\\rangle}` over the simulated sample times up to the run's end,
  the measured series interpolated linearly onto them;
- P1: the simulated series first averaged over the blocks :math:`[k\\,b, (k+1)\\,b)`, :math:`b` =
  :data:`P1_BLOCK` = 5 ms, at the blocks' mean sample times (as the bundled series was made); ``arrival`` =
  the first block above :data:`P1_ARRIVAL` (1000 Pa), sim - exp; ``peak`` = the largest block mean up to
  :data:`P1_PEAK_END` (1 s: the impact; the experiment's 10.5 kPa at 0.417 s) and its time; ``rms`` = the
  RMS of sim - exp over the blocks in :math:`[`:data:`P1_WINDOW`:math:`, t_{end}]` (after the impact, 0.5 s);
  ``noise`` = the RMS there of the block series about its own running mean over :data:`P1_SMOOTH` (0.05 s),
  the acoustic oscillation.

:class:`SphericGauges` records the series during a run (the metric's observer): P1 after every step (one
Shepard-interpolated point, :func:`sphframe.probes.sampling.interpolate`, as the ``point`` probe), H1-H4
every :data:`HEIGHT_EVERY` (5 ms, the data's interval; :func:`sphframe.probes.sampling.surface_height`, as the
``height`` gauge, with a scenario gauge's own ``threshold`` and ``surface``), at the scenario's gauges of those
names (else the test's positions, :data:`POSITIONS`); and
P1h, P1 moved off the face into the water by the smoothing length h (along :data:`P1_NORMAL`), compared with the
same measured P1: on the face the Shepard interpolation sees only the first layer of water (the kernel's other
half lies in the wall), and there its peak is 2-3x the experiment's; at h it is not (docs/engineering.md, "3D
dam break", measured).
"""
from __future__ import annotations

import numpy as np

H_ARRIVAL = 0.02
H4_ARRIVAL = 0.3
P1_ARRIVAL = 1000.0
P1_BLOCK = 0.005
P1_PEAK_END = 1.0
P1_WINDOW = 0.5
P1_SMOOTH = 0.05
HEIGHT_EVERY = 0.005
HEIGHTS = ("H1", "H2", "H3", "H4")
#: the outward normal of the box's face that carries P1 (towards the water, +x): P1h is P1 moved along it by h
P1_NORMAL = (1.0, 0.0, 0.0)
#: the test's gauge positions (scenarios/dam_break_3d.yaml): heights on the floor of the centre line, P1 on the box
POSITIONS = {"H1": (1.488, 0.5, 0.0), "H2": (0.992, 0.5, 0.0), "H3": (0.496, 0.5, 0.0), "H4": (2.638, 0.5, 0.0),
             "P1": (0.8245, 0.5255, 0.021)}


def block_means(t, y, width):
    """Means of ``y(t)`` over the bins :math:`[k\\,w, (k+1)\\,w)` that hold samples, at the bins' mean sample
    times: ``(t_blocks, y_blocks)``."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    k = np.floor(t / width + 1e-9).astype(np.int64)
    _, inv = np.unique(k, return_inverse=True)
    n = np.bincount(inv)
    return np.bincount(inv, t) / n, np.bincount(inv, y) / n


def running_mean(t, y, width):
    """Mean of ``y`` over the samples within ``width``/2 of each sample time (a centred box filter)."""
    c = np.concatenate([[0.0], np.cumsum(y)])
    lo = np.searchsorted(t, t - 0.5 * width, "left")
    hi = np.searchsorted(t, t + 0.5 * width, "right")
    return (c[hi] - c[lo]) / (hi - lo)


def _first(t, hit):
    return float(t[np.argmax(hit)]) if hit.any() else np.nan


def compare_spheric(t_h, heights: dict, t_p, p1, data=None) -> dict:
    """Numbers of simulated series against the bundled SPHERIC test-2 data (module docstring): ``t_h`` and
    ``heights`` ``{H1: array, ...}`` [s, m] (any subset of H1-H4), ``t_p`` and ``p1`` [s, Pa] (None: no P1).
    Returns ``{H1: {arrival_sim, arrival_exp, rms}, ..., P1: {arrival_sim, arrival_exp, peak_sim, t_peak_sim,
    peak_exp, t_peak_exp, rms, noise_sim, noise_exp, t_end}}``."""
    from ..probes.references import spheric_test2

    d = spheric_test2() if data is None else data
    te = np.asarray(d["t"], float)
    out = {}
    t_h = np.asarray(t_h, float)
    for g, y in heights.items():
        ys = np.nan_to_num(np.asarray(y, float), nan=0.0)
        ye = np.asarray(d[g], float)
        inside = te <= t_h[-1] + 1e-9
        if g == "H4":
            a_s, a_e = _first(t_h, ys < H4_ARRIVAL), _first(te[inside], ye[inside] < H4_ARRIVAL)
        else:
            a_s, a_e = _first(t_h, ys > H_ARRIVAL), _first(te[inside], ye[inside] > H_ARRIVAL)
        out[g] = dict(arrival_sim=a_s, arrival_exp=a_e, rms=float(np.sqrt(np.mean((ys - np.interp(t_h, te, ye)) ** 2))))
    if p1 is not None and len(p1):
        tb, pb = block_means(t_p, np.nan_to_num(np.asarray(p1, float), nan=0.0), P1_BLOCK)
        ye = np.asarray(d["P1"], float)
        t_end = float(tb[-1])
        inside = te <= t_end + 1e-9
        w, we = tb <= P1_PEAK_END, inside & (te <= P1_PEAK_END)
        ks, ke = int(np.argmax(pb[w])), int(np.argmax(ye[we]))
        win, wine = tb >= P1_WINDOW, inside & (te >= P1_WINDOW)
        noise = pb - running_mean(tb, pb, P1_SMOOTH)
        noise_e = ye - running_mean(te, ye, P1_SMOOTH)
        out["P1"] = dict(arrival_sim=_first(tb, pb > P1_ARRIVAL), arrival_exp=_first(te[inside], ye[inside] > P1_ARRIVAL),
                         peak_sim=float(pb[w][ks]), t_peak_sim=float(tb[w][ks]),
                         peak_exp=float(ye[we][ke]), t_peak_exp=float(te[we][ke]),
                         rms=float(np.sqrt(np.mean((pb[win] - np.interp(tb[win], te, ye)) ** 2))) if win.any() else np.nan,
                         noise_sim=float(np.sqrt(np.mean(noise[win] ** 2))) if win.any() else np.nan,
                         noise_exp=float(np.sqrt(np.mean(noise_e[wine] ** 2))) if wine.any() else np.nan,
                         t_end=t_end)
    return out


class SphericGauges:
    """Progress callback: P1 after every step and H1-H4 every :data:`HEIGHT_EVERY` of simulated time (the
    first step at or after each multiple), over the scenario's own particle groups (module docstring)."""

    def __init__(self, sim):
        pos = dict(POSITIONS)
        tops = {}
        self.height_options = {g: {} for g in HEIGHTS}  # a scenario gauge's threshold and surface definition
        spec = getattr(sim.scenario, "probes", None)
        for g in (spec.gauges if spec is not None else []):
            if g.name in pos and g.kind == ("point" if g.name == "P1" else "height"):
                pos[g.name] = tuple(float(c) for c in g.position)
                if g.kind == "height" and g.top is not None:
                    tops[g.name] = float(g.top)
                if g.kind == "height":
                    self.height_options[g.name] = {"threshold": g.threshold, "surface": g.surface}
        b = sim.bounds
        top = float(b[2][1]) if b is not None else 1.0
        self.positions = pos
        self.tops = {g: tops.get(g, top) for g in HEIGHTS}
        self.t_h: list[float] = []
        self.heights: dict = {g: [] for g in HEIGHTS}
        self.t_p: list[float] = []
        self.p1: list[float] = []
        self.p1h: list[float] = []
        self.p1h_position = tuple(float(c) + float(sim.kernel.h) * n for c, n in zip(pos["P1"], P1_NORMAL))
        from ..probes.sampling import SampleSchedule

        self._heights = SampleSchedule(HEIGHT_EVERY)  # H1-H4 from the first call on

    def __call__(self, sim, *args) -> None:
        from ..probes import sampling

        from .dam_break import _fluid_rows

        f, fl = sim.fields, _fluid_rows(sim)  # the current storage order (rows may be reordered in a run)
        x, m, rho = f["x"][fl], f["m"][fl], f["rho"][fl]
        t = float(sim.time)
        self.t_p.append(t)
        p1, p1h = sampling.interpolate([self.positions["P1"], self.p1h_position], x, m, rho, f["p"][fl], sim.kernel)
        self.p1.append(float(p1))
        self.p1h.append(float(p1h))
        if self._heights.due(t):
            self.t_h.append(t)
            for g in HEIGHTS:
                self.heights[g].append(sampling.surface_height(self.positions[g], self.tops[g], 2, x, m, rho, sim.kernel,
                                                               **self.height_options[g]))


def spheric_gauges(sim) -> SphericGauges:
    return SphericGauges(sim)


#: the variables of the ``spheric_test2`` study metric
VARIABLES = tuple(f"{g.lower()}_{q}" for g in HEIGHTS for q in ("arrival_error", "rms")) + (
    "h_rms", "p1_arrival_error", "p1_peak", "p1_peak_error", "p1_peak_ratio", "p1_t_peak_error", "p1_rms", "p1_noise",
    "p1h_peak", "p1h_peak_error", "p1h_peak_ratio", "p1h_rms", "p1h_noise")


def spheric_metric(c: dict, c_h: dict | None = None) -> dict:
    """The study variables (:data:`VARIABLES`) from :func:`compare_spheric`'s result ``c``: per height gauge the
    arrival error [s] and RMS [m], ``h_rms`` their mean; P1's arrival error [s], peak [Pa], peak error
    (sim - exp) [Pa] and ratio, peak-time error [s], RMS and noise after :data:`P1_WINDOW` [Pa]; and from
    ``c_h`` (the same of P1h; None: NaN) P1h's peak, peak error and ratio, RMS and noise."""
    out = {}
    for g in HEIGHTS:
        v = c.get(g, {})
        out[f"{g.lower()}_arrival_error"] = v.get("arrival_sim", np.nan) - v.get("arrival_exp", np.nan)
        out[f"{g.lower()}_rms"] = v.get("rms", np.nan)
    out["h_rms"] = float(np.mean([out[f"{g.lower()}_rms"] for g in HEIGHTS]))
    q = (c_h or {}).get("P1")
    out.update({k: np.nan for k in VARIABLES if k.startswith("p1")})
    if q is not None:
        out.update(p1h_peak=q["peak_sim"], p1h_peak_error=q["peak_sim"] - q["peak_exp"],
                   p1h_peak_ratio=q["peak_sim"] / q["peak_exp"], p1h_rms=q["rms"], p1h_noise=q["noise_sim"])
    p = c.get("P1")
    if p is None:
        return out
    out.update(p1_arrival_error=p["arrival_sim"] - p["arrival_exp"], p1_peak=p["peak_sim"],
               p1_peak_error=p["peak_sim"] - p["peak_exp"], p1_peak_ratio=p["peak_sim"] / p["peak_exp"],
               p1_t_peak_error=p["t_peak_sim"] - p["t_peak_exp"], p1_rms=p["rms"], p1_noise=p["noise_sim"])
    return out


def spheric_test2_metric(sim, gauges: SphericGauges) -> dict:
    """The ``spheric_test2`` study metric: :func:`spheric_metric` of :func:`compare_spheric` on the series the
    observer :class:`SphericGauges` recorded."""
    if not gauges.t_p:
        return {k: np.nan for k in VARIABLES}
    return spheric_metric(compare_spheric(gauges.t_h, gauges.heights, gauges.t_p, gauges.p1),
                          compare_spheric(gauges.t_h[:1], {}, gauges.t_p, gauges.p1h))
