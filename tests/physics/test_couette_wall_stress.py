"""The viscous stress of the fluid on a fixed convex no-slip wall (solid_wall, layout: rings, the Schäfer &
Turek cylinder's) against the exact circular Couette torque T = 4 pi mu omega R1^2 R2^2 / (R2^2 - R1^2)
(benchmarks/couette_wall_stress.py; docs/engineering.md, "The viscous stress on a curved wall").

Measured (session 13, particle shifting 0.4, t in [2, 3]): torque error -8.9 % at dx = R1/5, -4.3 % at R1/10,
-3.4 % at R1/15, -2.5 % at R1/20 (first-order convergence from below); the fluid's own profile A r + B / r
carries +3.3 % at R1/5, +1.3 % to +1.5 % finer.  Session 14: the wall's sum on the exact profile put on the run's
particles (``--exact-field``) is -20.6 %, -11.3 %, -5.7 % at R1/5, R1/10, R1/20 (first order).  Session 15: that is
the torque's lever (the wall particle's); with the fluid particle as the lever the same sum reads -0.96 %, -0.94 %,
-0.34 %."""
from __future__ import annotations

import numpy as np
import pytest


def test_exact_couette_torque(bench):
    mod = bench("couette_wall_stress")

    class A:
        nu, omega, r1, r2 = 0.1, 1.0, 0.5, 1.0

    # 4 pi nu omega R1^2 R2^2 / (R2^2 - R1^2) = 4 pi 0.1 0.25 / 0.75
    assert np.isclose(mod.exact_torque(A), 4 * np.pi * 0.1 / 3)


def test_the_wall_torque_of_a_coarse_couette_flow(bench):
    """dx = R1/5 (746 particles, ~2 300 steps): the wall's torque within 12 % (measured -8.9 %), the fluid's own
    profile within 5 % (+3.3 %), u_theta within 6 % of omega R2 in every bin (+1.9 % to +4.7 %, the largest next to
    the turning outer wall, a lattice staircase)."""
    r = bench("couette_wall_stress").main(["--dx", "0.1", "--shifting", "0.4", "--exact-field"])
    assert abs(r["viscous"] / r["exact"] - 1) < 0.12
    # the same wall sum on the exact profile at the run's particles: -20.6 % measured (the sum's own error; the
    # run's flow reads the other way, so the run's torque is nearer the exact one)
    assert -0.28 < r["on_exact"] / r["exact"] - 1 < -0.13, r["on_exact"] / r["exact"]
    assert r["on_exact"] < r["viscous"]
    # that -20.6 % is the torque's lever: Morris's pair force is not central, and with the fluid particle as the
    # lever the same sum on the exact profile reads the exact torque to -1.0 % (the midpoint: -10.8 %)
    wall, mid, fluid, force = r["on_exact_levers"]
    assert wall == r["on_exact"] and wall < mid < fluid
    assert abs(fluid / r["exact"] - 1) < 0.02, fluid / r["exact"]
    assert r["levers"][0] == r["viscous"] and r["levers"][0] < r["levers"][1] < r["levers"][2]
    # but a force has no lever: R1 times the azimuthal force sum on the exact profile reads the exact torque -11.1 %
    # low (the wall stress read at first order low), where the run's own reads +2.0 % (its profile: +3.3 %)
    assert -0.16 < force / r["exact"] - 1 < -0.07, force / r["exact"]
    assert abs(r["levers"][3] / r["exact"] - 1) < 0.04
    assert abs(r["pressure"]) < 0.01 * r["exact"]
    assert abs(r["fluid"] / r["exact"] - 1) < 0.05
    assert np.abs(r["bins"]).max() < 0.06


@pytest.mark.slow
def test_the_wall_torque_converges_with_dx(bench):
    """dx = R1/10 and R1/20: the error shrinks (measured -4.3 %, -2.5 %) and is below 6 % and 3.5 %."""
    couette = bench("couette_wall_stress")
    e10 = couette.main(["--dx", "0.05", "--shifting", "0.4", "--exact-field"])
    e20 = couette.main(["--dx", "0.025", "--shifting", "0.4", "--exact-field"])
    err10 = e10["viscous"] / e10["exact"] - 1
    err20 = e20["viscous"] / e20["exact"] - 1
    assert abs(err10) < 0.06 and abs(err20) < 0.035
    assert abs(err20) < abs(err10)
    # the wall sum on the exact profile converges at first order (measured -11.3 %, -5.7 %)
    s10, s20 = e10["on_exact"] / e10["exact"] - 1, e20["on_exact"] / e20["exact"] - 1
    assert s10 < 0 and s20 < 0 and 1.5 < s10 / s20 < 2.6, (s10, s20)
    # with the fluid particle as the lever it reads the exact torque at both (measured -0.94 %, -0.34 %); the
    # azimuthal force sum reads the wall stress at first order low (measured -6.3 % at R1/10)
    for e in (e10, e20):
        assert abs(e["on_exact_levers"][2] / e["exact"] - 1) < 0.015, e["on_exact_levers"]
    f10, f20 = (e["on_exact_levers"][3] / e["exact"] - 1 for e in (e10, e20))
    assert f10 < 0 and f20 < 0 and 1.5 < f10 / f20 < 2.6, (f10, f20)


def test_pair_torques_levers_differ_by_half_the_pair_moment(bench):
    """pair_torques against a hand sum: two wall particles, three fluid neighbours, arbitrary pair forces; the
    levers give sum x_w x F, sum (x_w + x_f)/2 x F and sum x_f x F (x_f = x_w - d), and the azimuthal force
    sum F . e_theta(x_w)."""
    mod = bench("couette_wall_stress")
    rng = np.random.default_rng(3)
    xw = rng.normal(size=(2, 2))
    pairs, hand = [], np.zeros(5)
    cross = lambda a, b: a[0] * b[1] - a[1] * b[0]
    for a in range(2):
        d, fp, fv = rng.normal(size=(3, 2)), rng.normal(size=(3, 2)), rng.normal(size=(3, 2))
        pairs.append((a, None, d, fp, fv, None, None))
        for q in range(3):
            xf = xw[a] - d[q]
            et = np.array([-xw[a][1], xw[a][0]]) / np.linalg.norm(xw[a])
            hand += [cross(xw[a], fp[q]), cross(xw[a], fv[q]), cross(0.5 * (xw[a] + xf), fv[q]), cross(xf, fv[q]),
                     fv[q] @ et]
    assert np.allclose(mod.pair_torques(pairs, xw), hand, rtol=1e-13, atol=1e-14)


def test_the_mirror_extrapolation_reads_the_wall_stress_of_the_exact_profile_better(bench):
    """dx = R1/5 with ``velocity: mirror`` (solid_wall's first-order fit at the mirror point): R1 times the azimuthal
    force sum on the exact profile reads the wall stress -4.5 % low (measured), against -11.1 % with the Shepard
    mean (the test above): most of the force sum's first-order error on an exact field is the ghost velocity's."""
    r = bench("couette_wall_stress").main(["--dx", "0.1", "--shifting", "0.4", "--exact-field", "--velocity", "mirror"])
    force = r["on_exact_levers"][3] / r["exact"] - 1
    assert -0.07 < force < -0.02, force
