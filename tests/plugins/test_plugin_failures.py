"""Broken plugins are reported with their names and skipped; everything else keeps working.

Plugins here are small objects with ``@sphframe.hookimpl`` functions, registered through
``get_plugin_manager(extra_plugins=[(name, obj)])``, or fake entry points returned by a
monkeypatched ``importlib.metadata.entry_points``.  Nothing here compiles a loop.
"""
from __future__ import annotations

import copy
import sys
import types
import warnings

import pytest
import yaml
from pydantic import BaseModel, ConfigDict
from typer.testing import CliRunner

import sphframe
import sphframe.registry as registry_module
from sphframe import Params, Term, hookimpl
from sphframe.builtin.terms.summation_density import SummationDensity
from sphframe.errors import ScenarioError
from sphframe.hookspecs import REGISTER_HOOKS
from sphframe.plugins import (AUTOLOAD_ENV, BLOCK_ENV, ENTRY_POINT_GROUP, PluginWarning, autoload_enabled,
                              get_plugin_manager)
from sphframe.registry import KINDS, build_registry
from sphframe.scenario.build import build_simulation
from sphframe.scenario.load import load_scenario

BUILTIN = "sphframe.builtin.plugin"


# -- helpers ---------------------------------------------------------------------------------------------
class ExtraTerm(Term):
    """A test term that does nothing: dv/dt += 0."""

    name = "extra_term"
    category = "other"
    reference = "sphframe test suite"


def plugin(**hooks):
    """A plugin object whose attributes are hook implementations."""
    return types.SimpleNamespace(**{k: hookimpl(f) for k, f in hooks.items()})


def good_plugin():
    return plugin(sphframe_register_terms=lambda: [ExtraTerm])


def problems_text(reg) -> str:
    return "\n".join(str(p) for p in reg.problems)


class FakeDist:
    def __init__(self, name, version="1.2.3"):
        self.name, self.version = name, version


class FakeEntryPoint:
    """What ``importlib.metadata.entry_points(group='sphframe')`` yields, with a load counter."""

    def __init__(self, name, target, dist):
        self.name, self.value, self.group = name, f"{name}_plugin", ENTRY_POINT_GROUP
        self.dist = FakeDist(dist)
        self.target = target
        self.loads = 0

    def load(self):
        self.loads += 1
        if isinstance(self.target, BaseException):
            raise self.target
        return self.target


@pytest.fixture
def fake_entry_points(monkeypatch):
    """Install fake entry points; returns (list of entry points, calls of entry_points())."""
    eps: list = []
    calls: list = []

    def entry_points(*args, **kw):
        calls.append(kw)
        assert kw.get("group") == ENTRY_POINT_GROUP
        return list(eps)
    monkeypatch.setattr(sphframe.plugins.metadata, "entry_points", entry_points)
    monkeypatch.delenv(AUTOLOAD_ENV, raising=False)
    monkeypatch.delenv(BLOCK_ENV, raising=False)
    return eps, calls


def broken_and_good(eps):
    broken = FakeEntryPoint("broken", ImportError("No module named 'numpyy'"), "broken-dist")
    good = FakeEntryPoint("good", good_plugin(), "good-dist")
    eps.extend([broken, good])
    return broken, good


SCENARIO = {
    "sphframe": 1,
    "name": "plug",
    "domain": {"dim": 2, "bounds": [[0.0, 1.0], [0.0, 1.0]]},
    "boundaries": [{"name": "periodic", "axes": ["x", "y"]}],
    "particles": [{"initial_condition": {"name": "taylor_green_vortex", "n_per_side": 10}}],
    "kernel": {"name": "cubic_spline", "h": 0.1},
    "equation_of_state": {"name": "tait", "rho0": 1.0, "c0": 10.0},
    "terms": [{"name": "summation_density"}, {"name": "pressure_gradient"}],
    "integrator": {"name": "leapfrog"},
    "run": {"end_time": 0.1},
}


def write_scenario(tmp_path, change=None):
    data = copy.deepcopy(SCENARIO)
    if change:
        change(data)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


