"""Particle fields: what a component can read or write.

A :class:`FieldSpec` names one per-particle array.  Its ``shape`` is ``"scalar"`` (N,),
``"vector"`` (N, dim) or ``"tensor"`` (N, dim, dim).  ``dims`` are the exponents of
(length, mass, time, temperature), from which the output writes a ``units`` attribute in the
scenario's unit system.  ``role`` tells the builder how the array is treated:

``state``    evolved or carried by the integrator (positions, velocities, mass, ...);
``rate``     a time derivative, zeroed at the start of every evaluation and accumulated by
             every component that writes it (several writers allowed);
``derived``  recomputed from the state at every evaluation, by exactly one producer.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

Shape = Literal["scalar", "vector", "tensor"]
Role = Literal["state", "rate", "derived"]


@dataclass(frozen=True)
class FieldSpec:
    """One per-particle array: its ``name`` (a Python identifier), ``shape`` (scalar, vector,
    tensor), unit exponents ``dims`` of (L, M, T, Theta), ``description``, ``role`` (state, rate,
    derived), for a rate the state it is the derivative of (``rate_of``), and ``dtype``."""

    name: str
    shape: Shape
    dims: tuple[int, int, int, int]  # exponents of (L, M, T, Theta)
    description: str
    role: Role = "derived"
    #: for a rate: the state field it is the time derivative of
    rate_of: str | None = None
    dtype: str = "float64"
    extra: dict = field(default_factory=dict, compare=False, hash=False)

    def array_shape(self, n: int, dim: int) -> tuple[int, ...]:
        if self.shape == "scalar":
            return (n,)
        if self.shape == "vector":
            return (n, dim)
        return (n, dim, dim)


def _f(name, shape, dims, description, role="derived", rate_of=None, dtype="float64"):
    return FieldSpec(name, shape, dims, description, role, rate_of, dtype)


#: The core fields.  Components may introduce more through their ``new_fields``.
CORE_FIELDS: dict[str, FieldSpec] = {
    f.name: f
    for f in [
        _f("x", "vector", (1, 0, 0, 0), "particle position", "state"),
        _f("v", "vector", (1, 0, -1, 0), "particle velocity", "state"),
        _f("m", "scalar", (0, 1, 0, 0), "particle mass", "state"),
        _f("rho", "scalar", (-3, 1, 0, 0), "mass density", "derived"),
        _f("p", "scalar", (-1, 1, -2, 0), "pressure", "derived"),
        _f("c", "scalar", (1, 0, -1, 0), "sound speed", "derived"),
        _f("U", "scalar", (2, 0, -2, 0), "specific internal energy", "state"),
        _f("T", "scalar", (0, 0, 0, 1), "temperature", "derived"),
        _f("dvdt", "vector", (1, 0, -2, 0), "acceleration", "rate", "v"),
        _f("drhodt", "scalar", (-3, 1, -1, 0), "rate of change of density", "rate", "rho"),
        _f("dUdt", "scalar", (2, 0, -3, 0), "rate of change of specific internal energy", "rate", "U"),
        _f("tag", "scalar", (0, 0, 0, 0), "particle group index", "state", None, "int32"),
    ]
}

#: Fields every simulation has, whatever the components.
ALWAYS = ("x", "v", "m", "dvdt")

_SYMBOLS = ("length", "mass", "time", "temperature")


def units_string(dims: tuple[int, int, int, int], system: dict[str, str]) -> str:
    """CF-style unit string, e.g. ``m s-2``, from exponents and a unit system.

    A unit system maps ``length``, ``mass``, ``time``, ``temperature`` to a unit symbol; ``"1"``
    (dimensionless, reduced units) makes that factor disappear.
    """
    parts = []
    for sym, e in zip(_SYMBOLS, dims):
        u = system.get(sym, "1")
        if e == 0 or u == "1":
            continue
        parts.append(u if e == 1 else f"{u}{e}")
    return " ".join(parts) if parts else "1"
