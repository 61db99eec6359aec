"""Tests of the delta_sph term: sphframe's contract checks, a NumPy reference, diffusion,
conservation, and a run of a scenario that uses it."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from sphframe.registry import default_registry
from sphframe.testing import default_kernel, evaluate_op, make_context
from sphframe_delta_sph.delta_sph import DeltaSPH

PARAMS = {"c0": 10.0}


def make(ctx, **params):
    return DeltaSPH(DeltaSPH.Params.model_validate({**PARAMS, **params}), ctx)


# -- the contract -------------------------------------------------------------------------------------
def test_metadata(sphframe_contracts):
    sphframe_contracts.check_metadata(DeltaSPH)
    assert DeltaSPH.name == "delta_sph" and DeltaSPH.category == "density"
    assert DeltaSPH.reads == ("m", "rho") and DeltaSPH.writes == ("drhodt",)
    assert "Molteni" in DeltaSPH.reference and "Molteni" in DeltaSPH.__doc__


def test_params_model(sphframe_contracts):
    sphframe_contracts.check_params_model(DeltaSPH, PARAMS)
    p = DeltaSPH.Params.model_validate(PARAMS)
    assert p.delta == 0.1
    with pytest.raises(Exception, match="c0"):
        DeltaSPH.Params.model_validate({})  # c0 is required
    with pytest.raises(Exception):
        DeltaSPH.Params.model_validate({"c0": 10.0, "delta": -0.1})


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_declared_fields(sphframe_contracts, dim):
    sphframe_contracts.check_declared_fields(DeltaSPH, PARAMS, dim=dim)


def test_pair_momentum_check_does_not_apply(sphframe_contracts):
    # delta-SPH changes the density only: the momentum check must say it does not apply
    assert sphframe_contracts.check_pair_momentum(DeltaSPH, PARAMS) is False
    assert "dvdt" not in DeltaSPH.writes


def test_registered_through_the_entry_point():
    reg = default_registry()
    assert reg.get("term", "delta_sph") is DeltaSPH
    assert DeltaSPH.distribution == "sphframe-delta-sph"


# -- against an O(N^2) NumPy reference ---------------------------------------------------------------------
def all_pairs(x, kernel, dim):
    """dx_ij = x_i - x_j, r_ij, the mask of neighbours (0 < r < support) and grad_i W_ij = dW/dr (x_i - x_j) / r
    (zero outside the mask), for every ordered pair."""
    dx = x[:, None, :] - x[None, :, :]
    r = np.linalg.norm(dx, axis=-1)
    inside = (r < kernel.support) & (r > 0)
    dwdr = np.where(inside, kernel.dwdr(np.where(inside, r, 0.5 * kernel.h), dim), 0.0)
    grad = np.where(inside[..., None], dwdr[..., None] * dx / np.where(inside, r, 1.0)[..., None], 0.0)
    return dx, r, inside, grad


def reference(x, m, rho, kernel, dim, delta, c0):
    h = kernel.h
    dx, r, inside, grad = all_pairs(x, kernel, dim)  # r_ji = x_j - x_i = -dx
    rji_dot_grad = np.einsum("ijd,ijd->ij", -dx, grad)
    pair = 2.0 * (rho[None, :] - rho[:, None]) * rji_dot_grad / (r**2 + 0.01 * h**2) * (m / rho)[None, :]
    return delta * h * c0 * np.sum(np.where(inside, pair, 0.0), axis=1)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_matches_numpy_reference(dim):
    rng = np.random.default_rng(10 + dim)
    n = 120
    kernel = default_kernel(h={1: 0.02, 2: 0.1, 3: 0.2}[dim])
    ctx = make_context(kernel, dim, dp=0.05)
    op = make(ctx, delta=0.13, c0=7.0)
    f = {"x": rng.uniform(0, 1, (n, dim)), "m": rng.uniform(0.5, 1.5, n), "rho": rng.uniform(0.8, 1.2, n),
         "drhodt": np.full(n, np.nan)}
    evaluate_op(op, f, ctx)
    ref = reference(f["x"], f["m"], f["rho"], kernel, dim, 0.13, 7.0)
    assert np.abs(ref).max() > 0
    np.testing.assert_allclose(f["drhodt"], ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


# -- conservation ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_volume_weighted_density_is_conserved(dim):
    """sum_i (m_i/rho_i) drho_i/dt = 0 to round-off (antisymmetry of the pair terms)."""
    rng = np.random.default_rng(20 + dim)
    n = 150
    kernel = default_kernel(h={1: 0.02, 2: 0.08, 3: 0.15}[dim])
    ctx = make_context(kernel, dim, dp=0.05)
    f = {"x": rng.uniform(0, 1, (n, dim)), "m": rng.uniform(0.5, 1.5, n), "rho": rng.uniform(0.5, 1.5, n),
         "drhodt": np.zeros(n)}
    evaluate_op(make(ctx), f, ctx)
    vol = f["m"] / f["rho"]
    total = np.sum(vol * f["drhodt"])
    scale = np.sum(np.abs(vol * f["drhodt"]))
    assert scale > 0
    assert abs(total) <= 1e-12 * scale, (total, scale)
    # the weighting matters: the plain sum of drho/dt is not conserved by this form
    assert abs(np.sum(f["drhodt"])) > 1e-6 * np.sum(np.abs(f["drhodt"]))


# -- diffusion -------------------------------------------------------------------------------------------------
def lattice(nx, dim):
    g = (np.arange(nx) + 0.5) / nx
    return np.stack(np.meshgrid(*([g] * dim), indexing="ij"), axis=-1).reshape(-1, dim)


def periodic_context(dim, nx, h_over_dp=1.3):
    dp = 1.0 / nx
    kernel = default_kernel(h=h_over_dp * dp)
    return make_context(kernel, dim, bounds=[(0.0, 1.0)] * dim, periodic=(True,) * dim, dp=dp), dp


def test_a_density_bump_spreads_out():
    """A Gaussian density bump on a periodic 2D lattice: drho/dt < 0 at the top, > 0 on the flanks,
    and explicit steps make the peak and the variance of rho decrease monotonically."""
    nx, dim = 32, 2
    ctx, dp = periodic_context(dim, nx)
    op = make(ctx, delta=0.1, c0=10.0)
    x = lattice(nx, dim)
    r2 = np.sum((x - 0.5) ** 2, axis=1)
    rho = 1.0 + 0.2 * np.exp(-r2 / (2 * 0.08**2))
    f = {"x": x, "m": np.full(len(x), dp**dim), "rho": rho.copy(), "drhodt": np.zeros(len(x))}
    evaluate_op(op, f, ctx)
    top = np.argmax(rho)
    assert f["drhodt"][top] < 0
    flank = np.argmin(np.abs(np.sqrt(r2) - 0.2))  # beyond the inflection point at 0.08
    assert f["drhodt"][flank] > 0
    D = op.max_diffusivity(f)
    dt = 0.1 * dp**2 / D
    peaks, variances = [rho.max()], [rho.var()]
    total_mass = f["m"].sum()
    for _ in range(30):
        evaluate_op(op, f, ctx)
        volume = f["m"] / f["rho"]
        f["rho"] += dt * f["drhodt"]
        peaks.append(f["rho"].max())
        variances.append(f["rho"].var())
        # each step moves density between particles without creating any: sum_i V_i rho_i is unchanged
        assert abs(np.sum(volume * f["rho"]) - total_mass) <= 1e-12 * total_mass
    assert np.all(np.diff(peaks) < 0) and np.all(np.diff(variances) < 0)
    assert variances[-1] < 0.9 * variances[0]


@pytest.mark.parametrize("dim", [1, 2])
def test_rate_is_delta_h_c0_times_the_laplacian(dim):
    """For rho = 1 + eps cos(2 pi k x) the term is close to delta h c0 laplacian(rho)."""
    nx = 64 if dim == 1 else 40
    ctx, dp = periodic_context(dim, nx)
    delta, c0, k, eps = 0.1, 10.0, 2, 1e-4
    op = make(ctx, delta=delta, c0=c0)
    x = lattice(nx, dim)
    phase = 2 * np.pi * k * x[:, 0]
    rho = 1.0 + eps * np.cos(phase)
    f = {"x": x, "m": dp**dim * rho, "rho": rho, "drhodt": np.zeros(len(x))}  # uniform volumes dp^d
    evaluate_op(op, f, ctx)
    exact = -delta * ctx.h * c0 * (2 * np.pi * k) ** 2 * eps * np.cos(phase)
    err = np.max(np.abs(f["drhodt"] - exact)) / np.max(np.abs(exact))
    assert err < 0.03, err  # measured: 0.3 % (1D), 1.4 % (2D)


# -- end to end: a scenario with the term ---------------------------------------------------------------------
def _taylor_green():
    for parent in pathlib.Path(__file__).resolve().parents:
        p = parent / "scenarios" / "taylor_green_2d.yaml"
        if p.exists():
            return p
    pytest.skip("scenarios/taylor_green_2d.yaml (sphframe's repository) not found")


def test_taylor_green_with_delta_sph_runs(tmp_path):
    from sphframe.scenario.build import build_from_file

    overrides = ["particles.0.initial_condition.n_per_side=20", "kernel.h=0.05",
                 "terms.3={name: delta_sph, c0: 10.0}"]
    sim = build_from_file(_taylor_green(), overrides)
    assert "term:delta_sph" in sim.compiled_terms
    assert "sphframe_delta_sph.delta_sph" in sim.loop_source  # the fused loop calls the plugin's function
    sim.run(max_steps=5)
    assert sim.step == 5
    for name in sim.allocated_fields:
        assert np.isfinite(sim.fields[name]).all(), name


# -- correction: antuono (Antuono et al. 2010) -------------------------------------------------------------------
def run_parts(op, f, ctx):
    """Evaluate a composite term part by part (the builder's order: the gradient loop, then the diffusion)."""
    n, dim = f["x"].shape
    f.setdefault("delta_grad_rho", np.zeros((n, dim)))
    f.setdefault("delta_renorm", np.zeros((n, dim, dim)))
    for part in op.parts():
        evaluate_op(part, f, ctx)
    return f


def antuono_reference(x, m, rho, kernel, dim, delta, c0):
    """O(N^2) NumPy: L_i = [sum_j grad_i W_ij (x) (x_j - x_i) V_j]^-1, g_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j,
    psi_ij = 2 (rho_j - rho_i) - (g_i + g_j) . (x_j - x_i), drho_i/dt = delta h c0 sum_j psi_ij r_ji.grad_i W_ij /
    (r^2 + 0.01 h^2) V_j."""
    h = kernel.h
    dx, r, inside, grad = all_pairs(x, kernel, dim)
    V = m / rho
    B = np.einsum("ija,ijb,j->iab", grad, -dx, V)
    g0 = np.einsum("ij,ija,j->ia", rho[None, :] - rho[:, None], grad, V)
    g = np.linalg.solve(B, g0[..., None])[..., 0]
    psi = 2 * (rho[None, :] - rho[:, None]) - np.einsum("ija,ija->ij", g[:, None, :] + g[None, :, :], -dx)
    pair = psi * np.einsum("ijd,ijd->ij", -dx, grad) / (r**2 + 0.01 * h**2) * V[None, :]
    return delta * h * c0 * np.sum(np.where(inside, pair, 0.0), axis=1), g


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_antuono_matches_numpy_reference(dim):
    rng = np.random.default_rng(30 + dim)
    n = {1: 60, 2: 150, 3: 250}[dim]
    kernel = default_kernel(h={1: 0.05, 2: 0.12, 3: 0.22}[dim])
    ctx = make_context(kernel, dim, dp=0.05)
    op = make(ctx, delta=0.13, c0=7.0, correction="antuono")
    assert [p.name for p in op.parts()] == ["delta_sph_gradient", "delta_sph_corrected"]
    f = {"x": rng.uniform(0, 1, (n, dim)), "m": rng.uniform(0.5, 1.5, n), "rho": rng.uniform(0.8, 1.2, n),
         "drhodt": np.full(n, np.nan)}
    run_parts(op, f, ctx)
    ref, g = antuono_reference(f["x"], f["m"], f["rho"], kernel, dim, 0.13, 7.0)
    np.testing.assert_allclose(f["delta_grad_rho"], g, rtol=1e-8, atol=1e-10 * np.abs(g).max())
    np.testing.assert_allclose(f["drhodt"], ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def jittered(nx, dim, amp, seed):
    dp = 1.0 / nx
    return lattice(nx, dim) + np.random.default_rng(seed).uniform(-amp, amp, (nx**dim, dim)) * dp, dp


def test_antuono_vanishes_for_a_linear_density_where_molteni_does_not():
    """rho linear in x on a jittered lattice: the renormalised gradient is the exact one and the corrected term
    is zero to round-off in the interior (full supports); Molteni & Colagrossi's form is not (its Laplacian is
    first-order inconsistent on a disordered arrangement)."""
    x, dp = jittered(24, 2, 0.1, 1)
    ctx = make_context(default_kernel(h=1.3 * dp), 2, bounds=[(0.0, 1.0)] * 2, periodic=(False, False), dp=dp)
    rho = 1 + 0.1 * x[:, 0] - 0.05 * x[:, 1]
    inner = np.all((x > 0.25) & (x < 0.75), axis=1)
    base = {"x": x, "m": np.full(len(x), dp**2), "rho": rho}
    fc = run_parts(make(ctx, correction="antuono"), {**base, "drhodt": np.zeros(len(x))}, ctx)
    fm = {**base, "drhodt": np.zeros(len(x))}
    evaluate_op(make(ctx), fm, ctx)
    np.testing.assert_allclose(fc["delta_grad_rho"][inner], [[0.1, -0.05]] * int(inner.sum()), atol=1e-12)
    assert np.abs(fc["drhodt"][inner]).max() < 1e-12
    assert np.abs(fm["drhodt"][inner]).max() > 1e-3  # measured 2.9e-2


@pytest.mark.parametrize("dim", [2, 3])
def test_antuono_conserves_the_volume_weighted_density(dim):
    """psi_ij is antisymmetric, so sum_i (m_i / rho_i) drho_i/dt = 0 to round-off for the corrected form too."""
    rng = np.random.default_rng(40 + dim)
    n = 150
    kernel = default_kernel(h={2: 0.1, 3: 0.2}[dim])
    ctx = make_context(kernel, dim, dp=0.05)
    f = run_parts(make(ctx, correction="antuono"), {"x": rng.uniform(0, 1, (n, dim)), "m": rng.uniform(0.5, 1.5, n),
                                                    "rho": rng.uniform(0.5, 1.5, n), "drhodt": np.zeros(n)}, ctx)
    w = f["m"] / f["rho"] * f["drhodt"]
    assert np.abs(w).sum() > 0 and abs(w.sum()) <= 1e-12 * np.abs(w).sum()


def test_antuono_parts_keep_the_contract(sphframe_contracts):
    from sphframe_delta_sph.delta_sph import DeltaSPHGradient, _CorrectedDiffusion

    for part in (DeltaSPHGradient, _CorrectedDiffusion):
        sphframe_contracts.check_metadata(part)
        for dim in (2, 3):
            sphframe_contracts.check_declared_fields(part, {**PARAMS, "correction": "antuono"}, dim=dim)
    with pytest.raises(Exception, match="correction"):
        DeltaSPH.Params.model_validate({**PARAMS, "correction": "marrone"})


def test_taylor_green_with_the_antuono_correction_runs():
    from sphframe.scenario.build import build_from_file

    sim = build_from_file(_taylor_green(), ["particles.0.initial_condition.n_per_side=20", "kernel.h=0.05",
                                            "terms.3={name: delta_sph, c0: 10.0, correction: antuono}"])
    assert {"term:delta_sph_gradient", "term:delta_sph_corrected"} <= set(sim.compiled_terms)
    assert "delta_grad_rho" in sim.allocated_fields
    sim.run(max_steps=5)
    assert np.isfinite(sim.fields["rho"]).all()


@pytest.mark.parametrize("dim", [2, 3])
def test_antuono_keeps_the_plain_gradient_where_the_matrix_is_singular(dim):
    """Particles on one line (a one-sided, rank-one neighbourhood): the renormalisation matrix is singular, so the
    gradient stays the plain sum_j (rho_j - rho_i) grad_i W_ij V_j."""
    n, dp = 7, 0.05
    kernel = default_kernel(h=1.3 * dp)
    ctx = make_context(kernel, dim, dp=dp)
    x = np.zeros((n, dim))
    x[:, 0] = np.arange(n) * dp
    rho = 1.0 + 0.3 * x[:, 0] ** 2
    f = run_parts(make(ctx, correction="antuono"), {"x": x, "m": np.full(n, dp**dim), "rho": rho,
                                                    "drhodt": np.zeros(n)}, ctx)
    grad = all_pairs(x, kernel, dim)[3]
    plain = np.einsum("ij,ija,j->ia", rho[None, :] - rho[:, None], grad, dp**dim / rho)
    assert np.abs(plain).max() > 0
    np.testing.assert_allclose(f["delta_grad_rho"], plain, rtol=1e-12, atol=1e-14)
