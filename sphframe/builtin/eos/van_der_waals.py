"""van der Waals equation of state."""
from __future__ import annotations

import math
from typing import ClassVar, Literal

from numba import njit
from pydantic import Field

from ...compile.flags import JIT
from ...components.base import Compiled, Params
from ...components.eos import EquationOfState

# constants c = (a, b, k_B, c_v)


@njit(**JIT)
def temperature(rho, U, c):
    return (U + c[0] * rho) / c[3]


@njit(**JIT)
def energy(rho, T, c):
    return c[3] * T - c[0] * rho


@njit(**JIT)
def pressure(rho, U, c):
    T = temperature(rho, U, c)
    return rho * c[2] * T / (1.0 - c[1] * rho) - c[0] * rho * rho


@njit(**JIT)
def adiabatic_c2(rho, U, c):
    """(dp/drho)_s = k_B T (1 + k_B/c_v)/(1 - b rho)^2 - 2 a rho (negative inside the spinodal)."""
    T = temperature(rho, U, c)
    one = 1.0 - c[1] * rho
    return c[2] * T * (1.0 + c[2] / c[3]) / (one * one) - 2.0 * c[0] * rho


@njit(**JIT)
def repulsive_c2(rho, U, c):
    T = temperature(rho, U, c)
    one = 1.0 - c[1] * rho
    return max(c[2] * T * (1.0 + c[2] / c[3]) / (one * one), 0.0)


@njit(**JIT)
def sound_speed(rho, U, c):
    """Signal speed for time steps: sqrt of the repulsive part of c_s^2, an upper bound of the
    adiabatic sound speed that stays real inside the spinodal."""
    return math.sqrt(repulsive_c2(rho, U, c))


@njit(**JIT)
def sound_speed_floored(rho, U, c):
    """The adiabatic sound speed, floored at c[4] times the repulsive value inside the spinodal."""
    a2 = adiabatic_c2(rho, U, c)
    r2 = repulsive_c2(rho, U, c)
    return math.sqrt(max(a2, c[4] * c[4] * r2))


@njit(**JIT)
def _particle(i, rho, U, p, cs, T, c):
    p[i] = pressure(rho[i], U[i], c)
    cs[i] = sound_speed(rho[i], U[i], c)
    T[i] = temperature(rho[i], U[i], c)


@njit(**JIT)
def _particle_split(i, rho, rho_lr, U, p, cs, T, p_coh, c):
    # repulsive part on the short density, cohesive part on the long one; T uses the long density
    t = (U[i] + c[0] * rho_lr[i]) / c[3]
    one = 1.0 - c[1] * rho[i]
    T[i] = t
    p[i] = rho[i] * c[2] * t / one
    p_coh[i] = -c[0] * rho_lr[i] * rho_lr[i]
    cs[i] = math.sqrt(max(c[2] * t * (1.0 + c[2] / c[3]) / (one * one), 0.0))


@njit(**JIT)
def _particle_floored(i, rho, U, p, cs, T, c):
    p[i] = pressure(rho[i], U[i], c)
    cs[i] = sound_speed_floored(rho[i], U[i], c)
    T[i] = temperature(rho[i], U[i], c)


class VdWParams(Params):
    a: float = Field(2.0, ge=0, description="attraction parameter a", json_schema_extra={"units": "length5 mass-1 time-2"})
    b: float = Field(0.5, gt=0, description="excluded volume per unit mass b", json_schema_extra={"units": "length3 mass-1"})
    k_B: float = Field(1.0, gt=0, description="Boltzmann constant per unit mass",
                       json_schema_extra={"units": "length2 time-2 temperature-1"})
    c_v: float | None = Field(None, gt=0, description="specific heat at constant volume (default k_B, the 2D value of the seed paper)")
    sound_speed: Literal["repulsive", "adiabatic_floored"] = Field(
        "repulsive", description="signal speed for time steps: 'repulsive' (upper bound, always real) or the adiabatic "
        "speed with a floor inside the spinodal")
    floor: float = Field(0.1, gt=0, le=1, description="for 'adiabatic_floored': floor as a fraction of the repulsive speed")
    cohesion: Literal["local", "long_range"] = Field(
        "local", description="'local': p = p_rep + p_coh on the one SPH density; 'long_range': p (field p) is the repulsive "
        "part only, the cohesive part -a rho_lr^2 (field p_coh) acts through the term 'vdw_cohesion' on its long "
        "smoothing length, and T = (U + a rho_lr)/c_v")


