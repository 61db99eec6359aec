"""Memory of the neighbour lists (benchmarks/memory.py measures the peak; docs/performance.md).

At 10^6 particles the peak of a run was a list rebuild that still held the stale list (a local
reference in ``Simulation.neighbours``): two lists at once, 312 B per particle more.
"""
import gc
import weakref

import numpy as np

import sphframe.simulation as simulation
from sphframe.neighbours.cell_list import INDEX_DTYPE
from sphframe.scenario.build import build_from_file


def test_the_stale_list_is_freed_before_its_successor_is_built(tg_small, monkeypatch):
    sim = build_from_file(tg_small)
    sim.initialise()
    cut = [lp.cutoff for lp in sim.loops if lp.is_pair][0]
    start, idx = sim.neighbours(cut)
    assert idx.dtype == INDEX_DTYPE == np.int32 and start.dtype == np.int64
    old = weakref.ref(idx)
    del start, idx
    seen = []
    build = simulation.build_neighbour_list

    def spy(*args, **kw):
        gc.collect()
        seen.append(old() is None)  # nothing holds the stale list while the new one is built
        return build(*args, **kw)

    monkeypatch.setattr(simulation, "build_neighbour_list", spy)
    # (a uniform translation keeps the list valid under the relative-displacement rule: the classic one only)
    monkeypatch.setattr(sim, "RELATIVE_LIST_TEST", False)
    sim.fields["x"][:] = np.mod(sim.fields["x"] + 0.37 * sim.kernel.h, 1.0)  # beyond half the skin: a rebuild
    sim.neighbours(cut)
    assert seen == [True]
