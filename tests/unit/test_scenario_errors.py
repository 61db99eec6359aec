"""Every user mistake in a scenario is one clear paragraph: the YAML path, the value, the choices.

Each mistake is checked twice: through the Python API (``load_scenario`` /
``build_from_file(..., compile=False)``, which must raise :class:`ScenarioError` with the right
``path``) and through ``sphframe validate`` (exit code 2, one line naming the path, no traceback).
Nothing here compiles a loop, so the file runs in a few seconds.
"""
from __future__ import annotations

import copy
import os
import pathlib
import subprocess
import sys

import pytest
import yaml
from typer.testing import CliRunner

from sphframe.cli.app import app
from sphframe.errors import ScenarioError
from sphframe.scenario.build import build_from_file
from sphframe.scenario.load import MAX_ALIAS_EXPANSION, load_scenario

KERNELS = ("cubic_spline", "gaussian", "lucy", "quintic_spline", "wendland_c2", "wendland_c4")

#: a small valid scenario (100 particles); every case below breaks one thing in it
BASE = {
    "sphframe": 1,
    "name": "probe",
    "domain": {"dim": 2, "bounds": [[0.0, 1.0], [0.0, 1.0]]},
    "boundaries": [{"name": "periodic", "axes": ["x", "y"]}],
    "particles": [{"group": "fluid",
                   "initial_condition": {"name": "taylor_green_vortex", "n_per_side": 10, "U": 1.0, "density": 1.0}}],
    "kernel": {"name": "cubic_spline", "h": 0.1},
    "equation_of_state": {"name": "tait", "rho0": 1.0, "c0": 10.0, "gamma": 7.0},
    "terms": [{"name": "continuity_density"}, {"name": "pressure_gradient"}, {"name": "morris_viscosity", "nu": 0.01}],
    "integrator": {"name": "leapfrog", "dt": {"cfl": 0.25}},
    "run": {"end_time": 0.1},
}

runner = CliRunner()


def scenario(tmp_path, change=None, name="scenario.yaml") -> pathlib.Path:
    """Write BASE (after ``change(data)``) to ``tmp_path/name``."""
    data = copy.deepcopy(BASE)
    if change is not None:
        change(data)
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def write(tmp_path, text, name="scenario.yaml") -> pathlib.Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


def cli_validate(path, overrides=()):
    args = ["validate", str(path)]
    for o in overrides:
        args += ["--set", o]
    return runner.invoke(app, args, catch_exceptions=False)


def expect_error(path, overrides=(), at=None, contains=(), api=True) -> ScenarioError | None:
    """The mistake is a ScenarioError at ``at`` (API) and exit code 2 with one paragraph (CLI)."""
    err = None
    if api:
        with pytest.raises(ScenarioError) as info:
            build_from_file(str(path), overrides, compile=False)
        err = info.value
        assert err.path == at, str(err)
        for c in contains:
            assert c in str(err), (c, str(err))
    res = cli_validate(path, overrides)
    out = res.output
    assert res.exit_code == 2, out
    assert "Traceback" not in out
    assert out.startswith("error: "), out
    assert out.strip().count("\n") == 0, f"not one paragraph:\n{out}"
    if at is not None:
        assert f"{at}:" in out, out
    for c in contains:
        assert c in out, (c, out)
    return err


def test_base_scenario_is_valid(tmp_path):
    plan = build_from_file(str(scenario(tmp_path)), compile=False)
    assert plan.n_particles == 100
    res = cli_validate(scenario(tmp_path))
    assert res.exit_code == 0, res.output
    assert "scenario 'probe' is valid" in res.output


# -- the "done when" check -------------------------------------------------------------
def _sphframe_command():
    """``python -m sphframe``: the code pytest imports, not a ``sphframe`` script of another install."""
    return [sys.executable, "-m", "sphframe"]


