"""netCDF output, appended frame by frame.

Files are written in the classic 64-bit-offset netCDF format (``NETCDF3_64BIT_OFFSET``) with an
unlimited ``time`` dimension.  The classic format keeps the record count in the header and only
appends records, so after every synced frame the file on disk is complete and readable: a run
killed half-way (even by SIGKILL) leaves every finished frame.  (HDF5-based netCDF-4 files can be
left unreadable by a kill during a write.)  Dimensions are ``time``, ``particle``, ``spatial`` and
``spatial2`` (tensors); every variable has ``units`` and ``long_name``; global attributes hold the
resolved scenario as YAML, the versions of sphframe and of every plugin used, the compiled
operations and the run statistics.
"""
from __future__ import annotations

import json
import os
import platform

import netCDF4
import numba
import numpy as np
import yaml

from .. import __version__
from ..errors import ScenarioError
from ..fields import units_string

FORMAT = "NETCDF3_64BIT_OFFSET"


def _ascii(s: str) -> str:
    return s.encode("ascii", "backslashreplace").decode("ascii")


class FrameWriter:
    def __init__(self, path: str, sim, fields=None, restart_from: str | None = None, frame: int | None = None):
        self.path = str(path)
        self.fields = list(fields if fields is not None else sim.output_fields)
        self.frames = 0
        self.last_step = None
        self.static = [f for f in self.fields if f in ("m", "tag")]
        self.dynamic = [f for f in self.fields if f not in self.static]
        d = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(d):
            raise ScenarioError(f"the output folder '{d}' does not exist", path="output.path")
        if not os.access(d, os.W_OK):
            raise ScenarioError(f"the output folder '{d}' is not writable", path="output.path")
        if restart_from is not None and os.path.abspath(restart_from) == os.path.abspath(self.path):
            self.ds = netCDF4.Dataset(self.path, "a")
            # continue after the restored frame (a partial record after it is overwritten)
            self.frames = (frame + 1) if frame is not None else len(self.ds.dimensions["time"])
            self.last_step = int(self.ds["step"][self.frames - 1]) if self.frames else None
            self.ds.status = "running (restarted)"
            self.ds.sync()
            return
        tmp = self.path
        try:
            self.ds = netCDF4.Dataset(tmp, "w", format=FORMAT)
        except OSError as exc:
            raise ScenarioError(f"cannot create the output file '{self.path}' ({exc})", path="output.path") from None
        self._define(sim)

    def _define(self, sim):
        ds = self.ds
        ds.createDimension("time", None)
        ds.createDimension("particle", sim.n)
        ds.createDimension("spatial", sim.dim)
        ds.createDimension("spatial2", sim.dim)
        units = sim.scenario.units.model_dump()
        t = ds.createVariable("time", "f8", ("time",))
        t.units = units_string((0, 0, 1, 0), units)
        t.long_name = "simulated time"
        t.standard_name = "time"
        v = ds.createVariable("step", "i4", ("time",))
        v.units, v.long_name = "1", "time step number"
        v = ds.createVariable("dt", "f8", ("time",))
        v.units, v.long_name = t.units, "last time step size"
        p = ds.createVariable("particle", "i4", ("particle",))
        p.units, p.long_name = "1", "particle index"
        p[:] = np.arange(sim.n, dtype=np.int32)
        s = ds.createVariable("spatial", "i4", ("spatial",))
        s.units, s.long_name = "1", "spatial axis (0=x, 1=y, 2=z)"
        s[:] = np.arange(sim.dim, dtype=np.int32)
        s2 = ds.createVariable("spatial2", "i4", ("spatial2",))
        s2.units, s2.long_name = "1", "second spatial axis of tensors"
        s2[:] = np.arange(sim.dim, dtype=np.int32)
        g = ds.createVariable("group", "i4", ("particle",))
        g.units, g.long_name = "1", "particle group index"
        names = []
        for gi, (name, off, m) in enumerate(sim.groups):
            g[off:off + m] = gi
            names.append(name)
        g.group_names = ",".join(names)
        for f in self.fields:
            spec = sim.specs[f]
            dims = {"scalar": ("particle",), "vector": ("particle", "spatial"),
                    "tensor": ("particle", "spatial", "spatial2")}[spec.shape]
            if f in self.dynamic:
                dims = ("time",) + dims
            dtype = "i4" if spec.dtype.startswith("int") else "f8"
            var = ds.createVariable(f, dtype, dims)
            var.units = units_string(spec.dims, units)
            var.long_name = spec.description
            if f in self.static:
                var[:] = sim.fields[f]
        sc = sim.resolved if sim.resolved is not None else sim.scenario.model_dump(mode="json")
        ds.title = _ascii(f"sphframe run of scenario '{sim.scenario.name}'")
        ds.Conventions = "CF-1.8"
        ds.scenario_yaml = _ascii(yaml.safe_dump(sc, sort_keys=False))
        ds.sphframe_version = __version__
        ds.numba_version = numba.__version__
        ds.numpy_version = np.__version__
        ds.python_version = platform.python_version()
        ds.machine = _ascii(f"{platform.node()} {platform.machine()} {platform.processor() or ''}".strip())
        ds.plugins = _ascii(json.dumps(_plugins_used(sim)))
        ds.compiled_terms = ",".join(sim.compiled_terms)
        ds.allocated_fields = ",".join(sim.allocated_fields)
        ds.kernel = sim.kernel.name
        ds.integrator = sim.integrator.name
        ds.dim = sim.dim
        ds.n_particles = sim.n
        ds.smoothing_length = sim.kernel.h
        dp = getattr(sim.context, "dp", None)
        if dp:  # the initial spacing, read back by from_netcdf (a reused drop keeps its artificial-stress dp)
            ds.particle_spacing = float(dp)
        ds.evolved = ",".join(f"{s}:{r}" for s, r in sim.evolved)
        ds.status = "running"
        ds.sync()

    def write_frame(self, sim) -> None:
        k = self.frames
        ds = self.ds
        for f in self.dynamic:
            ds[f][k] = sim.fields[f]
        ds["step"][k] = sim.step
        ds["dt"][k] = sim.dt if sim.dt is not None else np.nan
        ds["time"][k] = sim.time  # written last: the record counts once time is there
        ds.sync()
        self.frames += 1
        self.last_step = sim.step

    def finish(self, sim, status: str) -> None:
        ds = self.ds
        for k, v in sim.stats.as_attrs(sim.n).items():
            setattr(ds, k, v)
        ds.status = _ascii(status)
        ds.sync()
        ds.close()

    def close(self):
        try:
            self.ds.close()
        except Exception:
            pass


def _plugins_used(sim) -> dict:
    comps = [sim.kernel, sim.integrator, *sim.ops, *sim.boundaries]
    out = {}
    pm = sim.registry.plugin_manager
    versions = {}
    if pm is not None:
        for info in pm.sphframe_state.plugins.values():
            versions[info.distribution] = info.version
    for c in comps:
        out.setdefault(c.distribution, versions.get(c.distribution, "?"))
    return out
