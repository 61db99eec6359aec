"""The issue's "done when": a plugin written from scratch, outside this repository, installed with
pip, is listed by ``sphframe plugins``, runs in a scenario by name, and passes sphframe's checks.

The package below follows docs/plugins.md: a ``pyproject.toml`` with a ``sphframe`` entry point, a
module of ``@sphframe.hookimpl`` functions, a term and a kernel with module-level njit functions,
and a test file that uses the ``sphframe_contracts`` fixture.  It is installed with pip
(``pip install --no-deps --target DIR``; without build isolation when setuptools can build a wheel
offline, else with it, which needs the package index) into a folder of its own that the subprocesses
get on ``PYTHONPATH``: its entry points are found there exactly as in site-packages, and the running
environment is never changed (so tests running at the same time in other pytest-xdist workers never
see a half-installed plugin).  Everything that needs the installed plugin runs in a fresh subprocess.
"""
from __future__ import annotations

import importlib.metadata
import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = "sphframe-ext-probe"
PACKAGE = "sphframe_ext_probe"

FILES = {
    "pyproject.toml": f"""
        [build-system]
        requires = ["setuptools>=68", "wheel"]
        build-backend = "setuptools.build_meta"

        [project]
        name = "{DIST}"
        version = "0.3.1"
        description = "A sphframe plugin written from scratch by the test suite"
        requires-python = ">=3.10"
        dependencies = ["sphframe"]

        [project.entry-points.sphframe]
        ext_probe = "{PACKAGE}.plugin"

        [tool.setuptools]
        packages = ["{PACKAGE}"]

        [tool.pytest.ini_options]
        testpaths = ["tests"]
        """,
    f"{PACKAGE}/__init__.py": '''
        """A sphframe plugin written from scratch by sphframe's test suite."""
        ''',
    f"{PACKAGE}/plugin.py": '''
        from sphframe import hookimpl


        @hookimpl
        def sphframe_register_terms():
            from .components import ProbeDrag

            return [ProbeDrag]


        @hookimpl
        def sphframe_register_kernels():
            from .components import ProbeLucy

            return [ProbeLucy]
        ''',
    f"{PACKAGE}/components.py": '''
        import math
        from typing import ClassVar

        from numba import njit
        from pydantic import Field

        from sphframe import Compiled, Kernel, Params, Term
        from sphframe.compile.flags import JIT


        @njit(**JIT)
        def _drag(i, v, dvdt, c):
            for d in range(v.shape[1]):
                dvdt[i, d] -= c[0] * v[i, d]


        class ProbeDragParams(Params):
            gamma: float = Field(gt=0, description="drag rate", json_schema_extra={"units": "time-1"})


        class ProbeDrag(Term):
            """Linear drag dv_i/dt -= gamma v_i.

            Reference: G. G. Stokes, Trans. Camb. Phil. Soc. 9, 8 (1851).
            """

            name: ClassVar[str] = "probe_drag"
            category: ClassVar[str] = "body_force"
            reference: ClassVar[str] = "G. G. Stokes, Trans. Camb. Phil. Soc. 9, 8 (1851)"
            Params = ProbeDragParams
            reads: ClassVar[tuple] = ("v",)
            writes: ClassVar[tuple] = ("dvdt",)

            def compiled(self):
                return Compiled(particle=_drag, constants=(self.params.gamma,))


        @njit(cache=True)
        def _f(q):
            if q >= 1.0:
                return 0.0
            t = 1.0 - q
            return (1.0 + 3.0 * q) * t * t * t


        @njit(cache=True)
        def _df(q):
            if q >= 1.0:
                return 0.0
            t = 1.0 - q
            return -12.0 * q * t * t


        class ProbeLucy(Kernel):
            """Lucy's kernel, support h: f(q) = (1 + 3q)(1 - q)^3 for q < 1.

            sigma_1 = 5/4, sigma_2 = 5/pi, sigma_3 = 105/(16 pi).
            Reference: L. B. Lucy, Astron. J. 82, 1013 (1977).
            """

            name = "probe_lucy"
            q_max = 1.0
            reference = "L. B. Lucy, Astron. J. 82, 1013 (1977)"
            shape = staticmethod(_f)
            shape_derivative = staticmethod(_df)

            @classmethod
            def normalisation(cls, dim):
                return {1: 5.0 / 4.0, 2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}[dim]
        ''',
    "tests/test_ext_probe.py": f'''
        from {PACKAGE}.components import ProbeDrag, ProbeLucy


        def test_term(sphframe_contracts):
            sphframe_contracts.check_metadata(ProbeDrag)
            sphframe_contracts.check_params_model(ProbeDrag, {{"gamma": 1.0}})
            sphframe_contracts.check_declared_fields(ProbeDrag, {{"gamma": 1.0}})


        def test_kernel(sphframe_contracts):
            sphframe_contracts.check_kernel(ProbeLucy)
        ''',
}

SCENARIO = """\
sphframe: 1
name: ext_probe
domain: {dim: 2, bounds: [[0.0, 1.0], [0.0, 1.0]]}
boundaries: [{name: periodic, axes: [x, y]}]
particles:
  - {initial_condition: {name: taylor_green_vortex, n_per_side: 20}}
kernel: {name: probe_lucy, h: 0.1}
equation_of_state: {name: tait, rho0: 1.0, c0: 10.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: probe_drag, gamma: 0.5}
integrator: {name: leapfrog}
run: {end_time: 1.0}
"""

