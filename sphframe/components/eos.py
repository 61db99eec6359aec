"""Contract for equations of state.

An equation of state is an :class:`~sphframe.components.base.Operation` that runs once per particle
(a ``particle`` function) after the density is known.  It also exposes scalar ``numba.njit``
functions for analysis and the thermodynamic-consistency checks of :mod:`sphframe.testing`:

* ``pressure(rho, U, c)`` and ``sound_speed(rho, U, c)`` (``c`` = ``constants()``),
* optionally ``temperature(rho, U, c)`` and ``energy(rho, T, c)`` for caloric EOS;
* optionally ``density(p, U, c)``, the inverse of ``pressure`` at fixed ``U`` (solid-wall
  boundaries use it to give their particles the density of the extrapolated pressure).

``U`` is ignored by barotropic equations of state.
"""
from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np
from numba import njit

from .base import Operation


class EquationOfState(Operation):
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
