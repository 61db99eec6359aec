"""A restart validates the file before it writes anything (issue 15, item 3)."""
import os

import netCDF4
import numpy as np

from faultkit import RUN_SETS, assert_clean, cli, digest, sph
from sphframe.output.reader import open_run


def _frames(path):
    with netCDF4.Dataset(path) as d:
        return d["time"][:].data.copy(), d["x"][:].data.copy()


def _record_bytes(path):
    with netCDF4.Dataset(path) as d:
        n = 0
        for v in d.variables.values():
            if v.dimensions[:1] == ("time",):
                n += -(-int(np.prod(v.shape[1:])) * v.dtype.itemsize // 4) * 4
        return n


def test_a_file_truncated_to_half_is_refused_or_continued_never_misread(scene, run_copy):
    t_full, x_full = _frames(run_copy)
    with open(run_copy, "r+b") as fh:
        fh.truncate(os.path.getsize(run_copy) // 2)
    r = cli("analyze", run_copy)
    assert r.returncode in (0, 2) and "Traceback" not in r.stderr
    r = cli("run", scene, "--restart", run_copy, "-q", *RUN_SETS)
    assert r.returncode in (0, 2) and "Traceback" not in r.stderr, r.stderr
    if r.returncode == 0:
        t, x = _frames(run_copy)
        assert np.all(np.diff(t) > 0)
        np.testing.assert_array_equal(x[0], x_full[0])


def test_a_truncated_file_restarts_from_its_last_complete_frame_inside_the_file(scene, run_copy):
    t_full, x_full = _frames(run_copy)
    size = os.path.getsize(run_copy)
    with open(run_copy, "r+b") as fh:  # cut through the middle of the second-last record
        fh.truncate(size - int(1.5 * _record_bytes(run_copy)))
    # readers see only the frames wholly inside the file, never a zero-filled record
    r = cli("analyze", run_copy)
    assert_clean(r, 0)
    ds = open_run(run_copy)
    kept = ds.sizes["time"]
    assert kept == len(t_full) - 2
    np.testing.assert_array_equal(ds["x"].values, x_full[:kept])
    assert ds.attrs["incomplete_frames_skipped"] == len(t_full) - kept
    ds.close()
    r = cli("run", scene, "--restart", run_copy, "-q", *RUN_SETS)
    assert_clean(r, 0)
    assert f"restarted from frame {kept - 1}" in netCDF4.Dataset(run_copy).history
    t, x = _frames(run_copy)
    np.testing.assert_array_equal(x[:kept], x_full[:kept])  # nothing that was good was overwritten
    assert np.all(np.diff(t) > 0) and len(t) == len(t_full)


def test_a_foreign_netcdf_is_a_clear_error(scene, tmp_path):
    foreign = tmp_path / "foreign.nc"
    with netCDF4.Dataset(foreign, "w") as d:
        d.createDimension("time", None)
        d.createVariable("time", "f8", ("time",))[0] = 1.0
    before = digest(foreign)
    r = cli("run", scene, "--restart", foreign, "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert "not a sphframe run file" in r.stderr and "'particle'" in r.stderr and "'step'" in r.stderr
    assert digest(foreign) == before
    # not netCDF at all
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"CDF\x02" + b"\x00" * 10)
    r = cli("run", scene, "--restart", junk, "-q", *RUN_SETS)
    assert_clean(r, 2)
    assert junk.read_bytes() == b"CDF\x02" + b"\x00" * 10


def test_a_file_of_other_physics_is_refused_with_the_differences(scene, run_copy):
    before = digest(run_copy)
    r = cli("run", scene, "--restart", run_copy, "-q", *RUN_SETS, "--set", "terms.2.nu=0.02")
    assert_clean(r, 2)
    assert "terms[2].params.nu" in r.stderr or "terms[2].nu" in r.stderr, r.stderr
    assert "--allow-changes" in r.stderr
    assert digest(run_copy) == before
    r = cli("run", scene, "--restart", run_copy, "-q", "--set", "run.end_time=0.04", "--set", "output={every: 0.01}",
            "--set", "terms.2.nu=0.02", "--allow-changes")
    assert_clean(r, 0)
    with netCDF4.Dataset(run_copy) as d:
        assert "--allow-changes" in d.history and "0.02" in d.history


def test_a_field_the_scene_needs_must_be_in_the_file(scene, tmp_path):
    summ = tmp_path / "summation.nc"
    sets = ["--set", "terms.0={name: summation_density}"]
    r = cli("run", scene, "-o", summ, "-q", *RUN_SETS, *sets, "--set", "run.end_time=0.01")
    assert_clean(r, 0)
    before = digest(summ)
    r = cli("run", scene, "--restart", summ, "-q", *RUN_SETS)  # continuity_density: evolves rho by drhodt
    assert_clean(r, 2)
    assert "terms[0]" in r.stderr
    r = cli("run", scene, "--restart", summ, "-q", *RUN_SETS, "--allow-changes")
    assert_clean(r, 2)
    assert "'drhodt' is missing" in r.stderr
    assert digest(summ) == before
