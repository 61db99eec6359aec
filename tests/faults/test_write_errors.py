"""A full disk, a file-size limit or an I/O error ends the run cleanly (issue 15, item 5): exit 3 and
one line, status 'failed', every finished frame readable, no segfault; the run restarts once the
space is there again."""
import os
import resource
import shutil
import subprocess
import sys

import netCDF4

from faultkit import assert_clean, sph
from sphframe.output.reader import open_run

MANY = ["--set", "output={every_steps: 1}", "--set", "run.max_steps=300"]  # ~4 MB of frames


def _check_failed_cleanly(r, out):
    assert_clean(r, 3)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: writing"), r.stderr
    with netCDF4.Dataset(out) as d:
        assert d.status.startswith("failed: write error")
    ds = open_run(out)
    n = ds.sizes["time"]
    assert n >= 2 and bool((ds["x"].notnull()).all())
    ds.close()
    return n


def _check_restart(scene, out, n_before, env=None):
    r = sph("run", scene, "--restart", out, "-q", *MANY, env=env)
    assert_clean(r, 0)
    ds = open_run(out)
    assert ds.sizes["time"] > n_before and ds.attrs["status"] == "complete"
    ds.close()


def test_enospc_on_a_small_tmpfs(scene, tmp_path):
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0 or not shutil.which("mount") or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mnt)],
                                           capture_output=True).returncode != 0:
        # no tmpfs to fill here: the writer meets the same ENOSPC, injected at frame 3
        out = tmp_path / "run.nc"
        r = subprocess.run([sys.executable, "-c", _EIO_DRIVER.replace("errno.EIO", "errno.ENOSPC").replace(
            "Input/output error", "No space left on device"), "run", str(scene), "-o", str(out), "-q", *MANY],
            capture_output=True, text=True, timeout=300)
        assert "No space left" in r.stderr
        _check_restart(scene, out, _check_failed_cleanly(r, out))
        return
    try:
        out = mnt / "run.nc"
        r = sph("run", scene, "-o", out, "-q", *MANY)
        assert "No space left" in r.stderr
        n = _check_failed_cleanly(r, out)
        subprocess.run(["mount", "-o", "remount,size=64m", str(mnt)], check=True)  # space is freed
        _check_restart(scene, out, n)
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


def test_efbig_under_rlimit_fsize(scene, tmp_path):
    out = tmp_path / "run.nc"

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (1_500_000, 1_500_000))

    r = subprocess.run([sys.executable, "-m", "sphframe.cli", "run", str(scene), "-o", str(out), "-q", *MANY],
                       capture_output=True, text=True, timeout=300, preexec_fn=limit)
    assert "File too large" in r.stderr
    n = _check_failed_cleanly(r, out)
    _check_restart(scene, out, n)


_EIO_DRIVER = """
import errno, sys
from sphframe.output import writer as w
orig = w.FrameWriter._write
def _write(self, sim, k):
    if k == 3:
        raise OSError(errno.EIO, "Input/output error")
    orig(self, sim, k)
w.FrameWriter._write = _write
from sphframe.cli import main
sys.argv[0] = "sphframe"
main()
"""


def test_eio(scene, tmp_path):
    out = tmp_path / "run.nc"
    r = subprocess.run([sys.executable, "-c", _EIO_DRIVER, "run", str(scene), "-o", str(out), "-q", *MANY],
                       capture_output=True, text=True, timeout=300)
    assert "Input/output error" in r.stderr
    assert _check_failed_cleanly(r, out) == 3
