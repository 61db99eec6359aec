import os
import pathlib
import subprocess
import sys
import warnings

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

# Compiled by the warm-up below: the two scenes most tests build (the tg_small fixture's Taylor-Green and
# the seed's drop in miniature), a few steps each, so that sphframe's shared numba functions (list build,
# integrator updates, guard, kernels, EOS) and the two most used fused loops are in the on-disk caches.
_WARM_UP = f"""
from sphframe.scenario.build import build_from_file
S = {str(SCENARIOS)!r}
build_from_file(S + "/taylor_green_2d.yaml", ["particles.0.initial_condition.n_per_side=20", "kernel.h=0.05"]
                ).run(max_steps=3)
build_from_file(S + "/drop_formation.yaml", ["particles.0.initial_condition.n_per_side=16",
                "particles.0.initial_condition.side=11.25"]).run(max_steps=3, end_time=1e9)
"""


@pytest.fixture
def bench():
    """A script of benchmarks/ loaded as a module: ``bench("cylinder_channel_2d_profile").load_sph(...)``."""
    import importlib.util

    def load(name):
        spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    return load


def pytest_configure(config):
    """With pytest-xdist (``-n auto``): compile the shared functions once, before the workers start.

    The workers share the on-disk caches (``SPHFRAME_CACHE_DIR`` and numba's), as concurrent runs of
    sphframe do: a generated module is written atomically, and numba writes its cache files atomically.
    What stays unsafe is two processes adding *different* signatures of one cached function at the same
    moment: both pick the same data file name, and one index can end up naming the other's data.  With a
    cold cache every worker starts by compiling the same helpers, so they are compiled here first, in one
    process (it costs the time the first worker would have spent on them anyway).
    """
    if getattr(config, "workerinput", None) is not None:
        return  # a worker: the controller did it
    if not getattr(config.option, "numprocesses", None) or getattr(config.option, "dist", "no") == "no":
        return
    r = subprocess.run([sys.executable, "-c", _WARM_UP], capture_output=True, text=True, env=dict(os.environ))
    if r.returncode != 0:  # the tests report the problem itself; here only the warm-up is lost
        warnings.warn(f"sphframe test warm-up failed ({r.returncode}): {r.stderr[-2000:]}")


@pytest.fixture(autouse=True)
def _one_numba_thread_unless_asked():
    """Every test starts with numba on one thread; the previous count is restored after it.

    A run still picks its own count (``Simulation.threads()``: all of numba's pool from 4 000 particles,
    ``run.threads`` where given), so large scenes run threaded as they do for a user.  What this changes
    is code that runs on *numba's current* count: the test harness (``evaluate_op`` with ``form=None``)
    and a direct ``Simulation.evaluate()``.  On several threads those compile the threaded symmetric
    variant ``_loop_k_symb`` of every loop they meet, which costs about 4 s of CPU more per loop than the
    serial one (measured: 5.2 against 0.6 s for ``pressure_gradient``, cold caches); the contract tests
    meet a hundred loops.  The threaded variants are tested on their own, against the serial form
    (``tests/unit/test_threaded_symmetric.py``, ``test_symmetric_pairs.py``, ``form=`` given)."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


@pytest.fixture
def tg_small(tmp_path):
    """A small, fast Taylor-Green scenario file (20 x 20 particles)."""
    text = (SCENARIOS / "taylor_green_2d.yaml").read_text()
    p = tmp_path / "tg.yaml"
    p.write_text(text.replace("n_per_side: 50", "n_per_side: 20").replace("h: 0.02", "h: 0.05"))
    return p
