"""``pressure_work: own`` of ``navier_stokes_stress`` / ``stress_divergence``: the pressure's work in the
particle's own form, (p_i/rho_i^2) sum_j m_j v_ij.grad W, the viscous work symmetrised.

Against a naive NumPy reference; the exact energy closure of the pair sums (a conserved quantity); a
particle without pressure does no pressure work (the property that keeps T > 0); the default keeps the
former compiled function (bit-identical); and a small violent collision that reaches T < 0 with the
symmetric form (the guard stops it) and keeps T > 0 with the own form, conserving energy."""
import pathlib

import numpy as np
import pytest

from sphframe.builtin.terms import navier_stokes as NS
from sphframe.scenario.build import build_from_file
from sphframe.testing.harness import lucy_pairs
from sphframe.simulation import SimulationError

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _scene(n, d, seed):
    """Random particles, Lucy kernel of support 1: ordered pairs (i, j, dx, r, w, dw/dr / r), and a random
    stress S = -p I + tau with p > 0."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1.5, size=(n, d))
    m = rng.uniform(0.5, 1.5, n)
    v = rng.normal(size=(n, d))
    rho = rng.uniform(1.0, 2.0, n)
    p = rng.uniform(0.1, 2.0, n)
    tau = rng.normal(size=(n, d, d)) * 0.3
    tau = 0.5 * (tau + tau.transpose(0, 2, 1))
    S = tau - p[:, None, None] * np.eye(d)
    pairs = lucy_pairs(x)
    return m, v, rho, p, tau, S, pairs


def _compiled(m, v, rho, p, S, pairs, own):
    n, d = v.shape
    dvdt = np.zeros((n, d))
    dUdt = np.zeros(n)
    for i, j, dx, r, w, dwr in pairs:
        if own:
            NS._div_pair_own(i, j, dx, r, w, dwr, m, rho, p, S, v, dvdt, dUdt, ())
        else:
            NS._div_pair(i, j, dx, r, w, dwr, m, rho, S, v, dvdt, dUdt, ())
    return dvdt, dUdt


@pytest.mark.parametrize("d", [2, 3])
def test_own_form_matches_a_naive_reference(d):
    m, v, rho, p, tau, S, pairs = _scene(30, d, seed=d)
    dvdt, dUdt = _compiled(m, v, rho, p, S, pairs, own=True)
    sym_v, sym_U = _compiled(m, v, rho, p, S, pairs, own=False)
    ref_U = np.zeros(len(m))
    ref_v = np.zeros_like(v)
    for i, j, dx, r, w, dwr in pairs:
        g = dwr * np.asarray(dx)
        vij = v[i] - v[j]
        ref_v[i] += m[j] * (S[i] / rho[i] ** 2 + S[j] / rho[j] ** 2) @ g
        ref_U[i] += m[j] * p[i] / rho[i] ** 2 * (vij @ g)
        ref_U[i] -= 0.5 * m[j] * float(vij @ (tau[i] / rho[i] ** 2 + tau[j] / rho[j] ** 2) @ g)
    np.testing.assert_allclose(dvdt, ref_v, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(dvdt, sym_v)  # the momentum equation is the symmetric one, unchanged
    np.testing.assert_allclose(dUdt, ref_U, rtol=1e-11, atol=1e-11)
    assert np.abs(dUdt - sym_U).max() > 1e-2  # and the energy equation really differs from the symmetric one


@pytest.mark.parametrize("own", [False, True])
def test_both_forms_close_the_energy_balance_exactly(own):
    """sum_i m_i (v_i . dv_i/dt + dU_i/dt) = 0: the pair sums conserve the total energy (to round-off)."""
    m, v, rho, p, tau, S, pairs = _scene(40, 2, seed=7)
    dvdt, dUdt = _compiled(m, v, rho, p, S, pairs, own)
    power = float(np.sum(m * np.einsum("ia,ia->i", v, dvdt)))
    heat = float(np.sum(m * dUdt))
    assert abs(power) > 1.0  # the forces do work ...
    assert abs(power + heat) < 1e-12 * abs(power) * len(m)  # ... and all of it is in U


def test_a_particle_without_pressure_does_no_pressure_work():
    """With tau = 0 and p_0 = 0 the own form leaves U_0 unchanged whatever its neighbours' pressure; the
    symmetric form gives it half of their work (what took the impact zone below T = 0)."""
    m, v, rho, p, tau, S, pairs = _scene(30, 2, seed=3)
    p = p.copy()
    p[0] = 0.0
    S = -p[:, None, None] * np.eye(2)
    _, own = _compiled(m, v, rho, p, S, pairs, own=True)
    _, sym = _compiled(m, v, rho, p, S, pairs, own=False)
    assert abs(own[0]) < 1e-14
    assert abs(sym[0]) > 1e-2


def test_default_is_the_former_symmetric_code_path():
    """pressure_work defaults to 'symmetric', which compiles the function used before the option existed."""
    drop = ROOT / "scenarios" / "drop_formation.yaml"
    small = ["particles.0.initial_condition.n_per_side=10", "particles.0.initial_condition.side=6.75"]
    plan = build_from_file(drop, small, compile=False)
    div = next(op for op in plan.ops if op.name == "stress_divergence")
    assert div.compiled().pair is NS._div_pair
    plan = build_from_file(drop, small + ["terms.2.pressure_work=own"], compile=False)
    div = next(op for op in plan.ops if op.name == "stress_divergence")
    assert div.compiled().pair is NS._div_pair_own


SMALL_COLLISION = """\
sphframe: 1
name: small_violent_collision
domain: {dim: 2, bounds: [[-60.0, 60.0], [-60.0, 60.0]]}
boundaries:
  - {name: free, axes: [x, y], leave: keep}
particles:
  - group: left
    initial_condition: {name: lattice, center: [-4.5, 0.0], side: 5.25, n_per_side: 8, placement: nodes,
                        mass: 1.0, temperature: 0.3, velocity: [2.5, 0.0]}
  - group: right
    initial_condition: {name: lattice, center: [4.5, 0.0], side: 5.25, n_per_side: 8, placement: nodes,
                        mass: 1.0, temperature: 0.3, velocity: [-2.5, 0.0]}
kernel: {name: wendland_c2, support: 3.0}
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 4.0}
"""


def test_a_violent_collision_keeps_t_positive_with_the_own_form(tmp_path):
    """Two 8 x 8 van der Waals lattices (the seed's physics) collide head-on at U = 5 (2.5 each): with the seed's
    symmetric work the guard stops the run on T < 0 within the first time unit (measured: t = 0.65); with
    the own form it runs through the impact with T > 0 everywhere and the total energy conserved to 5e-3
    (measured 1.8e-3 to t = 8: the dissipative artificial stress's time-step error)."""
    path = tmp_path / "small.yaml"
    path.write_text(SMALL_COLLISION)
    sym = build_from_file(path)
    with pytest.raises(SimulationError, match="temperature"):
        sym.run()
    sim = build_from_file(path, ["terms.2.pressure_work=own"])
    sim.initialise()
    e0 = sim.total_energy()
    t_min = np.inf
    while sim.time < 4.0 - 1e-9:
        sim.run(end_time=4.0, max_steps=20)
        t_min = min(t_min, float(sim.fields["T"].min()))
    assert sim.time == pytest.approx(4.0)
    assert t_min > 0.2
    assert abs(sim.total_energy() - e0) < 5e-3 * abs(e0)
