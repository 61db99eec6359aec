"""Ideal gas."""
from __future__ import annotations

import math
from typing import ClassVar

from numba import njit
from pydantic import Field

from ...compile.flags import JIT
from ...components.base import Compiled, Params
from ...components.eos import EquationOfState


@njit(**JIT)
def pressure(rho, U, c):
    return (c[0] - 1.0) * rho * U


@njit(**JIT)
def sound_speed(rho, U, c):
    return math.sqrt(max(c[0] * (c[0] - 1.0) * U, 0.0))


@njit(**JIT)
def temperature(rho, U, c):
    return U / c[1]


@njit(**JIT)
def energy(rho, T, c):
    return c[1] * T


@njit(**JIT)
def _particle(i, rho, U, p, cs, T, c):
    p[i] = pressure(rho[i], U[i], c)
    cs[i] = sound_speed(rho[i], U[i], c)
    T[i] = temperature(rho[i], U[i], c)


class IdealGas(EquationOfState):
    """Ideal gas with constant adiabatic index.

    .. math:: p = (\\gamma - 1)\\rho U,\\qquad c = \\sqrt{\\gamma (\\gamma - 1) U},\\qquad T = U / c_v

    Reference: Landau & Lifshitz, Fluid Mechanics, sec. 80; Monaghan (1992) ARA&A 30, 543.
    """

    name: ClassVar[str] = "ideal_gas"
    reference: ClassVar[str] = "Landau & Lifshitz, Fluid Mechanics (1987) sec. 80"
    caloric: ClassVar[bool] = True

    class Params(Params):
        gamma: float = Field(1.4, gt=1, description="adiabatic index gamma")
        c_v: float = Field(1.0, gt=0, description="specific heat at constant volume (for T only)",
                           json_schema_extra={"units": "length2 time-2 temperature-1"})

    reads: ClassVar[tuple] = ("rho", "U")
    writes: ClassVar[tuple] = ("p", "c", "T")
    pressure = staticmethod(pressure)
    sound_speed = staticmethod(sound_speed)
    temperature = staticmethod(temperature)
    energy = staticmethod(energy)

    def constants(self):
        return (float(self.params.gamma), float(self.params.c_v))

    def compiled(self) -> Compiled:
        return Compiled(particle=_particle, constants=self.constants())

    def heat_capacity(self) -> float:
        """c_v."""
        return float(self.params.c_v)
