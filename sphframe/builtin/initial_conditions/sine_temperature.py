"""A periodic box of particles at rest with a sinusoidal temperature (heat-conduction test)."""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from ...components.base import Params
from ...components.initial_condition import InitialCondition


class SineTemperatureParams(Params):
    n_per_side: int | list[int] = Field(50, description="particles along each axis (one number, or one per axis)")
    lower: list[float] | None = Field(None, description="lower corner of the box (default: the domain's lower bounds)",
                                      json_schema_extra={"units": "length"})
    upper: list[float] | None = Field(None, description="upper corner of the box (default: the domain's upper bounds)",
                                      json_schema_extra={"units": "length"})
    density: float = Field(1.0, gt=0, description="density rho0: the mass is rho0 * cell volume",
                           json_schema_extra={"units": "mass length-3"})
    T0: float = Field(1.0, gt=0, description="mean temperature", json_schema_extra={"units": "temperature"})
    amplitude: float = Field(0.1, description="amplitude A of the sinusoid (|A| < T0)",
                             json_schema_extra={"units": "temperature"})
    axis: int = Field(0, ge=0, le=2, description="axis along which T varies (0: x, 1: y, 2: z)")
    modes: int = Field(1, ge=1, description="whole wavelengths across the box: k = 2 pi modes / L")

    @model_validator(mode="after")
    def _check(self):
        if (self.lower is None) != (self.upper is None):
            raise ValueError("give both 'lower' and 'upper', or neither (then the domain bounds are used)")
        if abs(self.amplitude) >= self.T0:
            raise ValueError(f"|amplitude| ({abs(self.amplitude):g}) must be below T0 ({self.T0:g}) "
                             "so that T stays positive")
        n = self.n_per_side if isinstance(self.n_per_side, list) else [self.n_per_side]
        if not n or any(k < 1 for k in n):
            raise ValueError("n_per_side must be at least 1")
        if any(k > 10**8 for k in n):
            raise ValueError("at most 1e8 particles are allowed")
        return self


def box_of(p: SineTemperatureParams, bounds, dim: int):
    """(lower, upper) of the box the initial condition fills: its own corners or the domain's bounds."""
    if p.lower is not None:
        lo, hi = np.asarray(p.lower, float), np.asarray(p.upper, float)
    elif bounds is not None:
        b = np.asarray(bounds, float)
        lo, hi = b[:, 0], b[:, 1]
    else:
        raise ValueError("give the box ('lower'/'upper') or the domain bounds")
    if lo.shape != (dim,) or hi.shape != (dim,) or np.any(hi <= lo):
        raise ValueError(f"the box must have {dim} coordinates per corner with upper > lower")
    if p.axis >= dim:
        raise ValueError(f"axis {p.axis} does not exist in a {dim}D domain")
    return lo, hi


class SineTemperature(InitialCondition):
    r"""Particles at rest on a cell-centred lattice filling a (periodic) box, with a sinusoidal
    temperature along one axis.

    .. math::
        x_{k} = lo + (k + \tfrac12)\Delta,\qquad
        T = T_0 + A\sin\left(\frac{2\pi\,\mathrm{modes}\,(x_a - lo_a)}{L_a}\right),\qquad
        m = \rho_0\prod_d\Delta_d,\quad \rho = \rho_0

    (``a`` = ``axis``, :math:`L_a` the box length along it).  Cell-centred points tile a periodic
    box exactly.  In a periodic box with particles held fixed the exact solution is
    :math:`T_0 + A e^{-\alpha k^2 t}\sin k(x_a - lo_a)`, :math:`\alpha = \kappa/(\rho_0 c_v)`
    (:func:`sphframe.analysis.exact.heat_sine_decay`).
    Reference: Cleary & Monaghan (1999) J. Comput. Phys. 148, 227 (SPH heat conduction tests);
    Carslaw & Jaeger (1959) Conduction of Heat in Solids, sec. 2.2.
    """

    name: ClassVar[str] = "sine_temperature"
    metric: ClassVar[str | None] = "heat_sine"
    reference: ClassVar[str] = "Cleary & Monaghan (1999) JCP 148, 227; Carslaw & Jaeger (1959) sec. 2.2"
    Params = SineTemperatureParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho", "T")

    def _geometry(self, dim):
        p = self.params
        lo, hi = box_of(p, getattr(self.context, "bounds", None), dim)
        n = np.asarray(p.n_per_side if isinstance(p.n_per_side, list) else [p.n_per_side] * dim, int)
        if n.shape != (dim,):
            raise ValueError(f"n_per_side needs one number or {dim} numbers, got {p.n_per_side}")
        total = float(np.prod(n.astype(float)))
        if total > 1e8:
            raise ValueError(f"the lattice would have {total:.3g} particles; at most 1e8 are allowed")
        return lo, hi, n, (hi - lo) / n

    def exact_solution(self) -> dict:
        """``axis``, ``wavenumber`` :math:`k = 2\\pi\\,\\mathrm{modes}/L_a`, ``amplitude`` A, ``origin``
        :math:`lo_a` and ``density`` :math:`\\rho_0` of the decaying mode."""
        p = self.params
        lo, hi = box_of(p, getattr(self.context, "bounds", None), self.context.dim)
        a = p.axis
        return {"axis": a, "wavenumber": 2.0 * np.pi * p.modes / float(hi[a] - lo[a]), "amplitude": float(p.amplitude),
                "origin": float(lo[a]), "density": float(p.density)}

    def spacing(self):
        dim = getattr(self.context, "dim", None)
        if dim is None:
            return None
        return float(np.mean(self._geometry(dim)[3]))

    def generate(self, context) -> dict:
        p = self.params
        dim = context.dim
        self.context = self.context or context
        lo, hi, n, sp = self._geometry(dim)
        axes = [lo[d] + (np.arange(n[d]) + 0.5) * sp[d] for d in range(dim)]
        grid = np.meshgrid(*axes, indexing="ij")
        x = np.stack([g.ravel() for g in grid], axis=1)
        N = len(x)
        a = p.axis
        k = 2.0 * np.pi * p.modes / (hi[a] - lo[a])
        T = p.T0 + p.amplitude * np.sin(k * (x[:, a] - lo[a]))
        return {"x": np.ascontiguousarray(x), "v": np.zeros_like(x), "m": np.full(N, p.density * float(np.prod(sp))),
                "rho": np.full(N, p.density), "T": T}
