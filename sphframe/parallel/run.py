"""``sphframe run`` on several MPI ranks: the steps of :func:`sphframe.runner.run_scenario`, with the
output checks, the lock and the file on rank 0 and everything else on every rank.

Every rank reads the scenario and builds the full simulation (the initial conditions are deterministic,
so all ranks hold the same particles), evaluates it once (or restores the restart frame, which works
from any rank count: a file is in the serial layout), then keeps only its own particles and ghosts
(:meth:`Exchange.distribute`).  A mistake found on rank 0 alone (the output path, the lock) is
broadcast and raised on every rank, so all ranks stop together with exit code 2.  Any other exception
on one rank (a bug, an interrupt) closes the file on rank 0 and aborts the whole job (``MPI_Abort``),
so no rank is left waiting in a collective.
"""
from __future__ import annotations

import os
import sys
import traceback

from ..errors import ScenarioError, SphframeError


def _refuse_unsupported(sim) -> None:
    if sim.host_ops:
        names = ", ".join(f"'{op.name}'" for op in sim.host_ops)
        raise ScenarioError(f"the term(s) {names} run on the host after every step (a global operation such as "
                            f"the thermostat's mean temperature) and are not supported on several MPI ranks yet; "
                            f"run this scenario without mpiexec, or remove them from 'terms'", path="terms")
    for k, b in enumerate(sim.boundaries):
        if getattr(getattr(b, "params", None), "velocity", None) == "mirror":
            raise ScenarioError(f"'velocity: mirror' of {b.name} group '{b.params.group}' runs on one process only "
                                "(its fit takes the neighbour list of a fluid particle, which a ghost row lacks on an "
                                "MPI rank); valid choices on several ranks: 'shepard'", path=f"boundaries[{k}].velocity")


def _on_root(comm, fn):
    """Run ``fn`` on rank 0; its SphframeError (or its result) reaches every rank."""
    res, err = None, None
    if comm.rank == 0:
        try:
            res = fn()
        except SphframeError as exc:
            err = exc
    res, err = comm.bcast((res, err), root=0)
    if err is not None:
        raise err
    return res


def _target(path, resolved, scenario, output, restart, allow_changes, state):
    """Rank 0: the output path, its lock (kept in ``state``), the restart's frame and history line."""
    from .. import runner
    from ..output.lock import OutputLock, describe_holder, holder_if_locked

    out, where, append = runner._output_target(path, resolved, scenario, output, restart)
    state["lock"] = OutputLock(out, where=where).acquire()
    info = history = finished = None
    if restart is not None and not append:
        h = holder_if_locked(restart)
        if h is not None:
            raise ScenarioError(f"the restart file '{restart}' is still being written ({describe_holder(h)}); "
                                f"wait for that run to end or stop it first", path="--restart")
    if restart is not None:
        info, history, finished = runner._restart_info(restart, scenario, out, append, allow_changes)
    if state["lock"].stale:
        print(f"warning: took over a stale lock of '{out}' left by a run that ended "
              f"({describe_holder(state['lock'].stale)})", file=sys.stderr)
    return out, where, append, info, history, finished


def _start(comm, sim, target, restart, overwrite, threads):
    """Every rank: the output-exists check (rank 0), threads, the restored or evaluated full state;
    rank 0's writer (``None`` elsewhere)."""
    from .. import runner

    out, where, append, info, history, _ = target

    def exists():
        if not append and os.path.exists(out) and not overwrite:
            raise ScenarioError(f"the output file '{out}' already exists; sphframe never overwrites a file "
                                f"unasked. Give --overwrite to replace it, --restart {out} to continue it, or "
                                f"another -o", path=where)

    _on_root(comm, exists)
    if threads is not None:
        sim.scenario.run.threads = threads
    else:
        runner.set_threads(sim.scenario.run.threads, path="run.threads")
    frame = None
    if restart is not None:
        from ..output.restart import restore

        frame = restore(sim, restart, info.frame)
    else:
        sim.initialise()  # on the full set: the guard's references are the serial ones

    from ..output.writer import FrameWriter

    def make_writer():
        if restart is not None and append:
            return FrameWriter(out, sim, restart_from=restart, frame=frame, history=history)
        return FrameWriter(out, sim, history=history)

    made = {}
    _on_root(comm, lambda: made.update(w=make_writer()))
    return made.get("w")


def _probes(comm, sim):
    """The probe recorder of the full scene on ranks other than 0 (rank 0's is its writer's; the
    scenario's probes were validated there), for the collective sampling; ``None`` without probes."""
    if comm.rank == 0 or getattr(sim.scenario, "probes", None) is None:
        return None
    import warnings

    from ..errors import ScenarioWarning
    from ..probes.recorder import ProbeRecorder

    with warnings.catch_warnings():  # rank 0's recorder has said what there is to say of the scenario
        warnings.simplefilter("ignore", ScenarioWarning)
        return ProbeRecorder(sim)


def _abort(comm, exc, writer, sim) -> None:
    """A failure of this rank alone: close the file (rank 0) as an interrupted run, report, ``MPI_Abort``."""
    if writer is not None:
        from ..interrupt import interrupted_cause

        why = interrupted_cause(exc) or exc
        writer.close(status=f"interrupted at step {sim.step}, t = {sim.time:.6g} "
                            f"({type(why).__name__}); continue with --restart")
    print(f"sphframe: rank {comm.rank} of {comm.size} stopped: {type(exc).__name__}: {exc}; aborting all ranks",
          file=sys.__stderr__)
    traceback.print_exc(file=sys.__stderr__)
    sys.__stderr__.flush()
    comm.Abort(130 if isinstance(exc, KeyboardInterrupt) else 1)


def run_scenario(comm, path, output=None, overrides=(), max_steps=None, threads=None, progress=None,
                 restart=None, overwrite=False, allow_changes=False):
    """:func:`sphframe.runner.run_scenario` on the ranks of ``comm`` (the same arguments and result)."""
    from .. import runner
    from ..scenario.load import load_scenario

    if comm.rank != 0:  # one voice: rank 0 prints (a crash on any rank still goes to the real stderr)
        progress = None
        sys.stdout = sys.stderr = open(os.devnull, "w")
    runner.check_threads(threads)
    scenario, resolved = load_scenario(path, overrides)
    state = {"lock": None}
    writer = sim = None
    try:
        target = _on_root(comm, lambda: _target(path, resolved, scenario, output, restart, allow_changes, state))
        if target[-1] is not None:
            return target[-1]  # a finished run: nothing to do
        from ..scenario.build import build_simulation
        from .exchange import Exchange, GatheredWriter

        sim = build_simulation(scenario, resolved, source=str(path))
        _refuse_unsupported(sim)
        w = _start(comm, sim, target, restart, overwrite, threads)
        probes = _probes(comm, sim)
        ex = Exchange(comm, sim)
        ex.distribute(sim)
        sim.exchange = ex
        writer = GatheredWriter(ex, w, probes)
        sim.run(max_steps=max_steps, writer=writer, progress=progress)
        ex.finalise(sim)
        sim.parallel_stats = ex.halo_summary
        return runner.RunResult(sim, os.path.abspath(target[0]))
    except SphframeError:
        raise  # raised on every rank alike (collective guard, replicated build, broadcast checks)
    except BaseException as exc:
        _abort(comm, exc, writer, sim)
        raise
    finally:
        if state["lock"] is not None:
            state["lock"].release()
