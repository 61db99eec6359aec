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


def test_collision_threshold_relabels_from_the_stored_pinch_offs(tmp_path):
    """benchmarks/collision_threshold.py on three synthetic cells (a coalescence, a stretching pinch-off 50 deg
    off the axis, a lateral one at 66 deg, offsets built by sphframe's own pair_offset): 60 deg gives back the
    stored labels, 45 deg makes the 50-deg cell lateral, 75 deg the 66-deg cell stretching."""
    import math
    import subprocess

    import numpy as np

    from sphframe.analysis.collision import pair_offset

    def cell(eta, deg):
        if deg is None:
            return {"eta": eta, "We": 20.0, "x": 1.0, "outcome": "coalescence", "pinch": None}
        d = 10.0 * np.array([math.cos(math.radians(deg)), -math.sin(math.radians(deg))])
        bodies = [{"n": 10, "n_a": 9, "cm": d, "v": np.zeros(2)}, {"n": 10, "n_a": 1, "cm": np.zeros(2), "v": np.zeros(2)}]
        p = pair_offset(bodies, [1.0, 0.0])
        return {"eta": eta, "We": 20.0, "x": 1.0, "outcome": p["outcome"],
                "pinch": {k: p[k] for k in ("separation", "across", "angle", "a_share")}}

    cells = [cell(1.0, None), cell(0.3, 50.0), cell(0.1, 66.0)]
    assert [c["outcome"] for c in cells] == ["coalescence", "stretching_separation", "lateral_separation"]
    path = tmp_path / "reclass.json"
    path.write_text(json.dumps(cells))
    r = subprocess.run([sys.executable, str(BENCH / "collision_threshold.py"), str(path), "--angles", "45,60,75"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    rows = {line.split("|")[1].strip(): line for line in r.stdout.splitlines() if line.startswith("| ") and "threshold" not in line}
    assert "eta 0.3, We 20, x 1: stretching -> lateral (pinch-off 50.0 deg)" in rows["45"]
    assert "none" in rows["60"]
    assert "eta 0.1, We 20, x 1: lateral -> stretching (pinch-off 66.0 deg)" in rows["75"]
    assert "eta 0.3" not in rows["75"] and "eta 0.1" not in rows["45"]


def test_collision_map_cells_file_is_what_the_generator_writes(tmp_path):
    """benchmarks/collision_map_cells.py writes the 42 cells of the map; the committed study file
    scenarios/studies/collision_map_cells.yaml is its output (so its numbers are tied to that command), and
    every cell is one U, b and eta: opposite velocities, centres opposite with |b| = x D across the motion."""
    import math
    import subprocess

    import pytest

    out = tmp_path / "cells.yaml"
    r = subprocess.run([sys.executable, str(BENCH / "collision_map_cells.py"), str(out)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    doc = yaml.safe_load(out.read_text())
    committed = yaml.safe_load((ROOT / "scenarios" / "studies" / "collision_map_cells.yaml").read_text())
    assert doc == committed
    assert len(doc["values"]) == 42 and len({json.dumps(v) for v in doc["values"]}) == 42
    etas = [v[4] for v in doc["values"]]
    assert etas.count(1.0) == 20 and etas.count(0.3) == 11 and etas.count(0.1) == 11
    for va, vb, ca, cb, _ in doc["values"]:
        assert va == [-vb[0], -vb[1]] and ca == [-cb[0], -cb[1]]
        assert math.hypot(2 * ca[0], 2 * ca[1]) == pytest.approx(14.13 + 3.0, abs=1e-3)
