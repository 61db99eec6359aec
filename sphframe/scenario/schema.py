"""The scenario file format (schema version 1), as pydantic models.

Component blocks (``kernel``, ``equation_of_state``, each of ``terms``, ``boundaries``,
``particles[].initial_condition``, ``integrator``) are mappings with a ``name`` and that
component's parameters; they are validated against the component's own ``Params`` model when the
scenario is built, so the top-level model keeps them as mappings.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

SCHEMA_VERSION = 1


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


def _component(v, what):
    if not isinstance(v, dict):
        raise ValueError(f"{what} must be a mapping with a 'name' key, e.g. {{name: ...}}")
    if "name" not in v:
        raise ValueError(f"{what} needs a 'name'")
    if not isinstance(v["name"], str):
        raise ValueError(f"{what} 'name' must be a string")
    return v


ComponentSpec = dict[str, Any]
#: one entry of a list of components, checked on its own so that errors carry its index (terms[2])
ComponentEntry = Annotated[dict[str, Any], BeforeValidator(lambda v: _component(v, "this entry"))]


class Units(_Strict):
    length: str = Field("1", description="unit of length ('1' for reduced units)")
    mass: str = Field("1", description="unit of mass")
    time: str = Field("1", description="unit of time")
    temperature: str = Field("1", description="unit of temperature")


class Domain(_Strict):
    dim: Literal[1, 2, 3] = Field(description="number of spatial dimensions")
    bounds: list[list[float]] | None = Field(
        None, description="[[lo, hi], ...] per axis; required on periodic axes, used by 'free' boundaries with leave: error")

    @model_validator(mode="after")
    def _check(self):
        if self.bounds is not None:
            if len(self.bounds) != self.dim:
                raise ValueError(f"bounds needs {self.dim} [lo, hi] pairs, got {len(self.bounds)}")
            for k, b in enumerate(self.bounds):
                if len(b) != 2 or not b[1] > b[0]:
                    raise ValueError(f"bounds[{k}] must be [lo, hi] with hi > lo, got {b}")
        return self


class Group(_Strict):
    group: str = Field("fluid", description="name of the particle group")
    initial_condition: ComponentSpec = Field(description="initial condition component: {name: ..., ...}")

    @field_validator("initial_condition", mode="before")
    @classmethod
    def _ic(cls, v):
        return _component(v, "initial_condition")


class Run(_Strict):
    end_time: float = Field(gt=0, description="simulated time to stop at")
    max_steps: int | None = Field(None, ge=0, description="stop after this many steps (overrides end_time if reached first)")
    threads: int | None = Field(None, ge=1, description="numba threads (default: all cores)")
    guard_every: int = Field(1, ge=1, description="check for non-finite values every this many steps (blow-up guard)")
    speed_limit: float | None = Field(
        None, ge=0, description="blow-up guard: stop if a particle moves faster than this (default: 100 x the larger of "
        "the initial maximum sound speed and speed; 0 turns the check off)", json_schema_extra={"units": "length time-1"})
    min_temperature: float | None = Field(
        0.0, description="blow-up guard: where an energy equation runs, stop when a temperature falls to or below this "
        "(default 0: T must stay positive; null turns the check off)", json_schema_extra={"units": "temperature"})
    max_energy_drift: float | None = Field(
        None, gt=0, description="blow-up guard: stop if the total energy sum m (v^2/2 + U) drifts by more than this "
        "fraction of its initial value (off by default; only meaningful where that energy is conserved)")
    neighbour_skin: float = Field(
        0.15, ge=0, le=1, description="Verlet skin as a fraction of the cut-off: neighbour lists are built with "
        "cutoff*(1+skin) and reused until a particle has moved half the skin (0: rebuild every evaluation)")


class Output(_Strict):
    path: str | None = Field(None, description="netCDF file to write (default: <name>.nc); CLI -o overrides")
    every: float | None = Field(None, gt=0, description="write a frame every this much simulated time")
    every_steps: int | None = Field(None, ge=1, description="write a frame every this many steps")
    fields: list[str] | None = Field(None, description="fields to write (default: every allocated non-rate field)")

    @model_validator(mode="after")
    def _check(self):
        if self.every is not None and self.every_steps is not None:
            raise ValueError("give at most one of 'every' and 'every_steps'")
        return self


class Scenario(_Strict):
    sphframe: Literal[1] = Field(description="scenario schema version (1)")
    name: str = Field(description="name of the scene")
    description: str = Field("", description="free text")
    units: Units = Field(default_factory=Units)
    domain: Domain
    particles: list[Group] = Field(min_length=1)
    kernel: ComponentSpec
    equation_of_state: ComponentSpec | None = None
    terms: list[ComponentEntry] = Field(default_factory=list)
    boundaries: list[ComponentEntry] = Field(default_factory=list)
    integrator: ComponentSpec
    run: Run
    output: Output = Field(default_factory=Output)

    @field_validator("kernel", "equation_of_state", "integrator", mode="before")
    @classmethod
    def _single(cls, v, info):
        return v if v is None else _component(v, info.field_name)

    @field_validator("terms", "boundaries", mode="before")
    @classmethod
    def _many(cls, v, info):
        if v is None:
            return []
        if not isinstance(v, list):
            raise ValueError(f"{info.field_name} must be a list of mappings, e.g. [{{name: ...}}, ...]")
        return v
