"""The contract every component kind builds on.

A component is one class.  Its metadata are class variables, never inferred:

``kind``       set by the contract base class of its kind (``kernel``, ``equation_of_state``, ...);
``name``       the scenario key, snake_case;
``Params``     a pydantic model of its parameters (typed, defaults, units and descriptions in
               ``Field(..., description=..., json_schema_extra={"units": ...})``; unknown keys rejected);
``reference``  the publication its formula comes from.

The docstring of every component holds its formula.

Components that take part in the particle loops are *operations*: they declare the fields they
``reads`` and ``writes`` (names of :class:`sphframe.fields.FieldSpec`), any ``new_fields`` they
introduce, and return the compiled functions that do the work from :meth:`Operation.compiled`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable, ClassVar

from pydantic import BaseModel, ConfigDict

from ..fields import FieldSpec


class Params(BaseModel):
    """Base of every parameter model: strict about unknown keys, immutable once built."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


_SNAKE = re.compile(r"^[a-z][a-z0-9_]*$")


class Component:
    """Base of every component: class metadata (``kind``, ``name``, ``Params``, ``reference``, the
    docstring with the formula), checked by :meth:`metadata_problems` when the registry loads the
    class; an instance holds its validated ``params`` and the scene's ``context``."""

    kind: ClassVar[str] = "component"
    name: ClassVar[str]
    Params: ClassVar[type[Params]] = Params
    reference: ClassVar[str] = ""
    #: set by the registry: the distribution that provided the class
    distribution: ClassVar[str] = "?"

    def __init__(self, params: Params | None = None, context: "BuildContext | None" = None):
        self.params = params if params is not None else self.Params()
        self.context = context

    # -- metadata checks ---------------------------------------------------------------
    @classmethod
    def metadata_problems(cls) -> list[str]:
        """What is missing or malformed in this class's declared metadata (empty when fine)."""
        problems = []
        name = cls.__dict__.get("name", getattr(cls, "name", None))
        if not isinstance(name, str) or not _SNAKE.match(name or ""):
            problems.append(f"'name' must be a snake_case string, got {name!r}")
        if not (isinstance(cls.Params, type) and issubclass(cls.Params, BaseModel)):
            problems.append("'Params' must be a pydantic model (subclass sphframe.Params)")
        elif cls.Params.model_config.get("extra") != "forbid":
            problems.append("'Params' must reject unknown keys (model_config extra='forbid')")
        if not (cls.__doc__ or "").strip():
            problems.append("a docstring with the formula is required")
        if not cls.reference:
            problems.append("'reference' (the source of the formula) is required")
        return problems

    @classmethod
    def summary(cls) -> str:
        doc = (cls.__doc__ or "").strip().splitlines()
        return doc[0] if doc else ""

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "name": self.name, **self.params.model_dump(mode="json")}


