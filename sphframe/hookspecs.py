"""Every hook sphframe calls, in one place.

Hooks are called while a simulation is built or written, never inside the time loop.  A plugin
implements them with the ``sphframe.hookimpl`` marker in a module (or object) registered through
the ``sphframe`` entry-point group.  Each ``sphframe_register_*`` hook returns a list of component
classes; pluggy gathers the lists of all plugins.  See docs/plugins.md for each hook.
"""
from __future__ import annotations

import pluggy

hookspec = pluggy.HookspecMarker("sphframe")


@hookspec
def sphframe_register_kernels() -> list[type]:
    """Return smoothing-kernel classes (subclasses of ``sphframe.Kernel``)."""


@hookspec
def sphframe_register_equations_of_state() -> list[type]:
    """Return equation-of-state classes (subclasses of ``sphframe.EquationOfState``)."""


@hookspec
def sphframe_register_terms() -> list[type]:
    """Return physics-term classes (subclasses of ``sphframe.Term``)."""


@hookspec
def sphframe_register_integrators() -> list[type]:
    """Return time-integrator classes (subclasses of ``sphframe.Integrator``)."""


@hookspec
def sphframe_register_boundaries() -> list[type]:
    """Return boundary classes (subclasses of ``sphframe.Boundary``)."""


@hookspec
def sphframe_register_initial_conditions() -> list[type]:
    """Return initial-condition classes (subclasses of ``sphframe.InitialCondition``)."""


@hookspec
def sphframe_register_diagnostics() -> list[type]:
    """Return diagnostic classes (subclasses of ``sphframe.Diagnostic``): reductions of a run's
    dataset; those giving a time series are columns of ``ds.sph.time_series()`` and of
    ``sphframe analyze``."""


@hookspec
def sphframe_validate_simulation(simulation) -> None:
    """Inspect a built ``Simulation`` before it runs; raise ``sphframe.ScenarioError`` to refuse it.

    Called one plugin at a time (:func:`sphframe.plugins.call_validate_hooks`): a refusal is
    re-raised naming the plugin and its distribution; any other exception becomes a
    ``ScenarioError`` naming them (a bug of that plugin, never a raw traceback)."""


@hookspec
def sphframe_register_commands(app) -> None:
    """Add sub-commands to the ``sphframe`` typer application ``app``.

    Called at CLI start-up from the plugin manager (the registry is not built for it).  A command
    named like a built-in one is refused with a warning naming the plugin; a plugin that raises
    is named and skipped."""


REGISTER_HOOKS = {
    "kernel": "sphframe_register_kernels",
    "equation_of_state": "sphframe_register_equations_of_state",
    "term": "sphframe_register_terms",
    "integrator": "sphframe_register_integrators",
    "boundary": "sphframe_register_boundaries",
    "initial_condition": "sphframe_register_initial_conditions",
    "diagnostic": "sphframe_register_diagnostics",
}
