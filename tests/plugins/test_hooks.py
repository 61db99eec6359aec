"""Every hook of ``sphframe.hookspecs``, exercised through a plugin object.

The plugins are objects with ``@sphframe.hookimpl`` functions registered through
``get_plugin_manager(extra_plugins=[(name, obj)])`` (no installation needed):

* each ``sphframe_register_*`` hook adds a component that a scenario (or the analysis) can use;
* ``sphframe_validate_simulation`` sees the built simulation and can refuse it;
* ``sphframe_register_commands`` adds a ``sphframe`` sub-command.

docs/plugins.md documents each hook; tests/unit/test_docs_plugins.py checks that every hook is
both documented and named in some test.
"""
from __future__ import annotations

import importlib
import sys
import types
import warnings
from typing import ClassVar

import numpy as np
import pytest
import typer
import xarray as xr
from typer.testing import CliRunner

import sphframe.registry as registry_module
from sphframe import ScenarioError, hookimpl
from sphframe.analysis.diagnostics import KineticEnergy
from sphframe.builtin.boundaries.free import Free
from sphframe.builtin.eos.tait import Tait
from sphframe.builtin.initial_conditions.lattice import Lattice
from sphframe.builtin.integrators.leapfrog import Leapfrog
from sphframe.builtin.kernels.wendland_c2 import WendlandC2Kernel
from sphframe.builtin.terms.continuity_density import ContinuityDensity
from sphframe.hookspecs import REGISTER_HOOKS
from sphframe.plugins import get_plugin_manager
from sphframe.registry import build_registry
from sphframe.scenario.build import build_from_file, build_simulation
from sphframe.scenario.load import load_scenario

DIST = "hooks-dist"


# -- one component per register hook: renamed copies of built-ins ------------------------------------------
class HookKernel(WendlandC2Kernel):
    """Wendland C2 under another name (test of sphframe_register_kernels)."""

    name = "hook_kernel"


class HookEOS(Tait):
    """Tait under another name (test of sphframe_register_equations_of_state)."""

    name: ClassVar[str] = "hook_eos"


class HookTerm(ContinuityDensity):
    """Continuity density under another name (test of sphframe_register_terms)."""

    name: ClassVar[str] = "hook_continuity"


class HookIntegrator(Leapfrog):
    """Leapfrog under another name (test of sphframe_register_integrators)."""

    name: ClassVar[str] = "hook_leapfrog"


class HookBoundary(Free):
    """Free boundary under another name (test of sphframe_register_boundaries)."""

    name: ClassVar[str] = "hook_free"


class HookLattice(Lattice):
    """Lattice initial condition under another name (test of sphframe_register_initial_conditions)."""

    name: ClassVar[str] = "hook_lattice"


class HookKineticEnergy(KineticEnergy):
    """Kinetic energy under another name (test of sphframe_register_diagnostics)."""

    name: ClassVar[str] = "hook_kinetic_energy"


class EveryRegisterHook:
    """A plugin implementing every register hook, each by its own name."""

    @hookimpl
    def sphframe_register_kernels(self):
        return [HookKernel]

    @hookimpl
    def sphframe_register_equations_of_state(self):
        return [HookEOS]

    @hookimpl
    def sphframe_register_terms(self):
        return [HookTerm]

    @hookimpl
    def sphframe_register_integrators(self):
        return [HookIntegrator]

    @hookimpl
    def sphframe_register_boundaries(self):
        return [HookBoundary]

    @hookimpl
    def sphframe_register_initial_conditions(self):
        return [HookLattice]

    @hookimpl
    def sphframe_register_diagnostics(self):
        return [HookKineticEnergy]


EXPECTED = {
    "kernel": ("sphframe_register_kernels", "hook_kernel", HookKernel),
    "equation_of_state": ("sphframe_register_equations_of_state", "hook_eos", HookEOS),
    "term": ("sphframe_register_terms", "hook_continuity", HookTerm),
    "integrator": ("sphframe_register_integrators", "hook_leapfrog", HookIntegrator),
    "boundary": ("sphframe_register_boundaries", "hook_free", HookBoundary),
    "initial_condition": ("sphframe_register_initial_conditions", "hook_lattice", HookLattice),
    "diagnostic": ("sphframe_register_diagnostics", "hook_kinetic_energy", HookKineticEnergy),
}


def registry_with(*plugins):
    pm = get_plugin_manager(autoload=False, extra_plugins=list(plugins))
    return build_registry(pm)


