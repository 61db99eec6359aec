"""Triangle meshes through trimesh (the optional ``geometry`` extra): loading, signed distance,
point-in-mesh and surface sampling."""
from __future__ import annotations

from functools import lru_cache

import numpy as np


def _trimesh():
    try:
        import trimesh
    except ImportError:
        raise ValueError("a 'mesh' shape needs trimesh: pip install 'sphframe[geometry]'") from None
    return trimesh


@lru_cache(maxsize=16)
def load_mesh(path: str, scale: float = 1.0, translate: tuple = (0.0, 0.0, 0.0)):
    """The closed triangle mesh in ``path`` (STL, OBJ, PLY, OFF), scaled then translated."""
    trimesh = _trimesh()
    try:
        m = trimesh.load(path, force="mesh")
    except (OSError, ValueError) as exc:
        raise ValueError(f"cannot read the mesh file {path!r}: {exc}") from None
    if not m.is_watertight:
        raise ValueError(f"the mesh {path!r} is not closed (watertight), so it has no inside; repair it first")
    m = m.copy()
    m.apply_scale(scale)
    m.apply_translation(translate)
    return m


def mesh_sdf(mesh, x) -> np.ndarray:
    """Signed distance of the points ``x`` to ``mesh``, negative inside (trimesh's sign is the opposite)."""
    x = np.asarray(x, float)
    if len(x) == 0:
        return np.zeros(0)
    return -np.asarray(_trimesh().proximity.signed_distance(mesh, x), float)


def contains(mesh, x) -> np.ndarray:
    """Point-in-mesh test (ray parity, trimesh)."""
    return np.asarray(mesh.contains(np.asarray(x, float)), bool)


def sample_surface(mesh, spacing: float, seed: int = 0):
    """Points on the surface about ``spacing`` apart (trimesh's even sampling) and their outward normals."""
    trimesh = _trimesh()
    n = max(1, int(np.ceil(mesh.area / spacing**2)))
    pts, faces = trimesh.sample.sample_surface_even(mesh, n, radius=0.5 * spacing, seed=seed)
    return np.asarray(pts), np.asarray(mesh.face_normals[faces])
