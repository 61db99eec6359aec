"""Cubic B-spline (M4) kernel of Monaghan & Lattanzio (1985)."""
from __future__ import annotations

import math

from numba import njit

from ...compile.flags import JIT
from ...components.kernel import Kernel


@njit(**JIT)
def _f(q):
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t
    return 0.0


@njit(**JIT)
def _df(q):
    if q < 1.0:
        return -3.0 * q + 2.25 * q * q
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * t * t
    return 0.0


_SIGMA = {1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi}


class CubicSplineKernel(Kernel):
    """Cubic B-spline (M4) kernel, support 2h.

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = 1 - 3/2 q**2 + 3/4 q**3    for 0 <= q < 1
             = 1/4 (2 - q)**3             for 1 <= q < 2
             = 0                          for q >= 2

    ``sigma_1 = 2/3``, ``sigma_2 = 10/(7 pi)``, ``sigma_3 = 1/pi``.

    Reference: J. J. Monaghan and J. C. Lattanzio, "A refined particle method for astrophysical
    problems", Astron. Astrophys. 149, 135-143 (1985).
    """

    name = "cubic_spline"
    q_max = 2.0
    reference = (
        "J. J. Monaghan and J. C. Lattanzio, A refined particle method for astrophysical problems, "
        "Astron. Astrophys. 149, 135-143 (1985)"
    )
    shape = staticmethod(_f)
    shape_derivative = staticmethod(_df)

    sigma = _SIGMA
