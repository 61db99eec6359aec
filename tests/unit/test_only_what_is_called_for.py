"""A term that the scene does not name is never allocated, compiled or run."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

from sphframe.errors import ScenarioError
from sphframe.scenario.build import build_from_file


def test_report_lists_exactly_the_selected_operations(tg_small):
    sim = build_from_file(tg_small)
    assert sim.compiled_terms == ["equation_of_state:tait", "term:continuity_density", "term:pressure_gradient",
                                  "term:morris_viscosity"]
    # only what the scene needs: no temperature, energy, or summation-density machinery
    assert sim.allocated_fields == ["c", "drhodt", "dvdt", "m", "p", "rho", "v", "x"]
    assert "summation_density" not in sim.loop_source
    assert "monaghan_artificial_viscosity" not in sim.loop_source


def test_removing_a_term_removes_its_code_and_fields(tg_small):
    with_visc = build_from_file(tg_small)
    without = build_from_file(tg_small, ["terms=[{name: continuity_density}, {name: pressure_gradient}]"])
    assert "morris_viscosity" in with_visc.loop_source
    assert "morris_viscosity" not in without.loop_source
    assert "term:morris_viscosity" not in without.compiled_terms


def test_heating_option_allocates_energy_only_when_asked(tg_small):
    base = ["terms=[{name: continuity_density}, {name: pressure_gradient}, {name: monaghan_artificial_viscosity}]"]
    plan = build_from_file(tg_small, base, compile=False)
    assert "dUdt" not in plan.fields and "U" not in plan.fields
    heated = ["terms=[{name: continuity_density}, {name: pressure_gradient}, "
              "{name: monaghan_artificial_viscosity, heating: true}]"]
    # asked for, the heating evolves U, which the Taylor-Green initial condition does not give
    with pytest.raises(ScenarioError, match="'U'.*evolved in time"):
        build_from_file(tg_small, heated, compile=False)


PROBE = textwrap.dedent(
    """
    import json, sys
    import numba
    from sphframe.registry import default_registry
    from sphframe.scenario.build import build_from_file
    sim = build_from_file(sys.argv[1], sys.argv[2:])
    sim.run(max_steps=3)
    reg = default_registry()
    report = {}
    for kind in ("term", "equation_of_state"):
        for name, cls in reg.components[kind].items():
            mod = sys.modules[cls.__module__]
            sigs = sum(len(getattr(mod, a).signatures) for a in dir(mod)
                       if isinstance(getattr(mod, a), numba.core.registry.CPUDispatcher)
                       and getattr(mod, a).py_func.__module__ == mod.__name__)
            report[f"{kind}:{name}"] = sigs
    print(json.dumps({"compiled": report, "selected": sim.compiled_terms}))
    """
)


@pytest.mark.parametrize("terms", [
    "[{name: continuity_density}, {name: pressure_gradient}]",
    "[{name: continuity_density}, {name: pressure_gradient}, {name: monaghan_artificial_viscosity}]",
])
def test_unselected_terms_are_never_compiled_in_a_fresh_process(tg_small, tmp_path, terms):
    """In a fresh interpreter, run a scene, then look at every installed term's njit functions:
    the unselected ones have no compiled signature at all (neither compiled nor loaded from cache),
    and every selected one has."""
    env = dict(os.environ, SPHFRAME_CACHE_DIR=str(tmp_path / "cache"))
    out = subprocess.run([sys.executable, "-c", PROBE, str(tg_small), f"terms={terms}"], capture_output=True,
                         text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout.strip().splitlines()[-1])
    selected = set(rep["selected"])
    assert selected, "nothing was selected"
    for comp, nsig in rep["compiled"].items():
        if comp in selected:
            assert nsig > 0, f"{comp} was selected but not compiled"
        else:
            assert nsig == 0, f"{comp} was not in the scene but {nsig} of its functions were compiled"


WALL_PROBE = textwrap.dedent(
    """
    import json, sys
    from sphframe.builtin.boundaries import no_slip_wall
    from sphframe.scenario.build import build_from_file
    calls = []
    _prepare = no_slip_wall.NoSlipWall.prepare
    no_slip_wall.NoSlipWall.prepare = lambda self, sim, ready: (calls.append(1), _prepare(self, sim, ready))[1]
    sim = build_from_file(sys.argv[1])
    sim.run(max_steps=3)
    print(json.dumps({"prepare_calls": len(calls), "groups": [g[0] for g in sim.groups],
                      "wall_modules": sorted(m for m in sys.modules if m.startswith("sphframe_wall_")),
                      "fields": sim.allocated_fields}))
    """
)


def test_walls_cost_nothing_in_a_scene_without_them(tg_small, tmp_path):
    """Solid walls are boundaries: a scene without them has no wall particles, never calls the wall
    step and never generates or compiles its code; a scene with them does all three."""
    env = dict(os.environ, SPHFRAME_CACHE_DIR=str(tmp_path / "cache"))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    reps = {}
    for name, path in (("tg", str(tg_small)), ("pois", os.path.join(root, "scenarios", "poiseuille_2d.yaml"))):
        out = subprocess.run([sys.executable, "-c", WALL_PROBE, path], capture_output=True, text=True, env=env,
                             timeout=600)
        assert out.returncode == 0, out.stderr
        reps[name] = json.loads(out.stdout.strip().splitlines()[-1])
    assert reps["tg"] == {"prepare_calls": 0, "groups": ["fluid"], "wall_modules": [],
                          "fields": ["c", "drhodt", "dvdt", "m", "p", "rho", "v", "x"]}
    assert reps["pois"]["prepare_calls"] >= 3 and reps["pois"]["groups"] == ["fluid", "wall"]
    assert len(reps["pois"]["wall_modules"]) == 1
