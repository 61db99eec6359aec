"""Bit-identity of the threaded symmetric loop variants between two checkouts, term by term.

    NUMBA_NUM_THREADS=2 python benchmarks/threaded_variant_identity.py record DIR [--terms ...] [--n 3000]
    NUMBA_NUM_THREADS=2 python benchmarks/threaded_variant_identity.py compare DIR [--terms ...] [--n 3000]

For each term (default: a set with an ``init`` part, a non-rate output, a tensor field, rates, a
periodic axis), its loop alone (``sphframe.testing.evaluate_op``) on random fields of N particles in
2D (one axis periodic) in the ``buffered`` form (``_loop_k_symb``, 3 chunks) and the ``coloured`` form
(``_loop_k_symp``), and also the entry point as a 2-thread run calls it (``form=None`` under
``numba.set_num_threads(2)``: the buffered variant on the run's 2 chunks).  ``record`` saves every
field to ``DIR/threaded_variants.npz`` (run it on the old code: ``PYTHONPATH`` set to an export of it and
this file copied there); ``compare`` runs the same here and checks each field with ``np.array_equal``
(exit 1 if one differs).  Each form's cold compile costs a few seconds of CPU per term.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

TERMS = ["summation_density", "continuity_density", "pressure_gradient", "morris_viscosity",
         "velocity_gradient", "velocity_gradient:m_over_rho_i", "monaghan_artificial_viscosity"]
#: parameters of a term (``name:form`` entries take ``form``: velocity_gradient's m_over_rho_i has a post part)
PARAMS = {"morris_viscosity": {"nu": 0.1}}


def run(terms, n):
    import numba

    from sphframe.registry import default_registry
    from sphframe.testing import default_kernel, make_context
    from sphframe.testing.harness import evaluate_op, random_fields

    reg = default_registry()
    ctx = make_context(default_kernel(h=0.05), 2, bounds=[(0.0, 1.0)] * 2, periodic=(True, False), dp=0.02)
    out = {}
    for name in terms:
        term, _, form_name = name.partition(":")
        T = reg.get("term", term)
        op = T(T.Params.model_validate(dict(PARAMS.get(term, {}), **({"form": form_name} if form_name else {}))), ctx)
        base = random_fields(op, n, 2, np.random.default_rng(7))
        for form in ("buffered", "coloured", "entry2"):
            f = {k: v.copy() for k, v in base.items()}
            if form == "entry2":
                prev = numba.get_num_threads()
                numba.set_num_threads(2)
                try:
                    evaluate_op(op, f, ctx, form=None)
                finally:
                    numba.set_num_threads(prev)
            else:
                evaluate_op(op, f, ctx, form=form)
            for k, v in f.items():
                out[f"{name}/{form}/{k}"] = v
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["record", "compare"])
    ap.add_argument("dir")
    ap.add_argument("--terms", nargs="+", default=TERMS)
    ap.add_argument("--n", type=int, default=3000)
    a = ap.parse_args(argv)
    path = os.path.join(a.dir, "threaded_variants.npz")
    got = run(a.terms, a.n)
    if a.mode == "record":
        os.makedirs(a.dir, exist_ok=True)
        np.savez(path, **got)
        print(f"recorded {len(got)} arrays to {path}")
        return
    ref = np.load(path)
    bad = [k for k in got if k not in ref or not np.array_equal(ref[k], got[k])]
    print(f"{len(got) - len(bad)} of {len(got)} arrays identical" + (f"; differ: {bad}" if bad else ""))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
