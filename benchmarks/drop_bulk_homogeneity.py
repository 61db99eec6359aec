"""Bulk homogeneity of drop-formation runs, frame by frame (docs/reproduction.md, "Bulk pairing").

    python benchmarks/drop_bulk_homogeneity.py LABEL=RUN.nc [LABEL=RUN.nc ...] [--plot PNG] [--table MD]

For every frame of every run: the interior clustering index (std/mean of the nearest-neighbour
distances of the particles deeper than H = 6 below the equivalent-disk surface), the smallest
nearest-neighbour distance over all particles (in units of dp = 0.75), the fraction of particles
with a neighbour closer than dp/2, the minimum temperature, the maximum density and the relative
total-energy drift (kinetic + internal).  ``--table`` writes them as markdown, ``--plot`` draws the
index and the smallest pair distance against t.
"""
from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

from sphframe.analysis import drops

DP, EXCLUDE = 0.75, 6.0


def frames(path):
    ds = xr.open_dataset(path)
    rows, e0 = [], None
    for k in range(ds.sizes["time"]):
        fr = ds.isel(time=k)
        x, m, rho, v, U = (fr[n].values for n in ("x", "m", "rho", "v", "U"))
        if not np.all(np.isfinite(x)):
            break
        h = drops.bulk_homogeneity(x, m, rho, DP, EXCLUDE)
        e = float(np.sum(m * (0.5 * np.sum(v * v, 1) + U)))
        e0 = e if e0 is None else e0
        rows.append({"t": float(fr.time), **h, "T_min": float(fr["T"].values.min()),
                     "rho_max": float(rho.max()), "dE/E": (e - e0) / abs(e0)})
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", help="LABEL=path.nc")
    ap.add_argument("--plot")
    ap.add_argument("--table")
    a = ap.parse_args()
    data = {}
    for spec in a.runs:
        label, path = spec.split("=", 1)
        data[label] = frames(path)
    lines = []
    for label, rows in data.items():
        late = [r for r in rows if r["t"] >= 5]
        lines.append(f"{label}: t = {rows[0]['t']:g}..{rows[-1]['t']:g}, interior index max (t >= 5) "
                     f"{max(r['index_interior'] for r in late):.3f}, min pair {min(r['min_pair'] for r in rows):.3f} dp, "
                     f"paired max {max(r['paired'] for r in rows):.3f}, T_min {min(r['T_min'] for r in rows):.3g}, "
                     f"rho_max {max(r['rho_max'] for r in rows):.3f}, final dE/E {rows[-1]['dE/E']:.2e}")
    print("\n".join(lines))
    if a.table:
        with open(a.table, "w") as fh:
            for label, rows in data.items():
                fh.write(f"\n### {label}\n\n| t | interior index | index | min pair / dp | paired < dp/2 | T_min | rho_max | dE/E |\n"
                         "|---|---|---|---|---|---|---|---|\n")
                for r in rows:
                    fh.write(f"| {r['t']:g} | {r['index_interior']:.3f} | {r['index']:.3f} | {r['min_pair']:.3f} | "
                             f"{r['paired']:.3f} | {r['T_min']:.3g} | {r['rho_max']:.3f} | {r['dE/E']:.2e} |\n")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for label, rows in data.items():
            t = [r["t"] for r in rows]
            ax[0].plot(t, [r["index_interior"] for r in rows], label=label)
            ax[1].semilogy(t, [max(r["min_pair"], 1e-4) for r in rows], label=label)
        ax[0].set(xlabel="t", ylabel="interior clustering index (std/mean of NN distance)")
        ax[1].axhline(0.5, color="k", lw=0.8, ls="--")
        ax[1].set(xlabel="t", ylabel="closest pair / dp")
        ax[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)


if __name__ == "__main__":
    main()
