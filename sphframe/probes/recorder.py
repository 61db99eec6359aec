"""Sampling the scenario's probes during a run, and their series in the output dataset.

The output file is classic netCDF with one unlimited dimension (``time``, the frames; see
:mod:`sphframe.output.writer`), so probe samples ride on the frame records: each record holds the
samples taken since the previous frame (and at its own step) in a fixed ``probe_sample`` dimension,
padded with NaN (``probe_step`` -1).  They are written before the record's ``frame_complete`` marker,
so a frame cut by a kill loses its samples with it; a restart from frame k samples again from the
same state on the same schedule (the sample times are computed from the integer sample index, as
the frames' are), so the series continues exactly.  The ``probe_sample`` length is what the two
schedules allow (``output.every_steps`` over ``probes.every_steps``, ``output.every`` over
``probes.every``), else ``probes.buffer``; when the buffer fills before the next frame, an extra
frame is written.

:func:`probe_series` turns the records back into one time series per gauge (dimension
``probe_time``).
"""
from __future__ import annotations

import copy
import json
import math

import numpy as np

from ..errors import ScenarioError
from . import sampling

#: per kind: (quantity, shape ("scalar" | "vector" | "moment"), units exponents (length, mass, time, temperature))
QUANTITIES = {
    "point": {"p": ("scalar", (-1, 1, -2, 0)), "v": ("vector", (1, 0, -1, 0)), "rho": ("scalar", (-3, 1, 0, 0))},
    "height": {"height": ("scalar", (1, 0, 0, 0))},
    "front": {"front": ("scalar", (1, 0, 0, 0))},
    "force": {"force": ("vector", (1, 1, -2, 0)), "moment": ("moment", (2, 1, -2, 0))},
}
_LONG = {"p": "pressure", "v": "velocity", "rho": "density", "height": "free-surface height",
         "front": "surge-front position", "force": "force of the fluid", "moment": "moment of the fluid's force"}


