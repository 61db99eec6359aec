"""Quintic B-spline (M6) kernel of Morris (1996), after Schoenberg (1946)."""
from __future__ import annotations

import math

from numba import njit

from ...compile.flags import JIT
from ...components.kernel import Kernel


@njit(**JIT)
def _f(q):
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    t3_2 = t3 * t3
    out = t3_2 * t3_2 * t3
    if q < 2.0:
        t2 = 2.0 - q
        t2_2 = t2 * t2
        out -= 6.0 * t2_2 * t2_2 * t2
        if q < 1.0:
            t1 = 1.0 - q
            t1_2 = t1 * t1
            out += 15.0 * t1_2 * t1_2 * t1
    return out


@njit(**JIT)
def _df(q):
    if q >= 3.0:
        return 0.0
    t3 = 3.0 - q
    t3_2 = t3 * t3
    out = -5.0 * t3_2 * t3_2
    if q < 2.0:
        t2 = 2.0 - q
        t2_2 = t2 * t2
        out += 30.0 * t2_2 * t2_2
        if q < 1.0:
            t1 = 1.0 - q
            t1_2 = t1 * t1
            out -= 75.0 * t1_2 * t1_2
    return out


_SIGMA = {1: 1.0 / 120.0, 2: 7.0 / (478.0 * math.pi), 3: 1.0 / (120.0 * math.pi)}


class QuinticSplineKernel(Kernel):
    """Quintic B-spline (M6) kernel, support 3h.

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = (3-q)**5 - 6 (2-q)**5 + 15 (1-q)**5    for 0 <= q < 1
             = (3-q)**5 - 6 (2-q)**5                  for 1 <= q < 2
             = (3-q)**5                               for 2 <= q < 3
             = 0                                      for q >= 3

    ``sigma_1 = 1/120``, ``sigma_2 = 7/(478 pi)``, ``sigma_3 = 1/(120 pi)`` (exact for this
    f and q_max = 3; the value 3/(359 pi) found in some texts is not).

    Reference: J. P. Morris, "Analysis of smoothed particle hydrodynamics with applications",
    PhD thesis, Monash University (1996); I. J. Schoenberg, Quart. Appl. Math. 4, 45-99 (1946).
    """

    name = "quintic_spline"
    q_max = 3.0
    reference = (
        "J. P. Morris, Analysis of smoothed particle hydrodynamics with applications, PhD thesis, "
        "Monash University (1996); I. J. Schoenberg, Contributions to the problem of approximation of "
        "equidistant data by analytic functions, Quart. Appl. Math. 4, 45-99 (1946)"
    )
    shape = staticmethod(_f)
    shape_derivative = staticmethod(_df)

    sigma = _SIGMA