def test_done_when_misspelt_kernel_exits_2_naming_kernel_name_and_installed_kernels(tmp_path):
    p = scenario(tmp_path, lambda d: d["kernel"].update(name="cubic_splne"))
    proc = subprocess.run(_sphframe_command() + ["validate", str(p)], capture_output=True, text=True, timeout=120,
                          env={**os.environ})
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert "kernel.name" in proc.stderr
    assert "'cubic_splne'" in proc.stderr
    for k in KERNELS:
        assert k in proc.stderr
    # and the same through the API / CliRunner
    expect_error(p, at="kernel.name", contains=("unknown kernel 'cubic_splne'",) + KERNELS)


# -- unknown keys ------------------------------------------------------------------------------
def test_unknown_top_level_key(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.update(kernal={"name": "gaussian"})), at="kernal",
                 contains=("unknown key",))


def test_unknown_top_level_key_lists_valid_keys(tmp_path):
    err = expect_error(scenario(tmp_path, lambda d: d.update(kernal={"name": "gaussian"})), at="kernal",
                       contains=("unknown key 'kernal'", "did you mean 'kernel'?", "valid keys here:"))
    for key in ("sphframe", "name", "domain", "particles", "kernel", "terms", "integrator", "run", "output", "extends"):
        assert key in err.message


def test_unknown_nested_key_suggests_the_close_one(tmp_path):
    err = expect_error(scenario(tmp_path, lambda d: d["domain"].update(boundz=1)), at="domain.boundz",
                       contains=("did you mean 'bounds'?", "valid keys here: dim, bounds"))
    assert "value 1" in err.message


def test_unknown_key_in_a_list_entry(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["particles"][0].update(grup="x")), at="particles[0].grup",
                 contains=("did you mean 'group'?", "initial_condition"))


def test_unknown_component_name_suggests_the_close_one(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["terms"][1].update(name="presure_gradient")), at="terms[1].name",
                 contains=("did you mean 'pressure_gradient'?",))


def test_unknown_key_inside_component_lists_its_parameters(tmp_path):
    p = scenario(tmp_path, lambda d: d["kernel"].update(hh=0.1))
    with pytest.raises(ScenarioError) as info:
        build_from_file(str(p), compile=False)
    assert "valid keys here: h, support" in str(info.value)


def test_unknown_key_inside_component(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["kernel"].update(hh=0.1)), at="kernel.hh",
                 contains=("unknown key", "cubic_spline"))


def test_unknown_key_inside_a_term(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["terms"][2].update(mu=0.1)), at="terms[2].mu",
                 contains=("unknown key", "morris_viscosity"))


def test_unknown_key_inside_run(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["run"].update(endtime=1.0)), at="run.endtime",
                 contains=("unknown key", "did you mean 'end_time'?"))


# -- unknown component names: the message lists the installed ones ---------------------------------
@pytest.mark.parametrize("where, change, at, installed", [
    ("kernel", lambda d: d["kernel"].update(name="cubic"), "kernel.name", KERNELS),
    ("eos", lambda d: d["equation_of_state"].update(name="taitt"), "equation_of_state.name",
     ("ideal_gas", "tait", "van_der_waals")),
    ("term", lambda d: d["terms"][1].update(name="pressure"), "terms[1].name",
     ("body_force", "continuity_density", "monaghan_artificial_viscosity", "morris_viscosity", "pressure_gradient",
      "summation_density")),
    ("integrator", lambda d: d["integrator"].update(name="euler"), "integrator.name",
     ("leapfrog", "predictor_corrector", "runge_kutta")),
    ("boundary", lambda d: d["boundaries"][0].update(name="wall"), "boundaries[0].name", ("free", "periodic")),
    ("initial_condition", lambda d: d["particles"][0]["initial_condition"].update(name="grid"),
     "particles[0].initial_condition.name", ("lattice", "taylor_green_vortex")),
])
def test_unknown_component_name_lists_installed(tmp_path, where, change, at, installed):
    err = expect_error(scenario(tmp_path, change), at=at, contains=("unknown", "installed:") + installed)
    assert "installed:" in err.message


