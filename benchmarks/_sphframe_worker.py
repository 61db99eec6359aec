"""Child process: build one sphframe scenario, warm it up, time chunks of steps; print JSON.

    python benchmarks/_sphframe_worker.py SCENARIO [--set k=v ...] [--warmup W] [--steps S]
        [--chunks C] [--count-support]

Start-up (imports, build, compile or cache load, the first evaluation) is excluded: ``W`` steps
are run first, then ``C`` chunks of ``S`` steps are timed one by one with ``perf_counter`` (wall)
and ``process_time`` (CPU time of the process, all threads) around ``sim.run(max_steps=S)``.  The per-step time of a chunk equals the difference of two step counts,
(T(W + k S) - T(W + (k-1) S)) / S.  Also reports the candidate pairs visited per step
(``sim.stats.pair_interactions``, lists built with the Verlet skin) and, with
``--count-support``, the pairs inside the kernel support (r < cut-off) in the final state.
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time

T_START = time.perf_counter()


def support_counts(sim):
    """Per particle: the pairs (i, j != i) closer than the first pair loop's cut-off in the current positions
    (minimum image), and the pairs in its neighbour list."""
    import numpy as np

    lp = [lp for lp in sim.loops if lp.is_pair][0]
    x = sim.fields["x"]
    start, idx = sim.neighbours(lp.cutoff)
    i = np.repeat(np.arange(sim.n), np.diff(start))
    e = x[i] - x[idx]
    pm = sim._pmask
    e[:, pm] -= sim._box[pm] * np.rint(e[:, pm] / sim._box[pm])
    r = np.sqrt((e * e).sum(1))
    return float((r < lp.cutoff).sum() / sim.n), float(len(idx) / sim.n)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--chunks", type=int, default=2)
    ap.add_argument("--count-support", action="store_true")
    ap.add_argument("--loop-repeats", type=int, default=0,
                    help="also call each pair loop's compiled function directly this many times (timed one by one)")
    a = ap.parse_args(argv)

    import numpy as np

    from sphframe.scenario.build import build_from_file

    t_import = time.perf_counter() - T_START
    rss_import = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    sim = build_from_file(a.scenario, a.set)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.run(max_steps=a.warmup)
    t_warm = time.perf_counter() - t0
    chunks = []
    cpu_chunks = []
    pairs = []
    evals = []
    for _ in range(a.chunks):
        p0, e0 = sim.stats.pair_interactions, sim.stats.evaluations
        t0, c0 = time.perf_counter(), time.process_time()
        sim.run(max_steps=a.steps)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        chunks.append(dt / a.steps)
        cpu_chunks.append(dc / a.steps)
        pairs.append((sim.stats.pair_interactions - p0) / a.steps)
        evals.append((sim.stats.evaluations - e0) / a.steps)
    out = {
        "n": int(sim.n),
        "threads": sim.threads(),
        "compiled_terms": sim.compiled_terms,
        "integrator": sim.integrator.name,
        "kernel": sim.kernel.name,
        "h": float(sim.kernel.h),
        "step_s": chunks,
        "cpu_step_s": cpu_chunks,
        "pairs_visited_per_step": pairs,
        "evaluations_per_step": evals,
        "list_builds": sim.list_builds,
        "steps_done": sim.step,
        "time": sim.time,
        "import_s": t_import,
        "build_s": t_build,
        "warmup_s": t_warm,
        "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "maxrss_after_import_kb": rss_import,
        "cutoffs": [lp.cutoff for lp in sim.loops if lp.is_pair],
    }
    if a.count_support:
        out["pairs_in_support_per_particle"], out["pairs_in_list_per_particle"] = support_counts(sim)
    if a.loop_repeats:
        import numba

        numba.set_num_threads(sim.threads())
        f = sim.fields
        loops = []
        for k, lp in enumerate(sim.loops):
            if not lp.is_pair:
                continue
            start, idx = sim.neighbours(lp.cutoff, sim.half_list(lp))  # a symmetric loop reads the half list
            args = [f[name] for name in lp.field_names]
            ts, cs = [], []
            for _ in range(a.loop_repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                lp.function(f["x"], sim._box, start, idx, *args, *lp.const_args)
                ts.append(time.perf_counter() - t0)
                cs.append(time.process_time() - c0)
            loops.append({"loop": k, "cutoff": lp.cutoff, "pairs_visited": int(start[-1]), "call_s": ts,
                          "cpu_call_s": cs})
        out["loops"] = loops
    print(json.dumps(out))


if __name__ == "__main__":
    sys.exit(main())
