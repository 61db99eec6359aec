"""Probes and gauges (sphframe.probes): the sampling functions against exact fields and a naive
double loop, the gauges on a hydrostatic tank against rho g H^2 / 2 and the fluid's weight, and the
series in the output dataset (schedule, restart continuation, forced frames)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from sphframe.errors import ScenarioError
from sphframe.output.reader import open_run
from sphframe.probes import sampling
from sphframe.probes.recorder import ProbeRecorder, probe_series
from sphframe.registry import default_registry
from sphframe.runner import run_scenario
from sphframe.scenario.build import build_from_file

H = 1.0  # water depth of the tank (g = 1, rho0 = 1)
TANK = {
    "sphframe": 1, "name": "tank",
    "domain": {"dim": 2, "bounds": [[0.0, 1.0], [0.0, 1.5]]},
    "boundaries": [{"name": "no_slip_wall", "axes": ["x", "y"]}],
    "particles": [{"group": "fluid", "initial_condition": {
        "name": "hydrostatic_lattice", "lower": [0.0, 0.0], "upper": [1.0, H], "spacing": 0.1, "density": 1.0,
        "gravity": 1.0}}],
    "kernel": {"name": "quintic_spline", "h": 0.1},
    "equation_of_state": {"name": "tait", "rho0": 1.0, "c0": 10.0, "gamma": 7.0},
    "terms": [{"name": "continuity_density"}, {"name": "pressure_gradient"}, {"name": "morris_viscosity", "nu": 0.01},
              {"name": "body_force", "acceleration": [0.0, -1.0]}],
    "integrator": {"name": "leapfrog", "dt": {"cfl": 0.25}},
    "run": {"end_time": 3.0},
    "output": {"every_steps": 5},
    "probes": {"every_steps": 2, "gauges": [
        {"name": "P1", "kind": "point", "position": [0.5, 0.25]},
        {"name": "H1", "kind": "height", "position": [0.5, 0.0]},
        {"name": "front", "kind": "front", "group": "fluid", "axis": 0,
         "reference": {"data": "martin_moyce_1952", "length": 1.0, "gravity": 1.0}},
        # the left wall with its corner rows (the corner's particles push on the fluid too)
        {"name": "left", "kind": "force", "group": "wall", "lower": [-1.0, -1.0], "upper": [0.0, 1.5],
         "viscous": False},
        {"name": "walls", "kind": "force", "group": "wall", "centre": [0.5, 0.5]}]},
}


class _Kernel:
    """The quintic spline of the registry at h."""

    def __new__(cls, h):
        k = default_registry().get("kernel", "quintic_spline")
        return k(k.Params(h=h))


def _lattice(lo, hi, dp):
    ax = [np.arange(a + dp / 2, b, dp) for a, b in zip(lo, hi)]
    g = np.meshgrid(*ax, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


# -- the sampling functions ----------------------------------------------------------------------------
def test_shepard_interpolation_reproduces_a_linear_field():
    dp = 0.1
    x = _lattice((0, 0), (2, 2), dp)
    m, rho = np.full(len(x), dp * dp), np.ones(len(x))
    f = 3.0 + 2.0 * x[:, 0] - 5.0 * x[:, 1]
    k = _Kernel(dp)
    # at points of the lattice's symmetry (nodes, cell centres, edge midpoints) inside: exact
    pts = np.array([[1.0, 1.0], [0.85, 1.15], [1.0, 0.95]])
    got = sampling.interpolate(pts, x, m, rho, f, k)
    np.testing.assert_allclose(got, 3.0 + 2.0 * pts[:, 0] - 5.0 * pts[:, 1], rtol=0, atol=1e-12)
    # near the free surface (the lattice ends at y = 2) Shepard keeps a constant exact, the plain sum does not
    top = np.array([[1.0, 1.97]])
    assert sampling.interpolate(top, x, m, rho, np.full(len(x), 4.0), k)[0] == pytest.approx(4.0, rel=1e-13)
    assert sampling.interpolate(top, x, m, rho, np.full(len(x), 4.0), k, shepard=False)[0] < 3.0
    # vectors too, and no neighbour gives NaN
    v = np.stack([f, -2 * f], axis=1)
    fe = 3.0 + 2.0 * pts[:, 0] - 5.0 * pts[:, 1]
    np.testing.assert_allclose(sampling.interpolate(pts, x, m, rho, v, k), np.stack([fe, -2 * fe], axis=1), atol=1e-12)
    assert np.isnan(sampling.interpolate([[9.0, 9.0]], x, m, rho, f, k)[0])


def test_surface_height_of_a_column():
    dp = 0.05
    for depth in (0.6, 1.0):
        x = _lattice((0, 0), (1, depth), dp)
        k = _Kernel(dp)
        z = sampling.surface_height([0.5, 0.0], 2.0, 1, x, np.full(len(x), dp * dp), np.ones(len(x)), k)
        assert abs(z - depth) < 0.01 * dp
    assert sampling.surface_height([5.0, 0.0], 2.0, 1, x, np.full(len(x), dp * dp), np.ones(len(x)), k) == 0.0


def test_surface_height_column_ignores_water_thrown_over_the_gauge():
    """A layer 0.6 deep under a slab of airborne water from 1.2 to 1.4: 'highest' sees the slab's top,
    'column' the layer's; with no gap the two agree; a dry foot gives the base; a line filled to its top
    gives the top."""
    dp = 0.05
    k = _Kernel(dp)
    layer, slab = _lattice((0, 0), (1, 0.6), dp), _lattice((0, 1.2), (1, 1.4), dp)
    x = np.concatenate([layer, slab])
    m, rho = np.full(len(x), dp * dp), np.ones(len(x))

    def height(x, surface, base=(0.5, 0.0), top=2.0):
        return sampling.surface_height(list(base), top, 1, x, m[:len(x)], rho[:len(x)], k, surface=surface)

    assert abs(height(x, "highest") - 1.4) < 0.01 * dp
    assert abs(height(x, "column") - 0.6) < 0.01 * dp
    joined = _lattice((0, 0), (1, 1.4), dp)
    m, rho = np.full(len(joined), dp * dp), np.ones(len(joined))
    assert height(joined, "column") == pytest.approx(height(joined, "highest"), abs=1e-12)
    assert abs(height(joined, "column") - 1.4) < 0.01 * dp
    # the foot of the line above the layer is dry: the column is empty
    assert height(joined, "column", base=(0.5, 1.6)) == 1.6
    # the foot on a floor below the water (the sum there < 1/2): the column still stands on it
    assert height(joined, "column", base=(0.5, -0.5 * dp)) == pytest.approx(height(joined, "highest"), abs=1e-12)
    # only airborne water, more than the kernel's support above the foot: no column ('highest' sees the slab)
    m, rho = np.full(len(slab), dp * dp), np.ones(len(slab))
    assert height(slab, "column") == 0.0 and abs(height(slab, "highest") - 1.4) < 0.01 * dp
    m, rho = np.full(len(joined), dp * dp), np.ones(len(joined))
    # a line inside the water up to its top: the top
    assert height(joined, "column", top=1.0) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError, match="surface"):
        height(joined, "lowest")


def test_surface_height_on_a_wall_needs_the_quarter_threshold():
    """On the wall that bounds a column (the line x = 0, the fluid only at x > 0) the kernel sum is 1/2 in the bulk
    and 1/4 at the surface's corner: threshold 1/4 (sphframe.analysis.dam_break.WALL_THRESHOLD) gives the column's
    height, 1/2 lies ~2 spacings low."""
    from sphframe.analysis.dam_break import WALL_THRESHOLD

    dp = 0.05
    x = _lattice((0, 0), (1, 2), dp)
    m, rho, k = np.full(len(x), dp * dp), np.ones(len(x)), _Kernel(dp)
    assert abs(sampling.surface_height([0.0, 0.0], 3.0, 1, x, m, rho, k, WALL_THRESHOLD) - 2.0) < 0.01 * dp
    assert sampling.surface_height([0.0, 0.0], 3.0, 1, x, m, rho, k, 0.5) < 2.0 - dp


def test_residual_height_references_agree_and_scale():
    """The two bundled digitisations of Martin & Moyce's n^2 = 2 residual height (Ocellaris' table; Koshizuka &
    Oka's figure via SmoothedParticles.jl, in t sqrt(2g/a) turned into tau = t sqrt(g/a)) agree within 0.015 in
    eta: a wrong time scaling of either (a factor sqrt 2) moves them apart by ~0.1; to_scene gives t = tau
    sqrt(L/g) and h = 2 L eta."""
    from sphframe.probes.references import REFERENCES, residual_height

    mm, ko = residual_height("martin_moyce_1952"), residual_height("koshizuka_oka_1996")
    assert mm.shape == (17, 2) and ko.shape == (7, 2)
    assert np.all(np.diff(mm[:, 0]) > 0) and np.all(np.diff(mm[:, 1]) < 0)
    assert np.max(np.abs(np.interp(ko[:, 0], mm[:, 0], mm[:, 1]) - ko[:, 1])) < 0.015
    assert np.max(np.abs(np.interp(ko[:, 0] * np.sqrt(2), mm[:, 0], mm[:, 1]) - ko[:, 1])) > 0.08
    t, h = REFERENCES["martin_moyce_1952_height"].to_scene(length=0.7, gravity=2.8)
    np.testing.assert_allclose(t, mm[:, 0] * 0.5, rtol=1e-15)  # sqrt(L/g) = 1/2
    np.testing.assert_allclose(h, mm[:, 1] * 1.4, rtol=1e-15)  # 2L eta
    with pytest.raises(ValueError, match="martin_moyce_1952"):
        residual_height("lobovsky")


def test_bundled_tables_are_read_once_and_handed_out_as_copies():
    """The reference loaders read each bundled file once per process; what a caller changes in what it got does not
    reach the next caller."""
    from sphframe.probes import references

    first = references.lobovsky2014()
    misses = references._read_table.cache_info().misses
    first["median"][:] = -1.0
    second = references.lobovsky2014()
    assert references._read_table.cache_info().misses == misses
    assert np.all(second["median"] > -1.0)
    assert references.lobovsky2014_digitised()[1][0] is not references.lobovsky2014_digitised()[1][0]


def _naive_force(x, v, m, rho, p, body, fluid, kernel, nu, eta, c):
    """A double loop over the pairs: the force of the fluid on each body particle, then F and M."""
    F, M = np.zeros(2), 0.0
    for j in body:
        fj = np.zeros(2)
        for i in fluid:
            d = x[i] - x[j]
            r = np.hypot(*d)
            if r == 0 or r >= kernel.support:
                continue
            g = kernel.dwdr(np.array([r]), 2)[0] / r * d
            f = -m[i] * m[j] * (p[i] / rho[i] ** 2 + p[j] / rho[j] ** 2) * g
            f += m[i] * m[j] * nu * (rho[i] + rho[j]) / (rho[i] * rho[j]) * (d @ g) / (r * r + (eta * kernel.h) ** 2) \
                * (v[i] - v[j])
            fj -= f
        F += fj
        M += (x[j, 0] - c[0]) * fj[1] - (x[j, 1] - c[1]) * fj[0]
    return F, M


def test_pair_force_against_a_naive_double_loop_and_newtons_third_law():
    rng = np.random.default_rng(3)
    dp = 0.1
    x = _lattice((0, 0), (1, 1), dp) + rng.uniform(-0.02, 0.02, (100, 2))
    n = len(x)
    v, m = rng.normal(size=(n, 2)), rng.uniform(0.9, 1.1, n) * dp * dp
    rho, p = rng.uniform(0.95, 1.05, n), rng.uniform(0, 1, n)
    body = np.flatnonzero(x[:, 0] < 0.3)
    fluid = np.flatnonzero(x[:, 0] >= 0.3)
    k = _Kernel(dp)
    F, M = sampling.pair_force(x, v, m, rho, p, body, fluid, k, nu=0.05, eta=0.1, centre=[0.2, 0.4])
    Fn, Mn = _naive_force(x, v, m, rho, p, body, fluid, k, 0.05, 0.1, [0.2, 0.4])
    np.testing.assert_allclose(F, Fn, rtol=1e-12)
    assert M[0] == pytest.approx(Mn, rel=1e-12)
    # the pair forces are antisymmetric: the body's force on the fluid is minus the fluid's on the body
    Fb, _ = sampling.pair_force(x, v, m, rho, p, fluid, body, k, nu=0.05, eta=0.1)
    np.testing.assert_allclose(Fb, -F, rtol=1e-12, atol=1e-15)


# -- the gauges on a hydrostatic tank ------------------------------------------------------------------
@pytest.fixture(scope="module")
def tank(tmp_path_factory):
    d = tmp_path_factory.mktemp("tank")
    path = d / "tank.yaml"
    path.write_text(yaml.safe_dump(TANK, sort_keys=False))
    return d, path


def test_gauges_on_a_hydrostatic_tank(tank):
    _, path = tank
    sim = build_from_file(str(path))
    sim.initialise()  # the walls' pressures are extrapolated in the first evaluation
    rec = ProbeRecorder(sim)
    out = rec.measure(sim)
    # pressure p = rho0 g (H - y) at a point of lattice symmetry: exact with Shepard
    assert out["probe_P1_p"] == pytest.approx(H - 0.25, rel=1e-12)
    np.testing.assert_array_equal(out["probe_P1_v"], [0.0, 0.0])
    assert abs(out["probe_H1_height"] - H) < 1e-3 * H
    assert out["probe_front_front"] == pytest.approx(1.0, rel=1e-12)  # the column's right face
    # the hydrostatic force on the left wall per unit width: rho0 g H^2 / 2, pushing it outwards
    assert out["probe_left_force"][0] == pytest.approx(-0.5 * H * H, rel=5e-3)
    # momentum balance: at rest the walls carry the fluid's whole weight, and nothing sideways
    weight = float(sim.fields["m"][rec._fluid].sum())
    assert out["probe_walls_force"][1] == pytest.approx(-weight, rel=1e-2)
    assert abs(out["probe_walls_force"][0]) < 1e-12 and abs(out["probe_walls_moment"]) < 1e-12


def test_a_height_gauge_on_a_wall_with_the_bulk_threshold_is_warned(tmp_path):
    """A height gauge along the left wall (x = 0, the fluid on one side) with the default threshold 1/2 gets one
    ScenarioWarning naming its YAML path and the threshold to give; with 1/4, or in the middle of the tank, none."""
    import warnings

    from sphframe.errors import ScenarioWarning

    sc = yaml.safe_load(yaml.safe_dump(TANK))
    sc["probes"]["gauges"] = [{"name": "mid", "kind": "height", "position": [0.5, 0.0]},
                              {"name": "wall", "kind": "height", "position": [0.0, 0.0]},
                              {"name": "wall_q", "kind": "height", "position": [0.0, 0.0], "threshold": 0.25}]
    p = tmp_path / "wall.yaml"
    p.write_text(yaml.safe_dump(sc))
    sim = build_from_file(str(p))  # the tank's terms: the compiled loops come from the cache
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ProbeRecorder(sim)
    mine = [w for w in caught if issubclass(w.category, ScenarioWarning)]
    assert len(mine) == 1, [str(w.message) for w in caught]
    msg = str(mine[0].message)
    assert msg.startswith("probes.gauges[1]: height gauge 'wall'") and "threshold: 0.25" in msg


def test_a_probe_naming_an_unknown_group_is_refused_before_any_file(tank, tmp_path):
    bad = yaml.safe_load(yaml.safe_dump(TANK))
    bad["probes"]["gauges"][3]["group"] = "walls"
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ScenarioError) as e:
        run_scenario(str(p), output=str(tmp_path / "bad.nc"), max_steps=1)
    assert e.value.path == "probes.gauges[3].group" and "fluid, wall" in str(e.value)
    assert not (tmp_path / "bad.nc").exists()
    from typer.testing import CliRunner

    from sphframe.cli.app import app

    res = CliRunner().invoke(app, ["validate", str(p), "--compile"])  # validate --compile says so too
    assert res.exit_code == 2 and "probes.gauges[3].group" in res.output and "Traceback" not in res.output



def test_a_mistyped_gauge_key_is_named_at_its_yaml_path_without_the_union_tag(tmp_path):
    """A gauge is a tagged union on ``kind``; the error's path is the YAML path (no ``.height.`` in it)."""
    from sphframe.scenario.load import validate

    bad = yaml.safe_load(yaml.safe_dump(TANK))
    g = bad["probes"]["gauges"]
    k = next(i for i, x in enumerate(g) if x["kind"] == "height")
    g[k]["positon"] = g[k].pop("position")
    with pytest.raises(ScenarioError) as e:
        validate(bad)
    assert e.value.path == f"probes.gauges[{k}].position"
    assert f"probes.gauges[{k}].positon: unknown key 'positon'" in str(e.value) and ".height." not in str(e.value)

