"""Figure docs/figures/collision_map.png and the table of the collision-outcome map, from ONE
`sphframe study --metric collision` of scenarios/binary_collision_map.yaml (docs/reproduction.md,
"Collision-outcome map"):

    python benchmarks/collision_map.py docs/figures/collision_map.png map42_study.nc \
        --D 14.13 --sigma 3.27 --rho 1.834 [--compare reclass.json] [--table map42.md]

(D = 2 R_eq and rho the central density of the 16 x 16 drop, drop16.nc at t = 150; sigma: the model's slab value
for the shipped set-up, docs/reproduction.md "Surface tension".)  Every case's label is the study metric's own,
from its whole trajectory (sphframe.analysis.collision.classify_history, settle time SETTLE_TIME: the metric ran
each case until its outcome had settled).  Prints (and writes as Markdown with --table) per cell: eta, We, x, U,
the outcome, the events, the deciding pinch-off's offset along (s) and across (a) the impact axis, its angle and
A's share, how long the outcome had held, when it settled, the end time, steps and wall seconds, and the impact's
kinetic energies (the drops' in their centre-of-mass frame: at the approach's peak, most compressed, at the
re-extension).  `--compare reclass.json` (the file of benchmarks/collision_reclassify.py, the former one-cell-at-a-
time classification; or another study file, e.g. a second run of the same study) prints, per cell, whether the label, the steps, the end time, the merge and pinch-off times
and the held time are the same, and the counts.  The seed's case is drawn at We = rho U^2 D / sigma with its own
drop (rho 1.831, D 37.5, U 0.26, x = 36/37.5), and each `--mark U=LABEL` adds a seed-resolution run with relative
velocity U at the same x.  The figure reads only the study file(s) given.
"""
import argparse
import json
import math

import numpy as np
import xarray as xr

from sphframe.analysis.collision import OUTCOMES, SETTLE_TIME, plot_outcome_map, study_cases, study_points

ap = argparse.ArgumentParser()
ap.add_argument("png")
ap.add_argument("studies", nargs="+")
ap.add_argument("--D", type=float, required=True)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, required=True)
ap.add_argument("--mark", action="append", default=[], help="U=LABEL: a seed-resolution case to draw")
ap.add_argument("--compare", action="append", default=[],
                help="JSON of benchmarks/collision_reclassify.py, or another study file (.nc)")
ap.add_argument("--table", default=None, help="write the table as Markdown to this file")
ap.add_argument("--note", default="", help="appended to the figure's title")
ap.add_argument("--panel-title", action="append", default=[],
                help="PANEL:TITLE: the title of a map, PANEL as the study names it (shear_viscosity=0.3)")
a = ap.parse_args()
names = {v: k for k, v in OUTCOMES.items()}
short = {"coalescence": "coalescence", "reflexive_separation": "reflexive", "stretching_separation": "stretching",
         "lateral_separation": "lateral", "no_merge": "no merge", "undetermined": "undetermined"}
nan = float("nan")


def f(v, fmt=".1f"):
    return "—" if v is None or not np.isfinite(v) else format(v, fmt)


def study_as_cells(path):
    """The cases of another collision study in the JSON's form (to compare two runs of the study)."""
    ds2 = xr.open_dataset(path)
    out = []
    for (We, x, code, _, panel), case in zip(study_points(ds2, a.D, a.sigma, a.rho), study_cases(ds2)):
        c = ds2.isel(case["sel"])
        g = lambda k: float(c[k])  # noqa: E731
        U = 2 * round(math.sqrt(We * a.sigma / (a.rho * a.D)) / 2, 4)
        out.append({"eta": float(panel.split("=", 1)[1]), "x": x, "U": U, "We": We,
                    "outcome": names.get(int(code), "failed") if np.isfinite(code) else "failed",
                    "steps": int(g("steps")), "t_end": g("sim_time"), "wall_s": g("wall_time"), "held": g("held"),
                    "t_first_merge": g("t_merge") if np.isfinite(g("t_merge")) else None,
                    "pinch": {"t": g("t_pinch")} if np.isfinite(g("t_pinch")) else None})
    return out


refs = {path: {(round(c["eta"], 4), round(c["x"], 3), round(c["U"], 4)): c
                for c in (study_as_cells(path) if path.endswith(".nc") else json.load(open(path)))}
        for path in a.compare}
