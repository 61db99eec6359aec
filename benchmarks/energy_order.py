"""Observed order of the total-energy error of the 16 x 16 van der Waals drop (leapfrog, t = 1).

    python benchmarks/energy_order.py      # dt = 0.04, 0.02, 0.01, 0.005; about a minute on one core

tests/physics/test_melean_sigalotti_hasmy_2006.py::test_energy_error_converges_at_second_order
checks the (0.02, 0.01) pair.
"""
import pathlib

import numpy as np

from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[1]
SMALL = ["particles.0.initial_condition.n_per_side=16", "particles.0.initial_condition.side=11.25"]


def energy(sim):
    f = sim.fields
    return float(np.sum(0.5 * f["m"] * np.sum(f["v"] ** 2, axis=1)) + np.sum(f["m"] * f["U"]))


drifts = []
for dt in (0.04, 0.02, 0.01, 0.005):
    sim = build_from_file(ROOT / "scenarios" / "drop_formation.yaml", SMALL + [f"integrator.dt={dt}"])
    sim.initialise()
    e0 = energy(sim)
    sim.run(end_time=1.0)
    drifts.append(abs(energy(sim) - e0))
    print(f"dt = {dt}: |E(1) - E(0)| = {drifts[-1]:.6g}", flush=True)
d = np.array(drifts)
print("observed orders:", " ".join(f"{o:.2f}" for o in np.log2(d[:-1] / d[1:])))
