"""One run on 1 and 2 MPI ranks: strong and weak scaling, halo exchange cost and volume.

    python benchmarks/mpi_scaling.py                      # strong 1e5, weak 5e4/rank, halo sizes; 2 repeats
    python benchmarks/mpi_scaling.py --steps 10 --repeats 1 --small   # a smaller check (2.5e4 particles)
    python benchmarks/mpi_scaling.py --quick              # the quiet-machine check, at most ~5 minutes (below)

``--quick`` is the one command for a quiet machine: the goal's sizes (99 856 particles strong, 50 176 per
rank weak), 120 steps (30 until session 6: too short for the two runs of the contention pair to
overlap, docs/scaling.md), interleaved repeats (3, fewer if ``--budget`` seconds would be passed), in each
repeat: 1 rank, 2 ranks, 2 ranks with MPICH's progress throttle (``MPIR_CVAR_CH4_PROGRESS_THROTTLE=1``: a
waiting rank sleeps 1 us every 4096 empty polls instead of spinning, to see whether the busy-polling
costs the other rank anything), the weak case on 1 rank and the contention pair; then one repeat of the
work accounting of benchmarks/mpi_profile.py (CPU per phase, serial against 2 ranks, which is only clean
on a quiet machine).  It writes benchmarks/results/mpi_scaling_quick.{json,md} and
benchmarks/results/mpi_work_quick.{json,md}.

Case: scenarios/taylor_green_2d.yaml (periodic square, tait + continuity_density + pressure_gradient +
morris_viscosity, quintic spline, h = dx, leapfrog, adaptive dt) at n_per_side = 316 (99 856
particles) for strong scaling, 224 (50 176) on 1 rank against 316 on 2 ranks for weak scaling;
NUMBA_NUM_THREADS=1 in every rank.  Each run is ``sphframe run`` (under ``mpiexec -n 2`` for 2 ranks)
for ``--steps`` steps with a frame only at the start and the end; the time is the file's
``run_loop_time_s`` (the time loop of the slowest rank: start-up, the build and the first evaluation
excluded), the halo numbers its ``mpi_*`` attributes.  Runs are interleaved (1 rank, 2 ranks, ...) and
repeated; the minimum is reported with the spread and the 1-minute load average.

Contention of the machine, in the same call: each repeat also starts two independent serial runs of
the weak case (n_per_side = 224) together; their loop times against the same run alone give the
slow-down two processes inflict on each other here, and so the best 2 ranks can do (2 / slow-down).

    python benchmarks/mpi_scaling.py --baseline /tmp/main_extract    # also the 2-rank case on that checkout

``--baseline TREE`` runs the strong 2-rank case with TREE's code too (``PYTHONPATH=TREE``, its own compile
cache), interleaved, for a before/after comparison on the same load.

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


def _cmd(n_side, ranks, steps, out):
    h = 1.0 / n_side
    cmd = [PYTHON, "-m", "sphframe", "run", str(TG), "-o", str(out), "--overwrite", "-q", "--max-steps", str(steps),
           "--set", f"particles.0.initial_condition.n_per_side={n_side}", "--set", f"kernel.h={h!r}",
           "--set", "output.every=null", "--set", f"output.every_steps={10 ** 9}"]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks), *cmd]
    return cmd


#: MPICH's progress throttle: a waiting rank sleeps 1 us every 4096 polls that made no progress
THROTTLE = {"MPIR_CVAR_CH4_PROGRESS_THROTTLE": 1}


def _env(tree=None, **extra):
    """One thread per rank; with ``tree``, that checkout's code (``PYTHONPATH``) and its own compile cache."""
    if tree is None:
        return env_with(NUMBA_NUM_THREADS=1, **extra)
    return env_with(NUMBA_NUM_THREADS=1, PYTHONPATH=str(tree), SPHFRAME_CACHE_DIR=str(Path(tree) / ".sphframe_cache"),
                    **extra)


def _attrs(out):
    import netCDF4

    with netCDF4.Dataset(out) as ds:
        a = {k: ds.getncattr(k) for k in ds.ncattrs() if k.startswith(("run_", "mpi_", "n_particles"))}
    out.unlink()
    return {k: (v.item() if hasattr(v, "item") else v) for k, v in a.items()}


