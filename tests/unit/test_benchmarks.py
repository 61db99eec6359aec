"""Smoke tests of the benchmark scripts (benchmarks/): they still build and run on tiny cases.

No timing is asserted anywhere: the benchmarks measure, docs/performance.md reports.
"""
from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import yaml

from sphframe.scenario.build import build_simulation
from sphframe.scenario.load import load_scenario

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"


def _module(name):
    sys.path.insert(0, str(BENCH))
    try:
        spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod
    finally:
        sys.path.remove(str(BENCH))


def test_worker_runs_a_tiny_taylor_green_and_reports_json(capsys):
    worker = _module("_sphframe_worker")
    worker.main([str(ROOT / "scenarios" / "taylor_green_2d.yaml"), "--set", "particles.0.initial_condition.n_per_side=12",
                 "--set", "kernel.h=0.0833333", "--set", "run.threads=1", "--warmup", "1", "--steps", "2",
                 "--chunks", "1", "--count-support", "--loop-repeats", "1"])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["n"] == 144
    assert len(out["step_s"]) == 1 and len(out["cpu_step_s"]) == 1
    assert out["pairs_visited_per_step"][0] > 0
    assert 0 < out["pairs_in_support_per_particle"] <= out["pairs_in_list_per_particle"]
    assert [lp["pairs_visited"] > 0 for lp in out["loops"]] == [True]


def _plan(tmp_path, text, name):
    p = tmp_path / name
    p.write_text(text)
    scenario, resolved = load_scenario(p)
    return build_simulation(scenario, resolved, compile=False)


def test_effect_cost_variants_are_valid_scenarios(tmp_path):
    effects = _module("effect_costs")
    base = yaml.safe_load((ROOT / "scenarios" / "drop_formation.yaml").read_text())
    variants = effects.variants(base)
    assert "full" in variants and len(variants) == 8
    for k, (name, d) in enumerate(variants.items()):
        d["integrator"]["dt"] = {"fixed": 0.01}
        _plan(tmp_path, yaml.safe_dump(d, sort_keys=False), f"v{k}.yaml")
    assert all(t["name"] != "vdw_cohesion" for t in variants["no long-range cohesion (EOS local)"]["terms"])


def test_scaling_3d_scenario_is_valid(tmp_path):
    scaling = _module("scaling")
    plan = _plan(tmp_path, scaling.SCENARIO_3D.format(n=6, h=1 / 6), "box3d.yaml")
    assert plan.n_particles == 6 ** 3 and plan.scenario.domain.dim == 3
    assert plan.loops[-1] == ["term:continuity_density", "term:pressure_gradient", "term:morris_viscosity"]
