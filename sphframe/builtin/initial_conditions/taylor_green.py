"""Taylor-Green vortex initial condition."""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from ...components.base import Params
from ...components.initial_condition import InitialCondition


class TaylorGreenParams(Params):
    n_per_side: int = Field(50, ge=4, le=10000, description="particles along each side of the periodic square")
    length: float = Field(1.0, gt=0, description="side L of the periodic square [0, L)^2", json_schema_extra={"units": "length"})
    U: float = Field(1.0, gt=0, description="velocity amplitude", json_schema_extra={"units": "length time-1"})
    density: float = Field(1.0, gt=0, description="uniform density rho0", json_schema_extra={"units": "mass length-3"})
    perturbation: float = Field(0.0, ge=0, le=0.5, description="random displacement of the lattice (fraction of spacing)")
    seed: int = Field(0, description="random seed for the perturbation")
    c0: float | None = Field(None, gt=0, description="if given, start from the exact pressure field through a weakly "
                             "compressible density rho = rho0 + p/c0^2 (else uniform density)",
                             json_schema_extra={"units": "length time-1"})


class TaylorGreenVortex(InitialCondition):
    """Taylor-Green vortex on a cell-centred lattice in the periodic square [0, L)^2.

    .. math::
        u = -U\\cos(2\\pi x/L)\\sin(2\\pi y/L),\\quad v = U\\sin(2\\pi x/L)\\cos(2\\pi y/L),\\quad
        \\rho = \\rho_0,\\quad m = \\rho_0 (L/n)^2

    The exact solution decays as :math:`e^{-8\\pi^2 \\nu t/L^2}` (see
    :func:`sphframe.analysis.exact.taylor_green`).
    Reference: Taylor & Green (1937) Proc. R. Soc. A 158, 499; PySPH examples/taylor_green.py.
    """

    name: ClassVar[str] = "taylor_green_vortex"
    metric: ClassVar[str | None] = "taylor_green"
    reference: ClassVar[str] = "Taylor & Green (1937) Proc. R. Soc. A 158, 499"
    Params = TaylorGreenParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho")

    def spacing(self):
        return self.params.length / self.params.n_per_side

    def exact_solution(self) -> dict:
        """``U``, ``length`` L and ``density`` :math:`\\rho_0` of the decaying vortex."""
        p = self.params
        return {"U": float(p.U), "length": float(p.length), "density": float(p.density)}

    def generate(self, context) -> dict:
        if context.dim != 2:
            raise ValueError("the Taylor-Green vortex is two-dimensional (domain.dim: 2)")
        p = self.params
        n, L = p.n_per_side, p.length
        dx = L / n
        a = (np.arange(n) + 0.5) * dx
        X, Y = np.meshgrid(a, a, indexing="ij")
        x = np.stack([X.ravel(), Y.ravel()], axis=1)
        if p.perturbation:
            rng = np.random.default_rng(p.seed)
            x = np.mod(x + rng.uniform(-p.perturbation, p.perturbation, x.shape) * dx, L)
        k = 2 * np.pi / L
        v = np.stack([-p.U * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]),
                      p.U * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])], axis=1)
        N = len(x)
        rho = np.full(N, p.density)
        if p.c0 is not None:
            pres = -0.25 * p.density * p.U**2 * (np.cos(2 * k * x[:, 0]) + np.cos(2 * k * x[:, 1]))
            rho = rho + pres / p.c0**2
        return {"x": x, "v": v, "m": np.full(N, p.density * dx * dx), "rho": rho}
