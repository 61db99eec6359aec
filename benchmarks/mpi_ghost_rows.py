"""What the ghost rows cost a rank, and what skipping them would save: the list build, the particle
(EOS) loop and the integrator's array updates on a rank's local set (owned + ghosts) against the same
work on its owned rows only, interleaved, on every rank.

    mpiexec -n 2 python benchmarks/mpi_ghost_rows.py [--n-side 316] [--repeats 15] [--name mpi_ghost_rows]

Case: scenarios/taylor_green_2d.yaml at n_per_side x n_per_side particles (h = 1 / n_per_side), built
on every rank, evaluated once, distributed (:meth:`Exchange.distribute`), evaluated once more on the
local set.  Then ``--repeats`` times, in turn:

* **list build**: a *prototype* of a row-restricted build (:func:`rows_pass`, a copy of the one-thread
  pass of ``sphframe.neighbours.cell_list`` that visits row ``i`` only from ``jfrom[i]``) run twice:
  visiting every row as the build does now (``jfrom = i + 1`` for the half list of the symmetric loops,
  0 for a full list), and restricted (owned rows as before, ghost rows of a full list not at all, ghost
  rows of a half list from the next owned row on: their pairs with ghosts are dropped by
  ``Exchange.local_list`` anyway), the list radius and kind of the run's pair loop, each followed by
  ``Exchange.local_list``; the results are checked to be identical to each other and to
  ``build_neighbour_list`` + ``Exchange.local_list``.  (The prototype pass itself measured about 30 %
  slower than cell_list's compiled pass on the same rows, serially on 99 856 particles, for reasons not
  found; the *difference* of its two variants is the saving);
* **particle loop** (the EOS): the compiled loop on the local arrays against the same loop on
  contiguous copies of the owned rows (what a row range in the generated loop would do);
* **integrator updates**: leapfrog's array updates of one step (``assign_axpy`` / ``axpy`` of every
  evolved field and of the positions) on the local arrays against the owned rows' copies.

Times: ``time.perf_counter`` of each call on this rank (the ranks run the same sequence and are
synchronised with a ``Barrier`` before each item; the two variants' order alternates from one repeat to
the next); the minimum and the median over the repeats.
Writes benchmarks/results/NAME.{json,md} (rank 0, with every rank's numbers).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import ROOT, load_average, md_table, write_results  # noqa: E402

TG = ROOT / "scenarios" / "taylor_green_2d.yaml"


def _rows_pass():
    import numpy as np
    from numba import njit

    from sphframe.compile.flags import JIT
    from sphframe.neighbours.cell_list import INDEX_DTYPE, _max_occupancy, _sort_small, _visit

    @njit(**dict(JIT, cache=False))  # the flags of cell_list's own passes (not cached: a closure)
    def rows_pass(x, xs, coords, ext, n, per, box, cut2, three, cell_start, skeys, ukeys, order, jfrom):
        """The one-thread pass of cell_list, row i from its neighbours j >= jfrom[i] (none if jfrom[i] >= N)."""
        npart, dim = x.shape
        nbuf = min(_max_occupancy(cell_start, skeys) * 5 ** dim, npart) + 2
        start = np.empty(npart + 1, np.int64)
        start[0] = 0
        buf = np.empty(nbuf, np.int64)
        idx = np.empty(64 + 40 * npart, INDEX_DTYPE)
        w = 0
        for i in range(npart):
            j0 = jfrom[i]
            if j0 < npart:
                m = _visit(i, x, xs, coords, ext, n, per, box, cut2, three, cell_start, skeys, ukeys, order,
                           True, buf, j0)
                if w + m > idx.shape[0]:
                    grown = np.empty(2 * idx.shape[0] + m, INDEX_DTYPE)
                    for q in range(w):
                        grown[q] = idx[q]
                    idx = grown
                _sort_small(buf, m)
                for q in range(m):
                    if buf[q] != i:
                        idx[w] = buf[q]
                        w += 1
            start[i + 1] = w
        return start, idx[:w]

    return rows_pass


def jfrom_rows(is_owned, half):
    """Where each row's neighbours start: owned rows at 0 (full) or i + 1 (half); ghost rows of a full
    list nowhere (N), of a half list at the next owned row (N if none)."""
    import numpy as np

    n = len(is_owned)
    rows = np.arange(n, dtype=np.int64)
    if not half:
        return np.where(is_owned, 0, n).astype(np.int64)
    own = np.flatnonzero(is_owned)
    nxt = np.searchsorted(own, rows, side="right")
    nxt_own = np.where(nxt < len(own), own[np.minimum(nxt, len(own) - 1)], n)
    return np.where(is_owned, rows + 1, nxt_own).astype(np.int64)


def build(n_side):
    from mpi4py import MPI

    from sphframe.parallel.exchange import Exchange
    from sphframe.scenario.build import build_simulation
    from sphframe.scenario.load import load_scenario

    sets = [f"particles.0.initial_condition.n_per_side={n_side}", f"kernel.h={1.0 / n_side!r}", "run.threads=1"]
    scenario, resolved = load_scenario(str(TG), sets)
    sim = build_simulation(scenario, resolved, source=str(TG))
    sim.initialise()
    ex = Exchange(MPI.COMM_WORLD, sim)
    ex.distribute(sim)
    sim.exchange = ex
    sim.evaluate()
    return sim, ex


def _items(sim, ex):
    """name -> (local variant, owned-only variant) of each piece of work."""
    import numpy as np

    from sphframe.builtin.integrators._ops import assign_axpy, axpy
    from sphframe.neighbours.cell_list import _setup, build_neighbour_list

    rows_pass = _rows_pass()
    pair = next(lp for lp in sim.loops if lp.is_pair)
    half = sim.half_list(pair)
    radius = pair.cutoff * (1.0 + sim.skin)
    x = sim.fields["x"]
    jfrom = jfrom_rows(ex._is_owned, half)

    every = np.arange(sim.n, dtype=np.int64) + 1 if half else np.zeros(sim.n, np.int64)

    def prototype(jf):
        _, lookup = _setup(np.ascontiguousarray(x), float(radius), sim._lo, sim._hi, sim._pmask, 0)
        s, i = rows_pass(x, *lookup, jf)
        return ex.local_list(s, i, half)

    s, i = build_neighbour_list(x, radius, sim._lo, sim._hi, sim._pmask, half=half)
    a, b, c = ex.local_list(s, i, half), prototype(every), prototype(jfrom)
    assert all(np.array_equal(p, q) and np.array_equal(p, r) for p, q, r in zip(a, b, c)), "the lists differ"
    own = ex.own
    eos = next(lp for lp in sim.loops if not lp.is_pair)
    start, idx = sim._empty_list()
    loc = {k: sim.fields[k] for k in eos.field_names}
    cpy = {k: np.ascontiguousarray(v[own]) for k, v in loc.items()}
    xo = np.ascontiguousarray(x[own])
    s0, i0 = np.zeros(len(own) + 1, np.int64), idx

    def eos_local():
        eos.function(x, sim._box, start, idx, *[loc[k] for k in eos.field_names], *eos.const_args)

    def eos_owned():
        eos.function(xo, sim._box, s0, i0, *[cpy[k] for k in eos.field_names], *eos.const_args)

    names = sorted({"x"} | {s for s, _ in sim.evolved} | {r for _, r in sim.evolved})
    arr_l = {k: sim.fields[k].copy() for k in names}
    arr_o = {k: np.ascontiguousarray(sim.fields[k][own]) for k in names}
    half_l = {s: np.empty_like(arr_l[s]) for s, _ in sim.evolved}
    half_o = {s: np.empty_like(arr_o[s]) for s, _ in sim.evolved}

    def updates(arr, hb):
        dt = 1e-9  # (the values do not matter: the same arithmetic per element)
        for s, r in sim.evolved:
            assign_axpy(hb[s], arr[s], 0.5 * dt, arr[r])
        axpy(arr["x"], dt, hb["v"])
        for s, r in sim.evolved:
            axpy(arr[s], dt, arr[r])
        for s, r in sim.evolved:
            assign_axpy(arr[s], hb[s], 0.5 * dt, arr[r])

    info = {"half_list": bool(half), "list_radius": float(radius), "rows_local": int(sim.n), "rows_owned": int(len(own)),
            "ghost_rows_visited": int(np.sum((~ex._is_owned) & (jfrom < sim.n)))}
    return info, {"list build (prototype pass: every row / restricted)": (lambda: prototype(every),
                                                                           lambda: prototype(jfrom)), "particle loop (EOS)": (eos_local, eos_owned),
                  "integrator updates (one step)": (lambda: updates(arr_l, half_l), lambda: updates(arr_o, half_o))}


def measure(n_side, repeats):
    import numpy as np
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    sim, ex = build(n_side)
    info, items = _items(sim, ex)
    times = {k: ([], []) for k in items}
    for rep in range(repeats):
        for k, fns in items.items():
            for v in ((0, 1) if rep % 2 == 0 else (1, 0)):  # the order alternates between repeats
                fn = fns[v]
                comm.Barrier()
                t0 = time.perf_counter()
                fn()
                times[k][v].append(time.perf_counter() - t0)
    mine = {"rank": comm.rank, **info,
            "times_ms": {k: [float(np.min(t) * 1e3) for t in tv] + [float(np.median(t) * 1e3) for t in tv]
                         for k, tv in times.items()}}
    return ex.N, comm.gather(mine, root=0)


def markdown(N, ranks, repeats, name, load):
    rows = []
    for r in ranks:
        for k, (lmin, omin, lmed, omed) in r["times_ms"].items():
            rows.append([r["rank"], k, f"{lmin:.3f}", f"{omin:.3f}", f"{lmin - omin:+.3f} ({(lmin - omin) / lmin:+.1%})",
                         f"{lmed:.3f}", f"{omed:.3f}"])
    head = ", ".join(f"rank {r['rank']}: {r['rows_owned']} owned of {r['rows_local']} local rows, "
                     f"{r['ghost_rows_visited']} ghost rows still visited by the restricted build" for r in ranks)
    return (f"# Ghost rows on each rank ({name})\n\nTG 2D, {N} particles on {len(ranks)} ranks, {repeats} interleaved "
            f"repeats, the list {'half (symmetric loops)' if ranks[0]['half_list'] else 'full'}; {head}; "
            f"1-minute load {load}.\n\n"
            + md_table(["rank", "work", "local rows, ms min", "owned rows only, ms min", "saving (min)",
                        "local, median", "owned only, median"], rows))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n-side", type=int, default=316)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--name", default="mpi_ghost_rows")
    a = ap.parse_args(argv)
    load0 = load_average()
    N, ranks = measure(a.n_side, a.repeats)
    if ranks is not None:
        load = f"{load0} before, {load_average()} after"
        write_results(a.name, {"n_side": a.n_side, "particles": N, "repeats": a.repeats, "load": load, "ranks": ranks},
                      markdown(N, ranks, a.repeats, a.name, load))


if __name__ == "__main__":
    main()
