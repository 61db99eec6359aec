"""Rotation diagnostics (sphframe.analysis.rotation) against exact rigid rotations, a pure
shape oscillation (no rotation), and a short off-centre two-drop collision."""
import math
import pathlib

import numpy as np
import pytest
import xarray as xr

from sphframe.analysis import rotation as rot

ROOT = pathlib.Path(__file__).resolve().parents[2]
DROP = ROOT / "scenarios" / "drop_formation.yaml"


def _disk(n=15, radius=1.0, rng=None):
    k = n // 2  # integer lattice test: the disk is exactly mirror-symmetric
    x = radius / k * np.array([(i, j) for i in range(-k, k + 1) for j in range(-k, k + 1) if i * i + j * j <= k * k], float)
    m = 1.0 + (0.5 * rng.random(len(x)) if rng is not None else np.zeros(len(x)))
    return x, m


def _rotated(x, th):
    c, s = math.cos(th), math.sin(th)
    return x @ np.array([[c, s], [-s, c]])


def test_rigid_disk_angular_velocity_and_its_integral_are_exact():
    rng = np.random.default_rng(1)
    x0, m = _disk(rng=rng)  # unequal masses: the centre of mass is off the lattice centre
    V = np.array([0.3, -0.7])
    # Omega(t) = a + b t (piecewise linear at the frames: the trapezoidal integral is exact)
    a, b = 0.4, 0.01
    t = np.linspace(0.0, 30.0, 61)
    theta = a * t + 0.5 * b * t * t
    xs, vs, om = [], [], []
    c0 = (m[:, None] * x0).sum(0) / m.sum()
    for tk, th in zip(t, theta):
        r = _rotated(x0 - c0, th)
        w = a + b * tk
        xs.append(r + c0 + V * tk)
        vs.append(V + w * np.stack([-r[:, 1], r[:, 0]], axis=1))
        om.append(rot.rigid_angular_velocity(xs[-1], vs[-1], m))
    np.testing.assert_allclose(om, a + b * t, rtol=0, atol=1e-13)
    np.testing.assert_allclose(rot.integrated_rotation(t, om), theta, rtol=0, atol=1e-11)
    # the material line between two fixed halves turns with the body, past 2 pi (unwrapped)
    left = (x0[:, 0] - c0[0]) < 0
    ang = rot.material_line_angle(np.array(xs), m, left, ~left)
    assert theta.max() > 2 * math.pi
    np.testing.assert_allclose(ang, theta, atol=1e-12)


def test_rigid_angular_velocity_3d():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(200, 3)) * [1.0, 2.0, 0.5]
    m = rng.random(200) + 0.5
    W = np.array([0.2, -0.5, 1.1])
    c = (m[:, None] * x).sum(0) / m.sum()
    v = np.cross(W, x - c) + [1.0, 2.0, 3.0]
    np.testing.assert_allclose(rot.rigid_angular_velocity(x, v, m), W, atol=1e-12)


def test_line_of_particles_rotating_nonuniformly():
    """A line of particles turning by phi(t) = 0.3 t + 0.8 sin t: material line and principal axis follow it."""
    s = np.linspace(-3.0, 3.0, 31)
    line = np.stack([s, np.zeros_like(s)], axis=1)
    m = np.ones(len(s))
    t = np.linspace(0.0, 40.0, 801)
    phi = 0.3 * t + 0.8 * np.sin(t)
    xs = np.array([_rotated(line, p) + [5.0, -2.0] for p in phi])
    np.testing.assert_allclose(rot.material_line_angle(xs, m, s < 0, s > 0), phi, atol=1e-12)
    np.testing.assert_allclose(rot.principal_axis_angle(xs, m), phi, atol=1e-10)
    # the material line between the two ends, by index arrays
    np.testing.assert_allclose(rot.material_line_angle(xs, m, [0], [30]), phi, atol=1e-12)


