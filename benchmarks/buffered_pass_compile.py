"""Which parallel region of the buffered symmetric loop (``_loop_k_symb``) its cold compile pays for: the
generated variant compiled as it is and with one pass or more made serial (``prange`` -> ``range``), each in a
fresh process with empty numba caches; CPU seconds of its first call.  Tests the hypothesis that the cost is per
``prange`` region (docs/performance.md, "The fast suite's time").

    python benchmarks/buffered_pass_compile.py [--term pressure_gradient] [--repeats 2]

The loop is one term's (``sphframe.testing.evaluate_op``, 2D, one periodic axis), generated once; the shapes
(text edits of its ``_loop_0_symb``, the rest of the module unchanged):

* ``as generated``: pass 1 (zero the rates, ``init``), pass 2 (the chunks' pairs), pass 3 (the buffers' sums,
  ``post``, particle operations), each a ``prange`` where the loop has it (since perf9 a loop without
  ``post`` parts or particle operations has no pass 3: ``_loop_k_symb_run`` sums the buffers with
  ``rowwise.add_chunk_buffers``);
* ``... serial``: that pass a plain ``range`` loop; ``passes 1+3 serial``; ``all serial``;
* ``np.zeros buffers`` (only on the shape of commit 8852126, which allocated the buffers inside): the buffers
  allocated with ``np.zeros`` (main's shape before perf9: one more parallel region per written field)
  instead of ``np.empty`` and zeroed by their chunk.

Each child first compiles the serial ``_loop_0_sym`` (the parts, the kernel: shared by every variant) and then
times ``_loop_0_symb``'s compile and first call.  Not a shape to run: a serial pass changes nothing in the
results but runs on one thread.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from _common import PYTHON, load_average  # noqa: E402

GEN = r"""
import sys
import numpy as np
from sphframe.registry import default_registry
from sphframe.testing import default_kernel, make_context
from sphframe.testing.harness import evaluate_op
name = sys.argv[1]
REG = default_registry()
ctx = make_context(default_kernel(h=0.1), 2, bounds=[(0.0, 1.0)] * 2, periodic=(True, False), dp=0.1)
rng = np.random.default_rng(1)
n = 60
f = {"x": rng.uniform(0.0, 1.0, (n, 2)), "m": rng.uniform(0.5, 1.5, n), "rho": np.full(n, 1.0),
     "p": rng.normal(0.0, 1.0, n), "c": rng.uniform(0.5, 1.5, n), "v": rng.normal(0.0, 1.0, (n, 2)),
     "dvdt": np.zeros((n, 2)), "drhodt": np.zeros(n)}
T = REG.get("term", name)
evaluate_op(T(T.Params.model_validate({"nu": 0.1} if name == "morris_viscosity" else {}), ctx), f, ctx,
            form="symmetric")
"""

CHILD = r"""
import importlib.util, inspect, sys, time
import numpy as np
spec = importlib.util.spec_from_file_location("variant_mod", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
from sphframe.neighbours.cell_list import build_neighbour_list
from sphframe.testing import default_kernel
rng = np.random.default_rng(1)
n = 200
x = rng.uniform(0, 1, (n, 2))
box = np.array([1.0, 1.0])
start, idx = build_neighbour_list(x, 0.2, np.zeros(2), np.ones(2), np.array([True, False]), half=True)
params = list(inspect.signature(m.loop_0).parameters)
fields = {"m": np.ones(n), "rho": np.ones(n), "c": np.ones(n), "p": rng.normal(size=n), "v": rng.normal(size=(n, 2)),
          "dvdt": np.zeros((n, 2)), "drhodt": np.zeros(n)}
args = [x, box, start, idx] + [fields[p[2:]] for p in params[4:] if p.startswith("F_")]
consts = [p for p in params[4:] if not p.startswith("F_")]
args += [(0.1,) if c.startswith("C_") else default_kernel(0.1).constants(2, 0.1) for c in consts]
m._loop_0_sym(*m.loop_0_args(*args))
a = m.loop_0_args(*args)
chunks = np.array([0, n // 2, n], np.int64)
c0 = time.process_time()
if hasattr(m, "_loop_0_symb_run"):  # perf9: the buffers allocated, and summed where no post part needs them, outside
    m._loop_0_symb_run(*a, chunks)
else:
    m._loop_0_symb(*a, chunks)
print(time.process_time() - c0)
"""


def variants(src: str) -> dict:
    head, rest = src.split("def _loop_0_symb", 1)
    body, tail = rest.split("\n\n\ndef loop_0(", 1)
    lines = body.split("\n")
    par = [k for k, line in enumerate(lines) if "numba.prange" in line]

    def serial(*which):
        out = list(lines)
        for w in which:
            out[par[w]] = out[par[w]].replace("numba.prange", "range")
        return "\n".join(out)

    def zeros():  # the buffers zeroed by np.zeros, not by their chunk (the in-chunk zeroing lines removed)
        out = [line.replace("np.empty", "np.zeros") if "= np.empty((max(nt - 1, 1),)" in line else line
               for line in lines if "Z_" not in line and line.strip() != "if t > 0:"]
        return "\n".join(out)

    shapes = {"as generated": body}
    kinds = ["pass 2 (chunks)" if "prange(nt)" in lines[k] else "pass over the particles" for k in par]
    first = kinds.index("pass 2 (chunks)")
    labels = [("pass 1 (zero, init)" if k < first else "pass 3 (sums, post)") if kind != "pass 2 (chunks)" else kind
              for k, kind in enumerate(kinds)]
    for k, label in enumerate(labels):
        shapes[f"{label} serial"] = serial(k)
    if len(par) > 2:
        shapes["passes 1+3 serial"] = serial(0, 2)
    shapes["all serial"] = serial(*range(len(par)))
    if any("= np.empty((max(nt - 1, 1),)" in line for line in lines):  # commit 8852126's shape
        shapes["np.zeros buffers"] = zeros()
    return {k: head + "def _loop_0_symb" + v + "\n\n\ndef loop_0(" + tail for k, v in shapes.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--term", default="pressure_gradient")
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, SPHFRAME_CACHE_DIR=os.path.join(tmp, "s"), NUMBA_CACHE_DIR=os.path.join(tmp, "n"),
                   NUMBA_NUM_THREADS="2")
        subprocess.run([PYTHON, "-c", GEN, a.term], check=True, env=env, capture_output=True)
        src = open(glob.glob(os.path.join(tmp, "s", "loops", "sphframe_loops_*.py"))[0]).read()
        shapes = variants(src)
        res = {k: [] for k in shapes}
        for _ in range(a.repeats):
            for k, text in shapes.items():
                d = tempfile.mkdtemp(dir=tmp)
                path = os.path.join(d, "variant_mod.py")
                with open(path, "w") as fh:
                    fh.write(text)
                e = dict(env, NUMBA_CACHE_DIR=os.path.join(d, "n"), SPHFRAME_CACHE_DIR=os.path.join(d, "s"))
                r = subprocess.run([PYTHON, "-c", CHILD, path], capture_output=True, text=True, env=e)
                if r.returncode != 0:
                    sys.exit(f"{k}: {r.stderr[-2000:]}")
                res[k].append(float(r.stdout.strip().splitlines()[-1]))
    print(f"{a.term}, 2D: _loop_0_symb's compile + first call, CPU s (load {load_average()})")
    print("| shape | CPU s (min) | all |")
    print("|---|---|---|")
    for k, v in res.items():
        print(f"| {k} | {min(v):.2f} | {', '.join(f'{x:.2f}' for x in v)} |")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
