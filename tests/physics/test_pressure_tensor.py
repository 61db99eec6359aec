"""The pressure tensor from the scheme's own pair forces (sphframe.analysis.pressure_tensor).

The sum check: the per-pair forces, recorded by calling each operation's compiled pair function,
add up to the force the compiled loops apply (m dv/dt) on every particle, and across every plane
(method of planes) to the total force on the particles above it, to round-off.  The profile and
the slab formula are checked against each other, the cohesion pair force against a NumPy
reconstruction of its formula, and a body force (not a pair force) must show in the residual.

Scene: a 16 x 24 slab of the seed's vdW liquid (scenarios/slab_vdw_2d.yaml, 384 particles) with the
former Lucy kernels (the scenario's documented overrides; the cohesion formula below is Lucy's), after 30 steps, so that velocities, the viscous stress and the artificial stress are non-zero.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

from sphframe.analysis import pressure_tensor as pt
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
SLAB = ROOT / "scenarios" / "slab_vdw_2d.yaml"
SMALL = ["particles.0.initial_condition.lower=[-6.0,-9.0]", "particles.0.initial_condition.upper=[6.0,9.0]",
         "domain.bounds=[[-6.0,6.0],[-30.0,30.0]]",
         "kernel={name: lucy, h: 3.0}", "terms.1.smoothing_length=6.0", "terms.4.work=reversible",
         "integrator.dt={cfl: 0.1, force: 0.1}"]


@pytest.fixture(scope="module")
def slab():
    sim = build_from_file(SLAB, SMALL)
    sim.run(max_steps=30)
    return sim, pt.pair_forces(sim)


def test_pair_forces_sum_to_the_compiled_force_on_every_particle(slab):
    sim, pf = slab
    assert sim.n == 384
    assert set(pf.force) == {"term:vdw_cohesion", "term:stress_divergence", "term:artificial_stress_force"}
    scale = np.abs(pf.compiled).max()
    assert scale > 0.01
    assert np.abs(pf.residual).max() < 1e-12 * scale * 100
    # every term contributes: leaving any one out breaks the sum
    for label in pf.force:
        rest = sum(pf.on_particles(k) for k in pf.force if k != label)
        assert np.abs(rest - pf.compiled).max() > 1e-6 * scale


def test_pair_forces_are_antisymmetric(slab):
    _, pf = slab
    key = {(a, b): k for k, (a, b) in enumerate(zip(pf.i.tolist(), pf.j.tolist()))}
    rev = np.array([key[(b, a)] for a, b in zip(pf.i.tolist(), pf.j.tolist())])
    for f in pf.force.values():
        assert np.abs(f + f[rev]).max() <= 1e-13 * np.abs(f).max()


def test_method_of_planes_gives_the_total_force_above_each_plane(slab):
    _, pf = slab
    ys = np.linspace(-10.0, 10.0, 23)
    phi = pt.plane_forces(pf, [0.0, 1.0], ys)
    above = np.array([pf.compiled[pf.x[:, 1] > y].sum(0) for y in ys])
    assert np.abs(phi[:, 1]).max() > 1.0          # the slab is not yet in equilibrium: real forces
    assert np.allclose(phi, above, rtol=0, atol=1e-11 * np.abs(phi).max())
    # planes along the periodic axis: every x-plane cuts the slab; the forces balance on the torus
    xs = np.linspace(-6.0, 6.0, 7)
    phix = pt.plane_forces(pf, [1.0, 0.0], xs)
    assert np.isfinite(phix).all() and np.abs(phix[:, 0]).max() > 1.0


def test_ik_profile_integrates_to_the_slab_formula_and_matches_the_planes(slab):
    _, pf = slab
    edges = np.linspace(-14.0, 14.0, 57)
    c, P = pt.profile(pf, [0.0, 1.0], edges, area=12.0)
    width = edges[1] - edges[0]
    sig = pt.slab_surface_tension(pf)
    assert sig["area"] == pytest.approx(12.0)
    assert 0.5 * np.sum(P[:, 1, 1] - P[:, 0, 0]) * width == pytest.approx(sig["sigma"], rel=1e-10)
    # P_yy averaged over a bin = the method-of-planes P_yy averaged over planes in that bin
    k = 28
    planes = np.linspace(edges[k], edges[k + 1], 802)[1:-1]
    mop = pt.plane_forces(pf, [0.0, 1.0], planes)[:, 1].mean() / 12.0
    _, Pc = pt.profile(pf, [0.0, 1.0], edges, area=12.0, kinetic=False)
    assert Pc[k, 1, 1] == pytest.approx(mop, rel=5e-3)
    # the per-particle virial adds up to the same total tensor
    W = pt.particle_virial(pf).sum(0)
    assert (W[1, 1] - W[0, 0]) / (2 * 12.0) == pytest.approx(sig["sigma"], rel=1e-10)


def test_cohesion_pair_force_matches_its_formula(slab):
    """vdw_cohesion: F_ij = 2 a m_i m_j W_H'(r)/r (x_i - x_j), with the Lucy kernel on H = 6."""
    sim, pf = slab
    H, a = 6.0, 2.0
    r = np.linalg.norm(pf.dx, axis=1)
    q = r / H
    dw = np.where(q < 1, 5.0 / (np.pi * H * H) * (-12.0 * q * (1 - q) ** 2) / H, 0.0)  # dW/dr, 2D Lucy
    ref = 2 * a * pf.m[pf.i, None] * pf.m[pf.j, None] * (dw / np.where(r > 0, r, 1))[:, None] * pf.dx
    got = pf.force["term:vdw_cohesion"]
    assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max()


def test_a_body_force_is_not_a_pair_force_and_shows_in_the_residual(tmp_path):
    text = SLAB.read_text().replace("  - {name: heat_conduction, conductivity: 5.0}\n",
                                    "  - {name: body_force, acceleration: [0.0, -0.01]}\n")
    p = tmp_path / "slab_g.yaml"
    p.write_text(text)
    sim = build_from_file(p, SMALL)
    pf = pt.pair_forces(sim)
    assert np.allclose(pf.residual, -pf.m[:, None] * np.array([0.0, -0.01]), rtol=0, atol=1e-12)


def test_central_mechanical_pressure_of_a_uniform_strip(slab):
    """The strip |x| < 3 across the plane y = 0 is the windowed method of planes."""
    _, pf = slab
    r = pt.central_mechanical_pressure(pf, [0.0, 0.0], 3.0, planes=1)
    pyy = pt.plane_forces(pf, [0.0, 1.0], [0.0], window=(-3.0, 3.0, [1.0, 0.0]))[0, 1] / 6.0
    assert r["P"][1] == pytest.approx(pyy, rel=1e-12)
    # the window keeps part of the plane's force: the strip is a genuine selection
    assert abs(pyy * 6.0) < abs(pt.plane_forces(pf, [0.0, 1.0], [0.0])[0, 1])
    # averaged over planes across the square: the mean of the windowed planes
    sq = pt.central_mechanical_pressure(pf, [0.0, 0.0], 3.0, planes=201)
    ys = np.linspace(-3.0, 3.0, 201)
    strip = np.mean([pt.plane_forces(pf, [0.0, 1.0], [y], window=(-3.0, 3.0, [1.0, 0.0]))[0, 1] for y in ys]) / 6.0
    assert sq["P"][1] == pytest.approx(strip, rel=1e-12)