class VanDerWaals(EquationOfState):
    """van der Waals fluid with the caloric relation of Nugent & Posch.

    .. math::
        p = \\frac{\\rho k_B T}{1 - b\\rho} - a\\rho^2,\\qquad U = c_v T - a\\rho,\\qquad T = \\frac{U + a\\rho}{c_v}

    with :math:`c_v = k_B` (2D) by default.  With ``cohesion: long_range`` (Nugent & Posch) the
    field ``p`` is the repulsive part :math:`\\rho k_BT/(1-b\\rho)` on the short density, the
    cohesive part :math:`p_{coh} = -a\\rho_H^2` (field ``p_coh``) is on the long density
    :math:`\\rho_H` (field ``rho_lr``, from the term ``vdw_cohesion``), and
    :math:`T = (U + a\\rho_H)/c_v`; the total pressure is ``p + p_coh``.  Sound speeds:
    :math:`c_s^2 = k_BT(1 + k_B/c_v)/(1-b\\rho)^2 - 2a\\rho` is negative inside the spinodal, so the
    signal speed used for time steps is the repulsive part :math:`k_BT(1+k_B/c_v)/(1-b\\rho)^2`
    (an upper bound), or optionally the adiabatic speed with a floor.
    Reference: Nugent & Posch (2000), PRE 62, 4968; seed paper Meleán, Sigalotti & Hasmy (2006), eq. (4)-(5).
    """

    name: ClassVar[str] = "van_der_waals"
    reference: ClassVar[str] = "Nugent & Posch (2000) PRE 62, 4968; Meleán, Sigalotti & Hasmy (2006) RMF 52, 38"
    caloric: ClassVar[bool] = True
    Params = VdWParams
    reads: ClassVar[tuple] = ("rho", "U")
    writes: ClassVar[tuple] = ("p", "c", "T")
    pressure = staticmethod(pressure)
    sound_speed = staticmethod(sound_speed)
    temperature = staticmethod(temperature)
    energy = staticmethod(energy)

    def constants(self):
        p = self.params
        cv = p.c_v if p.c_v is not None else p.k_B
        return (float(p.a), float(p.b), float(p.k_B), float(cv), float(p.floor))

    def density_limit(self) -> float:
        """1/b: the excluded volume fills space and the repulsive pressure diverges."""
        return 1.0 / float(self.params.b)

    def __init__(self, params=None, context=None):
        super().__init__(params, context)
        if self.params.cohesion == "long_range":
            from ..fields import P_COH, RHO_LR

            if self.params.sound_speed != "repulsive":
                raise ValueError("cohesion: long_range uses the repulsive signal speed; remove 'sound_speed'")
            self.reads = ("rho", "rho_lr", "U")
            self.writes = ("p", "c", "T", "p_coh")
            self.new_fields = (RHO_LR, P_COH)

    def compiled(self) -> Compiled:
        if self.params.cohesion == "long_range":
            f = _particle_split
        else:
            f = _particle if self.params.sound_speed == "repulsive" else _particle_floored
        return Compiled(particle=f, constants=self.constants())

    def long_range_cohesion(self) -> float | None:
        """``a`` with ``cohesion: long_range`` (the cohesive part then comes from ``vdw_cohesion``)."""
        return float(self.params.a) if self.params.cohesion == "long_range" else None

    def heat_capacity(self) -> float:
        """c_v (default k_B)."""
        return float(self.params.c_v if self.params.c_v is not None else self.params.k_B)

    def initial_state(self, fields, given):
        """U = c_v T - a rho from the given T; in long-range mode the cohesive energy uses the long
        density rho_lr (as T does)."""
        if "T" not in given:
            raise ValueError("the initial conditions give no temperature or internal energy")
        r = fields["rho_lr"] if self.params.cohesion == "long_range" and "rho_lr" in fields else fields["rho"]
        return {"U": self.U_of(r, given["T"])}
