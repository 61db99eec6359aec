"""delta-SPH density diffusion (Molteni & Colagrossi 2009)."""
from __future__ import annotations

from typing import ClassVar

from numba import njit
from pydantic import Field

from sphframe import Compiled, Params, Term
from sphframe.compile.flags import JIT


@njit(**JIT)
def _pair(i, j, dx, r, w, dwr, m, rho, drhodt, c):
    # c = (2 delta h c0, (0.1 h)^2).  dx = x_i - x_j, grad_i W_ij = dwr * dx, so
    # r_ji . grad_i W_ij = (x_j - x_i) . dx * dwr = -r^2 dwr  (>= 0: dwr <= 0 inside the support).
    drhodt[i] += c[0] * (rho[j] - rho[i]) * (-r * r * dwr) / (r * r + c[1]) * (m[j] / rho[j])


class DeltaSPHParams(Params):
    delta: float = Field(0.1, gt=0, description="dimensionless diffusion coefficient delta (0.1 is the usual value)")
    c0: float = Field(gt=0, description="reference sound speed c0 (that of the equation of state)",
                      json_schema_extra={"units": "length time-1"})


class DeltaSPH(Term):
    """delta-SPH density diffusion in the form of Molteni & Colagrossi (2009).

    .. math::
        \\frac{d\\rho_i}{dt} \\mathrel{+}= \\delta\\, h\\, c_0 \\sum_j
        2 (\\rho_j - \\rho_i) \\frac{\\mathbf{r}_{ji} \\cdot \\nabla_i W_{ij}}{r_{ij}^2 + 0.01 h^2}
        \\frac{m_j}{\\rho_j}

    with ``r_ji = x_j - x_i``.  Since ``grad_i W_ij = W'(r_ij) (x_i - x_j)/r_ij`` and ``W' <= 0``,
    ``r_ji . grad_i W_ij = -r_ij W'(r_ij) >= 0``: particle i gains density from denser neighbours
    and loses it to lighter ones.  The sum is Brookshaw's SPH Laplacian, so the term approximates
    ``delta h c0 laplacian(rho)``: a diffusion with diffusivity ``delta h c0`` that smooths the
    spurious high-frequency density oscillations of weakly compressible SPH.

    Conservation: the pair factor is symmetric in i and j and ``rho_j - rho_i`` antisymmetric, so
    ``sum_i (m_i/rho_i) drho_i/dt = 0`` exactly (the volume-weighted density, not the plain sum
    of ``drho_i/dt``, is conserved).  The particle masses are never changed.

    Parameters: ``delta`` (default 0.1) and the reference sound speed ``c0`` (required; normally
    the equation of state's).  ``h`` is the scenario kernel's smoothing length.

    Reference: D. Molteni and A. Colagrossi, "A simple procedure to improve the pressure evaluation
    in hydrodynamic context using the SPH", Comput. Phys. Commun. 180, 861-872 (2009).
    """

    name: ClassVar[str] = "delta_sph"
    category: ClassVar[str] = "density"
    reference: ClassVar[str] = (
        "D. Molteni and A. Colagrossi, A simple procedure to improve the pressure evaluation in hydrodynamic "
        "context using the SPH, Comput. Phys. Commun. 180, 861-872 (2009)"
    )
    Params = DeltaSPHParams
    #: parameters sphframe's contract suite builds it with (c0 is required)
    example_params: ClassVar[dict] = {"c0": 10.0}
    reads: ClassVar[tuple] = ("m", "rho")
    writes: ClassVar[tuple] = ("drhodt",)

    def compiled(self) -> Compiled:
        h = self.context.h
        p = self.params
        return Compiled(pair=_pair, constants=(2.0 * p.delta * h * p.c0, (0.1 * h) ** 2))

    def max_diffusivity(self, fields) -> float:
        return float(self.params.delta * self.context.h * self.params.c0)
