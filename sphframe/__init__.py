"""sphframe: plugin-composed Smoothed Particle Hydrodynamics.

Public names for scenario users and plugin authors.
"""
__version__ = "0.1.0"

from .interrupt import install_if_cli as _install_if_cli  # noqa: E402

_install_if_cli()  # the sphframe command: SIGINT/SIGTERM during start-up give one line, not a traceback

from .components.base import BuildContext, Compiled, Component, Operation, Params  # noqa: E402
from .components.boundary import Boundary, BoundaryParams  # noqa: E402
from .components.eos import EquationOfState  # noqa: E402
from .components.initial_condition import InitialCondition  # noqa: E402
from .components.integrator import Integrator, IntegratorParams, TimeStep  # noqa: E402
from .components.kernel import Kernel, KernelParams  # noqa: E402
from .components.term import Term  # noqa: E402
from .errors import ScenarioError, SimulationError  # noqa: E402
from .fields import FieldSpec  # noqa: E402
from .plugins import hookimpl  # noqa: E402
from .analysis.diagnostics import Diagnostic  # noqa: E402


def load(path, overrides=(), **kw):
    """Build the simulation described by a scenario file (see :func:`sphframe.scenario.build.build_from_file`)."""
    from .scenario.build import build_from_file

    return build_from_file(path, overrides, **kw)


__all__ = [
    "__version__", "BuildContext", "Compiled", "Component", "Operation", "Params", "Boundary", "BoundaryParams",
    "EquationOfState", "InitialCondition", "Integrator", "IntegratorParams", "TimeStep", "Kernel", "KernelParams",
    "Term", "ScenarioError", "SimulationError", "FieldSpec", "hookimpl", "Diagnostic", "load",
]
