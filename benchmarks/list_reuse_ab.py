"""Reusing Verlet lists on relative displacements, on and off, in one process (interleaved).

    NUMBA_NUM_THREADS=1 python benchmarks/list_reuse_ab.py [NX ...] [--rounds R] [--steps S] [--name NAME]

Two copies of the Taylor-Green scene of ``benchmarks/taylor_green_vs_pysph.py`` (``step_parts.build``),
one with ``Simulation.RELATIVE_LIST_TEST`` off (the classic rule only: a list is rebuilt once a particle
has moved half the skin), one with it on (:mod:`sphframe.neighbours.validity`); chunks of S steps
(default 150: several list lifetimes) are timed alternately, R rounds, CPU time (``process_time``) per
step, and the list builds counted.  At the end the two copies' fields are compared bit for bit (they
ran the same steps).  Raw numbers to ``benchmarks/results/NAME.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--name", default="list_reuse_ab")
    a = ap.parse_args(argv)
    from _common import load_average
    from step_parts import build

    out = {"loads": [load_average()], "sizes": {}}
    for nx in a.sizes:
        sims = {"classic": build(nx), "relative": build(nx)}
        sims["classic"].RELATIVE_LIST_TEST = False
        t = {k: [] for k in sims}
        b = {k: [] for k in sims}
        for _ in range(a.rounds):
            for k, sim in sims.items():
                b0 = sim.list_builds
                c0 = time.process_time()
                sim.run(max_steps=a.steps)
                t[k].append((time.process_time() - c0) / a.steps)
                b[k].append(sim.list_builds - b0)
        same = all(np.array_equal(sims["classic"].fields[f], sims["relative"].fields[f]) for f in sims["classic"].fields)
        out["loads"].append(load_average())
        out["sizes"][nx] = {"cpu_step_s": t, "builds": b, "bit_identical": same}
        mc, mr = np.median(t["classic"]), np.median(t["relative"])
        print(f"N = {nx * nx}: CPU ms/step, median (min) of {a.rounds} chunks of {a.steps} steps: classic "
              f"{mc * 1e3:.2f} ({min(t['classic']) * 1e3:.2f}), relative {mr * 1e3:.2f} ({min(t['relative']) * 1e3:.2f}); "
              f"{mc / mr:.3f}x on the medians; list builds per chunk {b['classic']} / {b['relative']}; "
              f"fields bit-identical: {same}; load {out['loads'][-1]}")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"{a.name}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
