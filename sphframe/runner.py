"""Run a scenario file end to end (what ``sphframe run`` does), without ever losing or corrupting a file.

Order of a run (docs/stability.md, "Output safety"):

1. read and validate the scenario (nothing is written yet);
2. the output path is compared with every input of the scene (the scenario file, its ``extends``
   files, any file a component reads such as ``from_netcdf``'s, a restart source other than the
   output) by device and inode: an output that is an input is always refused;
3. the output's lock (:mod:`sphframe.output.lock`) is taken for the run's whole life: a second
   writer is refused naming the holder;
4. a restart is validated (:func:`sphframe.output.restart.inspect`) before the scene is built, a
   finished run is left as it is, and the file's history records the restart;
5. build (a mistake in the scenario is reported before anything about the output);
6. an existing output is refused unless ``overwrite`` (or it is the restart file itself);
7. run, write; on an interrupt the file is closed with status ``interrupted``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from .errors import ScenarioError


@dataclass
class RunResult:
    simulation: object
    path: str
    #: set when nothing was run (a restart of a finished run): the sentence saying so
    nothing_to_do: str | None = None

    def summary(self) -> str:
        if self.nothing_to_do:
            return self.nothing_to_do
        s = self.simulation
        st = s.stats
        a = st.as_attrs(s.n)
        return (f"{s.scenario.name}: {s.n} particles, {st.steps} steps to t = {s.time:.6g} in {st.wall_time:.2f} s "
                f"({a['run_particle_steps_per_s']:.3g} particle-steps/s, "
                f"{a['run_pair_interactions_per_s']:.3g} pair interactions/s) -> {self.path}")


def check_threads(n, path="--threads"):
    """``n`` threads are possible: 1 to :func:`sphframe.compile.runtime.available_threads` (numba's
    configured count, at most the pool it launched: ``numba.set_num_threads`` refuses more)."""
    from .compile.runtime import available_threads

    most = available_threads()
    if n is not None and not 1 <= n <= most:
        raise ScenarioError(f"threads must be between 1 and {most} (the cores numba sees), got {n}", path=path)


def set_threads(n, path="--threads"):
    import numba

    if n is not None:
        check_threads(n, path)
        numba.set_num_threads(n)


def _file_id(p):
    try:
        st = os.stat(p)
    except OSError:
        return None
    return (st.st_dev, st.st_ino)


def _strings(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _strings(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _strings(v)
    elif isinstance(obj, str) and 0 < len(obj) < 4096 and "\n" not in obj:
        yield obj


def scene_inputs(path, resolved) -> list[tuple[str, str]]:
    """(file, what it is) for every file the scene reads: the scenario, its extends graph, and every
    string of the resolved scenario (outside ``output``) that names an existing file."""
    from .scenario.load import scenario_files

    out = [(str(path), "the scenario file itself")]
    try:
        out += [(f, "a file the scenario extends") for f in scenario_files(path)]
    except ScenarioError:
        pass
    for key, sub in (resolved or {}).items():
        if key == "output":
            continue
        for s in _strings(sub):
            try:
                if os.path.isfile(s):
                    out.append((s, f"an input of the scene (in '{key}')"))
            except (OSError, ValueError):
                pass
    return out


def check_not_input(out, inputs, where):
    """Refuse an output path that is (by device and inode, or by real path) one of ``inputs``."""
    oid, oreal = _file_id(out), os.path.realpath(out)
    for f, what in inputs:
        if (oid is not None and _file_id(f) == oid) or os.path.realpath(f) == oreal:
            raise ScenarioError(f"the output file '{out}' is {what} ('{f}'); writing it would destroy that input. "
                                f"Choose another output path", path=where)


def _output_target(path, resolved, scenario, output, restart):
    """The output path, the option or YAML path that named it, and whether the run appends to ``restart``;
    refuses a missing restart file, an output that is an input and an output that is a directory."""
    if restart is not None:
        if not os.path.exists(restart):
            raise ScenarioError(f"the restart file '{restart}' does not exist", path="--restart")
        if not os.path.isfile(restart):
            raise ScenarioError(f"the restart file '{restart}' is not a regular file", path="--restart")
        out = output or restart
    else:
        out = output or scenario.output.path or f"{scenario.name}.nc"
    where = "--output" if output else ("--restart" if restart is not None else "output.path")
    append = restart is not None and _file_id(out) is not None and _file_id(out) == _file_id(restart)
    inputs = scene_inputs(path, resolved)
    if restart is not None and not append:
        inputs.append((restart, "the restart source"))
    check_not_input(out, inputs, where)
    if os.path.isdir(out):
        raise ScenarioError(f"the output '{out}' is a directory", path=where)
    return out, where, append


def _restart_info(restart, scenario, out, append, allow_changes):
    """The restart file's frame to continue (``inspect``), the history line of the restart, and a
    ``RunResult`` with nothing to do where ``out`` is that file and its run is already finished (else None)."""
    from .output.restart import inspect

    info = inspect(restart, scenario, allow_changes=allow_changes)
    end = scenario.run.end_time
    if append and info.status.startswith("complete") and info.time >= end * (1 - 1e-12) and \
            info.frame == info.n_records - 1:
        return info, None, RunResult(None, os.path.abspath(out), nothing_to_do=(
            f"'{out}' is a finished run (status complete, t = {info.time:.6g} >= end_time {end:g}); "
            f"nothing to do, the file is unchanged"))
    from .output.writer import command_line, now_iso

    history = f"{now_iso()}: restarted from frame {info.frame} (t = {info.time:.9g}, step {info.step}) " \
              f"of '{os.path.basename(restart)}' by {command_line()}"
    if info.changes:
        history += " with --allow-changes: " + "; ".join(info.changes)[:4000]
    return info, history, None


def run_scenario(path, output=None, overrides=(), max_steps=None, threads=None, progress=None,
                 restart=None, overwrite=False, allow_changes=False) -> RunResult:
    """Build and run a scenario; with ``restart`` continue from that file's last complete frame
    (appending to it, unless ``output`` names another file).

    ``progress`` is the step callback of :meth:`Simulation.run`; one that also has the methods of a
    compile reporter (``loops``, ``loops_done``, ``compiling_function``: the command line's
    :class:`sphframe.cli.progress.RunReporter`) is installed as such for the build and the run."""
    if progress is not None and hasattr(progress, "loops"):
        from .compile.progress import reporting

        with reporting(progress):
            return _run_scenario(path, output, overrides, max_steps, threads, progress, restart, overwrite,
                                 allow_changes)
    return _run_scenario(path, output, overrides, max_steps, threads, progress, restart, overwrite, allow_changes)


def _run_scenario(path, output, overrides, max_steps, threads, progress, restart, overwrite, allow_changes):
    from .output.lock import OutputLock, describe_holder, holder_if_locked
    from .output.writer import FrameWriter
    from .parallel import world
    from .scenario.load import load_scenario

    if world() is not None:  # mpiexec -n N with N > 1: one run on N ranks (sphframe/parallel/)
        from .parallel.run import run_scenario as run_parallel

        return run_parallel(world(), path, output, overrides, max_steps, threads, progress, restart, overwrite,
                            allow_changes)
    check_threads(threads)  # before the (slow) build: a bad --threads fails at once
    scenario, resolved = load_scenario(path, overrides)
    out, where, append = _output_target(path, resolved, scenario, output, restart)

    lock = OutputLock(out, where=where).acquire()
    try:
        if restart is not None and not append:
            h = holder_if_locked(restart)
            if h is not None:
                raise ScenarioError(f"the restart file '{restart}' is still being written ({describe_holder(h)}); "
                                    f"wait for that run to end or stop it first", path="--restart")
        history = None
        info = None
        if restart is not None:
            info, history, finished = _restart_info(restart, scenario, out, append, allow_changes)
            if finished is not None:
                return finished
        if lock.stale:
            import sys

            print(f"warning: took over a stale lock of '{out}' left by a run that ended "
                  f"({describe_holder(lock.stale)})", file=sys.stderr)
        from .scenario.build import build_simulation

        sim = build_simulation(scenario, resolved, source=str(path))
        # after the build, so that a mistake in the scenario is reported first (the lock is already held)
        if not append and os.path.exists(out) and not overwrite:
            raise ScenarioError(f"the output file '{out}' already exists; sphframe never overwrites a file "
                                f"unasked. Give --overwrite to replace it, --restart {out} to continue it, or "
                                f"another -o", path=where)
        if threads is not None:
            sim.scenario.run.threads = threads
        else:
            set_threads(sim.scenario.run.threads, path="run.threads")  # validates run.threads
        if restart is not None:
            from .output.restart import restore

            frame = restore(sim, restart, info.frame)
            if append:
                writer = FrameWriter(out, sim, restart_from=restart, frame=frame, history=history)
            else:
                writer = FrameWriter(out, sim, history=history)
        else:
            writer = FrameWriter(out, sim)
        try:
            sim.run(max_steps=max_steps, writer=writer, progress=progress)
        except BaseException as exc:
            from .errors import SimulationError

            if not isinstance(exc, SimulationError):
                from .interrupt import interrupted_cause

                why = interrupted_cause(exc) or exc
                writer.close(status=f"interrupted at step {sim.step}, t = {sim.time:.6g} "
                                    f"({type(why).__name__}); continue with --restart")
            raise
        return RunResult(sim, os.path.abspath(out))
    finally:
        lock.release()
