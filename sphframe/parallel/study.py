"""One case of ``sphframe study --ranks K``: the case as an MPI job of its own.

:func:`sphframe.study.run_case` runs a case in the (Dask worker) process that holds it; with
``ranks > 1`` it hands the case here instead: ``mpiexec -n K python -m sphframe run SCENARIO --set ...``
(the case's overrides, frames only at the start and the end) writes a file in a temporary folder,
the finished state is read back into a freshly built simulation (:func:`sphframe.output.restart.restore`
of the last frame, rates re-evaluated from it) and the study's metric is computed on that, as on the
in-process run; the timings are the file's ``run_*`` attributes (the slowest rank's time loop).
The result is the same dictionary as :func:`~sphframe.study.run_case`'s, and a failure is returned,
never raised.  A local Dask cluster then gets ``cores // K`` workers, so the jobs together use the
machine's cores once (``sphframe.study._run_cases_dask``).
"""
from __future__ import annotations

import copy
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time as _time


def find_mpiexec() -> str | None:
    """The ``mpiexec`` beside this Python (where the mpich wheel puts it), else the one on PATH, else None."""
    here = os.path.join(os.path.dirname(sys.executable), "mpiexec")
    return here if os.path.exists(here) else shutil.which("mpiexec")


def mpiexec_command(ranks: int) -> list[str]:
    """``mpiexec -n RANKS`` (the one beside this Python, as the mpich wheel installs it, else on PATH;
    Open MPI's needs ``--oversubscribe`` to put more ranks than cores on a machine)."""
    from ..errors import ScenarioError

    exe = find_mpiexec()
    if exe is None:
        raise ScenarioError("--ranks needs an MPI launcher (mpiexec), and none was found beside this Python or on "
                            "PATH; install one with pip install \"sphframe[mpi]\", or leave --ranks out",
                            path="--ranks")
    v = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    return [exe, *(["--oversubscribe"] if "Open MPI" in v or "OpenRTE" in v else []), "-n", str(int(ranks))]


def run_case_mpi(spec: dict) -> dict:
    """:func:`sphframe.study.run_case` for ``spec['ranks'] > 1`` (see the module docstring)."""
    import netCDF4

    from ..errors import ScenarioError
    from ..output.restart import restore
    from ..scenario.build import build_simulation
    from ..scenario.load import apply_override, validate
    from ..study import METRICS

    out: dict = {"error": ""}
    ranks = int(spec["ranks"])
    t0 = _time.perf_counter()
    try:
        data = copy.deepcopy(spec["data"])
        for o in spec["overrides"]:
            apply_override(data, o)
        scenario = validate(data, spec.get("source"))  # a bad case fails here, as in process
        with tempfile.TemporaryDirectory(prefix="sphframe-case-") as tmp:
            path = os.path.join(tmp, "case.nc")
            cmd = [*mpiexec_command(ranks), sys.executable, "-m", "sphframe", "run", str(spec["source"]), "-o", path,
                   "-q", "--overwrite"]
            for o in [*spec["overrides"], "output.every=null", f"output.every_steps={10 ** 12}"]:
                cmd += ["--set", o]
            if spec.get("max_steps") is not None:
                cmd += ["--max-steps", str(int(spec["max_steps"]))]
            env = dict(os.environ)
            env.setdefault("NUMBA_NUM_THREADS", "1")
            p = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if p.returncode != 0:
                tail = " ".join((p.stderr or p.stdout).strip().splitlines()[-3:])
                raise RuntimeError(f"mpiexec -n {ranks} sphframe run exited {p.returncode}: {tail}")
            sim = build_simulation(scenario, data, source=spec.get("source"))
            restore(sim, path)  # the last frame: the finished state
            with sim.on_threads():  # on the run's thread count: the loop variant the in-process run calls
                sim.evaluate()  # rates and derived fields of that state, as after the in-process run
            with netCDF4.Dataset(path) as ds:
                a = {k: ds.getncattr(k) for k in ds.ncattrs() if k.startswith("run_")}
        job = _time.perf_counter() - t0
        out["build_time"] = job - float(a["run_loop_time_s"])  # launch, build on every rank, output
        out["n_particles"] = sim.n
        out.update(wall_time=float(a["run_wall_time_s"]), loop_time=float(a["run_loop_time_s"]),
                   steps=int(a["run_steps"]), sim_time=sim.time, pair_interactions=int(a["run_pair_interactions"]),
                   particle_steps_per_s=float(a["run_particle_steps_per_s"]),
                   pair_interactions_per_s=float(a["run_pair_interactions_per_s"]), ranks=ranks)
        out.update(METRICS[spec["metric"]].compute(sim))
    except Exception as exc:  # noqa: BLE001 - every failure is recorded, none stops the study
        out["error"] = (f"{type(exc).__name__}: {exc}" if not isinstance(exc, ScenarioError) else str(exc)) \
            .replace("\n", " ")
    out["host"] = platform.node()
    return out
