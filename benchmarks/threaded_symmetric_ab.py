"""Threaded symmetric pair loops, A/B: Taylor-Green 2D per step and per loop call, 1 and 2 threads.

    python benchmarks/threaded_symmetric_ab.py [--sizes 100 200] [--repeats 3] [--variants ...] [--name NAME]

The scene is benchmarks/taylor_green_vs_pysph.py's (scenarios/taylor_green_2d.yaml, n_per_side = NX,
h = 1/NX, its fixed dt, leapfrog, Verlet skin 0.15).  Variants (environment of the child):

* ``1t-sym``: one thread, the serial symmetric loop (each pair once; the default on one thread);
* ``1t-gather``: one thread, ``SPHFRAME_SYMMETRIC=0`` (every loop in its gather form);
* ``2t-buffers``: two threads, the symmetric loop with per-thread accumulation buffers ``_loop_k_symb``
  (the default on threads);
* ``2t-colour``: two threads, ``SPHFRAME_SYMMETRIC_THREADS=colour``: the coloured symmetric loop
  ``_loop_k_symp`` (blocks of rows, sphframe/compile/colouring.py);
* ``2t-gather``: two threads, ``SPHFRAME_SYMMETRIC=0`` (the gather form in a ``prange``).

Each run is benchmarks/_sphframe_worker.py (warm-up, then chunks of S steps timed, and
``--loop-repeats`` calls of each pair loop on the final state).  The variants are interleaved
(A, B, C, ... then the next repeat) and the minimum over repeats is reported, with the load average.
Two threads on a 2-core machine shared with other jobs measure the machine's spare capacity too: read
the load column.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import env_with, load_average, md_table, run_json, write_results  # noqa: E402
from taylor_green_vs_pysph import STEPS, sph_cmd  # noqa: E402

VARIANTS = {
    "1t-sym": (1, {}),
    "1t-gather": (1, {"SPHFRAME_SYMMETRIC": "0"}),
    "2t-buffers": (2, {}),
    "2t-colour": (2, {"SPHFRAME_SYMMETRIC_THREADS": "colour"}),
    "2t-gather": (2, {"SPHFRAME_SYMMETRIC": "0"}),
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--loop-repeats", type=int, default=10)
    ap.add_argument("--name", default="threaded_symmetric_ab")
    a = ap.parse_args(argv)
    raw = {}
    loads = [load_average()]
    for v in a.variants:  # warm-up: compile every variant into the cache
        t, extra = VARIANTS[v]
        run_json(sph_cmd(a.sizes[0], t, False, 2), env=env_with(NUMBA_NUM_THREADS=t, OMP_NUM_THREADS=t, **extra))
    for rep in range(a.repeats):
        for nx in a.sizes:
            steps = STEPS.get(nx, (30,))[0]
            for v in a.variants:
                t, extra = VARIANTS[v]
                cmd = sph_cmd(nx, t, False, steps) + ["--loop-repeats", str(a.loop_repeats)]
                r = run_json(cmd, env=env_with(NUMBA_NUM_THREADS=t, OMP_NUM_THREADS=t, **extra))
                loop = sum(min(lp["call_s"]) for lp in r["loops"])
                raw.setdefault(f"{nx}/{v}", []).append({"step_s": min(r["step_s"]), "cpu_step_s": min(r["cpu_step_s"]),
                                                         "loop_s": loop, "load": load_average()})
                print(f"rep {rep} NX {nx} {v:11s} step {min(r['step_s']) * 1e3:7.2f} ms  pair loop "
                      f"{loop * 1e3:7.2f} ms  load {load_average()}", file=sys.stderr, flush=True)
        loads.append(load_average())
    rows = []
    for nx in a.sizes:
        base = min(d["step_s"] for d in raw[f"{nx}/1t-sym"]) if "1t-sym" in a.variants else None
        lbase = min(d["loop_s"] for d in raw[f"{nx}/1t-sym"]) if "1t-sym" in a.variants else None
        for v in a.variants:
            ds = raw[f"{nx}/{v}"]
            st, lt = min(d["step_s"] for d in ds), min(d["loop_s"] for d in ds)
            rows.append({"nx": nx, "n": nx * nx, "variant": v, "step_ms": 1e3 * st, "loop_ms": 1e3 * lt,
                         "step_vs_1t_sym": base / st if base else None, "loop_vs_1t_sym": lbase / lt if lbase else None,
                         "step_ms_all": [1e3 * d["step_s"] for d in ds], "loop_ms_all": [1e3 * d["loop_s"] for d in ds]})
    f = lambda x: f"{x:.2f}" if x is not None else "-"  # noqa: E731
    table = md_table(["N", "variant", "step ms (min)", "x vs 1t-sym", "pair loop ms (min)", "x vs 1t-sym"],
                     [[r["n"], r["variant"], f(r["step_ms"]), f(r["step_vs_1t_sym"]), f(r["loop_ms"]),
                       f(r["loop_vs_1t_sym"])] for r in rows])
    md = (f"## Threaded symmetric loops, Taylor-Green 2D ({a.repeats} interleaved repeats)\n\n{table}\n"
          f"load average (1, 5, 15 min) before and after each repeat: {'; '.join(loads)}\n")
    write_results(a.name, {"results": rows, "loads": loads, "raw": raw}, md)

if __name__ == "__main__":
    sys.exit(main())
