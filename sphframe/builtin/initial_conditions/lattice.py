"""Regular lattice of particles."""
from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from ...components.base import Params
from ...components.initial_condition import InitialCondition


class LatticeParams(Params):
    shape: Literal["box", "ball"] = Field("box", description="fill a box, or the ball inscribed in it")
    lower: list[float] | None = Field(None, description="lower corner of the box (give lower/upper, or center/side)")
    upper: list[float] | None = Field(None, description="upper corner of the box")
    center: list[float] | None = Field(None, description="centre of a cube/square of edge 'side'")
    side: float | None = Field(None, gt=0, description="edge length of the cube/square", json_schema_extra={"units": "length"})
    spacing: float | None = Field(None, gt=0, description="lattice spacing (give spacing or n_per_side)",
                                  json_schema_extra={"units": "length"})
    n_per_side: int | list[int] | None = Field(None, description="particles along each axis")
    placement: Literal["cell_centred", "nodes"] = Field(
        "cell_centred", description="'cell_centred': points at (k+1/2) spacing (tiles a periodic box); "
        "'nodes': points at k spacing including both faces (n points span the side, spacing = side/(n-1))")
    mass: float | None = Field(None, gt=0, description="particle mass (give mass or density)", json_schema_extra={"units": "mass"})
    density: float | None = Field(None, gt=0, description="density: sets the mass to density * spacing^dim and the initial rho",
                                  json_schema_extra={"units": "mass length-3"})
    velocity: list[float] | None = Field(None, description="uniform initial velocity", json_schema_extra={"units": "length time-1"})
    angular_velocity: float | None = Field(None, description="add a rigid rotation about the region's centre "
                                           "(about the z axis in 3D)", json_schema_extra={"units": "time-1"})
    temperature: float | None = Field(None, gt=0, description="initial temperature (needs a caloric equation of state)",
                                      json_schema_extra={"units": "temperature"})
    internal_energy: float | None = Field(None, description="initial specific internal energy", json_schema_extra={"units": "length2 time-2"})
    jitter: float = Field(0.0, ge=0, le=0.5, description="random displacement of each coordinate, as a fraction of the spacing")
    seed: int = Field(0, description="random seed for the jitter")

    @model_validator(mode="after")
    def _check(self):
        if (self.lower is None) != (self.upper is None):
            raise ValueError("give both 'lower' and 'upper'")
        if (self.center is None) != (self.side is None):
            raise ValueError("give both 'center' and 'side'")
        if (self.lower is None) == (self.center is None):
            raise ValueError("give the region either as lower/upper or as center/side")
        if (self.spacing is None) == (self.n_per_side is None):
            raise ValueError("give exactly one of 'spacing' or 'n_per_side'")
        if (self.mass is None) == (self.density is None):
            raise ValueError("give exactly one of 'mass' or 'density'")
        if self.temperature is not None and self.internal_energy is not None:
            raise ValueError("give at most one of 'temperature' or 'internal_energy'")
        return self


class Lattice(InitialCondition):
    """Particles on a regular square (2D), cubic (3D) or uniform (1D) lattice.

    Points :math:`x_k = lo + (k + 1/2)\\Delta` (cell-centred) or :math:`lo + k\\Delta` (nodes), filling a
    box or the inscribed ball, with mass :math:`m = \\rho_0 \\Delta^d` or given, optional uniform
    velocity (plus an optional rigid rotation :math:`v = \\omega \\hat z \\times (x - c)`), temperature or
    internal energy, and optional random jitter of the positions.
    Reference: Monaghan (2005) Rep. Prog. Phys. 68, 1703 (lattice initialisation); seed paper sec. 3
    (44 x 44 square lattice).
    """

    name: ClassVar[str] = "lattice"
    reference: ClassVar[str] = "Monaghan (2005) Rep. Prog. Phys. 68, 1703"
    Params = LatticeParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho", "T", "U")

    def _geometry(self, dim):
        p = self.params
        if p.lower is not None:
            lo, hi = np.asarray(p.lower, float), np.asarray(p.upper, float)
        else:
            c = np.asarray(p.center, float)
            lo, hi = c - p.side / 2, c + p.side / 2
        if lo.shape != (dim,) or hi.shape != (dim,) or np.any(hi <= lo):
            raise ValueError(f"the lattice region must have {dim} coordinates per corner with upper > lower")
        ext = hi - lo
        if p.n_per_side is not None:
            n = np.broadcast_to(np.asarray(p.n_per_side, int), (dim,)).copy()
            if np.any(n < 1) or (p.placement == "nodes" and np.any(n < 2)):
                raise ValueError("n_per_side must be at least 1 (2 with placement: nodes)")
            sp = ext / (n - 1) if p.placement == "nodes" else ext / n
        else:
            sp = np.full(dim, p.spacing)
            cnt = np.floor(ext / p.spacing + 1e-9)
            if not np.all(np.isfinite(cnt)) or np.any(cnt > 1e8):
                raise ValueError(f"the spacing {p.spacing:g} gives {cnt} particles per axis; at most 1e8 are allowed")
            n = cnt.astype(int) + (1 if p.placement == "nodes" else 0)
        total = float(np.prod(n.astype(float)))
        if not np.all(np.isfinite(sp)) or total > 1e8:
            raise ValueError(f"the lattice would have {total:.3g} particles; at most 1e8 are allowed "
                             f"(check spacing / n_per_side)")
        return lo, hi, n, sp

    def uniform_state(self) -> dict:
        """The given uniform ``temperature`` and ``density`` (those set)."""
        p = self.params
        return {k: float(v) for k, v in (("temperature", p.temperature), ("density", p.density)) if v is not None}

    def spacing(self):
        dim = len(self.params.lower or self.params.center)
        return float(np.mean(self._geometry(dim)[3]))

    def generate(self, context) -> dict:
        p = self.params
        dim = context.dim
        lo, hi, n, sp = self._geometry(dim)
        off = 0.5 if p.placement == "cell_centred" else 0.0
        axes = [lo[d] + (np.arange(n[d]) + off) * sp[d] for d in range(dim)]
        grid = np.meshgrid(*axes, indexing="ij")
        x = np.stack([g.ravel() for g in grid], axis=1)
        if p.shape == "ball":
            c, rad = (lo + hi) / 2, np.min(hi - lo) / 2
            x = x[np.sum((x - c) ** 2, axis=1) <= rad**2 * (1 + 1e-12)]
        if p.jitter:
            rng = np.random.default_rng(p.seed)
            x = x + rng.uniform(-p.jitter, p.jitter, x.shape) * sp
        N = len(x)
        out = {"x": np.ascontiguousarray(x)}
        vel = np.zeros(dim) if p.velocity is None else np.asarray(p.velocity, float)
        if vel.shape != (dim,):
            raise ValueError(f"velocity needs {dim} components")
        out["v"] = np.tile(vel, (N, 1))
        if p.angular_velocity:
            if dim < 2:
                raise ValueError("angular_velocity needs at least two dimensions")
            c = (lo + hi) / 2
            out["v"][:, 0] -= p.angular_velocity * (x[:, 1] - c[1])
            out["v"][:, 1] += p.angular_velocity * (x[:, 0] - c[0])
        vol = float(np.prod(sp))
        out["m"] = np.full(N, p.mass if p.mass is not None else p.density * vol)
        if p.density is not None:
            out["rho"] = np.full(N, p.density)
        if p.temperature is not None:
            out["T"] = np.full(N, p.temperature)
        if p.internal_energy is not None:
            out["U"] = np.full(N, p.internal_energy)
        return out
