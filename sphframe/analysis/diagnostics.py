"""Contract for diagnostics: named reductions of a run's dataset (time series or scalars).

The registered diagnostics (these built-ins and any plugin's, through
``sphframe_register_diagnostics``) are the one implementation of the quantities they name:
``ds.sph.time_series()`` and ``sphframe analyze`` take every one of them that gives a time series
(a DataArray with dims ``("time",)`` or ``("time", "spatial")``).  This module does not import
xarray (``import sphframe`` stays light); ``compute`` receives a dataset.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np
from pydantic import Field

from ..components.base import Component, Params

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr


class Diagnostic(Component):
    """A named reduction of a run's dataset (``xarray.Dataset`` with dims time x particle x spatial).

    Contract: class variables ``name``, ``reference``, a docstring with the formula, ``needs`` (the
    data variables it reads) and ``units`` (a unit string, or ``"1"``); ``Params`` as for every
    component (most diagnostics have none).  :meth:`compute` returns an ``xarray.DataArray``:
    dims ``("time",)`` or ``("time", "spatial")`` for a time series (added to
    ``ds.sph.time_series()`` and to the ``sphframe analyze`` table), any other shape for a
    scalar summary.  :meth:`available` says whether a dataset has what it needs; it is checked
    before :meth:`compute` is called.  ``sphframe.testing.check_diagnostic`` checks the contract.
    """

    kind: ClassVar[str] = "diagnostic"
    #: fields of the dataset it needs
    needs: ClassVar[tuple[str, ...]] = ()
    units: ClassVar[str] = "1"

    def compute(self, ds: "xr.Dataset") -> "xr.DataArray":  # pragma: no cover - contract
        raise NotImplementedError

    def available(self, ds: "xr.Dataset") -> bool:
        return all(n in ds for n in self.needs)


def _frame_sum(da):
    return da.sum("particle")


class KineticEnergy(Diagnostic):
    """Total kinetic energy :math:`E_k = \\sum_i \\tfrac12 m_i |v_i|^2`.

    Reference: Monaghan (1992) ARA&A 30, 543, sec. 3 (energy conservation of SPH).
    """

    name: ClassVar[str] = "kinetic_energy"
    reference: ClassVar[str] = "Monaghan (1992) ARA&A 30, 543"
    needs: ClassVar[tuple] = ("m", "v")

    def compute(self, ds):
        return (0.5 * ds["m"] * (ds["v"] ** 2).sum("spatial")).sum("particle")


class InternalEnergy(Diagnostic):
    """Total internal energy :math:`E_U = \\sum_i m_i U_i`.

    Reference: Monaghan (1992) ARA&A 30, 543, sec. 3.
    """

    name: ClassVar[str] = "internal_energy"
    reference: ClassVar[str] = "Monaghan (1992) ARA&A 30, 543"
    needs: ClassVar[tuple] = ("m", "U")

    def compute(self, ds):
        return (ds["m"] * ds["U"]).sum("particle")


class LinearMomentum(Diagnostic):
    """Total linear momentum :math:`P = \\sum_i m_i v_i` (a vector over ``spatial``).

    Reference: Monaghan (1992) ARA&A 30, 543, sec. 3.
    """

    name: ClassVar[str] = "linear_momentum"
    reference: ClassVar[str] = "Monaghan (1992) ARA&A 30, 543"
    needs: ClassVar[tuple] = ("m", "v")

    def compute(self, ds):
        return (ds["m"] * ds["v"]).sum("particle")


class MaxSpeed(Diagnostic):
    """Largest particle speed :math:`\\max_i |v_i|`.

    Reference: PySPH examples/taylor_green.py (decay of max |v|).
    """

    name: ClassVar[str] = "max_speed"
    reference: ClassVar[str] = "Ramachandran et al. (2021) PySPH, ACM TOMS 47, 34"
    needs: ClassVar[tuple] = ("v",)

    def compute(self, ds):
        return np.sqrt((ds["v"] ** 2).sum("spatial")).max("particle")


class TotalEnergy(Diagnostic):
    """Total energy :math:`E = E_k + E_U = \\sum_i m_i (\\tfrac12 |v_i|^2 + U_i)` (kinetic plus internal).

    Reference: Monaghan (1992) ARA&A 30, 543, sec. 3.
    """

    name: ClassVar[str] = "total_energy"
    reference: ClassVar[str] = "Monaghan (1992) ARA&A 30, 543"
    needs: ClassVar[tuple] = ("m", "v", "U")

    def compute(self, ds):
        return KineticEnergy().compute(ds) + InternalEnergy().compute(ds)


def body_acceleration_of(ds):
    """The uniform body acceleration g of a run (the sum of what its scenario's terms declare through
    :meth:`~sphframe.components.term.Term.body_acceleration`, whatever their names), or None when
    no term declares one or the scenario cannot be read."""
    from .errors import _body_acceleration, _registry, scenario_of

    try:
        sc = scenario_of(ds)
        g = _body_acceleration(sc, int(ds.sizes["spatial"]), _registry(ds))
    except Exception:  # noqa: BLE001 - a dataset without a readable scenario, or a foreign component
        return None
    return g if np.any(g != 0) else None


def _fluid(ds):
    """True for the particles of the scenario's own groups (not the boundaries')."""
    from .errors import scenario_of

    n = ds.sizes["particle"]
    if "group" not in ds:
        return np.ones(n, bool)
    try:
        ng = len(scenario_of(ds).get("particles", []))
    except Exception:  # noqa: BLE001
        return np.ones(n, bool)
    return np.asarray(ds["group"].values) < ng


class GravityParams(Params):
    gravity: list[float] | None = Field(
        None, description="the body acceleration g (default: the sum of what the run's terms declare)",
        json_schema_extra={"units": "length time-2"})


def _gravity(diag, ds):
    g = diag.params.gravity if diag.params is not None else None
    if g is not None:
        return np.asarray(g, float) if len(g) == ds.sizes["spatial"] else None
    return body_acceleration_of(ds)


class PotentialEnergy(Diagnostic):
    r"""Potential energy of the fluid in the uniform body acceleration g its terms declare
    (:meth:`Term.body_acceleration`, e.g. gravity), :math:`E_p = -\sum_i m_i\,g\cdot x_i` over the
    fluid particles (the boundaries' fixed particles are left out); zero at the origin.  Available
    when a term declares a body acceleration.

    Reference: Monaghan (1994) J. Comput. Phys. 110, 399, sec. 4 (energy of free-surface flows).
    """

    name: ClassVar[str] = "potential_energy"
    reference: ClassVar[str] = "Monaghan (1994) JCP 110, 399"
    needs: ClassVar[tuple] = ("m", "x")
    Params = GravityParams
    example_params: ClassVar[dict] = {"gravity": [0.0, -1.0]}

    def available(self, ds):
        return super().available(ds) and _gravity(self, ds) is not None

    def compute(self, ds):
        g = _gravity(self, ds)
        fl = _fluid(ds)
        import xarray as xr

        w = xr.DataArray(np.where(fl, 1.0, 0.0), dims=("particle",))
        gx = (ds["x"] * xr.DataArray(np.asarray(g, float), dims=("spatial",))).sum("spatial")
        return -(w * ds["m"] * gx).sum("particle")


class MechanicalEnergy(Diagnostic):
    r"""Kinetic plus potential energy of the fluid, :math:`E_k + E_p = \sum_i m_i(\tfrac12|v_i|^2 - g\cdot x_i)`
    (fluid particles; conserved by an inviscid flow in a uniform field with fixed walls, dissipated
    by viscosity).  Available when a term declares a body acceleration.

    Reference: Monaghan (1994) J. Comput. Phys. 110, 399, sec. 4.
    """

    name: ClassVar[str] = "mechanical_energy"
    reference: ClassVar[str] = "Monaghan (1994) JCP 110, 399"
    needs: ClassVar[tuple] = ("m", "x", "v")
    Params = GravityParams
    example_params: ClassVar[dict] = {"gravity": [0.0, -1.0]}

    def available(self, ds):
        return super().available(ds) and _gravity(self, ds) is not None

    def compute(self, ds):
        import xarray as xr

        w = xr.DataArray(np.where(_fluid(ds), 1.0, 0.0), dims=("particle",))
        ek = (w * 0.5 * ds["m"] * (ds["v"] ** 2).sum("spatial")).sum("particle")
        return ek + PotentialEnergy(self.params).compute(ds)


BUILTIN_DIAGNOSTICS = [KineticEnergy, InternalEnergy, TotalEnergy, LinearMomentum, MaxSpeed, PotentialEnergy,
                       MechanicalEnergy]


def time_series_diagnostics(ds, registry=None) -> dict:
    """``{name: DataArray}`` of every registered diagnostic that is available for ``ds`` and gives a
    time series; a failing one is skipped with a warning naming it and its distribution."""
    import warnings

    if registry is None:
        from ..registry import default_registry

        registry = default_registry()
    out = {}
    for name, cls in sorted(registry.components["diagnostic"].items()):
        try:
            d = cls()
            if not d.available(ds):
                continue
            da = d.compute(ds)
        except Exception as exc:  # noqa: BLE001 - a broken plugin diagnostic must not break the others
            from ..plugins import PluginWarning

            warnings.warn(f"diagnostic '{name}' ({cls.distribution}) failed: {type(exc).__name__}: {exc}",
                          PluginWarning, stacklevel=2)
            continue
        if set(da.dims) == {"time", "spatial"}:
            da = da.transpose("time", "spatial")
        if tuple(da.dims) in (("time",), ("time", "spatial")):
            da = da.drop_vars([c for c in da.coords if c != "time"])
            da.attrs.setdefault("long_name", cls.summary())
            out[name] = da
    return out
