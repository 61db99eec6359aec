"""Artificial stress variants: the compressive branch (Monaghan 2000) and the energy term
(``work: reversible | dissipative | none``), each against a naive NumPy reference, plus the
properties the dissipative form promises (exact energy closure, never lowers U)."""
import pathlib

import numpy as np
import pytest

from sphframe.builtin.terms import artificial_stress as AS
from sphframe.scenario.build import build_from_file
from sphframe.testing.harness import lucy_pairs

ROOT = pathlib.Path(__file__).resolve().parents[2]
DROP = ROOT / "scenarios" / "drop_formation.yaml"
SMALL = ["particles.0.initial_condition.n_per_side=20", "particles.0.initial_condition.side=14.25"]


# -- tensor: compressive branch ----------------------------------------------------------------
def _reference_R(S, rho, p_coh, eps, eps_c, tensile_shift, compressive_shift):
    """R = Q diag(-eps max(l,0)/rho^2) Q^T of S - t p_coh I, plus Q' diag(-eps_c max(-l',0)/rho^2) Q'^T of
    S - k p_coh I, by numpy.linalg.eigh."""
    n, d, _ = S.shape
    R = np.zeros_like(S)
    for i in range(n):
        A = 0.5 * (S[i] + S[i].T)
        lam, Q = np.linalg.eigh(A - tensile_shift * p_coh[i] * np.eye(d))
        R[i] = Q @ np.diag(-eps * np.maximum(lam, 0) / rho[i] ** 2) @ Q.T
        lam, Q = np.linalg.eigh(A - compressive_shift * p_coh[i] * np.eye(d))
        R[i] += Q @ np.diag(-eps_c * np.maximum(-lam, 0) / rho[i] ** 2) @ Q.T
    return R


@pytest.mark.parametrize("d", [1, 2, 3])
@pytest.mark.parametrize("t,k", [(1.0, 0.0), (0.0, 1.0)])
def test_compressive_branch_matches_an_eigendecomposition_reference(d, t, k):
    rng = np.random.default_rng(d)
    n = 40
    S = rng.normal(size=(n, d, d))
    S = 0.5 * (S + S.transpose(0, 2, 1))       # tension and compression mixed, any orientation
    rho = rng.uniform(1.0, 2.0, n)
    p_coh = rng.uniform(-1.5, 0.0, n)
    R = np.zeros_like(S)
    c = (0.3, 0.07, t, k)
    for i in range(n):
        AS._tensor_total_c(i, S, rho, p_coh, R, c)
    ref = _reference_R(S, rho, p_coh, 0.3, 0.07, t, k)
    np.testing.assert_allclose(R, ref, rtol=1e-10, atol=1e-12)
    # both branches add repulsion: R is negative semi-definite in this sign convention (tension positive)
    assert np.all(np.linalg.eigvalsh(0.5 * (R + R.transpose(0, 2, 1))) <= 1e-12)
    # and the compressive branch is really on: it differs from the tensile-only R
    R0 = np.zeros_like(S)
    for i in range(n):
        AS._tensor_any(i, S, rho, R0, 0.3, -t * p_coh[i])
    assert np.abs(R - R0).max() > 1e-3


def test_isotropic_compression_gives_monaghans_positive_pressure_term():
    """For S = -p I with p > 0: R = -eps_c p / rho^2 I (Monaghan 2000: R = 0.01 p/rho^2 in the pressure sign)."""
    S = np.array([[[-2.0, 0.0], [0.0, -2.0]]])
    rho = np.array([1.5])
    R = np.zeros_like(S)
    AS._tensor_c(0, S, rho, R, (0.3, 0.01))
    np.testing.assert_allclose(R[0], -0.01 * 2.0 / 1.5**2 * np.eye(2), rtol=1e-14)


def test_compressive_zero_keeps_the_tensile_only_code_path():
    """Default compressive = 0 compiles exactly the functions used before the option existed (bit-identical).

    The build is planned, not compiled (``compile=False``): the operations and their compiled parts are
    chosen in planning, and numba would only compile the same functions."""
    sim = build_from_file(DROP, SMALL, compile=False)
    tensor = next(op for op in sim.ops if op.name == "artificial_stress_tensor")
    assert tensor.compiled().particle is AS._tensor_total
    sim_c = build_from_file(DROP, SMALL + ["terms.4.compressive=0.01"], compile=False)
    tensor_c = next(op for op in sim_c.ops if op.name == "artificial_stress_tensor")
    assert tensor_c.compiled().particle is AS._tensor_total_c


