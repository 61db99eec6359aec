"""2D dam break (``scenarios/dam_break_2d.yaml``, H = 2L) against Martin & Moyce (1952): the surge front
Z = x_front/L against T = t sqrt(2g/L), at spacing L/10 (200 water particles, ~1200 steps to T = 3).

Loose bound: the simulated front is ahead of the measured one (as SPH and MPS fronts usually are: the
experiment's gate opening delays the start) by less than 0.35 L at every measured point up to T = 3,
and it moves (Z(T = 3) > 3).  The numbers, and the finer run, are in docs/engineering.md.
"""
from __future__ import annotations

import pathlib

import numpy as np
import xarray as xr

from sphframe.analysis.dam_break import MARTIN_MOYCE_A225, front_error, surge_front

ROOT = pathlib.Path(__file__).resolve().parents[2]
DB = ROOT / "scenarios" / "dam_break_2d.yaml"
SMALL = ["particles.0.initial_condition.spacing=0.1", "kernel.h=0.1", f"run.end_time={3 / np.sqrt(2)}",
         "output.every=0.02"]


def test_surge_front_follows_martin_moyce(tmp_path):
    from sphframe.runner import run_scenario

    run_scenario(str(DB), output=str(tmp_path / "db.nc"), overrides=SMALL)
    ds = xr.open_dataset(tmp_path / "db.nc")
    T, Z = surge_front(ds, L=1.0, g=1.0, dx=0.1)
    assert abs(Z[0] - 1.0) < 1e-12
    assert np.all(np.diff(Z) >= -1e-9)  # the front never retreats
    Te, err = front_error(T, Z, MARTIN_MOYCE_A225)
    assert len(Te) == 4, Te
    assert np.all(err > -0.1) and np.all(err < 0.35), err
    assert Z[-1] > 3.0
