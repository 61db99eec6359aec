"""What the compiler is doing, for progress messages and for run statistics that exclude compiling.

Two pieces, both fed by numba's own event system (``numba.core.event``):

* :func:`clock` -- the process's :class:`CompileClock`, a listener on ``numba:compiler_lock``:
  numba holds that lock while it compiles a function or loads one from its on-disk cache, and the
  clock records each outermost holding as a (start, end) interval of ``time.perf_counter``.
  :meth:`CompileClock.within` gives the compile time inside any interval of the run, so the run
  statistics and the progress ETA can leave it out (``RunStats.loop_time``, ``sphframe run``).
* a *reporter* (:func:`reporting`): an object the command line installs for the length of a run.
  :func:`sphframe.compile.check.compile_loops` tells it, before compiling, how many fused loops must
  really be compiled (:func:`pending`: a loop that has an entry in numba's cache index is
  loaded, not compiled) and when they are done; and a listener on ``numba:compile`` (fired only for
  a real compilation, never for a cache hit) tells it of every function compiled at any other time
  (sphframe's own functions on a first run after installation: the neighbour search, the integrator).
"""
from __future__ import annotations

import bisect
import contextlib
import threading
import time

from numba.core import event as _event

_lock = threading.Lock()


class CompileClock(_event.Listener):
    """Intervals during which numba held its compiler lock (outermost holdings only)."""

    def __init__(self):
        self._depth = 0
        self._t0 = 0.0
        self.starts: list[float] = []
        self.ends: list[float] = []
        self.total = 0.0  # seconds, all intervals so far

    def on_start(self, event):
        if self._depth == 0:
            self._t0 = time.perf_counter()
        self._depth += 1

    def on_end(self, event):
        self._depth -= 1
        if self._depth == 0:
            t1 = time.perf_counter()
            self.starts.append(self._t0)
            self.ends.append(t1)
            self.total += t1 - self._t0

    def within(self, a: float, b: float) -> float:
        """Seconds of compiling inside ``[a, b]`` (perf_counter times), including a compile still running."""
        if b <= a:
            return 0.0
        s = 0.0
        k = bisect.bisect_right(self.ends, a)  # intervals ending after a (ends are increasing)
        for t0, t1 in zip(self.starts[k:], self.ends[k:]):
            if t0 >= b:
                break
            s += min(t1, b) - max(t0, a)
        if self._depth > 0:  # an interval still open
            s += max(0.0, b - max(self._t0, a))
        return s


_clock: CompileClock | None = None


def clock() -> CompileClock:
    """The process's compile clock (installed on first use)."""
    global _clock
    if _clock is None:
        with _lock:
            if _clock is None:
                c = CompileClock()
                _event.register("numba:compiler_lock", c)
                _clock = c
    return _clock


def seconds_within(a: float, b: float) -> float:
    """Compile seconds inside ``[a, b]``; 0 when the clock was never installed (numba not imported)."""
    return _clock.within(a, b) if _clock is not None else 0.0


# -- reporting -----------------------------------------------------------------------------------------
_reporter = None


class _CompileWatcher(_event.Listener):
    """numba:compile listener: tells the reporter about each function numba really compiles."""

    def __init__(self):
        self.depth = 0

    def on_start(self, event):
        self.depth += 1
        rep = _reporter
        if rep is not None and self.depth == 1:
            disp = (event.data or {}).get("dispatcher")
            py = getattr(disp, "py_func", None)
            name = f"{py.__module__}:{py.__qualname__}" if py is not None else "?"
            try:
                rep.compiling_function(name)
            except Exception:  # noqa: BLE001 - a message must never break a compile
                pass

    def on_end(self, event):
        self.depth -= 1


_watcher: _CompileWatcher | None = None


@contextlib.contextmanager
def reporting(reporter):
    """Install ``reporter`` for the block: it receives ``loops(sim, pending, total)`` before the
    fused loops are compiled, ``loops_done(sim, seconds)`` after, and ``compiling_function(name)``
    whenever numba starts compiling a function (not for cache hits)."""
    global _reporter, _watcher
    clock()
    if _watcher is None:
        _watcher = _CompileWatcher()
        _event.register("numba:compile", _watcher)
    previous, _reporter = _reporter, reporter
    try:
        yield reporter
    finally:
        _reporter = previous


def reporter():
    """The installed reporter, or None."""
    return _reporter


def is_cached(dispatcher) -> bool:
    """Whether numba's on-disk cache holds a compiled version of ``dispatcher`` for its current
    source (its index exists, is of this numba version and matches the source file's stamp)."""
    cache = getattr(dispatcher, "_cache", None)
    impl = getattr(cache, "_cache_file", None)
    if impl is None:
        return False
    try:
        return bool(impl._load_index())
    except Exception:  # noqa: BLE001 - an unreadable index is a miss (codegen repairs it)
        return False


def pending(drivers) -> int:
    """How many of the compiled functions ``drivers`` numba will really compile (not in memory, not cached)."""
    return sum(1 for d in drivers if not getattr(d, "signatures", None) and not is_cached(d))
