"""Fixtures of the fault-injection suite: one tiny scene and one finished run of it, made once per session."""
import shutil

import pytest

from faultkit import RUN_SETS, sph, tiny_text


@pytest.fixture(scope="session")
def tiny_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("faults")
    (d / "tiny.yaml").write_text(tiny_text())
    return d


@pytest.fixture(scope="session")
def base_run(tiny_dir):
    """A finished 4-frame run of the tiny scene."""
    out = tiny_dir / "base.nc"
    r = sph("run", tiny_dir / "tiny.yaml", "-o", out, "-q", *RUN_SETS)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture
def scene(tmp_path, tiny_dir):
    p = tmp_path / "tiny.yaml"
    shutil.copy(tiny_dir / "tiny.yaml", p)
    return p


@pytest.fixture
def run_copy(tmp_path, base_run):
    p = tmp_path / "run.nc"
    shutil.copy(base_run, p)
    return p