def test_shape_oscillation_turns_the_axis_but_not_the_material():
    """An ellipse whose long axis switches between x and y (n = 2 mode), no rotation: the principal
    axis jumps by 90 degrees, while L/I and the material line stay at zero."""
    x0, m = _disk(n=21)
    t = np.linspace(0.0, 20.0, 201)
    k = 1.0 + 0.2 * np.cos(t)  # stretch along x, 1/k along y (area kept)
    kd = -0.2 * np.sin(t)
    xs = np.array([x0 * [kk, 1 / kk] for kk in k])
    vs = np.array([x0 * [d, -d / kk**2] for kk, d in zip(k, kd)])
    axis = rot.principal_axis_angle(xs + [[0.3, 0.1]], m)  # off the symmetric moment of an exact lattice
    deg = np.degrees(axis)
    # long along x: a multiple of 180 degrees; long along y: the axis has "turned" by an odd multiple of 90
    np.testing.assert_allclose(np.mod(deg[k > 1.01] + 1, 180.0) - 1, 0.0, atol=1e-6)
    np.testing.assert_allclose(np.mod(deg[k < 0.99], 180.0), 90.0, atol=1e-6)
    assert np.abs(deg).max() >= 90.0 - 1e-6
    om = [rot.rigid_angular_velocity(x, v, m) for x, v in zip(xs, vs)]
    assert np.abs(om).max() < 1e-14
    top = x0[:, 1] > 0
    assert np.abs(rot.material_line_angle(xs, m, top, ~top)).max() < 1e-14


def test_contact_time_interpolates_the_gap():
    a = np.array([[0.0, 0.0]])
    t = np.array([0.0, 1.0, 2.0])
    xs = np.array([np.vstack([a, [[10.0 - 4.0 * tk, 0.0]]]) for tk in t])  # gap 10 - 4 t
    tc, gaps = rot.contact_time(t, xs, np.array([True, False]), np.array([False, True]), 3.0)
    np.testing.assert_allclose(gaps, [10.0, 6.0, 2.0])
    assert tc == pytest.approx(1.75)
    assert math.isnan(rot.contact_time(t, xs, [0], [1], 1.0)[0])


def test_analyze_reads_the_contact_from_every_frame_when_thinned():
    """``sphframe analyze --every K``: the contact time comes from every frame of the run, not from
    an interpolation between the K-th frames.  Two 3-particle groups close with gap 10 - t^2/16
    (contact, gap 3, at t = sqrt(112) = 10.58): every frame (dt = 1) gives 10.571, every 4th 10.4."""
    t = np.arange(13.0)
    xs, vs = [], []
    for tk in t:
        g = 10.0 - tk * tk / 16.0
        xs.append([[-g / 2 - 1, 0.0], [-g / 2, 0.5], [-g / 2, -0.5], [g / 2 + 1, 0.0], [g / 2, 0.5], [g / 2, -0.5]])
        vs.append([[tk / 10, 0.1]] * 3 + [[-tk / 10, -0.1]] * 3)
    ds = xr.Dataset({"x": (("time", "particle", "spatial"), np.array(xs)),
                     "v": (("time", "particle", "spatial"), np.array(vs)),
                     "m": ("particle", np.ones(6)), "group": ("particle", np.array([0, 0, 0, 1, 1, 1]))},
                    coords={"time": t}, attrs={"kernel_support": 3.0})
    ds["group"].attrs["group_names"] = "left,right"
    sub = ds.isel(time=slice(None, None, 4))
    full, _ = rot.contact_time(t, ds["x"].values, *rot.group_masks(ds), 3.0)
    thin, _ = rot.contact_time(sub["time"].values, sub["x"].values, *rot.group_masks(ds), 3.0)
    assert full == pytest.approx(10.0 + 0.75 / 1.3125) and thin == pytest.approx(10.4)
    _, note = rot.analyze_columns(sub, ds)
    assert f"at t = {full:.4g}" in note, note
    _, note = rot.analyze_columns(sub)  # without the whole run: the thinned frames' reading
    assert f"at t = {thin:.4g}" in note, note


def test_analyze_thinned_takes_its_angles_from_every_frame():
    """``analyze --every K`` with frames K apart that turn by more than 180 degrees: the columns are the
    whole run's series at the selected frames (unwrapped frame by frame, L/I integrated over every frame),
    not a series of the thinned frames, whose unwrapping and trapezoid go wrong.  A rigid line of 6
    particles (two groups) turning at Omega = 0.25 + 0.01 t, frames dt = 1, K = 15 (about 230 degrees)."""
    s_ = np.linspace(-2.5, 2.5, 6)
    line = np.stack([s_, np.zeros_like(s_)], axis=1)
    t = np.arange(61.0)
    theta = 0.25 * t + 0.005 * t * t
    xs = np.array([_rotated(line, th) for th in theta])
    w = 0.25 + 0.01 * t
    vs = np.array([wk * np.stack([-x[:, 1], x[:, 0]], axis=1) for wk, x in zip(w, xs)])
    ds = xr.Dataset({"x": (("time", "particle", "spatial"), xs), "v": (("time", "particle", "spatial"), vs),
                     "m": ("particle", np.ones(6)), "group": ("particle", np.array([0, 0, 0, 1, 1, 1]))},
                    coords={"time": t}, attrs={"kernel_support": 3.0})
    ds["group"].attrs["group_names"] = "left,right"
    sub = ds.isel(time=slice(None, None, 15))
    cols, _ = rot.analyze_columns(sub, ds)
    whole, _ = rot.analyze_columns(ds)
    for name in ("material_line_angle", "rigid_rotation_angle", "principal_axis_angle", "rigid_angular_velocity"):
        np.testing.assert_allclose(cols[name][1], whole[name][1][::15], atol=1e-9, err_msg=name)
    np.testing.assert_allclose(cols["material_line_angle"][1], np.degrees(theta[::15]), atol=1e-9)
    np.testing.assert_allclose(cols["rigid_rotation_angle"][1], np.degrees(theta[::15]), rtol=1e-3)
    thin, _ = rot.analyze_columns(sub)  # the thinned frames alone: the steps of ~230 degrees unwrap wrongly
    assert np.abs(thin["material_line_angle"][1] - np.degrees(theta[::15])).max() > 90.0


