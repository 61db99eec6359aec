"""The viscosity hypothesis of the collision-outcome map, tested on the study's own impact energies
(docs/reproduction.md, "Collision-outcome map", "Where viscosity moves the boundaries").

    python benchmarks/collision_viscosity.py map42_study.nc [--D 14.13 --sigma 3.27 --rho 1.834]

The hypothesis: the viscous dissipation during the compression and re-extension uses up the kinetic energy that
an inviscid balance (Ashgriz & Poo 1990) leaves for a separation, so a higher viscosity needs a higher We.  The
`collision` metric records, per case, the drops' kinetic energy in their centre-of-mass frame at the approach's
peak (``ekin_impact``), most compressed (``ekin_compressed``) and at the re-extension (``ekin_rebound``;
sphframe.analysis.collision.impact_energies).  Two predictions are checked, per impact parameter x:

1. at a fixed We, the share the impact gives back, ``ekin_rebound / ekin_impact``, falls as eta rises;
2. if the energy left after the impact is what decides, one threshold of ``ekin_rebound`` separates the
   coalescences from the separations at every eta: the largest rebound of a coalescence lies below the
   smallest rebound of a separation.

3. the boundary's shift follows the dissipation estimate: in 2D the viscous dissipation of a collision is
   about eta (U/D)^2 D^2 (D/U) = eta U D against a kinetic energy rho U^2 D^2, a share ~ 1/Re = Oh/sqrt(We)
   (Re = rho U D/eta = sqrt(We)/Oh, Oh = eta/sqrt(rho sigma D)).  So the energy left for a separation is
   about We (1 - c/Re), and a separation needs We (1 - c/Re) > We_0 with one c and one inviscid threshold
   We_0 for every eta.  For each x the script scans c (0-300) and prints the c for which some We_0 puts every
   cell of every eta on its side (the labels' brackets are consistent with the form), and the We_0 range at
   those c; c = 0 (no viscous shift) is the test that viscosity moves the boundary at all.

Prints per x and eta the cells (We, outcome, the three energies, the share), the test of 1 (per We seen at
several eta), of 2 (the two numbers and whether they are ordered) and of 3.
"""
import argparse
import math

import numpy as np
import xarray as xr

from sphframe.analysis.collision import OUTCOMES, study_cases, study_points

ap = argparse.ArgumentParser()
ap.add_argument("study")
ap.add_argument("--D", type=float, default=14.13)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, default=1.834)
a = ap.parse_args()
names = {v: k for k, v in OUTCOMES.items()}
ds = xr.open_dataset(a.study)
cells = []
for (We, x, code, _, panel), case in zip(study_points(ds, a.D, a.sigma, a.rho), study_cases(ds)):
    c = ds.isel(case["sel"])
    cells.append({"eta": float(panel.split("=", 1)[1]), "We": round(We, 1), "x": round(x, 3),
                  "outcome": names.get(int(code), "?") if math.isfinite(code) else "failed",
                  **{k: float(c[k]) for k in ("ekin_start", "ekin_impact", "ekin_compressed", "ekin_rebound",
                                              "t_compressed", "t_rebound", "t_merge")}})
for x in sorted({c["x"] for c in cells}):
    print(f"\nx = {x:g}")
    print(f"{'eta':>5s} {'We':>6s}  {'outcome':22s} {'E_start':>8s} {'E_impact':>8s} {'E_compr':>8s} {'E_rebound':>9s} "
          f"{'share':>6s} {'t_merge':>7s} {'t_compr':>7s} {'t_reb':>6s}")
    cx = sorted((c for c in cells if c["x"] == x), key=lambda c: (-c["eta"], c["We"]))
    for c in cx:
        share = c["ekin_rebound"] / c["ekin_impact"]
        print(f"{c['eta']:5g} {c['We']:6g}  {c['outcome']:22s} {c['ekin_start']:8.2f} {c['ekin_impact']:8.2f} "
              f"{c['ekin_compressed']:8.2f} {c['ekin_rebound']:9.2f} {share:6.3f} {c['t_merge']:7.1f} "
              f"{c['t_compressed']:7.1f} {c['t_rebound']:6.1f}")
    print("  1. share given back at a fixed We, by eta (falls as eta rises?):")
    for We in sorted({c["We"] for c in cx}):
        row = sorted((c for c in cx if c["We"] == We), key=lambda c: c["eta"])
        if len(row) < 2:
            continue
        sh = [c["ekin_rebound"] / c["ekin_impact"] for c in row]
        ok = all(np.isfinite(sh)) and all(s1 > s2 for s1, s2 in zip(sh, sh[1:]))
        print(f"     We {We:g}: " + ", ".join(f"eta {c['eta']:g} {s:.3f}" for c, s in zip(row, sh))
              + f"  -> {'yes' if ok else 'no'}")
    coal = [c["ekin_rebound"] for c in cx if c["outcome"] == "coalescence" and np.isfinite(c["ekin_rebound"])]
    sep = [c["ekin_rebound"] for c in cx if c["outcome"].endswith("separation") and np.isfinite(c["ekin_rebound"])]
    if coal and sep:
        print(f"  2. one rebound threshold for every eta? largest rebound of a coalescence {max(coal):.2f}, smallest "
              f"of a separation {min(sep):.2f} -> {'yes' if max(coal) < min(sep) else 'no'}")
    oh = {eta: eta / math.sqrt(a.rho * a.sigma * a.D) for eta in {c["eta"] for c in cx}}
    feas = []
    for cc in np.arange(0.0, 300.01, 0.5):
        eff = [(c["We"] * (1 - cc * oh[c["eta"]] / math.sqrt(c["We"])), c["outcome"]) for c in cx]
        lo = max([e for e, o in eff if o == "coalescence"], default=-np.inf)
        hi = min([e for e, o in eff if o.endswith("separation")], default=np.inf)
        if lo < hi:
            feas.append((cc, lo, hi))
    print("  3. We (1 - c/Re) > We_0 for every eta (Oh " + ", ".join(f"{oh[e]:.4f} at eta {e:g}" for e in sorted(oh)) + "):")
    if not feas:
        print("     no c in 0-300 is consistent with the labels")
    else:
        cs = [f[0] for f in feas]
        print(f"     consistent for c in [{min(cs):g}, {max(cs):g}] (step 0.5; {len(cs)} values); c = 0 "
              f"{'consistent' if 0.0 in cs else 'not consistent'}")
        mid = feas[len(feas) // 2]
        print(f"     at c = {mid[0]:g}: We_0 in ({mid[1]:.2f}, {mid[2]:.2f}]; at c = {feas[0][0]:g}: "
              f"({feas[0][1]:.2f}, {feas[0][2]:.2f}]; at c = {feas[-1][0]:g}: ({feas[-1][1]:.2f}, {feas[-1][2]:.2f}]")
    miss = [c for c in cx if not np.isfinite(c["ekin_rebound"])]
    if miss:
        print("  no rebound found (no extremum within the settle time): " + ", ".join(f"eta {c['eta']:g} We {c['We']:g}" for c in miss))