# -- (a) built-ins go through the hooks --------------------------------------------------------------------
def test_builtins_are_registered_through_the_hooks():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PluginWarning)
        pm = get_plugin_manager(autoload=False)
        reg = build_registry(pm)
    assert reg.problems == []
    assert set(reg.components) == set(KINDS) == set(REGISTER_HOOKS)
    for kind, hookname in REGISTER_HOOKS.items():
        assert reg.components[kind], kind
        impls = getattr(pm.hook, hookname).get_hookimpls()
        assert [i.plugin_name for i in impls] == [BUILTIN]
        for name, cls in reg.components[kind].items():
            assert cls.distribution == "sphframe", (kind, name)
            assert cls.kind == kind
            assert cls.metadata_problems() == []
    assert pm.sphframe_state.plugins[BUILTIN].distribution == "sphframe"
    assert pm.sphframe_state.plugins[BUILTIN].version == sphframe.__version__
    assert set(reg.names("kernel")) >= {"cubic_spline", "gaussian", "lucy", "quintic_spline", "wendland_c2",
                                        "wendland_c4"}


def test_a_good_extra_plugin_is_registered():
    reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[("extra-dist", good_plugin())]))
    assert reg.problems == []
    assert reg.get("term", "extra_term") is ExtraTerm
    assert ExtraTerm.distribution == "extra-dist"


# -- (b) two distributions, one name ---------------------------------------------------------------------------
class DuplicateSummation(SummationDensity):
    """Another summation density with the same name."""

    reference = "a third-party copy"


def dup_registry():
    dup = plugin(sphframe_register_terms=lambda: [DuplicateSummation, ExtraTerm])
    with pytest.warns(PluginWarning, match="summation_density"):
        return build_registry(get_plugin_manager(autoload=False, extra_plugins=[("dup-dist", dup)]))


def test_duplicate_name_is_reported_naming_both_distributions():
    reg = dup_registry()
    text = problems_text(reg)
    assert "summation_density" in text
    assert "'sphframe'" in text and "'dup-dist'" in text
    assert [p.distribution for p in reg.problems] == ["dup-dist"]  # the newcomer is blamed, not sphframe
    assert "plugin 'dup-dist' from distribution 'dup-dist'" in text
    with pytest.raises(LookupError) as info:
        reg.get("term", "summation_density")
    msg = str(info.value)
    assert "'sphframe'" in msg and "'dup-dist'" in msg and "SPHFRAME_BLOCK_PLUGINS" in msg
    # the name is still listed (as ambiguous) and everything else is usable
    assert "summation_density" in reg.names("term")
    assert reg.get("term", "pressure_gradient").distribution == "sphframe"
    assert reg.get("term", "extra_term") is ExtraTerm
    assert reg.get("kernel", "cubic_spline").distribution == "sphframe"


def test_duplicate_name_in_a_scenario_is_a_scenario_error(tmp_path):
    reg = dup_registry()
    model, resolved = load_scenario(str(write_scenario(tmp_path)))
    with pytest.raises(ScenarioError) as info:
        build_simulation(model, resolved, registry=reg, source="s.yaml", compile=False)
    assert info.value.path == "terms[0].name"
    assert "'sphframe'" in str(info.value) and "'dup-dist'" in str(info.value)
    # a scenario that does not use the ambiguous name still builds with that registry
    model, resolved = load_scenario(str(write_scenario(tmp_path, lambda d: d["terms"].__setitem__(
        0, {"name": "continuity_density"}))))
    plan = build_simulation(model, resolved, registry=reg, compile=False)
    assert plan.n_particles == 100


def test_duplicate_name_through_the_cli(tmp_path, monkeypatch):
    from sphframe.cli.app import app

    reg = dup_registry()
    monkeypatch.setattr(registry_module, "_DEFAULT", reg)
    res = CliRunner().invoke(app, ["validate", str(write_scenario(tmp_path))], catch_exceptions=False)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert "terms[0].name" in res.output and "'dup-dist'" in res.output and "'sphframe'" in res.output
    res = CliRunner().invoke(app, ["plugins"], catch_exceptions=False)
    assert res.exit_code == 0
    assert "problem: plugin 'dup-dist' from distribution 'dup-dist'" in res.output


# -- (c) a hook implementation with a wrong signature ----------------------------------------------------------
class WrongSignature:
    @hookimpl
    def sphframe_register_kernels(self, dimension):
        return []


def test_wrong_signature_is_reported_and_others_keep_working():
    with pytest.warns(PluginWarning, match="wrong-sig"):
        pm = get_plugin_manager(autoload=False, extra_plugins=[("wrong-sig", WrongSignature()),
                                                              ("extra-dist", good_plugin())])
    text = "\n".join(str(p) for p in pm.sphframe_state.problems)
    assert "plugin 'wrong-sig' from distribution 'wrong-sig'" in text
    assert "invalid hook implementation" in text and "dimension" in text
    assert pm.get_plugin("wrong-sig") is None
    assert "wrong-sig" not in pm.sphframe_state.plugins
    reg = build_registry(pm)
    assert reg.get("term", "extra_term") is ExtraTerm
    assert reg.names("kernel")
    assert "wrong-sig" in problems_text(reg)


