"""Flow past a cylinder at Re = 20 in a channel: Schäfer & Turek (1996) benchmark 2D-1, c_D = 5.5795,
c_L = 0.0106 (scenarios/cylinder_channel_2d.yaml: parabolic velocity inlet and characteristic outlet,
``open_boundary``; walls as solid_wall geometry, the cylinder's wall particles on rings half a spacing and more
below its surface, ``layout: rings``; the force from the pair forces on the cylinder's wall particles,
sphframe.analysis.forces).

The slow test runs the scenario as it is (full channel, D/10, particle shifting) to t = 6 (inflow ramped over
1.5) and averages over t in [3, 6].  Measured (docs/engineering.md, "Flow past a cylinder"; the same scene by
benchmarks/cylinder_channel_2d_budget.py): c_D = 5.415 +- 0.009 (-2.95 %), c_L = +0.0195 (standard deviation
0.075; a 3 s mean is known to about +- 0.008: a mirror-symmetric control run, whose c_L is zero exactly, gives
-0.0023 over [3, 6] and 1 s means from -0.016 to +0.013, so the sign asserted below is ~2.4 such errors from
zero and the size is not resolved), mean inflow speed 0.2000.  Without the shifting
c_D followed the background pressure (-6 % to +5 % for p_background 0.05 to 0.2) and did not converge in dx;
with it, shortened channel, t in [3, 4]: -16.9 %, -3.0 %, -0.4 % at D/4.9, D/10, D/14.9.  The bounds are
what was measured with a margin: c_D within 4 % of 5.58, 0 < c_L < 0.06 (the sign; the size is not
resolved, docs/engineering.md, "The lift's size"), the mean inflow speed within 1.5 % of U = 0.2, no inlet slot left empty.
The fast tests check the rings layout against a naive construction."""
from __future__ import annotations

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CYL = ROOT / "scenarios" / "cylinder_channel_2d.yaml"
SHORT = ["domain.bounds=[[-0.07, 1.3], [0.0, 0.41]]", "particles.0.initial_condition.region.of.0.upper=[1.3, 0.41]",
         "boundaries.0.outlet.position=1.1"]


@pytest.mark.slow
def test_schaefer_turek_1996_2d1_drag():
    from sphframe.analysis.forces import cylinder_run

    r = cylinder_run(CYL, [], end_time=6.0, average_from=0.5)
    assert abs(r["c_D_mean"] - 5.5795) < 0.04 * 5.5795, r["c_D_mean"]
    assert 0.0 < r["c_L_mean"] < 0.06, r["c_L_mean"]
    assert abs(r["U_mean_late"] - 0.2) < 0.003, r["U_mean_late"]
    assert r["holes"] == 0


def test_rings_layout_places_every_wall_particle_at_its_ring_depth():
    """``sphframe.geometry.lattice.rings``: ring k at r = R - (k + 1/2) dx, every particle at that depth with the
    radial unit normal, n_k = round(2 pi r_k / dx) points a ring (so each stands for ~dx^2 of the annulus),
    down to the thickness; a naive reference built here point by point."""
    import numpy as np

    from sphframe.geometry.lattice import rings

    c, R, dx, th = np.array([0.2, 0.2]), 0.05, 0.01, 0.03
    x, depth, n = rings(c, R, dx, th)
    ref = []
    for k in range(3):  # depths 0.005, 0.015, 0.025 <= 0.03
        r = R - (k + 0.5) * dx
        m = int(round(2 * np.pi * r / dx))
        ref += [c + r * np.array([np.cos(2 * np.pi * (j + 0.5 * (k % 2)) / m), np.sin(2 * np.pi * (j + 0.5 * (k % 2)) / m)])
                for j in range(m)]
    ref = np.array(ref)
    assert x.shape == ref.shape and np.allclose(x, ref, atol=1e-15)
    rr = np.linalg.norm(x - c, axis=1)
    assert np.allclose(depth, R - rr) and np.allclose(sorted(set(np.round(depth, 12))), [0.005, 0.015, 0.025])
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0) and np.allclose(n * rr[:, None], x - c)
    annulus = np.pi * (R**2 - (R - 3 * dx) ** 2)
    assert abs(len(x) * dx**2 / annulus - 1) < 0.02  # each particle ~ dx^2 of the annulus
    # down to the centre: the last ring below dx/2 becomes one point at the centre
    x2, d2, _ = rings(c, 0.025, 0.01, 1.0)  # rings at r = 0.02 (13 points), 0.01 (6), the centre (1)
    assert np.allclose(x2[-1], c) and np.isclose(d2[-1], 0.025) and len(x2) == 13 + 6 + 1


def test_rings_layout_in_the_cylinder_scene_and_its_refusal():
    """The scenario's cylinder (``layout: rings``): its particles at 0.045, 0.035, 0.025 from the centre, the
    fluid (the lattice outside r = 0.05) no nearer to them than half a spacing; the channel walls keep the
    lattice.  ``layout: rings`` on a solid that is not a circle is a ScenarioError naming boundaries[1]."""
    import numpy as np

    from sphframe.errors import ScenarioError
    from sphframe.scenario.build import build_from_file

    sim = build_from_file(str(CYL), SHORT)
    off = {name: (o, n) for name, o, n in sim.groups}
    o, n = off["cylinder"]
    xc = sim.fields["x"][o:o + n]
    assert np.allclose(sorted(set(np.round(np.linalg.norm(xc - [0.2, 0.2], axis=1), 12))), [0.025, 0.035, 0.045])
    of, nf = off["fluid"]
    xf = sim.fields["x"][of:of + nf]
    near = np.min(np.linalg.norm(xf[:, None, :] - xc[None, :, :], axis=2))
    assert 0.005 <= near < 0.01, near
    ow, nw = off["channel_walls"]
    yw = sim.fields["x"][ow:ow + nw, 1]
    assert np.allclose(np.sort(np.unique(np.round(yw[yw < 0], 12))), [-0.025, -0.015, -0.005])
    with pytest.raises(ScenarioError, match=r"boundaries\[1\].*layout: rings needs a circle"):
        build_from_file(str(CYL), SHORT + ["boundaries.1.layout=rings"])
