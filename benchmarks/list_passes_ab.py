"""The list build's passes and the list-reuse test on 1 and 2 threads, called directly, interleaved.

    NUMBA_NUM_THREADS=2 python benchmarks/list_passes_ab.py [NX] [--rounds R] [--calls C] [--name NAME]

On the state of the Taylor-Green benchmark's scene (``benchmarks/step_parts.py``'s, NX per side, after
``--steps`` steps so that the list's ``x0`` is old and the particles have moved), round by round:

* ``half 1t``: the half list (j > i) on one thread (``_one_pass``, the serial path);
* ``half 2t``: the half list on two threads (``_count_pass`` then ``_fill_pass``);
* ``full 1t`` / ``full 2t``: the same for the full list;
* ``valid 1t`` / ``valid 2t``: ``list_still_valid`` on the list's ``x0`` (the relative test; on two
  threads its pass over the particles in chunks);
* ``setup``: the grid, the counting sort and the cells' extents (serial in both).

Each variant is called C times per round; wall (``perf_counter``) and CPU (``process_time``: both
threads' together) of every call are kept; minimum and median over all calls are printed.  The lists
of the two thread counts are compared (``np.array_equal``) once.  Raw numbers go to
``benchmarks/results/NAME.json`` with the load averages.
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("nx", type=int, nargs="?", default=200)
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--calls", type=int, default=3)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--name", default="list_passes_ab")
    a = ap.parse_args(argv)
    import numba
    import numpy as np

    from _common import load_average
    from step_parts import build

    from sphframe.compile import runtime
    from sphframe.neighbours import cell_list as CL
    from sphframe.neighbours.validity import list_still_valid

    sim = build(a.nx)
    sim.run(max_steps=a.steps)
    x = sim.fields["x"]
    key = next(k for k in sim._lists if isinstance(k, tuple))
    c = sim._lists[key]
    cut, r = c.cutoff, c.radius
    lo, hi, per, box = sim._lo, sim._hi, sim._pmask, sim._box

    def on(t, fn):
        def call():
            numba.set_num_threads(t)
            with runtime.pinned(t):
                return fn()
        return call

    variants = {
        "setup": on(1, lambda: CL._setup(x, r, lo, hi, per, 0)),
        "half 1t": on(1, lambda: CL.build_neighbour_list(x, r, lo, hi, per, half=True)),
        "half 2t": on(2, lambda: CL.build_neighbour_list(x, r, lo, hi, per, half=True)),
        "full 1t": on(1, lambda: CL.build_neighbour_list(x, r, lo, hi, per)),
        "full 2t": on(2, lambda: CL.build_neighbour_list(x, r, lo, hi, per)),
        "valid 1t": on(1, lambda: list_still_valid(x, c.x0, box, per, cut, r)),
        "valid 2t": on(2, lambda: list_still_valid(x, c.x0, box, per, cut, r)),
    }
    same = {}
    for kind in ("half", "full"):
        p, q = variants[f"{kind} 1t"](), variants[f"{kind} 2t"]()
        same[kind] = bool(np.array_equal(p[0], q[0]) and np.array_equal(p[1], q[1]) and p[1].dtype == q[1].dtype)
    same["valid"] = variants["valid 1t"]() == variants["valid 2t"]()
    raw = {k: {"wall": [], "cpu": []} for k in variants}
    loads = [load_average()]
    for _ in range(a.rounds):
        for k, fn in variants.items():
            for _ in range(a.calls):
                w0, c0 = time.perf_counter(), time.process_time()
                fn()
                raw[k]["wall"].append(time.perf_counter() - w0)
                raw[k]["cpu"].append(time.process_time() - c0)
        loads.append(load_average())
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    print(f"N = {a.nx ** 2}, list radius {r:.6g}; identical 1t / 2t: {same}; load {'; '.join(loads)}")
    print(f"  {'variant':10s} {'wall min':>9s} {'wall med':>9s} {'cpu min':>9s} {'cpu med':>9s}   (ms)")
    summary = {}
    for k, v in raw.items():
        s = {m: (min(v[m]), statistics.median(v[m])) for m in ("wall", "cpu")}
        summary[k] = s
        print(f"  {k:10s} {s['wall'][0] * 1e3:9.3f} {s['wall'][1] * 1e3:9.3f} {s['cpu'][0] * 1e3:9.3f} "
              f"{s['cpu'][1] * 1e3:9.3f}")
    for kind in ("half", "full", "valid"):
        w1, w2 = summary[f"{kind} 1t"]["wall"], summary[f"{kind} 2t"]["wall"]
        print(f"  {kind}: 2 threads vs 1, wall: {w1[0] / w2[0]:.2f}x (min), {w1[1] / w2[1]:.2f}x (median)")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"{a.name}.json").write_text(json.dumps(
        {"nx": a.nx, "radius": r, "identical": same, "loads": loads, "raw": raw, "summary": summary}, indent=1))


if __name__ == "__main__":
    main()
