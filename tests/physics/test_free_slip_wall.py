"""Free-slip walls (``no_slip_wall`` with ``condition: free_slip``, Adami, Hu & Adams 2012): a fluid sliding along
the walls keeps its velocity (no shear stress), while between no-slip walls it decelerates.

A channel periodic in x with walls on y (10 particles across, L = 1 mm, nu = 1e-6 m^2/s), the fluid
moving at u0 along x, no body force, for t = 0.1 s (tau = nu t / L^2 = 0.1, 80 steps).  Between no-slip
walls the exact mean velocity is u0 sum_n 8/(pi^2 (2n+1)^2) exp(-(2n+1)^2 pi^2 tau) = 0.302 u0 (measured
0.308 u0); along free-slip walls it stays u0 (measured to 3e-9).
"""
from __future__ import annotations

import pathlib

import numpy as np
import xarray as xr

ROOT = pathlib.Path(__file__).resolve().parents[2]
POIS = ROOT / "scenarios" / "poiseuille_2d.yaml"
U0 = 2.5e-5
SLIDE = ["particles.0.initial_condition.spacing=1e-4", "kernel.h=1e-4", "domain.bounds=[[0,1.2e-3],[0,1e-3]]",
         "particles.0.initial_condition.upper=[1.2e-3,1e-3]", f"particles.0.initial_condition.velocity=[{U0},0.0]",
         "terms.3.acceleration=[0.0,0.0]", "run.end_time=0.1", "output.every=0.05"]


def run(tmp_path, slip, name):
    from sphframe.runner import run_scenario

    sets = list(SLIDE) + ([f"boundaries.1.condition={slip}"] if slip else [])
    run_scenario(str(POIS), output=str(tmp_path / name), overrides=sets)
    ds = xr.open_dataset(tmp_path / name)
    return ds, ds["group"].values == 0


def test_free_slip_keeps_the_sliding_velocity_no_slip_slows_it(tmp_path):
    free, fl = run(tmp_path, "free_slip", "free.nc")
    vx = free["v"].isel(time=-1).values[fl, 0]
    assert np.abs(vx / U0 - 1).max() < 1e-3, vx / U0
    assert np.abs(free["v"].isel(time=-1).values[fl, 1]).max() < 1e-3 * U0
    noslip, fl = run(tmp_path, None, "noslip.nc")
    vx_n = noslip["v"].isel(time=-1).values[fl, 0]
    k = np.arange(50)
    exact = np.sum(8 / (np.pi ** 2 * (2 * k + 1) ** 2) * np.exp(-(2 * k + 1) ** 2 * np.pi ** 2 * 0.1))
    assert abs(vx_n.mean() / U0 - exact) < 0.05 * exact, (vx_n.mean() / U0, exact)
    y = noslip["x"].isel(time=-1).values[fl, 1]
    assert vx_n[np.argmin(y)] < 0.6 * U0  # the row next to the wall is held back most
    print(f"free slip: max |vx/u0 - 1| = {np.abs(vx / U0 - 1).max():.2e}; no slip: mean vx/u0 = "
          f"{vx_n.mean() / U0:.3f}, wall row {vx_n[np.argmin(y)] / U0:.3f}")


def test_default_is_no_slip_bit_for_bit(tmp_path):
    a, _ = run(tmp_path, None, "a.nc")
    b, _ = run(tmp_path, "no_slip", "b.nc")
    for f in ("x", "v", "rho", "p"):
        assert np.array_equal(a[f].values, b[f].values), f
