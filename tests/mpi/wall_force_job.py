"""Run under ``mpiexec -n N python wall_force_job.py SCENARIO OUT.nc STEPS FORCES.json [--set ...]``: one
run on N ranks through :func:`sphframe.parallel.run.run_scenario` in this process, then every rank writes
the force of each solid wall (``SolidWall.force`` through :func:`sphframe.analysis.forces.wall_force`) and
its wall's particle count on this rank to ``FORCES.json.<rank>`` (for tests/mpi/test_wall_force_mpi.py)."""
import json
import sys

from mpi4py import MPI

from sphframe.analysis.forces import solid_walls, wall_force
from sphframe.parallel.run import run_scenario


def main(argv):
    scen, out, steps, dest, *sets = argv
    comm = MPI.COMM_WORLD
    res = run_scenario(comm, scen, output=out, overrides=[s for s in sets if s != "--set"], max_steps=int(steps))
    sim = res.simulation
    walls = solid_walls(sim)
    got = {g: {"force": wall_force(sim, g).tolist(), "count": int(b.count)} for g, b in walls.items()}
    with open(f"{dest}.{comm.rank}", "w") as fh:
        json.dump(got, fh)


if __name__ == "__main__":
    main(sys.argv[1:])
