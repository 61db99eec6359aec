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

from ..errors import ScenarioError, SimulationError, SphframeError


def _refuse_unsupported(sim) -> None:
    if sim.host_ops:
        names = ", ".join(f"'{op.name}'" for op in sim.host_ops)
        raise ScenarioError(f"the term(s) {names} run on the host after every step (a global operation such as "
                            f"the thermostat's mean temperature) and are not supported on several MPI ranks yet; "
                            f"run this scenario without mpiexec, or remove them from 'terms'", path="terms")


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


def run_scenario(comm, path, output=None, overrides=(), max_steps=None, threads=None, progress=None,
                 restart=None, overwrite=False, allow_changes=False):
    """:func:`sphframe.runner.run_scenario` on the ranks of ``comm`` (the same arguments and result)."""
    from .. import runner
    from ..output.lock import OutputLock, describe_holder, holder_if_locked
    from ..scenario.load import load_scenario

    rank = comm.rank
    if rank != 0:  # one voice: rank 0 prints (a crash on any rank still goes to the real stderr)
        progress = None
        sys.stdout = sys.stderr = open(os.devnull, "w")
    runner.check_threads(threads)
    scenario, resolved = load_scenario(path, overrides)
    state = {"lock": None}

    def target():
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

    writer = None
    try:
        out, where, append, info, history, finished = _on_root(comm, target)
        if finished is not None:
            return finished
        from ..scenario.build import build_simulation

        sim = build_simulation(scenario, resolved, source=str(path))
        _refuse_unsupported(sim)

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
        if restart is not None:
            from ..output.restart import restore

            frame = restore(sim, restart, info.frame)
        else:
            frame = None
            sim.initialise()  # on the full set: the guard's references are the serial ones

        def make_writer():
            if restart is not None and append:
                return runner.FrameWriter(out, sim, restart_from=restart, frame=frame, history=history)
            return runner.FrameWriter(out, sim, history=history)

        made = {}
        _on_root(comm, lambda: made.update(w=make_writer()))
        w = made.get("w")
        from .exchange import Exchange, GatheredWriter

        ex = Exchange(comm, sim)
        ex.distribute(sim)
        sim.exchange = ex
        writer = GatheredWriter(ex, w)
        sim.run(max_steps=max_steps, writer=writer, progress=progress)
        ex.finalise(sim)
        sim.parallel_stats = ex.halo_summary
        return runner.RunResult(sim, os.path.abspath(out))
    except (SimulationError, ScenarioError):
        raise  # raised on every rank alike (collective guard, replicated build, broadcast checks)
    except SphframeError:
        raise
    except BaseException as exc:
        if writer is not None:
            from ..interrupt import interrupted_cause

            why = interrupted_cause(exc) or exc
            writer.close(status=f"interrupted at step {sim.step}, t = {sim.time:.6g} "
                                f"({type(why).__name__}); continue with --restart")
        print(f"sphframe: rank {rank} of {comm.size} stopped: {type(exc).__name__}: {exc}; aborting all ranks",
              file=sys.__stderr__)
        traceback.print_exc(file=sys.__stderr__)
        sys.__stderr__.flush()
        comm.Abort(130 if isinstance(exc, KeyboardInterrupt) else 1)
        raise
    finally:
        if state["lock"] is not None:
            state["lock"].release()
