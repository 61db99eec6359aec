"""3D dam break with a box obstacle (SPHERIC test 2, Kleefsman et al. 2005; scenarios/dam_break_3d.yaml)
at dx = 0.1 m for 200 steps (t = 0.23 s): a loose bound, not a validation.  The front of the released
column moves towards the obstacle by less than the shallow-water (Ritter 1892) front
2 sqrt(g H) t, which bounds it from above, and by more than 0.15 times it at the end (measured: 0.27); no water leaves the tank through its walls (geometry walls,
free slip) or enters the obstacle."""
from __future__ import annotations

import pathlib

import numpy as np
import xarray as xr

ROOT = pathlib.Path(__file__).resolve().parents[2]
DB3 = ROOT / "scenarios" / "dam_break_3d.yaml"


def test_kleefsman_2005_dam_break_3d_front_and_containment(tmp_path):
    from sphframe.runner import run_scenario

    out = tmp_path / "db3.nc"
    run_scenario(str(DB3), output=str(out), overrides=["output.every=0.05"], max_steps=200)
    ds = xr.open_dataset(out)
    water = ds["group"].values == 0
    x = ds["x"].values[:, water]
    t = ds["time"].values
    assert t[-1] > 0.2
    H, g, dx = 0.5, 9.81, 0.1
    x0 = x[0, :, 0].min() - dx / 2  # the column's face on the lattice
    front = x0 - (x[:, :, 0].min(axis=1) - dx / 2)  # how far the front has moved towards the obstacle
    ritter = 2 * np.sqrt(g * H) * t
    assert 0.15 * ritter[-1] < front[-1] < ritter[-1], (front, ritter)
    assert np.all(front[1:] < ritter[1:]), (front, ritter)
    assert np.all(np.diff(front[1:]) > 0)  # the front advances
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([3.22, 1.0, 1.0])
    assert np.all(x >= lo - 0.5 * dx) and np.all(x[..., :2] <= hi[:2] + 0.5 * dx)
    olo, ohi = np.array([0.6635, 0.2985, 0.0]), np.array([0.8245, 0.7015, 0.161])
    assert not np.any(np.all((x > olo) & (x < ohi), axis=-1))
