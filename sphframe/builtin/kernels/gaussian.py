"""Gaussian kernel (Gingold & Monaghan 1977), truncated at q = 3 and shifted to be continuous."""
from __future__ import annotations

import math

from numba import njit

from ...compile.flags import JIT
from ...components.kernel import Kernel

_Q_MAX = 3.0
_E9 = math.exp(-_Q_MAX * _Q_MAX)  # exp(-9), the value subtracted so that f(3) = 0


@njit(**JIT)
def _f(q):
    if q >= 3.0:
        return 0.0
    return math.exp(-q * q) - _E9


@njit(**JIT)
def _df(q):
    if q >= 3.0:
        return 0.0
    return -2.0 * q * math.exp(-q * q)


# Exact normalisation of the truncated, shifted function:
#   1/sigma_1 = 2   int_0^3 (e^{-q^2} - e^{-9})       dq = sqrt(pi) erf(3) - 6 e^{-9}
#   1/sigma_2 = 2pi int_0^3 (e^{-q^2} - e^{-9}) q     dq = pi (1 - 10 e^{-9})
#   1/sigma_3 = 4pi int_0^3 (e^{-q^2} - e^{-9}) q^2   dq = pi^{3/2} erf(3) - 42 pi e^{-9}
_ERF3 = math.erf(_Q_MAX)
_SIGMA = {
    1: 1.0 / (math.sqrt(math.pi) * _ERF3 - 6.0 * _E9),
    2: 1.0 / (math.pi * (1.0 - 10.0 * _E9)),
    3: 1.0 / (math.pi**1.5 * _ERF3 - 42.0 * math.pi * _E9),
}


class TruncatedGaussianKernel(Kernel):
    """Gaussian kernel truncated at q = 3 and shifted so that W is continuous there.

    ``W(r, h) = sigma_d / h**d * f(q)``, ``q = r/h``, with::

        f(q) = exp(-q**2) - exp(-9)    for 0 <= q < 3
             = 0                       for q >= 3

    (f' jumps from -6 exp(-9) ~ -7.4e-4 to 0 at q = 3.)  The normalisation is exact for the
    truncated, shifted function::

        sigma_1 = 1 / (sqrt(pi) erf(3) - 6 exp(-9))
        sigma_2 = 1 / (pi (1 - 10 exp(-9)))
        sigma_3 = 1 / (pi**1.5 erf(3) - 42 pi exp(-9))

    (close to the untruncated 1/sqrt(pi), 1/pi, 1/pi**1.5).

    Reference: R. A. Gingold and J. J. Monaghan, "Smoothed particle hydrodynamics: theory and
    application to non-spherical stars", Mon. Not. R. Astron. Soc. 181, 375-389 (1977).
    """

    name = "gaussian"
    q_max = _Q_MAX
    reference = (
        "R. A. Gingold and J. J. Monaghan, Smoothed particle hydrodynamics: theory and application to "
        "non-spherical stars, MNRAS 181, 375-389 (1977)"
    )
    shape = staticmethod(_f)
    shape_derivative = staticmethod(_df)

    sigma = _SIGMA
