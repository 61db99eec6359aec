"""``sphframe plot`` of a 3D scene: a side view against the declared gravity, clipped in depth (a
slice through the middle by default, LO:HI, or the whole projection), on a synthetic 3D tank."""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml
from typer.testing import CliRunner

from sphframe.analysis.plot import default_view, depth_order, depth_range, parse_view
from sphframe.cli.app import app

pytest.importorskip("matplotlib")


def _tank(tmp_path, gravity=(0.0, 0.0, -1.0)):
    dp = 0.1
    ax = [np.arange(-0.05, 1.0, dp), np.arange(-0.05, 0.6, dp), np.arange(-0.05, 0.5, dp)]
    g = np.meshgrid(*ax, indexing="ij")
    x = np.stack([a.ravel() for a in g], axis=1)
    wall = (x < 0).any(axis=1)
    sc = {"sphframe": 1, "name": "tank3d", "domain": {"dim": 3},
          "particles": [{"group": "water", "initial_condition": {"name": "lattice"}}],
          "terms": [{"name": "body_force", "acceleration": list(gravity)}]}
    n = len(x)
    ds = xr.Dataset({"x": (("time", "particle", "spatial"), x[None]), "rho": (("time", "particle"), np.ones((1, n))),
                     "m": ("particle", np.full(n, dp ** 3)), "group": ("particle", wall.astype(np.int32))},
                    coords={"time": [0.0]}, attrs={"scenario_yaml": yaml.safe_dump(sc), "title": "tank3d"})
    ds["x"].attrs["units"] = "m"
    ds["rho"].attrs["units"] = "kg m-3"
    ds["group"].attrs["group_names"] = "water,wall"
    path = tmp_path / "tank3d.nc"
    ds.to_netcdf(path)
    return ds, path


def test_views_and_depth_clips(tmp_path):
    ds, _ = _tank(tmp_path)
    assert default_view(ds) == "xz"  # gravity along z: the side view
    assert parse_view("xz", 3) == (0, 2, 1) and parse_view("zy", 3) == (2, 1, 0)
    with pytest.raises(ValueError, match="views: xy, xz"):
        parse_view("xx", 3)
    lo, hi = depth_range(ds, 1, None)  # three spacings thick about the middle of y in [-0.05, 0.55]
    assert (lo, hi) == pytest.approx((0.25 - 0.15, 0.25 + 0.15))
    assert depth_range(ds, 1, "all") is None and depth_range(ds, 1, "0.1:0.2") == (0.1, 0.2)
    # far first: seen from +z onto xy (z ascending), from -y onto xz (y descending)
    x = np.array([[0, 0, 0.3], [0, 0.2, 0.1], [0, 0.1, 0.2]])
    np.testing.assert_array_equal(depth_order(x, 0, 1, 2), [1, 2, 0])
    np.testing.assert_array_equal(depth_order(x, 0, 2, 1), [1, 2, 0])
    np.testing.assert_array_equal(depth_order(x, 2, 0, 1), [0, 2, 1])
    ds2, _ = _tank(tmp_path, gravity=(-1.0, 0.0, 0.0))
    assert default_view(ds2) == "yx"


def test_plot_a_3d_run(tmp_path):
    _, path = _tank(tmp_path)
    for args in ([], ["--depth", "all"], ["--view", "xy", "--depth", "0:0.2"]):
        png = tmp_path / "p.png"
        res = CliRunner().invoke(app, ["plot", str(path), "-o", str(png), *args], catch_exceptions=False)
        assert res.exit_code == 0 and png.stat().st_size > 3000, res.output
        png.unlink()
    res = CliRunner().invoke(app, ["plot", str(path), "--probes", "-o", str(tmp_path / "q.png")])
    assert res.exit_code == 2 and "no probe series" in res.output
