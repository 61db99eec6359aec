"""Uniform body force."""
from __future__ import annotations

from typing import ClassVar

from numba import njit
from pydantic import Field

from ...compile.flags import JIT
from ...components.base import Compiled, Params
from ...components.term import Term


@njit(**JIT)
def _particle(i, dvdt, g):
    for d in range(dvdt.shape[1]):
        dvdt[i, d] += g[d]


class BodyForceParams(Params):
    acceleration: list[float] = Field(description="body acceleration vector g (one entry per dimension)",
                                      json_schema_extra={"units": "length time-2"})


class BodyForce(Term):
    """A uniform body force per unit mass (gravity, a driving pressure gradient).

    .. math:: \\frac{dv_i}{dt} \\mathrel{+}= g

    Reference: Morris, Fox & Zhu (1997), JCP 136, 214 (body-force-driven Poiseuille flow).
    """

    name: ClassVar[str] = "body_force"
    category: ClassVar[str] = "body_force"
    reference: ClassVar[str] = "Morris, Fox & Zhu (1997) JCP 136, 214"
    Params = BodyForceParams
    reads: ClassVar[tuple] = ()
    writes: ClassVar[tuple] = ("dvdt",)

    def compiled(self) -> Compiled:
        g = tuple(float(a) for a in self.params.acceleration)
        if len(g) != self.context.dim:
            raise ValueError(f"acceleration has {len(g)} components but the domain is {self.context.dim}D")
        return Compiled(particle=_particle, constants=g)

    def body_acceleration(self) -> tuple[float, ...]:
        """g (walls and the time-step criterion take it from here)."""
        return tuple(float(a) for a in self.params.acceleration)
