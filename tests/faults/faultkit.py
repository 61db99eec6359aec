"""Helpers of the fault-injection suite: one tiny scene (12 x 12 Taylor-Green, 144 particles)
and one finished run of it, made once per session and copied by the tests that need a file."""
import hashlib
import os
import pathlib
import shutil
import subprocess
import sys


ROOT = pathlib.Path(__file__).resolve().parents[2]
#: the tiny run: 4 frames (t = 0, 0.01, 0.02, 0.03)
RUN_SETS = ["--set", "run.end_time=0.03", "--set", "output={every: 0.01}"]


def tiny_text() -> str:
    text = (ROOT / "scenarios" / "taylor_green_2d.yaml").read_text()
    return text.replace("n_per_side: 50", "n_per_side: 12").replace("h: 0.02", "h: 0.0833333")


def sph(*args, cwd=None, timeout=180, env=None, **kw):
    """``sphframe ARGS`` in a fresh interpreter; returns the CompletedProcess."""
    e = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "sphframe.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd, env=e, **kw)


def digest(path) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def assert_clean(r, code):
    """Exit ``code``, no traceback, no segfault; a refusal says 'error:' once."""
    assert r.returncode == code, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr and "Segmentation" not in r.stderr, r.stderr
    if code == 2:
        assert r.stderr.count("error:") == 1, r.stderr




def cli(*args, env=None, **_):
    """``sphframe ARGS`` in this process (typer's CliRunner: no interpreter start-up, so the suite stays
    fast); the same fields as :func:`sph`'s CompletedProcess."""
    from types import SimpleNamespace

    from typer.testing import CliRunner

    from sphframe.cli.app import app

    res = CliRunner().invoke(app, [str(a) for a in args], env=env, catch_exceptions=True)
    err = res.stderr
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        import traceback

        err += "Traceback (in-process)\n" + "".join(traceback.format_exception(res.exception))
    return SimpleNamespace(returncode=res.exit_code, stdout=res.stdout, stderr=err)
