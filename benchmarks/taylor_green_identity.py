"""Bit-identity of the PySPH-comparison Taylor-Green run (many list reuses) between two checkouts.

    NUMBA_NUM_THREADS=1 python benchmarks/taylor_green_identity.py record DIR [--nx 200] [--steps 300]
    NUMBA_NUM_THREADS=1 python benchmarks/taylor_green_identity.py compare DIR [--nx 200] [--steps 300]

The scene of ``benchmarks/taylor_green_vs_pysph.py`` (``step_parts.build``: n_per_side = NX, h = 1/NX,
the fixed dt of PySPH's example, leapfrog, one thread), run for ``--steps`` steps; ``record`` saves every
field and the number of list builds to ``DIR/taylor_green_NX.npz`` (run it on the old code, e.g. with
``PYTHONPATH`` set to an export of it and this file copied there), ``compare`` runs the same on this code
and checks every field with ``np.array_equal`` (exit 1 if one differs); it prints both list-build counts.
The bundled scenes (``trajectory_identity.py``) are too small and too short for the lists to outlive the
classic reuse rule; this run is where they do.  ``--threads 2`` (with ``NUMBA_NUM_THREADS=2``): the same on
two threads (its threaded loops and list passes; a 2-thread run is deterministic, but not bit-identical to
a 1-thread one: compare it with a 2-thread recording).
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["record", "compare"])
    ap.add_argument("dir")
    ap.add_argument("--nx", type=int, default=200)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1, help="run.threads (give numba the pool: NUMBA_NUM_THREADS)")
    a = ap.parse_args(argv)
    from step_parts import build

    sim = build(a.nx, [f"run.threads={a.threads}"] if a.threads != 1 else [])  # (3 warm-up steps)
    b0 = sim.list_builds
    sim.run(max_steps=a.steps)
    fields = {k: np.array(v) for k, v in sim.fields.items()}
    path = os.path.join(a.dir, f"taylor_green_{a.nx}" + (f"_{a.threads}t" if a.threads != 1 else "") + ".npz")
    builds = sim.list_builds - b0
    if a.mode == "record":
        os.makedirs(a.dir, exist_ok=True)
        np.savez(path, __builds=builds, __time=sim.time, **fields)
        print(f"recorded {len(fields)} fields, t = {sim.time:.6g}, {builds} list builds in {a.steps} steps")
        return 0
    ref = np.load(path)
    bad = [k for k in fields if not np.array_equal(fields[k], ref[k])]
    same_t = float(ref["__time"]) == sim.time
    print(f"{'bit-identical' if not bad and same_t else 'DIFFERENT: ' + ', '.join(bad)} ({len(fields)} fields, "
          f"t {'equal' if same_t else 'differs'}); list builds in {a.steps} steps: recorded {int(ref['__builds'])}, "
          f"now {builds}")
    return 1 if bad or not same_t else 0


if __name__ == "__main__":
    sys.exit(main())
