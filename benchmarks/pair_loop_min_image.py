"""What the minimum image costs in the generated symmetric pair loop (a measurement for codegen's owner).

    NUMBA_NUM_THREADS=1 python benchmarks/pair_loop_min_image.py [NX] [--rounds R]

Builds the Taylor-Green scene of ``benchmarks/taylor_green_vs_pysph.py`` (``step_parts.build``), takes
the generated module's source (``sim.loop_source``), and compiles, without numba's cache, two copies of
its symmetric pair loop ``_loop_1_sym``: as generated (``e -= L * rint(e * (1/L))`` for every candidate
pair and periodic axis) and with that correction only where ``|e| > L/2`` (the rule the neighbour
search and ``_max_displacement`` use).  Both are called alternately on the same state and list (the
accumulators zeroed before each call), ``R`` rounds, CPU time, minimum per variant; the outputs are
compared bit for bit.  (With ``e * (1/L)`` rather than ``e / L``, ``|e|`` within an ulp below ``L/2``
could round ``e / L`` up past 0.5 and the generated code would take the far image; such a pair is
beyond every cut-off unless the list radius is clamped to exactly ``L/2``.)  Nothing in sphframe is
changed by this script.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def variants(src):
    """The generated module's namespace twice: as generated and with the branch, both uncached."""
    src = src.replace("@numba.njit(**_JIT)", "@numba.njit(**dict(_JIT, cache=False))")
    src = src.replace("@numba.njit(**_PARALLEL)", "@numba.njit(**dict(_PARALLEL, cache=False))")
    branched = re.sub(r"^(\s*)(e(\d)) -= L(\d) \* np\.rint\(e\3 \* IL\4\)$",
                      lambda m: f"{m.group(1)}if abs({m.group(2)}) > 0.5 * L{m.group(4)}:\n{m.group(1)}    "
                                f"{m.group(2)} -= L{m.group(4)} * np.rint({m.group(2)} * IL{m.group(4)})",
                      src, flags=re.M)
    if branched == src:
        raise SystemExit("no minimum-image line found in the generated source")
    out = []
    for s in (src, branched):
        ns = {"__name__": "sphframe_loops_ab"}
        exec(compile(s, "<generated>", "exec"), ns)
        out.append(ns)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("nx", type=int, nargs="?", default=200)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args(argv)
    from step_parts import build

    sim = build(a.nx)
    (k, lp), = [(k, lp) for k, lp in enumerate(sim.loops) if lp.is_pair]
    name = lp.function.__name__
    f = sim.fields
    start, idx = sim.neighbours(lp.cutoff, True)
    args = [f[n] for n in lp.field_names]
    gen, br = variants(sim.loop_source)
    inner = gen[f"{name}_args"](f["x"], sim._box, start, idx, *args, *lp.const_args)
    acc = [i for i, v in enumerate(inner) if isinstance(v, np.ndarray) and v.flags.writeable and v is not f["x"]
           and any(v is f.get(n) for n in ("dvdt", "drhodt", "dUdt"))]
    assert acc, "no accumulator among the loop's arguments"
    best = {"generated": np.inf, "branch": np.inf}
    results = {}
    for _ in range(a.rounds):
        for label, ns in (("generated", gen), ("branch", br)):
            fn = ns[f"_{name}_sym"]
            for i in acc:
                inner[i][...] = 0.0
            c0 = time.process_time()
            fn(*inner)
            best[label] = min(best[label], time.process_time() - c0)
            results[label] = [inner[i].copy() for i in acc]
    same = all(np.array_equal(u, v) for u, v in zip(results["generated"], results["branch"]))
    print(f"N = {sim.n}: symmetric pair loop, CPU ms (min of {a.rounds}): generated {best['generated'] * 1e3:.2f}, "
          f"|e| > L/2 branch {best['branch'] * 1e3:.2f} ({best['generated'] / best['branch']:.3f}x); "
          f"outputs bit-identical: {same}")


if __name__ == "__main__":
    main()
