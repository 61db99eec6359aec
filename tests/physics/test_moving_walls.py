"""Moving walls with a prescribed motion (``solid_wall`` ``motion``) against their exact kinematics:
a box turning rigidly about an off-centre point (positions and normals against x(t) = c + R(wt)(x0 - c)),
a piston oscillating (x(t) = x0 + A sin wt) and a translating plate (x0 + V t); the wall particles are
advanced by the scene's leapfrog with the exact rigid-body acceleration, so the error is the
integrator's O((w dt)^2).  And the piston does work on the fluid: a plate pushed into water at rest
sets it moving (momentum given to the fluid > 0, bounded by the plate's)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from sphframe.scenario.load import load_scenario  # noqa: F401
from sphframe.scenario.build import build_from_file

SCENE = {
    "sphframe": 1, "name": "moving", "domain": {"dim": 2, "bounds": [[0.0, 4.0], [0.0, 4.0]]},
    "particles": [{"group": "water", "initial_condition": {
        "name": "fill", "region": {"type": "box", "lower": [3.0, 3.0], "upper": [3.5, 3.5]}, "spacing": 0.1,
        "density": 1.0}}],
    "boundaries": [
        {"name": "solid_wall", "group": "rotor", "region": {"type": "box", "lower": [0.5, 0.5], "upper": [1.1, 0.9]},
         "motion": {"type": "rotation", "center": [1.0, 1.0], "omega": 2.0}},
        {"name": "solid_wall", "group": "piston", "region": {"type": "box", "lower": [2.0, 0.2], "upper": [2.3, 1.0]},
         "motion": {"type": "oscillation", "amplitude": [0.2, 0.0], "omega": 3.0}},
        {"name": "solid_wall", "group": "plate", "region": {"type": "box", "lower": [0.2, 2.5], "upper": [1.0, 2.8]},
         "motion": {"type": "translation", "velocity": [0.5, -0.25]}}],
    "kernel": {"name": "quintic_spline", "h": 0.1},
    "equation_of_state": {"name": "tait", "rho0": 1.0, "c0": 10.0, "gamma": 7.0},
    "terms": [{"name": "continuity_density"}, {"name": "pressure_gradient"}],
    "integrator": {"name": "leapfrog", "dt": 0.002},
    "run": {"end_time": 1.0},
}


def _sim(tmp_path, scene):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(scene))
    return build_from_file(str(p))


def _group(sim, name):
    for g, off, n in sim.groups:
        if g == name:
            return slice(off, off + n)
    raise KeyError(name)


def test_prescribed_motions_follow_their_exact_kinematics(tmp_path):
    sim = _sim(tmp_path, SCENE)
    rot, pis, pla = (_group(sim, g) for g in ("rotor", "piston", "plate"))
    x0 = sim.fields["x"].copy()
    rotor = sim.boundaries[0]
    n0 = rotor.normals(x0[rot]).copy()
    sim.run(end_time=1.0)
    t = sim.time
    assert abs(t - 1.0) < 1e-12
    c, w = np.array([1.0, 1.0]), 2.0
    R = np.array([[np.cos(w * t), -np.sin(w * t)], [np.sin(w * t), np.cos(w * t)]])
    x = sim.fields["x"]
    # leapfrog phase error ~ (w dt)^2 w t / 24 per unit radius: 1e-5 here
    np.testing.assert_allclose(x[rot], c + (x0[rot] - c) @ R.T, atol=2e-5)
    np.testing.assert_allclose(rotor.normals(x[rot]), n0 @ R.T, atol=1e-4)
    assert np.abs(np.linalg.norm(x[rot] - c, axis=1) - np.linalg.norm(x0[rot] - c, axis=1)).max() < 2e-5
    np.testing.assert_allclose(sim.fields["v"][rot], w * np.stack([-(x[rot, 1] - c[1]), x[rot, 0] - c[0]], 1), atol=1e-4)
    dx_p = x[pis] - x0[pis]
    np.testing.assert_allclose(dx_p[:, 0], 0.2 * np.sin(3.0 * t), atol=2e-5)
    np.testing.assert_allclose(dx_p[:, 1], 0.0, atol=1e-14)
    np.testing.assert_allclose(sim.fields["v"][pis, 0], 0.2 * 3.0 * np.cos(3.0 * t), atol=1e-4)
    np.testing.assert_allclose(x[pla] - x0[pla], np.tile([0.5 * t, -0.25 * t], (pla.stop - pla.start, 1)), atol=1e-12)


def test_piston_momentum_bookkeeping(tmp_path):
    """A plate moving at U into water at rest in a channel (periodic across), closed by a fixed end
    wall: the fluid's momentum equals minus the trapezoidal impulse of the forces on the two walls
    (sphframe.analysis.forces; leapfrog v^{n+1} = v^n + dt (a^n + a^{n+1})/2, pair forces antisymmetric),
    to round-off; the fluid gains momentum along +x, none across."""
    from sphframe.analysis.forces import record_forces

    scene = dict(SCENE)
    scene["domain"] = {"dim": 2, "bounds": [[0.0, 2.0], [0.0, 0.5]]}
    scene["particles"] = [{"group": "water", "initial_condition": {
        "name": "fill", "region": {"type": "box", "lower": [0.3, 0.0], "upper": [2.0, 0.5]}, "spacing": 0.05,
        "density": 1.0}}]
    scene["kernel"] = {"name": "quintic_spline", "h": 0.05}
    scene["boundaries"] = [
        {"name": "periodic", "axes": ["y"]},
        {"name": "solid_wall", "group": "piston", "region": {"type": "box", "lower": [0.0, -1.0], "upper": [0.3, 2.0]},
         "motion": {"type": "translation", "velocity": [0.2, 0.0]}},
        {"name": "solid_wall", "group": "end", "region": {"type": "box", "lower": [2.0, -1.0], "upper": [2.5, 2.0]}}]
    scene["integrator"] = {"name": "leapfrog", "dt": {"cfl": 0.25}}
    sim = _sim(tmp_path, scene)
    fl = _group(sim, "water")
    t, F = record_forces(sim, 0.1)
    total = F["piston"] + F["end"]
    impulse = -np.sum(np.diff(t)[:, None] * (total[1:] + total[:-1]) / 2, axis=0)
    m, v = sim.fields["m"][fl], sim.fields["v"][fl]
    p = np.sum(m[:, None] * v, axis=0)
    assert p[0] > 1e-3
    np.testing.assert_allclose(p, impulse, rtol=1e-9, atol=1e-12 * abs(p[0]))
    assert abs(p[1]) < 1e-9 * p[0]
    assert F["piston"][-1, 0] < 0.0  # the fluid pushes back on the piston


@pytest.mark.slow
def test_circular_couette_flow_between_moving_curved_walls(tmp_path):
    """scenarios/taylor_couette_2d.yaml: the azimuthal velocity of the fluid between the turning inner
    and the fixed outer cylinder against the exact u(r) = (1/r - r)/3 at t = 1.5 (the slowest transient
    mode has decayed to exp(-3.9 * 1.5) = 0.3 % of its start), in 5 radial bins; radial velocity ~ 0.
    Measured: bin errors -3.0 %, 0.0 %, +0.5 %, -1.0 %, -0.1 % of omega R1 (the largest next to the
    turning wall); rms u_r 2.3 % of omega R1 (particle noise)."""
    import pathlib

    import xarray as xr

    from sphframe.runner import run_scenario

    path = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "taylor_couette_2d.yaml"
    out = tmp_path / "tc.nc"
    run_scenario(str(path), output=str(out))
    ds = xr.open_dataset(out).isel(time=-1)
    fl = ds["group"].values == 0
    x, v = ds["x"].values[fl], ds["v"].values[fl]
    r = np.hypot(x[:, 0], x[:, 1])
    ut = (x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0]) / r
    ur = (x[:, 0] * v[:, 0] + x[:, 1] * v[:, 1]) / r
    exact = (1.0 / r - r) / 3.0
    edges = np.linspace(0.5, 1.0, 6)
    k = np.digitize(r, edges) - 1
    binned = np.array([np.mean(ut[k == b] - exact[k == b]) for b in range(5)])
    err = np.abs(binned).max() / 0.5  # relative to the wall speed omega R1
    print(f"Couette: binned u_theta error / (omega R1) = {np.round(binned / 0.5, 4)}, max {err:.4f}; "
          f"rms u_r / (omega R1) = {np.sqrt(np.mean(ur**2)) / 0.5:.4f}")
    assert err < 0.05, binned
    assert np.sqrt(np.mean(ur**2)) < 0.05 * 0.5
