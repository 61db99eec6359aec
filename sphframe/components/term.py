"""Contract for physics terms.

A term is an :class:`~sphframe.components.base.Operation`: a pair contribution (with optional
per-particle ``init``/``post`` parts around the neighbour loop) or a per-particle contribution to
the rates, or a derived field.  ``category`` groups terms in listings: ``density``, ``pressure``,
``viscosity``, ``stress_correction``, ``body_force``, ``conduction``, ``energy``, ``thermostat``,
``other``.
"""
from __future__ import annotations

from typing import ClassVar

from .base import Operation

CATEGORIES = (
    "density",
    "pressure",
    "viscosity",
    "stress",
    "stress_correction",
    "body_force",
    "conduction",
    "energy",
    "thermostat",
    "other",
)


class Term(Operation):
    """Base of physics terms: an :class:`~sphframe.components.base.Operation` (declared ``reads``,
    ``writes``, ``new_fields`` and compiled parts) with a listing ``category``."""

    kind: ClassVar[str] = "term"
    category: ClassVar[str] = "other"

    @classmethod
    def metadata_problems(cls) -> list[str]:
        problems = super().metadata_problems()
        if cls.category not in CATEGORIES:
            problems.append(f"'category' must be one of {', '.join(CATEGORIES)}, got {cls.category!r}")
        return problems
