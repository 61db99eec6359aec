"""Tait equation of state (weakly compressible)."""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from numba import njit
from pydantic import Field

from ...compile.flags import JIT
from ...components.base import Compiled, Params
from ...components.eos import EquationOfState


@njit(**JIT)
def pressure(rho, U, c):
    # c = (rho0, c0, gamma, B, p_background)
    return c[3] * ((rho / c[0]) ** c[2] - 1.0) + c[4]


@njit(**JIT)
def sound_speed(rho, U, c):
    return c[1] * (rho / c[0]) ** (0.5 * (c[2] - 1.0))


@njit(**JIT)
def density(p, U, c):
    # the inverse of pressure(); floored where the pressure is below -B + p_background (no real density)
    s = (p - c[4]) / c[3] + 1.0
    return c[0] * max(s, 1e-12) ** (1.0 / c[2])


@njit(**JIT)
def _particle(i, rho, p, cs, c):
    p[i] = pressure(rho[i], 0.0, c)
    cs[i] = sound_speed(rho[i], 0.0, c)


class TaitParams(Params):
    rho0: float = Field(1.0, gt=0, description="reference density", json_schema_extra={"units": "mass length-3"})
    c0: float = Field(gt=0, description="reference sound speed (typically 10 x the maximum flow speed)",
                      json_schema_extra={"units": "length time-1"})
    gamma: float = Field(7.0, ge=1, description="exponent (7 for water)")
    p_background: float = Field(0.0, description="background pressure added to p",
                                json_schema_extra={"units": "mass length-1 time-2"})


class Tait(EquationOfState):
    """Tait equation of state for weakly compressible liquids.

    .. math:: p = B\\left[\\left(\\frac{\\rho}{\\rho_0}\\right)^{\\gamma} - 1\\right] + p_b,\\qquad
              B = \\frac{\\rho_0 c_0^2}{\\gamma},\\qquad c = c_0 \\left(\\frac{\\rho}{\\rho_0}\\right)^{(\\gamma-1)/2}

    and its inverse :math:`\\rho = \\rho_0 [(p - p_b)/B + 1]^{1/\\gamma}` (``density``).

    Reference: Monaghan (1994), Simulating free surface flows with SPH, JCP 110, 399; Batchelor (1967).
    """

    name: ClassVar[str] = "tait"
    reference: ClassVar[str] = "Monaghan (1994) JCP 110, 399"
    Params = TaitParams
    reads: ClassVar[tuple] = ("rho",)
    writes: ClassVar[tuple] = ("p", "c")
    pressure = staticmethod(pressure)
    sound_speed = staticmethod(sound_speed)
    density = staticmethod(density)

    def density_of_pressure(self, p, T=None):
        """Exact inverse of the Tait relation, :math:`\\rho = \\rho_0 [(p - p_b)/B + 1]^{1/\\gamma}`; a
        pressure at or below :math:`p_b - B` has no density (``ValueError``).  ``T`` is ignored."""
        rho0, _, gamma, B, pb = self.constants()
        s = (np.asarray(p, dtype=float) - pb) / B + 1.0
        if np.any(s <= 0):
            raise ValueError(f"a pressure of {float(np.min(p)):.6g} is below the Tait limit p_background - B = "
                             f"{pb - B:.6g}: it has no density")
        return rho0 * s ** (1.0 / gamma)

    def constants(self):
        p = self.params
        return (float(p.rho0), float(p.c0), float(p.gamma), float(p.rho0 * p.c0**2 / p.gamma), float(p.p_background))

    def compiled(self) -> Compiled:
        return Compiled(particle=_particle, constants=self.constants())
