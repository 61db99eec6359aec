"""One run on 1 and 2 MPI ranks: strong and weak scaling, halo exchange cost and volume.

    python benchmarks/mpi_scaling.py                      # strong 1e5, weak 5e4/rank, halo sizes; 2 repeats
    python benchmarks/mpi_scaling.py --steps 10 --repeats 1 --quick   # a smaller check (2.5e4 particles)

Case: scenarios/taylor_green_2d.yaml (periodic square, tait + continuity_density + pressure_gradient +
morris_viscosity, quintic spline, h = dx, leapfrog, adaptive dt) at n_per_side = 316 (99 856
particles) for strong scaling, 224 (50 176) on 1 rank against 316 on 2 ranks for weak scaling;
NUMBA_NUM_THREADS=1 in every rank.  Each run is ``sphframe run`` (under ``mpiexec -n 2`` for 2 ranks)
for ``--steps`` steps with a frame only at the start and the end; the time is the file's
``run_loop_time_s`` (the time loop of the slowest rank: start-up, the build and the first evaluation
excluded), the halo numbers its ``mpi_*`` attributes.  Runs are interleaved (1 rank, 2 ranks, ...) and
repeated; the minimum is reported with the spread and the 1-minute load average.

Halo volume against subdomain size: 2 ranks at n_per_side = 100, 224, 316: ghosts per rank, owned
per rank, bytes and messages per step (the numbers docs/scaling.md projects from).
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import PYTHON, ROOT, env_with, fmt_spread, load_average, log, md_table, summary, timed, write_results  # noqa: E402

TG = ROOT / "scenarios" / "taylor_green_2d.yaml"


def mpiexec():
    here = Path(PYTHON).parent / "mpiexec"
    return str(here) if here.exists() else shutil.which("mpiexec")


def one(n_side, ranks, steps, tmp):
    """One run; its loop time, CPU time of all its processes and the file's mpi_* attributes."""
    import netCDF4

    h = 1.0 / n_side
    out = Path(tmp) / f"tg_{n_side}_{ranks}.nc"
    cmd = [PYTHON, "-m", "sphframe", "run", str(TG), "-o", str(out), "--overwrite", "-q", "--max-steps", str(steps),
           "--set", f"particles.0.initial_condition.n_per_side={n_side}", "--set", f"kernel.h={h!r}",
           "--set", "output.every=null", "--set", f"output.every_steps={10 ** 9}"]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks), *cmd]
    load = load_average()
    wall, cpu = timed(cmd, env=env_with(NUMBA_NUM_THREADS=1), timeout=3600, cpu=True)
    with netCDF4.Dataset(out) as ds:
        a = {k: ds.getncattr(k) for k in ds.ncattrs() if k.startswith(("run_", "mpi_", "n_particles"))}
    out.unlink()
    a = {k: (v.item() if hasattr(v, "item") else v) for k, v in a.items()}
    return {"n_side": n_side, "ranks": ranks, "steps": steps, "process_wall_s": wall, "process_cpu_s": cpu,
            "load": load, **a}


#: the network model of the projection (stated in docs/scaling.md): latency (s) and bandwidth (B/s)
#: between nodes (a 100 Gb/s InfiniBand-class fabric) and inside a node (shared memory)
NET = {"inter": (1.5e-6, 12.5e9), "intra": (0.4e-6, 8e9)}
#: one core's cost of a particle-step, unloaded (docs/performance.md: 2D 0.50-0.575 us, 3D 2.6-2.8 us)
T_P = {2: 0.55e-6, 3: 2.7e-6}


