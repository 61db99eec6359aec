"""Meleán, Sigalotti & Hasmy (2006): viscous, heat-conducting van der Waals drops.

Shortened versions of the seed's cases that still show the effects; the full-size runs are the
documented commands in docs/reproduction.md.
"""
import pathlib

import numpy as np
import pytest
import xarray as xr

import sphframe.analysis.accessor  # noqa: F401
from sphframe.analysis import drops
from sphframe.output.writer import FrameWriter
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
DROP = ROOT / "scenarios" / "drop_formation.yaml"
UNCORRECTED = ROOT / "scenarios" / "drop_formation_uncorrected.yaml"
SMALL = ["particles.0.initial_condition.n_per_side=16", "particles.0.initial_condition.side=11.25"]


def _run(path, overrides, steps, out=None, every=None):
    sim = build_from_file(path, overrides)
    writer = None
    if out is not None:
        writer = FrameWriter(out, sim)
    sim.run(max_steps=steps, end_time=1e9, writer=writer)
    return sim


def test_seed_schedule_fuses_the_physics_into_three_neighbour_loops():
    sim = build_from_file(DROP, SMALL)
    names = [lp.op_names for lp in sim.loops]
    assert names == [["summation_density", "vdw_cohesion", "van_der_waals"],
                     ["velocity_gradient", "heat_flux", "stress_tensor", "artificial_stress_tensor"],
                     ["stress_divergence", "heat_flux_divergence", "artificial_stress_force"]]
    assert [lp.cutoff for lp in sim.loops] == [6.0, 3.0, 3.0]
    assert sim.evolved == [("v", "dvdt"), ("U", "dUdt")]


def test_conservation_without_thermostat(tmp_path):
    """Mass, linear and angular momentum to round-off; total energy to 1e-5 over 300 steps (dt = 0.01)."""
    out = tmp_path / "c.nc"
    sim = _run(DROP, SMALL + ["integrator.dt=0.01", "output={every_steps: 50}"], 300, out)
    ts = xr.open_dataset(out).sph.time_series()
    f = sim.fields
    scale_p = np.sum(f["m"][:, None] * np.abs(f["v"]))
    assert scale_p > 1.0, "the drop did not move at all"
    assert np.abs(ts["momentum"].values).max() < 1e-12 * scale_p * 1e3
    r = f["x"] - drops.centre_of_mass(f["x"], f["m"])
    scale_l = np.sum(f["m"] * np.linalg.norm(r, axis=1) * np.linalg.norm(f["v"], axis=1))
    assert np.abs(ts["angular_momentum"].values).max() < 1e-10 * scale_l
    e = ts["total_energy"].values
    assert abs(e[-1] - e[0]) / abs(e[0]) < 1e-5
    assert abs(e[-1] - e[0]) < 1e-3 * ts["kinetic_energy"].values.max()
    # the drop heats as it condenses (no thermostat)
    assert ts["mean_temperature"].values[-1] > 0.25


def test_energy_error_converges_at_second_order():
    """The leapfrog is second order, so is the energy error at t = 1.  Measured on this 16 x 16 drop
    (dt = 0.04, 0.02, 0.01, 0.005: observed orders 2.25, 2.14, 2.08, approaching 2 from above;
    benchmarks/energy_order.py), the (0.02, 0.01) pair gives 2.14: 2 +- 0.1 would fail
    at order 1.9 or 2.1 (first order, 1.6, fails by far); the bounds leave 0.04 above the measurement
    and 0.24 below it."""
    drifts = []
    for dt in (0.02, 0.01):
        sim = build_from_file(DROP, SMALL + [f"integrator.dt={dt}"])
        sim.initialise()
        e0 = _energy(sim)
        sim.run(end_time=1.0)
        drifts.append(abs(_energy(sim) - e0))
    order = np.log2(drifts[0] / drifts[1])
    assert 1.9 <= order <= 2.2, (order, drifts)


def _energy(sim):
    f = sim.fields
    return float(np.sum(0.5 * f["m"] * np.sum(f["v"] ** 2, axis=1)) + np.sum(f["m"] * f["U"]))


def test_thermostat_holds_the_temperature():
    sim = _run(DROP, SMALL + ["integrator.dt=0.01", "terms.5={name: thermostat, temperature: 0.2}"], 100)
    T = sim.eos.T_of(sim.fields["rho_lr"], sim.fields["U"])
    assert abs(np.sum(sim.fields["m"] * T) / sim.fields["m"].sum() - 0.2) < 1e-10
    assert "term:thermostat" in sim.compiled_terms


LUCY = ["kernel={name: lucy, h: 3.0}", "terms.1.smoothing_length=6.0", "integrator.dt={cfl: 0.1, force: 0.1}"]


