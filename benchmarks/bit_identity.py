"""Final fields of bundled scenarios after a few steps, saved to .npz, and a comparison of two saves.

Not a timing: the check that a change which should not alter the physics leaves results
bit-identical.  Run it with the tree before the change and the tree after it, then compare:

    PYTHONPATH=/path/to/old/tree python benchmarks/bit_identity.py save old.npz   # from outside both trees
    python benchmarks/bit_identity.py save new.npz
    python benchmarks/bit_identity.py compare old.npz new.npz

(``PYTHONPATH`` takes precedence over an editable install only when the current directory is not a
sphframe tree: run it from elsewhere, e.g. /tmp, giving the script's full path.)
"""
from __future__ import annotations

import os
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASES = {
    "tg": ("taylor_green_2d.yaml", ["particles.0.initial_condition.n_per_side=12"], 20),
    "pois": ("poiseuille_2d.yaml", [], 20),
    "drop": ("drop_formation.yaml", [], 5),
    "heat": ("heat_sine_2d.yaml", [], 10),
    "sod": ("sod_1d.yaml", [], 10),
    "tgd": ("taylor_green_2d_delta_sph.yaml", [], 5),
}


def save(path):
    import sphframe
    from sphframe.scenario.build import build_from_file

    print(f"sphframe from {sphframe.__file__}", file=sys.stderr)
    out = {}
    for key, (name, overrides, steps) in CASES.items():
        sim = build_from_file(os.path.join(ROOT, "scenarios", name), overrides)
        sim.run(max_steps=steps)
        for f, a in sim.fields.items():
            out[f"{key}/{f}"] = a.copy()
    np.savez(path, **out)


def compare(a_path, b_path) -> int:
    a, b = np.load(a_path), np.load(b_path)
    only = sorted(set(a.files) ^ set(b.files))
    differ = [k for k in sorted(set(a.files) & set(b.files)) if not np.array_equal(a[k], b[k], equal_nan=True)]
    print(f"{len(set(a.files) & set(b.files))} arrays compared; only in one: {only}; differ: {differ}")
    return 1 if only or differ else 0


if __name__ == "__main__":
    if sys.argv[1] == "save":
        save(sys.argv[2])
    else:
        sys.exit(compare(sys.argv[2], sys.argv[3]))
