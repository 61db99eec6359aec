"""particle_shifting (Lind et al. 2012; Sun et al. 2017): the compiled displacement and gradients
against a plain NumPy O(N^2) reference written from the docstring, the exact zero shift on a
uniform lattice, the host-side update, and its effect in a scene (a disordered arrangement relaxes;
the Taylor-Green vortex no longer breaks up)."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from sphframe.builtin.terms.particle_shifting import ParticleShifting, ShiftingDisplacement, apply_shift
from sphframe.registry import default_registry
from sphframe.scenario.build import build_from_file
from sphframe.testing import evaluate_op, make_context

REG = default_registry()
ROOT = pathlib.Path(__file__).resolve().parents[2]
TG = ROOT / "scenarios" / "taylor_green_2d.yaml"


def _kernel(name="quintic_spline", support=0.3):
    K = REG.get("kernel", name)
    return K(K.Params(support=support))


@pytest.mark.parametrize("periodic", [(False, False), (True, True)])
@pytest.mark.parametrize("capped", [False, True])
def test_against_numpy_reference(periodic, capped):
    rng = np.random.default_rng(3)
    n, dim, L, dp = 150, 2, 1.0, 0.08
    k = _kernel()
    h = k.h
    x = rng.uniform(0, L, (n, dim))
    m, rho, v = rng.uniform(0.5, 1.5, n), rng.uniform(0.5, 1.5, n), rng.normal(size=(n, dim))

    # the reference, from the docstring: all pairs, minimum image on the periodic axes
    dx = x[:, None, :] - x[None, :, :]
    for a in range(dim):
        if periodic[a]:
            dx[:, :, a] -= L * np.rint(dx[:, :, a] / L)
    r = np.linalg.norm(dx, axis=2)
    mask = (r < k.support) & ~np.eye(n, dtype=bool)
    rs = np.where(mask, r, 1.0)
    W = np.where(mask, k.w(rs, dim), 0.0)
    gradW = np.where(mask, k.dwdr(rs, dim) / rs, 0.0)[:, :, None] * dx
    Vj = (m / rho)[None, :, None]
    wdp = k.w(np.array([dp]), dim)[0]
    dr = -0.3 * h * h * (Vj * (1 + 0.2 * (W / wdp) ** 4)[:, :, None] * gradW).sum(axis=1)
    s = np.linalg.norm(dr, axis=1)
    cap = float(np.median(s) / h) if capped else 1e6  # capped: half the particles are cut back
    dr = np.where((s > cap * h)[:, None], dr * (cap * h / np.maximum(s, 1e-300))[:, None], dr)
    gv = np.einsum("ija,ijb->iab", Vj * (v[None, :, :] - v[:, None, :]), gradW)
    grho = (Vj * (rho[None, :] - rho[:, None])[:, :, None] * gradW).sum(axis=1)
    assert np.any(s > cap * h) == capped

    ctx = make_context(k, dim, bounds=[(0.0, L)] * dim, periodic=periodic, dp=dp)
    params = {"coefficient": 0.3, "R": 0.2, "n": 4, "max_shift": cap}
    op = ShiftingDisplacement(ShiftingDisplacement.Params.model_validate(params), ctx)
    f = {"x": x.copy(), "m": m.copy(), "rho": rho.copy(), "v": v.copy(), "shift": np.full((n, dim), np.nan),
         "shift_grad_v": np.full((n, dim, dim), np.nan), "shift_grad_rho": np.full((n, dim), np.nan)}
    evaluate_op(op, f, ctx)
    np.testing.assert_allclose(f["shift"], dr, rtol=1e-12, atol=1e-14 * np.abs(dr).max())
    np.testing.assert_allclose(f["shift_grad_v"], gv, rtol=1e-12, atol=1e-12 * np.abs(gv).max())
    np.testing.assert_allclose(f["shift_grad_rho"], grho, rtol=1e-12, atol=1e-12 * np.abs(grho).max())


def test_uniform_lattice_is_not_shifted():
    """On a uniform periodic lattice of equal volumes grad C vanishes by symmetry: no shift."""
    n, L = 20, 1.0
    dp = L / n
    a = (np.arange(n) + 0.5) * dp
    X, Y = np.meshgrid(a, a, indexing="ij")
    x = np.stack([X.ravel(), Y.ravel()], axis=1)
    N = len(x)
    k = _kernel("wendland_c4", 4 * dp)
    ctx = make_context(k, 2, bounds=[(0.0, L)] * 2, periodic=(True, True), dp=dp)
    op = ShiftingDisplacement(ShiftingDisplacement.Params(), ctx)
    f = {"x": x, "m": np.full(N, dp * dp), "rho": np.ones(N), "v": np.zeros((N, 2)),
         "shift": np.zeros((N, 2)), "shift_grad_v": np.zeros((N, 2, 2)), "shift_grad_rho": np.zeros((N, 2))}
    evaluate_op(op, f, ctx)
    assert np.abs(f["shift"]).max() < 1e-12 * dp


def test_apply_shift_moves_and_carries_the_state():
    rng = np.random.default_rng(1)
    n = 7
    f = {"x": rng.normal(size=(n, 2)), "v": rng.normal(size=(n, 2)), "rho": rng.uniform(1, 2, n),
         "shift": rng.normal(size=(n, 2)) * 1e-3, "shift_grad_v": rng.normal(size=(n, 2, 2)),
         "shift_grad_rho": rng.normal(size=(n, 2))}
    g = {key: a.copy() for key, a in f.items()}
    apply_shift(f, correct=True)
    for i in range(n):
        np.testing.assert_allclose(f["x"][i], g["x"][i] + g["shift"][i])
        np.testing.assert_allclose(f["v"][i], g["v"][i] + g["shift_grad_v"][i] @ g["shift"][i])
        np.testing.assert_allclose(f["rho"][i], g["rho"][i] + g["shift_grad_rho"][i] @ g["shift"][i])
    h = {key: a.copy() for key, a in g.items()}
    apply_shift(h, correct=False)
    np.testing.assert_allclose(h["x"], g["x"] + g["shift"])
    np.testing.assert_array_equal(h["v"], g["v"])
    np.testing.assert_array_equal(h["rho"], g["rho"])
    d = {key: a.copy() for key, a in g.items()}
    apply_shift(d, correct="density")
    np.testing.assert_allclose(d["x"], g["x"] + g["shift"])
    np.testing.assert_array_equal(d["v"], g["v"])
    np.testing.assert_allclose(d["rho"], f["rho"])


def test_the_density_only_correction_is_a_valid_setting_and_no_other_string_is():
    from pydantic import ValidationError

    assert ParticleShifting.Params(dp=0.05, correct="density").correct == "density"
    assert ParticleShifting.Params(dp=0.05, correct=False).correct is False
    with pytest.raises(ValidationError):
        ParticleShifting.Params(dp=0.05, correct="velocity")


def test_needs_a_spacing():
    k = _kernel()
    with pytest.raises(ValueError, match="dp"):
        ParticleShifting(ParticleShifting.Params(), make_context(k, 2))
    with pytest.raises(ValueError, match="outside the kernel support"):
        ParticleShifting(ParticleShifting.Params(dp=1.0), make_context(k, 2))


def _tg(n, end_time, *extra):
    sim = build_from_file(TG, [f"particles.0.initial_condition.n_per_side={n}", f"kernel.h={1 / n!r}",
                               f"run.end_time={end_time}", *extra])
    return sim


def test_disordered_lattice_relaxes_and_mass_is_kept():
    """A randomly perturbed lattice (30 % of the spacing) at rest apart from a very weak vortex: the
    shifting makes the arrangement uniform (the spread of the SPH number density falls by > 5x) and
    moves no mass; the particles stay in the periodic box."""
    n = 20
    extra = ["particles.0.initial_condition.perturbation=0.3", "particles.0.initial_condition.U=1e-6",
             "terms.3={name: particle_shifting}"]
    sim = _tg(n, 1.0, *extra)
    k = sim.kernel

    def spread():
        x = sim.fields["x"]
        dx = x[:, None, :] - x[None, :, :]
        dx -= np.rint(dx)
        r = np.linalg.norm(dx, axis=2)
        num = np.where(r < k.support, k.w(np.minimum(r, k.support), 2), 0.0).sum(axis=1)
        return num.std() / num.mean()

    m0 = sim.fields["m"].sum()
    s0 = spread()
    sim.run(max_steps=200)
    assert spread() < s0 / 5, (s0, spread())
    assert sim.fields["m"].sum() == m0
    assert np.all((sim.fields["x"] >= 0) & (sim.fields["x"] < 1))
    assert "term:apply_shifting" in sim.compiled_terms and "term:shifting_displacement" in sim.compiled_terms


def test_a_shift_without_the_velocity_correction_conserves_momentum():
    """A perturbed Taylor-Green vortex (periodic, pair forces only): with ``correct: density`` or ``false`` the
    total momentum stays at round-off over 100 steps of shifting; with the default velocity correction it
    does not (the correction re-samples v; the contrast is what makes the first check mean something)."""
    extra = ["particles.0.initial_condition.perturbation=0.2", "terms.3={name: particle_shifting}"]

    def drift(c):
        sim = _tg(16, 1.0, *extra, f"terms.3.correct={c}")
        f = sim.fields
        p0 = (f["m"][:, None] * f["v"]).sum(axis=0)
        sim.run(max_steps=100)
        p1 = (f["m"][:, None] * f["v"]).sum(axis=0)
        return np.abs(p1 - p0).max() / (f["m"].sum() * np.abs(f["v"]).max())

    density, none, default = drift("density"), drift("false"), drift("true")
    assert density < 1e-12 and none < 1e-12, (density, none)
    assert default > 1e3 * max(density, none, 1e-15), (default, density, none)


def test_shift_moves_only_the_fluid_domain():
    """``shifted_rows``: a boundary's own particles (walls) are never shifted, and with an open boundary only its
    fluid domain is (not the buffers it moves itself); ``apply_shift(rows=...)`` leaves every other row bit for
    bit.  (Shifting the cylinder channel's wall particles that no fluid reaches accumulated the density
    correction until it went negative, docs/engineering.md "Flow past a cylinder".)"""
    from types import SimpleNamespace

    from sphframe.builtin.terms.particle_shifting import shifted_rows

    n = 10
    x = np.column_stack([np.arange(n, dtype=float), np.zeros(n)])
    wall = SimpleNamespace(count=3, offset=7)
    ob = SimpleNamespace(count=0, offset=0, fluid_mask=lambda sim: (sim.fields["x"][:, 0] >= 2) & (sim.fields["x"][:, 0] < 8))
    sim = SimpleNamespace(n=n, boundaries=[ob, wall], fields={"x": x})
    np.testing.assert_array_equal(shifted_rows(sim), [2, 3, 4, 5, 6])
    assert shifted_rows(SimpleNamespace(n=n, boundaries=[wall], fields={"x": x})).tolist() == list(range(7))
    assert shifted_rows(SimpleNamespace(n=n, boundaries=[SimpleNamespace(count=0, offset=0)], fields={"x": x})) is None
    rng = np.random.default_rng(2)
    f = {"x": x.copy(), "v": rng.normal(size=(n, 2)), "rho": rng.uniform(1, 2, n),
         "shift": rng.normal(size=(n, 2)) * 1e-3, "shift_grad_v": rng.normal(size=(n, 2, 2)),
         "shift_grad_rho": rng.normal(size=(n, 2))}
    g = {key: a.copy() for key, a in f.items()}
    rows = shifted_rows(sim)
    apply_shift(f, correct=True, rows=rows)
    for i in range(n):
        if i in rows:
            np.testing.assert_allclose(f["x"][i], g["x"][i] + g["shift"][i])
            np.testing.assert_allclose(f["rho"][i], g["rho"][i] + g["shift_grad_rho"][i] @ g["shift"][i])
            np.testing.assert_allclose(f["v"][i], g["v"][i] + g["shift_grad_v"][i] @ g["shift"][i])
        else:
            for key in ("x", "v", "rho"):
                np.testing.assert_array_equal(f[key][i], g[key][i])
