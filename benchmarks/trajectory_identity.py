"""Bit-identity of the bundled scenarios' trajectories before and after a refactoring.

    python benchmarks/trajectory_identity.py record DIR [--steps 30]   # on the old code
    python benchmarks/trajectory_identity.py compare DIR [--steps 30]  # on the new code

``record`` builds every scenario of ``scenarios/`` in this process, runs ``--steps`` steps and
saves every allocated field (and the time) to ``DIR/<scenario>.npz``; ``compare`` does the same
and checks each field with ``np.array_equal`` against the recording, printing one line per
scenario and exiting 1 if anything differs.  Scenarios that read a drop file (``from_netcdf``:
binary_collision, capillary_oscillation) get a small one that ``record`` writes first
(``DIR/drop.nc``: drop_formation after 2 steps; ``compare`` reuses it), through an override.  Run with ``NUMBA_NUM_THREADS=1`` so that reductions are deterministic.
"""
from __future__ import annotations

import argparse
import glob
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIOS = os.path.join(HERE, "..", "scenarios")


def _drop_file(out_dir: str) -> str:
    from sphframe.runner import run_scenario

    path = os.path.join(out_dir, "drop.nc")
    if not os.path.exists(path):
        run_scenario(os.path.join(SCENARIOS, "drop_formation.yaml"), output=path, max_steps=2)
    return path


def trajectory(path: str, steps: int, out_dir: str) -> dict:
    from sphframe.scenario.build import build_from_file
    from sphframe.scenario.load import resolve

    overrides = []
    for k, g in enumerate(resolve(path).get("particles") or []):
        if (g.get("initial_condition") or {}).get("name") == "from_netcdf":
            overrides.append(f"particles.{k}.initial_condition.path={_drop_file(out_dir)}")
    sim = build_from_file(path, overrides)
    sim.run(max_steps=steps)
    out = {k: np.array(v) for k, v in sim.fields.items()}
    out["__time__"] = np.array([sim.time, sim.step], float)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["record", "compare"])
    ap.add_argument("dir")
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--only", nargs="*", default=None, help="scenario names (default: all)")
    a = ap.parse_args(argv)
    os.makedirs(a.dir, exist_ok=True)
    bad = 0
    for path in sorted(glob.glob(os.path.join(SCENARIOS, "*.yaml"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if a.only and name not in a.only:
            continue
        got = trajectory(path, a.steps, a.dir)
        ref_path = os.path.join(a.dir, f"{name}.npz")
        if a.mode == "record":
            np.savez(ref_path, **got)
            print(f"{name}: recorded {len(got) - 1} fields, t = {got['__time__'][0]:.6g}, {int(got['__time__'][1])} steps",
                  flush=True)
            continue
        ref = dict(np.load(ref_path))
        diff = sorted(k for k in set(ref) | set(got)
                      if k not in ref or k not in got or not np.array_equal(ref[k], got[k]))
        bad += bool(diff)
        print(f"{name}: {'bit-identical' if not diff else 'DIFFERS in ' + ', '.join(diff)} "
              f"({len(got) - 1} fields, {int(got['__time__'][1])} steps)", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
