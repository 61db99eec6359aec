"""``sphframe schema`` validates scenario files, with the ``jsonschema`` library.

The schema is the JSON Schema of the same pydantic model the build validates against
(:func:`sphframe.scenario.schema.scenario_model`), so every shipped scenario -- as written (with
``extends:``, possibly partial) and resolved -- is valid, and a broken scenario fails at the path
that ``sphframe validate`` names too.
"""
from __future__ import annotations

import copy
import json
import pathlib

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from sphframe.cli.app import app
from sphframe.errors import ScenarioError
from sphframe.scenario.build import build_from_file
from sphframe.scenario.load import read_file, resolve

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


@pytest.fixture(scope="module")
def validator():
    res = CliRunner().invoke(app, ["schema"], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    schema = json.loads(res.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _errors(validator, data):
    return [(list(e.absolute_path), e.message) for e in validator.iter_errors(data)]


def test_every_scenario_is_shipped():
    assert len(SCENARIOS) >= 12
    assert any("extends" in read_file(str(p)) for p in SCENARIOS)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenario_is_valid_as_written_and_resolved(validator, path):
    assert _errors(validator, read_file(str(path))) == []
    assert _errors(validator, resolve(str(path))) == []


def test_partial_file_needs_extends(validator):
    raw = read_file(str(ROOT / "scenarios" / "couette_2d.yaml"))
    assert "extends" in raw and "domain" not in raw
    assert _errors(validator, raw) == []
    del raw["extends"]
    assert ([], "'domain' is a required property") in _errors(validator, raw)


def test_partial_file_checks_what_it_gives(validator):
    raw = read_file(str(ROOT / "scenarios" / "taylor_green_2d_delta_sph.yaml"))
    raw["kernel"]["hh"] = 1.0
    raw["terms"][1]["delta"] = -1.0  # a list is replaced, not merged: its entries are checked in full
    raw["run"] = {"max_steps": "many"}
    paths = [p for p, _ in _errors(validator, raw)]
    assert ["kernel"] in paths and ["terms", 1, "delta"] in paths and ["run", "max_steps"] in paths


TG = ROOT / "scenarios" / "taylor_green_2d.yaml"
#: a mistake, the path jsonschema reports, the path sphframe validate reports, words of the message
BROKEN = [
    (lambda d: d["terms"][2].update(nu=-1.0), ["terms", 2, "nu"], "terms[2].nu", "greater than 0"),
    (lambda d: d["kernel"].update(name="quintic"), ["kernel", "name"], "kernel.name", "quintic_spline"),
    (lambda d: d["kernel"].update(hh=0.1), ["kernel"], "kernel.hh", "valid keys here: h, support"),
    # dt is a number or a mapping (anyOf): jsonschema stops at dt
    (lambda d: d["integrator"]["dt"].update(cfl="big"), ["integrator", "dt"], "integrator.dt.cfl", "valid number"),
    (lambda d: d["particles"][0]["initial_condition"].update(U="fast"),
     ["particles", 0, "initial_condition", "U"], "particles[0].initial_condition.U", "valid number"),
    (lambda d: d["terms"][1].pop("name"), ["terms", 1], "terms[1]", "'name'"),
    (lambda d: d["domain"].update(dim=4), ["domain", "dim"], "domain.dim", "4"),
]


@pytest.mark.parametrize("change, json_path, yaml_path, words", BROKEN,
                         ids=[b[2] for b in BROKEN])
def test_broken_scenario_fails_at_the_same_path(validator, tmp_path, change, json_path, yaml_path, words):
    data = resolve(str(TG))
    change(data)
    assert json_path in [p for p, _ in _errors(validator, data)], _errors(validator, data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ScenarioError) as info:
        build_from_file(str(path), compile=False)
    assert info.value.path == yaml_path, str(info.value)
    assert words in str(info.value)


def test_a_wrong_name_lists_the_choices(validator):
    data = copy.deepcopy(resolve(str(TG)))
    data["terms"][0]["name"] = "continuity"
    (path, msg), = [e for e in _errors(validator, data) if e[0] == ["terms", 0, "name"]]
    for name in ("continuity_density", "pressure_gradient", "morris_viscosity"):
        assert name in msg


def test_editor_modeline_is_documented():
    text = (ROOT / "docs" / "plugins.md").read_text() + (ROOT / "README.md").read_text()
    assert "# yaml-language-server: $schema=" in text
