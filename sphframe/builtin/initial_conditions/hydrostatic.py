"""Hydrostatic lattice: a liquid at rest under gravity, its pressure and density set from the depth."""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from .lattice import Lattice, LatticeParams


class HydrostaticParams(LatticeParams):
    gravity: float = Field(gt=0, description="magnitude g of the gravity acting along -y (2D) / -z (3D); the same as "
                           "the scene's body_force", json_schema_extra={"units": "length time-2"})
    surface: float | None = Field(None, description="height H of the free surface (default: the region's upper "
                                  "bound on the vertical axis)", json_schema_extra={"units": "length"})

    @model_validator(mode="after")
    def _hydro(self):
        if self.density is None:
            raise ValueError("hydrostatic_lattice needs 'density' (the reference density rho0), not 'mass'")
        return self


class HydrostaticLattice(Lattice):
    """A lattice of liquid at rest with the incompressible hydrostatic profile under gravity g along the
    vertical axis (y in 2D, z in 3D) below a free surface at height H (close to, not exactly, a weakly
    compressible scene's discrete equilibrium: the pressure takes rho0 where the column's density is rho_i,
    so it rings acoustically about its equilibrium at first; ``fill`` with ``gravity`` says more):

    .. math:: p_i = \\rho_0 g (H - y_i), \\qquad \\rho_i = \\rho(p_i), \\qquad m_i = \\rho_i \\Delta^d

    with :math:`\\rho(p)` the exact inverse of the scene's equation of state
    (``EquationOfState.density_of_pressure``; Tait: :math:`\\rho_0 [p/B + 1]^{1/\\gamma}`).  The masses
    follow the density, so summation density recovers :math:`\\rho_i` inside the liquid.  The lattice
    is that of ``lattice`` (same parameters, ``density`` = :math:`\\rho_0`); velocities start at zero
    unless given.  Without it a liquid released at uniform density starts with zero pressure and
    falls into its hydrostatic state through a pressure wave (the initial shock).

    Reference: Monaghan (1994) JCP 110, 399 (hydrostatic start of weakly compressible SPH);
    Adami, Hu & Adams (2012) JCP 231, 7057 (hydrostatic tank test).
    """

    name: ClassVar[str] = "hydrostatic_lattice"
    reference: ClassVar[str] = "Monaghan (1994) JCP 110, 399; Adami, Hu & Adams (2012) JCP 231, 7057"
    Params = HydrostaticParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho", "T", "U")

    def assumed_gravity(self) -> float:
        return float(self.params.gravity)

    def generate(self, context) -> dict:
        p = self.params
        eos = context.eos
        if eos is None:
            raise ValueError("hydrostatic_lattice needs an equation_of_state to turn the pressure into a density")
        out = super().generate(context)
        dim = context.dim
        if dim < 2:
            raise ValueError("hydrostatic_lattice needs at least two dimensions (gravity along y or z)")
        lo, hi, _, sp = self._geometry(dim)
        H = float(hi[-1]) if p.surface is None else float(p.surface)
        rho = hydrostatic_density(eos, p.density, p.gravity, H, out["x"][:, -1], out.get("T"), "hydrostatic_lattice")
        out["rho"] = rho
        out["m"] = rho * float(np.prod(sp))
        return out


def hydrostatic_density(eos, rho0, g, surface, z, T, who) -> np.ndarray:
    """The density of the hydrostatic pressure :math:`p = \\rho_0 g (H - z)` at heights ``z`` below the
    free surface ``H``, through the EOS inversion (``density_of_pressure``); ``who`` names the caller in
    the error for an EOS without one."""
    rho = eos.density_of_pressure(rho0 * g * (surface - z), T)
    if rho is None:
        raise ValueError(f"equation of state '{eos.name}' gives no density of a pressure (density_of_pressure), "
                         f"which {who} needs; use one that does (tait)")
    return np.asarray(rho, dtype=float)


def check_gravity(sim) -> None:
    """Refuse a scene whose initial condition assumes a gravity (``InitialCondition.assumed_gravity``:
    ``hydrostatic_lattice``, ``fill`` with ``gravity``) that differs from the body acceleration of its
    terms (``Term.body_acceleration``, summed): the start would not be at rest."""
    from ...errors import ScenarioError

    from ...components.term import total_body_acceleration

    g = total_body_acceleration(sim.terms, sim.dim)
    g = np.zeros(sim.dim) if g is None else g
    for k, ic in enumerate(getattr(sim, "initial_conditions", ())):
        grav = ic.assumed_gravity() if hasattr(ic, "assumed_gravity") else None
        if grav is None:  # by contract (InitialCondition.assumed_gravity), whatever the condition's name
            continue
        want = np.zeros(sim.dim)
        want[-1] = -float(grav)
        if not np.allclose(g, want, rtol=1e-9, atol=1e-12 * max(1.0, float(grav))):
            raise ScenarioError(
                f"{ic.name} has gravity {float(grav):g} along -{'xyz'[sim.dim - 1]}, i.e. an "
                f"acceleration {want.tolist()}, but the scene's body forces add up to {g.tolist()}; give the "
                f"same gravity to both (body_force acceleration and the initial condition's 'gravity')",
                path=f"particles[{k}].initial_condition.gravity")
