"""What ``sphframe run`` says while it works: the scene, the compile, the steps.

Order of the messages (all on stderr, each line flushed, so that a pipe or a batch job's log
shows them as they happen):

1. ``sphframe run: NAME (FILE): building the scene`` -- before the heavy imports
   (:mod:`sphframe.cli.early`);
2. ``NAME: N particles, K loops; compiling P loops (first run; cached afterwards)`` when numba must
   compile fused loops, else ``...; loops loaded from the cache`` (the build tells the reporter:
   :func:`sphframe.compile.progress.reporting`), then ``compiled P loops in S s``;
3. when numba compiles other functions during the run (sphframe's own neighbour search and
   integrator on a first run after installing or upgrading, the elementwise maps of a new
   scene), one line saying so;
4. the steps: on a terminal a rich progress bar, else a line at the first step and at every
   tenth of the run; both with an ETA from the rate of the steps *after the first* with the time
   numba spent compiling left out (:func:`eta`), so the compile of a first run does not make the ETA
   absurd.

On a terminal, the compile phases show a rich spinner with the function being compiled.
"""
from __future__ import annotations

import math
import sys
import time


def eta(frac: float, frac0: float, elapsed: float, compiling: float = 0.0) -> float:
    """Seconds left to ``frac = 1``: ``(1 - frac) * (elapsed - compiling) / (frac - frac0)``.

    ``frac0`` is the fraction done when the clock ``elapsed`` started and ``compiling`` the compile
    time inside ``elapsed``; NaN while no progress has been measured (``frac <= frac0``) or no
    computing time has passed."""
    work = elapsed - compiling
    done = frac - frac0
    if not (done > 0 and work > 0):
        return float("nan")
    return max(0.0, (1.0 - frac) * work / done)


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    if s < 100:
        return f"{s:.1f} s"
    if s < 6000:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


class RunReporter:
    """The messages and the progress of one ``sphframe run`` (the ``progress`` callback of
    :meth:`sphframe.simulation.Simulation.run`, and the compile reporter of the build)."""

    def __init__(self, stream=None, every=0.2, tty=None):
        self.stream = stream or sys.stderr
        self.every = every
        self.tty = self.stream.isatty() if tty is None else tty
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.marks = 0
        self.ref = None  # (perf_counter, frac) at the first step
        self.in_loops = False
        self.helpers_said = False
        self._live = None  # rich Progress
        self._task = None
        self._bar = None

    # -- lines --------------------------------------------------------------------------------
    def say(self, text: str) -> None:
        if self._live is not None:
            self._live.console.print(text, highlight=False, markup=False)
            return
        try:
            self.stream.write(text + "\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass

    def _spinner(self, text: str) -> None:
        if not self.tty:
            return
        self._stop()
        from rich.console import Console
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        self._live = Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                              console=Console(file=self.stream), transient=True)
        self._live.start()
        self._task = self._live.add_task(text, total=None)
        self._base = text

    def _stop(self) -> None:
        if self._live is not None:
            try:
                self._live.stop()
            finally:
                self._live = self._task = self._bar = None

    # -- the build (sphframe.compile.progress) ----------------------------------------------------
    def loops(self, sim, pending: int, total: int) -> None:
        name = sim.scenario.name
        head = f"{name}: {sim.n} particles, {total} loop{'s' if total != 1 else ''}"
        if pending:
            what = f"{pending} loop{'s' if pending != 1 else ''}" if pending == total else \
                f"{pending} of {total} loops"
            text = f"{head}; compiling {what} (first run; cached afterwards)"
            self.say(text)
            self._spinner(f"compiling {what}")
        else:
            self.say(f"{head}; loops loaded from the cache")
        self.in_loops = True

    def loops_done(self, sim, pending: int, seconds: float) -> None:
        self.in_loops = False
        self._stop()
        if pending:
            self.say(f"compiled {pending} loop{'s' if pending != 1 else ''} in {seconds:.1f} s")

    def compiling_function(self, name: str) -> None:
        if self._live is not None and self._task is not None and self._bar is None:
            self._live.update(self._task, description=f"{self._base}: {name}")
            return
        if self.in_loops or self.helpers_said:
            return
        self.helpers_said = True
        self.say(f"compiling functions the scene needs (first run; cached afterwards), starting with {name}")

    # -- the steps (Simulation.run's progress callback) -------------------------------------------
    def __call__(self, sim, end_time, max_steps, steps_here):
        from ..compile.progress import seconds_within

        now = time.perf_counter()
        frac = sim.time / end_time if end_time else 0.0
        if max_steps:
            frac = max(frac, steps_here / max_steps)
        frac = min(frac, 1.0)
        first = self.ref is None
        if first:
            self.ref = (now, frac)
        t_ref, f_ref = self.ref
        left = eta(frac, f_ref, now - t_ref, seconds_within(t_ref, now))
        el = now - self.t0
        msg = (f"t = {sim.time:.5g}/{end_time:g}  step {sim.step}  dt = {sim.dt:.3g}  "
               f"{100 * frac:5.1f}%  elapsed {_fmt_s(el)}  ETA {_fmt_s(left)}")
        if self.tty:
            if not first and now - self.last < self.every and frac < 1.0:
                return
            self.last = now
            self._progress_bar(frac, msg)
            return
        mark = int(frac * 10)
        if not first and mark <= self.marks:
            return
        self.marks = max(self.marks, mark)
        self.say(msg)

    def _progress_bar(self, frac, msg):
        if self._bar is None:
            self._stop()
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn

            self._live = Progress(BarColumn(), TextColumn("{task.fields[info]}"),
                                  console=Console(file=self.stream), transient=False)
            self._live.start()
            self._bar = self._live.add_task("steps", total=1.0, info=msg)
        self._live.update(self._bar, completed=frac, info=msg)

    def done(self):
        self._stop()
