"""The ``sphframe`` command line: run, validate, plugins, components, schema, and its failures.

A run is a 20 x 20 Taylor-Green vortex for 5 steps (one compiled loop set, cached on disk), shared
by the tests of the output file.  A failing scenario must exit with code 2, print one paragraph,
and leave the output path as it was: not created, and not overwritten.
"""
from __future__ import annotations

import json
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml
from typer.testing import CliRunner

import sphframe
from sphframe.cli.app import app
from sphframe.registry import KINDS, default_registry

ROOT = pathlib.Path(__file__).resolve().parents[2]
TG = ROOT / "scenarios" / "taylor_green_2d.yaml"
SMALL = ["--set", "particles.0.initial_condition.n_per_side=20", "--set", "kernel.h=0.05"]
KERNELS = ("cubic_spline", "gaussian", "lucy", "quintic_spline", "wendland_c2", "wendland_c4")

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)


def assert_user_error(res, *contains):
    out = res.output
    assert res.exit_code == 2, out
    assert "Traceback" not in out
    for c in contains:
        assert c in out, (c, out)


@pytest.fixture(scope="module")
def run_output(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "OUT.nc"
    res = invoke("run", TG, "-o", out, "--max-steps", 5, "-q", *SMALL)
    assert res.exit_code == 0, res.output
    return out, res


# -- run -----------------------------------------------------------------------------------------------
def test_run_prints_the_summary_line(run_output):
    out, res = run_output
    lines = [ln for ln in res.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stdout
    line = lines[0]
    assert line.startswith("taylor_green_2d: 400 particles, 5 steps to t = ")
    assert "particle-steps/s" in line and "pair interactions/s" in line
    assert line.endswith(f"-> {out.resolve()}") or line.endswith(f"-> {out}")


def test_run_writes_a_readable_netcdf_file(run_output):
    out, _ = run_output
    with xr.open_dataset(out) as ds:
        for f in ("x", "v", "rho"):
            assert f in ds.variables
            assert ds[f].attrs.get("units"), f
            assert ds[f].attrs.get("long_name"), f
        assert ds["x"].dims == ("time", "particle", "spatial")
        assert ds.sizes["particle"] == 400
        assert ds.sizes["time"] >= 2  # the initial frame and the last
        assert int(ds["step"][-1]) == 5


def test_run_file_records_the_scenario_versions_and_stats(run_output):
    out, _ = run_output
    with xr.open_dataset(out) as ds:
        a = ds.attrs
        sc = yaml.safe_load(a["scenario_yaml"])
        assert sc["name"] == "taylor_green_2d"
        assert sc["particles"][0]["initial_condition"]["n_per_side"] == 20  # the --set overrides are recorded
        assert sc["kernel"] == {"name": "quintic_spline", "h": 0.05}
        terms = a["compiled_terms"].split(",")
        for t in ("equation_of_state:tait", "term:continuity_density", "term:pressure_gradient",
                  "term:morris_viscosity"):
            assert t in terms
        assert a["sphframe_version"] == sphframe.__version__
        assert json.loads(a["plugins"]) == {"sphframe": sphframe.__version__}
        assert int(a["run_steps"]) == 5
        wall = float(a["run_wall_time_s"])
        assert wall > 0
        assert float(a["run_pair_interactions_per_s"]) > 0
        assert a["status"] == "complete"


# -- validate ----------------------------------------------------------------------------------------------
def test_validate_prints_the_report():
    res = invoke("validate", TG)
    assert res.exit_code == 0, res.output
    out = res.stdout
    assert "scenario 'taylor_green_2d' is valid: 2500 particles, 2D" in out
    assert "fields allocated:" in out
    assert "evolved: v (by dvdt), rho (by drhodt)" in out
    assert "loop 0: equation_of_state:tait" in out
    assert "term:pressure_gradient" in out
    assert "output fields:" in out


def test_validate_with_set():
    res = invoke("validate", TG, *SMALL)
    assert res.exit_code == 0, res.output
    assert "400 particles" in res.stdout


def test_validate_misspelt_kernel():
    res = invoke("validate", TG, "--set", "kernel.name=quintic")
    assert_user_error(res, "kernel.name", "unknown kernel 'quintic'", *KERNELS)
    assert res.output.strip().count("\n") == 0


# -- plugins, components, schema -----------------------------------------------------------------------------
def test_plugins_lists_sphframe_with_version_and_components():
    res = invoke("plugins")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert f"sphframe {sphframe.__version__}" in lines
    for c in ("kernel:quintic_spline", "equation_of_state:tait", "term:pressure_gradient", "integrator:leapfrog",
              "boundary:periodic", "initial_condition:taylor_green_vortex", "diagnostic:kinetic_energy"):
        assert f"    {c}" in lines
    assert not any(ln.startswith("problem:") for ln in lines)


def test_components_lists_every_kind():
    res = invoke("components")
    assert res.exit_code == 0, res.output
    for k in KINDS:
        assert f"== {k} ==" in res.stdout
    for k in KERNELS:
        assert f"  {k}  (sphframe)" in res.stdout
    assert "reference:" in res.stdout


def test_components_term_grouped_by_category():
    res = invoke("components", "term")
    assert res.exit_code == 0, res.output
    out = res.stdout
    assert "== term ==" in out and "== kernel ==" not in out
    heads = [ln.strip()[1:-1] for ln in out.splitlines() if ln.startswith("  [")]
    assert heads == sorted(heads) and len(heads) == len(set(heads))  # each category once, in order
    assert {"density", "pressure", "viscosity", "body_force"} <= set(heads)
    # every term is listed under its own category
    category_of = {}
    current = None
    for ln in out.splitlines():
        if ln.startswith("  ["):
            current = ln.strip()[1:-1]
        elif ln.startswith("  ") and not ln.startswith("   "):
            category_of[ln.split()[0]] = current
    terms = {n: c for k, n, c in default_registry().all() if k == "term"}
    assert set(category_of) == set(terms)
    for name, cls in terms.items():
        assert category_of[name] == cls.category, name
    assert category_of["summation_density"] == category_of["continuity_density"] == "density"
    assert category_of["pressure_gradient"] == "pressure"
    assert category_of["morris_viscosity"] == "viscosity"
    assert category_of["body_force"] == "body_force"
    assert "nu: required [length2 time-1]" in out


def test_components_unknown_kind():
    res = invoke("components", "kernels")
    assert_user_error(res, "unknown component kind 'kernels'", *KINDS)


def test_schema_is_valid_json_with_every_kernel():
    res = invoke("schema")
    assert res.exit_code == 0, res.output

    def no_constants(name):  # NaN / Infinity are not JSON
        raise ValueError(name)
    schema = json.loads(res.stdout, parse_constant=no_constants)
    full = schema["$defs"]["Scenario"]  # a file without 'extends' (tests/unit/test_schema.py validates with it)
    props = full["properties"]
    kernel_names = set(props["kernel"]["properties"]["name"]["enum"])
    assert kernel_names == set(default_registry().names("kernel"))
    assert set(KERNELS) <= kernel_names
    term_names = set(schema["$defs"][props["terms"]["items"]["$ref"].split("/")[-1]]["properties"]["name"]["enum"]) \
        if "$ref" in props["terms"]["items"] else set(props["terms"]["items"]["properties"]["name"]["enum"])
    assert "pressure_gradient" in term_names
    assert "extends" in props
    assert full["additionalProperties"] is False


# -- a failing scenario loses nothing ----------------------------------------------------------------------
BROKEN = [
    pytest.param(["--set", "kernel.name=quintic"], "kernel.name", id="misspelt-kernel"),
    pytest.param(["--set", "terms.2.nu=-1"], "terms[2].nu", id="bad-parameter"),
    pytest.param(["--set", "terms.9.name=x"], "terms.9", id="bad-set-index"),
    pytest.param(["--set", "equation_of_state=null"], "terms[1]", id="missing-producer"),
]


@pytest.mark.parametrize("args, at", BROKEN)
def test_failing_scenario_does_not_create_the_output(tmp_path, args, at):
    out = tmp_path / "new.nc"
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, *args)
    assert_user_error(res, at)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, at", BROKEN)
def test_failing_scenario_does_not_overwrite_an_existing_file(tmp_path, args, at):
    out = tmp_path / "precious.nc"
    out.write_bytes(b"results of last week's run\n")
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, *args)
    assert_user_error(res, at)
    assert out.read_bytes() == b"results of last week's run\n"