def test_seed_kernel_keeps_the_bulk_unpaired_where_lucys_pairs():
    """24 x 24 lattice to t = 20 (full size: docs/reproduction.md, "Bulk pairing").  The seed scenario
    (Wendland C2, support 3) has no pair closer than dp/2; the former Lucy set-up (same support) pairs
    up with the artificial stress on (measured 7 % of the particles), and without it clusters (Seed
    Fig. 1a: clustering index 0.29 measured, vs 0.05 with the seed scenario)."""
    small = ["particles.0.initial_condition.n_per_side=24", "particles.0.initial_condition.side=17.25"]
    h = {}
    for label, path, ov in (("seed", DROP, []), ("lucy", DROP, LUCY + ["terms.4.work=reversible"]),
                            ("lucy uncorrected", UNCORRECTED, LUCY)):
        sim = build_from_file(path, small + ov)
        sim.run(end_time=20.0)
        f = sim.fields
        h[label] = drops.bulk_homogeneity(f["x"], f["m"], f["rho"], 0.75, 3.0)
    assert h["seed"]["min_pair"] > 0.5 and h["seed"]["paired"] == 0.0, h
    assert h["seed"]["index"] < 0.12, h
    assert h["lucy"]["paired"] > 0.02, h
    assert h["lucy uncorrected"]["index"] > 0.25 and h["lucy uncorrected"]["paired"] > 0.1, h


def test_coarse_off_centre_collision_coalesces(tmp_path, monkeypatch):
    """Seed sec. 3.2 in miniature: two small equilibrated drops, relative velocity 0.26, x = b/D = 1,
    merge into one connected drop (and stay merged)."""
    monkeypatch.chdir(tmp_path)
    sim = build_from_file(DROP, SMALL + ["output.path=drop_formation.nc"])
    sim.run(end_time=30.0, writer=FrameWriter("drop_formation.nc", sim))
    D = 2 * drops.equivalent_radius(sim.fields["m"], sim.fields["rho"], 2)
    ov = [f"particles.0.initial_condition.center=[{-D / 2 - 4}, {D / 2}]",
          f"particles.1.initial_condition.center=[{D / 2 + 4}, {-D / 2}]",
          "run.end_time=100", "output.every=10"]
    # the collision runs with the drop's kernel (the seed scenario's Wendland C2, support 3, its work mode)
    ov += ["kernel={name: wendland_c2, support: 3.0}",
           "terms.1.smoothing_length=3.0", "terms.4.work=dissipative", "integrator.dt={cfl: 0.2, force: 0.14142}"]
    coll = build_from_file(ROOT / "scenarios" / "binary_collision.yaml", ov)
    coll.run(writer=FrameWriter("binary_collision.nc", coll))
    ds = xr.open_dataset("binary_collision.nc")
    numbers = ds.sph.collision(sigma=7.1, eta=1.0)
    assert abs(numbers["x"] - 1.0) < 1e-6 and abs(numbers["U_rel"] - 0.26) < 1e-9
    ts = ds.sph.time_series()
    n = ts["n_clusters"].values
    assert n[0] == 2, n
    assert n[-1] == 1 and n[-2] == 1, n
    labels = drops.clusters(coll.fields["x"], 1.5)
    assert labels.max() == 0, "the merged drop is not one connected body"


HEAT = {
    "sphframe": 1, "name": "heat_jump",
    "domain": {"dim": 2, "bounds": [[0.0, 1.0], [0.0, 0.25]]},
    "boundaries": [{"name": "periodic", "axes": [0, 1]}],
    "particles": [
        {"group": "cold", "initial_condition": {"name": "lattice", "lower": [0.0, 0.0], "upper": [0.5, 0.25],
                                                "spacing": 0.025, "density": 1.0, "temperature": 1.0}},
        {"group": "hot", "initial_condition": {"name": "lattice", "lower": [0.5, 0.0], "upper": [1.0, 0.25],
                                               "spacing": 0.025, "density": 1.0, "temperature": 2.0}}],
    "kernel": {"name": "quintic_spline", "h": 0.03},
    "equation_of_state": {"name": "ideal_gas", "gamma": 1.4, "c_v": 1.0},
    "terms": [{"name": "summation_density"}, {"name": "heat_conduction", "conductivity": 0.01}],
    "integrator": {"name": "leapfrog", "dt": 0.005},
    "run": {"end_time": 1.0},
}


def _square_wave_exact(x, alpha, t):
    """Periodic square wave T = 1 on [0, 1/2), 2 on [1/2, 1), diffusing: Fourier series."""
    return 1.5 - sum(2 / (n * np.pi) * np.sin(2 * np.pi * n * x) * np.exp(-alpha * (2 * np.pi * n) ** 2 * t)
                     for n in range(1, 400, 2))


