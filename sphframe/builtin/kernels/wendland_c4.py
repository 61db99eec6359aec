"""Wendland C4 kernel (Wendland 1995; normalisations of Dehnen & Aly 2012)."""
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
    return t2 * t2 * t2 * ((35.0 / 12.0) * q * q + 3.0 * q + 1.0)


@njit(**JIT)
def _df(q):
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return -(14.0 / 3.0) * q * (1.0 + 2.5 * q) * t2 * t2 * t


_SIGMA = {1: 27.0 / 32.0, 2: 9.0 / (4.0 * math.pi), 3: 495.0 / (256.0 * math.pi)}


class WendlandC4Kernel(Kernel):
    """Wendland C4 kernel (the function psi_{4,2}), support 2h.

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = (1 - q/2)**6 (35/12 q**2 + 3 q + 1)    for 0 <= q < 2
             = 0                                       for q >= 2

    ``sigma_1 = 27/32``, ``sigma_2 = 9/(4 pi)``, ``sigma_3 = 495/(256 pi)``.

    The same f is used in every dimension.  In 1D this is *not* the lowest-degree C4 Wendland
    function ((1 - q/2)**5 (2 q**2 + 5q/2 + 1), sigma_1 = 3/4), but psi_{4,2} is positive definite
    on R^d for all d <= 3, so in 1D it is a valid C4 kernel; sigma_1 = 27/32 is its exact 1D
    normalisation.

    Reference: H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial
    functions of minimal degree", Adv. Comput. Math. 4, 389-396 (1995); W. Dehnen and H. Aly,
    "Improving convergence in smoothed particle hydrodynamics simulations without pairing
    instability", Mon. Not. R. Astron. Soc. 425, 1068-1082 (2012).
    """

    name = "wendland_c4"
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
