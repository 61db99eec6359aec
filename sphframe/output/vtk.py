"""Export of a run's netCDF dataset for ParaView / VisIt: VTK (.pvd + .vtu frames) or XDMF (+ HDF5).

The frames are written by meshio (an optional dependency: ``pip install 'sphframe[vtk]'``), not by
hand.  Each particle is a VTK ``vertex`` cell at its position; positions of 1D and 2D runs are padded
with zeros to three components (z = 0, and y = 0 in 1D), 3D positions are written as they are.
Every variable of the dataset with a ``particle`` dimension other than ``x`` becomes a point field
with its own name:

- scalars as they are (``m`` and ``group``, written once in the dataset, are repeated in every frame);
- vectors (``particle, spatial``) as 3-component vectors, padded with zeros like the positions;
- tensors (``particle, spatial, spatial2``) as 9-component tensors (row-major 3 x 3, padded with zeros),
  which ParaView shows as tensors;
- ``group`` (the particle group index, an integer; its names are the dataset's ``group`` attribute
  ``group_names``) so that wall particles can be told from fluid (threshold or colour by ``group``).

``vtu``: ``DIR/<stem>.pvd``, a ParaView collection (``<DataSet timestep=t file=...>``, one per frame,
``t`` the frame's simulated time), and ``DIR/<stem>_NNNNNN.vtu``, one binary (zlib) VTU per frame.
``xdmf``: ``DIR/<stem>.xdmf`` with its heavy data in ``DIR/<stem>.h5`` (one file for the whole run,
better for large runs), written with ``meshio.xdmf.TimeSeriesWriter``.  That writer keeps one mesh for the
whole series, so its points are the first frame's positions, and every frame carries the positions
as the vector field ``x`` and ``displacement = x - x(first frame)`` (ParaView: Warp By Vector with
``displacement`` shows the particles where they are).
"""
from __future__ import annotations

import contextlib
import os
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import ScenarioError

FORMATS = ("vtu", "xdmf")


def _meshio():
    try:
        import meshio
    except ImportError:
        raise ScenarioError("exporting to VTK/XDMF needs meshio, which is not installed: "
                            "pip install 'sphframe[vtk]' (meshio and h5py)", path="--format") from None
    return meshio


def _pad(a: np.ndarray, dim: int) -> np.ndarray:
    """Pad the trailing spatial axes of ``a`` (shape (n,) + (dim,)*k) to length 3."""
    k = a.ndim - 1
    if k == 0 or dim == 3:
        return np.ascontiguousarray(a)
    out = np.zeros((a.shape[0],) + (3,) * k, dtype=a.dtype)
    out[(slice(None),) + (slice(0, dim),) * k] = a
    return out


@contextlib.contextmanager
def _chdir(path):  # contextlib.chdir is Python >= 3.11
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def particle_fields(ds) -> list[str]:
    """The variables of ``ds`` exported as point fields (every per-particle variable but ``x``)."""
    return [str(v) for v in ds.data_vars if "particle" in ds[v].dims and v != "x"]


def frame(ds, k: int) -> tuple[np.ndarray, dict]:
    """Points (n, 3) and point data of frame ``k`` as they are written."""
    dim = int(ds.sizes.get("spatial", 1))
    points = _pad(np.asarray(ds["x"].isel(time=k).values, dtype=np.float64), dim)
    data = {}
    for name in particle_fields(ds):
        da = ds[name]
        if "time" in da.dims:
            da = da.isel(time=k)
        order = ["particle"] + [d for d in ("spatial", "spatial2") if d in da.dims]
        a = _pad(np.asarray(da.transpose(*order).values), dim)
        if a.ndim == 3:
            a = a.reshape(a.shape[0], 9)
        data[name] = np.ascontiguousarray(a)
    return points, data


def _frames(ds, every: int) -> list[int]:
    return list(range(0, int(ds.sizes["time"]), max(1, int(every))))


def export(ds, out_dir: str, fmt: str = "vtu", stem: str = "run", every: int = 1) -> list[str]:
    """Write ``ds`` (a dataset written by ``sphframe run``) into ``out_dir`` as ``fmt``; returns the
    paths written (the collection / .xdmf file first)."""
    if fmt not in FORMATS:
        raise ScenarioError(f"unknown export format '{fmt}'; formats: {', '.join(FORMATS)}", path="--format")
    meshio = _meshio()
    if fmt == "xdmf":
        try:
            import h5py  # noqa: F401  (meshio's XDMF writer needs it)
        except ImportError:
            raise ScenarioError("the xdmf format needs h5py, which is not installed: pip install 'sphframe[vtk]'",
                                path="--format") from None
    if "x" not in ds or "time" not in ds.dims:
        raise ScenarioError("the dataset has no particle positions over time ('x' with a 'time' dimension)")
    if int(ds.sizes["time"]) == 0:
        raise ScenarioError("the run file has no complete frame to export")
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        raise ScenarioError(f"cannot make the export folder '{out_dir}' ({exc})", path="--output") from None
    n = int(ds.sizes["particle"])
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    times = np.asarray(ds["time"].values, dtype=np.float64)
    ks = _frames(ds, every)
    if fmt == "vtu":
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        written = []
        for k in ks:
            points, data = frame(ds, k)
            name = f"{stem}_{k:06d}.vtu"
            meshio.write(os.path.join(out_dir, name), meshio.Mesh(points, cells, point_data=data), file_format="vtu")
            ET.SubElement(coll, "DataSet", timestep=repr(float(times[k])), group="", part="0", file=name)
            written.append(os.path.join(out_dir, name))
        pvd = os.path.join(out_dir, f"{stem}.pvd")
        ET.ElementTree(root).write(pvd, xml_declaration=True, encoding="utf-8")
        return [pvd] + written
    path = os.path.join(out_dir, f"{stem}.xdmf")
    points0, _ = frame(ds, ks[0])
    # the XDMF time series has one mesh (the first frame's positions); the positions of each frame go in
    # as the vector field 'x' and as 'displacement' = x - x(first frame) (ParaView: Warp By Vector, scale 1)
    # meshio 5.3 writes the .h5 into the working folder (it names it by the stem only): write from out_dir
    with _chdir(out_dir), meshio.xdmf.TimeSeriesWriter(os.path.basename(path)) as w:
        w.write_points_cells(points0, cells)
        for k in ks:
            points, data = frame(ds, k)
            data["x"] = points
            data["displacement"] = points - points0
            w.write_data(float(times[k]), point_data=data)
    return [path, os.path.join(out_dir, f"{stem}.h5")]


def read_pvd(path: str) -> list[tuple[float, str]]:
    """(time, file) of every data set of a .pvd collection (files relative to the .pvd's folder)."""
    root = ET.parse(path).getroot()
    d = os.path.dirname(os.path.abspath(path))
    return [(float(e.get("timestep")), os.path.join(d, e.get("file"))) for e in root.iter("DataSet")]
