"""Which parts of the Taylor-Green step stay serial on two threads: the step and its parts, 1 and 2
threads side by side in one process, wall time.

    NUMBA_NUM_THREADS=2 python benchmarks/thread_parts.py [NX ...] [--rounds R] [--steps S] [--name NAME]

The scene is ``benchmarks/step_parts.py``'s (that of ``benchmarks/taylor_green_vs_pysph.py``: fixed dt,
leapfrog), built twice in one process whose numba pool has 2 threads: once with ``run.threads=1``, once
with ``run.threads=2``.  Round by round, interleaved (1 thread, then 2), each copy times with
``time.perf_counter`` (wall: CPU time of two threads counts both) inside its own thread setting:

* ``step``: a chunk of S whole steps, per step (median over the rounds reported beside the minimum);
* every part called directly on the current state (minimum of ``reps`` calls): the fused loops
  (``loop_k``), one list build (``build``) and, apart, its set-up (``build_setup``: cells, the
  counting sort, the cells' extents) and its passes (``build_passes``); the classic reuse rule
  (``displacement``), the relative reuse test (``validity``), the wrap, the guard, the backup copies
  and the leapfrog's updates;
* ``builds_per_step`` and ``tests_per_step`` (the relative test is run at every step once the classic
  rule has failed, :meth:`Simulation._list_valid`).

For the 2-thread copy each part's time is compared with the 1-thread copy's: a part whose time does
not fall with two threads is serial; its share of the 2-thread step is printed.  Raw numbers go to
``benchmarks/results/NAME.json`` (default ``thread_parts``) with the load averages.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "2")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from step_parts import ROOT, dt_of  # noqa: E402


def build(nx, threads, extra=()):
    from sphframe.scenario.build import build_from_file

    sets = [f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={1.0 / nx!r}",
            f"integrator.dt.fixed={dt_of(nx)!r}", f"run.threads={threads}", "integrator.name=leapfrog", *extra]
    sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml", sets)
    sim.run(max_steps=3)
    return sim


_CPU = {}  # part -> the minimum CPU time (process_time: every thread's) of the last parts() call


def _best(fn, reps, name=None):
    best = cpu = float("inf")
    for _ in range(reps):
        c0, p0 = time.perf_counter(), time.process_time()
        fn()
        best = min(best, time.perf_counter() - c0)
        cpu = min(cpu, time.process_time() - p0)
    if name:
        _CPU[name] = cpu
    return best


def parts(sim, steps, reps):
    import numpy as np

    from sphframe import simulation as S
    from sphframe.neighbours import cell_list as CL
    from sphframe.neighbours.validity import list_still_valid

    out = {}
    b0 = sim.list_builds
    calls = [0]
    test = S.list_still_valid

    def counted(*a, **k):
        calls[0] += 1
        return test(*a, **k)

    S.list_still_valid = counted  # the relative test's calls, counted
    try:
        c0, p0 = time.perf_counter(), time.process_time()
        sim.run(max_steps=steps)
        out["step"] = (time.perf_counter() - c0) / steps
        out["step_cpu"] = (time.process_time() - p0) / steps
    finally:
        S.list_still_valid = test
    out["builds_per_step"] = (sim.list_builds - b0) / steps
    out["tests_per_step"] = calls[0] / steps
    f = sim.fields
    x = f["x"]
    with sim.on_threads():
        npair = 0
        for k, lp in enumerate(sim.loops):
            half = sim.half_list(lp)
            start, idx = sim.neighbours(lp.cutoff, half) if lp.is_pair else sim._empty_list()
            args = [f[n] for n in lp.field_names]
            out[f"loop_{k}"] = _best(lambda: lp.function(x, sim._box, start, idx, *args, *lp.const_args), reps,
                                      f"loop_{k}")
            if lp.is_pair:
                npair += 1
                c = sim._lists[("half", lp.cutoff) if half else lp.cutoff]
                r = c.radius
                out["build"] = _best(lambda: CL.build_neighbour_list(x, r, sim._lo, sim._hi, sim._pmask,
                                                                     half=half), max(2, reps // 2), "build")
                out["build_setup"] = _best(lambda: CL._setup(x, r, sim._lo, sim._hi, sim._pmask, 0), reps,
                                         "build_setup")
                out["displacement"] = _best(lambda: S._max_displacement(x, c.x0, sim._box, sim._pmask), reps,
                                          "displacement")
                out["validity"] = _best(lambda: list_still_valid(x, c.x0, sim._box, sim._pmask, lp.cutoff, r), reps,
                                      "validity")
        out["build_passes"] = out["build"] - out["build_setup"]
        out["wrap"] = _best(sim.after_drift, reps, "wrap")
        out["guard"] = _best(sim.check_finite, reps, "guard")
        backup = {k: f[k].copy() for k in sim._saved_fields(None)}

        def copy_backup():  # as the time loop does (one threaded pass on several threads, perf9)
            S._copy_backup(backup, f, sim.n)

        out["backup"] = _best(copy_backup, reps, "backup")
        saved = {k: a.copy() for k, a in f.items()}
        ev, ad = sim.evaluate, sim.after_drift
        sim.evaluate = sim.after_drift = lambda: None
        try:
            out["integrator"] = _best(lambda: sim.integrator.step(sim, 0.0), reps, "integrator")
        finally:
            sim.evaluate, sim.after_drift = ev, ad
            for k, a in saved.items():
                np.copyto(f[k], a)
    out["cpu"] = dict(_CPU)
    out["cpu"]["loops"] = sum(v for k, v in _CPU.items() if k.startswith("loop_"))
    out["cpu"]["build_passes"] = _CPU["build"] - _CPU["build_setup"]
    loops = sum(v for k, v in out.items() if k.startswith("loop_"))
    known = loops + out["build"] * out["builds_per_step"] + out["validity"] * out["tests_per_step"]
    known += out["displacement"] * npair + out["wrap"] + out["guard"] + out["backup"] + out["integrator"]
    out["loops"] = loops
    out["other"] = out["step"] - known
    return out


ORDER = ["step", "loops", "build", "build_setup", "build_passes", "builds_per_step", "validity",
         "tests_per_step", "displacement", "wrap", "guard", "backup", "integrator", "other"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sizes", type=int, nargs="*", default=[200])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=0, help="steps per timed chunk (default 6e6 / NX^2, at least 60)")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--name", default="thread_parts")
    ap.add_argument("--set", action="append", default=[], help="extra scenario settings (key=value)")
    a = ap.parse_args(argv)
    from _common import load_average

    sims = {(nx, t): build(nx, t, a.set) for nx in a.sizes for t in a.threads}
    raw = {key: [] for key in sims}
    loads = [load_average()]
    for _ in range(a.rounds):
        for nx in a.sizes:
            steps = a.steps or max(60, 6_000_000 // nx ** 2)
            for t in a.threads:
                raw[(nx, t)].append(parts(sims[(nx, t)], steps, a.reps))
        loads.append(load_average())
    result = {"loads": loads, "numba_threads": os.environ.get("NUMBA_NUM_THREADS"), "runs": {}}
    for nx in a.sizes:
        n = nx * nx
        print(f"N = {n}  (ms; min of {a.rounds} rounds, the step also median; counts per step: mean; "
              f"load {'; '.join(loads)})")
        best = {}
        for t in a.threads:
            rs = raw[(nx, t)]
            b = {k: min(r[k] for r in rs) for k in ORDER}
            for k in ("builds_per_step", "tests_per_step"):
                b[k] = statistics.mean(r[k] for r in rs)
            b["step_median"] = statistics.median(r["step"] for r in rs)
            b["cpu"] = {k: min(r["cpu"][k] for r in rs) for k in rs[0]["cpu"]}
            b["cpu"]["step"] = min(r["step_cpu"] for r in rs)
            b["cpu"]["step_median"] = statistics.median(r["step_cpu"] for r in rs)
            best[t] = b
            result["runs"][f"{nx}_{t}"] = {"n": n, "threads": t, "raw": rs, "best": b}
        last = a.threads[-1]
        head = "".join(f"{f'{t}t wall':>10s}{f'{t}t cpu':>10s}" for t in a.threads)
        print(f"  {'part':16s}{head}  wall 1t/{last}t  share of the {last}t step (median)")
        per = {"build": "builds_per_step", "build_setup": "builds_per_step", "build_passes": "builds_per_step",
               "validity": "tests_per_step"}
        for k in ["step_median"] + ORDER:
            vals = [best[t][k] for t in a.threads]
            if k.endswith("per_step"):
                print(f"  {k:16s}" + "".join(f"{v:10.4f}{'':10s}" for v in vals))
                continue
            cpus = [best[t]["cpu"].get(k, float("nan")) for t in a.threads]
            sp = vals[0] / vals[-1] if vals[-1] > 0 else float("nan")
            weight = best[last][per[k]] if k in per else 1.0
            share = vals[-1] * weight / best[last]["step_median"]
            print(f"  {k:16s}" + "".join(f"{v * 1e3:10.3f}{c * 1e3:10.3f}" for v, c in zip(vals, cpus))
                  + f"  {sp:8.2f}   {100 * share:6.1f} %")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"{a.name}.json").write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
