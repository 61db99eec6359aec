"""Contract for equations of state.

An equation of state is an :class:`~sphframe.components.base.Operation` that runs once per particle
(a ``particle`` function) after the density is known.  It also exposes scalar ``numba.njit``
functions for analysis and the thermodynamic-consistency checks of :mod:`sphframe.testing`:

* ``pressure(rho, U, c)`` and ``sound_speed(rho, U, c)`` (``c`` = ``constants()``),
* optionally ``temperature(rho, U, c)`` and ``energy(rho, T, c)`` for caloric EOS;
* optionally ``density(p, U, c)``, the inverse of ``pressure`` at fixed ``U`` (solid-wall
  boundaries use it to give their particles the density of the extrapolated pressure).

``U`` is ignored by barotropic equations of state.

Two contract methods tell the rest of the framework about the thermodynamics, so that no
component needs to know another by name or guess from parameter names:

* :meth:`EquationOfState.heat_capacity` -- the specific heat at constant volume :math:`c_v`
  (heat conduction turns a conductivity into a diffusivity with it; the analysis uses it);
* :meth:`EquationOfState.derived_state` and :meth:`EquationOfState.initial_state` -- the state
  fields the EOS sets at the start from what the initial conditions give (the default: ``U`` from
  a given ``T`` through ``energy``, at the density of the first evaluation).
"""
from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np
from numba import njit

from .base import Operation


class EquationOfState(Operation):
    """Base of equations of state: a per-particle operation computing ``p`` and ``c`` (and ``T``
    when ``caloric``) from its scalar njit functions ``pressure(rho, U, c)``,
    ``sound_speed(rho, U, c)`` (``temperature``/``energy`` for caloric ones, ``c`` =
    :meth:`constants`); NumPy conveniences ``p_of``, ``c_of``, ... map them over arrays; and the
    thermodynamic contract (:meth:`heat_capacity`, :meth:`derived_state`, :meth:`initial_state`)."""

    kind: ClassVar[str] = "equation_of_state"
    #: True if p depends on the internal energy (then U is a state field the scene must evolve or hold)
    caloric: ClassVar[bool] = False
    pressure: ClassVar[Callable]
    sound_speed: ClassVar[Callable]
    temperature: ClassVar[Callable | None] = None
    energy: ClassVar[Callable | None] = None
    density: ClassVar[Callable | None] = None

    def constants(self) -> tuple:  # pragma: no cover - contract
        raise NotImplementedError

    def long_range_cohesion(self) -> float | None:
        """The coefficient :math:`a` of a cohesive pressure :math:`-a\\,\\rho_H^2` that this EOS leaves to a
        long-range cohesion term (Nugent & Posch 2000), or None when the EOS has no such part (the
        contract ``vdw_cohesion`` checks: it works with any EOS that declares one).  Default None."""
        return None

    def density_limit(self) -> float | None:
        """The density the EOS cannot reach (the blow-up guard stops a run at it), or None if it has none."""
        return None

    # NumPy conveniences -----------------------------------------------------------------
    def p_of(self, rho, U=None):
        return _vec(type(self).pressure, rho, U, self.constants())

    def c_of(self, rho, U=None):
        return _vec(type(self).sound_speed, rho, U, self.constants())

    def T_of(self, rho, U):
        return _vec(type(self).temperature, rho, U, self.constants())

    def U_of(self, rho, T):
        return _vec(type(self).energy, rho, T, self.constants())

    def rho_of(self, p, U=None):
        """Density of pressure ``p`` (the inverse of ``pressure``); None if the EOS has no inverse."""
        if type(self).density is None:
            return None
        return _vec(type(self).density, p, U, self.constants())

    def initial_energy(self, rho, T):
        """Specific internal energy from density and temperature (for initial conditions)."""
        if type(self).energy is None:
            raise ValueError(f"equation of state '{self.name}' has no caloric relation U(rho, T)")
        return self.U_of(rho, T)

    # -- the thermodynamic contract (used by the builder, heat conduction and the analysis) ----------
    def density_of_pressure(self, p, T=None):
        """The density at pressure ``p`` (and temperature ``T`` for an EOS that depends on it), as an
        array: the exact inverse of the pressure relation, for initial states given by their pressure
        (``hydrostatic_lattice``).  Default: None, the EOS has no such inverse (the caller refuses)."""
        return None

    def heat_capacity(self) -> float | None:
        """Specific heat at constant volume :math:`c_v = (\\partial U/\\partial T)_\\rho` (per unit
        mass), or None when the EOS has no temperature (a barotropic EOS).  Heat conduction uses it
        for the thermal diffusivity :math:`\\kappa/(\\rho c_v)` (with :math:`c_v = 1` when None)."""
        return None

    def derived_state(self, given: set[str]) -> set[str]:
        """The state fields this EOS sets at the start when the particle groups give the fields
        ``given`` (the builder then does not ask the initial conditions for them).

        Default: ``{"U"}`` when ``T`` is given, ``U`` is not, and the EOS has ``energy`` (U(rho, T))."""
        if type(self).energy is not None and "T" in given and "U" not in given:
            return {"U"}
        return set()

    def initial_state(self, fields: dict, given: dict) -> dict:
        """The arrays of the fields named by :meth:`derived_state`, from ``fields`` (every field
        after a first evaluation of the rates: the density and the fields the EOS reads are known,
        the derived state is still 0) and ``given`` (the values the particle groups gave, before
        that evaluation overwrote the derived ones such as ``T``).

        Default: ``U = energy(rho, T)`` with the given temperature."""
        if "T" not in given:
            raise ValueError("the initial conditions give no temperature or internal energy")
        return {"U": self.initial_energy(fields["rho"], given["T"])}


# Not cache=True: the first argument is a dispatcher, whose numba type is specific to one process, so an
# on-disk cache would never hit, would gain an entry in every process, and once it holds more entries
# than NUMBA_FUNCTION_CACHE_SIZE (128) saving its index fails with 'ReferenceError: underlying object
# has vanished' (numba keeps only that many rebuilt dispatchers alive), breaking every later call.
@njit
def _apply2(f, a, b, c):
    out = np.empty(a.size)
    for k in range(a.size):
        out[k] = f(a[k], b[k], c)
    return out


def _vec(f, a, b, c):
    from ..compile import codegen

    a = np.asarray(a, dtype=float)
    b = np.zeros_like(a) if b is None else np.broadcast_to(np.asarray(b, dtype=float), a.shape)
    args = (np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel(), tuple(float(x) for x in c))
    try:  # cached across processes when f is importable by name (every registered EOS's functions are)
        fn = codegen.elementwise(f, 2, True)
    except TypeError:
        fn = None
    flat = fn(*args) if fn is not None else _apply2(f, *args)
    return flat.reshape(a.shape)
