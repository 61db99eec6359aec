"""The cost of gathering one output frame to rank 0: pickled dicts (the gather before this change) against
numpy buffers (``Gatherv``, ``sphframe.parallel.exchange.Exchange.gather`` now), interleaved.

    mpiexec -n 2 python benchmarks/mpi_gather.py [--n-side 316] [--repeats 30] [--name mpi_gather]

Case: scenarios/taylor_green_2d.yaml at n_per_side x n_per_side particles (h = 1 / n_per_side), built on
every rank, evaluated once, distributed (:meth:`Exchange.distribute`); then ``--repeats`` times, in turn,
each variant gathers the scenario's output fields (``sim.output_fields``) of the owned rows to rank 0,
the ranks synchronised (``Barrier``) before each gather.  Times: wall (``perf_counter``) of rank 0 from
the barrier to the full arrays, and the CPU time (``process_time``) of both ranks; the minimum and the
median over the repeats.  Rank 0 checks that both variants give the same arrays, bit for bit.  Writes
benchmarks/results/NAME.{json,md} (rank 0).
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


def pickled_gather(ex, sim, names):
    """The gather of output frames before numpy buffers: one pickled (ids, dict of rows) per rank."""
    import numpy as np

    f = sim.fields
    got = ex.comm.gather((ex.gid[ex.own], {k: f[k][ex.own] for k in names}), root=0)
    if ex.rank != 0:
        return None
    full = {}
    for k in names:
        a = f[k]
        full[k] = np.empty((ex.N,) + a.shape[1:], a.dtype) if (a.ndim and k in ex.per_particle) else a
    for gid, part in got:
        for k in names:
            if k in ex.per_particle:
                full[k][gid] = part[k]
    return full


def build(n_side):
    from mpi4py import MPI

    from sphframe.parallel.exchange import Exchange
    from sphframe.scenario.build import build_simulation
    from sphframe.scenario.load import load_scenario

    sets = [f"particles.0.initial_condition.n_per_side={n_side}", f"kernel.h={1.0 / n_side!r}"]
    scenario, resolved = load_scenario(str(TG), sets)
    sim = build_simulation(scenario, resolved, source=str(TG))
    sim.initialise()
    ex = Exchange(MPI.COMM_WORLD, sim)
    ex.distribute(sim)
    return sim, ex


def measure(n_side, repeats):
    import numpy as np
    from mpi4py import MPI

    sim, ex = build(n_side)
    comm = MPI.COMM_WORLD
    names = list(sim.output_fields)
    variants = {"pickled dicts (before)": lambda: pickled_gather(ex, sim, names),
                "numpy buffers, Gatherv (after)": lambda: ex.gather(sim, names)}
    times = {k: {"wall": [], "cpu": []} for k in variants}
    last = {}
    for _ in range(repeats):
        for k, fn in variants.items():
            comm.Barrier()
            w0, c0 = time.perf_counter(), time.process_time()
            last[k] = fn()
            w, c = time.perf_counter() - w0, time.process_time() - c0
            cpu = comm.gather(c, root=0)
            times[k]["wall"].append(w)
            if cpu is not None:
                times[k]["cpu"].append(cpu)
    if comm.rank != 0:
        return None
    a, b = (last[k] for k in variants)
    same = all(np.array_equal(a[k], b[k]) for k in names)
    nbytes = sum(int(np.asarray(b[k]).nbytes) for k in names if k in ex.per_particle)
    return {"n_side": n_side, "particles": ex.N, "ranks": comm.size, "fields": names, "frame_bytes": nbytes,
            "repeats": repeats, "identical": same, "times": times}


def markdown(res, name, load):
    import numpy as np

    rows = []
    for k, t in res["times"].items():
        w = np.asarray(t["wall"]) * 1e3
        cpu = np.asarray(t["cpu"]) * 1e3  # (repeats, ranks)
        rows.append([k, f"{w.min():.2f}", f"{np.median(w):.2f}", " / ".join(f"{c:.2f}" for c in cpu.min(axis=0)),
                     " / ".join(f"{c:.2f}" for c in np.median(cpu, axis=0))])
    return (f"# Gather of one output frame to rank 0 ({name})\n\n"
            f"TG 2D, {res['particles']} particles on {res['ranks']} ranks, fields {', '.join(res['fields'])} "
            f"({res['frame_bytes'] / 1e6:.2f} MB per frame), {res['repeats']} interleaved repeats; results "
            f"identical bit for bit: {res['identical']}; 1-minute load {load}.\n\n"
            + md_table(["variant", "wall ms rank 0, min", "wall ms, median", "CPU ms per rank, min",
                        "CPU ms per rank, median"], rows))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n-side", type=int, default=316)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--name", default="mpi_gather")
    a = ap.parse_args(argv)
    load0 = load_average()
    res = measure(a.n_side, a.repeats)
    if res is not None:
        load = f"{load0} before, {load_average()} after"
        res["load"] = load
        write_results(a.name, res, markdown(res, a.name, load))


if __name__ == "__main__":
    main()
