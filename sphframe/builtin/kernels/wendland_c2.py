"""Wendland C2 kernel (Wendland 1995; normalisations of Dehnen & Aly 2012)."""
from __future__ import annotations

import math

from numba import njit

from ...compile.flags import JIT
from ...components.kernel import Kernel


@njit(**JIT)
def _f(q):
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return t2 * t2 * (2.0 * q + 1.0)


@njit(**JIT)
def _df(q):
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * q * t * t * t


_SIGMA = {1: 3.0 / 4.0, 2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)}


class WendlandC2Kernel(Kernel):
    """Wendland C2 kernel (the function psi_{3,1}), support 2h.

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = (1 - q/2)**4 (2 q + 1)    for 0 <= q < 2
             = 0                          for q >= 2

    ``sigma_1 = 3/4``, ``sigma_2 = 7/(4 pi)``, ``sigma_3 = 21/(16 pi)``.

    The same f is used in every dimension.  In 1D this is *not* the lowest-degree C2 Wendland
    function ((1 - q/2)**3 (3q/2 + 1), sigma_1 = 5/8), but psi_{3,1} is positive definite on R^d
    for all d <= 3, so in 1D it is a valid C2 kernel; sigma_1 = 3/4 is its exact 1D normalisation.

    Reference: H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial
    functions of minimal degree", Adv. Comput. Math. 4, 389-396 (1995); W. Dehnen and H. Aly,
    "Improving convergence in smoothed particle hydrodynamics simulations without pairing
    instability", Mon. Not. R. Astron. Soc. 425, 1068-1082 (2012).
    """

    name = "wendland_c2"
    q_max = 2.0
    reference = (
        "H. Wendland, Piecewise polynomial, positive definite and compactly supported radial functions "
        "of minimal degree, Adv. Comput. Math. 4, 389-396 (1995); W. Dehnen and H. Aly, Improving "
        "convergence in smoothed particle hydrodynamics simulations without pairing instability, "
        "MNRAS 425, 1068-1082 (2012)"
    )
    shape = staticmethod(_f)
    shape_derivative = staticmethod(_df)

    sigma = _SIGMA
