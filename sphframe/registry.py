"""Component registry: kind -> {name: class}, gathered from the plugin hooks.

Each plugin's register hooks are called one by one, so every class is known with the distribution
that provided it.  Problems (a hook that raises, a class of the wrong kind or with missing metadata,
two classes with one name) are reported with the distribution's name; the rest still load.  A name
that two distributions both provide is *ambiguous*: using it is an error naming both.
"""
from __future__ import annotations

import difflib
import keyword
import re
import warnings
from dataclasses import dataclass, field

from .interrupt import Interrupted
from .hookspecs import REGISTER_HOOKS
from .plugins import PluginProblem, PluginWarning, get_plugin_manager


def _contract(kind: str):
    from .components.boundary import Boundary
    from .components.eos import EquationOfState
    from .components.initial_condition import InitialCondition
    from .components.integrator import Integrator
    from .components.kernel import Kernel
    from .components.term import Term
    from .analysis.diagnostics import Diagnostic

    return {
        "kernel": Kernel,
        "equation_of_state": EquationOfState,
        "term": Term,
        "integrator": Integrator,
        "boundary": Boundary,
        "initial_condition": InitialCondition,
        "diagnostic": Diagnostic,
    }[kind]


KINDS = tuple(REGISTER_HOOKS)


@dataclass
class Registry:
    """The installed components by kind and name (:func:`default_registry` for this process).

    ``components[kind][name]`` is the class; :meth:`get` looks one up (an unknown name lists the
    installed ones); :meth:`names` lists the usable names; :meth:`all` yields ``(kind, name,
    class)``.  ``problems`` holds what was wrong with the plugins (also shown as warnings).
    """

    components: dict[str, dict[str, type]] = field(default_factory=lambda: {k: {} for k in KINDS})
    #: kind -> name -> list of distributions that all provide it
    ambiguous: dict[str, dict[str, list[str]]] = field(default_factory=lambda: {k: {} for k in KINDS})
    problems: list[PluginProblem] = field(default_factory=list)
    plugin_manager: object = None

    def names(self, kind: str) -> list[str]:
        """Sorted names usable in a scenario for ``kind`` (``"term"``, ``"kernel"``, ...), the
        ambiguous ones included (using one of those is an error naming both distributions)."""
        return sorted(set(self.components[kind]) | set(self.ambiguous[kind]))

    def get(self, kind: str, name: str) -> type:
        """The class registered as ``name``; raises ``LookupError`` with the valid choices."""
        if name in self.ambiguous[kind]:
            dists = " and ".join(f"'{d}'" for d in self.ambiguous[kind][name])
            raise LookupError(f"{kind.replace('_', ' ')} '{name}' is provided by both {dists}; "
                              f"uninstall one of them or block it with SPHFRAME_BLOCK_PLUGINS")
        try:
            return self.components[kind][name]
        except (KeyError, TypeError):
            names = self.names(kind)
            choices = ", ".join(names) or "(none installed)"
            close = difflib.get_close_matches(str(name), names, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise LookupError(f"unknown {kind.replace('_', ' ')} '{name}'{hint}; installed: {choices}") from None

    def all(self):
        for kind in KINDS:
            for name, cls in sorted(self.components[kind].items()):
                yield kind, name, cls


def build_registry(pm=None) -> Registry:
    pm = pm if pm is not None else get_plugin_manager()
    state = pm.sphframe_state
    reg = Registry(plugin_manager=pm)
    reg.problems.extend(state.problems)
    dist_of = {name: info.distribution for name, info in state.plugins.items()}
    for kind, hookname in REGISTER_HOOKS.items():
        base = _contract(kind)
        hook = getattr(pm.hook, hookname)
        seen: dict[str, str] = {}
        for impl in hook.get_hookimpls():  # registration order: built-ins first, so a clash is the newcomer's
            dist = dist_of.get(impl.plugin_name, impl.plugin_name)
            try:
                classes = impl.function() or []
            except (KeyboardInterrupt, Interrupted):  # the user's SIGINT / SIGTERM is not the plugin's fault
                raise
            except BaseException as exc:  # SystemExit included: a plugin must not end the process
                _problem(reg, dist, impl.plugin_name, f"hook {hookname} raised {type(exc).__name__}: {exc}")
                continue
            if not isinstance(classes, (list, tuple)):
                _problem(reg, dist, impl.plugin_name,
                         f"hook {hookname} must return a list of {base.__name__} classes, got {classes!r}; skipped")
                continue
            for cls in classes:
                if not (isinstance(cls, type) and issubclass(cls, base)):
                    _problem(reg, dist, impl.plugin_name,
                             f"{hookname} returned {cls!r}, which is not a subclass of {base.__name__}; skipped")
                    continue
                try:
                    bad = cls.metadata_problems()
                except Exception as exc:
                    bad = [f"checking its metadata raised {type(exc).__name__}: {exc}"]
                bad += _identifier_problems(cls)
                if bad:
                    _problem(reg, dist, impl.plugin_name,
                             f"{kind} class {cls.__module__}.{cls.__qualname__} skipped: " + "; ".join(bad))
                    continue
                name = cls.name
                if name in reg.ambiguous[kind]:
                    reg.ambiguous[kind][name].append(dist)
                    continue
                if name in seen:
                    first = seen[name]
                    del reg.components[kind][name]
                    reg.ambiguous[kind][name] = [first, dist]
                    _problem(reg, dist, impl.plugin_name,
                             f"{kind} name '{name}' is provided by both '{first}' and '{dist}'; "
                             "neither can be used until one is removed")
                    continue
                for pname in _undescribed(cls):
                    _problem(reg, dist, impl.plugin_name,
                             f"{kind} '{name}': parameter '{pname}' has no description (give "
                             f"Field(..., description=...); `sphframe components` and the JSON Schema show it)")
                cls.distribution = dist
                seen[name] = dist
                reg.components[kind][name] = cls
    return reg


def _identifier_problems(cls) -> list[str]:
    """Field names the generated code would use that are not Python identifiers."""
    out = []
    declared = [("reads", f) for f in _declared(cls, "reads")] + [("writes", f) for f in _declared(cls, "writes")]
    declared += [("new_fields", getattr(fs, "name", fs)) for fs in _declared(cls, "new_fields")]
    for where, f in declared:
        if not (isinstance(f, str) and f.isidentifier() and not keyword.iskeyword(f)):
            fix = re.sub(r"[^0-9a-zA-Z_]", "_", str(f))
            out.append(f"field name {f!r} in '{where}' is not a Python identifier (letters, digits, underscores; "
                       f"generated code names every field), e.g. {fix!r}")
    return out


def _declared(cls, attr) -> tuple:
    v = getattr(cls, attr, ())
    return tuple(v) if isinstance(v, (tuple, list)) else ()  # a property is checked when the loop is generated


def _undescribed(cls) -> list[str]:
    try:
        return [n for n, f in cls.Params.model_fields.items() if not f.description]
    except Exception:  # noqa: BLE001 - a broken Params is reported by metadata_problems
        return []


def _problem(reg: Registry, dist: str, plugin: str, message: str) -> None:
    p = PluginProblem(dist, plugin, message)
    reg.problems.append(p)
    warnings.warn(str(p), PluginWarning, stacklevel=3)


_DEFAULT: Registry | None = None
_DEFAULT_PM = None


def default_plugin_manager():
    """The plugin manager of this process (the default registry's, once built): loading the plugins
    without building the registry, which imports and checks every component."""
    global _DEFAULT_PM
    if _DEFAULT is not None:
        return _DEFAULT.plugin_manager
    if _DEFAULT_PM is None:
        _DEFAULT_PM = get_plugin_manager()
    return _DEFAULT_PM


def default_registry() -> Registry:
    """The registry of the installed components (built once per process)."""
    global _DEFAULT, _DEFAULT_PM
    if _DEFAULT is None:
        _DEFAULT = build_registry(default_plugin_manager())
        _DEFAULT_PM = None  # from now on the registry's own
    return _DEFAULT
