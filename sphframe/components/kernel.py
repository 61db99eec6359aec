"""Contract for smoothing kernels.

A kernel is ``W(r, h) = sigma_d / h**d * f(q)`` with ``q = r/h`` and compact support
``q < q_max``.  A kernel class provides

* ``shape`` and ``shape_derivative``: module-level ``numba.njit`` scalar functions ``f(q)`` and
  ``f'(q)``, returning 0 for ``q >= q_max``;
* ``q_max``: the support radius in units of ``h``;
* ``sigma``: ``{dim: sigma_d}`` for dim = 1, 2, 3 such that the integral of W is 1 (or override
  ``normalisation(dim)`` to compute it).

The scenario gives either the smoothing length ``h`` or the support radius ``support``
(``support = q_max * h``).
"""
from __future__ import annotations

import math
from typing import Callable, ClassVar

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from .base import Component, Params


class KernelParams(Params):
    h: float | None = Field(None, gt=0, description="smoothing length h", json_schema_extra={"units": "length"})
    support: float | None = Field(
        None, gt=0, description="support radius (q_max * h); give this or h", json_schema_extra={"units": "length"}
    )

    @model_validator(mode="after")
    def _one_of(self):
        if (self.h is None) == (self.support is None):
            raise ValueError("give exactly one of 'h' (smoothing length) or 'support' (support radius)")
        return self


# Not cache=True: the first argument is a dispatcher, whose numba type is specific to one process, so an
# on-disk cache would never hit, would gain an entry in every process, and once it holds more entries
# than NUMBA_FUNCTION_CACHE_SIZE (128) saving its index fails with 'ReferenceError: underlying object
# has vanished' (numba keeps only that many rebuilt dispatchers alive), breaking every later call.
@njit
def _apply(f, q):
    out = np.empty(q.size)
    flat = q.ravel()
    for k in range(q.size):
        out[k] = f(flat[k])
    return out.reshape(q.shape)


def _map(f, q):
    """f over the elements of q (any shape): a cached generated function when f is importable by
    name (every registered kernel's is), else the generic, per-process-compiled ``_apply``."""
    from ..compile import codegen

    q = np.asarray(q, dtype=float)
    try:
        fn = codegen.elementwise(f, 1, False)
    except TypeError:
        return _apply(f, q)
    return fn(np.ascontiguousarray(q).ravel()).reshape(q.shape)


class Kernel(Component):
    """Base of smoothing kernels ``W(r, h) = sigma_d / h^d f(r / h)``: ``q_max`` (support in units
    of h), module-level njit ``shape`` f(q) and ``shape_derivative`` f'(q), and ``sigma`` or
    ``normalisation(dim)``; ``w``/``dwdr`` evaluate W and dW/dr on arrays."""

    kind: ClassVar[str] = "kernel"
    Params: ClassVar[type[Params]] = KernelParams
    q_max: ClassVar[float]
    shape: ClassVar[Callable]
    shape_derivative: ClassVar[Callable]
    #: normalisation constants sigma_d by dimension (W = sigma_d / h^d f(q))
    sigma: ClassVar[dict[int, float] | None] = None

    @classmethod
    def normalisation(cls, dim: int) -> float:
        if cls.sigma is None:  # pragma: no cover - contract
            raise NotImplementedError(f"{cls.__name__} defines neither 'sigma' nor normalisation()")
        try:
            return cls.sigma[dim]
        except (KeyError, TypeError):
            raise ValueError(f"{cls.__name__}: dim must be 1, 2 or 3, got {dim!r}") from None

    @classmethod
    def metadata_problems(cls) -> list[str]:
        problems = super().metadata_problems()
        for attr in ("q_max", "shape", "shape_derivative"):
            if getattr(cls, attr, None) is None:
                problems.append(f"kernel must define '{attr}'")
        return problems

    # -- convenience (NumPy, for tests and analysis) -------------------------------------
    @property
    def h(self) -> float:
        p = self.params
        return p.h if p.h is not None else p.support / self.q_max

    @property
    def support(self) -> float:
        return self.q_max * self.h

    def constants(self, dim: int, h: float | None = None) -> tuple[float, float, float]:
        """(1/h, sigma_d/h^d, sigma_d/h^(d+1)): what the fused loop needs to evaluate W and W'."""
        h = self.h if h is None else h
        s = self.normalisation(dim)
        return (1.0 / h, s / h**dim, s / h ** (dim + 1))

    def w(self, r, dim: int, h: float | None = None):
        """W(r, h) on an array of distances."""
        inv_h, cw, _ = self.constants(dim, h)
        return cw * _map(type(self).shape, np.asarray(r, dtype=float) * inv_h)

    def dwdr(self, r, dim: int, h: float | None = None):
        """dW/dr on an array of distances."""
        inv_h, _, cd = self.constants(dim, h)
        return cd * _map(type(self).shape_derivative, np.asarray(r, dtype=float) * inv_h)


def unit_ball_volume(dim: int) -> float:
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1)
