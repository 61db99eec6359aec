"""Potential and mechanical energy of a run in a body acceleration (analysis.diagnostics), on a
synthetic free fall where E_k + E_p is exactly constant."""
from __future__ import annotations

import numpy as np
import xarray as xr
import yaml

from sphframe.analysis.diagnostics import MechanicalEnergy, PotentialEnergy

G = np.array([0.3, -2.0])


def _free_fall(terms):
    rng = np.random.default_rng(1)
    n, t = 30, np.linspace(0, 1.5, 7)
    x0, v0, m = rng.uniform(0, 1, (n, 2)), rng.normal(size=(n, 2)), rng.uniform(1, 2, n)
    x = x0 + v0 * t[:, None, None] + 0.5 * G * t[:, None, None] ** 2
    v = v0 + G * t[:, None, None]
    sc = {"sphframe": 1, "name": "fall", "domain": {"dim": 2}, "kernel": {"name": "quintic_spline", "h": 0.1},
          "particles": [{"group": "a", "initial_condition": {"name": "lattice"}}], "terms": terms}
    group = np.zeros(n, int)
    group[-5:] = 1  # the last five are a boundary's: left out
    return xr.Dataset({"x": (("time", "particle", "spatial"), x), "v": (("time", "particle", "spatial"), v),
                       "m": ("particle", m), "group": ("particle", group)}, coords={"time": t},
                      attrs={"scenario_yaml": yaml.safe_dump(sc)})


def test_potential_energy_of_a_free_fall():
    ds = _free_fall([{"name": "body_force", "acceleration": G.tolist()}])
    assert PotentialEnergy().available(ds)
    ep = PotentialEnergy().compute(ds).values
    fl = slice(0, 25)
    naive = -(ds["m"].values[fl] * (ds["x"].values[:, fl] @ G)).sum(axis=1)
    np.testing.assert_allclose(ep, naive, rtol=1e-14)
    em = MechanicalEnergy().compute(ds).values
    np.testing.assert_allclose(em, em[0], rtol=1e-13)  # conserved in free fall
    assert np.ptp(ep) > 1.0  # and the energy does move between the two


def test_no_body_acceleration_no_potential_energy():
    ds = _free_fall([{"name": "summation_density"}])
    assert not PotentialEnergy().available(ds) and not MechanicalEnergy().available(ds)
