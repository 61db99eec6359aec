"""The pair loop of Taylor-Green 2D called directly, variant against variant, 1 and 2 threads, in one process.

    NUMBA_NUM_THREADS=2 python benchmarks/threaded_loop_ab.py [--sizes 100 200] [--rounds 20] [--calls 5]

Builds benchmarks/taylor_green_vs_pysph.py's scene (n_per_side = NX, h = 1/NX, Verlet skin 0.15), runs
5 steps, then calls the compiled variants of its pair loop (continuity, pressure gradient, Morris
viscosity: ``loop_1``) on the same state and lists, round after round (interleaved), ``--calls``
calls each, and reports each variant's minimum time per call over the rounds:

* ``sym 1t``: the serial symmetric loop ``_loop_1_sym`` (one thread, half list);
* ``gather 1t`` / ``gather 2t``: the gather form ``_loop_1`` (full list) on one / two threads;
* ``colour 2t`` / ``colour 1t``: the coloured symmetric loop ``_loop_1_symp`` (half list), its schedule
  (:func:`sphframe.compile.colouring.colour_blocks`) computed in every call as the entry point does;
* ``buffers 2t``: the symmetric loop with per-thread accumulation buffers ``_loop_1_symb`` (half list), its
  two chunks (:func:`sphframe.compile.colouring.row_chunks`) computed in every call as the entry point does;
* ``schedule``: ``colour_blocks`` alone.

The minimum of many short calls is the least disturbed by other jobs on a shared machine (a call of a
few milliseconds often finds both cores free); the load average is printed with the table.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import load_average, md_table, write_results  # noqa: E402
from taylor_green_vs_pysph import dt_of  # noqa: E402


def variants(sim):
    from sphframe.compile.colouring import colour_blocks, row_chunks

    lp = [lp for lp in sim.loops if lp.is_pair][0]
    mod = sys.modules[lp.function.__module__]
    name = lp.function.__name__
    f = sim.fields
    full = sim.neighbours(lp.cutoff)
    half = sim.neighbours(lp.cutoff, True)

    def args(lst):
        return getattr(mod, name + "_args")(f["x"], sim._box, *lst, *[f[k] for k in lp.field_names], *lp.const_args)

    a_full, a_half = args(full), args(half)
    g, s, p, b = (getattr(mod, "_" + name + v) for v in ("", "_sym", "_symp", "_symb_run"))

    def buffers():
        return b(*a_half, row_chunks(half[0], 2))

    return {"sym 1t": (1, lambda: s(*a_half)), "gather 1t": (1, lambda: g(*a_full)),
            "gather 2t": (2, lambda: g(*a_full)), "colour 2t": (2, lambda: p(*a_half, *colour_blocks(*half))),
            "colour 1t": (1, lambda: p(*a_half, *colour_blocks(*half))), "buffers 2t": (2, buffers),
            "schedule": (1, lambda: colour_blocks(*half))}, int(half[0][-1]), colour_blocks(*half)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--calls", type=int, default=5)
    ap.add_argument("--name", default="threaded_loop_ab")
    ap.add_argument("--shuffle", action="store_true",
                    help="shuffle the particle storage first (no locality: the coloured schedule degenerates)")
    a = ap.parse_args(argv)
    from sphframe.scenario.build import build_from_file

    scen = Path(__file__).resolve().parents[1] / "scenarios" / "taylor_green_2d.yaml"
    rows, raw, loads = [], {}, [load_average()]
    for nx in a.sizes:
        sim = build_from_file(scen, [f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={1.0 / nx!r}",
                                     f"integrator.dt.fixed={dt_of(nx)!r}", "run.threads=1",
                                     "integrator.name=leapfrog"])
        sim.run(max_steps=5)
        if a.shuffle:
            import numpy as np

            sim._permute(np.random.default_rng(1).permutation(sim.n))
        vs, pairs, (blocks, _, colours) = variants(sim)
        for t, fn in vs.values():  # compile / warm
            numba.set_num_threads(t)
            fn()
        best = {k: float("inf") for k in vs}
        for _ in range(a.rounds):
            for k, (t, fn) in vs.items():
                numba.set_num_threads(t)
                for _ in range(a.calls):
                    t0 = time.perf_counter()
                    fn()
                    best[k] = min(best[k], time.perf_counter() - t0)
        numba.set_num_threads(1)
        raw[nx] = {"best_s": best, "half_pairs": pairs, "blocks": len(blocks) - 1,
                   "blocks_per_colour": [int(c) for c in (colours[1:] - colours[:-1])]}
        for k, v in best.items():
            rows.append([nx * nx, k, f"{v * 1e3:.3f}", f"{best['sym 1t'] / v:.2f}" if k != "schedule" else "-"])
        loads.append(load_average())
    md = (f"## Threaded symmetric pair loop, Taylor-Green 2D{' (storage shuffled)' if a.shuffle else ''}, loop "
          "calls (min over "
          f"{a.rounds} x {a.calls} interleaved calls)\n\n"
          + md_table(["N", "variant", "ms per call (min)", "x vs sym 1t"], rows)
          + "\nschedules: " + "; ".join(f"NX {nx}: {r['blocks']} blocks, per colour {r['blocks_per_colour']}"
                                        for nx, r in raw.items())
          + f"\n\nload average (1, 5, 15 min) before and after each size: {'; '.join(loads)}\n")
    write_results(a.name, {"raw": raw, "loads": loads}, md)


if __name__ == "__main__":
    sys.exit(main())
