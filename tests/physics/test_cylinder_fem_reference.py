"""The finite-element reference of the cylinder benchmark (benchmarks/cylinder_channel_2d_fem.py, extra
``reference``): on a coarse mesh it gives the Schäfer & Turek (1996) 2D-1 coefficients, and its Navier slip
(``--slip B``) is the no-slip solution as B -> 0, holds u.n = 0 and u_t = B du_t/dn on the cylinder, and
lowers the drag.  Skipped where scikit-fem and gmsh are not installed."""
import importlib.util
import pathlib
import types

import numpy as np
import pytest

pytest.importorskip("skfem")
pytest.importorskip("gmsh")

CD, CL = 5.57953523384, 0.010618948146


ROOT = pathlib.Path(__file__).resolve().parents[2]


def _fem():
    spec = importlib.util.spec_from_file_location("cylinder_channel_2d_fem", ROOT / "benchmarks" / "cylinder_channel_2d_fem.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _solve(slip=0.0, h=0.008):
    fem = _fem()
    args = types.SimpleNamespace(h=h, hfar=0.05, order=2, radius=0.05, cx=0.2, yc=0.2, height=0.41, nu=1e-3,
                                 um=0.3, profile=None, dx=0.01, keep=True, slip=slip)
    return fem.solve(args)


@pytest.fixture(scope="module")
def no_slip():
    return _solve()


def test_coarse_mesh_gives_the_benchmark_coefficients(no_slip):
    assert abs(no_slip["cD"] / CD - 1) < 2e-3
    assert abs(no_slip["cL"] / CL - 1) < 0.05
    # the surface parts add up to the volume-residual force
    assert abs(no_slip["cDp"] + no_slip["cDv"] - no_slip["cD"]) < 0.01 * CD


def test_a_vanishing_slip_length_is_no_slip(no_slip):
    r = _solve(slip=1e-7)
    assert abs(r["cD"] / no_slip["cD"] - 1) < 1e-3
    assert abs(r["cL"] - no_slip["cL"]) < 0.02 * CL


def test_navier_slip_holds_on_the_cylinder_and_lowers_the_drag(no_slip):
    b = 0.002
    r = _solve(slip=b, h=0.004)  # finer: the probes see straight-sided cells, sagitta h^2 / 8R
    assert r["cD"] < no_slip["cD"] - 0.05
    # the force from the volume residual (without the slip form) is the slipping surface's traction
    assert abs(r["cDp"] + r["cDv"] - r["cD"]) < 0.005 * r["cD"]
    ev = r["evaluator"]
    th = np.linspace(1.3, 2.7, 8)  # the upper front quarter: attached flow, away from the stagnation point
    n = np.stack([np.cos(th), np.sin(th)])
    t = np.stack([-np.sin(th), np.cos(th)])
    c = np.array([[0.2], [0.2]])
    d = 5e-4
    u0, _ = ev(c + (0.05 + 1e-6) * n)
    u1, _ = ev(c + (0.05 + d) * n)
    u2, _ = ev(c + (0.05 + 2 * d) * n)
    ut0 = np.einsum("ij,ij->j", u0, t)
    dut = (-3 * ut0 + 4 * np.einsum("ij,ij->j", u1, t) - np.einsum("ij,ij->j", u2, t)) / (2 * d)
    un0 = np.einsum("ij,ij->j", u0, n)
    assert np.max(np.abs(un0)) < 1e-2 * np.max(np.abs(ut0))  # (the probes' straight-sided cells)
    assert np.all(np.abs(ut0) > 0.02)  # the wall slips
    np.testing.assert_allclose(ut0, b * dut, rtol=0.1)
