"""The build's stages pass one :class:`~sphframe.scenario.build.Plan`; ``validate`` returns it.

Nothing here compiles: stages 1-3 (resolve, field table, schedule) only.
"""
from __future__ import annotations

import pathlib

import pytest

from sphframe.errors import ScenarioError
from sphframe.scenario import build
from sphframe.scenario.validate import validate_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
HEAT = str(ROOT / "scenarios" / "heat_sine_2d.yaml")


def test_validate_returns_the_plan_of_the_three_stages():
    plan = validate_file(HEAT, ["particles.0.initial_condition.n_per_side=10", "kernel.h=0.1"])
    assert isinstance(plan, build.Plan)
    assert plan.n_particles == 100 and plan.n_ic == 1 and plan.solid == []
    assert [op.name for op in plan.ops] == ["ideal_gas", "summation_density", "brookshaw_heat_conduction"]
    # the EOS derives U from the given T (EquationOfState.derived_state), so U is not asked of the ICs
    assert "T" in plan.given and "U" not in plan.given and plan.derived == {"U"}
    assert plan.evolved == [("v", "dvdt"), ("U", "dUdt")]
    assert plan.loops == [["term:summation_density", "equation_of_state:ideal_gas"], ["term:brookshaw_heat_conduction"]]
    assert "scenario 'heat_sine_2d' is valid: 100 particles, 2D" in plan.report()


def test_without_a_temperature_the_energy_must_be_given():
    lattice = "{name: lattice, lower: [0.0, 0.0], upper: [1.0, 1.0], spacing: 0.1, density: 1.0}"
    with pytest.raises(ScenarioError) as info:
        validate_file(HEAT, [f"particles.0.initial_condition={lattice}", "kernel.h=0.1"])
    assert info.value.path == "equation_of_state"  # its first reader
    assert "'U' (specific internal energy) is evolved in time, so the initial conditions must give it" in str(info.value)
    plan = validate_file(HEAT, [f"particles.0.initial_condition={lattice[:-1]}, internal_energy: 2.0}}", "kernel.h=0.1"])
    assert "U" in plan.given and plan.derived == set()


def test_stages_are_small_functions():
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(build))
    lengths = {n.name: n.end_lineno - n.lineno + 1 for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert {"resolve", "field_table", "schedule_loops", "generate"} <= set(lengths)
    assert max(lengths.values()) <= 80, lengths