# -- (d) component classes with missing or malformed metadata --------------------------------------------------
class NoDoc(Term):
    name = "no_doc"
    reference = "somewhere"


class NoReference(Term):
    """Has a docstring but no reference."""

    name = "no_reference"


class BadName(Term):
    """Name is not snake_case."""

    name = "Bad-Name"
    reference = "somewhere"


class LooseParamsModel(BaseModel):
    model_config = ConfigDict(extra="allow")


class LooseParams(Term):
    """Params accept unknown keys."""

    name = "loose_params"
    reference = "somewhere"
    Params = LooseParamsModel


class BadCategory(Term):
    """Category is not one of the known ones."""

    name = "bad_category"
    reference = "somewhere"
    category = "magic"


class NotAParamsModel(Term):
    """Params is not a pydantic model."""

    name = "not_a_params_model"
    reference = "somewhere"
    Params = dict


def test_classes_with_bad_metadata_are_skipped_and_reported():
    bad = [NoDoc, NoReference, BadName, LooseParams, BadCategory, NotAParamsModel]
    plug = plugin(sphframe_register_terms=lambda: bad + [ExtraTerm])
    with pytest.warns(PluginWarning):
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[("meta-dist", plug)]))
    text = problems_text(reg)
    expected = {
        "NoDoc": "docstring",
        "NoReference": "'reference'",
        "BadName": "snake_case",
        "LooseParams": "extra='forbid'",
        "BadCategory": "'category'",
        "NotAParamsModel": "pydantic model",
    }
    for cls_name, why in expected.items():
        line = next((ln for ln in text.splitlines() if f".{cls_name} skipped" in ln), None)
        assert line is not None, (cls_name, text)
        assert why in line, (cls_name, line)
        assert "distribution 'meta-dist'" in line
    for cls in bad:
        assert cls.name not in reg.components["term"]
    assert reg.get("term", "extra_term") is ExtraTerm
    assert all(p.distribution == "meta-dist" for p in reg.problems)


def test_wrong_kind_and_non_list_returns_are_reported():
    plug = plugin(sphframe_register_kernels=lambda: [ExtraTerm, "cubic_spline"],
                  sphframe_register_terms=lambda: ExtraTerm,  # a class, not a list of classes
                  sphframe_register_boundaries=lambda: None)  # nothing: fine
    with pytest.warns(PluginWarning):
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[("kind-dist", plug)]))
    text = problems_text(reg)
    assert "not a subclass of Kernel" in text
    assert "'cubic_spline'" in text
    assert "must return a list of Term classes" in text
    assert "extra_term" not in reg.components["term"]
    assert "extra_term" not in reg.components["kernel"]
    assert reg.get("kernel", "cubic_spline").distribution == "sphframe"


# -- (e) a hook that raises ---------------------------------------------------------------------------------
def test_hook_that_raises_is_reported():
    def boom():
        raise RuntimeError("boom in the plugin")

    plug = plugin(sphframe_register_kernels=boom, sphframe_register_terms=lambda: [ExtraTerm])
    with pytest.warns(PluginWarning, match="boom in the plugin"):
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[("raising-dist", plug)]))
    text = problems_text(reg)
    assert "distribution 'raising-dist'" in text
    assert "sphframe_register_kernels raised RuntimeError: boom in the plugin" in text
    assert reg.get("term", "extra_term") is ExtraTerm  # its other hooks still count
    assert set(reg.names("kernel")) >= {"cubic_spline", "quintic_spline", "wendland_c2"}


# -- (f) an entry point that fails to import -------------------------------------------------------------------
def test_plugin_that_fails_to_import(fake_entry_points):
    eps, _ = fake_entry_points
    broken, good = broken_and_good(eps)
    with pytest.warns(PluginWarning, match="broken-dist"):
        pm = get_plugin_manager()
    reg = build_registry(pm)
    text = problems_text(reg)
    assert "plugin 'broken' from distribution 'broken-dist'" in text
    assert "failed to import (ImportError: No module named 'numpyy')" in text
    assert broken.loads == 1 and good.loads == 1
    assert "broken" not in pm.sphframe_state.plugins
    info = pm.sphframe_state.plugins["good"]
    assert (info.distribution, info.version) == ("good-dist", "1.2.3")
    assert reg.get("term", "extra_term").distribution == "good-dist"
    for kind in KINDS:
        assert reg.components[kind]
    assert reg.get("kernel", "wendland_c2").distribution == "sphframe"


