"""Peak memory of a large run, phase by phase, and where it goes, array by array.

    python benchmarks/memory.py                       # 2D Taylor-Green, 1000 x 1000 = 10^6 particles
    python benchmarks/memory.py --n-per-side 316      # 10^5 (quick)
    python benchmarks/memory.py --name memory_before  # the name of the results files

The run (``scenarios/taylor_green_2d.yaml``, ``kernel.h = 1 / n``, one thread, no output file) is
made in a child process, whose phases are measured one by one:

* ``import``: the interpreter, numpy, numba, sphframe;
* ``build``: ``build_from_file`` (scenario, initial condition, field allocation, compiled loops);
* ``initialise``: the first evaluation (the first neighbour-list build and pair loops);
* ``steps``: ``sim.run(max_steps=S)`` (leapfrog buffers, the run loop's backup, list rebuilds);
* ``rebuild``: one more neighbour-list build, forced, with the leapfrog buffers held.

For each phase: the peak resident set of the phase (``VmHWM`` of ``/proc/self/status``, reset
before the phase by writing ``5`` to ``/proc/self/clear_refs``, Linux >= 4.0) and the resident set
after it (``VmRSS``).  A sampling thread reads ``VmRSS`` every ~2 ms and records the Python call
stack of the main thread at the highest sample (numba's compiled functions release the GIL, so a
compiled call in progress is seen from its Python caller).  After the run, every numpy array
reachable from the simulation is listed with its size per particle (views counted once).

The budget in bytes per particle is (peak RSS - RSS after the imports) / N.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import PYTHON, ROOT, env_with, load_average, log, md_table, write_results  # noqa: E402

TG = ROOT / "scenarios" / "taylor_green_2d.yaml"


def _status(key: str) -> int:
    """A field of /proc/self/status in bytes (VmRSS, VmHWM)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def _reset_peak() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


class _Sampler(threading.Thread):
    """Polls VmRSS; keeps the highest value and the main thread's Python stack at that moment."""

    def __init__(self, period=0.002):
        super().__init__(daemon=True)
        self.period = period
        self.main = threading.main_thread().ident
        self.best = 0
        self.stack = []
        self.phase = ""
        self.best_phase = ""
        self.running = True

    def run(self):
        while self.running:
            rss = _status("VmRSS")
            if rss > self.best:
                frame = sys._current_frames().get(self.main)
                self.best = rss
                self.best_phase = self.phase
                self.stack = [f"{Path(fs.filename).name}:{fs.lineno} {fs.name}"
                              for fs in traceback.extract_stack(frame)][-8:] if frame is not None else []
                # a frame keeps its locals and its callers' alive (a neighbour list among them): drop it
                del frame
            time.sleep(self.period)


def _arrays(obj, seen, path, out, depth=0):
    """Every numpy array reachable from ``obj`` (dicts, lists, tuples, __dict__), once per buffer."""
    import numpy as np

    if depth > 6:
        return
    if isinstance(obj, np.ndarray):
        base = obj
        while isinstance(base.base, np.ndarray):
            base = base.base
        key = base.__array_interface__["data"][0]
        if key in seen or obj.nbytes == 0:
            return
        seen.add(key)
        out.append((path, obj.shape, str(obj.dtype), base.nbytes))
        return
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, dict):
        for k, v in obj.items():
            _arrays(v, seen, f"{path}[{k!r}]", out, depth + 1)
    elif isinstance(obj, (list, tuple)):
        for k, v in enumerate(obj):
            _arrays(v, seen, f"{path}[{k}]", out, depth + 1)
    elif hasattr(obj, "__dict__") and not isinstance(obj, type) and type(obj).__module__.startswith("sphframe"):
        for k, v in vars(obj).items():
            _arrays(v, seen, f"{path}.{k}", out, depth + 1)


