"""Shapes of a scene as signed-distance functions, declared in the scenario as pydantic models.

Every shape is a mapping with a ``type`` (``box``, ``sphere`` (``circle`` in 2D), ``cylinder``,
``polygon`` (2D), ``half_space``, ``mesh`` (3D, needs the ``geometry`` extra), ``union``,
``intersection``, ``difference``) and gives

* ``sdf(x)``: the signed distance :math:`\\phi(x)` of each point (rows of ``x``) to the shape's surface,
  negative inside, positive outside (exact for the primitives; the min / max combinations of the
  set operations are exact outside a union and inside an intersection and a bound elsewhere, which
  is all the lattice sampling needs: the sign, and the distance near the surface);
* ``bbox(dim)``: lower and upper corners of a box holding the shape (``inf`` where it is unbounded,
  as a half-space).

Set operations (Ricci 1973; Hart 1996):

.. math::  \\phi_{A\\cup B} = \\min(\\phi_A, \\phi_B), \\quad \\phi_{A\\cap B} = \\max(\\phi_A, \\phi_B),
           \\quad \\phi_{A\\setminus B} = \\max(\\phi_A, -\\phi_B).

Primitives: box :math:`\\phi = |\\max(q, 0)| + \\min(\\max_d q_d, 0)` with :math:`q = |x - c| - s/2`;
sphere :math:`|x - c| - R`; cylinder (3D, axis :math:`a`, length :math:`\\ell`) the box formula on
:math:`(r - R, |z - z_c| - \\ell/2)`; half-space :math:`(x - p)\\cdot n/|n|` (the normal points out of
the solid); polygon the distance to the nearest edge, signed by the even-odd rule.

Reference: J. C. Hart, "Sphere tracing", The Visual Computer 12, 527-545 (1996) (signed distances
and their combinations); A. Ricci, Comput. J. 16, 157-165 (1973) (constructive solid geometry).
"""
from __future__ import annotations

from typing import Annotated, Literal, Optional
from typing import Union as _Either

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

_AXIS = {"x": 0, "y": 1, "z": 2, 0: 0, 1: 1, 2: 2}


class _Shape(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    def dims(self) -> Optional[set]:
        """The dimensions the shape exists in (None: any)."""
        return None

    def check(self, dim: int, path: str = "") -> None:
        """Raise ValueError if the shape does not fit a ``dim``-dimensional scene."""
        ok = self.dims()
        if ok is not None and dim not in ok:
            raise ValueError(f"{path or 'shape'}: a {self.type} exists in {' or '.join(f'{d}D' for d in sorted(ok))}, "
                             f"not in a {dim}D scene")
        for name in ("center", "lower", "upper", "point", "normal"):
            v = getattr(self, name, None)
            if v is not None and len(v) != dim:
                raise ValueError(f"{path or 'shape'}.{name}: needs {dim} coordinates in a {dim}D scene, got {len(v)}")


class Box(_Shape):
    """An axis-aligned box (rectangle in 2D) from ``lower`` to ``upper``."""

    type: Literal["box"]
    lower: list[float] = Field(description="lower corner", json_schema_extra={"units": "length"})
    upper: list[float] = Field(description="upper corner", json_schema_extra={"units": "length"})

    @model_validator(mode="after")
    def _ok(self):
        if len(self.lower) != len(self.upper) or not all(u > lo for lo, u in zip(self.lower, self.upper)):
            raise ValueError("a box needs lower and upper corners of the same length with upper > lower")
        return self

    def sdf(self, x):
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        q = np.abs(x - (lo + hi) / 2) - (hi - lo) / 2
        return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)

    def bbox(self, dim):
        return np.asarray(self.lower, float), np.asarray(self.upper, float)


class Sphere(_Shape):
    """A ball (a disc in 2D, a segment in 1D) of ``radius`` about ``center``; ``circle`` is the same."""

    type: Literal["sphere", "circle"]
    center: list[float] = Field(description="centre", json_schema_extra={"units": "length"})
    radius: float = Field(gt=0, description="radius", json_schema_extra={"units": "length"})

    def sdf(self, x):
        return np.linalg.norm(x - np.asarray(self.center), axis=1) - self.radius

    def bbox(self, dim):
        c = np.asarray(self.center, float)
        return c - self.radius, c + self.radius


class Cylinder(_Shape):
    """A circular cylinder (3D) of ``radius`` about the line through ``center`` along ``axis``, of
    ``length`` (centred on ``center``; omitted: infinite, clipped by the domain).  In 2D use a circle."""

    type: Literal["cylinder"]
    center: list[float] = Field(description="a point on the axis (the middle of the cylinder)",
                                json_schema_extra={"units": "length"})
    radius: float = Field(gt=0, description="radius", json_schema_extra={"units": "length"})
    axis: Literal["x", "y", "z"] = Field("z", description="direction of the axis")
    length: float | None = Field(None, gt=0, description="length along the axis (default: infinite)",
                                 json_schema_extra={"units": "length"})

    def dims(self):
        return {3}

    def sdf(self, x):
        a = _AXIS[self.axis]
        d = x - np.asarray(self.center)
        r = np.sqrt(np.sum(d**2, axis=1) - d[:, a] ** 2) - self.radius
        if self.length is None:
            return r
        q = np.stack([r, np.abs(d[:, a]) - self.length / 2], axis=1)
        return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)

    def bbox(self, dim):
        c = np.asarray(self.center, float)
        lo, hi = c - self.radius, c + self.radius
        a = _AXIS[self.axis]
        half = np.inf if self.length is None else self.length / 2
        lo[a], hi[a] = c[a] - half, c[a] + half
        return lo, hi