# -- the series in the dataset --------------------------------------------------------------------------
def _series(path):
    ds = open_run(str(path))
    try:
        return probe_series(ds).load(), ds["step"].values.copy()
    finally:
        ds.close()


@pytest.fixture(scope="module")
def tank_run(tank):
    d, path = tank
    run_scenario(str(path), output=str(d / "whole.nc"), max_steps=12)
    return d / "whole.nc"


@pytest.mark.parametrize("every", [0.01, 0.005, 0.25, 3.0])
def test_the_sample_schedule_takes_one_sample_per_multiple(every):
    """Steps that land just below, on and just above each multiple of ``every`` (within and beyond the schedule's
    tolerance, 1e-9 of ``every``; 1e-9 absolute was once the recorder's, which for every < 1 fired twice at one
    multiple): sampling whenever ``sample_due``, then moving on with ``next_sample_time``, takes exactly one sample
    per multiple, at the first step at or after it."""
    tol = sampling.SCHEDULE_TOL * every
    offsets = [-0.5 * tol, -2.0 * tol, 0.0, 0.3 * tol, 1e-3 * every]
    for off in offsets:
        times = sorted({0.0, *[k * every + off for k in range(1, 40)], *[(k + 0.5) * every for k in range(40)]})
        nxt, taken = sampling.next_sample_time(0.0, every), []
        for t in times[1:]:
            if sampling.sample_due(t, nxt, every):
                taken.append(t)
                new = sampling.next_sample_time(t, every)
                assert new > nxt, (off, t)
                nxt = new
        multiples = np.floor(np.asarray(taken) / every + 1e-9)  # the multiple each sample answers
        np.testing.assert_array_equal(multiples, np.arange(1, len(taken) + 1), err_msg=str(off))
        assert len(taken) >= 39
        # the schedule object the recorder and the study observers use takes the same samples
        sched = sampling.SampleSchedule.after(0.0, every)
        assert [t for t in times[1:] if sched.due(t)] == taken