class ProbeRecorder:
    """The probes of ``sim.scenario.probes``: validates them against the built scene, samples them
    (:meth:`sample`) on their schedule (:meth:`due`), and writes the samples into a frame record."""

    def __init__(self, sim):
        self.spec = sim.scenario.probes
        self.dim = sim.dim
        self.buffer: list[tuple[float, int, dict]] = []
        self.last_step = None
        names = [g[0] for g in sim.groups]
        self._fluid = np.zeros(sim.n, bool)
        for name, off, m in sim.groups[:len(sim.scenario.particles)]:
            self._fluid[off:off + m] = True
        self._sel = {}
        dp = getattr(sim.context, "dp", None)
        self._half = 0.5 * float(dp) if dp else 0.0
        bounds = self._bounds = sim.bounds
        for k, g in enumerate(self.spec.gauges):
            path = f"probes.gauges[{k}]"
            for key in ("position", "centre", "lower", "upper"):
                val = getattr(g, key, None)
                if val is not None and len(val) != sim.dim:
                    raise ScenarioError(f"'{key}' of probe '{g.name}' needs {sim.dim} coordinates, got {len(val)}",
                                        path=f"{path}.{key}")
            if getattr(g, "axis", None) is not None and g.axis >= sim.dim:
                raise ScenarioError(f"axis {g.axis} of probe '{g.name}' does not exist in a {sim.dim}D scene",
                                    path=f"{path}.axis")
            if g.kind in ("force", "front"):
                if g.group not in names:
                    raise ScenarioError(f"probe '{g.name}' names the particle group '{g.group}', which the scene "
                                        f"does not have; groups: {', '.join(names)}", path=f"{path}.group")
                gi = names.index(g.group)
                _, off, m = sim.groups[gi]
                sel = np.zeros(sim.n, bool)
                sel[off:off + m] = True
                if getattr(g, "lower", None) is not None:
                    x = sim.fields["x"]
                    sel &= np.all((x >= np.asarray(g.lower)) & (x <= np.asarray(g.upper)), axis=1)
                    if not sel.any():
                        raise ScenarioError(f"the box of probe '{g.name}' holds none of group '{g.group}''s particles",
                                            path=f"{path}.lower")
                self._sel[g.name] = sel
            if g.kind == "height" and g.top is None and bounds is None:
                raise ScenarioError(f"give 'top' for height gauge '{g.name}': the domain has no bounds",
                                    path=f"{path}.top")
            if g.kind == "height":
                self._warn_if_on_a_wall(sim, g, path)
            for r in g.references():
                from .references import REFERENCES

                if r.data not in REFERENCES:
                    raise ScenarioError(f"unknown reference data '{r.data}' for probe '{g.name}'; bundled: "
                                        f"{', '.join(REFERENCES)}", path=f"{path}.reference")
        # the viscous force takes the kinematic viscosity the terms declare (Term.kinematic_viscosity),
        # at the fluid's median initial density; None without one
        rho0 = float(np.median(sim.fields["rho"][self._fluid])) if "rho" in sim.fields else 1.0
        nus = [t.kinematic_viscosity(rho0) for t in sim.terms if hasattr(t, "kinematic_viscosity")]
        nus = [float(n) for n in nus if n is not None]
        self._nu = sum(nus) if nus else None
        self._every, self._every_steps = self.spec.every, self.spec.every_steps
        if self._every is None and self._every_steps is None:
            self._every_steps = 1
        # the next sample time after the current state's (the current state itself is sampled with
        # the first frame of a new run; a restart's was sampled before it was saved)
        self._schedule = None if self._every is None else sampling.SampleSchedule.after(sim.time, self._every)
        self.samples = self._size(sim.scenario.output)

    def _line(self, g) -> tuple[int, float]:
        """A height gauge's vertical axis and its line's upper end (``top``, else the domain's top; a gauge
        without either is refused in ``__init__``)."""
        axis = self.dim - 1 if g.axis is None else g.axis
        return axis, (g.top if g.top is not None else float(self._bounds[axis][1]))

    def _warn_if_on_a_wall(self, sim, g, path):
        """Warn when height gauge ``g`` runs along a wall's surface (a wall particle within 3/4 of a spacing of the
        line; the first layer lies half a spacing inside) with a threshold above 0.3: the fluid then lies on one
        side only, its kernel sum is 1/2 in the bulk and 1/4 at the surface's corner, and the default 1/2 reads
        about two spacings low (:data:`sphframe.analysis.dam_break.WALL_THRESHOLD`)."""
        from ..analysis.dam_break import WALL_THRESHOLD

        if g.threshold <= 0.3 or self._fluid.all():
            return
        axis, top = self._line(g)
        across = [a for a in range(self.dim) if a != axis]
        x = sim.fields["x"][~self._fluid]
        along = (x[:, axis] >= g.position[axis]) & (x[:, axis] <= top)
        if not along.any():
            return
        d = np.sqrt(np.sum((x[along][:, across] - np.asarray(g.position)[across]) ** 2, axis=1)).min()
        dp = getattr(sim.context, "dp", None) or sim.kernel.h
        if d <= 0.75 * float(dp):
            import warnings

            from ..errors import ScenarioWarning

            warnings.warn(f"{path}: height gauge '{g.name}' runs along a wall's surface (a wall particle "
                          f"{d:.3g} from its line), where the fluid lies on one side only: the kernel sum is 1/2 "
                          f"in the bulk and 1/4 at the surface, so threshold {g.threshold:g} reads the height about "
                          f"two spacings low; give 'threshold: {WALL_THRESHOLD:g}' for a gauge on a wall",
                          ScenarioWarning, stacklevel=2)

    # -- schedule ------------------------------------------------------------------------------------
    def _size(self, out) -> int:
        if self._every_steps is not None and out.every_steps is not None:
            return out.every_steps // self._every_steps + 2
        if self._every is not None and out.every is not None:
            return int(math.ceil(out.every / self._every)) + 2
        return int(self.spec.buffer)

    def due(self, sim) -> bool:
        """Whether a sample is due at the simulation's current step (its schedule is computed from
        the integer sample index, so a restart reproduces it)."""
        if self.last_step == sim.step:
            return False
        if self._every_steps is not None:
            return sim.step % self._every_steps == 0
        return self._schedule.due(sim.time)

    def full(self) -> bool:
        return len(self.buffer) >= self.samples

    # -- sampling ------------------------------------------------------------------------------------
    def measure(self, sim) -> dict:
        """Every gauge's quantities in the simulation's current state: ``{variable name: value}``."""
        f = sim.fields
        ids = getattr(sim, "_ids", None)  # inside a run with run.reorder: cells, row k holds particle ids[k]
        fl = self._fluid if ids is None else self._fluid[ids]
        x, m = f["x"], f["m"]
        rho = f["rho"] if "rho" in f else np.ones(sim.n)
        mi = sim.minimum_image if np.any(sim.periodic_mask) else None
        out = {}
        for g in self.spec.gauges:
            if g.kind == "point":
                vals = {"p": f.get("p"), "v": f.get("v"), "rho": rho}
                for q in g.fields:
                    arr = vals[q]
                    if arr is None:
                        out[f"probe_{g.name}_{q}"] = np.nan
                        continue
                    r = sampling.interpolate([g.position], x[fl], m[fl], rho[fl], arr[fl], sim.kernel,
                                             shepard=g.shepard, min_image=mi)
                    out[f"probe_{g.name}_{q}"] = r[0]
            elif g.kind == "height":
                axis, top = self._line(g)
                out[f"probe_{g.name}_height"] = sampling.surface_height(
                    g.position, top, axis, x[fl], m[fl], rho[fl], sim.kernel, g.threshold, g.resolution, mi,
                    g.surface)
            elif g.kind == "front":
                out[f"probe_{g.name}_front"] = sampling.front(x[self._sel[g.name]], g.axis,
                                                              self._half if g.half_spacing else 0.0)
            elif g.kind == "force":
                p = f["p"] if "p" in f else np.zeros(sim.n)
                F, M = sampling.pair_force(x, f["v"], m, rho, p, self._sel[g.name], fl, sim.kernel,
                                           nu=self._nu if g.viscous else None, centre=g.centre, min_image=mi)
                out[f"probe_{g.name}_force"] = F
                out[f"probe_{g.name}_moment"] = M if self.dim == 3 else M[0]
        return out

    def restricted(self, rows) -> "ProbeRecorder":
        """A shallow copy that measures a subset of the particles: the state passed to its :meth:`measure`
        holds only the rows ``rows`` (global ids, ascending) of the full set (an MPI run's gathered
        candidates, :mod:`sphframe.parallel.probes`); its group masks are cut to them."""
        c = copy.copy(self)
        c._fluid = self._fluid[rows]
        c._sel = {k: s[rows] for k, s in self._sel.items()}
        return c

    def sample(self, sim) -> None:
        self.buffer.append((float(sim.time), int(sim.step), self.measure(sim)))
        self.last_step = sim.step

    # -- netCDF ----------------------------------------------------------------------------------------
    def variables(self):
        """``(name, shape, units exponents, long name, gauge)`` of every variable the probes write."""
        for g in self.spec.gauges:
            qs = QUANTITIES[g.kind]
            keys = g.fields if g.kind == "point" else list(qs)
            for q in keys:
                shape, dims = qs[q]
                if g.kind == "force" and self.dim == 2:  # per unit depth
                    dims = (dims[0] - 1,) + dims[1:]
                long = _LONG[q]
                if g.kind == "height" and g.surface == "column":
                    long = "top of the continuous water column"
                yield f"probe_{g.name}_{q}", shape, dims, f"{long} ({g.kind} probe '{g.name}')", g

    def define(self, ds, units: dict) -> None:
        from ..fields import units_string

        ds.createDimension("probe_sample", self.samples)
        t = ds.createVariable("probe_time", "f8", ("time", "probe_sample"), fill_value=np.nan)
        t.units, t.long_name = units_string((0, 0, 1, 0), units), "time of each probe sample"
        s = ds.createVariable("probe_step", "i4", ("time", "probe_sample"), fill_value=-1)
        s.units, s.long_name = "1", "step of each probe sample (-1: no sample)"
        for name, shape, dims, long, g in self.variables():
            d = ("time", "probe_sample") + (("spatial",) if shape == "vector" or (shape == "moment" and self.dim == 3)
                                            else ())
            v = ds.createVariable(name, "f8", d, fill_value=np.nan)
            v.units, v.long_name = units_string(dims, units), long
            v.probe_name, v.probe_kind = g.name, g.kind
            v.probe_spec = json.dumps(g.model_dump(mode="json"))
        ds.probes_yaml = json.dumps(self.spec.model_dump(mode="json"))

    def attach(self, ds) -> None:
        """Continue writing into an existing file (a restart): its ``probe_sample`` length."""
        if "probe_sample" in ds.dimensions:
            self.samples = len(ds.dimensions["probe_sample"])

    def write(self, ds, k: int, step: int) -> None:
        """Write the buffered samples up to ``step`` into record ``k`` (padded); empty the buffer."""
        rows = [b for b in self.buffer if b[1] <= step][: self.samples]
        n, S = len(rows), self.samples
        tt = np.full(S, np.nan)
        st = np.full(S, -1, np.int32)
        tt[:n] = [r[0] for r in rows]
        st[:n] = [r[1] for r in rows]
        ds["probe_time"][k] = tt
        ds["probe_step"][k] = st
        for name, shape, _, _, _ in self.variables():
            var = ds[name]
            arr = np.full(var.shape[1:], np.nan)
            for a, r in enumerate(rows):
                arr[a] = r[2][name]
            var[k] = arr
        self.buffer = [b for b in self.buffer if b[1] > step]


