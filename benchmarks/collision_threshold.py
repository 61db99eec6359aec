"""How robust the collision-outcome map's labels are to the lateral-separation threshold (docs/reproduction.md,
"Collision-outcome map", "Robustness to the 60-degree threshold").

    python benchmarks/collision_threshold.py map42_study.nc [--angles 30,45,60,75,85] [--D 14.13 --sigma 3.27 --rho 1.834]
    python benchmarks/collision_threshold.py reclass.json [--angles 30,45,60,75,85]

Reads a ``sphframe study --metric collision`` file (``.nc``: per case the outcome and the deciding pinch-off's
``separation``, ``across``, ``angle``, ``a_share``; We from the velocities with ``--D``, ``--sigma``, ``--rho``)
or the JSON of ``benchmarks/collision_reclassify.py`` (one entry per cell: the outcome from the whole
trajectory and, for a separation, the pinch-off that began the last separated period, with its offset
s along and a across the impact axis).  In :func:`sphframe.analysis.collision.classify_history` the
threshold enters only there: a separated period takes the class of its pinch-off, lateral when the offset
lies more than the threshold off the axis, else stretching (s > 0) or reflexive (s < 0); coalescence,
no-merge, undetermined and the settle times do not depend on it (the provisional outcome of every frame of
a separated period is that one class).  So each cell's label at another threshold follows exactly from
the stored pinch-off, without rerunning anything.  Prints, per threshold, the number of cells per class
and every cell whose label differs from the one at 60 degrees, and the interval of thresholds over which
each separated cell keeps its label (its pinch-off angle is the edge).
"""
from __future__ import annotations

import argparse
import json
import math
from collections import Counter

ap = argparse.ArgumentParser()
ap.add_argument("reclassified", nargs="+", help="study files (.nc) or JSON files of benchmarks/collision_reclassify.py")
ap.add_argument("--angles", default="30,45,60,75,85", help="thresholds in degrees off the impact axis")
ap.add_argument("--D", type=float, default=14.13)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, default=1.834)
a = ap.parse_args()


def study_cells(path):
    """The cases of a collision study as the JSON's cells (eta, We, x, outcome, pinch)."""
    import xarray as xr

    from sphframe.analysis.collision import OUTCOMES, study_cases, study_points

    names = {v: k for k, v in OUTCOMES.items()}
    ds = xr.open_dataset(path)
    out = []
    for (We, x, code, _, panel), case in zip(study_points(ds, a.D, a.sigma, a.rho), study_cases(ds)):
        c = ds.isel(case["sel"])
        pinch = None
        if math.isfinite(float(c["t_pinch"])):
            pinch = {k: float(c[k]) for k in ("separation", "across", "angle", "a_share")}
        out.append({"eta": float(panel.split("=", 1)[1]) if "=" in panel else float("nan"), "We": round(We, 1),
                    "x": round(x, 3), "outcome": names.get(int(code), "failed") if math.isfinite(code) else "failed",
                    "pinch": pinch})
    return out


cells = []
for path in a.reclassified:
    cells += study_cells(path) if path.endswith(".nc") else json.load(open(path))
angles = [float(v) for v in a.angles.split(",")]


def label(cell, theta):
    """The cell's outcome with the lateral threshold ``theta`` (degrees), from its stored pinch-off."""
    p = cell.get("pinch")
    if cell["outcome"] not in ("lateral_separation", "stretching_separation", "reflexive_separation") or not p:
        return cell["outcome"]
    s, across = p["separation"], p["across"]
    off = math.degrees(math.atan2(abs(across), abs(s)))
    if off > theta:
        return "lateral_separation"
    return "stretching_separation" if s > 0 else "reflexive_separation"


# the stored labels are the 60-degree rule's: check that the relabelling reproduces them
bad = [c for c in cells if label(c, 60.0) != c["outcome"]]
assert not bad, [(c["eta"], c["We"], c["x"], c["outcome"]) for c in bad]
short = {"coalescence": "coal", "lateral_separation": "lateral", "stretching_separation": "stretching",
         "reflexive_separation": "reflexive", "no_merge": "no merge", "undetermined": "undetermined", "failed": "failed"}
print(f"{len(cells)} cells from {', '.join(a.reclassified)}")
print("| threshold | " + " | ".join(short.values()) + " | cells that differ from 60 degrees |")
print("|---" * (len(short) + 2) + "|")
for th in angles:
    n = Counter(label(c, th) for c in cells)
    diff = [f"eta {c['eta']:g}, We {c['We']:g}, x {c['x']:g}: {short[c['outcome']]} -> {short[label(c, th)]}"
            f" (pinch-off {c['pinch']['angle']:.1f} deg)" for c in cells if label(c, th) != c["outcome"]]
    print(f"| {th:g} | " + " | ".join(str(n.get(k, 0)) for k in short) + " | " + ("; ".join(diff) or "none") + " |")
print("\nseparated cells, their pinch-off angle off the impact axis and the thresholds that keep their label:")
for c in sorted((c for c in cells if c.get("pinch") and c["outcome"] != "coalescence"), key=lambda c: c["pinch"]["angle"]):
    ang = c["pinch"]["angle"]
    keep = f"threshold < {ang:.1f}" if c["outcome"] == "lateral_separation" else f"threshold > {ang:.1f}"
    print(f"  eta {c['eta']:g}, We {c['We']:g}, x {c['x']:g}: {short[c['outcome']]}, s = {c['pinch']['separation']:+.1f},"
          f" a = {c['pinch']['across']:+.1f}, angle {ang:.1f} deg, A's share {c['pinch']['a_share']:.2f}: kept for {keep}")