def test_series_schedule_and_restart_continuation(tank, tank_run, tmp_path):
    _, path = tank
    split = tmp_path / "split.nc"
    ts, frames = _series(tank_run)
    np.testing.assert_array_equal(frames, [0, 5, 10, 12])
    np.testing.assert_array_equal(ts["probe_step"].values, np.arange(0, 13, 2))
    assert ts["left_force"].dims == ("probe_time", "spatial") and ts["P1_p"].attrs["units"] == "1"
    assert np.all(np.isfinite(ts["H1_height"].values))
    # 7 steps, then a restart appending to the same file: the series continues as if never stopped
    run_scenario(str(path), output=str(split), max_steps=7)
    run_scenario(str(path), restart=str(split), max_steps=5)
    ts2, frames2 = _series(split)
    np.testing.assert_array_equal(ts2["probe_step"].values, ts["probe_step"].values)
    for name in ts.data_vars:
        np.testing.assert_array_equal(ts2[name].values, ts[name].values, err_msg=name)


def test_a_full_buffer_forces_a_frame_and_loses_no_sample(tank, tmp_path):
    _, path = tank
    sc = yaml.safe_load(path.read_text())
    sc["output"] = {"every": 100.0}  # frames far apart in time
    sc["probes"] = {"every_steps": 1, "buffer": 3, "gauges": [{"name": "H1", "kind": "height", "position": [0.5, 0]}]}
    p = tmp_path / "forced.yaml"
    p.write_text(yaml.safe_dump(sc))
    run_scenario(str(p), output=str(tmp_path / "forced.nc"), max_steps=7)
    ts, frames = _series(tmp_path / "forced.nc")
    np.testing.assert_array_equal(frames, [0, 3, 6, 7])  # records of (0), (1, 2, 3) forced, (4, 5, 6) forced, (7)
    np.testing.assert_array_equal(ts["probe_step"].values, np.arange(8))


