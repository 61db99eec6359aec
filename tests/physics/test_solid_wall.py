"""Walls of any shape (``solid_wall``, Adami, Hu & Adams 2012 generalised, with normals): the
hydrostatic tank in 2D (a box container given as geometry) and 3D (a cylindrical tank), and the
prescribed motions against their exact kinematics.

Hydrostatic tank (Adami et al. 2012, sec. 4.1): water of depth H at rest under gravity g; exact
p = rho0 g (H - z), v = 0.  Measured: the least-squares line p = p0 + s z through the fluid particles'
pressures (p0 is the bottom pressure, exact rho0 g H, s exact -rho0 g) and the rms deviation from
the exact profile, relative to rho0 g H, after the start (t >= 0.5 sqrt(H/g)); numbers in
docs/engineering.md.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
import xarray as xr

ROOT = pathlib.Path(__file__).resolve().parents[2]
TANK2 = ROOT / "scenarios" / "hydrostatic_tank_solid_2d.yaml"
TANK3 = ROOT / "scenarios" / "hydrostatic_tank_solid_3d.yaml"


def hydrostatic_errors(path):
    """Per frame: time, |p0 - 1|, |s + 1|, rms |p - (1 - z)| and max |v| over the fluid (rho0 = g = H = 1)."""
    ds = xr.open_dataset(path)
    fl = ds["group"].values == 0
    x, p, v = ds["x"].values[:, fl], ds["p"].values[:, fl], ds["v"].values[:, fl]
    z = x[..., -1]
    rows = []
    for k in range(len(ds["time"])):
        A = np.stack([np.ones_like(z[k]), z[k]], axis=1)
        p0, s = np.linalg.lstsq(A, p[k], rcond=None)[0]
        rows.append((abs(p0 - 1.0), abs(s + 1.0), np.sqrt(np.mean((p[k] - (1.0 - z[k])) ** 2)),
                     np.abs(v[k]).max()))
    return ds["time"].values, np.array(rows)


def _check(t, e, settle=0.5):
    late = t >= settle
    assert late.sum() >= 3
    assert e[late, 0].max() < 0.01, e[late, 0]   # bottom pressure within 1 % of rho0 g H
    assert e[late, 1].max() < 0.02, e[late, 1]   # the gradient within 2 % of rho0 g
    assert e[late, 2].max() < 0.01, e[late, 2]   # rms within 1 % of rho0 g H
    assert e[late, 3].max() < 0.01, e[late, 3]   # at rest: |v| < 0.01 sqrt(g H)


def test_adami_2012_hydrostatic_tank_2d_geometry_walls(tmp_path):
    from sphframe.runner import run_scenario

    out = tmp_path / "t2.nc"
    run_scenario(str(TANK2), output=str(out), overrides=[
        "particles.0.initial_condition.spacing=0.1", "kernel.h=0.1", "output.every=0.1", "run.end_time=2.0"])
    _check(*hydrostatic_errors(out))


@pytest.mark.slow
def test_adami_2012_hydrostatic_tank_3d_cylinder(tmp_path):
    from sphframe.runner import run_scenario

    out = tmp_path / "t3.nc"
    run_scenario(str(TANK3), output=str(out))
    _check(*hydrostatic_errors(out))
