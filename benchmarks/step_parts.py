"""Where the Taylor-Green benchmark's step goes, part by part, without a profiler.

    NUMBA_NUM_THREADS=1 python benchmarks/step_parts.py [NX ...] [--rounds R] [--steps S] [--name NAME]

The scene is exactly the one of ``benchmarks/taylor_green_vs_pysph.py`` (scenarios/taylor_green_2d.yaml,
n_per_side = NX, h = 1/NX, the fixed dt of PySPH's example, leapfrog, one thread).  After a 3-step
warm-up each round times, with ``time.process_time`` (CPU of this process, one thread):

* ``step``: a chunk of S whole steps (``sim.run(max_steps=S)``), per step, with its list builds;
* every part of a step, called directly on the current state, one call at a time (each repeated
  ``reps`` times, the minimum kept): the fused loops (``loop_k``), one half-list build
  (``build``), the list-validity test (``displacement``), the periodic wrap (``wrap``), the guard
  (``guard``), the step's backup copies (``backup``), the leapfrog's array updates without its
  evaluation (``integrator``);
* ``builds_per_step``: the list builds counted over the chunk.

``other`` = step - loops - build x builds_per_step - the parts listed: what no part accounts for
(Python between the calls).  The minimum over the rounds is printed per NX, with the cost per
particle (us) beside it so that the sizes can be compared.  Several NX in one call are interleaved
round by round.  Raw numbers go to benchmarks/results/NAME.json (default step_parts).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

U, C0, NU = 1.0, 10.0, 0.01


def dt_of(nx):
    h = 1.0 / nx
    return min(0.25 * h / (C0 + U), 0.125 * h * h / NU, 0.25)


def build(nx, extra=()):
    from sphframe.scenario.build import build_from_file

    sets = [f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={1.0 / nx!r}",
            f"integrator.dt.fixed={dt_of(nx)!r}", "run.threads=1", "integrator.name=leapfrog", *extra]
    sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml", sets)
    sim.run(max_steps=3)
    return sim


def _best(fn, reps):
    best = float("inf")
    for _ in range(reps):
        c0 = time.process_time()
        fn()
        best = min(best, time.process_time() - c0)
    return best


def parts(sim, steps, reps):
    """CPU seconds: a step (mean over the chunk) and each part (min of reps)."""
    import numpy as np

    from sphframe import simulation as S
    from sphframe.neighbours.cell_list import build_neighbour_list

    out = {}
    b0 = sim.list_builds
    c0 = time.process_time()
    sim.run(max_steps=steps)
    out["step"] = (time.process_time() - c0) / steps
    out["builds_per_step"] = (sim.list_builds - b0) / steps
    f = sim.fields
    x = f["x"]
    for k, lp in enumerate(sim.loops):
        half = sim.half_list(lp)
        start, idx = sim.neighbours(lp.cutoff, half) if lp.is_pair else sim._empty_list()
        args = [f[n] for n in lp.field_names]
        out[f"loop_{k}"] = _best(lambda: lp.function(x, sim._box, start, idx, *args, *lp.const_args), reps)
        if lp.is_pair:
            c = sim._lists[("half", lp.cutoff) if half else lp.cutoff]
            out["build"] = _best(lambda: build_neighbour_list(x, c.radius, sim._lo, sim._hi, sim._pmask,
                                                              half=half), max(2, reps // 2))
            out["displacement"] = _best(lambda: S._max_displacement(x, c.x0, sim._box, sim._pmask), reps)
    out["wrap"] = _best(sim.after_drift, reps)
    out["guard"] = _best(sim.check_finite, reps)
    backup = {k: f[k].copy() for k in sim._saved_fields(None)}

    def copy_backup():
        for k, a in backup.items():
            np.copyto(a, f[k])

    out["backup"] = _best(copy_backup, reps)
    # the leapfrog's updates alone: its step with evaluate() and the wrap replaced by nothing, on a copy
    saved = {k: a.copy() for k, a in f.items()}
    ev, ad = sim.evaluate, sim.after_drift
    sim.evaluate = sim.after_drift = lambda: None
    try:
        out["integrator"] = _best(lambda: sim.integrator.step(sim, 0.0), reps)
    finally:
        sim.evaluate, sim.after_drift = ev, ad
        for k, a in saved.items():
            np.copyto(f[k], a)
    known = sum(v for k, v in out.items() if k.startswith("loop_")) + out["build"] * out["builds_per_step"]
    known += out["displacement"] * len([lp for lp in sim.loops if lp.is_pair])
    known += out["wrap"] + out["guard"] + out["backup"] + out["integrator"]
    out["other"] = out["step"] - known
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=0, help="steps per timed chunk (default 3e6 / NX^2, at least 30)")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--name", default="step_parts")
    ap.add_argument("--set", action="append", default=[], help="extra scenario settings (key=value)")
    a = ap.parse_args(argv)
    from _common import load_average

    sims = {nx: build(nx, a.set) for nx in a.sizes}
    raw = {nx: [] for nx in a.sizes}
    loads = [load_average()]
    for _ in range(a.rounds):
        for nx in a.sizes:
            steps = a.steps or max(30, 3_000_000 // nx ** 2)
            raw[nx].append(parts(sims[nx], steps, a.reps))
        loads.append(load_average())
    result = {"loads": loads, "sizes": {}}
    for nx in a.sizes:
        n = nx * nx
        best = {k: min(r[k] for r in raw[nx]) for k in raw[nx][0]}
        best["other"] = min(r["other"] for r in raw[nx])
        result["sizes"][nx] = {"n": n, "raw": raw[nx], "min": best}
        print(f"N = {n}  (min of {a.rounds} rounds; load {'; '.join(loads)})")
        for k, v in best.items():
            if k == "builds_per_step":
                print(f"  {k:16s} {v:.4f}")
            else:
                print(f"  {k:16s} {v * 1e3:8.3f} ms   {v * 1e6 / n:7.4f} us/particle")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"{a.name}.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
