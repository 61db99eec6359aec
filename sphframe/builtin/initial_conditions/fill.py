"""Fluid filling a shape of the scene's geometry on a lattice, optionally with a hydrostatic pressure profile."""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from ...components.base import Params
from ...components.initial_condition import InitialCondition
from ...geometry import lattice as _lat
from ...geometry.shapes import Shape


class FillParams(Params):
    region: Shape = Field(description="the shape to fill: box, sphere/circle, cylinder, polygon, half_space, mesh, "
                          "union, intersection, difference (each {type: ..., ...})")
    spacing: float = Field(gt=0, description="lattice spacing", json_schema_extra={"units": "length"})
    origin: list[float] | None = Field(
        None, description="lattice origin: points at origin + (k + 1/2) spacing (default: the domain's lower corner, "
        "else 0), shared with walls so that fluid and wall particles sit on one lattice",
        json_schema_extra={"units": "length"})
    density: float | None = Field(None, gt=0, description="density rho0: mass = rho spacing^dim (give density or mass)",
                                  json_schema_extra={"units": "mass length-3"})
    mass: float | None = Field(None, gt=0, description="particle mass", json_schema_extra={"units": "mass"})
    velocity: list[float] | None = Field(None, description="uniform initial velocity",
                                         json_schema_extra={"units": "length time-1"})
    channel_flow: list[float] | None = Field(
        None, min_length=3, max_length=3, description="plane Poiseuille start [u_max, y_lo, y_hi]: v_x = 4 u_max "
        "(y - y_lo)(y_hi - y)/(y_hi - y_lo)^2 added to the velocity (y the second axis), e.g. a channel's laminar "
        "profile", json_schema_extra={"units": "length time-1, length, length"})
    gravity: float | None = Field(
        None, gt=0, description="hydrostatic start: magnitude g of the gravity along -y (2D) / -z (3D), the same as "
        "the scene's body_force; p = rho0 g (surface - height), rho = rho(p) by the EOS", json_schema_extra={"units": "length time-2"})
    surface: float | None = Field(None, description="hydrostatic start: height of the free surface (default: the "
                                  "highest particle + spacing/2)", json_schema_extra={"units": "length"})
    temperature: float | None = Field(None, gt=0, description="initial temperature", json_schema_extra={"units": "temperature"})

    @model_validator(mode="after")
    def _check(self):
        if (self.mass is None) == (self.density is None):
            raise ValueError("give exactly one of 'mass' or 'density'")
        if self.gravity is not None and self.density is None:
            raise ValueError("a hydrostatic start (gravity) needs 'density' (the reference density rho0), not 'mass'")
        if self.surface is not None and self.gravity is None:
            raise ValueError("'surface' is the free surface of a hydrostatic start: give 'gravity' too")
        return self


class Fill(InitialCondition):
    """Particles on the cell-centred lattice :math:`x_k = o + (k + 1/2)\\Delta` inside a shape of the
    scene (signed distance :math:`\\phi(x_k) < 0`, :mod:`sphframe.geometry`), with mass
    :math:`m = \\rho_0\\Delta^d` (or given), velocity uniform (``velocity``) plus, with ``channel_flow``, the
    plane Poiseuille profile :math:`v_x = 4 u_{max} (y - y_0)(y_1 - y)/(y_1 - y_0)^2`.  With ``gravity`` the liquid starts at rest with the
    incompressible hydrostatic profile below the free surface :math:`H`:

    .. math:: p_k = \\rho_0 g (H - z_k), \\qquad \\rho_k = \\rho(p_k), \\qquad m_k = \\rho_k \\Delta^d,

    close to, not exactly, the discrete equilibrium of a weakly compressible scene: the pressure takes
    :math:`\\rho_0`, not :math:`\\rho_k`, and the walls' particles have their own SPH volume, so the column rings
    acoustically about its equilibrium at first (measured in the 3D tank: the walls push 0.93 % less than the
    weight at t = 0, the ringing decays to +-0.03 % by t = 8-10; docs/engineering.md, "Hydrostatic tank: what
    p0 - rho0 g H is made of").

    :math:`\\rho(p)` the exact inverse of the equation of state (``density_of_pressure``), :math:`z`
    the last axis.  The lattice origin defaults to the domain's lower corner, which the walls use too,
    so a fluid and a wall placed at the same surface never overlap.

    Reference: Adami, Hu & Adams (2012) JCP 231, 7057 (lattice filling, hydrostatic tank);
    Monaghan (1994) JCP 110, 399; Hart (1996) The Visual Computer 12, 527 (signed distances).
    """

    name: ClassVar[str] = "fill"
    reference: ClassVar[str] = "Adami, Hu & Adams (2012) JCP 231, 7057; Hart (1996) Vis. Comput. 12, 527"
    Params = FillParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho", "T")

    @staticmethod
    def example_params(dim):
        """A ball of water on a lattice."""
        return {"region": {"type": "sphere", "center": [0.5] * dim, "radius": 0.3}, "spacing": 0.1, "density": 1.0}

    def assumed_gravity(self):
        return None if self.params.gravity is None else float(self.params.gravity)

    def spacing(self):
        return float(self.params.spacing)

    def origin(self, context) -> np.ndarray:
        p = self.params
        if p.origin is not None:
            if len(p.origin) != context.dim:
                raise ValueError(f"origin needs {context.dim} coordinates")
            return np.asarray(p.origin, float)
        if context.bounds is not None:
            return np.asarray([b[0] for b in context.bounds], float)
        return np.zeros(context.dim)

    def generate(self, context) -> dict:
        p, dim = self.params, context.dim
        p.region.check(dim, "region")
        x = _lat.fill(p.region, dim, p.spacing, self.origin(context), clip=context.bounds)
        if len(x) == 0:
            raise ValueError(f"the region holds no lattice point at spacing {p.spacing:g}")
        n = len(x)
        out = {"x": np.ascontiguousarray(x)}
        vel = np.zeros(dim) if p.velocity is None else np.asarray(p.velocity, float)
        if vel.shape != (dim,):
            raise ValueError(f"velocity needs {dim} components")
        out["v"] = np.tile(vel, (n, 1))
        if p.channel_flow is not None:
            u, y0, y1 = p.channel_flow
            if dim < 2 or not y1 > y0:
                raise ValueError("channel_flow needs two dimensions and y_hi > y_lo")
            y = np.clip(x[:, 1], y0, y1)
            out["v"][:, 0] += 4.0 * u * (y - y0) * (y1 - y) / (y1 - y0) ** 2
        vol = p.spacing**dim
        out["m"] = np.full(n, p.mass if p.mass is not None else p.density * vol)
        if p.density is not None:
            out["rho"] = np.full(n, p.density)
        if p.temperature is not None:
            out["T"] = np.full(n, p.temperature)
        if p.gravity is not None:
            self._hydrostatic(context, out, vol)
        return out

    def _hydrostatic(self, context, out, vol) -> None:
        p, eos = self.params, context.eos
        if context.dim < 2:
            raise ValueError("a hydrostatic start needs at least two dimensions (gravity along y or z)")
        if eos is None:
            raise ValueError("a hydrostatic start needs an equation_of_state to turn the pressure into a density")
        z = out["x"][:, -1]
        H = float(z.max() + p.spacing / 2) if p.surface is None else float(p.surface)
        from .hydrostatic import hydrostatic_density

        out["rho"] = hydrostatic_density(eos, p.density, p.gravity, H, z, out.get("T"), "a hydrostatic start")
        out["m"] = out["rho"] * vol
