"""Two threads against one, whole Taylor-Green steps, this checkout and another (``--base-tree``), in one call.

    python benchmarks/threads_ab.py --base-tree /tmp/main_tree [--sizes 200] [--repeats 4] \\
        [--steps 100] [--chunks 3] [--name NAME]

The scene of ``benchmarks/taylor_green_vs_pysph.py`` (its ``sph_cmd``: n_per_side = NX, h = 1/NX, its fixed
dt, leapfrog, skin 0.15, with the list reuse test).  Per repeat and size, interleaved: this checkout on 1
thread, on 2 threads, then the base tree (an export: ``benchmarks/_sphframe_worker.py`` of it run with
``PYTHONPATH`` set to it and a loop cache of its own) on 1 and 2.  Every worker runs with
``NUMBA_NUM_THREADS=2`` (the same pool) and ``run.threads`` 1 or 2; after 3 warm-up steps it times C chunks
of S steps (wall, ``perf_counter``).  Chunks of about two list lives (S = 100 at 40 000 particles; a list
lives ~50 steps there) hold list builds and reuse tests in their proportion.

Reported per tree: wall ms per step, minimum and median over all chunks of all repeats, and the speed-up
1 thread / 2 threads on the minima, on the medians and per repeat (median chunk of each run).  The load
average before and after each repeat is recorded: with other jobs on the 2 cores a 2-thread step waits at
every barrier for a descheduled thread, so only an unloaded call measures the speed-up.
Raw numbers to ``benchmarks/results/NAME.{json,md}``.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import env_with, load_average, log, md_table, run_json, write_results  # noqa: E402
from taylor_green_vs_pysph import sph_cmd  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base-tree", required=True, help="an export of the checkout to compare with")
    ap.add_argument("--sizes", type=int, nargs="+", default=[200])
    ap.add_argument("--repeats", type=int, default=4)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--chunks", type=int, default=3)
    ap.add_argument("--name", default="threads_ab")
    a = ap.parse_args(argv)
    base = os.path.abspath(a.base_tree)
    env = env_with(NUMBA_NUM_THREADS=2, OMP_NUM_THREADS=2)
    env_base = dict(env, PYTHONPATH=base, SPHFRAME_CACHE_DIR=env.get("SPHFRAME_CACHE_DIR", "/tmp/sphcache_b") + "_base")
    worker_base = os.path.join(base, "benchmarks", "_sphframe_worker.py")
    envs = {"this": env, "base": env_base}

    def cmd(tree, nx, threads, steps, chunks):
        c = sph_cmd(nx, threads, False, steps)
        c[c.index("--chunks") + 1] = str(chunks)
        if tree == "base":
            c[1] = worker_base
        return c

    for tree in envs:  # warm-up: both loop caches, both thread counts' variants
        for t in (1, 2):
            run_json(cmd(tree, a.sizes[0], t, 2, 1), env=envs[tree])
    runs = [(tree, t) for tree in ("this", "base") for t in (1, 2)]
    raw = {nx: {f"{tree}_{t}": [] for tree, t in runs} for nx in a.sizes}
    loads = [load_average()]
    for rep in range(a.repeats):
        for nx in a.sizes:
            for tree, t in runs:
                d = run_json(cmd(tree, nx, t, a.steps, a.chunks), env=envs[tree])
                raw[nx][f"{tree}_{t}"].append(d["step_s"])
            r = raw[nx]
            log(f"rep {rep} N={nx * nx}: " + ", ".join(
                f"{k} {statistics.median(v[-1]) * 1e3:.2f}" for k, v in r.items()) + f" ms/step; load {load_average()}")
        loads.append(load_average())
    rows, results = [], []
    for nx in a.sizes:
        r = raw[nx]
        res = {"nx": nx, "n": nx * nx, "raw_step_s": r}
        for tree in ("this", "base"):
            one = [c for run in r[f"{tree}_1"] for c in run]
            two = [c for run in r[f"{tree}_2"] for c in run]
            per_rep = [statistics.median(p) / statistics.median(q) for p, q in zip(r[f"{tree}_1"], r[f"{tree}_2"])]
            s = {"1t_min": min(one), "1t_median": statistics.median(one), "2t_min": min(two),
                 "2t_median": statistics.median(two), "x_min": min(one) / min(two),
                 "x_median": statistics.median(one) / statistics.median(two), "x_per_repeat": per_rep}
            res[tree] = s
            rows.append([nx * nx, tree, f"{s['1t_min'] * 1e3:.2f} / {s['1t_median'] * 1e3:.2f}",
                         f"{s['2t_min'] * 1e3:.2f} / {s['2t_median'] * 1e3:.2f}", f"**{s['x_min']:.2f}**",
                         f"**{s['x_median']:.2f}**", ", ".join(f"{v:.2f}" for v in per_rep)])
        results.append(res)
    header = ["N", "tree", "1 thread: wall ms/step min / median", "2 threads: min / median", "1t / 2t (minima)",
              "1t / 2t (medians)", "per repeat (median chunks)"]
    md = (f"## Taylor-Green, 2 threads against 1: this checkout and `{base}`\n\n{a.repeats} interleaved repeats, "
          f"{a.chunks} chunks of {a.steps} steps per run; load average before and after each repeat: "
          f"{'; '.join(loads)}\n\n" + md_table(header, rows))
    write_results(a.name, {"results": results, "loads": loads, "repeats": a.repeats, "steps": a.steps,
                           "chunks": a.chunks, "base_tree": base}, md)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    log(f"total {time.perf_counter() - t0:.0f} s")