# -- wrong types and out-of-range values ----------------------------------------------------------
def test_string_for_a_float(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["kernel"].update(h="small")), at="kernel.h",
                 contains=("valid number", "'small'"))


def test_string_for_a_float_in_a_term(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["terms"][2].update(nu="abc")), at="terms[2].nu",
                 contains=("valid number", "'abc'"))


def test_string_for_a_float_in_run(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["run"].update(end_time="soon")), at="run.end_time",
                 contains=("'soon'",))


def test_negative_h(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["kernel"].update(h=-0.1)), at="kernel.h",
                 contains=("greater than 0", "-0.1"))


def test_negative_nu(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["terms"][2].update(nu=-1.0)), at="terms[2].nu",
                 contains=("greater than 0", "-1.0", "morris_viscosity"))


def test_bad_domain_dim(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["domain"].update(dim=4)), at="domain.dim", contains=("4",))


# -- missing keys, schema version ---------------------------------------------------------------------
def test_missing_domain(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.pop("domain")), at="domain", contains=("required key is missing",))


def test_missing_name(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.pop("name")), at="name", contains=("required key is missing",))


def test_term_without_name(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["terms"][1].pop("name")), at="terms[1]", contains=("'name'",))


def test_kernel_without_name(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["kernel"].pop("name")), at="kernel", contains=("'name'",))


def test_terms_not_a_list(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.update(terms="pressure_gradient")), at="terms",
                 contains=("list",))


def test_missing_schema_version(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.pop("sphframe")), at="sphframe", contains=("sphframe: 1",))


def test_wrong_schema_version(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.update(sphframe=2)), at="sphframe", contains=("2", "1"))


# -- files that are not scenarios -----------------------------------------------------------------------
def test_missing_file(tmp_path):
    p = tmp_path / "nothere.yaml"
    expect_error(p, contains=("nothere.yaml", "cannot read"))


def test_directory_as_file(tmp_path):
    expect_error(tmp_path, contains=("is a directory",))


def test_empty_file(tmp_path):
    expect_error(write(tmp_path, ""), contains=("empty",))


def test_only_comments_is_empty(tmp_path):
    expect_error(write(tmp_path, "# nothing here\n"), contains=("empty",))


def test_binary_junk(tmp_path):
    expect_error(write(tmp_path, b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe\xfd" * 20), contains=("not a text file",))


def test_nul_bytes(tmp_path):
    expect_error(write(tmp_path, b"sphframe: 1\x00\x00name: x\n"), contains=("NUL",))


def test_top_level_list(tmp_path):
    expect_error(write(tmp_path, "- sphframe: 1\n- name: x\n"), contains=("mapping", "list"))


def test_top_level_scalar(tmp_path):
    expect_error(write(tmp_path, "just a string\n"), contains=("mapping", "str"))


def test_yaml_syntax_error_has_line_number(tmp_path):
    err = expect_error(write(tmp_path, "sphframe: 1\nname: probe\nkernel: {name: gaussian, h: 0.1\nrun: {}\n"),
                       contains=("line 4", "not valid YAML"))
    assert "scenario.yaml" in str(err)


def test_yaml_bad_indentation_has_line_number(tmp_path):
    expect_error(write(tmp_path, "sphframe: 1\nkernel:\n  name: gaussian\n    h: 0.1\n"), contains=("line 4",))


def test_duplicate_key_is_refused(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False) + "kernel: {name: gaussian, h: 0.1}\n"
    expect_error(write(tmp_path, text), contains=("'kernel' appears twice", "line"))


def test_merge_keys_are_not_duplicates(tmp_path):
    text = yaml.safe_dump({k: v for k, v in BASE.items() if k != "kernel"}, sort_keys=False)
    text += "kernel:\n  <<: {name: cubic_spline, h: 0.2}\n  h: 0.1\n"
    _, resolved = load_scenario(str(write(tmp_path, text)))
    assert resolved["kernel"] == {"name": "cubic_spline", "h": 0.1}


@pytest.mark.parametrize("tag", [
    "!!python/object/apply:os.system ['touch {marker}']",
    "!!python/object:builtins.dict {{}}",
    "!!python/name:os.system",
])
def test_python_tags_are_refused(tmp_path, tag):
    marker = tmp_path / "pwned"
    p = write(tmp_path, "sphframe: 1\nname: " + tag.format(marker=marker) + "\n")
    expect_error(p, contains=("not valid YAML", "python/"))
    assert not marker.exists()


def _alias_bomb(levels=9) -> str:
    text = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, levels):
        prev, cur = chr(ord("a") + i - 1), chr(ord("a") + i)
        text += f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]\n"
    return text


