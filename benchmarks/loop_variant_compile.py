"""Cold compile cost of each variant of one term's fused loop, every one in a fresh process with empty
sphframe and numba caches (issue 14: cold start; the fast suite's time).

Each child first compiles the shared functions on a ``summation_density`` loop (kernels, list build),
then times the CPU seconds of compiling and running the chosen term's loop in one form:

* ``gather``: ``_loop_k``, a ``prange`` over the particles, every pair visited from both sides;
* ``symmetric``: ``_loop_k_sym``, serial, each pair once (what one thread runs);
* ``buffered``: ``_loop_k_symb``, per-thread buffers (the default on several threads);
* ``coloured``: ``_loop_k_symp``, coloured blocks (``SPHFRAME_SYMMETRIC_THREADS=colour``).

    python benchmarks/loop_variant_compile.py --term pressure_gradient --repeats 2

The machine's load is printed with the table; compile times are CPU seconds, which a loaded machine
inflates far less than wall seconds.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

from _common import PYTHON, load_average

FORMS = ("gather", "symmetric", "buffered", "coloured")

CHILD = r"""
import json, sys, time
import numpy as np
from sphframe.registry import default_registry
from sphframe.testing import default_kernel, make_context
from sphframe.testing.harness import evaluate_op

name, form, dim = sys.argv[1], sys.argv[2], int(sys.argv[3])
REG = default_registry()
ctx = make_context(default_kernel(h=0.1), dim, bounds=[(0.0, 1.0)] * dim, periodic=(True,) + (False,) * (dim - 1),
                   dp=0.1)
rng = np.random.default_rng(1)
n = 60
f = {"x": rng.uniform(0.0, 1.0, (n, dim)), "m": rng.uniform(0.5, 1.5, n), "rho": np.full(n, 1.0),
     "p": rng.normal(0.0, 1.0, n), "c": rng.uniform(0.5, 1.5, n), "v": rng.normal(0.0, 1.0, (n, dim)),
     "dvdt": np.zeros((n, dim))}
S = REG.get("term", "summation_density")
evaluate_op(S(S.Params.model_validate({}), ctx), dict(f), ctx, form="gather")
T = REG.get("term", name)
op = T(T.Params.model_validate({"nu": 0.1} if name == "morris_viscosity" else {}), ctx)
t0 = time.process_time()
evaluate_op(op, f, ctx, form=form)
print(json.dumps({"cpu_s": time.process_time() - t0}))
"""


def one(term: str, form: str, dim: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, SPHFRAME_CACHE_DIR=os.path.join(tmp, "s"), NUMBA_CACHE_DIR=os.path.join(tmp, "n"))
        env.setdefault("NUMBA_NUM_THREADS", "2")
        r = subprocess.run([PYTHON, "-c", CHILD, term, form, str(dim)], capture_output=True, text=True, env=env)
        if r.returncode != 0:
            sys.exit(r.stderr[-3000:])
        return json.loads(r.stdout.strip().splitlines()[-1])["cpu_s"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--term", default="pressure_gradient")
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--forms", nargs="+", default=list(FORMS), choices=FORMS)
    a = ap.parse_args()
    res = {f: [] for f in a.forms}
    for _ in range(a.repeats):  # interleaved: gather, symmetric, ... then again
        for form in a.forms:
            res[form].append(one(a.term, form, a.dim))
    print(f"{a.term}, {a.dim}D, cold compile + first call, CPU s (load {load_average()})")
    print("| form | CPU s (min) | all |")
    print("|---|---|---|")
    for form, v in res.items():
        print(f"| {form} | {min(v):.2f} | {', '.join(f'{x:.2f}' for x in v)} |")


if __name__ == "__main__":
    main()
