"""CPU time of compiling the neighbour-list build alone, with an empty numba cache (one thread).

    rm -rf /tmp/nc && NUMBA_CACHE_DIR=/tmp/nc NUMBA_NUM_THREADS=1 [PYTHONPATH=TREE] python benchmarks/list_compile_cold.py

Imports ``sphframe.neighbours.cell_list`` (of ``TREE`` when ``PYTHONPATH`` names an export of another
checkout), builds a 2D half and a full list of 3 000 random particles in a periodic box (the dense grid,
the serial one-pass build: what a one-thread cold first step compiles), and prints the CPU seconds of
the two builds (all compiling) and the functions numba compiled, with their counts (a function compiled
for two signatures shows 2).  Run it alternately for two trees, each time with a fresh cache directory.
"""
import time

C0 = time.process_time()
import numpy as np  # noqa: E402
from numba.core import event as ev  # noqa: E402

_count = {}


class _Compiles(ev.Listener):
    def on_start(self, e):
        f = getattr((e.data or {}).get("dispatcher"), "py_func", None)
        if f is not None:
            k = f.__name__ if f.__name__ != "impl" else f.__qualname__
            _count[k] = _count.get(k, 0) + 1

    def on_end(self, e):
        pass


ev.register("numba:compile", _Compiles())
from sphframe.neighbours import cell_list as CL  # noqa: E402

C1 = time.process_time()
x = np.random.default_rng(1).random((3000, 2))
for half in (True, False):
    CL.build_neighbour_list(x, 0.05, np.zeros(2), np.ones(2), np.array([True, True]), half=half)
C2 = time.process_time()
print(f"import {C1 - C0:.2f} s, list build compile {C2 - C1:.2f} s CPU; compilations {sum(_count.values())}: "
      + ", ".join(f"{k} x{v}" for k, v in sorted(_count.items())))
