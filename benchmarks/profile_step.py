"""Where a step's time goes: cProfile of a warm run of the 2D Taylor-Green scene.

    python benchmarks/profile_step.py [--drop] [NX ...]   # default 32 316: 1 024 and 99 856 particles
    SPHFRAME_SYMMETRIC=0 python benchmarks/profile_step.py ...   # every loop in its gather form
    python benchmarks/profile_step.py --time-only [--drop] [NX ...]   # no profiler: CPU ms per step
    python benchmarks/profile_step.py --steps 400 316    # S steps for every size (default: 4e6 / N, 22-400)

``--time-only`` times 3 chunks of S steps without the profiler and prints the smallest CPU time per
step (for A/B comparisons of two checkouts: run it with ``PYTHONPATH=<other checkout>``, interleaved);
``--drop`` times (or profiles) scenarios/drop_formation.yaml (1 936 particles, from its start) instead
of, or before, Taylor-Green.  The profile also gives each fused loop's time (``loops_ms_per_step``,
named by its operations: the equation of state is a particle operation inside a loop).

Builds scenarios/taylor_green_2d.yaml with n_per_side = NX and h = 1/NX (one thread), runs 5
warm-up steps, then profiles S steps and prints, per step, the time in the fused loops, the
neighbour-list builds, and everything else (integrator array updates, time step, blow-up guard,
backups, boundaries), grouped by function.  CPU time (``time.process_time``) is used.
"""
from __future__ import annotations

import cProfile
import json
import os
import pstats
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _sphframe_worker import support_counts  # noqa: E402  (the count of the PySPH comparison)


def profile(nx: int | None, steps: int | None = None) -> dict:
    from sphframe.scenario.build import build_from_file

    if nx is None:
        sim = build_from_file(ROOT / "scenarios" / "drop_formation.yaml", ["run.threads=1"])
        steps = steps or 100
    else:
        sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml",
                              [f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={1.0 / nx!r}",
                               "run.threads=1"])
        steps = steps or max(22, min(400, 4_000_000 // (nx * nx)))
    sim.run(max_steps=5)
    loop_names = {lp.function.__name__: f"{lp.function.__name__} ({', '.join(lp.op_names)})" for lp in sim.loops}
    pr = cProfile.Profile(time.process_time)
    b0 = sim.list_builds
    pr.enable()
    t0 = time.process_time()
    sim.run(max_steps=steps)
    total = time.process_time() - t0
    pr.disable()
    st = pstats.Stats(pr)
    groups = {"fused loops": 0.0, "neighbour list builds": 0.0, "other": 0.0}
    per_loop = {}
    detail = {}
    for (fn, line, name), (cc, nc, tt, ct, callers) in st.stats.items():
        if "sphframe_loops_" in fn:
            g = "fused loops"
            if name in loop_names:  # the entry point's cumulative time: its compiled loop's
                per_loop[loop_names[name]] = per_loop.get(loop_names[name], 0.0) + ct
        elif "cell_list" in fn:
            g = "neighbour list builds"
        else:
            g = "other"
        groups[g] += tt
        if g == "other" and tt > 0:
            detail[f"{Path(fn).name}:{name}"] = detail.get(f"{Path(fn).name}:{name}", 0.0) + tt
    top = sorted(detail.items(), key=lambda kv: -kv[1])[:12]
    from sphframe.compile import runtime

    support = support_counts(sim)[0]
    non_pair = (groups["neighbour list builds"] + groups["other"]) / total
    return {"scene": "drop_formation" if nx is None else f"taylor_green nx={nx}", "n": sim.n, "steps": steps,
            "symmetric": bool(runtime.SYMMETRIC), "list_builds": sim.list_builds - b0,
            "cpu_ms_per_step": 1e3 * total / steps, "non_pair_share": round(non_pair, 4),
            "pairs_in_support_per_particle": round(support, 3),
            "pairs_in_support_per_cpu_s": round(support * sim.n * steps / total),
            "groups_ms_per_step": {k: 1e3 * v / steps for k, v in groups.items()},
            "loops_ms_per_step": {k: round(1e3 * v / steps, 4) for k, v in per_loop.items()},
            "other_top_us_per_step": {k: round(1e6 * v / steps, 1) for k, v in top}}


def time_only(nx: int | None, steps: int) -> dict:
    """Smallest CPU time per step of 3 chunks of ``steps`` steps (no profiler), after 5 warm-up steps."""
    import sphframe
    from sphframe.scenario.build import build_from_file

    if nx is None:
        sim = build_from_file(ROOT / "scenarios" / "drop_formation.yaml", ["run.threads=1"])
    else:
        sim = build_from_file(ROOT / "scenarios" / "taylor_green_2d.yaml",
                              [f"particles.0.initial_condition.n_per_side={nx}", f"kernel.h={1.0 / nx!r}",
                               "run.threads=1"])
    sim.run(max_steps=5)
    chunks = []
    for _ in range(3):
        t0 = time.process_time()
        sim.run(max_steps=steps)
        chunks.append(1e3 * (time.process_time() - t0) / steps)
    return {"scene": "drop_formation" if nx is None else f"taylor_green nx={nx}", "n": sim.n,
            "code": str(Path(sphframe.__file__).resolve().parent.parent), "steps_per_chunk": steps,
            "cpu_ms_per_step_chunks": [round(c, 4) for c in chunks], "cpu_ms_per_step": round(min(chunks), 4)}


def main(argv=None):
    args = list(argv if argv is not None else sys.argv[1:])
    if "--time-only" in args:
        args.remove("--time-only")
        drop = "--drop" in args
        if drop:
            args.remove("--drop")
        for nx in ([None] if drop else [int(a) for a in args] or [44, 100]):
            steps = 100 if nx is None else max(22, min(400, 4_000_000 // (nx * nx)))
            print(json.dumps(time_only(nx, steps)), flush=True)
        return
    drop = "--drop" in args
    if drop:
        args.remove("--drop")
    steps = None
    if "--steps" in args:
        k = args.index("--steps")
        steps = int(args[k + 1])
        del args[k:k + 2]
    nxs = ([None] if drop else []) + ([int(a) for a in args] or ([] if drop else [32, 316]))
    for nx in nxs:
        print(json.dumps(profile(nx, steps), indent=1))


if __name__ == "__main__":
    main()
