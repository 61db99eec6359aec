"""Figures of runs (matplotlib, PNG): particle positions coloured by a field, and time sequences."""
from __future__ import annotations

import numpy as np
import xarray as xr


def _mpl():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        from ..errors import ScenarioError

        raise ScenarioError("plotting needs matplotlib: pip install 'sphframe[plot]'") from exc
    return plt


def nearest_frames(ds: xr.Dataset, times) -> list[int]:
    t = ds["time"].values
    return [int(np.argmin(np.abs(t - tt))) for tt in times]


def color_fields(ds: xr.Dataset) -> list[str]:
    """The fields ``particles`` can colour by: every variable with a ``particle`` dimension (scalars as
    they are, vectors by their magnitude, tensors by their Frobenius norm)."""
    return sorted(str(v) for v in ds.data_vars if "particle" in ds[v].dims)


def color_values(ds: xr.Dataset, field: str, k: int) -> tuple[np.ndarray, str]:
    """The scalar that colours the particles at frame ``k``, and its label.

    Scalar fields as they are; a vector v by |v| = sqrt(sum_i v_i^2); a tensor S by its Frobenius norm
    |S| = sqrt(sum_ij S_ij^2).  Fields without a ``particle`` dimension (``dt``, ``step``) have no value
    per particle and are refused (``ValueError`` naming the valid fields)."""
    if field not in ds or "particle" not in ds[field].dims:
        raise ValueError(f"cannot colour particles by '{field}' (no value per particle); fields: "
                         f"{', '.join(color_fields(ds))}")
    da = ds[field]
    if "time" in da.dims:
        da = da.isel(time=k)
    label = field
    extra = [d for d in da.dims if d != "particle"]
    if extra:
        da = np.sqrt((da.astype(float) ** 2).sum(extra))
        label = f"|{field}|" if len(extra) == 1 else f"|{field}| (Frobenius norm)"
    units = _units(ds[field])
    return np.asarray(da.transpose("particle").values, dtype=float), f"{label} [{units}]" if units else label


def _units(da) -> str:
    """The variable's units string, or '' for a dimensionless '1' (reduced units)."""
    u = str(da.attrs.get("units", ""))
    return "" if u == "1" else u


def wall_groups(ds: xr.Dataset) -> list[int]:
    """Indices of the groups that no ``particles`` entry of the scenario made (the boundaries' particles)."""
    import yaml

    names = str(ds["group"].attrs.get("group_names", "")).split(",") if "group" in ds else []
    try:
        sc = yaml.safe_load(ds.attrs.get("scenario_yaml", "")) or {}
        fluid = {p.get("group") for p in sc.get("particles", []) if isinstance(p, dict)}
    except yaml.YAMLError:
        return []
    if not fluid - {None}:
        return []
    return [i for i, n in enumerate(names) if n and n not in fluid]


def particles(ds: xr.Dataset, times, field: str = "rho", path: str = "particles.png", ncols: int | None = None,
              size: float | None = None, title: str | None = None, vmin=None, vmax=None) -> str:
    """One panel per time: particle positions coloured by ``field`` (like the seed's Figs. 1-2).

    The colour is :func:`color_values` (vectors by magnitude, tensors by Frobenius norm); the colour
    bar is labelled with the field and its units, the axes with x, y and the length unit.  Boundary
    particles (:func:`wall_groups`) are drawn grey and smaller, under the fluid, and take no part in
    the colour range."""
    plt = _mpl()
    frames = nearest_frames(ds, times)
    n = len(frames)
    ncols = ncols or min(n, 4)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 3.3 * nrows), squeeze=False, constrained_layout=True)
    walls = wall_groups(ds)
    is_wall = np.isin(ds["group"].values, walls) if walls else np.zeros(ds.sizes["particle"], dtype=bool)
    vals = {k: color_values(ds, field, k) for k in frames}
    label = vals[frames[0]][1]
    allv = np.concatenate([v[~is_wall] if (~is_wall).any() else v for v, _ in vals.values()])
    allv = allv[np.isfinite(allv)]
    if allv.size:
        vmin = np.percentile(allv, 1) if vmin is None else vmin
        vmax = np.percentile(allv, 99) if vmax is None else vmax
    x_all = np.concatenate([ds["x"].isel(time=k).values for k in frames])
    lo, hi = x_all.min(0), x_all.max(0)
    pad = 0.05 * (hi - lo).max()
    s = size if size is not None else max(0.5, 4000.0 / ds.sizes["particle"])
    lu = _units(ds["x"])
    sc = None
    for a, k in zip(axes.flat, frames):
        x = ds["x"].isel(time=k).values
        y = x[:, 1] if x.shape[1] > 1 else np.zeros(len(x))
        if is_wall.any():
            a.scatter(x[is_wall, 0], y[is_wall], c="0.6", s=0.5 * s, linewidths=0, label="wall")
        f = ~is_wall
        sc = a.scatter(x[f, 0], y[f], c=vals[k][0][f], s=s, cmap="viridis", vmin=vmin, vmax=vmax, linewidths=0)
        a.set_aspect("equal")
        a.set_xlim(lo[0] - pad, hi[0] + pad)
        if x.shape[1] > 1:
            a.set_ylim(lo[1] - pad, hi[1] + pad)
        a.set_xlabel(f"x [{lu}]" if lu else "x", fontsize=8)
        a.set_ylabel(f"y [{lu}]" if lu else "y", fontsize=8)
        tu = _units(ds["time"])
        a.set_title(f"t = {float(ds['time'][k]):.4g}{' ' + tu if tu else ''}", fontsize=9)
        a.tick_params(labelsize=7)
    for a in list(axes.flat)[n:]:
        a.axis("off")
    if sc is not None:
        cb = fig.colorbar(sc, ax=axes, shrink=0.8)
        cb.set_label(label)
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_capillary(fit: dict, path: str) -> str:
    """The deformation (Ixx - Iyy)/(Ixx + Iyy) of a drop against time with the fitted damped
    oscillation: ``fit`` is what ``ds.sph.capillary()`` returns (the series and the fit)."""
    import platform

    plt = _mpl()
    t, D = fit["times"], fit["deformation"]
    tt = np.linspace(t.min(), t.max(), 800)
    s = tt - fit["t0"]
    model = fit["offset"] + np.exp(-fit["gamma"] * s) * (fit["cos"] * np.cos(fit["omega"] * s)
                                                         + fit["sin"] * np.sin(fit["omega"] * s))
    fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
    ax.plot(t, D, "o", ms=3, label="sphframe: deformation of the drop")
    ax.plot(tt, model, "-", lw=1.2, label=f"fit: period {fit['period']:.1f}, damping {fit['gamma']:.4f}, "
            f"sigma = {fit['sigma']:.2f}")
    ax.axhline(fit["offset"], color="0.7", lw=0.8)
    ax.set_xlabel("t")
    ax.set_ylabel("(Ixx - Iyy) / (Ixx + Iyy)")
    ax.set_title(f"n = 2 capillary oscillation, R = {fit['R']:.2f}, rho = {fit['rho']:.3f}")
    ax.legend(fontsize=8)
    fig.text(0.01, 0.01, f"{platform.machine()} {platform.system()}", fontsize=6, color="0.5")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