def test_the_schema_covers_the_probes():
    from sphframe.scenario.schema import scenario_model

    s = scenario_model(default_registry()).model_json_schema()
    names = set(s.get("$defs", {}))
    assert {"Probes", "PointProbe", "HeightGauge", "ForceGauge", "FrontGauge"} <= names


# -- analyze and plot of any scene ---------------------------------------------------------------------
def test_analyze_a_tank_shows_potential_energy_and_the_probes_not_drop_metrics(tank_run, tmp_path):
    from typer.testing import CliRunner

    from sphframe.cli.app import app

    out = tmp_path / "ts.nc"
    res = CliRunner().invoke(app, ["analyze", str(tank_run), "-o", str(out)], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    head = res.stdout.splitlines()[0].split()
    assert "E_pot" in head and "E_mech" in head and "R_eq" not in head and "rho_c" not in head, head
    assert "probe series: 7 samples" in res.stdout and "left_force[x]" in res.stdout
    import xarray as xr

    with xr.open_dataset(out) as ts, open_run(str(tank_run)) as ds:
        # E_p = -sum_fluid m g.x with g = (0, -1): sum m y over the fluid, per frame
        fl = ds["group"].values == 0
        naive = (ds["m"].values[fl] * ds["x"].values[:, fl, 1]).sum(axis=1)
        np.testing.assert_allclose(ts["potential_energy"].values, naive, rtol=1e-13)
        assert ts["left_force"].shape == (7, 2)


def test_plot_probes_with_the_reference_and_refusals(tank_run, tmp_path):
    pytest.importorskip("matplotlib")
    from typer.testing import CliRunner

    from sphframe.cli.app import app
    from sphframe.probes.references import MARTIN_MOYCE_A225, REFERENCES

    png = tmp_path / "probes.png"
    res = CliRunner().invoke(app, ["plot", str(tank_run), "--probes", "-o", str(png)], catch_exceptions=False)
    assert res.exit_code == 0 and png.stat().st_size > 5000, res.output
    # the references in the scene's units: t = T / sqrt(2 g / L), x = Z L
    t, x = REFERENCES["martin_moyce_1952"].to_scene(2.0, 9.81)
    np.testing.assert_allclose(t, MARTIN_MOYCE_A225[:, 0] / np.sqrt(2 * 9.81 / 2.0), rtol=1e-15)
    np.testing.assert_allclose(x, 2.0 * MARTIN_MOYCE_A225[:, 1], rtol=1e-15)
    t, x = REFERENCES["koshizuka_oka_1996"].to_scene(0.146, 9.81)
    assert (t[0], x[0]) == (0.0, 0.146) and t[-1] == pytest.approx(3.096 / np.sqrt(2 * 9.81 / 0.146), rel=1e-15)
    for args, opt in ((["--view", "xq"], "--view"), (["--depth", "1:0"], "--depth"), (["--depth", "a"], "--depth")):
        res = CliRunner().invoke(app, ["plot", str(tank_run), *args, "-o", str(tmp_path / "bad.png")])
        assert res.exit_code == 2 and opt in res.output and "Traceback" not in res.output, res.output
    assert not (tmp_path / "bad.png").exists()


def test_a_dense_reference_is_drawn_as_a_line_and_a_sparse_one_as_markers(tmp_path):
    """The SPHERIC gauges' 1200 block means drawn as markers merged into a band; now a thin line."""
    plt = pytest.importorskip("matplotlib.pyplot")
    from sphframe.analysis.plot import REFERENCE_MARKERS, reference_style
    from sphframe.probes.references import REFERENCES

    fig, ax = plt.subplots()
    for key in ("spheric_test2_H1", "martin_moyce_1952"):
        t, v = REFERENCES[key].to_scene(1.0, 9.81)
        (line,) = ax.plot(t, v, **reference_style(len(t), "s"))
        dense = len(t) > REFERENCE_MARKERS
        assert (line.get_linestyle() == "-") == dense and (line.get_marker() == "s") == (not dense), key
        assert dense == ("spheric" in key), (key, len(t))
    plt.close(fig)