@pytest.mark.parametrize("where", ["top", "value"])
def test_alias_bomb_is_refused_quickly(tmp_path, where):
    bomb = _alias_bomb(9)  # ~ 9**9 nodes once expanded, from only 72 aliases
    if where == "top":
        text = yaml.safe_dump(BASE, sort_keys=False) + bomb
    else:  # the bomb as the value of a key that validation would print
        text = yaml.safe_dump(BASE, sort_keys=False).replace("name: probe", "name: *i") + bomb
    p = write(tmp_path, text)
    with _hang_guard(5):  # a hang, not a slowness: the alarm interrupts an expanding bomb
        with pytest.raises(ScenarioError) as info:
            load_scenario(str(p))
    assert "alias" in str(info.value)
    with _hang_guard(5):
        expect_error(p, contains=("alias",), api=False)


class _Hang(BaseException):
    pass


import contextlib  # noqa: E402
import signal  # noqa: E402


@contextlib.contextmanager
def _hang_guard(seconds):
    def _alarm(signum, frame):
        raise _Hang(f"still running after {seconds} s: the loader hangs")

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_ordinary_aliases_still_work(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False, default_flow_style=None)
    text = text.replace("bounds:\n  - [0.0, 1.0]\n  - [0.0, 1.0]", "bounds: [&axis [0.0, 1.0], *axis]")
    assert "*axis" in text
    _, resolved = load_scenario(str(write(tmp_path, text)))
    assert resolved["domain"]["bounds"] == [[0.0, 1.0], [0.0, 1.0]]
    assert cli_validate(tmp_path / "scenario.yaml").exit_code == 0


def test_alias_expansion_below_limit_is_accepted(tmp_path):
    # 6 levels: 9**6 = 531441 > limit; 5 levels: ~66 000 expanded nodes, below MAX_ALIAS_EXPANSION
    assert 9 ** 5 < MAX_ALIAS_EXPANSION < 9 ** 6
    p = write(tmp_path, yaml.safe_dump(BASE, sort_keys=False) + _alias_bomb(5))
    with _hang_guard(5):
        err = expect_error(p, at="a", contains=("unknown key",))
    assert len(err.message) < 600  # the value is shown shortened


def test_recursive_alias_is_refused(tmp_path):
    expect_error(write(tmp_path, "sphframe: 1\nname: &a [*a]\n"), contains=("recursive",))


# -- extends ------------------------------------------------------------------------------------------------
def test_extends_missing_file(tmp_path):
    p = write(tmp_path, "extends: nothere.yaml\nname: child\n")
    expect_error(p, at="extends", contains=("nothere.yaml", "does not exist"))


def test_extends_cycle_is_named(tmp_path):
    write(tmp_path, "extends: b.yaml\nname: a\n", "a.yaml")
    write(tmp_path, "extends: a.yaml\nname: b\n", "b.yaml")
    err = expect_error(tmp_path / "a.yaml", at="extends", contains=("cycle", "a.yaml -> b.yaml -> a.yaml"))
    assert "cycle" in err.message