def project(res, dim=3, ranks=64 * 64, per_node=64):
    """Per-step time on ``ranks`` ranks from the measured bytes per ghost and messages per exchange,
    for slabs (the implemented decomposition) and, for comparison, cubes (recursive bisection)."""
    two = [x for x in res["runs"] if x["ranks"] == 2]
    x = max(two, key=lambda x: x["n_particles"])
    exchanges = x["mpi_halo_exchanges"] / x["steps"]  # halo exchanges per step (one per pair loop here)
    bytes_per_ghost = x["mpi_halo_bytes"] / x["steps"] / exchanges / (2 * x["mpi_max_ghosts"])
    # 3D: x and v have 3 components where 2D has 2 (the scalars stay): 8 doubles for the 2D 6
    doubles = bytes_per_ghost / 8
    b3 = 8 * (doubles + 2) if dim == 3 else bytes_per_ghost
    mig = max(x["mpi_migrations"] / x["steps"], 0.1)  # migrations per step (at least one per 10 steps)
    W = 3.0 * 1.25  # halo width in particle spacings: support 3h (h = dx) x (1 + 0.25 skin)
    rows = []
    cases = [(1e7, P, ("slabs",)) for P in (8, 16, 32, 64)] + [(1e7, ranks, None), (5e4 * ranks, ranks, None)]
    for N, ranks, only in cases:
        side = N ** (1 / 3)
        own = N / ranks
        # slabs: 2 W side^2 ghosts, messages to every rank within W on each side
        thick = side / ranks
        slab_ghosts = min(2 * W * side ** 2, N - own)
        slab_msgs = 2 * math.ceil(W / thick) if thick > 0 else ranks
        a = own ** (1 / 3)
        cube_ghosts = ((a + 2 * W) ** 3 - a ** 3)
        cube_msgs = 26
        for name, g, m, ok in (("slabs", slab_ghosts, slab_msgs, thick >= 1.0), ("cubes (RCB)", cube_ghosts, cube_msgs, True)):
            if only and name not in only:
                continue
            lat, bw = NET["inter"] if ranks > per_node else NET["intra"]
            t_halo = exchanges * (m * lat + g * b3 / bw)
            t_comp = (own + g) * T_P[dim]  # the loops also run over the ghosts
            t_red = 2 * math.log2(ranks) * lat + ranks * 8 / bw  # dt allreduce, guard allgather
            t_red += mig * ranks * lat  # the migration's alltoall: one message slot per rank
            t_ideal = own * T_P[dim]
            eff = t_ideal / (t_comp + t_halo + t_red)
            rows.append([f"{N:.3g}", ranks, name, f"{own:.3g}", f"{g:.3g}", f"{g / own:.2f}", m,
                         f"{1e3 * t_comp:.3g}", f"{1e3 * t_halo:.3g}", f"{1e3 * t_red:.3g}",
                         f"{100 * eff:.0f} %" + ("" if ok else " (slab thinner than one particle layer: impossible)")])
    head = ["N", "ranks", "decomposition", "owned/rank", "ghosts/rank", "ghosts/owned", "messages/exchange",
            "compute ms/step", "halo ms/step", "reductions + migration ms/step", "parallel efficiency"]
    return (f"Measured: {bytes_per_ghost:.0f} B per ghost per exchange (2D Taylor-Green; {b3:.0f} B in 3D), "
            f"{exchanges:g} exchange(s) per step, {mig:.2f} migrations per step (alltoall).\n\n" + md_table(head, rows))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="158/112 per side instead of 316/224")
    ap.add_argument("--name", default="mpi_scaling")
    ap.add_argument("--project", action="store_true", help="only print the 64 x 64 projection from "
                    "benchmarks/results/NAME.json")
    args = ap.parse_args(argv)
    if args.project:
        import json

        from _common import RESULTS

        with open(RESULTS / f"{args.name}.json") as fh:
            print(project(json.load(fh)))
        return
    big, half = (158, 112) if args.quick else (316, 224)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        # warm the compile cache (not timed)
        one(20, 1, 2, tmp)
        for r in range(args.repeats):
            for n, k in ((big, 1), (big, 2), (half, 1)):
                log(f"repeat {r}: n_per_side {n} on {k} rank(s)")
                runs.append(one(n, k, args.steps, tmp))
        for n in (100, half):
            runs.append(one(n, 2, args.steps, tmp))
    data = {"runs": runs, "steps": args.steps, "case": "taylor_green_2d", "cores": os.cpu_count()}

    def loop(n, k):
        return summary([x["run_loop_time_s"] for x in runs if x["n_side"] == n and x["ranks"] == k])

    s1, s2, w1 = loop(big, 1), loop(big, 2), loop(half, 1)
    N = {x["n_side"]: x["n_particles"] for x in runs}
    strong = s1["min"] / s2["min"]
    weak = w1["min"] / s2["min"]
    data.update(strong_speedup=strong, weak_efficiency=weak)
    md = [f"# MPI scaling, Taylor-Green 2D, {args.steps} steps (machine shared with six other engineers: "
          f"load average {', '.join(sorted({x['load'].split(',')[0] for x in runs}))} during the runs)\n",
          md_table(["case", "particles", "ranks", "loop time (s), min", "spread"],
                   [["strong, 1 rank", N[big], 1, f"{s1['min']:.2f}", fmt_spread(s1)],
                    ["strong, 2 ranks", N[big], 2, f"{s2['min']:.2f}", fmt_spread(s2)],
                    ["weak, 1 rank", N[half], 1, f"{w1['min']:.2f}", fmt_spread(w1)]]),
          f"\nStrong speed-up 1 -> 2 ranks: **{strong:.2f}x** (goal 1.7x); weak efficiency "
          f"({N[half]} on 1 rank against {N[big]} on 2): **{100 * weak:.0f} %** (goal 85 %).\n",
          "\n## Halo volume and cost per step (2 ranks)\n"]
    rows = []
    for n in sorted({x["n_side"] for x in runs if x["ranks"] == 2}):
        x = min((x for x in runs if x["n_side"] == n and x["ranks"] == 2), key=lambda x: x["run_loop_time_s"])
        st = x["steps"]
        rows.append([x["n_particles"], x["mpi_max_owned"], x["mpi_max_ghosts"],
                     f"{x['mpi_max_ghosts'] / x['mpi_max_owned']:.3f}",
                     f"{x['mpi_halo_bytes'] / st / 1e6:.3f}", f"{x['mpi_halo_messages'] / st:.1f}",
                     f"{1e3 * x['mpi_halo_time_s'] / st:.2f}", f"{1e3 * x['run_loop_time_s'] / st:.1f}",
                     x["mpi_migrations"]])
    md.append(md_table(["particles", "owned/rank", "ghosts/rank", "ghosts/owned", "halo MB/step (all ranks)",
                        "messages/step", "halo ms/step", "step ms", "migrations"], rows))
    md.append(f"\nCommand: `python benchmarks/mpi_scaling.py --steps {args.steps} --repeats {args.repeats}"
              f"{' --quick' if args.quick else ''}`; NUMBA_NUM_THREADS=1 per rank, MPICH from the mpich wheel.\n")
    md.append("\n## Projection to 64 nodes x 64 cores (3D, model of docs/scaling.md)\n\n" + project(data))
    write_results(args.name, data, "\n".join(md))


if __name__ == "__main__":
    main()
