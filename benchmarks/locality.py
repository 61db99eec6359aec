"""What the storage order of the particles costs the step: id (lattice) order, cells, Morton, shuffled.

    NUMBA_NUM_THREADS=1 python benchmarks/locality.py [NX ...]     # default 100 200 (10 000, 40 000)

Builds the 2D Taylor-Green scene of benchmarks/taylor_green_vs_pysph.py (n_per_side = NX, h = 1/NX,
PySPH's fixed dt, one thread) and, in one process, interleaved, 3 rounds of: the CPU time per step of
S steps with the particles stored in

* ``id``: the order the initial condition made (a row-major lattice: the rows of a particle's
  neighbours are contiguous runs of every array);
* ``cells``: sorted by cell of side cut-off / 3, row-major (:func:`sphframe.neighbours.order.cell_order`,
  what ``run.reorder: cells`` applies);
* ``coarse cells``: the same with cells of a whole list radius, cut-off * (1 + skin);
* ``morton``: along the Morton curve of cells of side cut-off / 6 (about one particle per cell);
* ``shuffled``: a random permutation (the worst case of a flow that has mixed its particles);
* ``shuffled+reorder``: the shuffled storage with ``run.reorder: cells`` on (the run sorts it by cell
  at its first step and every 8 list builds).

Each layout is applied to the same warm simulation (fields permuted in place, lists dropped) and
undone afterwards; the minimum over the rounds is reported.  Writes benchmarks/results/locality.json/md.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import ROOT, load_average, md_table, write_results  # noqa: E402

LAYOUTS = ["id", "cells", "coarse cells", "morton", "shuffled", "shuffled+reorder"]


def _permute(sim, p):
    for a in sim.fields.values():
        if a.ndim and a.shape[0] == sim.n:
            a[...] = a[p]
    sim._lists.clear()


def measure(nx: int, rounds: int = 3) -> dict:
    from sphframe.neighbours.order import cell_order, inverse_permutation, morton_order
    from sphframe.scenario.build import build_from_file

    h = 1.0 / nx
    dt = min(0.25 * h / 11.0, 0.125 * h * h / 0.01)
    sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml", [
        f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={h!r}", "run.threads=1",
        f"integrator.dt.fixed={dt!r}"])
    sim.run(max_steps=3)
    steps = max(10, 800_000 // (nx * nx))
    cut = min(lp.cutoff for lp in sim.loops if lp.is_pair)
    res = {k: [] for k in LAYOUTS}
    for rnd in range(rounds):
        for layout in LAYOUTS:
            x = sim.fields["x"]
            if layout == "id":
                p = np.arange(sim.n)
            elif layout == "cells":
                p = cell_order(x, cut / 3.0)
            elif layout == "coarse cells":
                p = cell_order(x, cut * (1.0 + sim.skin))
            elif layout == "morton":
                p = morton_order(x, sim._lo, cut / 6.0)
            else:
                p = np.random.default_rng(rnd).permutation(sim.n)
            _permute(sim, p)
            if layout == "shuffled+reorder":
                sim.scenario.run.reorder = "cells"
                sim.__dict__.pop("_reorder_ok", None)
            sim.run(max_steps=1)  # the lists of this layout
            t0 = time.process_time()
            sim.run(max_steps=steps)
            res[layout].append(1e3 * (time.process_time() - t0) / steps)
            sim.scenario.run.reorder = "none"
            sim.__dict__.pop("_reorder_ok", None)
            _permute(sim, inverse_permutation(p))  # back to the id layout (the run restored its own order)
    return {"nx": nx, "n": sim.n, "steps": steps, "cpu_ms_per_step": res,
            "min_cpu_ms_per_step": {k: min(v) for k, v in res.items()}}


def main(argv=None):
    nxs = [int(a) for a in (argv if argv is not None else sys.argv[1:])] or [100, 200]
    loads = [load_average()]
    out = []
    for nx in nxs:
        out.append(measure(nx))
        loads.append(load_average())
    rows = []
    for r in out:
        m = r["min_cpu_ms_per_step"]
        for k in LAYOUTS:
            rows.append([r["n"], k, f"{m[k]:.2f}", f"{m['id'] / m[k]:.2f}",
                         ", ".join(f"{v:.2f}" for v in r["cpu_ms_per_step"][k])])
    md = ("## Storage order and the step (Taylor-Green 2D, one thread, CPU ms per step)\n\n"
          f"Load average before and after each size: {'; '.join(loads)} (2 cores shared: times are inflated)\n\n"
          + md_table(["N", "layout", "CPU ms/step (min)", "speed vs id order", "rounds"], rows))
    write_results("locality", {"results": out, "loads": loads}, md)


if __name__ == "__main__":
    main()