def child(a) -> dict:
    sampler = _Sampler()
    sampler.start()
    phases = []

    def phase(name, fn):
        sampler.phase = name
        ok = _reset_peak()
        t0 = time.perf_counter()
        r = fn()
        phases.append({"phase": name, "peak_bytes": _status("VmHWM") if ok else None,
                       "rss_after_bytes": _status("VmRSS"), "wall_s": time.perf_counter() - t0})
        return r

    mods = {}

    def imports():
        import numpy as np

        from sphframe.scenario.build import build_from_file

        mods["np"], mods["build"] = np, build_from_file

    phase("import", imports)
    overrides = [f"particles.0.initial_condition.n_per_side={a.n_per_side}", f"kernel.h={1.0 / a.n_per_side!r}",
                 "run.threads=1", *a.set]
    sim = phase("build", lambda: mods["build"](str(TG), overrides))
    phase("initialise", sim.initialise)
    phase("steps", lambda: sim.run(max_steps=a.steps))
    cut = [lp.cutoff for lp in sim.loops if lp.is_pair][0]

    def rebuild():
        sim._lists.pop(cut, None)
        sim.neighbours(cut)

    phase("rebuild", rebuild)
    sampler.running = False
    sampler.join()
    arrays = []
    _arrays(sim, set(), "sim", arrays)
    arrays.sort(key=lambda t: -t[3])
    return {"n": int(sim.n), "steps": int(sim.step), "list_builds": int(sim.list_builds), "phases": phases,
            "sampled_peak_bytes": sampler.best, "sampled_peak_phase": sampler.best_phase,
            "sampled_peak_stack": sampler.stack, "vmhwm_bytes": _status("VmHWM"),
            "arrays": [{"path": p, "shape": list(s), "dtype": d, "bytes": b} for p, s, d, b in arrays]}


def report(d: dict) -> str:
    n = d["n"]
    base = d["phases"][0]["rss_after_bytes"]
    rows = []
    for p in d["phases"]:
        pk = p["peak_bytes"]
        rows.append([p["phase"], f"{pk / 2**20:.0f}" if pk else "n/a", f"{p['rss_after_bytes'] / 2**20:.0f}",
                     f"{(pk - base) / n:.0f}" if pk and p["phase"] != "import" else "",
                     f"{(p['rss_after_bytes'] - base) / n:.0f}" if p["phase"] != "import" else "",
                     f"{p['wall_s']:.1f}"])
    peak = max(p["peak_bytes"] or 0 for p in d["phases"])
    md = [f"N = {n}, {d['steps']} steps, {d['list_builds']} list builds; load average {d['load']}\n",
          md_table(["phase", "peak RSS MB", "RSS after MB", "peak B / particle above imports",
                    "RSS after, B / particle above imports", "wall s"], rows),
          f"\n**Peak: {peak / 2**20:.0f} MB, {(peak - base) / n:.0f} B per particle above the imports "
          f"({peak / n:.0f} B counting the whole process).**\n",
          f"\nHighest sampled RSS {d['sampled_peak_bytes'] / 2**20:.0f} MB in phase `{d['sampled_peak_phase']}`, "
          f"main thread at:\n\n```\n" + "\n".join(d["sampled_peak_stack"]) + "\n```\n",
          "\nArrays held by the simulation after the run (views counted once):\n\n",
          md_table(["array", "shape", "dtype", "B / particle"],
                   [[f"`{r['path']}`", "x".join(map(str, r["shape"])), r["dtype"], f"{r['bytes'] / n:.1f}"]
                    for r in d["arrays"] if r["bytes"] >= n]),
          f"\nTotal held: {sum(r['bytes'] for r in d['arrays']) / n:.0f} B / particle\n"]
    return "".join(md)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n-per-side", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=25, help="steps of the 'steps' phase (TG rebuilds every 11-22)")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--name", default="memory")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(child(a)))
        return 0
    cmd = [PYTHON, __file__, "--child", "--n-per-side", str(a.n_per_side), "--steps", str(a.steps)]
    for s in a.set:
        cmd += ["--set", s]
    log("running", " ".join(cmd))
    p = subprocess.run(cmd, capture_output=True, text=True, env=env_with(NUMBA_NUM_THREADS=1))
    if p.returncode != 0:
        raise SystemExit(f"child failed ({p.returncode}):\n{p.stderr[-4000:]}")
    d = json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1])
    d["load"] = load_average()
    d["command"] = "python benchmarks/memory.py " + " ".join(argv if argv is not None else sys.argv[1:])
    write_results(a.name, d, f"# Memory: `{d['command']}`\n\n" + report(d))
    return 0


if __name__ == "__main__":
    sys.exit(main())
