"""Solid walls (``solid_wall``) on 2 MPI ranks: the trajectories of a tank whose walls are geometry are the
serial ones bit for bit (the wall's rows of the fluid, which the penetration check reads and its push
moves, are each rank's own: with the full set's rows a rank pushed its wall particles out of the solid), and ``SolidWall.force`` is the force on the whole wall on every rank (the owned rows' sums added over
the ranks), equal to the serial force to rounding, and kept on rank 0 after the run."""
import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("mpi4py", reason="the MPI tests need mpi4py and an MPI (pip install -e '.[test]' brings both)")

from mpitools import FRAMES, HERE, SCENARIOS, assert_bitwise_same_run, env, mpiexec, oversubscribe_flags  # noqa: E402

TANK = SCENARIOS / "hydrostatic_tank_solid_2d.yaml"
SETS = [*FRAMES, "particles.0.initial_condition.spacing=0.1", "kernel.h=0.1"]


def test_solid_wall_tank_and_its_force_on_two_ranks(tmp_path):
    from sphframe.analysis.forces import wall_force
    from sphframe.runner import run_scenario

    a, b, forces = tmp_path / "s1.nc", tmp_path / "s2.nc", tmp_path / "forces.json"
    res = run_scenario(str(TANK), output=str(a), overrides=SETS, max_steps=100)
    wall = res.simulation.boundaries[0]
    serial_force = wall_force(res.simulation, "solid")
    exe = mpiexec()
    cmd = [exe, *oversubscribe_flags(exe), "-n", "2", sys.executable, str(HERE / "wall_force_job.py"), str(TANK),
           str(b), "100", str(forces), *[x for s in SETS for x in ("--set", s)]]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env(), timeout=240)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    assert_bitwise_same_run(a, b)
    got = [json.loads((tmp_path / f"forces.json.{r}").read_text())["solid"] for r in (0, 1)]
    scale = float(np.linalg.norm(serial_force))
    assert scale > 1.0  # the water's weight on the tank (1 x 1 x rho g per unit depth, less the settling)
    for r, g in enumerate(got):
        err = float(np.max(np.abs(np.asarray(g["force"]) - serial_force)))
        assert err <= 1e-12 * scale, (r, g["force"], serial_force.tolist())
    assert got[0]["force"] == got[1]["force"]  # one value on every rank
    assert got[0]["count"] == len(wall._x0)  # rank 0 has the whole wall back after the run
    assert 0 < got[1]["count"] < got[0]["count"]  # rank 1 held a part of it
