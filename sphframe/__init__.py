"""sphframe: plugin-composed Smoothed Particle Hydrodynamics.

Public names for scenario users and plugin authors.  They are imported on first use (PEP 562), so
``import sphframe`` (and ``sphframe --help`` / ``--version``) stays light: it imports neither numba
nor xarray, dask or matplotlib until a name that needs them is used.

>>> import sphframe
>>> sim = sphframe.load("scenarios/taylor_green_2d.yaml")     # build (and compile) a simulation
>>> ds = sphframe.open_run("tg.nc")                            # a run's dataset, with ds.sph
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

from .interrupt import install_if_cli as _install_if_cli  # noqa: E402

_install_if_cli()  # the sphframe command: SIGINT/SIGTERM during start-up give one line, not a traceback

#: public name -> module that defines it
_PUBLIC = {
    "BuildContext": ".components.base", "Compiled": ".components.base", "Component": ".components.base",
    "Operation": ".components.base", "Params": ".components.base",
    "Boundary": ".components.boundary", "BoundaryParams": ".components.boundary",
    "EquationOfState": ".components.eos",
    "InitialCondition": ".components.initial_condition",
    "Integrator": ".components.integrator", "IntegratorParams": ".components.integrator",
    "TimeStep": ".components.integrator",
    "Kernel": ".components.kernel", "KernelParams": ".components.kernel",
    "Term": ".components.term",
    "ScenarioError": ".errors", "SimulationError": ".errors",
    "FieldSpec": ".fields",
    "hookimpl": ".plugins",
    "Diagnostic": ".analysis.diagnostics",
}


def __getattr__(name):
    mod = _PUBLIC.get(name)
    if mod is None:
        raise AttributeError(f"module 'sphframe' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))


def load(path, overrides=(), **kw):
    """Build the simulation described by a scenario file (see :func:`sphframe.scenario.build.build_from_file`)."""
    from .scenario.build import build_from_file

    return build_from_file(path, overrides, **kw)


def open_run(path, **kw):
    """Open a run file written by ``sphframe run`` as an ``xarray.Dataset`` of its complete frames
    (:func:`sphframe.output.reader.open_run`: a record cut by a kill or still being written is left
    out; a missing or foreign file is a :class:`ScenarioError`), with the ``ds.sph``
    accessor registered (``ds.sph.time_series()``, ``ds.sph.radial_profile()``, ...).  Keyword
    arguments go to ``xarray.open_dataset``."""
    from .analysis import accessor  # noqa: F401  (registers ds.sph)
    from .output.reader import open_run as _open

    return _open(path, **kw)


__all__ = ["__version__", *_PUBLIC, "load", "open_run"]
