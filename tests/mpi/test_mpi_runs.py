"""One run on 2 (CI) and 3 or 4 (slow) MPI ranks against the serial run: trajectories, conservation,
restart on another rank count, a rank killed, the guard.

The parallel run keeps each rank's particles and ghosts in global-id order, so every particle sums its
neighbours in the serial order: the runs agree bit for bit (the tests allow the issue's 1e-10).
"""
import os
import signal
import subprocess
import time

import numpy as np
import pytest

pytest.importorskip("mpi4py", reason="the MPI tests need mpi4py and an MPI (pip install -e '.[test]' brings both)")

from mpitools import HERE, SCENARIOS, assert_bitwise_same_run, assert_same_run, cli, env, frames, run, serial, sphframe_cmd  # noqa: E402

DROP = ["particles.0.initial_condition.n_per_side=14", "particles.0.initial_condition.side=9.75"]


@pytest.fixture(scope="module")
def mpi_tg(tg_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("mpi2") / "tg2.nc"
    run(2, "run", tg_file, "-o", out, *cli())
    return out


def test_taylor_green_two_ranks_matches_serial(serial_tg, mpi_tg):
    assert_same_run(serial_tg, mpi_tg)
    assert_bitwise_same_run(serial_tg, mpi_tg)  # the design's claim: bit for bit, not only to 1e-10
    _, attrs = frames(mpi_tg)
    assert attrs["mpi_ranks"] == 2 and attrs["status"] == "complete"
    assert attrs["mpi_halo_messages"] > 0


def test_conservation_across_migrations(serial_tg, mpi_tg):
    d, attrs = frames(mpi_tg)
    s, _ = frames(serial_tg)
    assert attrs["mpi_migrations"] >= 2  # particles changed rank during the run
    n = s["x"].shape[1]
    assert d["x"].shape == (5, n, 2) and np.array_equal(d["particle"], np.arange(n))
    assert np.all(np.isfinite(d["x"])) and np.all(d["frame_complete"] == 1)
    mass = d["m"].sum(axis=-1) if d["m"].ndim == 2 else np.full(5, d["m"].sum())
    np.testing.assert_allclose(mass, s["m"].sum(), rtol=1e-14)
    m = d["m"] if d["m"].ndim == 2 else d["m"][None, :]
    p = (m[..., None] * d["v"]).sum(axis=1)  # periodic Taylor-Green: total momentum stays zero
    scale = (m[..., None] * np.abs(d["v"])).sum(axis=1).max()
    assert np.abs(p).max() < 1e-12 * scale
    e = 0.5 * (m * (d["v"] ** 2).sum(axis=-1)).sum(axis=1)
    es = 0.5 * ((s["m"] if s["m"].ndim == 2 else s["m"][None, :]) * (s["v"] ** 2).sum(axis=-1)).sum(axis=1)
    np.testing.assert_allclose(e, es, rtol=1e-12)
    assert e[-1] < e[0]  # viscous decay, not a frozen copy


@pytest.mark.parametrize("ranks", [2, pytest.param(3, marks=pytest.mark.slow), pytest.param(4, marks=pytest.mark.slow)])
def test_drop_formation_matches_serial(ranks, tmp_path):
    """Two cut-offs (kernel support 3 and the vdW cohesion range 6) and an energy equation."""
    a, b = tmp_path / "d1.nc", tmp_path / "d2.nc"
    serial(SCENARIOS / "drop_formation.yaml", a, sets=DROP)
    run(ranks, "run", SCENARIOS / "drop_formation.yaml", "-o", b, *cli(sets=DROP))
    assert_same_run(a, b)
    d, attrs = frames(b)
    assert attrs["mpi_halo_width"] >= 6.0  # the cohesion range, not only the kernel's
    assert np.ptp(d["U"][-1]) > 0


def test_poiseuille_walls_matches_serial(tmp_path):
    """No-slip walls split across ranks (the slabs are cut along y, across the walls)."""
    a, b = tmp_path / "p1.nc", tmp_path / "p2.nc"
    serial(SCENARIOS / "poiseuille_2d.yaml", a)
    run(2, "run", SCENARIOS / "poiseuille_2d.yaml", "-o", b, *cli())
    assert_same_run(a, b)
    d, attrs = frames(b)
    assert attrs["mpi_decomposition"] == "slabs along axis 1"
    assert np.abs(d["v"][-1, :, 0]).max() > 0  # the body force has started the flow


def test_3d_periodic_axis_matches_serial(tmp_path):
    a, b = tmp_path / "r1.nc", tmp_path / "r2.nc"
    serial(HERE / "rotating_column_3d.yaml", a)
    run(2, "run", HERE / "rotating_column_3d.yaml", "-o", b, *cli())
    assert_same_run(a, b)
    _, attrs = frames(b)
    assert attrs["mpi_decomposition"] == "slabs along axis 2" and attrs["mpi_migrations"] >= 1


@pytest.mark.parametrize("first,second", [(1, 2), pytest.param(2, 3, marks=pytest.mark.slow)])
def test_restart_on_another_rank_count(first, second, tg_file, serial_tg, tmp_path):
    out = tmp_path / "tg.nc"
    if first == 1:
        serial(tg_file, out, max_steps=50)
    else:
        run(first, "run", tg_file, "-o", out, *cli(50))
    assert frames(out)[0]["x"].shape[0] == 3
    run(second, "run", tg_file, "--restart", out, *cli(50))
    assert_same_run(serial_tg, out)


def test_guard_stops_every_rank_naming_the_global_id(tg_file, tmp_path):
    from sphframe.errors import SimulationError

    bad = ["integrator.dt.fixed=0.02"]
    with pytest.raises(SimulationError) as exc:
        serial(tg_file, tmp_path / "g1.nc", max_steps=200, sets=bad)
    line1 = [f"error: the run failed at {exc.value}"]
    p2 = run(2, "run", tg_file, "-o", tmp_path / "g2.nc", *cli(200, bad), check=False, timeout=120)
    assert p2.returncode == 3, p2.stderr[-2000:]
    line2 = [s for s in p2.stderr.splitlines() if s.startswith("error: the run failed at")]
    assert len(line2) == 1, p2.stderr  # one voice, not one per rank
    assert "global particle id" in line2[0]
    assert line2[0].split(" (global particle id")[0] == line1[0]  # same step, check, particle
    _, attrs = frames(tmp_path / "g2.nc")
    assert attrs["status"].startswith("failed")


def _rank_pid(parent, rank, deadline):
    import psutil

    while time.time() < deadline:
        for c in psutil.Process(parent).children(recursive=True):
            try:
                if "sphframe" in " ".join(c.cmdline()) and c.environ().get("PMI_RANK",
                                                                            c.environ().get("OMPI_COMM_WORLD_RANK")) == str(rank):
                    return c.pid
            except (psutil.NoSuchProcess, psutil.AccessDenied):
                continue
        time.sleep(0.2)
    return None


def _complete_frames(path):
    import netCDF4

    try:
        with netCDF4.Dataset(path) as ds:
            return int(np.sum(np.asarray(ds["frame_complete"][:]) == 1))
    except (OSError, IndexError, KeyError):
        return 0


def test_killed_rank_ends_the_run_without_a_hang(tg_file, tmp_path):
    out = tmp_path / "k.nc"
    cmd = sphframe_cmd(2, "run", tg_file, "-o", out, *cli(10 ** 6, ["run.end_time=1000", "output.every_steps=5"]))
    e = env()
    e["HDF5_USE_FILE_LOCKING"] = "FALSE"
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)
    try:
        deadline = time.time() + 120
        pid = _rank_pid(p.pid, 1, deadline)
        assert pid is not None, "rank 1 not found"
        while _complete_frames(out) < 3 and time.time() < deadline and p.poll() is None:
            time.sleep(0.3)
        assert p.poll() is None, p.communicate()
        os.kill(pid, signal.SIGKILL)
        o, err = p.communicate(timeout=60)  # no hang: mpiexec ends the job
        err = o + err  # MPICH's Hydra reports on stdout
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode != 0
    assert "signal 9" in err.lower() or "killed" in err.lower(), err[-2000:]  # the launcher names the signal
    d, _ = frames(out)
    good = d["frame_complete"] == 1
    assert good.sum() >= 3 and np.all(np.isfinite(d["x"][good]))


