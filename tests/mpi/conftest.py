"""Fixtures of the MPI tests (every test module skips itself without mpi4py; the test extra installs it)."""
import pytest
from mpitools import SCENARIOS, serial


@pytest.fixture(scope="session")
def tg_file(tmp_path_factory):
    """A small Taylor-Green scenario (20 x 20 particles, periodic in x and y)."""
    text = (SCENARIOS / "taylor_green_2d.yaml").read_text()
    p = tmp_path_factory.mktemp("mpi") / "tg.yaml"
    p.write_text(text.replace("n_per_side: 50", "n_per_side: 20").replace("h: 0.02", "h: 0.05"))
    return p


@pytest.fixture(scope="session")
def serial_tg(tg_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "tg1.nc"
    serial(tg_file, out)
    return out