def test_entry_point_raising_something_else(fake_entry_points):
    eps, _ = fake_entry_points
    eps.append(FakeEntryPoint("weird", ZeroDivisionError("division by zero at import"), "weird-dist"))
    with pytest.warns(PluginWarning, match="weird-dist"):
        reg = build_registry(get_plugin_manager())
    assert "failed to import (ZeroDivisionError" in problems_text(reg)
    assert reg.names("term")


def test_two_entry_points_loading_the_same_object(fake_entry_points):
    eps, _ = fake_entry_points
    obj = good_plugin()
    eps.extend([FakeEntryPoint("first", obj, "twin-dist"), FakeEntryPoint("second", obj, "twin-dist")])
    with pytest.warns(PluginWarning, match="second"):
        pm = get_plugin_manager()
    reg = build_registry(pm)
    assert "plugin 'second' from distribution 'twin-dist': could not be registered" in problems_text(reg)
    assert reg.get("term", "extra_term") is ExtraTerm  # registered once, not ambiguous


def test_entry_point_shadowing_a_builtin_name(fake_entry_points):
    eps, _ = fake_entry_points
    eps.append(FakeEntryPoint(BUILTIN, good_plugin(), "impostor-dist"))
    with pytest.warns(PluginWarning, match="impostor-dist"):
        reg = build_registry(get_plugin_manager())
    assert "already registered" in problems_text(reg)
    assert reg.names("kernel")


# -- (g) autoload switched off ---------------------------------------------------------------------------------
def test_disable_autoload_does_not_even_load_entry_points(fake_entry_points, monkeypatch):
    eps, calls = fake_entry_points
    broken, good = broken_and_good(eps)
    monkeypatch.setenv(AUTOLOAD_ENV, "1")
    assert not autoload_enabled()
    with warnings.catch_warnings():
        warnings.simplefilter("error", PluginWarning)
        pm = get_plugin_manager()
        reg = build_registry(pm)
    assert calls == []
    assert broken.loads == 0 and good.loads == 0
    assert reg.problems == []
    assert "extra_term" not in reg.names("term")
    assert reg.names("kernel")


@pytest.mark.parametrize("value, enabled", [("", True), ("0", True), ("1", False), ("yes", False)])
def test_autoload_env_values(monkeypatch, value, enabled):
    monkeypatch.setenv(AUTOLOAD_ENV, value)
    assert autoload_enabled() is enabled


def test_autoload_false_argument_wins_over_env(fake_entry_points):
    eps, calls = fake_entry_points
    broken, _ = broken_and_good(eps)
    get_plugin_manager(autoload=False)
    assert calls == [] and broken.loads == 0


# -- (h) blocked entry points -----------------------------------------------------------------------------------
def test_blocked_entry_points_are_not_loaded(fake_entry_points, monkeypatch):
    eps, _ = fake_entry_points
    broken, good = broken_and_good(eps)
    monkeypatch.setenv(BLOCK_ENV, " broken , nothing-else")
    with warnings.catch_warnings():
        warnings.simplefilter("error", PluginWarning)
        reg = build_registry(get_plugin_manager())
    assert broken.loads == 0
    assert good.loads == 1
    assert reg.problems == []
    assert reg.get("term", "extra_term").distribution == "good-dist"


def test_blocking_resolves_an_ambiguous_name(fake_entry_points, monkeypatch):
    eps, _ = fake_entry_points
    eps.append(FakeEntryPoint("dup", plugin(sphframe_register_terms=lambda: [DuplicateSummation]), "dup-dist"))
    with pytest.warns(PluginWarning):
        reg = build_registry(get_plugin_manager())
    with pytest.raises(LookupError, match="SPHFRAME_BLOCK_PLUGINS"):
        reg.get("term", "summation_density")
    monkeypatch.setenv(BLOCK_ENV, "dup")
    reg = build_registry(get_plugin_manager())
    assert reg.get("term", "summation_density") is SummationDensity


