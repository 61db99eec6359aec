"""A uniform linear drag: the smallest complete sphframe term."""
from __future__ import annotations

from typing import ClassVar

from numba import njit
from pydantic import Field

from sphframe import Compiled, Params, Term
from sphframe.compile.flags import JIT  # sphframe's own options: cache=True, error_model="numpy", ...


# Compiled functions must be module-level njit functions: the fused loop imports them by name,
# which is what lets numba cache that loop on disk.  Per-particle form: (i, *arrays, c) with
# arrays = reads then writes; write only entry i.
@njit(**JIT)
def _particle(i, v, dvdt, c):
    gamma = c[0]
    for d in range(v.shape[1]):
        dvdt[i, d] -= gamma * v[i, d]


class LinearDragParams(Params):  # sphframe.Params: unknown keys are rejected (extra="forbid")
    gamma: float = Field(gt=0, description="drag rate gamma", json_schema_extra={"units": "time-1"})


class LinearDrag(Term):
    """Uniform linear drag.

    .. math:: \\frac{dv_i}{dt} \\mathrel{-}= \\gamma\\, v_i

    Each velocity decays as ``exp(-gamma t)`` when nothing else acts.  Reference: Stokes drag on a
    sphere, F = -6 pi mu a v (G. G. Stokes, Trans. Camb. Phil. Soc. 9, 8 (1851)), written per unit
    mass as -gamma v.
    """

    name: ClassVar[str] = "linear_drag"
    category: ClassVar[str] = "body_force"
    reference: ClassVar[str] = "G. G. Stokes, Trans. Camb. Phil. Soc. 9, 8 (1851)"
    Params = LinearDragParams
    #: parameters sphframe's contract suite builds it with (it has a required one)
    example_params: ClassVar[dict] = {"gamma": 0.5}
    reads: ClassVar[tuple] = ("v",)
    writes: ClassVar[tuple] = ("dvdt",)

    def compiled(self) -> Compiled:
        return Compiled(particle=_particle, constants=(float(self.params.gamma),))