# -- force and energy: work modes -----------------------------------------------------------------
def _pairs(n, d, seed):
    """Random particles, Lucy kernel of support 1: ordered pairs (i, j, dx, r, w, dw/dr / r)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1.5, size=(n, d))
    m = rng.uniform(0.5, 1.5, n)
    v = rng.normal(size=(n, d))
    R = rng.normal(size=(n, d, d)) * 0.1
    R = 0.5 * (R + R.transpose(0, 2, 1))
    out = lucy_pairs(x)
    return x, m, v, R, out


def _reference_rates(m, v, R, pairs, wdp_inv, nexp, mode):
    n, d = v.shape
    dvdt = np.zeros((n, d))
    dUdt = np.zeros(n)
    for i, j, dx, r, w, dwr in pairs:
        B = (R[i] + R[j]) * (w * wdp_inv) ** nexp
        g = dwr * np.asarray(dx)
        power = float((v[i] - v[j]) @ B @ g)
        if mode == "dissipative" and power > 0:
            continue
        dvdt[i] += m[j] * B @ g
        if mode != "none":
            dUdt[i] -= 0.5 * m[j] * power
    return dvdt, dUdt


def _compiled_rates(m, v, R, pairs, wdp_inv, nexp, mode):
    n, d = v.shape
    dvdt = np.zeros((n, d))
    dUdt = np.zeros(n)
    c = (wdp_inv, float(nexp))
    for i, j, dx, r, w, dwr in pairs:
        if mode == "reversible":
            AS._force(i, j, dx, r, w, dwr, m, R, v, dvdt, dUdt, c)
        elif mode == "dissipative":
            AS._force_dissipative(i, j, dx, r, w, dwr, m, R, v, dvdt, dUdt, c)
        else:
            AS._force_momentum(i, j, dx, r, w, dwr, m, R, dvdt, c)
    return dvdt, dUdt


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("mode", ["reversible", "dissipative", "none"])
def test_force_and_heating_match_a_naive_reference(d, mode):
    x, m, v, R, pairs = _pairs(30, d, seed=10 + d)
    args = (m, v, R, pairs, 1.0 / 0.7, 4)
    dvdt, dUdt = _compiled_rates(*args, mode)
    ref_v, ref_U = _reference_rates(*args, mode)
    np.testing.assert_allclose(dvdt, ref_v, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(dUdt, ref_U, rtol=1e-12, atol=1e-14)
    P = np.sum(m[:, None] * dvdt, axis=0)                       # linear momentum: pair forces antisymmetric
    assert np.abs(P).max() < 1e-12 * np.sum(m[:, None] * np.abs(dvdt))
    if mode != "none":
        dE = np.sum(m * np.sum(v * dvdt, axis=1)) + np.sum(m * dUdt)  # kinetic + internal power
        assert abs(dE) < 1e-12 * np.sum(m * np.abs(dUdt))


@pytest.mark.parametrize("d", [2, 3])
def test_dissipative_heating_never_lowers_U_and_reversible_does(d):
    x, m, v, R, pairs = _pairs(30, d, seed=20 + d)
    _, dU_diss = _compiled_rates(m, v, R, pairs, 1.0 / 0.7, 4, "dissipative")
    _, dU_rev = _compiled_rates(m, v, R, pairs, 1.0 / 0.7, 4, "reversible")
    assert dU_diss.min() >= 0.0 and dU_diss.max() > 0.0
    assert dU_rev.min() < 0.0          # the reversible form can cool: the check above is not vacuous
    # the kinetic energy the dissipative force removes is >= 0 (it only decelerates relative motion)
    dv_diss, _ = _compiled_rates(m, v, R, pairs, 1.0 / 0.7, 4, "dissipative")
    assert np.sum(m * np.sum(v * dv_diss, axis=1)) <= 0.0


def test_the_boolean_work_still_reads_and_means_what_it_did():
    assert AS.ArtificialStressParams(work=True).work == "reversible"
    assert AS.ArtificialStressParams(work=False).work == "none"
    assert AS.ArtificialStressForceParams().work == "reversible"
    with pytest.raises(ValueError):
        AS.ArtificialStressParams(work="sometimes")


def test_dissipative_drop_closes_energy_and_its_heating_is_never_negative():
    """20 x 20 drop, 'dissipative', to t = 10: the total-energy error is a time-step error (it falls
    by more than 2 when dt halves: measured 2.9e-4, 7.2e-5, 2.2e-5 at dt = 0.04, 0.02, 0.01 to t = 20);
    on the state reached, the artificial stress's contribution to dU/dt (dissipative minus none) is
    >= 0 for every particle, while the reversible one cools some."""
    drift = []
    for dt in (0.04, 0.02):
        sim = build_from_file(DROP, SMALL + [f"integrator.dt={dt}", "terms.4.work=dissipative"])
        sim.initialise()
        f = sim.fields
        e0 = float(np.sum(f["m"] * (0.5 * np.sum(f["v"] ** 2, 1) + f["U"])))
        sim.run(end_time=10.0)
        e1 = float(np.sum(f["m"] * (0.5 * np.sum(f["v"] ** 2, 1) + f["U"])))
        drift.append(abs(e1 - e0) / abs(e0))
    assert drift[1] < drift[0] / 2 and drift[1] < 2e-4, drift
    base = SMALL + ["integrator.dt=0.02"]
    rates = {}
    for mode in ("none", "dissipative", "reversible"):
        s = build_from_file(DROP, base + [f"terms.4.work={mode}"])
        s.initialise()
        for k in ("x", "v", "U"):
            s.fields[k][...] = f[k]
        s.evaluate()
        rates[mode] = s.fields["dUdt"].copy()
    heat = rates["dissipative"] - rates["none"]
    rev = rates["reversible"] - rates["none"]
    assert heat.min() >= -1e-12 * np.abs(rates["none"]).max()
    assert heat.max() > 0
    assert rev.min() < -1e-6