@pytest.mark.parametrize("form", ["heat_conduction", "brookshaw_heat_conduction"])
def test_heat_conduction_alone_relaxes_a_temperature_jump_conserving_energy(form, tmp_path):
    """Hot and cold halves of a periodic box, particles fixed (no momentum terms): the jump relaxes
    as the exact Fourier solution, and the total internal energy is conserved to round-off.

    The seed's two-first-derivatives form (Kum, Hoover & Posch) does not damp the 2-spacing mode, so
    the two particle rows next to the jump keep a step: its pointwise error there is large, while
    Brookshaw's form follows the exact solution to 0.3 %.  Both are asserted, so a change in either
    behaviour is seen."""
    import yaml

    sc = dict(HEAT, terms=[{"name": "summation_density"}, {"name": form, "conductivity": 0.01}])
    p = tmp_path / "heat.yaml"
    p.write_text(yaml.safe_dump(sc))
    sim = build_from_file(p)
    f = sim.fields
    assert sim.compiled_terms[-1].startswith("term:")
    sim.initialise()
    assert not np.any(f["dvdt"]), "no force term: particles must stay put"
    E0 = np.sum(f["m"] * f["U"])
    sim.run()
    T = sim.eos.T_of(f["rho"], f["U"])
    assert abs(np.sum(f["m"] * f["U"]) - E0) < 1e-12 * abs(E0)
    x = f["x"][:, 0]
    err = np.abs(T - _square_wave_exact(x, 0.01, 1.0))
    if form == "brookshaw_heat_conduction":
        assert err.max() < 0.005, err.max()
    else:
        assert err.mean() < 0.04, err.mean()
        near = np.abs(x - 0.5) < 0.02
        assert err[near].max() > 0.05, "the KHP form now damps the 2-spacing mode: update docs/reproduction.md"


def test_angular_momentum_of_a_spinning_drop():
    """Central pair forces (pressure on the short kernel, cohesion on the long one) conserve angular
    momentum to round-off; the viscous and artificial stresses are not central, so the full model
    conserves it only approximately.  A rigidly rotating drop has no viscous stress in the continuum,
    but the SPH velocity gradient near the free surface (truncated kernel) is not exactly
    antisymmetric, so viscosity brakes the spin: measured 2.1e-3 relative over 200 steps (t = 2);
    stated and tested bound 5e-3."""
    spin = SMALL + ["particles.0.initial_condition.angular_velocity=0.02", "integrator.dt=0.01"]
    central = spin + ["terms=[{name: summation_density}, {name: vdw_cohesion, smoothing_length: 6.0}, "
                      "{name: navier_stokes_stress, shear_viscosity: 0.0, bulk_viscosity: 0.0}]"]
    for overrides, tol in ((central, 1e-12), (spin, 5e-3)):
        sim = build_from_file(DROP, overrides)
        f = sim.fields
        L0 = drops.angular_momentum(f["x"], f["v"], f["m"])
        assert abs(L0) > 1.0
        sim.run(max_steps=200, end_time=1e9)
        L1 = drops.angular_momentum(f["x"], f["v"], f["m"])
        assert abs(L1 - L0) / abs(L0) < tol, (overrides[-1], L0, L1)


def test_radial_profile_and_time_series_of_a_run(tmp_path):
    out = tmp_path / "p.nc"
    _run(DROP, SMALL + ["integrator.dt=0.01", "output={every_steps: 100}"], 300, out)
    ds = xr.open_dataset(out)
    prof = ds.sph.radial_profile("rho")
    inner = prof.where(prof["r"] < 2.0, drop=True).values
    assert np.all(np.isfinite(inner)) and 1.6 < inner.mean() < 2.0
    assert np.nanmax(prof.values[-3:]) < inner.mean()  # density falls off at the surface
    ts = ds.sph.time_series()
    for name in ("total_energy", "angular_momentum", "radius_equivalent", "central_density", "mean_temperature",
                 "clustering_index", "n_clusters", "centre_of_mass"):
        assert name in ts and "long_name" in ts[name].attrs
    assert float(ts["n_clusters"][-1]) == 1


@pytest.mark.slow
def test_full_drop_bulk_stays_homogeneous_to_t300(tmp_path):
    """The seed's 44 x 44 drop to t = 300 (about 20 min on one loaded core): at every output time
    (every 10) no pair closer than 0.5 dp and an interior clustering index far below the
    uncorrected drop's (0.28-0.40 from t = 20 on, docs/reproduction.md)."""
    out = tmp_path / "drop.nc"
    sim = build_from_file(DROP, ["output.every=10"])
    sim.run(writer=FrameWriter(out, sim))
    ds = xr.open_dataset(out)
    assert float(ds.time[-1]) == pytest.approx(300.0)
    for k in range(ds.sizes["time"]):
        fr = ds.isel(time=k)
        h = drops.bulk_homogeneity(fr["x"].values, fr["m"].values, fr["rho"].values, 0.75, 6.0)
        assert h["min_pair"] > 0.5, (float(fr.time), h)
        assert h["index_interior"] < 0.2, (float(fr.time), h)
    T = ds["T"].isel(time=-1).values
    assert T.min() > 0
