"""``sphframe export``: VTK (.pvd + .vtu) and XDMF files read back with meshio equal the run's dataset.

The 2D run is a small Poiseuille channel (fluid and no-slip wall particles, 192 particles, 5 steps,
the same compiled loops as the bundled scenario); the 3D dataset is made in the writer's layout
(positions, a vector, a tensor, the group) so that no 3D scene has to be compiled.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from sphframe.cli.app import app
from sphframe.output.vtk import read_pvd

meshio = pytest.importorskip("meshio")

ROOT = pathlib.Path(__file__).resolve().parents[2]
POIS = ROOT / "scenarios" / "poiseuille_2d.yaml"
SMALL = ["particles.0.initial_condition.spacing=1e-4", "kernel.h=1e-4", "domain.bounds=[[0,1.2e-3],[0,1e-3]]",
         "particles.0.initial_condition.upper=[1.2e-3,1e-3]", "output.every=2e-6",
         "output.fields=[x,v,rho,p,m,dvdt]"]
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def run2d(tmp_path_factory):
    from sphframe.runner import run_scenario

    out = tmp_path_factory.mktemp("exp") / "chan.nc"
    run_scenario(str(POIS), output=str(out), overrides=SMALL, max_steps=5)
    return out


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    rng = np.random.default_rng(3)
    nt, n = 3, 17
    ds = xr.Dataset(
        {"x": (("time", "particle", "spatial"), rng.random((nt, n, 3))),
         "v": (("time", "particle", "spatial"), rng.standard_normal((nt, n, 3))),
         "S": (("time", "particle", "spatial", "spatial2"), rng.standard_normal((nt, n, 3, 3))),
         "rho": (("time", "particle"), 1 + rng.random((nt, n))),
         "m": (("particle",), rng.random(n)),
         "group": (("particle",), (np.arange(n) > 11).astype(np.int32)),
         "step": (("time",), np.arange(nt, dtype=np.int32)),
         "dt": (("time",), np.full(nt, 0.1))},
        coords={"time": [0.0, 0.25, 0.5], "particle": np.arange(n, dtype=np.int32),
                "spatial": np.arange(3, dtype=np.int32), "spatial2": np.arange(3, dtype=np.int32)})
    out = tmp_path_factory.mktemp("exp3") / "box.nc"
    ds.to_netcdf(out)
    return out


def _padded(a, dim):
    a = np.asarray(a)
    out = np.zeros((a.shape[0],) + (3,) * (a.ndim - 1))
    out[(slice(None),) + (slice(0, dim),) * (a.ndim - 1)] = a
    return out


def _check_frame(ds, k, points, pdata):
    dim = ds.sizes["spatial"]
    np.testing.assert_array_equal(points, _padded(ds["x"].isel(time=k).values, dim))
    names = {str(v) for v in ds.data_vars if "particle" in ds[v].dims and v != "x"}
    assert names <= set(pdata), (names, set(pdata))
    for name in names:
        da = ds[name].isel(time=k) if "time" in ds[name].dims else ds[name]
        want = _padded(da.values, dim) if "spatial" in da.dims else da.values
        got = np.asarray(pdata[name])
        np.testing.assert_array_equal(got.reshape(want.shape), want, err_msg=name)
    assert np.issubdtype(np.asarray(pdata["group"]).dtype, np.integer)


@pytest.mark.parametrize("which", ["run2d", "run3d"])
def test_vtu_frames_and_pvd_times_read_back_exactly(which, request, tmp_path):
    run = request.getfixturevalue(which)
    res = invoke("export", run, "--format", "vtu", "-o", tmp_path / "vtk")
    assert res.exit_code == 0, res.output
    ds = xr.open_dataset(run)
    entries = read_pvd(str(tmp_path / "vtk" / f"{run.stem}.pvd"))
    assert [t for t, _ in entries] == [float(t) for t in ds["time"].values]
    for k, (_, f) in enumerate(entries):
        mesh = meshio.read(f)
        _check_frame(ds, k, mesh.points, mesh.point_data)
        assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == ds.sizes["particle"]
    if which == "run2d":  # fluid and wall particles are told apart by the group field
        g = meshio.read(entries[0][1]).point_data["group"]
        assert set(np.unique(g)) == {0, 1}


@pytest.mark.parametrize("which", ["run2d", "run3d"])
def test_xdmf_reads_back_exactly(which, request, tmp_path):
    pytest.importorskip("h5py")
    run = request.getfixturevalue(which)
    res = invoke("export", run, "--format", "xdmf", "-o", tmp_path)
    assert res.exit_code == 0, res.output
    ds = xr.open_dataset(run)
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / f"{run.stem}.xdmf")) as r:
        points, _ = r.read_points_cells()
        np.testing.assert_array_equal(points, _padded(ds["x"].isel(time=0).values, ds.sizes["spatial"]))
        assert r.num_steps == ds.sizes["time"]
        for k in range(r.num_steps):
            t, pdata, _ = r.read_data(k)
            assert t == float(ds["time"][k])
            _check_frame(ds, k, pdata["x"], pdata)
            np.testing.assert_array_equal(pdata["displacement"], pdata["x"] - points)


def test_unknown_format_and_missing_meshio_are_user_errors(run3d, tmp_path, monkeypatch):
    res = invoke("export", run3d, "--format", "vtk9", "-o", tmp_path)
    assert res.exit_code == 2 and "vtu" in res.output and "xdmf" in res.output and "Traceback" not in res.output
    (tmp_path / "afile").write_text("x")
    res = invoke("export", run3d, "-o", tmp_path / "afile")
    assert res.exit_code == 2 and "afile" in res.output and "Traceback" not in res.output, res.output
    import builtins

    real = builtins.__import__

    def no_meshio(name, *a, **k):
        if name == "meshio":
            raise ImportError("no meshio")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_meshio)
    res = invoke("export", run3d, "-o", tmp_path)
    assert res.exit_code == 2 and "sphframe[vtk]" in res.output, res.output