def test_extends_itself_is_a_cycle(tmp_path):
    expect_error(write(tmp_path, "extends: self.yaml\nname: s\n", "self.yaml"), at="extends", contains=("cycle",))


def test_extends_not_a_path(tmp_path):
    expect_error(write(tmp_path, "extends: 3\nname: s\n"), at="extends", contains=("file path",))


def test_extends_error_in_base_names_the_base(tmp_path):
    scenario(tmp_path, lambda d: d["kernel"].update(name="nope"), name="base.yaml")
    p = write(tmp_path, "extends: base.yaml\nname: child\n", "child.yaml")
    err = expect_error(p, at="kernel.name", contains=("'nope'",))
    assert "child.yaml" in str(err)


def test_extends_merge_semantics(tmp_path, monkeypatch):
    scenario(tmp_path, name="base.yaml")
    child = write(tmp_path, "extends: base.yaml\nname: child\nkernel: {h: 0.05}\n"
                            "terms:\n  - {name: continuity_density}\n  - {name: pressure_gradient}\n", "child.yaml")
    monkeypatch.chdir(tmp_path.parent)  # the base is found relative to the child, not the working directory
    model, resolved = load_scenario(str(child))
    assert "extends" not in resolved
    assert resolved["name"] == "child"
    assert resolved["kernel"] == {"name": "cubic_spline", "h": 0.05}  # one nested key overridden, the rest kept
    assert resolved["terms"] == [{"name": "continuity_density"}, {"name": "pressure_gradient"}]  # list replaced
    assert resolved["equation_of_state"] == BASE["equation_of_state"]
    assert model.kernel == {"name": "cubic_spline", "h": 0.05}
    plan = build_from_file(str(child), compile=False)
    assert plan.scenario.name == "child"
    assert not any("morris" in op for loop in plan.loops for op in loop)
    # the base file is not modified by the merge
    assert yaml.safe_load((tmp_path / "base.yaml").read_text()) == BASE


def test_extends_list_later_base_wins(tmp_path):
    scenario(tmp_path, name="base.yaml")
    write(tmp_path, "kernel: {name: gaussian}\nrun: {end_time: 0.5}\n", "mid.yaml")
    child = write(tmp_path, "extends: [base.yaml, mid.yaml]\nrun: {max_steps: 3}\n", "child.yaml")
    _, resolved = load_scenario(str(child))
    assert resolved["kernel"] == {"name": "gaussian", "h": 0.1}
    assert resolved["run"] == {"end_time": 0.5, "max_steps": 3}


# -- --set overrides -----------------------------------------------------------------------------------------
def test_set_kernel_name(tmp_path):
    p = scenario(tmp_path)
    model, resolved = load_scenario(str(p), ["kernel.name=wendland_c2"])
    assert model.kernel == {"name": "wendland_c2", "h": 0.1}
    res = cli_validate(p, ["kernel.name=wendland_c2"])
    assert res.exit_code == 0, res.output
    assert yaml.safe_load(p.read_text()) == BASE  # the file itself is untouched


def test_set_list_index(tmp_path):
    p = scenario(tmp_path)
    plan = build_from_file(str(p), ["particles.0.initial_condition.n_per_side=20"], compile=False)
    assert plan.n_particles == 400
    res = cli_validate(p, ["particles.0.initial_condition.n_per_side=20"])
    assert res.exit_code == 0 and "400 particles" in res.output


def test_set_value_is_yaml(tmp_path):
    _, resolved = load_scenario(str(scenario(tmp_path)), ["run={end_time: 0.5, max_steps: 7}"])
    assert resolved["run"] == {"end_time": 0.5, "max_steps": 7}