def test_off_centre_collision_rotates_with_the_sign_of_its_angular_momentum(tmp_path):
    """Two 8 x 8 lattice drops (128 particles) launched off centre, seed physics, to t = 12: the
    rotation diagnostics of the run turn with the sign of the initial angular momentum (clockwise)."""
    from sphframe.output.writer import FrameWriter
    from sphframe.scenario.build import build_from_file

    lat = {"name": "lattice", "side": 5.25, "n_per_side": 8, "placement": "nodes", "mass": 1.0, "temperature": 0.2}
    ov = ["domain.bounds=[[-20, 20], [-20, 20]]", "run.end_time=12.0", "output={every: 1.0}",
          "particles=" + str([{"group": "left", "initial_condition": {**lat, "center": [-4.0, 3.0], "velocity": [0.5, 0.0]}},
                              {"group": "right", "initial_condition": {**lat, "center": [4.0, -3.0], "velocity": [-0.5, 0.0]}}])]
    sim = build_from_file(DROP, ov)
    out = tmp_path / "c.nc"
    w = FrameWriter(out, sim)
    sim.run(writer=w)
    ds = xr.open_dataset(out)
    s = rot.rotation_series(ds)
    L0 = float(np.sum(ds["m"].values * (ds["x"].values[0, :, 0] * ds["v"].values[0, :, 1]
                                         - ds["x"].values[0, :, 1] * ds["v"].values[0, :, 0])))
    assert L0 < 0  # clockwise: the left drop above, moving right
    assert np.all(s["omega"] < 0)
    assert s["theta_omega"][-1] < -0.05
    assert s["line_angle"][-1] < -0.05
    assert s["contact_time"] < 12.0  # they met (gap within the support 3)
    # the run carries its spacing for a later from_netcdf
    assert ds.attrs["particle_spacing"] == pytest.approx(0.75)
    # the CLI: analyze prints the rotation columns, plot --rotation draws them
    from typer.testing import CliRunner

    from sphframe.cli.app import app

    res = CliRunner().invoke(app, ["analyze", str(out), "--every", "4"], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    assert "line_deg" in res.output and "contact (gap <= 3) at t =" in res.output
    png = tmp_path / "rot.png"
    res = CliRunner().invoke(app, ["plot", str(out), "--rotation", "-o", str(png)], catch_exceptions=False)
    assert res.exit_code == 0 and png.stat().st_size > 1000, res.output


def test_orbital_fraction_separates_orbit_from_spin():
    x0, m = _disk(n=11)
    a = np.arange(len(x0))
    b = a + len(x0)
    x = np.vstack([x0 + [-3.0, 0.0], x0 + [3.0, 0.0]])
    mm = np.concatenate([m, m])
    orbit = np.vstack([np.tile([0.0, -0.5], (len(x0), 1)), np.tile([0.0, 0.5], (len(x0), 1))])  # translating disks
    spin = np.vstack([0.2 * np.stack([-x0[:, 1], x0[:, 0]], 1)] * 2)  # each disk spinning about its centre
    assert rot.orbital_fraction(x, orbit, mm, a, b) == pytest.approx(1.0, abs=1e-12)
    assert abs(rot.orbital_fraction(x, spin + [0.0, 0.0], mm, a, b)) < 1e-12
    # both: the orbital share is L_orbit / (L_orbit + L_spin), Koenig's decomposition
    Lo = 2 * len(x0) * 3.0 * 0.5
    Ls = 2 * 0.2 * np.sum((x0 * x0).sum(1))
    assert rot.orbital_fraction(x, orbit + spin, mm, a, b) == pytest.approx(Lo / (Lo + Ls), rel=1e-12)
