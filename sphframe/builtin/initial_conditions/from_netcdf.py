"""Particles read from an earlier run's netCDF output."""
from __future__ import annotations

import os
from typing import ClassVar

import numpy as np
from pydantic import Field

from ...components.base import Params
from ...components.initial_condition import InitialCondition


class FromNetCDFParams(Params):
    path: str = Field(description="netCDF file written by sphframe (relative to the working directory)")
    frame: int = Field(-1, description="time index to read (-1: the last frame)")
    group: str | None = Field(None, description="take only this particle group (default: all)")
    center: list[float] | None = Field(None, description="move the centre of mass here (else keep positions)",
                                       json_schema_extra={"units": "length"})
    shift: list[float] | None = Field(None, description="then add this displacement", json_schema_extra={"units": "length"})
    velocity: list[float] | None = Field(None, description="add this uniform velocity", json_schema_extra={"units": "length time-1"})
    strain_rate: float = Field(0.0, description="add the straining flow s (x - x_cm, -(y - y_cm)) that excites the "
                               "n = 2 shape oscillation of a drop (in the x-y plane)", json_schema_extra={"units": "time-1"})
    remove_drift: bool = Field(True, description="first subtract the mean (centre-of-mass) velocity of the stored particles")
    fields: list[str] = Field(default_factory=lambda: ["rho", "U", "T", "rho_lr"],
                              description="stored fields to take besides x, v and m (when present in the file)")
    spacing: float | None = Field(None, gt=0, description="initial particle spacing dp these particles define (for "
                                  "e.g. the artificial stress); default: the source run's 'particle_spacing' "
                                  "attribute, else median (m/rho)^(1/d) of the frame", json_schema_extra={"units": "length"})


class FromNetCDF(InitialCondition):
    """Particles from a frame of an earlier sphframe run.

    .. math:: x_i \\leftarrow x_i - x_{cm} + c + s,\\qquad v_i \\leftarrow v_i - v_{cm} + u
              + \\dot\\epsilon\\,(x_i - x_{cm},\\; -(y_i - y_{cm}))

    (centre ``c``, shift ``s``, velocity ``u``, strain rate :math:`\\dot\\epsilon`; each optional).
    The straining flow is the potential flow :math:`\\nabla\\phi`, :math:`\\phi \\propto r^2\\cos 2\\theta`,
    of the n = 2 capillary mode (Lamb 1932, Hydrodynamics, sec. 275): it sets an equilibrated drop
    oscillating in that mode.  Mass, density, internal energy and
    temperature are taken as stored, so an equilibrated drop can be reused, e.g. twice, shifted
    and launched, for a collision.
    Reference: general restart/reuse practice; seed paper sec. 3.2 (drops taken from a formation run);
    Lamb (1932) Hydrodynamics, sec. 275 (shape oscillations).
    """

    name: ClassVar[str] = "from_netcdf"
    reference: ClassVar[str] = "Meleán, Sigalotti & Hasmy (2006) RMF 52, 38, sec. 3"
    Params = FromNetCDFParams
    writes: ClassVar[tuple] = ("x", "v", "m", "rho", "U", "T", "rho_lr")

    def _read(self):
        import netCDF4

        p = self.params
        if not os.path.exists(p.path):
            raise ValueError(f"the file '{p.path}' does not exist (run the scenario that produces it first)")
        try:
            ds = netCDF4.Dataset(p.path)
        except OSError as exc:
            raise ValueError(f"cannot read '{p.path}' as netCDF ({exc})") from None
        with ds:
            nt = len(ds.dimensions["time"])
            if nt == 0:
                raise ValueError(f"'{p.path}' holds no frames")
            k = p.frame if p.frame >= 0 else nt + p.frame
            if not 0 <= k < nt:
                raise ValueError(f"frame {p.frame} does not exist; '{p.path}' has {nt} frames")
            sel = slice(None)
            if p.group is not None:
                names = str(getattr(ds["group"], "group_names", "")).split(",")
                if p.group not in names:
                    raise ValueError(f"group '{p.group}' not in the file; groups: {', '.join(names)}")
                sel = np.asarray(ds["group"][:]) == names.index(p.group)
            out = {}
            for f in ["x", "v", "m"] + list(p.fields):
                if f not in ds.variables:
                    continue
                var = ds[f]
                a = np.asarray(var[k] if var.dimensions[0] == "time" else var[:], dtype=float)
                out[f] = a[sel]
            self._source_spacing = float(ds.particle_spacing) if "particle_spacing" in ds.ncattrs() else None
        if "x" not in out or "m" not in out:
            raise ValueError(f"'{p.path}' has no positions or masses")
        return out

    def generate(self, context) -> dict:
        p = self.params
        out = self._read()
        x, m = out["x"], out["m"]
        dim = context.dim
        if x.shape[1] != dim:
            raise ValueError(f"the file is {x.shape[1]}D but the domain is {dim}D")
        v = out.get("v", np.zeros_like(x))
        M = m.sum()
        if p.remove_drift:
            v = v - (m[:, None] * v).sum(0) / M
        if p.center is not None:
            x = x - (m[:, None] * x).sum(0) / M + np.asarray(p.center, float)
        if p.shift is not None:
            x = x + np.asarray(p.shift, float)
        if p.velocity is not None:
            v = v + np.asarray(p.velocity, float)
        if p.strain_rate:
            if dim < 2:
                raise ValueError("strain_rate needs at least two dimensions")
            xc = (m[:, None] * x).sum(0) / M
            v = v.copy()
            v[:, 0] += p.strain_rate * (x[:, 0] - xc[0])
            v[:, 1] -= p.strain_rate * (x[:, 1] - xc[1])
        out["x"], out["v"] = np.ascontiguousarray(x), np.ascontiguousarray(v)
        return out

    def spacing(self):
        """The spacing dp: the ``spacing`` parameter, else the source run's own (its ``particle_spacing``
        attribute, the dp its initial conditions defined, written by sphframe's writer), else the
        estimate :math:`\\mathrm{median}_i (m_i/\\rho_i)^{1/d}` from the frame (an equilibrated drop is
        compressed: 0.739 for the 0.75 lattice of drop_formation.yaml)."""
        if self.params.spacing is not None:
            return float(self.params.spacing)
        try:
            out = self._read()
        except ValueError:
            return None
        if self._source_spacing:
            return self._source_spacing
        m, rho = out["m"], out.get("rho")
        if rho is None:
            return None
        dim = out["x"].shape[1]
        return float(np.median(m / rho) ** (1.0 / dim))