pts, rows, cmp_rows = [], [], {path: [] for path in a.compare}
for path in a.studies:
    ds = xr.open_dataset(path)
    for (We, x, code, label, panel), case in zip(study_points(ds, a.D, a.sigma, a.rho), study_cases(ds)):
        c = ds.isel(case["sel"])
        eta = float(panel.split("=", 1)[1]) if panel.startswith("shear_viscosity=") else nan
        U = math.sqrt(We * a.sigma / (a.rho * a.D))
        pts.append((We, x, code, label, panel, True))
        g = {k: float(c[k]) if k in c else nan for k in ("t_merge", "merges", "pinch_offs", "other_events", "t_pinch", "separation",
                                       "across", "angle", "a_share", "held", "t_settled", "sim_time", "steps",
                                       "wall_time", "ekin_start", "ekin_impact", "ekin_compressed", "ekin_rebound")}
        err = str(c["error"].values)
        name = names.get(int(code), "?") if np.isfinite(code) else "failed"
        ev = f"merge {f(g['t_merge'])}" if np.isfinite(g["t_merge"]) else "no merge"
        if g["merges"] > 1:
            ev += f", {int(g['merges'])} merges"
        if g["pinch_offs"]:
            ev += f", {int(g['pinch_offs'])} pinch-off" + ("s" if g["pinch_offs"] > 1 else "") + \
                (f" (deciding {f(g['t_pinch'])})" if np.isfinite(g["t_pinch"]) else "")
        if g["other_events"] > 0:
            ev += f"; {int(g['other_events'])} break-up/join"
        pin = "—" if not np.isfinite(g["t_pinch"]) else \
            f"{g['separation']:+.1f}, {g['across']:+.1f}, {g['angle']:.0f}°, {g['a_share']:.2f}"
        rows.append((eta, x, We, [f"{eta:g}", f"{We:.3g}", f"{x:g}", f"{2 * round(U / 2, 4):.4f}",
                                  short.get(name, name) if not err else f"failed: {err[:60]}", ev, pin, f(g["held"]),
                                  f(g["t_settled"]), f(g["sim_time"]), f"{g['steps']:.0f}", f(g["wall_time"], ".0f"),
                                  f(g["ekin_impact"], ".2f"), f(g["ekin_compressed"], ".2f"), f(g["ekin_rebound"], ".2f")]))
        for path, ref in refs.items():
            r = ref.get((round(eta, 4), round(x, 3), round(2 * round(U / 2, 4), 4)))
            if r is None:
                continue
            same = {"label": r["outcome"] == name, "steps": int(r["steps"]) == int(g["steps"]),
                    "t_end": abs(r["t_end"] - g["sim_time"]) < 1e-9,
                    "t_merge": (r["t_first_merge"] is None and not np.isfinite(g["t_merge"]))
                    or (r["t_first_merge"] is not None and abs(r["t_first_merge"] - g["t_merge"]) < 1e-3),
                    "held": abs(r["held"] - g["held"]) < 1e-3,
                    "t_pinch": ((r["pinch"] or {}).get("t") is None and not np.isfinite(g["t_pinch"]))
                    or (r["pinch"] is not None and abs(r["pinch"]["t"] - g["t_pinch"]) < 1e-3)}
            cmp_rows[path].append((eta, We, x, r["outcome"], name, r["steps"], int(g["steps"]), r["t_end"], g["sim_time"],
                             r["wall_s"], g["wall_time"], same))
rows.sort(key=lambda r: (-r[0], r[1], r[2]))
head = ["η", "We", "x", "U", "outcome", "events (time)", "pinch-off: s, a, angle, A's share", "held", "settled at",
        "t_end", "steps", "wall s", "E_k impact", "compressed", "rebound"]
md = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + ["| " + " | ".join(r[3]) + " |" for r in rows]
print("\n".join(md))
if a.table:
    with open(a.table, "w") as fh:
        fh.write("\n".join(md) + "\n")
counts = {}
for p in pts:
    k = names.get(int(p[2]), "?") if np.isfinite(p[2]) else "failed"
    counts[k] = counts.get(k, 0) + 1
print(f"\n{len(pts)} cases: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) + f" (settle time {SETTLE_TIME:g})")
for path, crow in cmp_rows.items():
    keys = ["label", "steps", "t_end", "t_merge", "t_pinch", "held"]
    print(f"\nagainst {path} ({len(crow)} cells of {len(pts)} found):")
    for k in keys:
        print(f"  {k}: {sum(r[-1][k] for r in crow)} of {len(crow)} the same")
    for r in crow:
        if not all(r[-1].values()):
            print(f"  differs: eta={r[0]:g} We={r[1]:.3g} x={r[2]:g}: label {r[3]} -> {r[4]}, steps {r[5]} -> {r[6]}, "
                  f"t_end {r[7]:.2f} -> {r[8]:.2f}; " + ", ".join(k for k in keys if not r[-1][k]))
    w_old, w_new = sum(r[9] for r in crow), sum(r[10] for r in crow)
    print(f"  wall seconds of the runs, summed: {w_old:.0f} (compared file) against {w_new:.0f} (this study)")
print(f"study wall time: {ds.attrs.get('study_wall_time_s')} s on {ds.attrs.get('executor')}; {ds.attrs.get('machine')}; "
      f"{ds.attrs.get('failed_cases')} failed of {ds.attrs.get('cases')}")
seed = lambda U: 1.831 * U * U * 37.5 / a.sigma  # noqa: E731
marks = [(seed(0.26), 36 / 37.5, "seed (U = 0.26), coalescence")]
for mk in a.mark:
    U, _, lab = mk.partition("=")
    marks.append((seed(float(U)), 36 / 37.5, lab))
for We, x, text in marks:
    print(f"mark: We = {We:.3g}, x = {x:.2f}: {text}")
titles = dict(pt.split(":", 1) for pt in a.panel_title)
print("wrote", plot_outcome_map(pts, a.png, marks=marks, panel_titles=titles,
                                title=f"one sphframe study, {len(pts)} cases: 16x16 drops (D = {a.D:g}), Wendland C2, "
                                      f"sigma = {a.sigma:g} (slab), classified from the trajectory (settle "
                                      f"{SETTLE_TIME:g}){a.note}"))