def test_broken_yaml_does_not_touch_the_output(tmp_path):
    sc = tmp_path / "broken.yaml"
    sc.write_text(TG.read_text().replace("kernel: {name: quintic_spline, h: 0.02}", "kernel: {name: quintic_spline"))
    out = tmp_path / "precious.nc"
    out.write_bytes(b"keep me")
    res = invoke("run", sc, "-o", out, "-q")
    assert_user_error(res, "not valid YAML", "line")
    assert out.read_bytes() == b"keep me"


def test_periodic_axis_too_short_refused_by_run_before_writing(tmp_path, run_output):
    # quintic spline support 3h = 0.9 > L/2: refused once the loops are compiled, before the writer exists
    out = tmp_path / "precious.nc"
    out.write_bytes(b"keep me")
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, "--set", "particles.0.initial_condition.n_per_side=20",
                 "--set", "kernel.h=0.3")
    assert_user_error(res, "domain.bounds", "periodic axis", "cut-off")
    assert out.read_bytes() == b"keep me"
    assert not (tmp_path / "new.nc").exists()


def test_output_cannot_be_the_scenario_file(tmp_path):
    sc = tmp_path / "tg.yaml"
    sc.write_text(TG.read_text())
    res = invoke("run", sc, "-o", sc, "-q")
    assert_user_error(res, "--output", "is the scenario file itself")
    assert sc.read_text() == TG.read_text()


