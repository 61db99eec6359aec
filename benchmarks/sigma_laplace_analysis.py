"""Laplace law over drop radii with the seed set-up (docs/reproduction.md, "Surface tension"), after
benchmarks/sigma_laplace_wendland.sh.

    python benchmarks/sigma_laplace_analysis.py [--since T] [--table out.md] [--plot fig.png] [--slab 3.27] \
        runs/disk_R12.nc runs/disk_R18.nc ...

For each drop: the interior pressure p_in(t) frame by frame (mean p + p_coh of the particles deeper than
2H = 12 below the equivalent-disk surface, at least the inner 30 % of the radius: the definition of
``sphframe surface-tension``, and a second one, deeper than 3H, to show the choice does not matter), the
equivalent radius R(t) and the mean temperature, printed in windows of 4 time units so that one can see the
pressure settle; then the mean over t >= since (default 16) with its block standard error, p_in R, and the fits
over the drops: Laplace dp = sigma/R + c (sphframe.analysis.drops.laplace_surface_tension), through the origin
dp = sigma/R, and Tolman dp = sigma_inf/R - 2 delta sigma_inf/R^2 (sphframe.analysis.drops.tolman_fit),
weighted by nothing (each drop counts once).  The interior pressure rings with the drop's breathing (acoustic)
mode, period about 2 pi R / (2.405 c) = 0.28 R, barely damped; besides the plain mean over t >= since, the offset
C of the least-squares fit p_in(t) = C + exp(-gamma t)(a cos wt + b sin wt)
(sphframe.analysis.drops.fit_damped_oscillation) is given, which does not need whole periods; the fits over the
drops are made with both ("mean" and "fit").
"""
from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

from sphframe.analysis.drops import (centre_of_mass, equivalent_radius, fit_damped_oscillation,
                                     laplace_surface_tension, tolman_fit)
from sphframe.analysis.pressure_tensor import block_mean

H = 6.0  # the cohesion support of drop_formation.yaml


