"""Hydrostatic start (``hydrostatic_lattice``, Tait ``density_of_pressure``) and the hydrostatic tank.

The tank is ``scenarios/hydrostatic_tank_2d.yaml`` at spacing H/10 (100 fluid particles, walls on the
bottom and sides): started hydrostatically, its pressure stays within 1 % (rms over the fluid) of
rho0 g (H - y); started at uniform density (``lattice``) it rings with pressure errors of tens of
per cent of rho0 g H (the initial shock), numbers in docs/engineering.md.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
import xarray as xr

from sphframe.errors import ScenarioError
from sphframe.builtin.eos.tait import Tait
from sphframe.testing import default_kernel, make_context

ROOT = pathlib.Path(__file__).resolve().parents[2]
TANK = ROOT / "scenarios" / "hydrostatic_tank_2d.yaml"
SMALL = ["particles.0.initial_condition.spacing=0.1", "kernel.h=0.1", "output.every=0.05"]
UNIFORM = "particles.0.initial_condition={name: lattice, lower: [0.0, 0.0], upper: [1.0, 1.0], spacing: 0.1, density: 1.0}"


def pressure_errors(path):
    """rms and max over the fluid of |p - rho0 g (H - y)| / (rho0 g H) per frame (rho0 = g = H = 1)."""
    ds = xr.open_dataset(path)
    fl = ds["group"].values == 0
    x, p = ds["x"].values[:, fl], ds["p"].values[:, fl]
    err = np.abs(p - (1.0 - x[..., 1]))
    return ds["time"].values, np.sqrt((err ** 2).mean(axis=1)), err.max(axis=1)


def test_tait_density_of_pressure_is_the_exact_inverse():
    eos = Tait(Tait.Params(rho0=1000.0, c0=20.0, gamma=7.0, p_background=50.0), make_context(default_kernel(), 2))
    rho = np.linspace(900.0, 1100.0, 41)
    p = eos.p_of(rho)
    np.testing.assert_allclose(eos.density_of_pressure(p), rho, rtol=1e-14)
    B = 1000.0 * 20.0 ** 2 / 7.0
    np.testing.assert_allclose(eos.density_of_pressure(np.array([50.0 + B])), 1000.0 * 2.0 ** (1 / 7), rtol=1e-15)
    with pytest.raises(ValueError, match="Tait limit"):
        eos.density_of_pressure(np.array([50.0 - 2 * B]))


def test_hydrostatic_lattice_gives_p_of_depth_and_refuses_an_eos_without_inverse():
    from sphframe.scenario.build import build_from_file

    sim = build_from_file(str(TANK), SMALL)
    fl = slice(0, 100)
    y = sim.fields["x"][fl, 1]
    eos = sim.eos
    np.testing.assert_allclose(eos.p_of(sim.fields["rho"][fl]), 1.0 * 1.0 * (1.0 - y), rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(sim.fields["m"][fl], sim.fields["rho"][fl] * 0.1 ** 2, rtol=1e-15)
    with pytest.raises(ScenarioError, match="density_of_pressure") as e:
        build_from_file(str(TANK), SMALL + ["equation_of_state={name: ideal_gas}", "terms.0={name: summation_density}"])
    assert "particles[0].initial_condition" in str(e.value.path)
    with pytest.raises(ScenarioError, match="body forces add up to") as e:  # gravity of the IC != body_force
        build_from_file(str(TANK), SMALL + ["particles.0.initial_condition.gravity=9.81"])
    assert e.value.path == "particles[0].initial_condition.gravity"


def test_tank_at_rest_keeps_hydrostatic_pressure_and_uniform_start_rings(tmp_path):
    from sphframe.runner import run_scenario

    run_scenario(str(TANK), output=str(tmp_path / "h.nc"), overrides=SMALL + ["run.end_time=2.0"])
    t, rms, mx = pressure_errors(tmp_path / "h.nc")
    settled = t >= 0.5
    assert rms[settled].max() < 0.01, rms
    assert mx[settled].max() < 0.03, mx
    run_scenario(str(TANK), output=str(tmp_path / "u.nc"), overrides=SMALL + [UNIFORM, "run.end_time=1.0"])
    tu, rms_u, _ = pressure_errors(tmp_path / "u.nc")
    assert rms_u[tu > 0].max() > 10 * rms[(t > 0) & (t <= 1.0)].max(), (rms_u, rms)