def test_output_folder_missing(tmp_path, run_output):
    out = tmp_path / "no" / "such" / "dir" / "OUT.nc"
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, *SMALL)
    assert_user_error(res, "output.path", "does not exist")
    assert not out.parent.exists()


def test_run_missing_scenario_file(tmp_path):
    res = invoke("run", tmp_path / "nothere.yaml", "-o", tmp_path / "OUT.nc", "-q")
    assert_user_error(res, "nothere.yaml", "cannot read")
    assert not (tmp_path / "OUT.nc").exists()


# -- bad command-line values --------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [0, -2, 10 ** 6])
def test_threads_out_of_range(tmp_path, n):
    out = tmp_path / "OUT.nc"
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, "--threads", n, *SMALL)
    assert_user_error(res, "--threads", "threads must be between 1 and", f"got {n}")
    assert res.output.strip().count("\n") == 0
    assert not out.exists()


def test_scenario_threads_out_of_range(tmp_path, run_output):
    out = tmp_path / "OUT.nc"
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", 1, "--set", f"run.threads={10 ** 6}", *SMALL)
    assert_user_error(res, "run.threads", "threads must be between 1 and")
    assert not out.exists()


def test_threads_bounded_by_the_launched_pool(monkeypatch):
    """``--threads`` is checked against the pool numba launched, not only its config: the config can
    say more than the pool after ``NUMBA_NUM_THREADS`` changed in the environment (numba re-reads it at
    every compile), and ``numba.set_num_threads`` would then raise a raw ValueError."""
    import numba
    from numba.np.ufunc import parallel

    from sphframe.errors import ScenarioError
    from sphframe.runner import check_threads

    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    monkeypatch.setattr(parallel, "NUM_THREADS", 1)
    check_threads(1)
    with pytest.raises(ScenarioError, match="between 1 and 1 .*got 2"):
        check_threads(2)


def test_negative_max_steps(tmp_path):
    out = tmp_path / "OUT.nc"
    res = invoke("run", TG, "-o", out, "-q", "--max-steps", -1)
    assert_user_error(res, "--max-steps")
    assert not out.exists()


# -- start-up, python -m sphframe, validate --compile, cache, ds.sph -------------------------------------------
def sphframe_cmd(*args, **kw):
    """``python -m sphframe``: the code this interpreter imports (the tree under test), not whatever
    ``sphframe`` script is first on PATH."""
    return subprocess.run([sys.executable, "-m", "sphframe", *map(str, args)], capture_output=True, text=True,
                          timeout=300, **kw)


