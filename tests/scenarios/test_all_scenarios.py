"""Every file in scenarios/ validates and runs a few steps."""
import pathlib

import numpy as np
import pytest

from sphframe.output.writer import FrameWriter
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
FILES = sorted(p for p in (ROOT / "scenarios").glob("*.yaml"))

# scenarios that need an earlier run's output are run after it, by their own tests
NEEDS_INPUT = {"binary_collision.yaml", "binary_collision_map.yaml", "capillary_oscillation.yaml"}
RUNNABLE = [p for p in FILES if p.name not in NEEDS_INPUT]


def test_there_are_scenarios():
    assert any(p.name == "taylor_green_2d.yaml" for p in FILES)


@pytest.mark.parametrize("path", RUNNABLE, ids=lambda p: p.name)
def test_scenario_validates(path):
    plan = build_from_file(path, compile=False)
    assert plan.n_particles > 0
    assert "x" in plan.fields and "v" in plan.fields


@pytest.mark.parametrize("path", RUNNABLE, ids=lambda p: p.name)
def test_scenario_runs_a_few_steps(path, tmp_path):
    sim = build_from_file(path)
    out = tmp_path / "out.nc"
    sim.run(max_steps=3, writer=FrameWriter(out, sim))
    assert sim.step == 3
    for name in sim.allocated_fields:
        assert np.isfinite(sim.fields[name]).all(), name
