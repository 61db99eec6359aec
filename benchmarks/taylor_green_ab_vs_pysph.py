"""This checkout and another one (``--base-tree``), each against PySPH 1.0b2, one thread, in one call.

    PYSPH=/work/venv-pysph/bin/pysph NUMBA_NUM_THREADS=1 python benchmarks/taylor_green_ab_vs_pysph.py \\
        --base-tree /tmp/main_tree [--sizes 100 200] [--repeats 3] [--name NAME]

The case, the two codes' settings and the timing are those of ``benchmarks/taylor_green_vs_pysph.py``
(its ``sph_cmd``, ``pysph_cmd``, ``STEPS``; one thread, no artificial-viscosity variant): per repeat
and size, interleaved, (1) this checkout's worker, (2) the worker of ``--base-tree`` (an export of the
other checkout, e.g. ``git archive main | tar -x -C /tmp/main_tree``: its ``benchmarks/_sphframe_worker.py``
run with ``PYTHONPATH`` set to it and a loop cache of its own), (3) PySPH's two runs of S1 and S2 steps.
Reported: the minimum over the repeats of each code's CPU (and wall) ms per step, and the ratios
PySPH / sphframe for both trees, also per repeat (the repeats' ratios show how the load moves them).
Raw numbers to ``benchmarks/results/NAME.{json,md}``.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import env_with, load_average, log, md_table, run_json, summary, timed, write_results  # noqa: E402
from taylor_green_vs_pysph import STEPS, pysph_cmd, sph_cmd  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base-tree", required=True, help="an export of the checkout to compare with")
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pysph", default=os.environ.get("PYSPH", "/work/venv-pysph/bin/pysph"))
    ap.add_argument("--name", default="taylor_green_ab_vs_pysph")
    a = ap.parse_args(argv)
    base = os.path.abspath(a.base_tree)
    env = env_with(NUMBA_NUM_THREADS=1, OMP_NUM_THREADS=1)
    env_base = dict(env, PYTHONPATH=base, SPHFRAME_CACHE_DIR=env.get("SPHFRAME_CACHE_DIR", "/tmp/sphcache_b") + "_base")
    worker_base = os.path.join(base, "benchmarks", "_sphframe_worker.py")

    def cmd(tree, nx, steps):
        c = sph_cmd(nx, 1, False, steps)
        if tree == "base":
            c[1] = worker_base
        return c

    tmp = tempfile.mkdtemp(prefix="tg_ab_")
    loads = [load_average()]
    for tree, e in (("this", env), ("base", env_base)):  # warm-up: both loop caches, PySPH's module
        run_json(cmd(tree, a.sizes[0], 2), env=e)
    timed(pysph_cmd(a.pysph, a.sizes[0], 2, False, os.path.join(tmp, "warm")), env=env, cwd=tmp)
    raw = {nx: {"this": [], "base": [], "C1": [], "C2": [], "T1": [], "T2": []} for nx in a.sizes}
    for rep in range(a.repeats):
        for nx in a.sizes:
            s_sph, s1, s2 = STEPS[nx]
            r = raw[nx]
            r["this"].append(run_json(cmd("this", nx, s_sph), env=env))
            r["base"].append(run_json(cmd("base", nx, s_sph), env=env_base))
            for k, steps in ((1, s1), (2, s2)):
                w, c = timed(pysph_cmd(a.pysph, nx, steps, False, os.path.join(tmp, f"o{nx}")), env=env, cwd=tmp,
                             cpu=True)
                r[f"T{k}"].append(w)
                r[f"C{k}"].append(c)
            pc = (r["C2"][-1] - r["C1"][-1]) / (s2 - s1)
            log(f"rep {rep} N={nx * nx}: this {min(r['this'][-1]['cpu_step_s']) * 1e3:.2f}, base "
                f"{min(r['base'][-1]['cpu_step_s']) * 1e3:.2f}, PySPH {pc * 1e3:.2f} CPU ms/step; load {load_average()}")
        loads.append(load_average())
    shutil.rmtree(tmp, ignore_errors=True)
    rows, results = [], []
    for nx in a.sizes:
        r, (_, s1, s2) = raw[nx], STEPS[nx]
        ds = s2 - s1
        res = {"nx": nx, "n": nx * nx}
        for tree in ("this", "base"):
            res[tree] = {"cpu_step_s": summary([min(d["cpu_step_s"]) for d in r[tree]]),
                         "step_s": summary([min(d["step_s"]) for d in r[tree]]),
                         "list_builds": [d["list_builds"] for d in r[tree]]}
        res["pysph"] = {"cpu_step_s_diff_of_mins": (min(r["C2"]) - min(r["C1"])) / ds,
                        "step_s_diff_of_mins": (min(r["T2"]) - min(r["T1"])) / ds,
                        "cpu_step_s_per_repeat": [(b - c) / ds for b, c in zip(r["C2"], r["C1"])],
                        "C1": r["C1"], "C2": r["C2"], "T1": r["T1"], "T2": r["T2"], "s1": s1, "s2": s2}
        results.append(res)
        pc, pw = res["pysph"]["cpu_step_s_diff_of_mins"], res["pysph"]["step_s_diff_of_mins"]
        per = res["pysph"]["cpu_step_s_per_repeat"]
        for tree in ("this", "base"):
            sc, sw = res[tree]["cpu_step_s"]["min"], res[tree]["step_s"]["min"]
            reps = ", ".join(f"{p / min(d['cpu_step_s']):.2f}" for p, d in zip(per, r[tree]))
            rows.append([nx * nx, tree, f"{sc * 1e3:.2f}", f"{res[tree]['cpu_step_s']['spread'] * 100:.0f} %",
                         f"{sw * 1e3:.2f}", f"**{pc / sc:.2f}**", f"{pw / sw:.2f}", reps])
        rows.append([nx * nx, "PySPH", f"{pc * 1e3:.2f}", "-", f"{pw * 1e3:.2f}", "1", "1", ""])
    header = ["N", "code", "CPU ms/step (min)", "spread", "wall ms/step (min)", "PySPH / code (CPU)",
              "PySPH / code (wall)", "per repeat (CPU)"]
    md = (f"## Taylor-Green, one thread: this checkout and `{base}` against PySPH\n\n{a.repeats} interleaved "
          f"repeats; load average before and after each repeat: {'; '.join(loads)}\n\n" + md_table(header, rows))
    write_results(a.name, {"results": results, "loads": loads, "repeats": a.repeats, "base_tree": base}, md)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    log(f"total {time.perf_counter() - t0:.0f} s")
