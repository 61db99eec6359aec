"""``sphframe study --ranks 2``: each case an MPI job of its own, its metric from the file's last frame,
equal to the in-process case (one case: the fast test; the CLI with Dask is in docs/scaling.md) (the runs are bit for bit the serial one)."""
import numpy as np
import pytest

pytest.importorskip("mpi4py", reason="the MPI tests need mpi4py and an MPI (pip install -e '.[test]' brings both)")

from mpitools import env  # noqa: E402


def test_study_case_on_two_ranks_matches_the_in_process_case(tg_file, monkeypatch):
    from sphframe.study import parse_vary, run_study

    # the cache only: the launcher gives each rank NUMBA_NUM_THREADS=1 itself, and changing NUMBA_NUM_THREADS
    # in this process would make numba's next compile here refuse its launched pool (RuntimeError)
    monkeypatch.setenv("SPHFRAME_CACHE_DIR", env()["SPHFRAME_CACHE_DIR"])
    varies = [parse_vary("integrator.dt.cfl=0.3")]
    a = run_study(str(tg_file), varies, max_steps=30, metric="taylor_green", use_dask=False)
    b = run_study(str(tg_file), varies, max_steps=30, metric="taylor_green", use_dask=False, ranks=2)
    assert b.attrs["ranks_per_case"] == 2 and b.attrs["failed_cases"] == 0, b["error"].values
    for name in ("decay_error", "l1_error", "l1_vector_error", "steps", "sim_time", "n_particles"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert np.all(b["loop_time"].values > 0) and np.all(a["decay_error"].values != 0)
    assert a["sim_time"].values[0, 0] > 0 and b["steps"].values[0, 0] == 30


def test_study_ranks_without_a_launcher_is_one_clear_error(tg_file, monkeypatch):
    from sphframe.errors import ScenarioError
    from sphframe.parallel import study as ps
    from sphframe.study import parse_vary, run_study

    monkeypatch.setattr(ps, "find_mpiexec", lambda: None)
    with pytest.raises(ScenarioError, match="--ranks needs an MPI launcher"):
        run_study(str(tg_file), [parse_vary("integrator.dt.cfl=0.25")], max_steps=2, use_dask=False, ranks=2)


def test_study_ranks_with_a_step_by_step_metric_is_one_clear_error(monkeypatch):
    """The dam-break front metric records the front after every step in the run's own process, which
    an MPI job is not: refused before any case (it used to fail every case with a TypeError)."""
    import pathlib

    from sphframe.errors import ScenarioError
    from sphframe.parallel import study as ps
    from sphframe.study import parse_vary, run_study

    monkeypatch.setattr(ps, "find_mpiexec", lambda: "/bin/true")
    scene = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "dam_break_2d.yaml"
    with pytest.raises(ScenarioError, match="dam_break_front") as e:
        run_study(str(scene), [parse_vary("integrator.dt.cfl=0.25")], max_steps=2, use_dask=False, ranks=2,
                  metric="dam_break_front")
    assert e.value.path == "--ranks"
