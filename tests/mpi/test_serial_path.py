"""Without an MPI launcher sphframe never imports mpi4py (the serial code runs, Simulation.exchange stays
None); a launcher's environment that says one process gives the serial run too."""
import os
import subprocess
import sys

from mpitools import env

PROBE = ("import sys; from sphframe.parallel import world, SIZE_VARIABLES; w = world(); "
         "print(w is None, 'mpi4py' in sys.modules)")


def _probe(**extra):
    e = {k: v for k, v in env().items() if k not in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS")}
    e.update(extra)
    return subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=e,
                          timeout=120, cwd=os.path.dirname(__file__)).stdout.split()


def test_no_launcher_no_mpi4py():
    assert _probe() == ["True", "False"]


def test_one_rank_is_serial():
    assert _probe(PMI_SIZE="1") == ["True", "False"]

