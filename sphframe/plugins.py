"""Plugin manager: built-ins and third-party plugins through the same hooks.

Third-party plugins are found through the ``sphframe`` entry-point group.  Setting the environment
variable ``SPHFRAME_DISABLE_PLUGIN_AUTOLOAD`` (to anything but an empty string or ``0``) turns
that discovery off, as ``PYTEST_DISABLE_PLUGIN_AUTOLOAD`` does for pytest;
``SPHFRAME_BLOCK_PLUGINS=name1,name2`` blocks entry points by name.  A plugin that fails to load
or register is reported with its distribution's name and skipped; the others still load.
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from importlib import metadata

import pluggy

from .interrupt import Interrupted
from . import hookspecs

hookimpl = pluggy.HookimplMarker("sphframe")

AUTOLOAD_ENV = "SPHFRAME_DISABLE_PLUGIN_AUTOLOAD"
BLOCK_ENV = "SPHFRAME_BLOCK_PLUGINS"
ENTRY_POINT_GROUP = "sphframe"

#: modules registering sphframe's own components (through the same hooks as any plugin)
BUILTIN_PLUGINS = ("sphframe.builtin.plugin",)


@dataclass
class PluginInfo:
    name: str
    distribution: str
    version: str
    module: str


@dataclass
class PluginProblem:
    distribution: str
    plugin: str
    message: str

    def __str__(self) -> str:
        return f"plugin '{self.plugin}' from distribution '{self.distribution}': {self.message}"


class PluginWarning(UserWarning):
    pass


@dataclass
class PluginState:
    plugins: dict[str, PluginInfo] = field(default_factory=dict)
    problems: list[PluginProblem] = field(default_factory=list)


def _sphframe_version() -> str:
    from . import __version__

    return __version__


def autoload_enabled() -> bool:
    return os.environ.get(AUTOLOAD_ENV, "") in ("", "0")


def get_plugin_manager(autoload: bool | None = None, extra_plugins=()) -> pluggy.PluginManager:
    """A new plugin manager with the built-ins, the installed plugins and ``extra_plugins``.

    ``extra_plugins`` are ``(name, object)`` pairs registered as if they came from a distribution
    called ``name`` (used by tests and by programs that embed sphframe).
    """
    import importlib

    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(hookspecs)
    state = PluginState()
    pm.sphframe_state = state  # type: ignore[attr-defined]

    for modname in BUILTIN_PLUGINS:
        mod = importlib.import_module(modname)
        pm.register(mod, name=modname)
        state.plugins[modname] = PluginInfo(modname, "sphframe", _sphframe_version(), modname)

    if autoload is None:
        autoload = autoload_enabled()
    blocked = {b.strip() for b in os.environ.get(BLOCK_ENV, "").split(",") if b.strip()}
    if autoload:
        for ep in sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
            d = getattr(ep, "dist", None)
            dist = getattr(d, "name", None) or "?"
            version = getattr(d, "version", None) or "?"
            if ep.name in blocked or pm.is_blocked(ep.name):
                continue
            if pm.get_plugin(ep.name) is not None:
                _problem(state, dist, ep.name, "an entry point of that name is already registered; skipped")
                continue
            try:
                obj = ep.load()
            except (KeyboardInterrupt, Interrupted):  # the user's SIGINT / SIGTERM is not the plugin's fault
                raise
            except BaseException as exc:  # a broken plugin (even one calling sys.exit) must not take the others down
                _problem(state, dist, ep.name, f"failed to import ({type(exc).__name__}: {exc}); skipped")
                continue
            _register(pm, state, ep.name, obj, dist, version, getattr(ep, "value", ep.name))
    for name, obj in extra_plugins:
        _register(pm, state, name, obj, name, "?", getattr(obj, "__name__", repr(obj)))
    return pm


def _register(pm, state, name, obj, dist, version, module) -> None:
    try:
        pm.register(obj, name=name)
    except pluggy.PluginValidationError as exc:
        _problem(state, dist, name, f"has an invalid hook implementation ({exc}); skipped")
        return
    except ValueError as exc:  # the same object or name registered twice
        _problem(state, dist, name, f"could not be registered ({exc}); skipped")
        return
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        pm.unregister(name=name)
        _problem(state, dist, name, f"has an invalid hook implementation ({exc}); skipped")
        return
    state.plugins[name] = PluginInfo(name, dist, version, module)


def _problem(state: PluginState, dist: str, plugin: str, message: str) -> None:
    p = PluginProblem(dist, plugin, message)
    state.problems.append(p)
    warnings.warn(str(p), PluginWarning, stacklevel=3)


def plugin_label(pm, plugin) -> str:
    """``plugin 'name' from distribution 'dist'`` for a registered plugin object."""
    name = pm.get_name(plugin) or getattr(plugin, "__name__", repr(plugin))
    info = getattr(pm, "sphframe_state", PluginState()).plugins.get(name)
    return f"plugin '{name}' from distribution '{info.distribution if info else '?'}'"


def call_validate_hooks(pm, simulation) -> None:
    """Call each plugin's ``sphframe_validate_simulation`` in turn.  A ``ScenarioError`` it raises
    (a refusal) is re-raised naming the plugin; any other exception is a bug of that plugin,
    reported as a ScenarioError naming it and its distribution."""
    from .errors import ScenarioError

    for impl in reversed(pm.hook.sphframe_validate_simulation.get_hookimpls()):
        who = plugin_label(pm, impl.plugin)
        try:
            impl.function(simulation=simulation)
        except ScenarioError as exc:
            raise ScenarioError(f"{who} refused the simulation: {exc.message}", path=exc.path,
                                source=exc.source) from None
        except Exception as exc:  # noqa: BLE001 - attributed, never a raw traceback
            raise ScenarioError(f"{who}: its sphframe_validate_simulation hook raised {type(exc).__name__}: {exc} "
                                f"(a bug in that plugin; block it with {BLOCK_ENV}={pm.get_name(impl.plugin)})"
                                ) from None