def test_global_host_operation_is_refused_clearly(tmp_path):
    """The thermostat rescales by the mean temperature of all particles after each step: not supported
    on several ranks, refused as a scenario mistake (exit 2, one paragraph naming it), no file written."""
    text = (SCENARIOS / "drop_formation.yaml").read_text()
    scen = tmp_path / "thermo.yaml"
    scen.write_text(text.replace("terms:\n", "terms:\n  - {name: thermostat, temperature: 0.2}\n", 1))
    p = run(2, "run", scen, "-o", tmp_path / "t.nc", *cli(5, DROP), check=False, timeout=120)
    assert p.returncode == 2, p.stderr[-2000:]
    assert "'thermostat'" in p.stderr and "terms" in p.stderr and "Traceback" not in p.stderr
    assert p.stderr.count("'thermostat'") == 1  # rank 0 alone speaks
    assert not (tmp_path / "t.nc").exists()


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [3, 4])
def test_taylor_green_more_ranks_matches_serial(ranks, tg_file, serial_tg, tmp_path):
    out = tmp_path / f"tg{ranks}.nc"
    run(ranks, "run", tg_file, "-o", out, *cli())
    assert_same_run(serial_tg, out)
    assert frames(out)[1]["mpi_migrations"] >= 1


@pytest.fixture(scope="module")
def moving_block(tmp_path_factory):
    """The moving block serially and on 2 ranks, 150 steps: the two files and the serial run's list builds
    in its time loop (the first is built by ``initialise``, before the loop)."""
    tmp = tmp_path_factory.mktemp("block")
    a, b = tmp / "b1.nc", tmp / "b2.nc"
    res = serial(HERE / "moving_block_2d.yaml", a, max_steps=150)
    run(2, "run", HERE / "moving_block_2d.yaml", "-o", b, *cli(150))
    return a, b, res.simulation.list_builds - 1


