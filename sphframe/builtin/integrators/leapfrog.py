"""Kick-drift-kick leapfrog."""
from __future__ import annotations

from typing import ClassVar

import numpy as np

from ...components.integrator import Integrator
from ._ops import assign_axpy, axpy


class Leapfrog(Integrator):
    r"""Kick-drift-kick leapfrog (velocity Verlet) with predicted rates, one evaluation per step.

    .. math::
        y^{n+1/2} = y^n + \tfrac{\Delta t}{2} f^n,\quad x^{n+1} = x^n + \Delta t\, v^{n+1/2},\quad
        f^{n+1} = f(x^{n+1}, \tilde y^{n+1}),\quad y^{n+1} = y^{n+1/2} + \tfrac{\Delta t}{2} f^{n+1}

    for every evolved field :math:`y` (velocity, and density / internal energy when evolved).  The
    rates are evaluated with the *predicted* values :math:`\tilde y^{n+1} = y^{n+1/2} + \frac{\Delta
    t}{2}f^n` rather than the half-step values: for position-only forces this is the symplectic
    velocity Verlet scheme; for SPH, whose energy equation and viscous forces depend on the
    velocity, it keeps the scheme second order (evaluating with :math:`v^{n+1/2}` would make the
    energy error first order in :math:`\Delta t`).
    Reference: Verlet (1967) Phys. Rev. 159, 98; Swope et al. (1982) J. Chem. Phys. 76, 637;
    Springel (2005) MNRAS 364, 1105, sec. 4 (predicted velocities in SPH).
    """

    name: ClassVar[str] = "leapfrog"
    reorderable: ClassVar[bool] = True
    reference: ClassVar[str] = "Verlet (1967) Phys. Rev. 159, 98; Springel (2005) MNRAS 364, 1105"
    order: ClassVar[int] = 2
    evaluations_per_step: ClassVar[int] = 1

    def step(self, sim, dt: float) -> None:
        f = sim.fields
        half = self._half_buffers(sim)
        for state, rate in sim.evolved:  # y^{n+1/2}
            assign_axpy(half[state], f[state], 0.5 * dt, f[rate])
        axpy(f["x"], dt, half["v"])
        sim.after_drift()
        for state, rate in sim.evolved:  # predicted values at n+1
            axpy(f[state], dt, f[rate])
        sim.evaluate()
        for state, rate in sim.evolved:
            assign_axpy(f[state], half[state], 0.5 * dt, f[rate])

    @staticmethod
    def _half_buffers(sim) -> dict:
        """The half-step values, one buffer per evolved field, kept on the simulation between steps
        (allocated again only when a field's shape changes); the same arithmetic as copy + axpy."""
        half = sim.__dict__.setdefault("_leapfrog_half", {})
        for state, _ in sim.evolved:
            a = sim.fields[state]
            b = half.get(state)
            if b is None or b.shape != a.shape or b.dtype != a.dtype:
                half[state] = np.empty_like(a)
        return half
