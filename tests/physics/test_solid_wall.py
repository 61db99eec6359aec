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


POIS = ROOT / "scenarios" / "poiseuille_2d.yaml"
U0 = 2.5e-5
SLIDE = ["particles.0.initial_condition.spacing=1e-4", "kernel.h=1e-4", "domain.bounds=[[0,1.2e-3],[0,1e-3]]",
         "particles.0.initial_condition.upper=[1.2e-3,1e-3]", f"particles.0.initial_condition.velocity=[{U0},0.0]",
         "terms.3.acceleration=[0.0,0.0]", "run.end_time=0.1", "output.every=0.05"]


def _slide(tmp_path, condition):
    """The sliding channel of test_free_slip_wall.py with the walls as geometry: two half-spaces."""
    from sphframe.runner import run_scenario

    wall = ("boundaries.1={name: solid_wall, condition: " + condition + ", region: {type: union, of: ["
            "{type: half_space, point: [0, 0], normal: [0, 1]}, {type: half_space, point: [0, 1e-3], normal: [0, -1]}]}}")
    out = tmp_path / f"{condition}.nc"
    run_scenario(str(POIS), output=str(out), overrides=SLIDE + [wall])
    ds = xr.open_dataset(out)
    return ds["v"].isel(time=-1).values[ds["group"].values == 0]


def test_solid_wall_free_slip_keeps_the_slide_no_slip_follows_the_series(tmp_path):
    """Free slip: the fluid slides on at u0; no slip: the mean velocity decays as the exact series
    u0 sum_n 8/(pi^2 (2n+1)^2) exp(-(2n+1)^2 pi^2 tau) = 0.302 u0 at tau = nu t / L^2 = 0.1."""
    v = _slide(tmp_path, "free_slip")
    assert np.abs(v[:, 0] / U0 - 1).max() < 1e-3
    assert np.abs(v[:, 1]).max() < 1e-3 * U0
    vn = _slide(tmp_path, "no_slip")
    k = np.arange(50)
    exact = np.sum(8 / (np.pi ** 2 * (2 * k + 1) ** 2) * np.exp(-(2 * k + 1) ** 2 * np.pi ** 2 * 0.1))
    assert abs(vn[:, 0].mean() / U0 - exact) < 0.05 * exact, (vn[:, 0].mean() / U0, exact)
