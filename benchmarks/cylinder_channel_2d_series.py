"""Schäfer & Turek (1996) 2D-1: statistics of force series written by ``python -m sphframe.analysis.forces
... --log FILE`` (rows ``t, c_D, c_L, U_mean, wall``) or ``benchmarks/cylinder_channel_2d_lift.py --csv``
(rows ``t, c_D, c_L``).

    python benchmarks/cylinder_channel_2d_series.py FILE [FILE ...] [--from 3] [--to 4]

For each file, over t in [from, to]: the mean of c_D (and its error against 5.5795) and of c_L, each with the
standard error of 0.25 s block means, the standard deviation of c_L, the period of the largest peak of the
lift's spectrum (meaningful for an every-step or every-10-step series) and the last wall time of a log.
"""
from __future__ import annotations

import argparse

import numpy as np

CD, CL = 5.57953, 0.010618


def block(t, c, lo, hi, width=0.25):
    edges = np.arange(lo, hi - 1e-9, width)
    m = [c[(t >= a) & (t < a + width)].mean() for a in edges if ((t >= a) & (t < a + width)).any()]
    return float(np.std(m, ddof=1) / np.sqrt(len(m))) if len(m) > 1 else float("nan")


def summary(path, lo, hi):
    a = np.loadtxt(path, delimiter=",", comments="#")
    t, cd, cl = a[:, 0], a[:, 1], a[:, 2]
    hi = t[-1] if hi is None else hi
    w = (t >= lo) & (t <= hi + 1e-12)
    tw, d, l = t[w], cd[w], cl[w]
    dt = np.median(np.diff(tw))
    tu = np.arange(tw[0], tw[-1], dt)
    y = np.interp(tu, tw, l)
    y = y - y.mean()
    f = np.fft.rfftfreq(len(y), dt)
    P = np.abs(np.fft.rfft(y * np.hanning(len(y)))) ** 2
    k = 1 + int(np.argmax(P[1:]))
    wall = a[-1, 4] if a.shape[1] > 4 else float("nan")
    return {"file": path, "t": (float(tw[0]), float(tw[-1])), "c_D": float(d.mean()), "c_D_se": block(tw, d, lo, hi),
            "c_D_err": 100 * (d.mean() / CD - 1), "c_D_sd": float(d.std()), "c_L": float(l.mean()),
            "c_L_se": block(tw, l, lo, hi), "c_L_sd": float(l.std()), "period": float(1 / f[k]), "wall": wall,
            "U": float(a[w, 3].mean()) if a.shape[1] > 3 else float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--from", dest="lo", type=float, default=3.0)
    ap.add_argument("--to", dest="hi", type=float, default=None)
    a = ap.parse_args()
    for p in a.files:
        s = summary(p, a.lo, a.hi)
        print(f"{s['file']}: t in [{s['t'][0]:.2f}, {s['t'][1]:.2f}]  c_D = {s['c_D']:.3f} +- {s['c_D_se']:.3f} "
              f"({s['c_D_err']:+.1f} %, sd {s['c_D_sd']:.3f})  c_L = {s['c_L']:+.4f} +- {s['c_L_se']:.4f} "
              f"(sd {s['c_L_sd']:.3f}, period {s['period']:.3f})  U {s['U']:.4f}  wall {s['wall']:.0f} s")


if __name__ == "__main__":
    main()
