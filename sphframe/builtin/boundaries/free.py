"""Free (open) boundaries."""
from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from ...components.boundary import Boundary, BoundaryParams


class FreeParams(BoundaryParams):
    leave: Literal["keep", "error"] = Field(
        "keep", description="particles outside the domain bounds: 'keep' them (they move on and the neighbour search "
        "follows them) or stop the run with an 'error' naming the particle")


class Free(Boundary):
    """Free boundary: nothing acts on the particles.

    Free surfaces need no treatment in SPH (the kernel sum is simply truncated).  With
    ``leave: keep`` (the default) particles may leave the domain box and go on moving; the neighbour
    search spans wherever the particles are.  With ``leave: error`` the run stops, naming the first
    particle found outside the bounds.  Axes that no boundary names are free with ``leave: keep``.
    Reference: Monaghan (1994) JCP 110, 399 (free-surface flows).
    """

    name: ClassVar[str] = "free"

    def reorderable(self) -> bool:
        """``leave: error`` names the particle by its row, so only ``keep`` may be reordered."""
        return self.params.leave == "keep"
    reference: ClassVar[str] = "Monaghan (1994) JCP 110, 399"
    Params = FreeParams

    def apply(self, sim) -> None:
        if self.params.leave == "keep" or sim.bounds is None:
            return
        x = sim.fields["x"]
        for a in self.axes:
            lo, hi = sim.bounds[a]
            out = np.flatnonzero((x[:, a] < lo) | (x[:, a] > hi))
            if out.size:
                from ...errors import SimulationError

                i = int(out[0])
                raise SimulationError(
                    f"particle {i} left the domain along axis {a} (position {x[i, a]:.6g}, bounds [{lo}, {hi}]) "
                    f"and boundaries say leave: error", step=sim.step, time=sim.time, particle=i, quantity="x")
