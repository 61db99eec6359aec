"""Periodic boundaries."""
from __future__ import annotations

from typing import ClassVar

from numba import njit, prange

from ...compile.flags import PARALLEL
from ...components.boundary import Boundary


@njit(**PARALLEL)
def _wrap(x, axis, lo, length):
    for i in prange(x.shape[0]):
        s = (x[i, axis] - lo) / length
        x[i, axis] -= length * (s // 1.0)
        if x[i, axis] >= lo + length:  # round-off can land exactly on the upper face
            x[i, axis] = lo


class Periodic(Boundary):
    """Periodic boundary along the given axes.

    A particle leaving through one face re-enters through the opposite one,
    :math:`x \\leftarrow lo + (x - lo) \\bmod L`, and pair distances use the minimum image
    :math:`dx \\leftarrow dx - L\\,\\mathrm{rint}(dx/L)`.  The domain length must be at least twice
    the neighbour cut-off.
    Reference: Allen & Tildesley (1987), Computer Simulation of Liquids, sec. 1.5.2.
    """

    name: ClassVar[str] = "periodic"

    def reorderable(self) -> bool:
        return True
    reference: ClassVar[str] = "Allen & Tildesley (1987) Computer Simulation of Liquids, sec. 1.5.2"
    periodic: ClassVar[bool] = True

    def apply(self, sim) -> None:
        x = sim.fields["x"]
        for a in self.axes:
            lo, hi = sim.bounds[a]
            _wrap(x, a, float(lo), float(hi - lo))