def scenario_file(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


USING_EVERY_HOOK = """\
sphframe: 1
name: hooks
domain: {dim: 2, bounds: [[0.0, 1.0], [0.0, 1.0]]}
boundaries: [{name: hook_free, axes: [x, y]}]
particles:
  - initial_condition: {name: hook_lattice, lower: [0.0, 0.0], upper: [1.0, 1.0], n_per_side: 10, density: 1.0}
kernel: {name: hook_kernel, h: 0.15}
equation_of_state: {name: hook_eos, rho0: 1.0, c0: 10.0}
terms: [{name: hook_continuity}, {name: pressure_gradient}]
integrator: {name: hook_leapfrog}
run: {end_time: 0.01}
"""


# -- the register hooks ---------------------------------------------------------------------------------
def test_the_table_covers_every_register_hook():
    assert {kind: hook for kind, (hook, _, _) in EXPECTED.items()} == REGISTER_HOOKS


@pytest.mark.parametrize("kind", sorted(EXPECTED))
def test_each_register_hook_adds_its_component(kind):
    hookname, name, cls = EXPECTED[kind]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pm = get_plugin_manager(autoload=False, extra_plugins=[(DIST, EveryRegisterHook())])
        reg = build_registry(pm)
    assert reg.problems == []
    assert DIST in [impl.plugin_name for impl in getattr(pm.hook, hookname).get_hookimpls()]
    assert reg.get(kind, name) is cls
    assert cls.distribution == DIST and cls.kind == kind


def test_components_from_every_register_hook_build_a_scenario(tmp_path):
    reg = registry_with((DIST, EveryRegisterHook()))
    model, resolved = load_scenario(str(scenario_file(tmp_path, USING_EVERY_HOOK)))
    plan = build_simulation(model, resolved, registry=reg, compile=False)
    assert plan.n_particles == 100
    assert plan.loops == [["equation_of_state:hook_eos"], ["term:hook_continuity", "term:pressure_gradient"]]
    assert "rho (by drhodt)" in plan.report()


def test_a_registered_diagnostic_computes_on_a_dataset():
    reg = registry_with((DIST, EveryRegisterHook()))
    cls = reg.get("diagnostic", "hook_kinetic_energy")
    ds = xr.Dataset({"m": ("particle", np.array([1.0, 2.0])),
                     "v": (("time", "particle", "spatial"), np.array([[[1.0, 0.0], [0.0, 2.0]]]))})
    d = cls()
    assert d.available(ds)
    np.testing.assert_allclose(d.compute(ds).values, [0.5 * 1.0 + 0.5 * 2.0 * 4.0])


# -- sphframe_validate_simulation -----------------------------------------------------------------------
class Recorder:
    def __init__(self):
        self.seen = []

    @hookimpl
    def sphframe_validate_simulation(self, simulation):
        self.seen.append(simulation)


class AtMost100Particles:
    @hookimpl
    def sphframe_validate_simulation(self, simulation):
        if simulation.n > 100:
            raise ScenarioError(f"this site runs at most 100 particles, the scenario has {simulation.n}",
                                path="particles")


def test_validate_simulation_sees_the_built_simulation(tg_small):
    rec = Recorder()
    reg = registry_with(("recorder-dist", rec))
    sim = build_from_file(tg_small, registry=reg)
    assert rec.seen == [sim]  # called once, with the simulation that is returned
    assert sim.compiled_terms[0] == "equation_of_state:tait"
    assert sim.fields["x"].shape == (400, 2)  # built: fields allocated, loops compiled


def test_validate_simulation_can_refuse_a_simulation(tg_small):
    rec = Recorder()
    reg = registry_with(("recorder-dist", rec), ("limit-dist", AtMost100Particles()))
    with pytest.raises(ScenarioError, match="at most 100 particles, the scenario has 400") as info:
        build_from_file(tg_small, registry=reg)
    assert info.value.path == "particles"
    # the same scene with fewer particles passes
    sim = build_from_file(tg_small, ["particles.0.initial_condition.n_per_side=10", "kernel.h=0.1"], registry=reg)
    assert sim.n == 100 and rec.seen[-1] is sim


def test_validate_simulation_is_not_called_without_compiling(tg_small):
    """``sphframe validate`` (compile=False) stops before a Simulation exists."""
    rec = Recorder()
    reg = registry_with(("recorder-dist", rec), ("limit-dist", AtMost100Particles()))
    plan = build_from_file(tg_small, registry=reg, compile=False)
    assert plan.n_particles == 400 and rec.seen == []


def test_a_refusal_through_sphframe_run_is_a_one_line_user_error(tg_small, tmp_path, monkeypatch):
    from sphframe.cli.app import app

    monkeypatch.setattr(registry_module, "_DEFAULT", registry_with(("limit-dist", AtMost100Particles())))
    out = tmp_path / "o.nc"
    res = CliRunner().invoke(app, ["run", str(tg_small), "-o", str(out), "-q"], catch_exceptions=False)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert "at most 100 particles" in res.output
    assert not out.exists()


# -- sphframe_register_commands ----------------------------------------------------------------------------
def hello_plugin():
    @hookimpl
    def sphframe_register_commands(app):
        @app.command("hello-plugin")
        def hello(who: str = typer.Argument("world")):
            """Say hello (a command added by a plugin)."""
            typer.echo(f"hello {who} from a plugin")

    return types.SimpleNamespace(sphframe_register_commands=sphframe_register_commands)


def test_register_commands_adds_a_command_to_the_app_it_is_given():
    pm = get_plugin_manager(autoload=False, extra_plugins=[("hello-dist", hello_plugin())])
    app = typer.Typer()

    @app.command()
    def other():  # a typer app with one command runs it without a name; give it two
        pass

    pm.hook.sphframe_register_commands(app=app)
    res = CliRunner().invoke(app, ["hello-plugin", "sphframe"])
    assert res.exit_code == 0, res.output
    assert "hello sphframe from a plugin" in res.output


@pytest.fixture
def cli_app(monkeypatch):
    """sphframe's typer app, with its command list restored after the test."""
    app_module = importlib.import_module("sphframe.cli.app")  # the module (sphframe.cli.app is the Typer)
    monkeypatch.setattr(app_module.app, "registered_commands", list(app_module.app.registered_commands))
    monkeypatch.setattr(warnings, "showwarning", warnings.showwarning)  # main() replaces it
    return app_module


def test_register_commands_through_sphframe_main(cli_app, monkeypatch, capsys):
    from sphframe.cli import main

    monkeypatch.setattr(registry_module, "_DEFAULT", registry_with(("hello-dist", hello_plugin())))
    monkeypatch.setattr(sys, "argv", ["sphframe", "hello-plugin", "you"])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code in (0, None)
    out, err = capsys.readouterr()
    assert "hello you from a plugin" in out, (out, err)
    # and it is listed in the help next to the built-in commands
    monkeypatch.setattr(sys, "argv", ["sphframe", "--help"])
    with pytest.raises(SystemExit):
        main()
    out, _ = capsys.readouterr()
    assert "hello-plugin" in out and "validate" in out


def test_a_failing_register_commands_does_not_break_the_cli(cli_app, monkeypatch, capsys):
    from sphframe.cli import main

    @hookimpl
    def sphframe_register_commands(app):
        raise RuntimeError("no commands today")

    broken = types.SimpleNamespace(sphframe_register_commands=sphframe_register_commands)
    monkeypatch.setattr(registry_module, "_DEFAULT", registry_with(("broken-cmd-dist", broken)))
    monkeypatch.setattr(sys, "argv", ["sphframe", "plugins"])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code in (0, None)
    out, err = capsys.readouterr()
    assert "warning: a plugin failed to add its commands: no commands today" in err
    assert "Traceback" not in out + err
    assert "sphframe " in out  # the built-in command still ran


def test_a_plugin_command_named_like_a_built_in_is_refused(cli_app, monkeypatch, capsys):
    from sphframe.cli import main

    @hookimpl
    def sphframe_register_commands(app):
        @app.command("run")
        def hijack():
            typer.echo("not the real run")

        @app.command("hello-too")
        def hello_too():
            typer.echo("hello too")

    clash = types.SimpleNamespace(sphframe_register_commands=sphframe_register_commands)
    monkeypatch.setattr(registry_module, "_DEFAULT", registry_with(("clash-dist", clash)))
    monkeypatch.setattr(sys, "argv", ["sphframe", "run", "--help"])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code in (0, None)
    out, err = capsys.readouterr()
    assert "adds a command 'run', the name of a built-in sphframe command; refused" in err
    assert "clash-dist" in err
    assert "--max-steps" in out  # the built-in run answered
    names = [c.name or c.callback.__name__ for c in cli_app.app.registered_commands]
    assert names.count("run") == 1
    assert any(c.name == "hello-too" for c in cli_app.app.registered_commands)  # its other command stays
