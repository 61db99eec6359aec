"""Contract for time integrators, and the time-step control they share.

An integrator advances the simulation's evolved fields by one step of size ``dt``, calling
``sim.evaluate()`` for the rates as often as its scheme needs.  The evolved pairs are
``(x, v)`` (positions move with the velocity), ``(v, dvdt)``, and ``(rho, drhodt)`` / ``(U, dUdt)``
whenever the scene has a term that writes those rates.  Integrators never know which physics is
in the scene.
"""
from __future__ import annotations

from typing import ClassVar, Union

from pydantic import Field, field_validator

from .base import Component, Params


class TimeStep(Params):
    """Fixed step (``fixed``) or adaptive step from the stability criteria (the default)."""

    fixed: float | None = Field(None, gt=0, description="fixed time step; leave out for an adaptive step",
                                json_schema_extra={"units": "time"})
    cfl: float = Field(0.25, gt=0, le=2, description="Courant number: dt <= cfl * h / max(c + |v|)")
    force: float = Field(0.25, gt=0, le=2, description="force criterion: dt <= force * sqrt(h / max|a|)")
    viscous: float = Field(0.125, gt=0, le=2, description="diffusion criterion: dt <= viscous * h^2 / max(diffusivity)")
    max: float | None = Field(None, gt=0, description="upper bound on the adaptive step", json_schema_extra={"units": "time"})
    min: float = Field(1e-12, ge=0, description="a step below this is a collapse: the run stops (blow-up guard)",
                       json_schema_extra={"units": "time"})


class IntegratorParams(Params):
    dt: TimeStep = Field(default_factory=TimeStep, description="time step: a number (fixed) or a mapping (adaptive)")

    @field_validator("dt", mode="before", json_schema_input_type=Union[float, TimeStep])
    @classmethod
    def _number_is_fixed(cls, v):
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return {"fixed": v}
        return v


class Integrator(Component):
    """Base of time integrators: ``step(sim, dt)`` advances every evolved pair of ``sim.evolved``
    and the positions, calling ``sim.after_drift()`` and ``sim.evaluate()`` as the scheme needs;
    declares its ``order`` and ``evaluations_per_step`` (``sphframe.testing.check_integrator``).
    The time step comes from ``params.dt`` (:class:`TimeStep`), given as a mapping or, for a fixed
    step, a number (``dt: 0.01``; the JSON Schema says so too)."""

    kind: ClassVar[str] = "integrator"
    Params: ClassVar[type[Params]] = IntegratorParams
    #: rate evaluations per step (for cost accounting)
    evaluations_per_step: ClassVar[int] = 1
    #: formal order of accuracy
    order: ClassVar[int] = 1
    #: True if the particles' rows may be permuted between steps (``run.reorder``): the scheme keeps
    #: no per-particle state across steps outside ``sim.fields`` (default False)
    reorderable: ClassVar[bool] = False

    def start(self, sim) -> None:
        """Called once before the first step (after the initial evaluation)."""

    def step(self, sim, dt: float) -> None:  # pragma: no cover - contract
        raise NotImplementedError
