"""How many parallel regions a 2-thread Taylor-Green step opens, and which compiled functions open them; and
what one region costs.  Neither depends on the machine's load (the count is exact; the cost is a minimum).

    python benchmarks/threads_regions.py count [NX ...] [--steps K] [--warmup W]
    python benchmarks/threads_regions.py cost [--calls C]

``count``: runs the scene of ``step_parts.py`` (n_per_side = NX, h = 1/NX, fixed dt, leapfrog,
``run.threads=2``, ``NUMBA_NUM_THREADS=2``) under ``gdb`` with a breakpoint on ``GOMP_parallel`` (numba's
OpenMP layer opens every ``prange`` region through it), once with W warm-up steps and once with W + K: the
difference of the hit counts over K is the regions per step; with ``--by-function`` each hit's backtrace
names the compiled function (regions per step by function, from the second run alone, W + K steps).
``cost``: an empty ``prange`` over 2 entries called C times back to back on 1 and on 2 threads, then after a
busy gap of 50, 500 and 2000 us (wall, minimum / median / 90th percentile): what a region costs when the
second thread spins, and when it must be woken.
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

CHILD = r"""
import sys
sys.path.insert(0, {here!r})
from step_parts import ROOT, dt_of
from sphframe.scenario.build import build_from_file
nx, k, w = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
sets = [f"particles.0.initial_condition.n_per_side={{nx}}", f"kernel.h={{1.0 / nx!r}}",
        f"integrator.dt.fixed={{dt_of(nx)!r}}", "run.threads=2", "integrator.name=leapfrog", "run.end_time=1e9"]
sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml", sets)
sim.run(max_steps=w)
b0 = sim.list_builds
sim.run(max_steps=k)
print("LIST_BUILDS", sim.list_builds - b0)
"""


def _gdb(nx, k, w, by_function):
    script = ["set breakpoint pending on", "set pagination off", "break GOMP_parallel"]
    if by_function:
        script += ["commands 1", "silent", "bt 3", "continue", "end"]
    else:
        script += ["ignore 1 1000000000"]
    script += ["run", "info breakpoints"]
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    with tempfile.NamedTemporaryFile("w", suffix=".gdb", delete=False) as fh:  # (commands need a script file)
        fh.write("\n".join(script) + "\n")
    try:
        cmd = ["gdb", "-batch", "-x", fh.name, "--args", sys.executable, "-c", CHILD.format(here=str(HERE)),
               str(nx), str(k), str(w)]
        out = subprocess.run(cmd, capture_output=True, text=True, env=env).stdout
    finally:
        os.unlink(fh.name)
    builds = int(re.search(r"LIST_BUILDS (\d+)", out).group(1))
    if by_function:
        names = collections.Counter()
        for line in out.splitlines():
            m = re.match(r"#[12]\s+0x[0-9a-f]+ in (?!cpython::)([A-Za-z_][\w:]*?)(?:\[abi|\()", line)
            if m and "parallel_for" not in m.group(1) and not m.group(1).startswith("numba::"):
                names[m.group(1).split("::")[-1]] += 1
        return sum(names.values()), builds, names
    hits = int(re.search(r"already hit (\d+) time", out).group(1))
    return hits, builds, None


def count(a):
    for nx in a.sizes:
        h0, _, _ = _gdb(nx, 0, a.warmup, False)
        h1, builds, _ = _gdb(nx, a.steps, a.warmup, False)
        print(f"N = {nx * nx}: {(h1 - h0) / a.steps:.2f} parallel regions per step over {a.steps} steps after "
              f"{a.warmup} ({builds} list builds among them)")
        if a.by_function:
            _, _, names = _gdb(nx, a.steps, a.warmup, True)
            total = a.warmup + a.steps
            for name, c in names.most_common():
                print(f"    {name:40s} {c / total:6.2f} per step")


def cost(a):
    import numba
    import numpy as np

    @numba.njit(parallel=True)
    def empty(x):
        for t in numba.prange(x.shape[0]):
            x[t] += 1.0

    x = np.zeros(2)
    empty(x)

    def stats(ts):
        ts.sort()
        return f"min {ts[0] * 1e6:.2f} us, median {ts[len(ts) // 2] * 1e6:.2f}, 90th {ts[9 * len(ts) // 10] * 1e6:.2f}"

    for nt in (1, 2):
        numba.set_num_threads(nt)
        ts = []
        for _ in range(a.calls):
            c0 = time.perf_counter()
            empty(x)
            ts.append(time.perf_counter() - c0)
        print(f"{nt} thread(s), back to back: {stats(ts)}")
    numba.set_num_threads(2)
    for gap in (50e-6, 500e-6, 2000e-6):
        ts = []
        for _ in range(max(100, a.calls // 10)):
            g = time.perf_counter() + gap
            while time.perf_counter() < g:
                pass
            c0 = time.perf_counter()
            empty(x)
            ts.append(time.perf_counter() - c0)
        print(f"2 threads after a busy gap of {gap * 1e6:.0f} us: {stats(ts)}")
    from _common import load_average

    print(f"load {load_average()}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["count", "cost"])
    ap.add_argument("sizes", type=int, nargs="*", default=[200, 100])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=60)
    ap.add_argument("--by-function", action="store_true")
    ap.add_argument("--calls", type=int, default=20000)
    a = ap.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "2")
    (count if a.mode == "count" else cost)(a)


if __name__ == "__main__":
    main()
