"""Geometry in scenarios: `fill` and `solid_wall` build from YAML, their shapes are in `sphframe
schema`, wall thickness follows the largest cut-off, and a fluid in a wall or outside the domain is
one clear error naming both regions (exit code 2)."""
from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

from sphframe.errors import ScenarioError
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
TANK = ROOT / "scenarios" / "hydrostatic_tank_solid_2d.yaml"
SMALL = ["particles.0.initial_condition.spacing=0.1", "kernel.h=0.1"]


def test_tank_of_geometry_builds_fluid_and_walls_on_one_lattice():
    plan = build_from_file(str(TANK), SMALL, compile=False)
    fluid, wall = plan.parts
    assert len(fluid["x"]) == 100
    # three layers (quintic support 3h = 0.3) under the floor and beside the sides, up to y = 2 + 0.3
    xw = wall["x"]
    assert np.isclose(xw[:, 1].min(), -0.25) and np.isclose(xw[:, 0].min(), -0.25) and np.isclose(xw[:, 0].max(), 1.25)
    # (the two outer corner points, 0.25 sqrt(2) > 0.3 from the inside, are beyond the cut-off)
    assert len(xw) == 3 * 16 + 2 * 3 * 23 - 2
    assert not np.any(np.all(np.isclose(xw, [-0.25, -0.25]), axis=1))
    # no wall particle coincides with a fluid one, and the nearest is a lattice spacing away
    d = np.linalg.norm(fluid["x"][:, None] - xw[None], axis=2)
    assert np.isclose(d.min(), 0.1)
    assert plan.group_names == ["water", "solid"]


SLAB = ROOT / "scenarios" / "slab_vdw_2d.yaml"
WALLED = ["domain.bounds=[[-12.0, 12.0], [-18.0, 18.0]]", "boundaries.1={name: no_slip_wall, axes: [y]}"]


@pytest.mark.parametrize("wall", ["no_slip_wall", "solid_wall"])
def test_wall_thickness_covers_the_vdw_cohesion_range(wall):
    """The vdW slab (Wendland C2, support 3; cohesion support 6) between walls: the wall is as deep as the
    cohesion range (8 layers of 0.75), not the kernel support (4 layers)."""
    over = WALLED if wall == "no_slip_wall" else [
        "domain.bounds=[[-12.0, 12.0], [-18.0, 18.0]]",
        "boundaries.1={name: solid_wall, region: {type: difference, of: [{type: box, lower: [-30, -30], "
        "upper: [30, 30]}, {type: box, lower: [-40, -18], upper: [40, 18]}]}}"]
    plan = build_from_file(str(SLAB), over, compile=False)
    y = plan.parts[1]["x"][:, 1]
    assert np.isclose(y.min(), -18.0 - 7.5 * 0.75) and np.isclose(y.max(), 18.0 + 7.5 * 0.75)
    short = build_from_file(str(SLAB), over + ["terms.1={name: artificial_stress, epsilon: 0.3, exponent: 4}",
                                               "equation_of_state.cohesion=local"], compile=False)
    assert np.isclose(short.parts[1]["x"][:, 1].min(), -18.0 - 3.5 * 0.75)
    if wall == "solid_wall":  # periodic along x: the wall stops at the periodic faces
        x = plan.parts[1]["x"][:, 0]
        assert x.min() > -12.0 and x.max() < 12.0


def _run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "sphframe", *args], capture_output=True, text=True, cwd=cwd)


def test_fluid_inside_a_wall_is_an_error_naming_both(tmp_path):
    sc = yaml.safe_load(TANK.read_text())
    sc["particles"][0]["initial_condition"]["region"] = {"type": "box", "lower": [-0.5, 0.0], "upper": [1.0, 1.0]}
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(sc))
    with pytest.raises(ScenarioError) as e:
        build_from_file(str(p), compile=False)
    assert e.value.path == "particles[0].initial_condition"
    assert "boundaries[0].region" in e.value.message and "overlaps" in e.value.message
    r = _run_cli("validate", str(p), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "boundaries[0].region" in r.stderr + r.stdout


def test_fluid_outside_the_domain_is_an_error(tmp_path):
    sc = yaml.safe_load((ROOT / "scenarios" / "hydrostatic_tank_2d.yaml").read_text())
    sc["particles"][0]["initial_condition"]["upper"] = [1.2, 1.0]  # through the x+ wall of no_slip_wall
    p = tmp_path / "out.yaml"
    p.write_text(yaml.safe_dump(sc))
    with pytest.raises(ScenarioError) as e:
        build_from_file(str(p), compile=False)
    assert e.value.path == "particles[0].initial_condition"
    assert "outside the domain" in e.value.message and "boundaries[0]" in e.value.message
    assert "domain.bounds[0]" in e.value.message


def test_shape_errors_carry_the_yaml_path(tmp_path):
    sc = yaml.safe_load(TANK.read_text())
    sc["particles"][0]["initial_condition"]["region"] = {"type": "circle", "center": [0.5, 0.5, 0.5], "radius": 0.2}
    p = tmp_path / "dim.yaml"
    p.write_text(yaml.safe_dump(sc))
    with pytest.raises(ScenarioError, match="region.center: needs 2 coordinates"):
        build_from_file(str(p), compile=False)
    sc["particles"][0]["initial_condition"]["region"] = {"type": "hexagon"}
    p.write_text(yaml.safe_dump(sc))
    with pytest.raises(ScenarioError) as e:
        build_from_file(str(p), compile=False)
    assert "particles[0].initial_condition.region" in e.value.path
    assert "box" in e.value.message and "polygon" in e.value.message


def test_schema_covers_the_shapes(tmp_path):
    r = _run_cli("schema", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    text = r.stdout
    schema = json.loads(text)
    defs = schema.get("$defs", {})
    for name in ("Box", "Sphere", "Cylinder", "Polygon", "HalfSpace", "Mesh", "UnionShape", "DifferenceShape",
                 "Rotation", "Oscillation"):
        assert name in defs, sorted(defs)


def test_fill_hydrostatic_start_and_its_gravity_check():
    sim = build_from_file(str(TANK), SMALL)
    fl = slice(0, 100)
    y = sim.fields["x"][fl, 1]
    np.testing.assert_allclose(sim.eos.p_of(sim.fields["rho"][fl]), 1.0 - y, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(sim.fields["m"][fl], sim.fields["rho"][fl] * 0.1**2, rtol=1e-15)
    with pytest.raises(ScenarioError, match="fill has gravity 9.81") as e:
        build_from_file(str(TANK), SMALL + ["particles.0.initial_condition.gravity=9.81"])
    assert e.value.path == "particles[0].initial_condition.gravity"


def test_two_walls_of_one_group_name_the_fix_that_fits_the_wall():
    """Two solid walls left at the default group: the error says to name the second one's group (or to
    unite the shapes), not the `axes:` of a wall on the domain's faces, which a solid_wall does not have."""
    floor = ("boundaries.1={name: solid_wall, region: {type: box, lower: [0.3, 1.5], upper: [0.7, 1.7]}}")
    with pytest.raises(ScenarioError) as e:
        build_from_file(str(TANK), SMALL + [floor], compile=False)
    msg = e.value.message
    assert e.value.path == "boundaries[1]" and "second particle group named 'solid'" in msg
    assert "boundaries[1].group" in msg and "union" in msg and "axes" not in msg
    plan = build_from_file(str(TANK), SMALL + [floor[:-1] + ", group: solid2}"], compile=False)
    assert plan.group_names == ["water", "solid", "solid2"]