# -- (i) a misspelt hook name ---------------------------------------------------------------------------------
def test_misspelt_hook_name_is_reported():
    typo = plugin(sphframe_register_kernel=lambda: [])  # missing the final s
    with pytest.warns(PluginWarning, match="sphframe_register_kernel"):
        pm = get_plugin_manager(autoload=False, extra_plugins=[("typo-dist", typo), ("extra-dist", good_plugin())])
    text = "\n".join(str(p) for p in pm.sphframe_state.problems)
    assert "plugin 'typo-dist' from distribution 'typo-dist'" in text
    assert "sphframe_register_kernel" in text and "unknown hook" in text
    assert pm.get_plugin("typo-dist") is None
    reg = build_registry(pm)
    assert reg.get("term", "extra_term") is ExtraTerm  # the plugin after it still registers
    pm.check_pending()  # nothing pending is left behind


def test_misspelt_hook_name_from_an_entry_point(fake_entry_points):
    eps, _ = fake_entry_points
    eps.append(FakeEntryPoint("typo", plugin(sphframe_register_kernel=lambda: []), "typo-dist"))
    eps.append(FakeEntryPoint("zgood", good_plugin(), "good-dist"))
    with pytest.warns(PluginWarning, match="typo-dist"):
        reg = build_registry(get_plugin_manager())
    assert "unknown hook" in problems_text(reg)
    assert reg.get("term", "extra_term").distribution == "good-dist"


# -- the command line shows a broken plugin as one line -----------------------------------------------------------
def test_cli_main_prints_plugin_problems_as_lines(fake_entry_points, monkeypatch, capsys):
    from sphframe.cli import main

    eps, _ = fake_entry_points
    broken_and_good(eps)
    monkeypatch.setattr(registry_module, "_DEFAULT", None)  # rebuilt with the fake entry points
    monkeypatch.setattr(warnings, "showwarning", warnings.showwarning)  # restored after the test
    monkeypatch.setattr(sys, "argv", ["sphframe", "plugins"])
    warnings.simplefilter("always", PluginWarning)
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code in (0, None)
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert "warning: plugin 'broken' from distribution 'broken-dist': failed to import" in err
    assert "PluginWarning" not in err and "warnings.warn" not in err
    assert "problem: plugin 'broken' from distribution 'broken-dist'" in out
    assert "good-dist 1.2.3" in out and "    term:extra_term" in out
    assert f"sphframe {sphframe.__version__}" in out


# -- (h) a plugin's mistakes in its compiled code are named when the simulation is built ---------------------
from numba import njit  # noqa: E402

from sphframe import Compiled, FieldSpec  # noqa: E402
from sphframe.compile.flags import JIT  # noqa: E402


@njit(**JIT)
def _pair_missing_dwr(i, j, dx, r, w, m, dvdt, c):  # the fused loop passes dwr too
    dvdt[i, 0] += 0.0 * w


@njit(**JIT)
def _pair_writes_its_read(i, j, dx, r, w, dwr, m, dvdt, c):
    m[i] = 2.0  # 'm' is declared as a read


def _plain_python_helper(w):
    return 2.0 * w


@njit(**JIT)
def _pair_calls_plain_python(i, j, dx, r, w, dwr, m, dvdt, c):
    dvdt[i, 0] += _plain_python_helper(w)


def _pair_term(term_name, fn):
    class T(Term):
        """A broken test term: dv/dt += 0."""

        name = term_name
        category = "other"
        reference = "sphframe test suite"
        reads = ("m",)
        writes = ("dvdt",)

        def compiled(self):
            return Compiled(pair=fn)

    return T


BROKEN_TERMS = {
    "missing_dwr": (_pair_missing_dwr, "takes 8 arguments"),
    "writes_its_read": (_pair_writes_its_read, "writes a field it declares only as a read"),
    "calls_plain_python": (_pair_calls_plain_python, "_plain_python_helper"),
}


def _with_broken_term(tmp_path, term_name):
    fn, _ = BROKEN_TERMS[term_name]
    cls = _pair_term(term_name, fn)
    reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[
        ("broken-pair-dist", plugin(sphframe_register_terms=lambda: [cls]))]))
    path = write_scenario(tmp_path, lambda d: d["terms"].append({"name": term_name}))
    return reg, path


