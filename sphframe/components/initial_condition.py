"""Contract for initial conditions.

An initial condition generates the particles of one group: a mapping from field name to array
(at least ``x``; ``v`` defaults to zero and ``m`` must be given).  It declares the fields it
provides in ``writes``.  An initial condition with an exact solution may name the study metric
that measures a run from it (:attr:`InitialCondition.metric`, a key of ``sphframe.study.METRICS``):
``sphframe study`` picks that metric when none is given.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np

from .base import Component


class InitialCondition(Component):
    """Base of initial conditions: ``generate(context)`` returns one particle group as a dict of
    arrays (at least ``x``, ``v``, ``m``; any state field it gives, e.g. ``rho``, ``T``)."""

    kind: ClassVar[str] = "initial_condition"
    writes: ClassVar[tuple[str, ...]] = ("x", "v", "m")
    #: the study metric (``sphframe.study.METRICS``) measuring a run from this condition, or None
    metric: ClassVar[str | None] = None

    def generate(self, context) -> dict[str, np.ndarray]:  # pragma: no cover - contract
        raise NotImplementedError

    def spacing(self) -> float | None:
        """The initial inter-particle spacing, where the condition defines one."""
        return None

    def exact_solution(self) -> dict | None:
        """The parameters of the exact solution a run from this condition follows, for the metric it
        names (:attr:`metric`), or None (the default).  Each metric documents the keys it reads:
        ``taylor_green``: ``U``, ``length``, ``density``; ``heat_sine``: ``axis``, ``wavenumber``,
        ``amplitude``, ``origin``, ``density``.  The analysis takes them from any condition that
        declares the metric, whatever its name."""
        return None

    def assumed_gravity(self) -> float | None:
        """The magnitude g of the gravity (along -y in 2D, -z in 3D) this condition's state is in
        equilibrium with (a hydrostatic start), or None (the default).  The build refuses a scene whose
        body forces (``Term.body_acceleration``) do not add up to it: the start would not be at rest."""
        return None

    def uniform_state(self) -> dict:
        """The uniform values this condition gives all its particles (e.g. ``{"temperature": T,
        "density": rho}``), for analyses that need a group's initial state (heat slabs); default
        ``{}``."""
        return {}
