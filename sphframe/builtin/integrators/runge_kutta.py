"""Explicit Runge-Kutta schemes as data (Butcher tableaux), and the predictor-corrector."""
from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from ...components.integrator import Integrator, IntegratorParams
from ._ops import assign_axpy, axpy

TABLEAUX = {
    # name: (A (lower triangular), b, order)
    "euler": ([[]], [1.0], 1),
    "midpoint": ([[], [0.5]], [0.0, 1.0], 2),
    "heun": ([[], [1.0]], [0.5, 0.5], 2),
    "ssprk3": ([[], [1.0], [0.25, 0.25]], [1 / 6, 1 / 6, 2 / 3], 3),
    "rk4": ([[], [0.5], [0.0, 0.5], [0.0, 0.0, 1.0]], [1 / 6, 1 / 3, 1 / 3, 1 / 6], 4),
}


class RKParams(IntegratorParams):
    method: Literal["euler", "midpoint", "heun", "ssprk3", "rk4"] = Field("rk4", description="Butcher tableau")


class _ExplicitRK(Integrator):
    reorderable: ClassVar[bool] = True  # stage buffers live within one step
    tableau: ClassVar[str]

    def _tab(self):
        return TABLEAUX[self.tableau]

    def step(self, sim, dt: float) -> None:
        A, b, _ = self._tab()
        s = len(b)
        f = sim.fields
        pairs = [("x", "v")] + list(sim.evolved)
        y0 = {st: f[st].copy() for st, _ in pairs}
        k = [{st: f[rt].copy() for st, rt in pairs}]  # stage 1: rates at y0 (already evaluated)
        for stage in range(1, s):
            for st, _ in pairs:
                np.copyto(f[st], y0[st])
                for jj, a in enumerate(A[stage]):
                    if a != 0.0:
                        axpy(f[st], a * dt, k[jj][st])
            sim.after_drift()
            sim.evaluate()
            k.append({st: f[rt].copy() for st, rt in pairs})
        for st, _ in pairs:
            np.copyto(f[st], y0[st])
            for jj, bj in enumerate(b):
                if bj != 0.0:
                    axpy(f[st], bj * dt, k[jj][st])
        sim.after_drift()
        sim.evaluate()


class RungeKutta(_ExplicitRK):
    """Explicit Runge-Kutta integrator, the scheme chosen by its Butcher tableau.

    .. math:: y^{n+1} = y^n + \\Delta t \\sum_s b_s k_s,\\qquad k_s = f\\left(y^n + \\Delta t \\sum_{l<s} a_{sl} k_l\\right)

    ``method``: ``euler`` (1st order), ``midpoint``, ``heun`` (2nd), ``ssprk3`` (Shu & Osher 1988,
    3rd), ``rk4`` (classic, 4th; the scheme of Hoover/Posch SPAM work).  All evolved fields
    (positions, velocities, density, energy) are stepped together.
    Reference: Butcher (2008), Numerical Methods for ODEs; Shu & Osher (1988) JCP 77, 439.
    """

    name: ClassVar[str] = "runge_kutta"
    reference: ClassVar[str] = "Butcher (2008) Numerical Methods for ODEs; Shu & Osher (1988) JCP 77, 439"
    Params = RKParams

    def _tab(self):
        return TABLEAUX[self.params.method]

    @property
    def order(self):  # type: ignore[override]
        return self._tab()[2]

    @property
    def evaluations_per_step(self):  # type: ignore[override]
        return len(self._tab()[1])


class PredictorCorrector(_ExplicitRK):
    """Monaghan's predictor-corrector (explicit midpoint), two rate evaluations per step.

    .. math::
        y^{*} = y^n + \\tfrac{\\Delta t}{2} f(y^n),\\qquad y^{n+1} = y^n + \\Delta t\\, f(y^*)

    (written by Monaghan as a half-step corrector :math:`y^{n+1/2} = y^n + \\frac{\\Delta t}{2}f(y^*)`
    followed by :math:`y^{n+1} = 2y^{n+1/2} - y^n`, which is the same update).  Second order.
    Reference: Monaghan (1989) JCP 82, 1; Monaghan (1992) ARA&A 30, 543, sec. 9.
    """

    name: ClassVar[str] = "predictor_corrector"
    reference: ClassVar[str] = "Monaghan (1989) JCP 82, 1; Monaghan (1992) ARA&A 30, 543"
    tableau: ClassVar[str] = "midpoint"
    order: ClassVar[int] = 2
    evaluations_per_step: ClassVar[int] = 2