def test_python_m_sphframe_runs_this_tree():
    r = sphframe_cmd("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"sphframe {sphframe.__version__}"
    r = subprocess.run([sys.executable, "-c", "import sphframe.__main__ as m, sphframe; print(m.__file__)"],
                       capture_output=True, text=True, timeout=120)
    assert pathlib.Path(r.stdout.strip()).parent == pathlib.Path(sphframe.__file__).parent


def test_import_sphframe_imports_no_heavy_library():
    code = ("import sys, sphframe; from sphframe import *; "
            "print(','.join(m for m in ('xarray', 'dask', 'matplotlib') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "", f"import sphframe imported {r.stdout.strip()}"


def test_help_and_version_do_not_build_the_registry(monkeypatch, capsys):
    """``sphframe --help`` lists the commands (plugins' included) from the plugin manager only."""
    import warnings

    import sphframe.registry as registry_module
    from sphframe.cli import main

    def refuse(*a, **kw):
        raise AssertionError("the registry was built")

    monkeypatch.setattr(registry_module, "_DEFAULT", None)
    monkeypatch.setattr(registry_module, "_DEFAULT_PM", None)  # restored after: no plugin manager leaks
    monkeypatch.setattr(registry_module, "build_registry", refuse)
    monkeypatch.setattr(warnings, "showwarning", warnings.showwarning)
    for argv, expect in ((["--help"], "validate"), (["--version"], f"sphframe {sphframe.__version__}")):
        monkeypatch.setattr(sys, "argv", ["sphframe", *argv])
        with pytest.raises(SystemExit) as info:
            main()
        assert info.value.code in (0, None)
        out, err = capsys.readouterr()
        assert expect in out and "Traceback" not in out + err
    assert "--version" in invoke("--help").output and "cache" in invoke("--help").output


def test_validate_compile_builds_and_compiles():
    res = invoke("validate", TG, *SMALL, "--compile")
    assert res.exit_code == 0, res.output
    assert "400 particles" in res.stdout
    assert re.search(r"compiled \d+ fused loop\(s\) \(equation_of_state:tait, term:continuity_density", res.stdout)


def test_cache_command(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHFRAME_CACHE_DIR", str(tmp_path / "c"))
    res = invoke("cache", "info")
    assert res.exit_code == 0 and str(tmp_path / "c" / "loops") in res.output and "not created yet" in res.output
    (tmp_path / "c" / "loops").mkdir(parents=True)
    (tmp_path / "c" / "loops" / "sphframe_loops_0123.py").write_text("# x\n")
    (tmp_path / "c" / "loops" / "keep_me.txt").write_text("not ours")
    assert "generated modules: 1 (loops 1" in invoke("cache", "info").output
    res = invoke("cache", "clear")
    assert res.exit_code == 0 and "removed 1 files" in res.output, res.output
    assert (tmp_path / "c" / "loops" / "keep_me.txt").exists()  # only sphframe's generated files go


def test_open_run_gives_ds_sph_backed_by_the_registered_diagnostics(run_output):
    from sphframe.analysis.diagnostics import KineticEnergy, LinearMomentum, MaxSpeed

    out, _ = run_output
    code = ("import sys, sphframe; ds = sphframe.open_run(sys.argv[1]); "
            "print(type(ds).__name__, hasattr(ds, 'sph'), 'kinetic_energy' in ds.sph.time_series())")
    r = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=300)
    assert r.stdout.split() == ["Dataset", "True", "True"], r.stderr
    ds = sphframe.open_run(out)
    ts = ds.sph.time_series()
    for cls in (KineticEnergy, LinearMomentum, MaxSpeed):
        np.testing.assert_array_equal(ts[cls.name].values, cls().compute(ds).transpose("time", ...).values)
    np.testing.assert_array_equal(ts["momentum"].values, ts["linear_momentum"].values)
    ds.close()


def test_analyze_prints_the_registered_diagnostics(run_output, monkeypatch):
    """``sphframe analyze`` shows the built-in diagnostics and a plugin's time-series diagnostic, each
    computed once, by the diagnostic class (the same numbers as ``compute``)."""
    import types

    import sphframe.registry as registry_module
    from sphframe import hookimpl
    from sphframe.analysis.diagnostics import KineticEnergy
    from sphframe.plugins import get_plugin_manager

    class DoubleKinetic(KineticEnergy):
        """Twice the kinetic energy, 2 E_k (a test diagnostic)."""

        name = "double_kinetic"

        def compute(self, ds):
            return 2.0 * super().compute(ds)

    plug = types.SimpleNamespace(sphframe_register_diagnostics=hookimpl(lambda: [DoubleKinetic]))
    monkeypatch.setattr(registry_module, "_DEFAULT", registry_module.build_registry(
        get_plugin_manager(autoload=False, extra_plugins=[("diag-dist", plug)])))
    out, _ = run_output
    res = invoke("analyze", out)
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    head = lines[0].split()
    assert head[:2] == ["time", "E_kin"] and head[-1] == "double_kine", head  # 11 characters
    ds = sphframe.open_run(out)
    ek = KineticEnergy().compute(ds).values
    rows = [ln.split() for ln in lines[1:1 + len(ek)]]
    assert [float(r[1]) for r in rows] == [float(f"{v:11.5g}") for v in ek]
    assert [float(r[-1]) for r in rows] == [float(f"{2 * v:11.5g}") for v in ek]
    ds.close()
