"""Errors a user can cause, and how they are shown.

A :class:`ScenarioError` is a mistake in a scenario: it names the place (a YAML path such as
``terms[2].alpha``), the offending value and what is allowed.  The CLI prints it as one paragraph
and exits with code 2, without a traceback.  A :class:`SimulationError` is a run that went wrong
(non-finite values, a collapsing time step): it names the step, the time, the particle and the
quantity.
"""
from __future__ import annotations


class SphframeError(Exception):
    exit_code = 1


def printable(text: str) -> str:
    """Control characters (which could break the one-paragraph message) shown as escapes."""
    return "".join(ch if ch.isprintable() or ch == " " else repr(ch)[1:-1] for ch in text)


class ScenarioError(SphframeError):
    """A mistake in a scenario: the message, the YAML ``path`` and the ``source`` file; exit code 2."""

    exit_code = 2

    def __init__(self, message: str, path: str | None = None, source: str | None = None):
        self.message = message
        self.path = path
        self.source = source
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.source:
            where += f"{self.source}: "
        if self.path:
            where += f"{self.path}: "
        return printable(where + self.message)


class ScenarioWarning(UserWarning):
    """A scenario that runs but probably does not measure what its author meant: the message names the
    thing, its YAML path and what to give instead.  The CLI shows it as one ``warning: ...`` line."""


class SimulationError(SphframeError):
    """A run that went wrong, with the ``step``, ``time``, ``particle`` and ``quantity``; exit code 3."""

    exit_code = 3

    def __init__(self, message, step=None, time=None, particle=None, quantity=None):
        self.step, self.time, self.particle, self.quantity = step, time, particle, quantity
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = []
        if self.step is not None:
            where.append(f"step {self.step}")
        if self.time is not None:
            where.append(f"t = {self.time:.6g}")
        return (", ".join(where) + ": " if where else "") + self.message


def format_path(loc) -> str:
    """('terms', 2, 'alpha') -> 'terms[2].alpha'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out