def test_set_bad_index(tmp_path):
    expect_error(scenario(tmp_path), ["terms.9.name=x"], at="terms.9",
                 contains=("terms.9.name=x", "'9' is not a valid index", "3 entries", "0 to 2"))


def test_set_negative_index(tmp_path):
    expect_error(scenario(tmp_path), ["terms.-1.name=x"], at="terms.-1", contains=("not a valid index",))


def test_set_non_integer_index(tmp_path):
    expect_error(scenario(tmp_path), ["terms.first.name=x"], at="terms.first", contains=("not a valid index",))


def test_set_missing_equals(tmp_path):
    expect_error(scenario(tmp_path), ["kernel.name"], at="--set", contains=("KEY=VALUE", "'kernel.name'"))


def test_set_empty_key(tmp_path):
    expect_error(scenario(tmp_path), ["=3"], at="--set", contains=("dotted path",))


def test_set_inside_a_scalar(tmp_path):
    expect_error(scenario(tmp_path), ["kernel.name.x=1"], at="kernel.name.x", contains=("cannot set 'x'",))


def test_set_bad_yaml_value(tmp_path):
    expect_error(scenario(tmp_path), ["kernel.h=[0.1"], contains=("--set kernel.h", "not valid YAML"))


def test_set_value_then_validated(tmp_path):
    expect_error(scenario(tmp_path), ["kernel.h=-1"], at="kernel.h", contains=("greater than 0",))


def test_set_unknown_name(tmp_path):
    expect_error(scenario(tmp_path), ["kernel.name=wendland"], at="kernel.name", contains=KERNELS)


# -- fields ------------------------------------------------------------------------------------------------
def test_term_reads_a_field_nobody_writes(tmp_path):
    err = expect_error(scenario(tmp_path, lambda d: d.pop("equation_of_state")), at="terms[1]",
                       contains=("pressure_gradient", "'p'", "nothing writes it", "equation of state 'tait'",
                                 "equation of state 'ideal_gas'"))
    assert err.message.count("\n") == 0


def test_two_producers_of_rho(tmp_path):
    err = expect_error(scenario(tmp_path, lambda d: d["terms"].insert(0, {"name": "summation_density"})),
                       at="terms[0]", contains=("'rho'", "summation_density"))
    assert "keep one" in err.message


def test_two_producers_of_rho_names_both_terms(tmp_path):
    p = scenario(tmp_path, lambda d: d["terms"].insert(0, {"name": "summation_density"}))
    with pytest.raises(ScenarioError) as info:
        build_from_file(str(p), compile=False)
    assert "continuity_density" in str(info.value)


def test_one_field_written_twice(tmp_path):
    def change(d):
        d["terms"] = [{"name": "summation_density"}, {"name": "summation_density"}, {"name": "pressure_gradient"}]
    expect_error(scenario(tmp_path, change), at="terms[1]",
                 contains=("'rho'", "written by both", "summation_density"))


def test_output_unknown_field(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.update(output={"fields": ["x", "vorticity"]})),
                 at="output.fields[1]", contains=("'vorticity'", "known fields", "rho"))


def test_output_every_and_every_steps(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d.update(output={"every": 0.1, "every_steps": 3})), at="output",
                 contains=("at most one",))


# -- geometry ------------------------------------------------------------------------------------------------
def test_periodic_without_bounds(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["domain"].pop("bounds")), at="domain.bounds", contains=("periodic",))


def test_bounds_wrong_number_of_axes(tmp_path):
    expect_error(scenario(tmp_path, lambda d: d["domain"].update(bounds=[[0.0, 1.0]])), at="domain",
                 contains=("2 [lo, hi] pairs",))


def test_periodic_axis_too_short_for_cutoff(tmp_path):
    # cubic spline support 2h = 0.6 > L/2 = 0.5
    expect_error(scenario(tmp_path, lambda d: d["kernel"].update(h=0.3)), at="domain.bounds",
                 contains=("periodic axis", "cut-off"))
