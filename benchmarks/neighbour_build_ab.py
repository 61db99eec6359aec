"""One neighbour-list build, this checkout's ``cell_list`` against another's, in one process.

    NUMBA_NUM_THREADS=1 python benchmarks/neighbour_build_ab.py --base-tree /tmp/main_tree [NX ...] [--rounds R]

For the Taylor-Green scene of ``benchmarks/taylor_green_vs_pysph.py`` (``step_parts.build``, after its 3
warm-up steps) builds the scene's list (its radius, half and full) with this checkout's
``sphframe/neighbours/cell_list.py`` and with the file of the same path in ``--base-tree`` (loaded as a
module of its own), alternately, R rounds; prints the minimum CPU time of each and checks that the lists
are identical.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--base-tree", required=True)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args(argv)
    from sphframe.neighbours import cell_list as new
    from step_parts import build

    spec = importlib.util.spec_from_file_location(
        "cell_list_base", os.path.join(a.base_tree, "sphframe", "neighbours", "cell_list.py"))
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)
    for nx in a.sizes:
        sim = build(nx)
        x = sim.fields["x"]
        lp = [lp for lp in sim.loops if lp.is_pair][0]
        radius = sim._lists[("half", lp.cutoff)].radius
        best, lists = {}, {}
        for _ in range(a.rounds):
            for name, mod in (("base", old), ("this", new)):
                for half in (True, False):
                    c0 = time.process_time()
                    lists[name, half] = mod.build_neighbour_list(x, radius, sim._lo, sim._hi, sim._pmask, half=half)
                    best[name, half] = min(best.get((name, half), np.inf), time.process_time() - c0)
        for half in (True, False):
            same = all(np.array_equal(u, v) for u, v in zip(lists["base", half], lists["this", half]))
            print(f"N = {nx * nx}, {'half' if half else 'full'} list: base {best['base', half] * 1e3:.2f} ms, this "
                  f"{best['this', half] * 1e3:.2f} ms ({best['base', half] / best['this', half]:.3f}x); identical: {same}")


if __name__ == "__main__":
    main()
