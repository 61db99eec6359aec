"""Lucy (1977) quartic kernel."""
from __future__ import annotations

import math

from numba import njit

from ...compile.flags import JIT
from ...components.kernel import Kernel


@njit(**JIT)
def _f(q):
    if q >= 1.0:
        return 0.0
    t = 1.0 - q
    return (1.0 + 3.0 * q) * t * t * t


@njit(**JIT)
def _df(q):
    if q >= 1.0:
        return 0.0
    t = 1.0 - q
    return -12.0 * q * t * t


_SIGMA = {1: 5.0 / 4.0, 2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}


class LucyKernel(Kernel):
    """Lucy's quartic kernel; here h is the support radius (q_max = 1).

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = (1 + 3 q) (1 - q)**3    for 0 <= q < 1
             = 0                       for q >= 1

    ``sigma_1 = 5/4``, ``sigma_2 = 5/pi``, ``sigma_3 = 105/(16 pi)``.

    Reference: L. B. Lucy, "A numerical approach to the testing of the fission hypothesis",
    Astron. J. 82, 1013-1024 (1977).
    """

    name = "lucy"
    q_max = 1.0
    reference = (
        "L. B. Lucy, A numerical approach to the testing of the fission hypothesis, "
        "Astron. J. 82, 1013-1024 (1977)"
    )
    shape = staticmethod(_f)
    shape_derivative = staticmethod(_df)

    sigma = _SIGMA
