"""Figure docs/figures/collision_map.png: the collision-outcome map of `sphframe study --metric collision`
runs of scenarios/binary_collision_map.yaml, with the Ashgriz & Poo (1990) boundaries and the seed's case.

    python benchmarks/collision_map.py docs/figures/collision_map.png map_study.nc refl_study.nc \
        --D 14.13 --sigma 3.27 --rho 1.834

(D = 2 R_eq and rho the central density of the 16 x 16 drop, drop16.nc at t = 150; sigma: the model's
slab value for the shipped set-up, docs/reproduction.md "Surface tension".)  Prints per case We, x, the
outcome, the fragments, and the offset of drop A's fragment from B's along the impact axis
(`separation`) and across it (`across`), with the angle of that offset off the axis.  The seed's case is
drawn at We = rho U^2 D / sigma with its own drop (rho 1.831, D 37.5, U 0.26, x = 36/37.5), and each
`--mark U=LABEL` adds a seed-resolution run with relative velocity U at the same x.

`--reclassified reclass.json` (the file of benchmarks/collision_reclassify.py; panel "shear_viscosity=ETA")
replaces each study cell that it holds (same viscosity, x and U) by its class from the whole trajectory
(drawn filled; the study's one-frame classes of the cells it does not hold are drawn hollow), and prints
those cells' events.
"""
import argparse
import itertools
import json
import math

import numpy as np
import xarray as xr

from sphframe.analysis.collision import OUTCOMES, plot_outcome_map, study_points

ap = argparse.ArgumentParser()
ap.add_argument("png")
ap.add_argument("studies", nargs="+")
ap.add_argument("--D", type=float, required=True)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, required=True)
ap.add_argument("--mark", action="append", default=[], help="U=LABEL: a seed-resolution case to draw")
ap.add_argument("--reclassified", action="append", default=[], help="JSON of benchmarks/collision_reclassify.py")
ap.add_argument("--note", default="", help="appended to the figure's title (e.g. the energy equation's form)")
ap.add_argument("--default-panel", default="", help="the map of the studies that vary no further key (e.g. 'eta = 1')")
ap.add_argument("--panel-title", action="append", default=[],
                help="PANEL:TITLE: the title of a map, PANEL as the study names it (terms.2.shear_viscosity=0.3)")
a = ap.parse_args()
names = {v: k for k, v in OUTCOMES.items()}
pts = []
print(f"{'We':>7s} {'x':>5s} {'U':>7s}  {'panel':22s}  {'outcome':22s} {'frag':>4s} {'along':>8s} {'across':>8s} {'angle':>6s} "
      f"{'reced':>5s} {'t_end':>6s} {'steps':>6s} {'wall s':>7s}")
for path in a.studies:
    ds = xr.open_dataset(path)
    pts += [p[:4] + (a.default_panel if not p[4] else p[4],) for p in study_points(ds, a.D, a.sigma, a.rho)]
    vel = [d for d in ds["outcome"].dims if "velocity" in d][0]
    cen = [d for d in ds["outcome"].dims if "center" in d][0]
    extra = [d for d in ds["outcome"].dims if d not in (vel, cen, "repeat")]
    for combo in itertools.product(*[range(ds.sizes[d]) for d in extra]):
        sel = dict(zip(extra, combo))
        panel = ", ".join(f"{d}={ds[d].values[k]}" for d, k in sel.items()) or a.default_panel
        for i, vtxt in enumerate(ds[vel].values):
            U = 2.0 * float(np.linalg.norm(np.asarray(json.loads(str(vtxt)), float)))
            for j, ctxt in enumerate(ds[cen].values):
                b = 2.0 * abs(float(np.asarray(json.loads(str(ctxt)), float)[1]))
                c = ds.isel({vel: i, cen: j, "repeat": 0, **sel})
                code = float(c["outcome"])
                name = names.get(int(code), "?") if np.isfinite(code) else "failed: " + str(c["error"].values)[:110]
                head = f"{a.rho * U * U * a.D / a.sigma:7.3f} {b / a.D:5.2f} {U:7.4f}  {panel[-22:]:22s}"
                if not np.isfinite(code):
                    print(f"{head}  {name}")
                    continue
                s = float(c["separation"])
                acr = float(c["across"]) if "across" in c else float("nan")
                ang = math.degrees(math.atan2(abs(acr), abs(s))) if int(c["n_fragments"]) > 1 else float("nan")
                print(f"{head}  {name:22s} {int(c['n_fragments']):4d} "
                      f"{s:8.2f} {acr:8.2f} {ang:6.1f} {int(c['receding']):5d} {float(c['sim_time']):6.1f} "
                      f"{int(c['steps']):6d} {float(c['wall_time']):7.0f}")
cells = {}
for path in a.reclassified:
    for c in json.load(open(path)):
        cells[(f"shear_viscosity={c['eta']}", round(c["x"], 3), round(c["U"], 4))] = c
if cells:
    new = []
    for p in pts:
        U = math.sqrt(p[0] * a.sigma / (a.rho * a.D))
        c = cells.get((p[4], round(p[1], 3), round(U, 4)))
        new.append(p[:2] + ((OUTCOMES[c["outcome"]], p[3], p[4], True) if c else (p[2], p[3], p[4], False)))
    pts = new
    print(f"\nfrom the whole trajectory (settle time, events, the former one-frame reading at the study's end time):")
    print(f"{'eta':>4s} {'We':>5s} {'x':>4s}  {'outcome':22s} {'held':>6s} {'t_merge':>7s} {'t_pinch':>7s} {'angle':>6s} "
          f"{'a_share':>7s} {'t_end':>6s} {'steps':>6s} {'wall s':>6s}  former (t)  events")
    for c in sorted(cells.values(), key=lambda c: (-c["eta"], c["x"], c["We"])):
        pin = c["pinch"] or {}
        ev = "; ".join(f"{e['kind']} {e['t']:.1f}" for e in c["events"])
        print(f"{c['eta']:4g} {c['We']:5g} {c['x']:4g}  {c['outcome']:22s} {c['held']:6.1f} "
              f"{(c['t_first_merge'] if c['t_first_merge'] is not None else float('nan')):7.1f} "
              f"{pin.get('t', float('nan')):7.1f} {pin.get('angle', float('nan')):6.1f} {pin.get('a_share', float('nan')):7.2f} "
              f"{c['t_end']:6.1f} {c['steps']:6d} {c['wall_s']:6.0f}  {c['former_reading']} ({c['study_end']})  {ev} "
              f"{'' if c['status'] == 'ok' else c['status']}")
seed = lambda U: 1.831 * U * U * 37.5 / a.sigma  # noqa: E731
marks = [(seed(0.26), 36 / 37.5, "seed (U = 0.26), coalescence")]
for mk in a.mark:
    U, _, lab = mk.partition("=")
    marks.append((seed(float(U)), 36 / 37.5, lab))
for We, x, text in marks:
    print(f"mark: We = {We:.3g}, x = {x:.2f}: {text}")
titles = dict(pt.split(":", 1) for pt in a.panel_title)
print("wrote", plot_outcome_map(pts, a.png, marks=marks, panel_titles=titles,
                                title=f"16x16 drops (D = {a.D:g}), Wendland C2, sigma = {a.sigma:g} (slab); "
                                      f"{ds.attrs.get('machine', '')[:40]}{a.note}"))
