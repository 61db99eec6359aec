"""``sphframe plot --color FIELD``: every field of a run's dataset either gives a figure or exits 2 with the
list of valid fields; labels carry the units of the dataset; wall particles are drawn apart.

The run is a small Poiseuille channel (fluid + no-slip wall groups, 192 particles, 3 steps); a tensor
field (``S``) is added to a copy of it, in the writer's layout, to cover tensors without compiling a
viscous-stress scene.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from sphframe.analysis.plot import color_fields, color_values, wall_groups
from sphframe.cli.app import app

pytest.importorskip("matplotlib")

ROOT = pathlib.Path(__file__).resolve().parents[2]
POIS = ROOT / "scenarios" / "poiseuille_2d.yaml"
SMALL = ["particles.0.initial_condition.spacing=1e-4", "kernel.h=1e-4", "domain.bounds=[[0,1.2e-3],[0,1e-3]]",
         "particles.0.initial_condition.upper=[1.2e-3,1e-3]", "output.every=1e-6",
         "output.fields=[x,v,rho,p,m,dvdt,c]"]
runner = CliRunner()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from sphframe.runner import run_scenario

    d = tmp_path_factory.mktemp("plot")
    out = d / "chan.nc"
    run_scenario(str(POIS), output=str(out), overrides=SMALL, max_steps=3)
    ds = xr.load_dataset(out)
    rng = np.random.default_rng(0)
    ds["S"] = (("time", "particle", "spatial", "spatial2"), rng.standard_normal(ds["v"].shape + (2,)))
    ds["S"].attrs["units"] = "Pa"
    ds.to_netcdf(d / "chan_S.nc")
    return d / "chan_S.nc"


def test_every_field_gives_a_figure_or_exit_2_with_the_list(run, tmp_path):
    ds = xr.open_dataset(run)
    valid = color_fields(ds)
    assert {"x", "v", "rho", "p", "m", "dvdt", "c", "group", "S"} <= set(valid)
    for field in [str(v) for v in ds.variables]:
        png = tmp_path / f"{field}.png"
        res = runner.invoke(app, ["plot", str(run), "--color", field, "-o", str(png)], catch_exceptions=False)
        if field in valid:
            assert res.exit_code == 0, (field, res.output)
            assert png.stat().st_size > 1000
        else:  # dt, step, time, particle, spatial...
            assert res.exit_code == 2, (field, res.output)
            assert "Traceback" not in res.output and "rho" in res.output and "group" in res.output
            assert not png.exists()
    res = runner.invoke(app, ["plot", str(run), "--color", "nope", "-o", str(tmp_path / "n.png")])
    assert res.exit_code == 2 and "not in the file" in res.output


def test_vectors_by_magnitude_tensors_by_frobenius_norm_with_units(run):
    ds = xr.open_dataset(run)
    v, label = color_values(ds, "v", 2)
    np.testing.assert_allclose(v, np.linalg.norm(ds["v"].isel(time=2).values, axis=1))
    assert label == "|v| [m s-1]"
    s, label = color_values(ds, "S", 1)
    np.testing.assert_allclose(s, np.sqrt((ds["S"].isel(time=1).values ** 2).sum(axis=(1, 2))))
    assert label.startswith("|S|") and label.endswith("[Pa]")
    m, label = color_values(ds, "m", 0)  # static: written once
    np.testing.assert_array_equal(m, ds["m"].values)
    assert label == "m [kg]"
    with pytest.raises(ValueError, match="rho"):
        color_values(ds, "dt", 0)


def test_wall_particles_are_the_groups_no_particles_entry_made(run, tmp_path):
    ds = xr.open_dataset(run)
    assert ds["group"].attrs["group_names"] == "fluid,wall"
    assert wall_groups(ds) == [1]
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    from sphframe.analysis import plot as P

    saved = {}
    real_savefig = plt.Figure.savefig

    def grab(fig, *a, **k):
        saved["fig"] = fig
        return real_savefig(fig, *a, **k)

    plt.Figure.savefig = grab
    try:
        P.particles(ds, [float(ds.time[-1])], field="p", path=str(tmp_path / "w.png"))
    finally:
        plt.Figure.savefig = real_savefig
    fig = saved["fig"]
    ax = fig.axes[0]
    walls, fluid = ax.collections[0], ax.collections[1]
    nw = int((ds["group"].values == 1).sum())
    assert len(walls.get_offsets()) == nw and len(fluid.get_offsets()) == ds.sizes["particle"] - nw
    assert walls.get_sizes()[0] < fluid.get_sizes()[0]
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    assert fig.axes[-1].get_ylabel() == f"p [{ds['p'].attrs['units']}]" == "p [m-1 kg s-2]"  # colour bar
