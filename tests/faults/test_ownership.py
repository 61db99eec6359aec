"""Output ownership and never-overwrite (issue 15, items 1 and 2)."""
import json
import os
import platform

import netCDF4

from sphframe.output.lock import OutputLock, lock_path

from faultkit import RUN_SETS, assert_clean, cli, digest, sph


def test_a_second_writer_is_refused_naming_the_holder(scene, tmp_path):
    out = tmp_path / "same.nc"
    with OutputLock(str(out)):  # this test process is the first writer
        r = cli("run", scene, "-o", out, "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert f"pid {os.getpid()}" in r.stderr and platform.node() in r.stderr and "since" in r.stderr
    assert not out.exists()  # the refused run wrote nothing


def test_a_restart_of_a_running_run_is_refused(scene, run_copy):
    before = digest(run_copy)
    with OutputLock(str(run_copy)):
        r = cli("run", scene, "--restart", run_copy, "-q", *RUN_SETS)
        assert_clean(r, 2)
        assert "being written" in r.stderr and f"pid {os.getpid()}" in r.stderr
        # ... also when the restart writes elsewhere: the source is still being written
        r = cli("run", scene, "--restart", run_copy, "-o", run_copy.parent / "other.nc", "-q", *RUN_SETS)
        assert_clean(r, 2)
        assert "still being written" in r.stderr
    assert digest(run_copy) == before


def test_a_stale_lock_of_a_killed_run_is_taken_over(scene, tmp_path):
    out = tmp_path / "stale.nc"
    # the sidecar of a run killed by SIGKILL: the file stays, the flock died with the process
    dead = 2 ** 22 + 12345
    with open(lock_path(str(out)), "w") as fh:
        json.dump({"host": platform.node(), "pid": dead, "since": "2020-01-01T00:00:00+00:00"}, fh)
    r = cli("run", scene, "-o", out, "-q", *RUN_SETS)
    assert_clean(r, 0)
    assert "stale lock" in r.stderr and str(dead) in r.stderr
    assert not os.path.exists(lock_path(str(out)))  # released at the end
    with netCDF4.Dataset(out) as d:
        assert d.status == "complete" and d.writer_host == platform.node() and int(d.writer_pid) > 0


def test_an_existing_output_is_refused_unless_overwrite(scene, run_copy):
    before = digest(run_copy)
    r = cli("run", scene, "-o", run_copy, "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert "already exists" in r.stderr and "--overwrite" in r.stderr
    assert digest(run_copy) == before
    r = cli("run", scene, "-o", run_copy, "-q", "--overwrite", *RUN_SETS)
    assert_clean(r, 0)


def test_an_output_that_is_an_input_is_always_refused(scene, run_copy, tmp_path):
    # the scenario file itself, through a hard link (another name, the same inode)
    os.link(scene, tmp_path / "alias.nc")
    text = scene.read_text()
    r = cli("run", scene, "-o", tmp_path / "alias.nc", "--overwrite", "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert "scenario file itself" in r.stderr
    assert scene.read_text() == text
    # an extends base
    child = tmp_path / "child.yaml"
    child.write_text("extends: tiny.yaml\nname: child\n")
    r = cli("run", child, "-o", scene, "--overwrite", "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert "extends" in r.stderr and scene.read_text() == text
    # a from_netcdf input named as the output path of the scene that reads it
    before = digest(run_copy)
    reader = tmp_path / "reader.yaml"
    reader.write_text(text.replace("initial_condition: {name: taylor_green_vortex, n_per_side: 12, U: 1.0, density: 1.0}",
                                   f"initial_condition: {{name: from_netcdf, path: {run_copy}}}")
                      .replace("path: taylor_green_2d.nc", f"path: {run_copy}"))
    r = cli("run", reader, "--overwrite", "-q", "--set", "run.end_time=0.03")
    assert_clean(r, 2)
    assert "input of the scene" in r.stderr
    assert digest(run_copy) == before
    # a restart source written to another file that is ... the scenario
    r = cli("run", scene, "--restart", run_copy, "-o", scene, "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert scene.read_text() == text and digest(run_copy) == before


def test_a_restart_of_a_finished_run_is_a_no_op(scene, run_copy):
    before = digest(run_copy)
    r = cli("run", scene, "--restart", run_copy, "-q", *RUN_SETS)
    assert_clean(r, 0)
    assert "nothing to do" in r.stdout
    assert digest(run_copy) == before


def test_a_restart_appends_history_and_adds_its_statistics(scene, run_copy):
    with netCDF4.Dataset(run_copy) as d:
        steps0, hist0 = int(d.run_steps), d.history
    r = cli("run", scene, "--restart", run_copy, "-q", "--set", "run.end_time=0.05", "--set", "output={every: 0.01}")
    assert_clean(r, 0)
    with netCDF4.Dataset(run_copy) as d:
        assert d.history.startswith(hist0) and d.history.count("\n") >= 2
        assert "restarted from frame 3" in d.history  # (the command is pytest's here: run in-process)
        assert int(d.run_steps) > steps0  # the restart's steps are added to the run's, not put in their place
        assert d.status == "complete" and len(d.dimensions["time"]) == 6
