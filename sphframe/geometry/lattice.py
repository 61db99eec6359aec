"""Shapes sampled on a lattice: the fluid inside a shape, wall layers inside a solid's surface.

Points lie on the cell-centred lattice :math:`x_k = o + (k + 1/2)\\Delta` (``o`` the lattice
origin, by default the domain's lower corner, so that every shape of a scene, and the walls on the
domain faces, share one lattice and never overlap by accident).  The fluid of a region :math:`R` is
:math:`\\{x_k : \\phi_R(x_k) < 0\\}`; the wall of a solid :math:`S` of thickness :math:`\\delta` is
:math:`\\{x_k : -\\delta \\le \\phi_S(x_k) \\le 0\\}`, with the outward normal
:math:`n = \\nabla\\phi_S/|\\nabla\\phi_S|` by central differences.  A point on a surface
(:math:`\\phi = 0` to round-off) belongs to the wall, never to the fluid, so that a fluid region cut from
a solid (``difference``) and the solid's wall leave no lattice point out.

Reference: Adami, Hu & Adams (2012) JCP 231, 7057, sec. 2 (dummy wall particles on the fluid's
lattice, as deep as the kernel support); Hart (1996) (signed distances).
"""
from __future__ import annotations

import numpy as np

#: tolerance (in spacings) for points on a surface
_EPS = 1e-9
MAX_POINTS = 20_000_000


def lattice_points(lo, hi, spacing, origin) -> np.ndarray:
    """The lattice points in the box [lo, hi] (finite corners)."""
    lo, hi, o = (np.asarray(a, float) for a in (lo, hi, origin))
    k0 = np.ceil((lo - o) / spacing - 0.5 - _EPS)
    k1 = np.floor((hi - o) / spacing - 0.5 + _EPS)
    n = np.maximum(k1 - k0 + 1, 0)
    if float(np.prod(n)) > MAX_POINTS:
        raise ValueError(f"sampling the shape at spacing {spacing:g} needs {float(np.prod(n)):.3g} lattice points "
                         f"(at most {MAX_POINTS:.0e}); check the spacing and the shape's size")
    axes = [o[d] + (np.arange(k0[d], k1[d] + 1) + 0.5) * spacing for d in range(len(lo))]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1) if grid else np.zeros((0, len(lo)))


def _finite_box(shape, dim, clip, pad, what):
    lo, hi = shape.bbox(dim)
    lo, hi = np.asarray(lo, float) - pad, np.asarray(hi, float) + pad
    if clip is not None:
        c = np.asarray(clip, float)
        lo = np.where(np.isfinite(lo), lo, c[:, 0] - pad)
        hi = np.where(np.isfinite(hi), hi, c[:, 1] + pad)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(f"{what} is unbounded (a half-space or an infinite cylinder): give domain.bounds, or "
                         f"intersect it with a box")
    return lo, hi


def fill(shape, dim, spacing, origin, clip=None) -> np.ndarray:
    """The lattice points strictly inside ``shape`` (:math:`\\phi < 0`); ``clip`` ([[lo, hi], ...])
    bounds an unbounded shape."""
    lo, hi = _finite_box(shape, dim, clip, 0.0, "the region to fill")
    x = lattice_points(lo, hi, spacing, origin)
    return x[shape.sdf(x) < -_EPS * spacing] if len(x) else x


def normals(shape, x, spacing) -> np.ndarray:
    """Unit outward normals :math:`\\nabla\\phi/|\\nabla\\phi|` (central differences, step spacing/100)."""
    e = 1e-2 * spacing
    g = np.zeros_like(x)
    for d in range(x.shape[1]):
        dx = np.zeros(x.shape[1])
        dx[d] = e
        g[:, d] = (shape.sdf(x + dx) - shape.sdf(x - dx)) / (2 * e)
    nrm = np.linalg.norm(g, axis=1)
    bad = ~(nrm > 1e-12)
    g[bad] = 0.0
    g[bad, -1] = 1.0
    nrm[bad] = 1.0
    return g / nrm[:, None]


