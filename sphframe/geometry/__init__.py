"""Geometry: shapes as signed-distance functions (:mod:`.shapes`, the scenario's ``region`` models),
sampled onto lattices (:mod:`.lattice`); triangle meshes through trimesh (:mod:`.mesh`, optional)."""
from .lattice import fill, lattice_points, normals, shell
from .shapes import Shape

__all__ = ["Shape", "fill", "lattice_points", "normals", "shell"]
