"""Helpers of the MPI tests (tests/mpi): run ``python -m sphframe`` serially and under ``mpiexec -n N`` (oversubscribed)."""
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCENARIOS = ROOT / "scenarios"

def mpiexec() -> str:
    """The mpiexec beside this Python (the mpich wheel's), else the one on PATH."""
    here = pathlib.Path(sys.executable).parent / "mpiexec"
    exe = str(here) if here.exists() else shutil.which("mpiexec")
    if exe is None:
        pytest.fail("mpi4py is installed but no mpiexec was found (pip install mpich)")
    return exe


def oversubscribe_flags(exe) -> list[str]:
    """Flags that let N ranks share fewer cores: Open MPI refuses without --oversubscribe; MPICH's Hydra
    needs none."""
    out = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    return ["--oversubscribe"] if "Open MPI" in out or "OpenRTE" in out else []


def env():
    e = dict(os.environ)
    e["NUMBA_NUM_THREADS"] = "1"
    e.setdefault("SPHFRAME_CACHE_DIR", str(ROOT / ".sphframe_cache"))
    return e


def sphframe_cmd(ranks: int, *args) -> list[str]:
    cmd = [sys.executable, "-m", "sphframe", *map(str, args)]
    if ranks > 1:
        exe = mpiexec()
        cmd = [exe, *oversubscribe_flags(exe), "-n", str(ranks), *cmd]
    return cmd


def run(ranks: int, *args, timeout=240, check=True):
    """``sphframe ARGS`` on ``ranks`` ranks (1: no mpiexec); the CompletedProcess."""
    p = subprocess.run(sphframe_cmd(ranks, *args), capture_output=True, text=True, env=env(), timeout=timeout)
    if check and p.returncode != 0:
        pytest.fail(f"sphframe {' '.join(map(str, args))} on {ranks} rank(s) exited {p.returncode}:\n"
                    f"{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


def frames(path):
    """Every variable of a run file as numpy arrays, and its attributes."""
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        data = {k: np.asarray(ds[k][:]) for k in ds.variables}
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
    return data, attrs


def assert_same_run(a, b, rtol=1e-10):
    """Every float variable of two run files agrees to ``rtol`` relative to its largest magnitude."""
    da, _ = frames(a)
    db, _ = frames(b)
    assert sorted(da) == sorted(db)
    for k in da:
        x, y = da[k], db[k]
        assert x.shape == y.shape, (k, x.shape, y.shape)
        if x.dtype.kind == "f":
            scale = max(float(np.nanmax(np.abs(x))) if x.size else 0.0, 1e-300)
            err = float(np.nanmax(np.abs(x - y))) if x.size else 0.0
            assert err <= rtol * scale, f"{k}: max difference {err:.3g} > {rtol:g} x {scale:.3g}"
        else:
            np.testing.assert_array_equal(x, y, err_msg=k)


#: a frame every 25 steps
FRAMES = ["output.every=null", "output.every_steps=25"]


def cli(max_steps=100, sets=()):
    """The command-line options of a run of ``max_steps`` steps with a frame every 25 (and ``sets``)."""
    out = ["--max-steps", str(max_steps), "-q"]
    for s in [*FRAMES, *sets]:
        out += ["--set", s]
    return out


def serial(path, out, max_steps=100, sets=(), restart=None):
    """The serial run in this process (no interpreter start-up; what ``sphframe run`` does)."""
    from sphframe.runner import run_scenario

    return run_scenario(str(path), output=str(out), overrides=[*FRAMES, *sets], max_steps=max_steps,
                        restart=None if restart is None else str(restart))


def assert_bitwise_same_run(a, b):
    """Every variable of two run files is bit for bit the same (NaN where NaN)."""
    da, _ = frames(a)
    db, _ = frames(b)
    assert sorted(da) == sorted(db)
    for k in da:
        x, y = da[k], db[k]
        assert x.shape == y.shape, (k, x.shape, y.shape)
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f"{k} differs (max {np.nanmax(np.abs(x - y))!r})"


def run_or_kill(ranks: int, *args, timeout=120):
    """``sphframe ARGS`` on ``ranks`` ranks in a session of its own; past ``timeout`` seconds the whole
    job (mpiexec and every rank) is killed and the test fails as a hang, so a hang never blocks CI."""
    import signal

    p = subprocess.Popen(sphframe_cmd(ranks, *args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=env(), start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        pytest.fail(f"sphframe {' '.join(map(str, args))} on {ranks} ranks hung: killed after {timeout} s\n"
                    f"{out[-2000:]}\n{err[-2000:]}")
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)
