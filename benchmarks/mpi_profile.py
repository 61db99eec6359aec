"""Where a step's time goes on each MPI rank: cProfile (CPU time) of the time loop, one file per rank.

    mpiexec -n 2 python benchmarks/mpi_profile.py run OUTDIR [--n-side 316] [--steps 20]   # profile
    python benchmarks/mpi_profile.py run OUTDIR ...                                        # serial, same case
    python benchmarks/mpi_profile.py report OUTDIR [OUTDIR ...]                            # the split
    mpiexec -n 2 python benchmarks/mpi_profile.py run OUTDIR --no-profile   # loop CPU/wall per rank only
    python benchmarks/mpi_profile.py work OUTDIR --n-side 316 --steps 30 --repeats 5 --half 224 \
        [--baseline TREE] --name mpi_work_final                # the work accounting (below)

``work``: the work of each phase of the step, serial against 2 ranks on the same problem, interleaved
``--repeats`` times (with ``--half N``: also the serial run of N per side, the weak-scaling reference,
and two of them at once, the contention in CPU time; with ``--baseline TREE``: the 2-rank case with
that checkout's code too).  Each run (``work-run``) patches the Simulation, its integrator, the
Exchange and the Exchange's MPI calls so that every phase books its CPU time (``time.process_time``)
and wall time *exclusively*, the phases adding up to the loop's; MPI calls are phases of their own,
named after the phase that makes them, kept apart from the work (MPICH busy-polls: their CPU time is
mostly waiting).  Counts: owned and ghost particles, the pairs in the lists of owned and of ghost rows,
list builds, migrations, evaluations, MPI calls and bytes.  The table: per phase the minimum over the
repeats for serial, each rank, their sum, the excess; the work efficiency (serial / sum of ranks) and
max-rank work / (serial / 2), the predicted speed-up serial / max-rank work.

The case is the one of benchmarks/mpi_scaling.py (scenarios/taylor_green_2d.yaml, n_per_side x
n_per_side particles, h = 1/n_per_side, frames only at the start and the end), run through
``sphframe.runner.run_scenario`` exactly as ``sphframe run`` does (on several ranks through
``sphframe.parallel.run``).  Only ``Simulation._run`` (the time loop: ``run_loop_time_s``) is
profiled, with ``time.process_time`` as the clock, so time this process spent descheduled by the
load of the machine is not counted.  Each rank writes ``OUTDIR/rank<R>.prof`` and
``OUTDIR/rank<R>.json`` (its CPU and wall time of the loop, steps, neighbour-list builds).

``report`` splits each profile into: the fused pair loops, neighbour-list builds, halo exchange
(pack/unpack in Python, and the MPI calls themselves: ``Waitall`` is where a rank waits for its
peer), migration, the collective reductions (time step, displacement check, guard), and the rest
(integrator array updates, Python overhead), in ms per step.
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parent.parent
TG = ROOT / "scenarios" / "taylor_green_2d.yaml"


def rank_of() -> int:
    for k in ("PMI_RANK", "OMPI_COMM_WORLD_RANK"):
        if os.environ.get(k):
            return int(os.environ[k])
    return 0


def run(outdir: Path, n_side: int, steps: int, extra=(), profile=True) -> None:
    from sphframe import runner
    from sphframe.simulation import Simulation

    outdir.mkdir(parents=True, exist_ok=True)
    r = rank_of()
    original = Simulation._run
    info = {}

    def profiled(self, *a, **k):
        pr = cProfile.Profile(time.process_time) if profile else None
        b0, w0, c0 = self.list_builds, time.perf_counter(), time.process_time()
        if pr is not None:
            pr.enable()
        try:
            return original(self, *a, **k)
        finally:
            c1, w1 = time.process_time(), time.perf_counter()
            n_local = self.n
            if pr is not None:
                pr.disable()
                pr.dump_stats(str(outdir / f"rank{r}.prof"))
            info.update(loop_cpu_s=c1 - c0, loop_wall_s=w1 - w0, steps=self.stats.steps,
                        list_builds=self.list_builds - b0, n_local=n_local)
            if timers is not None:  # the MPI calls of the loop only (start-up excluded)
                info["mpi_calls"] = {k: dict(v) for k, v in timers.items() if v["n"]}
                for v in timers.values():
                    v.update(n=0, wall_s=0.0, cpu_s=0.0)

    Simulation._run = profiled
    timers = _time_mpi_calls() if os.environ.get("PMI_SIZE", "1") != "1" else None
    out = outdir / "out.nc"
    over = [f"particles.0.initial_condition.n_per_side={n_side}", f"kernel.h={1.0 / n_side!r}",
            "output.every=null", f"output.every_steps={10 ** 9}", "run.threads=1", *extra]
    res = runner.run_scenario(str(TG), str(out), over, max_steps=steps, overwrite=True)
    ex = getattr(res.simulation, "parallel_stats", None)
    info.update(rank=r, n_side=n_side, load=os.getloadavg()[0])
    if ex is not None and r == 0:
        info["parallel_stats"] = ex
    (outdir / f"rank{r}.json").write_text(json.dumps(info, indent=1))


def _time_mpi_calls():
    """Time every MPI call of the Exchange (wall and CPU, per method): its ``comm`` and its ``MPI`` are
    wrapped in proxies whose methods time the real ones.  MPICH busy-polls, so the CPU time inside a
    call is mostly waiting for the other rank; what is left of the loop's CPU time is the rank's work."""
    from sphframe.parallel import exchange as exm

    timers = {}

    def timed(name, fn):
        t = timers.setdefault(name, {"n": 0, "wall_s": 0.0, "cpu_s": 0.0})

        def call(*a, **k):
            w, c = time.perf_counter(), time.process_time()
            try:
                return fn(*a, **k)
            finally:
                t["n"] += 1
                t["wall_s"] += time.perf_counter() - w
                t["cpu_s"] += time.process_time() - c
        return call

    class Comm:
        def __init__(self, comm):
            self._c = comm

        def __getattr__(self, name):
            a = getattr(self._c, name)
            return timed(name, a) if callable(a) and name[:1].isalpha() and name not in ("Get_rank", "Get_size") else a

    class Request:
        def __init__(self, R):
            self._R = R

        def __getattr__(self, name):
            return timed(f"Request.{name}", getattr(self._R, name))

    class MPIProxy:
        def __init__(self, MPI):
            self._M, self.Request = MPI, Request(MPI.Request)

        def __getattr__(self, name):
            return getattr(self._M, name)

    init = exm.Exchange.__init__

    def wrapped(self, comm, sim):
        init(self, comm, sim)
        self.comm, self.MPI = Comm(self.comm), MPIProxy(self.MPI)

    exm.Exchange.__init__ = wrapped
    return timers


#: (group, predicate on (file, function name)) for the self time of each profiled function; the first match wins
GROUPS = [
    ("fused pair loops", lambda f, n: "sphframe_loops_" in f or "/loops" in f and "compile" in f),
    ("neighbour-list build", lambda f, n: "cell_list" in f),
    ("MPI Waitall (halo wait)", lambda f, n: n == "Waitall"),
    ("MPI collectives (Allreduce, allgather, alltoall, gather, bcast)",
     lambda f, n: n in ("Allreduce", "allgather", "alltoall", "gather", "bcast", "allreduce", "Isend", "Irecv")),
    ("halo pack/unpack (exchange.py:_exchange)", lambda f, n: "parallel/exchange.py" in f and n == "_exchange"),
    ("other exchange.py Python", lambda f, n: "parallel/" in f),
]


def report(dirs) -> str:
    lines = []
    for d in dirs:
        d = Path(d)
        for p in sorted(d.glob("rank*.prof")):
            info = json.loads(p.with_suffix(".json").read_text())
            st = pstats.Stats(str(p))
            steps = max(info["steps"], 1)
            g = {name: 0.0 for name, _ in GROUPS}
            g["rest (integrator, numpy, Python)"] = 0.0
            cum = {}
            rest = {}
            for (fn, line, name), (cc, nc, tt, ct, callers) in st.stats.items():
                for gname, pred in GROUPS:
                    if pred(fn, name):
                        g[gname] += tt
                        break
                else:
                    g["rest (integrator, numpy, Python)"] += tt
                    key = f"{Path(fn).name}:{name}"
                    rest[key] = rest.get(key, 0.0) + tt
                if "parallel/exchange.py" in fn and name in ("_exchange", "migrate", "before_step", "time_step",
                                                             "check_finite", "gather"):
                    cum[name] = cum.get(name, 0.0) + ct
                if name in ("neighbours", "evaluate", "step", "_check_state", "time_step") and "sphframe" in fn:
                    cum[f"{Path(fn).name}:{name}"] = cum.get(f"{Path(fn).name}:{name}", 0.0) + ct
            total = sum(g.values())
            lines.append(f"## {d.name}/{p.stem}: {info.get('n_local')} local particles, {info['steps']} steps, "
                         f"{info['list_builds']} list builds, loop CPU {info['loop_cpu_s']:.3f} s, wall "
                         f"{info['loop_wall_s']:.3f} s (load {info.get('load', 0):.1f})\n")
            lines.append("| self time, group | ms / step | share |\n|---|---|---|")
            for k, v in g.items():
                lines.append(f"| {k} | {1e3 * v / steps:.2f} | {100 * v / total:.1f} % |")
            lines.append(f"| total (profiled CPU) | {1e3 * total / steps:.2f} | |\n")
            lines.append("cumulative ms / step: " + ", ".join(f"{k} {1e3 * v / steps:.2f}" for k, v in sorted(cum.items())))
            top = sorted(rest.items(), key=lambda kv: -kv[1])[:10]
            lines.append("\nlargest of the rest (ms / step): " + ", ".join(f"{k} {1e3 * v / steps:.2f}" for k, v in top)
                         + "\n")
    return "\n".join(lines)


# -- work accounting ----------------------------------------------------------------------------------
#
# Every phase of the time loop is timed with the CPU clock of the process (time.process_time) and the
# wall clock, *exclusively* (a phase's time excludes the phases it calls), so the phases partition the
# loop's CPU time exactly.  The MPI calls are phases of their own, named after the phase that makes them
# ("MPI Allreduce [step top]"): MPICH busy-polls while a rank waits, so their CPU time is waiting
# (spinning), not work, and is kept apart from the work.  Counts: particles owned and ghosts, pairs in
# the lists of owned and of ghost rows per pair-loop call, list builds, evaluations, MPI calls and bytes.


class Ledger:
    """Exclusive CPU / wall time per phase, through a stack of open phases."""

    def __init__(self):
        self.cpu, self.wall, self.calls, self.stack = {}, {}, {}, []
        self.on = False

    def enter(self, name):
        self.stack.append([name, time.process_time(), time.perf_counter(), 0.0, 0.0])

    def exit(self):
        name, c0, w0, cc, cw = self.stack.pop()
        c, w = time.process_time() - c0, time.perf_counter() - w0
        if self.on:
            self.cpu[name] = self.cpu.get(name, 0.0) + c - cc
            self.wall[name] = self.wall.get(name, 0.0) + w - cw
            self.calls[name] = self.calls.get(name, 0) + 1
        if self.stack:
            self.stack[-1][3] += c
            self.stack[-1][4] += w

    def parent(self):
        return self.stack[-1][0] if self.stack else "outside the loop"

    def wrap(self, name, fn):
        def call(*a, **k):
            self.enter(name if isinstance(name, str) else name(*a, **k))
            try:
                return fn(*a, **k)
            finally:
                self.exit()
        call.__wrapped__ = fn
        return call


def _payload_bytes(name, a):
    """Bytes a call moves from this rank: the buffer of a buffer call, the pickle of an object call."""
    import pickle

    if name in ("Allreduce", "Isend", "Irecv", "Send", "Recv", "Bcast", "Reduce", "Gatherv", "Allgatherv"):
        buf = a[1] if len(a) > 1 and name == "Allreduce" else a[0]
        return int(getattr(buf, "nbytes", 0))
    if name in ("allgather", "gather", "alltoall", "bcast", "allreduce", "reduce", "scatter"):
        return len(pickle.dumps(a[0] if a else None, protocol=pickle.HIGHEST_PROTOCOL))
    return 0


def _instrument(ledger, counts, r):
    """Patch the Simulation, its integrator, the Exchange and its MPI calls to book into ``ledger``."""
    from sphframe import simulation as simm
    from sphframe.simulation import Simulation

    S = Simulation
    for meth, phase in (("evaluate", "evaluate (Python between the loops)"), ("neighbours", "neighbour-list reuse check"),
                        ("after_drift", "boundaries after drift"), ("time_step", "time step"),
                        ("check_finite", "guard"), ("_check_state", "guard"),
                        ("_write_frame", "output frames (gather + write)"), ("_maybe_reorder", "reorder")):
        setattr(S, meth, ledger.wrap(phase, getattr(S, meth)))
    simm.build_neighbour_list = ledger.wrap("neighbour-list build", simm.build_neighbour_list)
    initialise0 = S.initialise

    def initialise(self):  # a serial run's first evaluation: outside the time loop, as run_loop_time_s
        on, ledger.on = ledger.on, False
        b0, e0 = self.list_builds, self.stats.evaluations
        try:
            return initialise0(self)
        finally:
            ledger.on = on
            if ledger.stack:  # inside the time loop's call (a serial run), not before it (the ranks)
                counts["initialise_builds"] = counts.get("initialise_builds", 0) + self.list_builds - b0
                counts["initialise_evaluations"] = (counts.get("initialise_evaluations", 0)
                                                    + self.stats.evaluations - e0)

    S.initialise = initialise
    original = S._run

    def run_(self, *a, **k):
        cls = type(self.integrator)
        if not hasattr(cls.step, "__wrapped__"):
            cls.step = ledger.wrap("integrator updates (all local rows)", cls.step)
        for k_, lp in enumerate(self.loops):
            if not hasattr(lp.function, "__wrapped__"):
                lp.function = _wrap_loop(ledger, counts, self, k_, lp)
        b0, e0 = self.list_builds, self.stats.evaluations
        ledger.on = True
        c0, w0 = time.process_time(), time.perf_counter()
        ledger.enter("time loop (per-step Python, state backup)")
        try:
            return original(self, *a, **k)
        finally:
            ledger.exit()
            counts.update(loop_cpu_s=time.process_time() - c0, loop_wall_s=time.perf_counter() - w0,
                          list_builds=self.list_builds - b0 - counts.get("initialise_builds", 0),
                          evaluations=self.stats.evaluations - e0 - counts.get("initialise_evaluations", 0),
                          steps=self.stats.steps, n_local=int(self.n))
            ex = self.exchange
            if ex is not None:
                counts.update(owned=int(len(ex.own)), ghosts=int(self.n - len(ex.own)), halo=dict(ex.stats))
            else:
                counts.update(owned=int(self.n), ghosts=0)
            ledger.on = False

    S._run = run_
    if os.environ.get("PMI_SIZE", "1") != "1":
        from sphframe.parallel import exchange as exm

        E = exm.Exchange
        for meth, phase in (("_exchange", "halo pack/unpack"), ("before_step", "step top (displacement, maxima)"),
                            ("migrate", "migration"), ("_install", "migration"), ("time_step", "time step"),
                            ("check_finite", "guard"), ("total_energy", "guard"), ("gather", "output frames (gather + write)"),
                            ("_step_values", "step top (displacement, maxima)")):
            if hasattr(E, meth):
                setattr(E, meth, ledger.wrap(phase, getattr(E, meth)))
        init = E.__init__
        mpi_bytes = counts.setdefault("mpi", {})

        def mpi_call(name, fn):
            def call(*a, **k):
                phase = f"MPI {name} [{ledger.parent()}]"
                if ledger.on:
                    ledger.enter("(instrumentation)")
                    nb = _payload_bytes(name, a)
                    ledger.exit()
                    m = mpi_bytes.setdefault(phase, {"calls": 0, "bytes": 0})
                    m["calls"] += 1
                    m["bytes"] += nb
                ledger.enter(phase)
                try:
                    return fn(*a, **k)
                finally:
                    ledger.exit()
            return call

        class Comm:
            def __init__(self, comm):
                self._c = comm

            def __getattr__(self, name):
                a = getattr(self._c, name)
                return mpi_call(name, a) if callable(a) and name[:1].isalpha() and name not in ("Get_rank", "Get_size") else a

        class Request:
            def __init__(self, R):
                self._R = R

            def __getattr__(self, name):
                return mpi_call(f"Request.{name}", getattr(self._R, name))

        class MPIProxy:
            def __init__(self, MPI):
                self._M, self.Request = MPI, Request(MPI.Request)

            def __getattr__(self, name):
                return getattr(self._M, name)

        def wrapped(self, comm, sim):
            init(self, comm, sim)
            self.comm, self.MPI = Comm(self.comm), MPIProxy(self.MPI)

        E.__init__ = wrapped


def _wrap_loop(ledger, counts, sim, k, lp):
    """Loop ``k``'s compiled function, timed; for a pair loop also the pairs in the lists of owned and of
    ghost rows (counted once per list, booked per call)."""
    import numpy as np

    kind = "pair" if lp.is_pair else "particle"
    phase = f"loop {k} ({kind}: {', '.join(lp.op_names)})"
    fn = lp.function
    seen = {}
    pc = counts.setdefault("pairs", {})

    def call(x, box, start, idx, *rest):
        if lp.is_pair and ledger.on:
            ledger.enter("(instrumentation)")
            key = (id(start), start.shape[0])
            if key not in seen:
                seen.clear()
                deg = np.diff(start)
                ex = sim.exchange
                own = int(deg[ex.own].sum()) if ex is not None else int(deg.sum())
                seen[key] = (own, int(deg.sum()) - own)
            c = pc.setdefault(phase, {"calls": 0, "owned_rows": 0, "ghost_rows": 0})
            c["calls"] += 1
            c["owned_rows"] += seen[key][0]
            c["ghost_rows"] += seen[key][1]
            ledger.exit()
        ledger.enter(phase)
        try:
            return fn(x, box, start, idx, *rest)
        finally:
            ledger.exit()

    call.__wrapped__ = fn
    return call


def work_run(outdir: Path, n_side: int, steps: int, extra=()) -> None:
    """One run (serial, or one rank of an mpiexec job) with the work accounting: ``OUTDIR/rank<R>.json``."""
    from sphframe import runner

    outdir.mkdir(parents=True, exist_ok=True)
    r = rank_of()
    ledger, counts = Ledger(), {}
    _instrument(ledger, counts, r)
    out = outdir / "out.nc"
    over = [f"particles.0.initial_condition.n_per_side={n_side}", f"kernel.h={1.0 / n_side!r}",
            "output.every=null", f"output.every_steps={10 ** 9}", "run.threads=1", *extra]
    runner.run_scenario(str(TG), str(out), over, max_steps=steps, overwrite=True)
    info = dict(counts, rank=r, n_side=n_side, load=os.getloadavg()[0],
                phases={k: {"cpu_s": ledger.cpu[k], "wall_s": ledger.wall[k], "calls": ledger.calls[k]}
                        for k in ledger.cpu})
    (outdir / f"rank{r}.json").write_text(json.dumps(info, indent=1))


def _work_cmd(ranks, outdir, n_side, steps, extra=()):
    py = sys.executable
    cmd = [py, str(Path(__file__).resolve()), "work-run", str(outdir), "--n-side", str(n_side), "--steps", str(steps)]
    for s in extra:
        cmd += ["--set", s]
    if ranks > 1:
        exe = Path(py).parent / "mpiexec"
        cmd = [str(exe) if exe.exists() else "mpiexec", "-n", str(ranks), *cmd]
    return cmd


def work(outdir: Path, n_side: int, steps: int, repeats: int, extra=(), name=None, half=None, baseline=None) -> dict:
    """Serial and 2-rank runs of the same case, interleaved ``repeats`` times (and, with ``half``, the
    serial run of ``half`` per side: the weak-scaling reference), each with the work accounting."""
    import subprocess

    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    cases = [("serial", 1, n_side), ("2 ranks", 2, n_side)]
    if half:
        cases += [("serial half", 1, half), ("pair half", 0, half)]
    benv = None
    if baseline:  # the 2-rank case also with another checkout's code (its own compile cache)
        benv = dict(env, PYTHONPATH=str(baseline), SPHFRAME_CACHE_DIR=str(Path(baseline) / ".sphframe_cache"))
        cases.insert(2, ("2 ranks baseline", 2, n_side))
        subprocess.run(_work_cmd(2, outdir / "warm", 40, 2), env=benv, check=True, capture_output=True)
    subprocess.run(_work_cmd(2, outdir / "warm", 40, 2), env=env, check=True, capture_output=True)  # compile
    subprocess.run(_work_cmd(1, outdir / "warm", 40, 2), env=env, check=True, capture_output=True)
    runs = []
    for rep in range(repeats):
        for tag, ranks, ns in cases:
            d = outdir / f"{tag.replace(' ', '_')}_{rep}"
            print(f"repeat {rep}: {tag} (n_per_side {ns})", file=sys.stderr, flush=True)
            dirs = [d / "a", d / "b"] if ranks == 0 else [d]  # ranks 0: two independent serial runs at once
            procs = [subprocess.Popen(_work_cmd(max(ranks, 1), x, ns, steps, extra),
                                      env=benv if tag.endswith("baseline") else env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.PIPE, text=True) for x in dirs]
            for p in procs:
                _, err = p.communicate()
                if p.returncode:
                    raise RuntimeError(f"{tag} failed ({p.returncode}): {err[-3000:]}")
            runs.append({"case": tag, "repeat": rep, "ranks": [json.loads((x / f"rank{k}.json").read_text())
                                                               for x in dirs for k in range(max(ranks, 1))]})
    return {"n_side": n_side, "steps": steps, "repeats": repeats, "extra": list(extra), "runs": runs,
            "baseline": str(baseline) if baseline else None}


WAIT = "MPI"


def _is_mpi(phase):
    return phase.startswith("MPI ")


def work_report(data) -> str:
    """The per-phase table: serial CPU, each rank's, their sum, the excess; the efficiencies."""
    runs = data["runs"]
    ser = [r["ranks"][0] for r in runs if r["case"] == "serial"]
    par = [r["ranks"] for r in runs if r["case"] == "2 ranks"]
    bpar = [r["ranks"] for r in runs if r["case"] == "2 ranks baseline"]
    steps = ser[0]["steps"]

    def ms(info, phase):
        return 1e3 * info["phases"].get(phase, {}).get("cpu_s", 0.0) / max(info["steps"], 1)

    everyone = ser + [x for p in par + bpar for x in p]
    phases = []
    for info in everyone:
        for k in info["phases"]:
            if k not in phases and k != "(instrumentation)":
                phases.append(k)
    work_phases = [k for k in phases if not _is_mpi(k)]
    mpi_phases = [k for k in phases if _is_mpi(k)]

    def best(values):
        return min(values) if values else 0.0

    def work_total(info):
        return sum(ms(info, k) for k in work_phases)

    def mpi_total(info):
        return sum(ms(info, k) for k in mpi_phases)

    s_w = best([work_total(i) for i in ser])

    def totals(pp):
        """Per repeat: (rank works, sum, max, imbalance max/mean, CPU inside MPI calls); the best repeat's index."""
        rows = []
        for p in pp:
            w = [work_total(x) for x in p]
            rows.append((w, sum(w), max(w), max(w) / (sum(w) / len(w)), [mpi_total(x) for x in p]))
        return rows, min(range(len(rows)), key=lambda j: rows[j][1])

    tp, kb = totals(par)
    load = [i["load"] for i in everyone]
    head = "| phase | serial | rank 0 | rank 1 | sum of ranks | excess (sum - serial) |"
    sep = "|---|---|---|---|---|---|"
    if bpar:
        head += " baseline: sum of ranks | baseline: excess |"
        sep += "---|---|"
    out = [f"Work per phase, CPU ms per step (time.process_time, exclusive: a phase excludes the phases it calls), "
           f"n_per_side {data['n_side']} ({ser[0]['n_local']} particles), {steps} steps, {data['repeats']} "
           f"interleaved repeats, each number the minimum over the repeats; 1-minute load "
           f"{min(load):.1f}-{max(load):.1f}.\n", head, sep]
    for k in sorted(work_phases, key=lambda k: -max(best([ms(p[0], k) + ms(p[1], k) for p in par]), best([ms(i, k) for i in ser]))):
        s = best([ms(i, k) for i in ser])
        r0 = best([ms(p[0], k) for p in par])
        r1 = best([ms(p[1], k) for p in par])
        sm = best([ms(p[0], k) + ms(p[1], k) for p in par])
        line = f"| {k} | {s:.2f} | {r0:.2f} | {r1:.2f} | {sm:.2f} | {sm - s:+.2f} |"
        if bpar:
            bs = best([ms(p[0], k) + ms(p[1], k) for p in bpar])
            line += f" {bs:.2f} | {bs - s:+.2f} |"
        out.append(line)
    line = (f"| **work (all phases above), best repeat** | **{s_w:.2f}** | {tp[kb][0][0]:.2f} | {tp[kb][0][1]:.2f} "
            f"| **{tp[kb][1]:.2f}** | **{tp[kb][1] - s_w:+.2f}** |")
    if bpar:
        bt, bk = totals(bpar)
        line += f" **{bt[bk][1]:.2f}** | **{bt[bk][1] - s_w:+.2f}** |"
    out.append(line)
    out.append("\nInside MPI calls (CPU ms per step: MPICH busy-polls, so this is mostly a rank waiting for the "
               "other, not work; wall ms in brackets):\n")
    out.append("| MPI call [phase that makes it] | rank 0 | rank 1 | calls / step | bytes / step (one rank) |\n|---|---|---|---|---|")
    mb = par[kb][0].get("mpi", {})
    for k in sorted(mpi_phases, key=lambda k: -best([ms(p[0], k) + ms(p[1], k) for p in par])):
        r0 = best([ms(p[0], k) for p in par])
        r1 = best([ms(p[1], k) for p in par])
        w0 = best([1e3 * p[0]["phases"].get(k, {}).get("wall_s", 0.0) / steps for p in par])
        w1 = best([1e3 * p[1]["phases"].get(k, {}).get("wall_s", 0.0) / steps for p in par])
        m = mb.get(k, {"calls": 0, "bytes": 0})
        if r0 + r1 + w0 + w1 > 0:
            out.append(f"| {k} | {r0:.2f} ({w0:.2f}) | {r1:.2f} ({w1:.2f}) | {m['calls'] / steps:.2f} | "
                       f"{m['bytes'] / steps:.0f} |")
    out.append("\nCounts per rank (best repeat): " + "; ".join(
        f"rank {i['rank']}: {i['owned']} owned + {i['ghosts']} ghosts, {i['list_builds']} list builds, "
        f"{i['halo'].get('migrations', 0)} migrations, {i['evaluations']} evaluations" for i in par[kb])
        + f"; serial: {ser[0]['n_local']} particles, {ser[0]['list_builds']} list builds, {ser[0]['evaluations']} "
          f"evaluations (in the time loop: a serial run's first evaluation, in ``initialise``, is outside it).\n")
    for k, v in ser[0].get("pairs", {}).items():
        r = [p.get("pairs", {}).get(k, {}) for p in par[kb]]
        own = sum(x.get("owned_rows", 0) for x in r)
        gh = sum(x.get("ghost_rows", 0) for x in r)
        out.append(f"Pairs per step, {k}: serial {v['owned_rows'] / steps:.4g}; 2 ranks, rows of owned particles "
                   f"{own / steps:.4g} (sum), rows of ghosts {gh / steps:.4g} "
                   f"({100 * gh / max(v['owned_rows'], 1):.1f} % of serial).\n")

    def eff_line(tag, rows, k):
        w, sm, mx, imb, mp = rows[k]
        return (f"{tag}: **work efficiency** serial / sum of ranks **{100 * s_w / sm:.1f} %** (all repeats "
                f"{', '.join(f'{100 * s_w / x[1]:.0f} %' for x in rows)}); max-rank work / (serial / 2) "
                f"**{mx / (0.5 * s_w):.3f}** (all: {', '.join(f'{x[2] / (0.5 * s_w):.3f}' for x in rows)}); load "
                f"imbalance max / mean of the ranks' work {imb:.3f}; CPU inside MPI calls "
                f"{' / '.join(f'{x:.2f}' for x in mp)} ms per step; predicted strong speed-up on two free cores "
                f"without memory contention, serial work / max-rank work: **{s_w / mx:.2f}x**.\n")

    out.append("\n" + eff_line("This tree", tp, kb))
    if bpar:
        out.append(eff_line(f"Baseline ({data.get('baseline')})", bt, bk))
    maxes = [x[2] for x in tp]
    k_best = kb
    half = [r["ranks"][0] for r in runs if r["case"] == "serial half"]
    two = [r["ranks"] for r in runs if r["case"] == "pair half"]
    if half:
        h_w = best([work_total(i) for i in half])
        out.append(f"Weak scaling reference: serial {half[0]['n_local']} particles, work {h_w:.2f} ms per step; "
                   f"predicted weak efficiency (serial half / max-rank work) {100 * h_w / maxes[k_best]:.0f} %.\n")
    if half and two:
        t_w = best([max(work_total(a), work_total(b)) for a, b in two])
        out.append(f"Contention in CPU time: two independent serial runs of {half[0]['n_local']} particles at once, "
                   f"work of the slower {t_w:.2f} ms per step (all: "
                   f"{', '.join(f'{work_total(a):.1f} / {work_total(b):.1f}' for a, b in two)}) against "
                   f"{h_w:.2f} alone (all: {', '.join(f'{work_total(i):.1f}' for i in half)}): the machine inflates "
                   f"a process's CPU time by **{t_w / h_w:.3f}x** when a second one runs; per phase:\n")
        out.append("| phase | alone | two at once (slower) | ratio |\n|---|---|---|---|")
        for k in sorted(work_phases, key=lambda k: -best([ms(i, k) for i in half])):
            a_ = best([ms(i, k) for i in half])
            b_ = best([max(ms(a, k), ms(b, k)) for a, b in two])
            if a_ > 0.05:
                out.append(f"| {k} | {a_:.2f} | {b_:.2f} | {b_ / a_:.2f} |")
        out.append(f"\nRank work beyond that contention: max-rank work / (contended serial half) = "
                   f"{maxes[k_best] / t_w:.3f} (the ranks hold {par[k_best][0]['n_local']} local rows against "
                   f"{half[0]['n_local']}).\n")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["run", "report", "work", "work-run", "work-report"])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--n-side", type=int, default=316)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--no-profile", action="store_true", help="only the loop's CPU and wall time per rank "
                    "(rank<R>.json), without cProfile's overhead: for A/B comparisons of two checkouts")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--half", type=int, default=None, help="work: also the serial run of this n_per_side "
                    "(the weak-scaling reference, e.g. 224)")
    ap.add_argument("--baseline", default=None, help="work: also the 2-rank case with this checkout's code "
                    "(PYTHONPATH; e.g. an extract of main), interleaved: before/after")
    ap.add_argument("--name", default=None, help="work: write benchmarks/results/NAME.{json,md}")
    a = ap.parse_args(argv)
    if a.mode == "work-run":
        work_run(Path(a.dirs[0]), a.n_side, a.steps, a.set)
    elif a.mode == "work":
        data = work(Path(a.dirs[0]), a.n_side, a.steps, a.repeats, a.set, half=a.half, baseline=a.baseline)
        md = work_report(data)
        if a.name:
            sys.path.insert(0, str(Path(__file__).resolve().parent))
            from _common import write_results

            write_results(a.name, data, f"# MPI work accounting ({a.name})\n\n" + md + f"\nCommand: `python "
                          f"benchmarks/mpi_profile.py work {a.dirs[0]} --n-side {a.n_side} --steps {a.steps} "
                          f"--repeats {a.repeats}{f' --half {a.half}' if a.half else ''} --name {a.name}`\n")
        else:
            print(md)
    elif a.mode == "work-report":
        print(work_report(json.loads(Path(a.dirs[0]).read_text())))
    elif a.mode == "run":
        run(Path(a.dirs[0]), a.n_side, a.steps, a.set, profile=not a.no_profile)
    else:
        print(report(a.dirs))


if __name__ == "__main__":
    main()