def probe_series(ds):
    """The probe series of a run's dataset (as opened by :func:`sphframe.open_run`, incomplete
    frames dropped): an :class:`xarray.Dataset` with one variable per gauge quantity (``<name>_<q>``,
    the ``probe_`` prefix dropped) along ``probe_time``, samples in time order (a sample present in
    two records, which a forced frame can cause, once).  Empty when the run has no probes."""
    import xarray as xr

    if "probe_step" not in ds:
        return xr.Dataset()
    step = np.asarray(ds["probe_step"].values).reshape(-1)
    t = np.asarray(ds["probe_time"].values, float).reshape(-1)
    keep = step >= 0
    order = np.argsort(step[keep], kind="stable")
    idx = np.flatnonzero(keep)[order]
    _, first = np.unique(step[idx], return_index=True)
    idx = idx[np.sort(first)]
    out = xr.Dataset(coords={"probe_time": ("probe_time", t[idx], {"units": ds["probe_time"].attrs.get("units", ""),
                                                                   "long_name": "time of the probe sample"})})
    out["probe_step"] = ("probe_time", step[idx])
    for name in ds.data_vars:
        if not str(name).startswith("probe_") or name in ("probe_time", "probe_step"):
            continue
        da = ds[name]
        if "probe_sample" not in da.dims:
            continue
        vals = np.asarray(da.values, float)
        vals = vals.reshape((-1,) + vals.shape[2:])[idx]
        dims = ("probe_time",) + (("spatial",) if vals.ndim == 2 else ())
        out[str(name)[len("probe_"):]] = (dims, vals, dict(da.attrs))
    return out
