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
def test_scenario_runs_a_few_steps(path, tmp_path):
    """``sphframe validate``'s plan is what the build then allocates and compiles; a few steps run."""
    plan = build_from_file(path, compile=False)
    sim = build_from_file(path)
    assert plan.fields == sim.allocated_fields
    assert plan.n_particles == sim.n
    assert [op for loop in plan.loops for op in loop] == [f"{op.kind}:{op.name}" for lp in sim.loops
                                                          for op in _ops_of(sim, lp)]
    out = tmp_path / "out.nc"
    sim.run(max_steps=3, writer=FrameWriter(out, sim))
    assert sim.step == 3
    for name in sim.allocated_fields:
        assert np.isfinite(sim.fields[name]).all(), name


def _ops_of(sim, lp):
    """The operations of one compiled loop, in the order the plan lists them."""
    by_name = {}
    for op in sim.ops:
        by_name.setdefault(op.name, op)
    return [by_name[n] for n in lp.op_names]