@pytest.mark.parametrize("term_name", sorted(BROKEN_TERMS))
def test_a_broken_pair_function_is_one_scenario_error_at_build_time(tmp_path, term_name):
    from sphframe.scenario.build import build_from_file

    reg, path = _with_broken_term(tmp_path, term_name)
    fn, says = BROKEN_TERMS[term_name]
    with pytest.raises(ScenarioError) as info:
        build_from_file(path, registry=reg)
    msg = str(info.value)
    assert f"term '{term_name}' (distribution 'broken-pair-dist')" in msg
    assert f"{__name__}:{fn.py_func.__name__}" in msg  # module:function
    assert "pair(i, j, dx, r, w, dwr, m, dvdt, c)" in msg  # the expected signature
    assert says in msg
    assert info.value.path == "terms[2]" and info.value.source == str(path)
    assert "Traceback" not in msg and len(msg) < 1500


def test_a_broken_pair_function_leaves_no_output_file(tmp_path, monkeypatch):
    from sphframe.cli.app import app

    reg, path = _with_broken_term(tmp_path, "writes_its_read")
    monkeypatch.setattr(registry_module, "_DEFAULT", reg)
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(app, ["run", str(path), "-o", str(out), "-q"], catch_exceptions=False)
    assert res.exit_code == 2, res.output
    assert "writes a field it declares only as a read" in res.output and "Traceback" not in res.output
    assert not out.exists()
    res = CliRunner().invoke(app, ["validate", str(path), "--compile"], catch_exceptions=False)
    assert res.exit_code == 2 and "writes_its_read" in res.output, res.output
    res = CliRunner().invoke(app, ["validate", str(path)], catch_exceptions=False)
    assert res.exit_code == 0, res.output  # without --compile, nothing is compiled


def test_a_field_name_that_is_not_an_identifier_is_refused_by_the_registry():
    class Smooth(Term):
        """rho_s = rho (test)."""

        name = "smoothed_density"
        category = "density"
        reference = "sphframe test suite"
        reads = ("rho",)
        writes = ("rho-smooth",)
        new_fields = (FieldSpec("rho-smooth", "scalar", (-3, 1, 0, 0), "smoothed density"),)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PluginWarning)
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[
            ("smooth-dist", plugin(sphframe_register_terms=lambda: [Smooth]))]))
    text = problems_text(reg)
    assert "smooth-dist" in text and "Smooth" in text and "'rho-smooth'" in text and "not a Python identifier" in text
    assert "smoothed_density" not in reg.components["term"]


def test_a_parameter_without_description_is_warned_about():
    class P(Params):
        alpha: float = 1.0

    class Undescribed(Term):
        """dv/dt += 0 (test)."""

        name = "undescribed"
        reference = "sphframe test suite"
        Params = P

    with pytest.warns(PluginWarning, match="parameter 'alpha' has no description"):
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[
            ("undescribed-dist", plugin(sphframe_register_terms=lambda: [Undescribed]))]))
    assert "undescribed-dist" in problems_text(reg)
    assert reg.get("term", "undescribed") is Undescribed  # a warning: still usable


@pytest.mark.parametrize("exc", [SystemExit(1), SystemExit("bye"), GeneratorExit()], ids=repr)
def test_a_plugin_raising_a_base_exception_on_import_is_isolated(fake_entry_points, exc):
    eps, _ = fake_entry_points
    eps.extend([FakeEntryPoint("exits", exc, "exit-dist"), FakeEntryPoint("good", good_plugin(), "good-dist")])
    with pytest.warns(PluginWarning, match="plugin 'exits' from distribution 'exit-dist': failed to import"):
        reg = build_registry(get_plugin_manager())
    assert type(exc).__name__ in problems_text(reg)
    assert reg.get("term", "extra_term").distribution == "good-dist"


def test_an_exception_in_a_validate_hook_names_its_plugin(tmp_path):
    @hookimpl
    def sphframe_validate_simulation(simulation):
        raise KeyError("no such thing")

    reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[
        ("buggy-validator", plugin(sphframe_validate_simulation=sphframe_validate_simulation))]))
    with pytest.raises(ScenarioError) as info:
        build_simulation(*load_scenario(write_scenario(tmp_path)), registry=reg)
    msg = str(info.value)
    assert "plugin 'buggy-validator' from distribution 'buggy-validator'" in msg
    assert "KeyError" in msg and "no such thing" in msg


def test_a_register_hook_calling_sys_exit_is_isolated():
    def exits():
        raise SystemExit(3)

    with pytest.warns(PluginWarning, match="hook sphframe_register_terms raised SystemExit: 3"):
        reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[
            ("exit-hook-dist", plugin(sphframe_register_terms=exits)), ("good-dist", good_plugin())]))
    assert reg.get("term", "extra_term").distribution == "good-dist"