def test_load_balance_follows_a_moving_block(moving_block):
    """The block drifts out of rank 0's slab: the imbalance passes 10 %, the slabs are refitted, and the
    run is still the serial one, with every particle kept."""
    a, b, _ = moving_block
    assert_same_run(a, b)
    d, attrs = frames(b)
    assert attrs["mpi_rebalances"] >= 1 and attrs["mpi_migrations"] >= attrs["mpi_rebalances"]
    # at the last migration every rank owned at most 10 % over the mean (without rebalancing: 0.65 N by the end)
    assert attrs["mpi_max_owned"] <= 1.1 * d["x"].shape[1] / 2
    assert np.all(np.isfinite(d["x"])) and d["x"][-1, :, 0].mean() > d["x"][0, :, 0].mean() + 0.1


def test_ranks_evaluate_the_serial_pairs_and_no_more_list_builds(tg_file, serial_tg, mpi_tg, tmp_path):
    """The ghosts' rows of the neighbour lists are empty (their rates are never used), so the pairs in the
    lists of the 2-rank run are the serial ones (up to the skin shells of lists built at other steps: 10 %
    of the pairs here are ghost rows' otherwise); and the migrations come at the steps whose evaluation
    rebuilds a list anyway, so a rank builds its lists as often as the serial run does in its loop (the
    prediction errs early: a rank's builds come one step before the serial ones, so one more can fall in the
    100 steps; without the alignment a migration's rebuild came on top: 13 against 8 here)."""
    _, a1 = frames(serial_tg)
    _, a2 = frames(mpi_tg)
    assert abs(a2["run_pair_interactions"] / a1["run_pair_interactions"] - 1.0) < 0.01
    res = serial(tg_file, tmp_path / "again.nc")  # the serial run of the fixture, for its list builds
    in_loop = res.simulation.list_builds - 1  # the first list is built by ``initialise``, before the loop
    assert a2["mpi_migrations"] >= 2 and 1 <= a2["mpi_max_list_builds"] <= in_loop + 1, (a2["mpi_max_list_builds"], in_loop)


def test_ranks_reuse_their_lists_as_the_serial_run(moving_block, tmp_path, monkeypatch):
    """The block moves as a whole, so the particles' relative displacements stay far below the skin long
    after the classic rule (the largest displacement) asks for a new list: the serial run's relative test
    (sphframe/neighbours/validity.py) builds 3 lists in these 150 steps, the classic rule 15.  The ranks
    run the same test on their owned and ghost rows and migrate together when one of them fails: at most
    one build more than serial (the step-top prediction may come a step early; this case: as many), far
    fewer than the classic rule (before: as many as it, one per migration), and every migration comes
    with a build; the trajectories are the serial ones bit for bit."""
    from sphframe.simulation import Simulation

    a, b, relative = moving_block
    monkeypatch.setattr(Simulation, "RELATIVE_LIST_TEST", False)
    classic = serial(HERE / "moving_block_2d.yaml", tmp_path / "c.nc", max_steps=150).simulation.list_builds - 1
    assert classic >= 3 * relative >= 3, (classic, relative)  # the case exercises the relative test
    _, attrs = frames(b)
    builds = attrs["mpi_max_list_builds"]
    assert 1 <= builds <= relative + 1, (builds, relative, classic)
    assert 1 <= attrs["mpi_migrations"] <= builds
    assert_bitwise_same_run(a, b)