class Polygon(_Shape):
    """A simple polygon (2D) with the given ``vertices`` in order (either orientation)."""

    type: Literal["polygon"]
    vertices: list[list[float]] = Field(min_length=3, description="the corners [[x, y], ...] in order",
                                        json_schema_extra={"units": "length"})

    @model_validator(mode="after")
    def _ok(self):
        if any(len(v) != 2 for v in self.vertices):
            raise ValueError("every polygon vertex needs two coordinates [x, y]")
        return self

    def dims(self):
        return {2}

    def sdf(self, x):
        v = np.asarray(self.vertices, float)
        a, b = v, np.roll(v, -1, axis=0)
        e = b - a  # (E, 2)
        w = x[:, None, :] - a[None]  # (N, E, 2)
        t = np.clip(np.sum(w * e, axis=2) / np.sum(e * e, axis=1), 0.0, 1.0)
        dist = np.sqrt(np.min(np.sum((w - t[..., None] * e) ** 2, axis=2), axis=1))
        # even-odd rule: count the edges a ray towards +x crosses
        y = x[:, 1][:, None]
        cond = (a[:, 1] <= y) != (b[:, 1] <= y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[:, 0] + (y - a[:, 1]) * e[:, 0] / e[:, 1]
        inside = np.sum(cond & (x[:, 0][:, None] < xc), axis=1) % 2 == 1
        return np.where(inside, -dist, dist)

    def bbox(self, dim):
        v = np.asarray(self.vertices, float)
        return v.min(axis=0), v.max(axis=0)


class HalfSpace(_Shape):
    """The half-space behind a plane (a line in 2D) through ``point``; ``normal`` points out of it."""

    type: Literal["half_space"]
    point: list[float] = Field(description="a point on the bounding plane", json_schema_extra={"units": "length"})
    normal: list[float] = Field(description="outward normal (towards the outside of the half-space)")

    @model_validator(mode="after")
    def _ok(self):
        if not np.linalg.norm(self.normal) > 0:
            raise ValueError("the half-space normal must not be zero")
        return self

    def sdf(self, x):
        n = np.asarray(self.normal, float)
        return (x - np.asarray(self.point)) @ (n / np.linalg.norm(n))

    def bbox(self, dim):
        n = np.asarray(self.normal, float)
        n = n / np.linalg.norm(n)
        lo, hi = np.full(dim, -np.inf), np.full(dim, np.inf)
        for d in range(dim):  # a plane normal to an axis bounds that axis
            if abs(abs(n[d]) - 1.0) < 1e-12:
                (hi if n[d] > 0 else lo)[d] = self.point[d]
        return lo, hi


class Mesh(_Shape):
    """A closed triangle mesh (3D) read from an STL, OBJ, PLY or OFF file by trimesh (the ``geometry``
    extra: ``pip install 'sphframe[geometry]'``), scaled by ``scale`` and then moved by ``translate``."""

    type: Literal["mesh"]
    path: str = Field(description="the mesh file (relative paths: to the working directory)")
    scale: float = Field(1.0, gt=0, description="scale factor applied to the mesh's coordinates")
    translate: list[float] = Field([0.0, 0.0, 0.0], min_length=3, max_length=3,
                                   description="offset added after scaling", json_schema_extra={"units": "length"})

    def dims(self):
        return {3}

    def mesh(self):
        from .mesh import load_mesh

        return load_mesh(self.path, self.scale, tuple(self.translate))

    def sdf(self, x):
        from .mesh import mesh_sdf

        return mesh_sdf(self.mesh(), x)

    def bbox(self, dim):
        b = np.asarray(self.mesh().bounds, float)
        return b[0], b[1]


class _Compound(_Shape):
    """A shape made of the shapes ``of`` (each checked at its own YAML path)."""

    def check(self, dim, path=""):
        for k, s in enumerate(self.of):
            s.check(dim, f"{path}.of[{k}]")


class UnionShape(_Compound):
    """The union of the shapes ``of``."""

    type: Literal["union"]
    of: list["Shape"] = Field(min_length=1, description="the shapes")

    def sdf(self, x):
        return np.min([s.sdf(x) for s in self.of], axis=0)

    def bbox(self, dim):
        b = [s.bbox(dim) for s in self.of]
        return np.min([lo for lo, _ in b], axis=0), np.max([hi for _, hi in b], axis=0)


class IntersectionShape(_Compound):
    """The intersection of the shapes ``of``."""

    type: Literal["intersection"]
    of: list["Shape"] = Field(min_length=1, description="the shapes")

    def sdf(self, x):
        return np.max([s.sdf(x) for s in self.of], axis=0)

    def bbox(self, dim):
        b = [s.bbox(dim) for s in self.of]
        return np.max([lo for lo, _ in b], axis=0), np.min([hi for _, hi in b], axis=0)


class DifferenceShape(_Compound):
    """The first shape of ``of`` less every following one."""

    type: Literal["difference"]
    of: list["Shape"] = Field(min_length=2, description="the shape, then the shapes cut out of it")

    def sdf(self, x):
        return np.max([self.of[0].sdf(x)] + [-s.sdf(x) for s in self.of[1:]], axis=0)

    def bbox(self, dim):
        return self.of[0].bbox(dim)


Shape = Annotated[_Either[Box, Sphere, Cylinder, Polygon, HalfSpace, Mesh, UnionShape, IntersectionShape, DifferenceShape],
                  Field(discriminator="type")]
for _m in (UnionShape, IntersectionShape, DifferenceShape):
    _m.model_rebuild()
