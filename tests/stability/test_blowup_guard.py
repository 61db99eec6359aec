"""The blow-up guard: an unstable run stops with a message naming the step, the time, the particle
and the quantity; the last good frame is written; the exit code is non-zero; the file stays valid."""
import subprocess
import sys

import numpy as np
import xarray as xr


def test_fixed_step_above_the_stable_limit_is_caught(tg_small, tmp_path):
    # CFL limit ~ 0.25 h / c0 = 0.25 * 0.05 / 10 = 1.25e-3; ten times that blows up within a few steps
    out = tmp_path / "unstable.nc"
    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(tg_small), "-o", str(out), "-q",
                        "--set", "integrator.dt=0.0125", "--set", "run.end_time=10"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 3, r.stderr
    err = r.stderr
    assert "Traceback" not in err
    assert "step" in err and "t = " in err and "particle" in err
    assert any(q in err for q in ("non-finite x", "non-finite v", "non-finite rho", "non-positive density",
                                  "speed limit", "velocity scale", "collapsed"))
    ds = xr.open_dataset(out)
    assert ds.attrs["status"].startswith("failed")
    last = ds.isel(time=-1)
    assert np.isfinite(last["x"].values).all() and np.isfinite(last["v"].values).all()
    assert ds.sizes["time"] >= 2  # the initial frame and the last good one


def test_same_case_with_the_adaptive_step_runs(tg_small, tmp_path):
    out = tmp_path / "stable.nc"
    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(tg_small), "-o", str(out), "-q",
                        "--set", "run.end_time=0.1"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    ds = xr.open_dataset(out)
    assert ds.attrs["status"] == "complete"
    assert float(ds["time"][-1]) == 0.1
    assert np.isfinite(ds["v"].values).all()
    # the decay has started and nothing exploded
    vmax = np.sqrt((ds["v"] ** 2).sum("spatial")).max("particle").values
    assert vmax[-1] < vmax[0] and vmax[-1] > 0.5 * vmax[0]


def test_collapsing_time_step_is_caught(tg_small, tmp_path):
    out = tmp_path / "collapse.nc"
    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(tg_small), "-o", str(out), "-q",
                        "--set", "integrator.dt={cfl: 0.25, min: 0.01}", "--set", "run.end_time=1"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 3
    assert "collapsed" in r.stderr and "dt" in r.stderr
    assert xr.open_dataset(out).attrs["status"].startswith("failed")
