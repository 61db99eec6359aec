"""Bit-for-bit restart with time-based output (``output.every``) as well as step-based output, for each
integrator and with wall particles, killed (SIGKILL) at several moments (issue 15, item 4).

The output schedule is exact: frame k is due at k * every, computed from the integer k, so a restart
(which recomputes k from the restored time) clips the same steps to the same output times.  Before
this, the schedule accumulated ``next_out += every`` and a restart recomputed it as (k + 1) * every,
which differ in the last bits: time was off by 3.6e-14 on every frame after a restart.

The tiny scene (12 x 12 Taylor-Green) keeps each case to three short runs; the uninterrupted run of a
combination is made once and shared by its kill moments.  Heavier combinations are marked slow.
"""
import pathlib
import signal
import subprocess
import sys

import netCDF4
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

from test_restart import _KILL_DRIVER  # noqa: E402  (the same SIGKILL-after-frame-k driver)

OUTPUTS = {"every": ["--set", "output={every: 0.003}", "--set", "run.end_time=0.03"],
           "every_steps": ["--set", "output={every_steps: 4}", "--set", "run.end_time=0.04"]}
INTEGRATORS = {"leapfrog": [],
               "rk4": ["--set", "integrator={name: runge_kutta, method: rk4, dt: {cfl: 0.25}}"],
               "ssprk3": ["--set", "integrator={name: runge_kutta, method: ssprk3, dt: {cfl: 0.25}}"],
               "predictor_corrector": ["--set", "integrator={name: predictor_corrector, dt: {cfl: 0.25}}"]}


def _scene(tmp):
    p = tmp / "tiny.yaml"
    if not p.exists():
        text = (ROOT / "scenarios" / "taylor_green_2d.yaml").read_text()
        p.write_text(text.replace("n_per_side: 50", "n_per_side: 12").replace("h: 0.02", "h: 0.0833333"))
    return p


def _run(args):
    return subprocess.run([sys.executable, "-m", "sphframe.cli", "run", *map(str, args)], capture_output=True,
                          text=True, timeout=600)


_FULL = {}


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("restart_schedule")


def _full(work, scen, key, sets):
    if key not in _FULL:
        out = work / f"full_{key}.nc"
        r = _run([scen, "-o", out, "-q", *sets])
        assert r.returncode == 0, r.stderr
        _FULL[key] = out
    return _FULL[key]


def _kill_restart_compare(work, scen, key, sets, where):
    full = _full(work, scen, key, sets)
    with netCDF4.Dataset(full) as d:
        n_full = len(d.dimensions["time"])
    assert n_full >= 6
    # "late" and "last" restart from frames whose time k * every differs from the accumulated sum of
    # k everys (0.003: k = 6..11), so the old accumulating schedule fails there (verified)
    kill_after = {"first": 1, "middle": n_full // 2, "late": n_full - 3, "last": n_full - 1}[where]
    killed = work / f"killed_{key}_{where}.nc"
    proc = subprocess.run([sys.executable, "-c", _KILL_DRIVER.format(kill_after=kill_after), "run", str(scen), "-o",
                           str(killed), "-q", *sets], capture_output=True, text=True, timeout=600)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    r = _run([scen, "--restart", killed, "-q", *sets])
    assert r.returncode == 0, r.stderr
    with netCDF4.Dataset(full) as a, netCDF4.Dataset(killed) as b:
        assert len(a.dimensions["time"]) == len(b.dimensions["time"])
        for f in ("time", "step", "dt", "x", "v", "rho"):
            np.testing.assert_array_equal(a[f][:], b[f][:], err_msg=f)
        assert b.status == "complete"


@pytest.mark.parametrize("integ", ["leapfrog", "rk4"])
@pytest.mark.parametrize("output", ["every", "every_steps"])
def test_sigkill_late_in_the_run_then_restart_is_bit_for_bit(work, integ, output):
    _kill_restart_compare(work, _scene(work), f"{output}_{integ}", OUTPUTS[output] + INTEGRATORS[integ], "late")


@pytest.mark.parametrize("where", ["first", "last"])
def test_sigkill_early_and_late_with_time_based_output(work, where):
    _kill_restart_compare(work, _scene(work), "every_leapfrog", OUTPUTS["every"], where)


@pytest.mark.slow
@pytest.mark.parametrize("where", ["first", "middle", "late", "last"])
@pytest.mark.parametrize("integ", ["ssprk3", "predictor_corrector", "rk4"])
@pytest.mark.parametrize("output", ["every", "every_steps"])
def test_sigkill_every_combination(work, integ, output, where):
    _kill_restart_compare(work, _scene(work), f"{output}_{integ}", OUTPUTS[output] + INTEGRATORS[integ], where)


def test_time_based_output_with_walls_is_bit_for_bit(work):
    scen = ROOT / "scenarios" / "poiseuille_2d.yaml"
    sets = ["--set", "output={every: 0.0005}", "--set", "run.end_time=0.004"]
    _kill_restart_compare(work, scen, "walls_every", sets, "late")


def test_output_times_are_exact_multiples(work):
    full = _full(work, _scene(work), "every_leapfrog", OUTPUTS["every"] + INTEGRATORS["leapfrog"])
    with netCDF4.Dataset(full) as d:
        t = d["time"][:].data
    k = np.arange(len(t))
    # every output time is within an ulp or two of k * every (the step that lands on it is clipped to it)
    np.testing.assert_allclose(t, k * 0.003, rtol=0, atol=4 * np.spacing(0.03))