def shell(shape, dim, spacing, thickness, origin, clip=None, periodic=()):
    """Wall particles of the solid ``shape``: the lattice points with :math:`-\\delta \\le \\phi \\le 0`
    (``thickness`` :math:`\\delta`), their depth :math:`-\\phi` and unit outward normals.  With
    ``clip`` (the domain bounds) an unbounded solid stops one thickness outside the domain (on the
    ``periodic`` axes: at the domain's faces)."""
    pad = np.array([0.0 if (d < len(periodic) and periodic[d]) else thickness for d in range(dim)])
    lo, hi = _finite_box(shape, dim, clip, thickness, "the wall's solid")
    if clip is not None:
        c = np.asarray(clip, float)
        lo, hi = np.maximum(lo, c[:, 0] - pad), np.minimum(hi, c[:, 1] + pad)
    x = lattice_points(lo, hi, spacing, origin)
    if len(x) == 0:
        return x, np.zeros(0), x.copy()
    phi = shape.sdf(x)
    sel = (phi < _EPS * spacing) & (phi >= -thickness * (1 + 1e-9))  # the surface's points too
    x, phi = x[sel], phi[sel]
    return x, -phi, normals(shape, x, spacing)


def rings(center, radius, spacing, thickness, phase: float = 0.5):
    """Wall particles of a disc (2D) on concentric rings instead of the Cartesian lattice: ring
    :math:`k = 0, 1, \\dots` at radius :math:`r_k = R - (k + 1/2)\\Delta` (depth :math:`(k + 1/2)\\Delta`, so the
    outermost ring lies half a spacing inside the surface, as the first layer of a flat wall on the lattice
    does, Adami et al. 2012), down to the depth ``thickness``, with :math:`n_k = \\max(1, \\mathrm{round}(2\\pi
    r_k/\\Delta))` points at the angles :math:`\\theta_{k,j} = 2\\pi (j + \\mathrm{phase}\\,(k \\bmod 2))/n_k`
    (every other ring turned by ``phase`` of its angular spacing); a ring with
    :math:`r_k < \\Delta/2` becomes one point at the centre.  Each point stands for an area :math:`2\\pi r_k
    \\Delta / n_k \\approx \\Delta^2`.  Returns the points, their depth :math:`R - r_k` and the outward
    (radial) unit normals, as :func:`shell`.

    Why: the lattice points inside a circle form a staircase whose area-equivalent radius is not
    :math:`R` (+0.9 % at :math:`R = 5\\Delta` on a lattice centred on the disc) and whose no-slip steps make
    the body rougher than the circle; rings place every wall particle at the same depth below the
    surface (docs/engineering.md, "Flow past a cylinder").  Reference: Adami, Hu & Adams (2012) JCP 231,
    7057 (dummy particles half a spacing and more below the wall); PySPH's ``flow_past_cylinder_2d``
    example builds its cylinder of rings too (there the outermost ring lies on the surface)."""
    c = np.asarray(center, float)
    if c.shape != (2,):
        raise ValueError("the 'rings' layout is for a circle in 2D")
    pts, depth = [], []
    k = 0
    while (k + 0.5) * spacing <= thickness * (1 + 1e-9):
        r = radius - (k + 0.5) * spacing
        if r < 0.5 * spacing:
            if r > -0.5 * spacing:
                pts.append(c[None, :])
                depth.append([radius])
            break
        n = max(1, int(round(2 * np.pi * r / spacing)))
        th = 2 * np.pi * (np.arange(n) + phase * (k % 2)) / n
        pts.append(c + r * np.stack([np.cos(th), np.sin(th)], axis=1))
        depth.append(np.full(n, radius - r))
        k += 1
    x = np.concatenate(pts) if pts else np.zeros((0, 2))
    d = np.concatenate([np.asarray(a, float) for a in depth]) if depth else np.zeros(0)
    rel = x - c
    nr = np.linalg.norm(rel, axis=1)
    nrm = np.zeros_like(x)
    ok = nr > 1e-12 * spacing
    nrm[ok] = rel[ok] / nr[ok, None]
    nrm[~ok, -1] = 1.0
    return x, d, nrm