def one(n_side, ranks, steps, tmp, tree=None, throttle=False):
    """One run; its loop time, CPU time of all its processes and the file's mpi_* attributes."""
    out = Path(tmp) / f"tg_{n_side}_{ranks}.nc"
    load = load_average()
    # with ``tree``, run from inside it: ``python -m`` puts the working directory first on sys.path, ahead of
    # PYTHONPATH, so from this checkout its own sphframe would be imported instead of the tree's
    wall, cpu = timed(_cmd(n_side, ranks, steps, out), env=_env(tree, **(THROTTLE if throttle else {})),
                      timeout=3600, cpu=True, cwd=tree)
    return {"n_side": n_side, "ranks": ranks, "steps": steps, "process_wall_s": wall, "process_cpu_s": cpu,
            "load": load, "code": "baseline" if tree else "this tree", "throttle": throttle, **_attrs(out)}


def pair(n_side, steps, tmp):
    """Two independent serial runs of the same case started together (the contention of the machine):
    each one's loop time."""
    import subprocess

    outs = [Path(tmp) / f"pair_{n_side}_{k}.nc" for k in (0, 1)]
    load = load_average()
    procs = [subprocess.Popen(_cmd(n_side, 1, steps, o), env=_env(), stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for o in outs]
    for p in procs:
        _, err = p.communicate(timeout=3600)
        if p.returncode:
            raise RuntimeError(f"a contention run failed ({p.returncode}): {err[-2000:]}")
    return {"n_side": n_side, "steps": steps, "load": load, "pair": [_attrs(o)["run_loop_time_s"] for o in outs]}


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
    # halo width in particle spacings, as measured (the unit square: dx = 1 / n_side): support 3h (h = dx)
    # x (1 + halo skin), 3.75 with the skin 0.25 of the classic list rule, 5.475 with the relative test's 0.825
    W = x["mpi_halo_width"] * x["n_side"]
    rows = []
    cases = ([(1e7, P, ("slabs",)) for P in (8, 16, 32, 64)] + [(1e7, P, ("cubes (RCB)",)) for P in (64, 256, 512, 1024)]
             + [(1e7, ranks, None), (5e4 * ranks, ranks, None)])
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
    # where the halo equals the owned set (ghosts / owned = 1) at N = 1e7: slabs 2 W N^(2/3) = N / P;
    # cubes (a + 2W)^3 - a^3 = a^3 with a = (N / P)^(1/3), i.e. a = 2W / (2^(1/3) - 1)
    side = 1e7 ** (1 / 3)
    p_slab = side / (2 * W)
    p_cube = 1e7 / (2 * W / (2 ** (1 / 3) - 1)) ** 3
    limits = (f"At N = 1e7 the halo equals the owned set (ghosts / owned = 1, where the loops over the ghosts "
              f"double the work) at P = {p_slab:.0f} ranks for slabs and P = {p_cube:.0f} ranks for RCB cubes "
              f"(a cube of {2 * W / (2 ** (1 / 3) - 1):.1f} spacings, {1e7 / p_cube:.3g} particles per rank).\n\n")
    return (limits + f"Measured: halo width W = {W:.3g} particle spacings, "
            f"{bytes_per_ghost:.0f} B per ghost per exchange (2D Taylor-Green; {b3:.0f} B in 3D), "
            f"{exchanges:g} exchange(s) per step, {mig:.2f} migrations per step (alltoall).\n\n" + md_table(head, rows))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--small", action="store_true", help="158/112 per side instead of 316/224")
    ap.add_argument("--quick", action="store_true", help="the quiet-machine check of at most ~5 minutes: "
                    "120 steps, 3 repeats within --budget, the throttled 2-rank case, then the work accounting")
    ap.add_argument("--throttle", action="store_true", help="also the 2-rank case with MPICH's progress throttle")
    ap.add_argument("--work", action="store_true", help="then one repeat of benchmarks/mpi_profile.py work")
    ap.add_argument("--budget", type=float, default=None, help="seconds: start no repeat past this (at least 2 run)")
    ap.add_argument("--name", default=None)
    ap.add_argument("--baseline", default=None, help="another checkout (e.g. an extract of main): its code runs "
                    "the strong 2-rank case too, interleaved with this tree's, for a before/after comparison")
    ap.add_argument("--project", action="store_true", help="only print the 64 x 64 projection from "
                    "benchmarks/results/NAME.json")
    args = ap.parse_args(argv)
    if args.quick:
        args.throttle = args.work = True
        if "--steps" not in (argv or sys.argv):
            args.steps = 120
        if "--repeats" not in (argv or sys.argv):
            args.repeats = 3
        if args.budget is None:
            args.budget = 210.0
    args.name = args.name or ("mpi_scaling_quick" if args.quick else "mpi_scaling")
    if args.project:
        import json

        from _common import RESULTS

        with open(RESULTS / f"{args.name}.json") as fh:
            print(project(json.load(fh)))
        return
    import time as _t

    big, half = (158, 112) if args.small else (316, 224)
    runs, throttled = [], []
    t_start = _t.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        # warm the compile cache (not timed)
        one(20, 1, 2, tmp)
        one(20, 2, 2, tmp)
        if args.baseline:
            one(20, 2, 2, tmp, tree=args.baseline)
        pairs, base = [], []
        for r in range(args.repeats):
            t_rep = _t.perf_counter()
            for n, k in ((big, 1), (big, 2), (half, 1)):
                log(f"repeat {r}: n_per_side {n} on {k} rank(s)")
                runs.append(one(n, k, args.steps, tmp))
            if args.throttle:
                log(f"repeat {r}: n_per_side {big} on 2 ranks, MPICH progress throttle")
                throttled.append(one(big, 2, args.steps, tmp, throttle=True))
            if args.baseline:
                log(f"repeat {r}: n_per_side {big} on 2 ranks, baseline {args.baseline}")
                base.append(one(big, 2, args.steps, tmp, tree=args.baseline))
            log(f"repeat {r}: two independent serial runs of n_per_side {half} together")
            pairs.append(pair(half, args.steps, tmp))
            spent, last = _t.perf_counter() - t_start, _t.perf_counter() - t_rep
            if args.budget and r >= 1 and spent + last > args.budget and r + 1 < args.repeats:
                log(f"stopping after {r + 1} repeats: {spent:.0f} s spent, a repeat takes {last:.0f} s, budget "
                    f"{args.budget:.0f} s")
                break
        for n in (100, half):
            runs.append(one(n, 2, args.steps, tmp))
    data = {"runs": runs, "steps": args.steps, "case": "taylor_green_2d", "cores": os.cpu_count(),
            "contention_pairs": pairs, "baseline_runs": base, "baseline": args.baseline,
            "throttled_runs": throttled, "repeats_done": len(pairs), "scaling_wall_s": _t.perf_counter() - t_start}

    def loop(n, k):
        return summary([x["run_loop_time_s"] for x in runs if x["n_side"] == n and x["ranks"] == k])

    s1, w1 = loop(big, 1), loop(half, 1)
    s2 = summary([x["run_loop_time_s"] for x in runs if x["n_side"] == big and x["ranks"] == 2][:len(pairs)])
    N = {x["n_side"]: x["n_particles"] for x in runs}
    strong = s1["min"] / s2["min"]
    weak = w1["min"] / s2["min"]
    data.update(strong_speedup=strong, weak_efficiency=weak)
    md = [f"# MPI scaling, Taylor-Green 2D, {args.steps} steps (1-minute "
          f"load average {', '.join(sorted({x['load'].split(',')[0] for x in runs}))} during the runs)\n",
          md_table(["case", "particles", "ranks", "loop time (s), min", "spread"],
                   [["strong, 1 rank", N[big], 1, f"{s1['min']:.2f}", fmt_spread(s1)],
                    ["strong, 2 ranks", N[big], 2, f"{s2['min']:.2f}", fmt_spread(s2)],
                    ["weak, 1 rank", N[half], 1, f"{w1['min']:.2f}", fmt_spread(w1)]]),
          f"\nStrong speed-up 1 -> 2 ranks: **{strong:.2f}x** (goal 1.7x); weak efficiency "
          f"({N[half]} on 1 rank against {N[big]} on 2): **{100 * weak:.0f} %** (goal 85 %).\n",
          ]
    together = [t for p in pairs for t in p["pair"]]
    slow = summary(together)["min"] / w1["min"]
    data.update(contention_factor=slow, contention_ceiling=2.0 / slow)
    md.append(f"\nContention of the machine: two independent serial runs of {N[half]} particles started together "
              f"took {', '.join(f'{t:.2f}' for t in together)} s of loop time each, against {w1['min']:.2f} s "
              f"(min) for the same run alone above: a slow-down of **{slow:.2f}x**, so two ranks can at best be "
              f"**{2.0 / slow:.2f}x** faster than one here; measured strong speed-up / that ceiling = "
              f"{strong / (2.0 / slow):.0%}, weak efficiency x the slow-down = {weak * slow:.0%}.\n")
    per_rep = [(a["run_loop_time_s"], b["run_loop_time_s"], c["run_loop_time_s"]) for a, b, c in zip(
        [x for x in runs if x["n_side"] == big and x["ranks"] == 1],
        [x for x in runs if x["n_side"] == big and x["ranks"] == 2], [x for x in runs if x["n_side"] == half and x["ranks"] == 1])]
    data.update(per_repeat=[{"strong": a / b, "weak": c / b} for a, b, c in per_rep])
    md.append("Per repeat (each pair of runs measured minutes apart at most): strong "
              + ", ".join(f"{a / b:.2f}x" for a, b, _ in per_rep) + "; weak "
              + ", ".join(f"{100 * c / b:.0f} %" for _, b, c in per_rep) + ".\n")
    if throttled:
        s3 = summary([x["run_loop_time_s"] for x in throttled])
        data.update(throttled_strong_speedup=s1["min"] / s3["min"])
        md.append(f"\nMPICH progress throttle (MPIR_CVAR_CH4_PROGRESS_THROTTLE=1: a waiting rank sleeps instead of "
                  f"spinning), the same 2-rank strong case interleaved: loop time {s3['min']:.2f} s min (spread "
                  f"{fmt_spread(s3)}, all {', '.join(f'{v:.2f}' for v in s3['all'])}): speed-up "
                  f"**{s1['min'] / s3['min']:.2f}x** against {strong:.2f}x spinning (2-rank loop times "
                  f"{', '.join(f'{v:.2f}' for v in s2['all'])}).\n")
    if base:
        b2 = summary([x["run_loop_time_s"] for x in base])
        data.update(baseline_strong_speedup=s1["min"] / b2["min"])
        md.append(f"\nBaseline code ({args.baseline}), the same 2-rank strong case interleaved: loop time "
                  f"{b2['min']:.2f} s min (spread {fmt_spread(b2)}): speed-up {s1['min'] / b2['min']:.2f}x against "
                  f"{strong:.2f}x with this tree.\n")
    md.append("\n## Halo volume and cost per step (2 ranks)\n")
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
    cmd = "python benchmarks/mpi_scaling.py " + (" ".join(argv) if argv is not None else " ".join(sys.argv[1:]))
    md.append(f"\nCommand: `{cmd.strip()}` ({args.steps} steps, {len(pairs)} repeats, "
              f"{data['scaling_wall_s']:.0f} s); NUMBA_NUM_THREADS=1 per rank, MPICH from the mpich wheel.\n")
    md.append("\n## Projection to 64 nodes x 64 cores (3D, model of docs/scaling.md)\n\n" + project(data))
    write_results(args.name, data, "\n".join(md))
    if args.work:  # the work accounting: CPU per phase, serial against 2 ranks (clean only on a quiet machine)
        import subprocess

        wname = args.name.replace("mpi_scaling", "mpi_work") if "mpi_scaling" in args.name else f"{args.name}_work"
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([PYTHON, str(Path(__file__).resolve().parent / "mpi_profile.py"), "work", tmp, "--n-side",
                            str(big), "--steps", str(args.steps), "--repeats", "1", "--half", str(half),
                            "--name", wname],
                           env=_env(), check=True)


if __name__ == "__main__":
    main()
