"""``ds.sph``: SPH-aware analysis of a run's dataset.

>>> import sphframe
>>> ds = sphframe.open_run("drop_formation.nc")   # xarray.open_dataset, with ds.sph registered

>>> ds.sph.time_series()            # energies, momenta, radius, central density, T, clustering ...
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from . import drops
from .diagnostics import time_series_diagnostics


@xr.register_dataset_accessor("sph")
class SPHAccessor:
    def __init__(self, ds: xr.Dataset):
        self._ds = ds

    # -- basic facts ------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        return int(self._ds.sizes["spatial"])

    @property
    def smoothing_length(self) -> float:
        return float(self._ds.attrs.get("smoothing_length", np.nan))

    @property
    def spacing(self) -> float:
        """Initial mean inter-particle spacing, (m/rho)^(1/d) at the first frame."""
        ds = self._ds
        if "rho" in ds:
            return float(np.median((ds["m"] / ds["rho"].isel(time=0)).values) ** (1.0 / self.dim))
        return float("nan")

    def frame(self, k: int) -> dict:
        ds = self._ds
        out = {"m": ds["m"].values}
        for f in ds.data_vars:
            if "time" in ds[f].dims and "particle" in ds[f].dims:
                out[f] = ds[f].isel(time=k).values
        return out

    def total_pressure(self) -> xr.DataArray:
        """p, plus the long-range cohesive pressure p_coh when the run split it off."""
        ds = self._ds
        p = ds["p"]
        return p + ds["p_coh"] if "p_coh" in ds else p

    def groups(self) -> list[str]:
        g = self._ds.get("group")
        return str(g.attrs.get("group_names", "")).split(",") if g is not None else []

    def probes(self) -> xr.Dataset:
        """The run's probe and gauge series (:func:`sphframe.probes.recorder.probe_series`): one
        variable per gauge quantity along ``probe_time``; empty without probes."""
        from ..probes.recorder import probe_series

        return probe_series(self._ds)

    def is_drop(self) -> bool:
        """Whether the run is a free body of fluid, for which the drop geometry (radius, central
        density, clustering ...) means something: no boundary particles (walls), no periodic
        boundary (:attr:`Boundary.periodic`) and no body acceleration (:meth:`Term.body_acceleration`)."""
        from .diagnostics import body_acceleration_of
        from .errors import _registry, scenario_of
        from .plot import wall_groups

        try:
            sc = scenario_of(self._ds)
        except ValueError:
            return True  # not written by sphframe run: the drop metrics as before
        if wall_groups(self._ds) or body_acceleration_of(self._ds) is not None:
            return False
        reg = _registry(self._ds)
        for b in sc.get("boundaries", []) or []:
            cls = reg.components["boundary"].get((b or {}).get("name"))
            if cls is not None and cls.periodic:
                return False
        return True

    # -- time series ---------------------------------------------------------------------------
    def time_series(self, exclude: float | None = None) -> xr.Dataset:
        """Diagnostics of every frame: every registered diagnostic that gives a time series
        (:mod:`sphframe.analysis.diagnostics`: kinetic, internal and total energy, linear momentum,
        also as ``momentum``, max speed, and any plugin's), plus the drop geometry (radius, central
        density and pressure, shape, clustering) and the mean temperature.

        ``exclude``: depth below the surface left out of the "central" averages (default 2 H, the
        cohesion smoothing length if present in the scenario, else 2 h).
        """
        ds = self._ds
        nt = ds.sizes["time"]
        dim = self.dim
        sp = self.spacing
        if exclude is None:
            exclude = 2.0 * _cohesion_length(ds, self.smoothing_length)
        cols = {k: np.full(nt, np.nan) for k in (
            "angular_momentum", "radius_equivalent", "radius_profile", "central_density", "central_pressure",
            "mean_temperature", "clustering_index", "n_clusters", "orientation", "elongation", "deformation")}
        com = np.zeros((nt, dim))
        for k in range(nt):
            f = self.frame(k)
            x, v, m = f["x"], f["v"], f["m"]
            com[k] = drops.centre_of_mass(x, m)
            if dim >= 2:
                am = drops.angular_momentum(x, v, m)
                cols["angular_momentum"][k] = am if dim == 2 else np.linalg.norm(am)
            if dim == 2:
                cols["orientation"][k], cols["elongation"][k] = drops.principal_axis(x, m)
                cols["deformation"][k] = drops.deformation(x, m)
            if "rho" in f:
                rho = f["rho"]
                R = drops.equivalent_radius(m, rho, dim)
                cols["radius_equivalent"][k] = R
                cols["radius_profile"][k] = drops.profile_radius(x, rho, com[k], sp)
                mask = drops.central_mask(x, com[k], R, exclude)
                if mask.any():
                    cols["central_density"][k] = rho[mask].mean()
                    if "p" in f:
                        ptot = f["p"] + f.get("p_coh", 0.0)
                        cols["central_pressure"][k] = ptot[mask].mean()
            if "T" in f:
                cols["mean_temperature"][k] = np.sum(m * f["T"]) / m.sum()
            if np.isfinite(sp):
                cols["clustering_index"][k] = drops.clustering_index(x, sp)
                cols["n_clusters"][k] = drops.clusters(x, 2.0 * sp).max() + 1
        if dim == 2:
            cols["orientation"] = 0.5 * np.unwrap(2 * cols["orientation"])
        out = xr.Dataset({k: ("time", v) for k, v in cols.items()}, coords={"time": ds["time"].values})
        out["centre_of_mass"] = (("time", "spatial"), com)
        # energies, momentum, speeds ...: the registered diagnostics (built-in and plugins'), one implementation
        for name, da in time_series_diagnostics(ds).items():
            out[name] = (da.dims, da.values, da.attrs)
        if "linear_momentum" in out:
            out["momentum"] = out["linear_momentum"]  # the earlier name of the same series
        _describe_time_series(out)
        out.attrs["exclude"] = exclude
        out.attrs["source_scenario"] = ds.attrs.get("title", "")
        return out

    def radial_profile(self, field: str = "rho", time: float | None = None, width: float | None = None) -> xr.DataArray:
        """Mean of ``field`` in radial shells around the centre of mass, at the frame nearest ``time``
        (default: the last), shells ``width`` wide (default: the initial spacing)."""
        ds = self._ds
        k = -1 if time is None else int(np.argmin(np.abs(ds["time"].values - time)))
        f = self.frame(k)
        width = width or self.spacing
        c = drops.centre_of_mass(f["x"], f["m"])
        vals = self.total_pressure().isel(time=k).values if field == "p_total" else f[field]
        rmax = float(np.linalg.norm(f["x"] - c, axis=1).max()) + width
        r, prof = drops.radial_profile(f["x"], vals, c, np.arange(0.0, rmax + width, width))
        da = xr.DataArray(prof, coords={"r": r}, dims=("r",), name=field)
        da.attrs["long_name"] = f"radial profile of {field} at t = {float(ds['time'][k]):.6g}"
        da["r"].attrs["long_name"] = "distance from the centre of mass"
        return da

    def capillary(self, n: int = 2, since: float | None = None) -> dict:
        """Period, damping and implied surface tension of a drop's n = 2 shape oscillation
        (:func:`sphframe.analysis.drops.capillary_oscillation` on the deformation time series, with
        R the mean equivalent radius and rho the mean central density over the fitted frames); also
        ``times`` and ``deformation``, the series it fitted (all frames)."""
        ts = self.time_series()
        t = ts["time"].values
        sel = t >= since if since is not None else np.ones(len(t), bool)
        R = float(np.nanmean(ts["radius_equivalent"].values[sel]))
        rho = float(np.nanmean(ts["central_density"].values[sel]))
        out = drops.capillary_oscillation(t, ts["deformation"].values, R, rho, n=n, since=since)
        out["mean_temperature"] = float(np.nanmean(ts["mean_temperature"].values[sel]))
        out["times"], out["deformation"] = t, ts["deformation"].values
        return out

    def collision(self, sigma: float, eta: float) -> dict:
        """Re, We, Oh and x = b/D of a two-group collision, from the first frame."""
        ds = self._ds
        g = ds["group"].values
        f = self.frame(0)
        x, v, m, rho = f["x"], f["v"], f["m"], f["rho"]
        c, u, D, rh = [], [], [], []
        for k in range(2):
            s = g == k
            c.append(drops.centre_of_mass(x[s], m[s]))
            u.append((m[s][:, None] * v[s]).sum(0) / m[s].sum())
            D.append(2 * drops.equivalent_radius(m[s], rho[s], self.dim))
            mask = drops.central_mask(x[s], c[-1], D[-1] / 2, 2.0 * _cohesion_length(ds, self.smoothing_length))
            rh.append(rho[s][mask].mean() if mask.any() else rho[s].mean())
        U = float(np.linalg.norm(u[1] - u[0]))
        Dm = float(np.mean(D))
        b = drops.impact_parameter(c[0], u[0], c[1], u[1])
        out = drops.collision_numbers(float(np.mean(rh)), U, Dm, eta, sigma)
        out.update({"U_rel": U, "D": Dm, "b": b, "x": b / Dm, "rho": float(np.mean(rh))})
        return out


_TIME_SERIES_UNITS = {"radius_equivalent": "length", "radius_profile": "length", "central_density": "mass length-3"}
_TIME_SERIES_DESCRIPTIONS = {
    "kinetic_energy": "total kinetic energy sum m v^2/2",
    "internal_energy": "total internal energy sum m U",
    "total_energy": "kinetic + internal energy",
    "potential_energy": "potential energy of the fluid in the body acceleration, -sum m g.x",
    "mechanical_energy": "kinetic + potential energy of the fluid",
    "angular_momentum": "angular momentum about the centre of mass",
    "radius_equivalent": "radius of the disk/ball of volume sum m/rho",
    "radius_profile": "radius where the radial density profile falls to half its central value",
    "central_density": "mean density deeper than 'exclude' below the surface",
    "central_pressure": "mean total pressure (p + p_coh) deeper than 'exclude' below the surface",
    "mean_temperature": "mass-weighted mean temperature",
    "clustering_index": "std/mean of nearest-neighbour distances (rings and clusters raise it)",
    "n_clusters": "connected groups of particles linked closer than 2 spacings",
    "max_speed": "largest particle speed",
    "orientation": "angle of the long principal axis of the mass distribution (radians, unwrapped mod pi)",
    "elongation": "ratio of the principal second moments (1 for a disk)",
    "deformation": "(Ixx - Iyy) / (Ixx + Iyy) about the centre of mass (signed n = 2 deformation)",
    "momentum": "total linear momentum",
    "centre_of_mass": "centre of mass",
}


def _describe_time_series(out: xr.Dataset) -> None:
    """Set ``long_name`` and ``units`` of the time series of :meth:`time_series` that ``out`` holds."""
    for k, d in _TIME_SERIES_DESCRIPTIONS.items():
        if k not in out:
            continue
        out[k].attrs["long_name"] = d
        out[k].attrs["units"] = _TIME_SERIES_UNITS.get(k, "1" if k in ("clustering_index", "n_clusters") else "")


def _cohesion_length(ds, h):
    """The range H of a long-range interaction (a cohesion on its own smoothing length): the largest
    :meth:`~sphframe.components.term.Term.interaction_range` the run's terms declare, whatever their
    names; ``h`` when none declares one (or the scenario cannot be read)."""
    from ..components.term import Term
    from .errors import _declaring, _registry, scenario_of

    try:
        sc = scenario_of(ds)
        ranges = [t.interaction_range() for _, t in _declaring(sc, "term", _registry(ds), "interaction_range", Term)]
    except Exception:  # noqa: BLE001 - a run whose scenario or components are not readable here
        return h
    ranges = [float(r) for r in ranges if r is not None]
    return max(ranges) if ranges else h
