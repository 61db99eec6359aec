"""Re-classify cells of the collision-outcome map from their whole trajectory (docs/reproduction.md,
"Collision-outcome map", "Classified from the whole trajectory").

    cd /work/runs/seed7          # the folder of drop16.nc
    python benchmarks/collision_reclassify.py scenarios/binary_collision_map.yaml --out reclass.json \
        --cell 0.1:20:1 --cell 1:40:0.5 ... [--settle 60] [--t-max 150]

Each cell ``ETA:WE:X`` is run on its own, one after another, with the map's set-up (the study's overrides:
U = sqrt(We sigma / (rho_c D)) relative, half per drop, rounded to 4 decimals per drop as in the study;
b = x D; centres sqrt((D + 3)^2 - b^2) apart along the motion; ``terms.2.shear_viscosity = ETA``), in
chunks of 5 time units (the scenario's output times, where the run's steps land anyway, so the trajectory
is the study's own up to its end time), with a :class:`sphframe.analysis.collision.CollisionTracker`
sampling the bodies every 0.5.  A cell stops as soon as its outcome has settled
(:func:`~sphframe.analysis.collision.classify_history`: the last provisional outcome held for
``--settle``), or at ``--t-max`` (then it is ``undetermined``).  ``--set KEY=VALUE`` adds overrides to
every cell (e.g. another drop file, or ``terms.2.pressure_work=symmetric``).  Each finished cell is appended to the
JSON file ``--out`` at once (the cell's set-up, the outcome, the events, the per-sample body counts and
the study's end time ``10/U + 60`` with the last-frame class of the sample nearest to it, as the former
map read it); cells already in the file are skipped, so the script can be restarted.

The whole map now runs as one study that does the same inside ``sphframe study`` (the ``collision`` metric's
runner, :func:`sphframe.analysis.collision.run_until_settled`; ``--vary @scenarios/studies/collision_map_cells.yaml``),
with the same steps and labels; this script is kept for single cells, other settle times and other drops.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np

import sphframe
from sphframe.analysis.collision import CollisionTracker, classify_collision, classify_history, pair_offset
from sphframe.simulation import SimulationError

ap = argparse.ArgumentParser()
ap.add_argument("scenario")
ap.add_argument("--cell", action="append", default=[], help="ETA:WE:X (shear viscosity, Weber number, b/D)")
ap.add_argument("--out", required=True)
ap.add_argument("--D", type=float, default=14.13)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, default=1.834)
ap.add_argument("--settle", type=float, default=60.0)
ap.add_argument("--t-max", type=float, default=150.0)
ap.add_argument("--every", type=float, default=0.5)
ap.add_argument("--chunk", type=float, default=5.0)
ap.add_argument("--set", action="append", default=[], help="KEY=VALUE: a further override of every cell")
a = ap.parse_args()

done = json.load(open(a.out)) if os.path.exists(a.out) else []
keys = {(c["eta"], c["We"], c["x"]) for c in done}


def rnd(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else (round(v, 4) if isinstance(v, float) else v)


for spec in a.cell:
    eta, We, x = (float(s) for s in spec.split(":"))
    if (eta, We, x) in keys:
        print(f"cell eta={eta:g} We={We:g} x={x:g}: in {a.out} already")
        continue
    half = round(0.5 * math.sqrt(We * a.sigma / (a.rho * a.D)), 4)
    U = 2 * half
    b = x * a.D
    dist = math.sqrt((a.D + 3.0) ** 2 - b * b)
    ov = [f"particles.0.initial_condition.velocity=[{half},0.0]", f"particles.1.initial_condition.velocity=[{-half},0.0]",
          f"particles.0.initial_condition.center=[{-dist / 2:.4f},{b / 2:.4f}]",
          f"particles.1.initial_condition.center=[{dist / 2:.4f},{-b / 2:.4f}]",
          f"terms.2.shear_viscosity={eta}", *a.set]
    study_end = round(10.0 / U + 60.0, 1)
    sim = sphframe.load(a.scenario, ov)
    tr = CollisionTracker(sim, every=a.every)
    t0 = time.perf_counter()
    status, r, k = "ok", None, 0
    while True:
        k += 1
        try:
            sim.run(end_time=min(a.t_max, k * a.chunk), progress=tr)
        except SimulationError as exc:
            status = f"failed: {exc}".replace("\n", " ")[:300]
            break
        tr.record_now(sim)
        r = classify_history(tr.times, tr.frames, tr.u_rel, a.settle)
        if r["settled"] or sim.time >= a.t_max * (1 - 1e-12):
            break
    wall = time.perf_counter() - t0
    if r is None:
        r = classify_history(tr.times, tr.frames, tr.u_rel, a.settle)
    # the former map's reading: the last-frame class of the sample nearest the study's end time
    ts = np.asarray(tr.times)
    ks = int(np.argmin(np.abs(ts - study_end)))
    bodies = tr.frames[ks]
    former = "coalescence" if len(bodies) < 2 else pair_offset(bodies, tr.u_rel)["outcome"]
    if ts[-1] < study_end - a.every:
        former = None  # stopped before the study's end time
    f = sim.fields
    last = classify_collision(f["x"][tr.sel], f["v"][tr.sel], f["m"][tr.sel], tr.in_a, tr.u_rel, tr.link)
    cell = {"eta": eta, "We": We, "x": x, "U": U, "overrides": ov, "status": status, "t_end": sim.time,
            "steps": sim.step, "wall_s": round(wall, 1), "settle_time": a.settle, "outcome": r["outcome"],
            "provisional": r["provisional"], "settled": r["settled"], "held_since": r["held_since"], "held": r["held"],
            "t_settled": rnd(r["t_settled"]), "t_first_merge": rnd(r["t_first_merge"]),
            "events": [{kk: rnd(vv) for kk, vv in e.items()} for e in r["events"]],
            "pinch": None if r["pinch"] is None else {kk: rnd(vv) for kk, vv in r["pinch"].items()},
            "last_frame": {kk: rnd(vv) if not isinstance(vv, (bool, str)) else vv for kk, vv in last.items()},
            "study_end": study_end, "study_sample_t": float(ts[ks]), "former_reading": former,
            "T_min_end": float(f["T"].min()),
            "samples": [[round(t, 3), [[bd["n"], bd["n_a"]] for bd in fr]] for t, fr in zip(tr.times, tr.frames)]}
    done.append(cell)
    with open(a.out + ".tmp", "w") as fh:
        json.dump(done, fh)
    os.replace(a.out + ".tmp", a.out)
    ev = "; ".join(f"{e['kind']} t={e['t']:.1f}" + (f" ({e.get('outcome', '')}, {e['angle']:.0f} deg)" if "angle" in e else "")
                   for e in r["events"])
    print(f"eta={eta:g} We={We:g} x={x:g} U={U:.4f}: {r['outcome']} (provisional {r['provisional']}, held "
          f"{r['held']:.1f} since t={r['held_since']:.1f}), t_end={sim.time:.1f}, steps={sim.step}, wall {wall:.0f} s; "
          f"former reading at t={study_end}: {former}; events: {ev} {status if status != 'ok' else ''}", flush=True)
