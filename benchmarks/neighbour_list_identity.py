"""Bit-identity of neighbour lists between two checkouts, on many random configurations.

    python benchmarks/neighbour_list_identity.py save DIR      # with the old code on the path
    python benchmarks/neighbour_list_identity.py compare DIR   # with this code

1D, 2D, 3D; periodic or open axes at random; uniform clouds, lattices whose spacing divides the
cut-off (particles on the cell faces), particles on and one ulp outside the periodic faces, clusters
with a far outlier; every method ("auto", "dense", "sorted"), full and half lists: 288 lists, saved
to ``DIR/lists.npz`` and compared with ``np.array_equal`` (dtype included).  Run ``save`` with
``PYTHONPATH`` set to an export of the old code (``git archive main | tar -x -C /tmp/main_tree``): it
comes before the editable install on ``sys.path``.
"""
import sys
import numpy as np
from sphframe.neighbours import cell_list as cl
mode, d = sys.argv[1], sys.argv[2]
rng = np.random.default_rng(5)
cases = 0
out = {}
for dim in (1, 2, 3):
    for trial in range(16):
        n = int(rng.integers(2, 3000 if dim < 3 else 1500))
        L = rng.uniform(0.5, 3.0, dim)
        lo = rng.uniform(-1, 1, dim); hi = lo + L
        per = rng.random(dim) < 0.7
        cut = float(rng.uniform(0.02, 0.45) * L.min())
        kind = trial % 4
        if kind == 0:
            x = lo + rng.random((n, dim)) * L
        elif kind == 1:  # lattice whose spacing divides the cut-off, on the faces
            m = max(2, int(round(n ** (1 / dim))))
            g = np.stack(np.meshgrid(*[np.arange(m) / m for _ in range(dim)], indexing="ij"), -1).reshape(-1, dim)
            x = lo + g * L
            cut = float(L.min() / m * rng.choice([1.0, 2.0, 3.0, 3.45]))
            cut = min(cut, 0.5 * L.min())
        elif kind == 2:  # particles on / just outside the faces
            x = lo + rng.random((n, dim)) * L
            k = rng.integers(0, n, n // 5)
            x[k, 0] = rng.choice([lo[0], hi[0], np.nextafter(hi[0], -np.inf), np.nextafter(lo[0], -np.inf),
                                  np.nextafter(hi[0], np.inf)], len(k))
        else:  # clusters, outliers on non-periodic axes
            x = lo + (rng.random((n, dim)) * 0.2 + rng.integers(0, 5, (n, 1)) * 0.2) * L
            x[0] = lo + 7.3 * L
        for method in ("auto", "dense", "sorted"):
            for half in (False, True):
                s, i = cl.build_neighbour_list(x, cut, lo, hi, per, method=method, half=half)
                key = f"{dim}_{trial}_{method}_{int(half)}"
                out[key + "_s"], out[key + "_i"] = s, i
                cases += 1
if mode == "save":
    np.savez_compressed(d + "/lists.npz", **out)
    print("saved", cases)
else:
    ref = np.load(d + "/lists.npz")
    bad = [k for k in out if not (np.array_equal(out[k], ref[k]) and out[k].dtype == ref[k].dtype)]
    print("identical" if not bad else f"DIFFER: {bad[:10]}", "in", cases, "cases")
