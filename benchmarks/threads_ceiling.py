"""The machine's own ceiling for two threads: two independent one-thread copies of the Taylor-Green step at once
against one alone (no shared data, no barrier: what the two cores give to work that needs no coordination).

    python benchmarks/threads_ceiling.py [NX ...] [--rounds R] [--steps S] [--calls C] [--name NAME]

Per size, two worker processes (``NUMBA_NUM_THREADS=1``) each build the scene of ``step_parts.py``
(n_per_side = NX, h = 1/NX, fixed dt, leapfrog, one thread) and warm it up.  Then, round by round: worker A
alone, worker B alone, then both together (started on a shared barrier), each timing (``perf_counter``)
C calls of the pair loop (serial symmetric ``_loop_k_sym``, the current state) and a chunk of S whole steps.
``together / alone`` per worker is the slowdown that sharing the machine costs work that shares nothing;
``2 alone / together`` (minima) is then the speed-up two threads could reach at best on this machine for
that work (1.0 - 2.0).  If it is near 2, what a 2-thread run loses is the code's (barriers, serial parts,
imbalance); if well below 2, the cores themselves share something (hyperthread siblings of one physical
core, a shared cache or memory bandwidth, a clock that drops with two busy cores).  Only a quiet machine
answers: other jobs make "together" slower for the same reason.  Raw numbers to
``benchmarks/results/NAME.{json,md}``.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def _worker(nx, steps, calls, conn, both):
    os.environ["NUMBA_NUM_THREADS"] = "1"
    from step_parts import build

    sim = build(nx, ["run.end_time=1e9"])
    sim.run(max_steps=20)
    lp = [lp for lp in sim.loops if lp.is_pair][0]
    mod = sys.modules[lp.function.__module__]
    f = sim.fields
    start, idx = sim.neighbours(lp.cutoff, sim.half_list(lp))
    args = getattr(mod, f"{lp.function.__name__}_args")(f["x"], sim._box, start, idx,
                                                       *[f[k] for k in lp.field_names], *lp.const_args)
    sym = getattr(mod, f"_{lp.function.__name__}_sym")
    sym(*args)
    conn.send("ready")
    while True:
        msg = conn.recv()
        if msg == "stop":
            return
        if msg == "together":
            both.wait()  # the two workers start at once
        loop = []
        for _ in range(calls):
            c0 = time.perf_counter()
            sym(*args)
            loop.append(time.perf_counter() - c0)
        c0 = time.perf_counter()
        sim.run(max_steps=steps)
        conn.send({"loop_min": min(loop), "loop_median": statistics.median(loop),
                   "step": (time.perf_counter() - c0) / steps})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sizes", type=int, nargs="*", default=[200, 100])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--calls", type=int, default=20)
    ap.add_argument("--name", default="threads_ceiling")
    a = ap.parse_args(argv)
    from _common import load_average, md_table, write_results

    ctx = mp.get_context("spawn")
    results, rows, loads = [], [], [load_average()]
    for nx in a.sizes:
        pipes, procs = [], []
        both = ctx.Barrier(2)
        for _ in range(2):
            p, c = ctx.Pipe()
            pr = ctx.Process(target=_worker, args=(nx, a.steps, a.calls, c, both))
            pr.start()
            pipes.append(p)
            procs.append(pr)
        for p in pipes:
            assert p.recv() == "ready"
        raw = {"alone": [[], []], "together": [[], []]}
        for _ in range(a.rounds):
            for w in range(2):  # each alone
                pipes[w].send("alone")
                raw["alone"][w].append(pipes[w].recv())
            for p in pipes:  # both at once
                p.send("together")
            for w in range(2):
                raw["together"][w].append(pipes[w].recv())
            loads.append(load_average())
        for p in pipes:
            p.send("stop")
        for pr in procs:
            pr.join()
        res = {"nx": nx, "n": nx * nx, "raw": raw}
        for key in ("loop_min", "step"):
            alone = min(r[key] for w in range(2) for r in raw["alone"][w])
            together = min(max(raw["together"][0][k][key], raw["together"][1][k][key]) for k in range(a.rounds))
            res[key] = {"alone_min": alone, "together_min": together, "ceiling_x": 2 * alone / together}
        results.append(res)
        rows.append([nx * nx, f"{res['loop_min']['alone_min'] * 1e3:.3f}", f"{res['loop_min']['together_min'] * 1e3:.3f}",
                     f"**{res['loop_min']['ceiling_x']:.2f}**", f"{res['step']['alone_min'] * 1e3:.2f}",
                     f"{res['step']['together_min'] * 1e3:.2f}", f"**{res['step']['ceiling_x']:.2f}**"])
        print(rows[-1])
    md = ("## Two independent one-thread copies at once against one alone\n\n"
          f"{a.rounds} rounds, {a.calls} pair-loop calls and {a.steps} steps per worker and round; load averages: "
          f"{'; '.join(loads)}\n\n"
          + md_table(["N", "pair loop ms, alone (min)", "together (min of the slower)", "ceiling 2 alone / together",
                      "step ms, alone (min)", "together", "ceiling"], rows))
    write_results(a.name, {"results": results, "loads": loads, "rounds": a.rounds, "steps": a.steps,
                           "calls": a.calls}, md)


if __name__ == "__main__":
    main()