@dataclass
class Compiled:
    """The compiled parts of one operation.

    All functions are module-level ``numba.njit`` dispatchers (so that the fused loop that calls
    them can be cached on disk).  Their arguments are, in this order:

    * pair:      ``(i, j, dx, r, w, dwr, *arrays, c)``
    * init/post: ``(i, *arrays, c)``   (per particle, before / after the neighbour loop of i)
    * particle:  ``(i, *arrays, c)``   (a per-particle operation with no neighbour loop)

    ``dx = x_i - x_j`` (minimum image), ``r = |dx|``, ``w = W(r, h)`` and ``dwr = W'(r, h)/r`` (so
    that ``grad_i W_ij = dwr * dx``), evaluated with the smoothing length ``h`` (default: the
    scenario kernel's).  ``arrays`` are the arrays of the operation's ``reads`` followed by those
    of its ``writes``, in declared order.  ``c`` is the tuple ``constants``.  Gather form: a
    function may write only entry ``i`` of an array.

    ``dx`` is a 1-D float array of length ``dim`` by default.  With ``dx_tuple=True`` the pair
    function receives it as a tuple of ``dim`` floats instead (index it, take ``len(dx)``; no
    ``dx.shape``); the fused loop then passes the separation in registers, which makes the pair
    loop markedly faster (an array handed to a compiled call costs a reference-counted object per
    call).  Code written with ``len(dx)`` and ``dx[d]`` works with both, so opting in is a flag.

    ``pair_symmetric`` (optional, opt-in; ``None`` for third-party parts unless they provide it):
    the same pair formula split for a **symmetric evaluation**, ``(i, j, dx, r, w, dwr, *arrays, c)``
    with ``dx`` a tuple, called **once per unordered pair** (i < j) and adding the pair's
    contribution to *both* particles: to i what ``pair(i, j, dx, ...)`` adds, and to j what
    ``pair(j, i, -dx, ...)`` adds (the antisymmetric or symmetric counterpart).  Write each
    side's expression as the gather form computes it (negations are exact in floating point): the
    two forms then give bit-identical results on one thread (each particle's sum takes its neighbours in ascending
    order in both).  A loop is evaluated in the symmetric
    form when *every* pair part in it has one (on several threads race-free, each thread adding into
    its own copy of the fields, so the contributions must be additive); otherwise the gather form
    ``pair`` runs.  See docs/performance.md, "Symmetric pair evaluation" and "Threaded symmetric pair
    loops".
    """

    pair: Callable | None = None
    init: Callable | None = None
    post: Callable | None = None
    particle: Callable | None = None
    constants: tuple = ()
    h: float | None = None
    dx_tuple: bool = False
    pair_symmetric: Callable | None = None

    def functions(self) -> dict[str, Callable]:
        return {k: f for k in ("init", "pair", "post", "particle", "pair_symmetric")
                if (f := getattr(self, k)) is not None}


class Operation(Component):
    """A component that reads and writes particle fields inside the compiled loops."""

    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    new_fields: ClassVar[tuple[FieldSpec, ...]] = ()

    def compiled(self) -> Compiled:  # pragma: no cover - contract
        raise NotImplementedError

    def parts(self) -> list["Operation"]:
        """The operations this component consists of (default: itself).

        A component whose computation needs a complete intermediate field (for example a heat
        conduction that needs every neighbour's heat flux) returns several operations; the builder
        schedules each.  Identical parts of different components (same class and parameters) are
        merged, so two components needing the same velocity gradient compute it once.
        """
        return [self]

    def after_step(self, sim) -> None:
        """Host-side (NumPy) action after each completed step, for operations that need global
        information (e.g. a thermostat rescaling to a mean temperature).  Operations whose
        ``compiled()`` has no functions are called only here."""

    @property
    def arrays(self) -> tuple[str, ...]:
        """Field names in the order the compiled functions receive them."""
        return tuple(self.reads) + tuple(self.writes)

    def max_time_step(self, fields: dict, context: "BuildContext") -> float | None:
        """Largest stable time step this operation allows for the current fields, or None."""
        return None

    def max_diffusivity(self, fields: dict) -> float | None:
        """Largest diffusivity (m^2/s: kinematic viscosity, thermal diffusivity) this operation
        applies, for the diffusion time-step criterion ``dt <= C h^2 / D``; None if not diffusive."""
        return None

    def cutoff(self) -> float:
        """Neighbour cut-off radius this operation needs (pair operations)."""
        c = self.compiled()
        h = c.h if c.h is not None else self.context.h
        return self.context.kernel.q_max * h


@dataclass
class BuildContext:
    """What a component may know about the scene it is built into."""

    dim: int
    kernel: Any = None  # the scenario's Kernel instance
    units: dict | None = None
    bounds: Any = None
    periodic: tuple = ()
    #: initial particle spacing (from the initial conditions), when known
    dp: float | None = None
    #: the scene's equation of state instance (None if it has none)
    eos: Any = None
    #: the largest neighbour cut-off of the scene's terms and equation of state (long-range parts
    #: included), known when solid boundaries make their particles; None before
    cutoff: float | None = None
    #: the initial conditions' particle group names, in scenario order, known when boundaries generate
    group_names: tuple = ()

    @property
    def h(self) -> float:
        return self.kernel.h
