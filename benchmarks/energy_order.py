"""Observed order of the total-energy error of a small van der Waals drop (leapfrog, fixed dt).

    python benchmarks/energy_order.py      # 16 x 16, t = 1, dt = 0.04, 0.02, 0.01, 0.005; about a minute on one core
    python benchmarks/energy_order.py --n 20 --end 20 --dts 0.04,0.02,0.01 --work dissipative,reversible
        # the artificial stress's work forms (docs/reproduction.md, "Energy of the artificial stress")

Prints |E(end) - E(0)| and the relative drift |E(end) - E(0)| / |E(0)| per dt (E = kinetic + internal),
and the observed orders between successive dt.  Without --work the scenario's own ``work`` is used.
tests/physics/test_melean_sigalotti_hasmy_2006.py::test_energy_error_converges_at_second_order
checks the (0.02, 0.01) pair of the first command.
"""
import argparse
import pathlib

import numpy as np

from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[1]


def energy(sim):
    f = sim.fields
    return float(np.sum(0.5 * f["m"] * np.sum(f["v"] ** 2, axis=1)) + np.sum(f["m"] * f["U"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=16, help="particles per side of the lattice (spacing 0.75)")
    ap.add_argument("--end", type=float, default=1.0, help="end time")
    ap.add_argument("--dts", default="0.04,0.02,0.01,0.005", help="comma-separated fixed time steps")
    ap.add_argument("--work", default="", help="comma-separated artificial_stress work forms (default: the scenario's)")
    a = ap.parse_args()
    small = [f"particles.0.initial_condition.n_per_side={a.n}", f"particles.0.initial_condition.side={0.75 * (a.n - 1)}"]
    for work in a.work.split(",") if a.work else [None]:
        drifts = []
        for dt in (float(x) for x in a.dts.split(",")):
            over = small + [f"integrator.dt={dt}"] + ([f"terms.4.work={work}"] if work else [])
            sim = build_from_file(ROOT / "scenarios" / "drop_formation.yaml", over)
            sim.initialise()
            e0 = energy(sim)
            sim.run(end_time=a.end)
            drifts.append(abs(energy(sim) - e0))
            print(f"{work or 'scenario work'}: dt = {dt}: |E({a.end:g}) - E(0)| = {drifts[-1]:.6g}, "
                  f"relative {drifts[-1] / abs(e0):.3g}", flush=True)
        d = np.array(drifts)
        print("observed orders:", " ".join(f"{o:.2f}" for o in np.log2(d[:-1] / d[1:])))


if __name__ == "__main__":
    main()