def series(path):
    ds = xr.open_dataset(path)
    t = ds["time"].values
    rows = []
    m = ds["m"].values if "time" not in ds["m"].dims else None
    for k in range(len(t)):
        f = ds.isel(time=k)
        x = f["x"].values
        mk = m if m is not None else f["m"].values
        rho = f["rho"].values
        p = f["p"].values + (f["p_coh"].values if "p_coh" in f else 0.0)
        c = centre_of_mass(x, mk)
        R = equivalent_radius(mk, rho, 2)
        r = np.linalg.norm(x - c, axis=1)
        in2 = r <= max(R - 2 * H, 0.3 * R)
        in3 = r <= max(R - 3 * H, 0.3 * R)
        T = float(np.sum(mk * f["T"].values) / mk.sum())
        rows.append((t[k], R, p[in2].mean(), p[in3].mean(), rho[in2].mean(), T, int(in2.sum())))
    ds.close()
    return np.array(rows)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--since", type=float, default=16.0)
    ap.add_argument("--window", type=float, default=4.0)
    ap.add_argument("--table", default=None, help="also write the summary as a markdown table here")
    ap.add_argument("--plot", default=None, help="figure: p_in(t) per drop, and p_in against 1/R with the fits")
    ap.add_argument("--slab", type=float, default=3.27, help="the slab sigma to draw as sigma/R (seed set-up: 3.27)")
    a = ap.parse_args(argv)
    summary, curves = [], []
    for path in a.runs:
        s = series(path)
        curves.append((path, s))
        t = s[:, 0]
        print(f"\n{path}: {len(t)} frames to t = {t[-1]:g}, {int(s[-1, 6])} particles in the 2H interior")
        print(f"{'t window':>12} {'R_eq':>7} {'p_in(2H)':>9} {'p_in(3H)':>9} {'rho_in':>7} {'T':>6} {'p_in R':>7}")
        edges = np.arange(0.0, t[-1] + a.window, a.window)
        for lo, hi in zip(edges[:-1], edges[1:]):
            w = (t >= lo) & (t < hi)
            if not w.any():
                continue
            R, p2, p3, rho, T = (s[w, j].mean() for j in (1, 2, 3, 4, 5))
            print(f"{lo:5.0f}-{hi:<5.0f} {R:7.3f} {p2:9.4f} {p3:9.4f} {rho:7.4f} {T:6.3f} {p2 * R:7.3f}")
        sel = t >= a.since
        b2, b3 = block_mean(s[sel, 2]), block_mean(s[sel, 3])
        R = float(s[sel, 1].mean())
        fit = fit_damped_oscillation(t[sel], s[sel, 2])
        summary.append(dict(path=path, R=R, p=b2["mean"], err=b2["error"], p3=b3["mean"], err3=b3["error"],
                            pfit=fit["offset"], wfit=fit["omega"], afit=fit["amplitude"],
                            rho=float(s[sel, 4].mean()), T=float(s[sel, 5].mean()), t1=float(t[-1]), n=int(sel.sum())))
        print(f"t >= {a.since:g} ({int(sel.sum())} frames): R = {R:.3f}, p_in = {b2['mean']:.4f} +- {b2['error']:.4f} "
              f"(3H: {b3['mean']:.4f} +- {b3['error']:.4f}), p_in R = {b2['mean'] * R:.3f} +- {b2['error'] * R:.3f}; "
              f"fit: offset {fit['offset']:.4f} (p R {fit['offset'] * R:.3f}), amplitude {fit['amplitude']:.3f}, "
              f"period {fit['period']:.2f}, damping {fit['gamma']:.3g}")
    lines = ["| drop | R_eq | R/H | frames (t >= since) | to t | T | rho_in | p_in (2H), mean | p_in (3H), mean | p_in R, mean "
             "| p_in, fit offset | p_in R, fit | breathing period, amplitude |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in summary:
        lines.append(f"| {d['path'].split('/')[-1]} | {d['R']:.2f} | {d['R'] / H:.1f} | {d['n']} | {d['t1']:g} | {d['T']:.3f} "
                     f"| {d['rho']:.4f} | {d['p']:.4f} ± {d['err']:.4f} | {d['p3']:.4f} ± {d['err3']:.4f} "
                     f"| {d['p'] * d['R']:.2f} ± {d['err'] * d['R']:.2f} | {d['pfit']:.4f} | {d['pfit'] * d['R']:.2f} "
                     f"| {2 * np.pi / d['wfit']:.1f}, {d['afit']:.3f} |")
    R = np.array([d["R"] for d in summary])
    e = np.array([d["err"] for d in summary])
    for label, key in (("mean", "p"), ("fit", "pfit")):
        p = np.array([d[key] for d in summary])
        lines += ["", f"p_in from the {label}:"] + fits(R, p, e)
    text = "\n".join(lines)
    print("\n" + text)
    if a.plot:
        plot(a.plot, curves, summary, a.since, a.slab)
    if a.table:
        with open(a.table, "w") as fh:
            fh.write(text + "\n")


def plot(out, curves, summary, since, slab):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for (path, s), d in zip(curves, summary):
        ax.plot(s[:, 0], s[:, 2] * d["R"], lw=0.8, label=f"R = {d['R']:.1f} ({d['R'] / H:.0f}H)")
    ax.axhline(slab, color="k", ls="--", lw=0.8, label=f"slab sigma = {slab:g}")
    ax.axvline(since, color="0.5", ls=":", lw=0.8)
    ax.set_xlabel("t")
    ax.set_ylabel("p_in(t) R")
    ax.set_ylim(-4, 12)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("interior pressure x radius (breathing mode)")
    R = np.array([d["R"] for d in summary])
    p = np.array([d["p"] for d in summary])
    e = np.array([d["err"] for d in summary])
    pf = np.array([d["pfit"] for d in summary])
    bx.errorbar(1 / R, p, yerr=e, fmt="o", label="mean over t >= since (block s.e.)")
    bx.plot(1 / R, pf, "x", label="offset of the damped-sinusoid fit")
    u = np.linspace(0, 1.05 / R.min(), 50)
    bx.plot(u, slab * u, "k--", lw=0.8, label=f"slab: {slab:g} / R")
    if len(R) >= 3:
        sig, c0, _ = laplace_surface_tension(R, p)
        st, delta, _ = tolman_fit(R, p)
        bx.plot(u, sig * u + c0, lw=0.8, label=f"Laplace fit: {sig:.2f}/R + {c0:.3f}")
        bx.plot(u, st * u - 2 * delta * st * u**2, lw=0.8, label=f"Tolman fit: sigma_inf {st:.2f}, delta {delta:.2f}")
    bx.set_xlabel("1 / R")
    bx.set_ylabel("p_in")
    bx.set_xlim(0, None)
    bx.legend(fontsize=7)
    bx.set_title("Laplace law, seed set-up (Wendland C2, H = 6)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


def fits(R, p, e):
    lines = []
    if len(R) >= 3:
        sig, c0, rms = laplace_surface_tension(R, p)
        s0 = float(np.sum(p / R) / np.sum(1 / R**2))
        w = 1 / np.maximum(e, 1e-6) ** 2
        s0w = float(np.sum(w * p / R) / np.sum(w / R**2))
        st, delta, rmst = tolman_fit(R, p)
        lines += [f"- Laplace, dp = sigma/R + c: sigma = {sig:.3f}, c = {c0:.4f} (rms {rms:.2g})",
                  f"- through the origin, dp = sigma/R: sigma = {s0:.3f} (weighted by 1/err^2: {s0w:.3f})",
                  f"- Tolman, dp = sigma_inf/R - 2 delta sigma_inf/R^2: sigma_inf = {st:.3f}, delta = {delta:.3f} (rms {rmst:.2g})"]
        big = R >= 3 * H
        if big.sum() >= 3:
            sb, cb, _ = laplace_surface_tension(R[big], p[big])
            tb, db, _ = tolman_fit(R[big], p[big])
            lines.append(f"- drops with R >= 3H only: Laplace sigma = {sb:.3f} (c = {cb:.4f}); Tolman sigma_inf = {tb:.3f}, "
                         f"delta = {db:.3f}")
    return lines


if __name__ == "__main__":
    main()