CHECKS = f"""
from sphframe.registry import default_registry
from sphframe.testing import check_declared_fields, check_kernel, check_metadata, check_params_model
from {PACKAGE}.components import ProbeDrag, ProbeLucy
reg = default_registry()
assert not reg.problems, reg.problems
assert reg.get("term", "probe_drag") is ProbeDrag and ProbeDrag.distribution == "{DIST}"
assert reg.get("kernel", "probe_lucy") is ProbeLucy
check_metadata(ProbeDrag)
check_params_model(ProbeDrag, {{"gamma": 2.0}})
check_declared_fields(ProbeDrag, {{"gamma": 2.0}})
check_kernel(ProbeLucy)
print("checks passed")
"""


def _sphframe_command():
    script = pathlib.Path(sys.executable).parent / "sphframe"
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "from sphframe.cli import main; main()"]


def _pip(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "pip", *args, "--disable-pip-version-check"], capture_output=True,
                          text=True, timeout=timeout)


def _can_build_offline() -> bool:
    """setuptools in this environment can build a wheel without downloading anything."""
    if importlib.util.find_spec("setuptools") is None:
        return False
    version = tuple(int(p) for p in importlib.metadata.version("setuptools").split(".")[:2] if p.isdigit())
    return version >= (70, 1) or importlib.util.find_spec("wheel") is not None  # bdist_wheel built in since 70.1


NETWORK_ERRORS = ("NewConnectionError", "Network is unreachable", "Temporary failure in name resolution",
                  "Could not find a version that satisfies the requirement setuptools", "ProxyError",
                  "Max retries exceeded")


#: the folder the plugin is installed into (set by the ``installed`` fixture; on PYTHONPATH in _env())
TARGET: list[pathlib.Path] = []


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    src = tmp_path_factory.mktemp("ext_plugin") / DIST
    assert ROOT not in src.resolve().parents, "the plugin must be written outside the repository"
    for rel, text in FILES.items():
        p = src / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(textwrap.dedent(text).lstrip())
    target = tmp_path_factory.mktemp("ext_site")
    args = ["install", "--no-deps", "--target", str(target), str(src)]
    offline = _can_build_offline()
    if offline:
        args.insert(1, "--no-build-isolation")
    res = _pip(*args)
    if res.returncode != 0 and not offline and any(e in res.stdout + res.stderr for e in NETWORK_ERRORS):
        pytest.fail("building the plugin needs setuptools>=70.1 (the test extra installs it) or the package index")
    assert res.returncode == 0, res.stdout + res.stderr
    TARGET[:] = [target]
    where = subprocess.run([sys.executable, "-c", f"import {PACKAGE}, os; print(os.path.dirname({PACKAGE}.__file__))"],
                           capture_output=True, text=True, env=_env(), cwd=str(src.parent))
    assert where.returncode == 0 and pathlib.Path(where.stdout.strip()).resolve().parent == target.resolve(), \
        where.stdout + where.stderr
    try:
        yield src
    finally:
        TARGET[:] = []
        # the installed files and numba's on-disk cache of them (in the package's __pycache__) go with the folder
        shutil.rmtree(target, ignore_errors=True)
        shutil.rmtree(src / "build", ignore_errors=True)


def _env():
    env = dict(os.environ)
    env.pop("SPHFRAME_DISABLE_PLUGIN_AUTOLOAD", None)
    env.pop("SPHFRAME_BLOCK_PLUGINS", None)
    if TARGET:
        env["PYTHONPATH"] = os.pathsep.join([str(TARGET[0])] + [p for p in [env.get("PYTHONPATH")] if p])
    return env


def _run(cmd, cwd=None, timeout=600):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=_env(), cwd=cwd)


def test_sphframe_plugins_lists_it(installed):
    res = _run(_sphframe_command() + ["plugins"])
    assert res.returncode == 0, res.stdout + res.stderr
    lines = res.stdout.splitlines()
    assert f"{DIST} 0.3.1" in lines
    assert "    term:probe_drag" in lines and "    kernel:probe_lucy" in lines
    assert not any(ln.startswith("problem:") for ln in lines), res.stdout
    assert "warning" not in res.stderr, res.stderr


def test_a_scenario_naming_it_validates_and_runs(installed, tmp_path):
    scen = tmp_path / "ext_probe.yaml"
    scen.write_text(SCENARIO)
    res = _run(_sphframe_command() + ["validate", str(scen)])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "term:probe_drag" in res.stdout
    out = tmp_path / "ext_probe.nc"
    res = _run(_sphframe_command() + ["run", str(scen), "-o", str(out), "--max-steps", "3", "-q"])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "3 steps" in res.stdout
    import numpy as np
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert "term:probe_drag" in ds.attrs["compiled_terms"]
        assert np.isfinite(ds["v"].values).all() and np.isfinite(ds["rho"].values).all()


def test_sphframe_testing_checks_pass_on_it(installed):
    res = _run([sys.executable, "-c", CHECKS])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "checks passed" in res.stdout


def test_its_own_tests_pass_with_the_sphframe_contracts_fixture(installed):
    res = _run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], cwd=installed)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "2 passed" in res.stdout
