"""``sphframe validate``: everything a build checks, without compiling."""
from __future__ import annotations

from .build import Plan, build_from_file


def validate_file(path: str, overrides=(), registry=None) -> Plan:
    """Stages 1-3 of the build (resolve, field table, schedule) of a scenario file: the :class:`Plan`."""
    return build_from_file(path, overrides, registry=registry, compile=False)


def check_scenario(path: str, overrides=()) -> str:
    return validate_file(path, overrides).report()
