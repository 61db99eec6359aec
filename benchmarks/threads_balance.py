"""What two threads can gain in the Taylor-Green step, from one thread's CPU time (does not depend on the load).

    NUMBA_NUM_THREADS=1 python benchmarks/threads_balance.py [NX ...] [--reps R] [--threads T] [--name NAME]

The scene of ``benchmarks/step_parts.py`` (``taylor_green_vs_pysph.py``'s: n_per_side = NX, h = 1/NX, fixed dt,
leapfrog), built on one thread and run 20 steps.  Then, on the current state, on ONE thread (``process_time``,
minimum of R calls), the pair loop's variants called directly:

* ``serial``: ``_loop_k_sym``, what one thread runs;
* ``buffered``: ``_loop_k_symb_run`` (the compiled ``_loop_k_symb``, its buffers and their sums) with the T chunks
  a T-thread run uses (``colouring.row_chunks``): the whole
  work of a T-thread call, done by one thread;
* ``chunk t``: ``_loop_k_symb`` with only chunk t's rows in pass 2 (the other chunks empty): the pair work of
  thread t, plus the passes every thread shares;
* ``no pairs``: ``_loop_k_symb`` with every chunk empty: its allocation of the buffers, their zeroing and
  pass 3 (and pass 1 where the loop has one), the work that a T-thread call splits by rows.

From these: thread t's pair work ``chunk t - no pairs``, its balance ``max_t / mean_t``, and the loop's bound
on T threads, ``serial / (no pairs / T + max_t pair work)`` (a bound from CPU times: no barrier or memory
contention counted).  Also the rows and pairs (half list) per chunk, the minor page faults per call
(``ru_minflt``: the kernel zeroing fresh pages of a buffer, serial in the kernel), and the bytes the step's
arrays hold against the 2 MiB L2 of a core.  Raw numbers to ``benchmarks/results/NAME.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from step_parts import build  # noqa: E402


def _best(fn, reps):
    best = float("inf")
    flt = None
    for _ in range(reps):
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        c0 = time.process_time()
        fn()
        best = min(best, time.process_time() - c0)
        d = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
        flt = d if flt is None else min(flt, d)
    return best, flt


def pair_loop(sim):
    """The pair loop's module, its arguments for the compiled variants, and its half list."""
    lp = [lp for lp in sim.loops if lp.is_pair][0]
    mod = sys.modules[lp.function.__module__]
    name = lp.function.__name__
    f = sim.fields
    start, idx = sim.neighbours(lp.cutoff, sim.half_list(lp))
    args = getattr(mod, f"{name}_args")(f["x"], sim._box, start, idx, *[f[k] for k in lp.field_names],
                                        *lp.const_args)
    return mod, name, args, start, idx


def measure(nx, reps, threads):
    import numpy as np

    from sphframe.compile.colouring import row_chunks

    sim = build(nx, ["run.end_time=1e9"])
    sim.run(max_steps=20)
    mod, name, args, start, idx = pair_loop(sim)
    n = sim.n
    sym, symb = getattr(mod, f"_{name}_sym"), getattr(mod, f"_{name}_symb_run")
    chunks = row_chunks(start, threads)
    out = {"n": n, "threads": threads, "chunks": chunks.tolist()}
    out["rows"] = np.diff(chunks).tolist()
    out["pairs"] = [int(start[chunks[t + 1]] - start[chunks[t]]) for t in range(threads)]
    # pairs across a periodic boundary (j - i > n / 2), per chunk
    rows_of = np.repeat(np.arange(n), np.diff(start))
    far = (idx.astype(np.int64) - rows_of) > n // 2
    out["wrap_pairs"] = [int(far[start[chunks[t]]:start[chunks[t + 1]]].sum()) for t in range(threads)]
    # one chunk at a time: every other chunk empty (all bounds equal around it)
    def only(t):
        c = np.empty_like(chunks)
        c[:t + 1] = chunks[t]
        c[t + 1:] = chunks[t + 1]
        return c

    none = np.full_like(chunks, n)
    symb(*args, chunks)  # compile
    sym(*args)
    cpu, flt = {}, {}
    for _ in range(2):  # interleaved twice, the minimum kept
        for key, fn in [("serial", lambda: sym(*args)), ("buffered", lambda: symb(*args, chunks)),
                        ("no_pairs", lambda: symb(*args, none))] + [
                (f"chunk_{t}", (lambda c: lambda: symb(*args, c))(only(t))) for t in range(threads)]:
            c, fl = _best(fn, reps)
            cpu[key] = min(cpu.get(key, c), c)
            flt[key] = fl
    out["cpu_ms"] = {k: v * 1e3 for k, v in cpu.items()}
    out["minflt_per_call"] = flt
    work = [cpu[f"chunk_{t}"] - cpu["no_pairs"] for t in range(threads)]
    out["pair_work_ms"] = [w * 1e3 for w in work]
    mean = sum(work) / threads
    out["balance_max_over_mean"] = max(work) / mean if mean > 0 else float("nan")
    out["loop_bound_x"] = cpu["serial"] / (cpu["no_pairs"] / threads + max(work))
    out["buffered_over_serial_cpu"] = cpu["buffered"] / cpu["serial"]
    # bytes of the arrays a step reads or writes, and of the half list
    fields = sum(a.nbytes for a in sim.fields.values())
    out["bytes"] = {"fields": fields, "half_list": int(start.nbytes + idx.nbytes),
                    "buffers": int(sum(sim.fields[k].nbytes for k in ("drhodt", "dvdt")) * (threads - 1))}
    out["bytes"]["total"] = sum(out["bytes"].values())
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sizes", type=int, nargs="*", default=[100, 200])
    ap.add_argument("--reps", type=int, default=15)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--name", default="threads_balance")
    a = ap.parse_args(argv)
    from _common import load_average

    loads = [load_average()]
    res = []
    for nx in a.sizes:
        r = measure(nx, a.reps, a.threads)
        res.append(r)
        loads.append(load_average())
        c = r["cpu_ms"]
        print(f"N = {r['n']}: rows per chunk {r['rows']}, pairs {r['pairs']} (across the periodic boundary "
              f"{r['wrap_pairs']}); one-thread CPU ms: serial {c['serial']:.3f}, buffered {c['buffered']:.3f} "
              f"({r['buffered_over_serial_cpu']:.3f}x), no pairs {c['no_pairs']:.3f}, "
              + ", ".join(f"chunk {t} {c[f'chunk_{t}']:.3f}" for t in range(a.threads))
              + f"; pair work per thread {', '.join(f'{w:.3f}' for w in r['pair_work_ms'])} ms, balance "
              f"{r['balance_max_over_mean']:.3f}; loop bound on {a.threads} threads {r['loop_bound_x']:.2f}x; "
              f"minor faults per call {r['minflt_per_call']}; bytes {r['bytes']}")
    print(f"load {'; '.join(loads)}")
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"{a.name}.json").write_text(json.dumps({"loads": loads, "runs": res}, indent=1))


if __name__ == "__main__":
    main()
