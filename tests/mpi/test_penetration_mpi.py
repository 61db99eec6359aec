"""A failure raised on one rank only, ``penetration: error`` of a solid wall (issue 13): every rank stops
with the serial error, naming the particle by its global id, exit code 3 (as the blow-up guard), no hang.

tests/mpi/throw_two_blocks_2d.yaml throws two blocks at a floor; the right one, owned by rank 1 alone
(slabs along x, cut near x = 1.5, halo width 0.22, the block at x >= 1.9), goes through it at the first
step.  Before, rank 1 raised alone, naming its local row, and rank 0 went on into the next collective
(MPICH: ``Message truncated`` in an ``Allreduce``, exit 1, with a frame every step; with this test's frame
settings it hung).  The run is killed after 120 s, so a hang fails the test instead of blocking CI.
"""
import pytest

pytest.importorskip("mpi4py", reason="the MPI tests need mpi4py and an MPI (pip install -e '.[test]' brings both)")

from mpitools import HERE, assert_bitwise_same_run, cli, frames, run_or_kill, serial  # noqa: E402

THROW = HERE / "throw_two_blocks_2d.yaml"


def test_penetration_error_on_one_rank_stops_every_rank_naming_the_global_id(tmp_path):
    from sphframe.errors import SimulationError

    a, b = tmp_path / "t1.nc", tmp_path / "t2.nc"
    with pytest.raises(SimulationError) as exc:
        serial(THROW, a, max_steps=10)
    gid = exc.value.particle
    assert gid is not None and f"fluid particle {gid} is inside the solid" in str(exc.value)
    p = run_or_kill(2, "run", THROW, "-o", b, *cli(10), timeout=120)
    assert p.returncode == 3, p.stdout[-2000:] + p.stderr[-3000:]
    lines = [s for s in p.stderr.splitlines() if s.startswith("error: the run failed at")]
    assert len(lines) == 1, p.stderr  # one voice (rank 0), not one per rank
    # the serial error word for word (step, particle, depth, count over all ranks, position), plus its owner
    assert lines[0] == f"error: the run failed at {exc.value} (global particle id {gid}, owned by rank 1)"
    assert "Traceback" not in p.stderr and "Fatal error" not in p.stdout + p.stderr
    _, attrs = frames(b)
    assert attrs["status"].startswith("failed") and f"fluid particle {gid} " in attrs["status"]
    assert_bitwise_same_run(a, b)  # the frames kept are the serial run's
