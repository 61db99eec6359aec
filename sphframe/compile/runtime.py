"""What generated modules call at run time, outside the compiled code."""
from __future__ import annotations

import contextlib
import os


def readonly(a):
    """A read-only view of ``a``: a compiled function that writes to it fails to compile
    (numba types it as a readonly array), so a declared read cannot be written by mistake."""
    v = a.view()
    v.flags.writeable = False
    return v


#: whether loops that have a symmetric variant use it (``SPHFRAME_SYMMETRIC=0`` turns it off: every loop
#: then runs its gather form; for A/B comparisons and to rule the variant out)
SYMMETRIC = os.environ.get("SPHFRAME_SYMMETRIC", "1") != "0"
#: how the symmetric variants run on several threads (``SPHFRAME_SYMMETRIC_THREADS``): ``buffers`` (the
#: default: ``_loop_k_symb``, per-thread accumulation buffers), ``colour`` (``_loop_k_symp``, coloured blocks
#: of rows, :mod:`sphframe.compile.colouring`), or ``0``: threads run the gather form
def threaded_form(value: str | None) -> str:
    """``SPHFRAME_SYMMETRIC_THREADS``'s value as ``"buffers"``, ``"colour"`` or ``"0"`` (anything else: buffers)."""
    return {"colour": "colour", "0": "0"}.get((value or "").strip().lower(), "buffers")


THREADED_FORM = threaded_form(os.environ.get("SPHFRAME_SYMMETRIC_THREADS"))
#: whether the symmetric variants also run on several threads
SYMMETRIC_THREADS = THREADED_FORM in ("buffers", "colour")

_get_num_threads = None
#: the thread count of the run in progress (:func:`pinned`), so that a loop call does not ask numba
_pinned = None


def threads() -> int:
    """numba's thread count: the pinned one during a run (:func:`pinned`), else ``numba.get_num_threads()``."""
    global _get_num_threads
    if _pinned is not None:
        return _pinned
    if _get_num_threads is None:
        import numba

        _get_num_threads = numba.get_num_threads
    return _get_num_threads()


@contextlib.contextmanager
def pinned(t: int):
    """Within the block :func:`threads` returns ``t`` without asking numba (``numba.get_num_threads``
    costs tens of microseconds, and every loop call asked it).  Safe whatever numba is set to meanwhile:
    the serial and the coloured symmetric loops are both correct on any number of threads; the count
    only picks the faster one.  Nested blocks restore the outer value."""
    global _pinned
    previous = _pinned
    _pinned = int(t)
    try:
        yield
    finally:
        _pinned = previous


def symmetric_enabled() -> bool:
    """True when the loops that have symmetric variants run one of them (and so read the half neighbour
    lists): enabled, and one thread (the serial ``_loop_k_sym``) or threads with
    :data:`SYMMETRIC_THREADS` (``_loop_k_symb`` or ``_loop_k_symp``).  Otherwise the gather form runs."""
    if not SYMMETRIC:
        return False
    return SYMMETRIC_THREADS or threads() == 1


def coloured() -> bool:
    """On several threads the symmetric loops run the coloured variant (``SPHFRAME_SYMMETRIC_THREADS=colour``),
    else the one with per-thread buffers."""
    return THREADED_FORM == "colour"


def serial() -> bool:
    """One thread: a symmetric loop runs its serial variant (bit-identical to the gather form)."""
    return threads() == 1


def available_threads() -> int:
    """How many threads ``numba.set_num_threads`` accepts: ``numba.config.NUMBA_NUM_THREADS``, but at most
    the size of numba's pool (``numba.np.ufunc.parallel.NUM_THREADS``, the value when numba's pool module
    was imported: the pool it launches, and the bound ``set_num_threads`` checks).  The two differ when
    ``NUMBA_NUM_THREADS`` changed in the environment after numba was imported (numba re-reads its config
    at every compilation: a test's ``monkeypatch.setenv``, an MPI helper); asking for more raises."""
    import numba
    from numba.np.ufunc import parallel

    n = int(numba.config.NUMBA_NUM_THREADS)
    pool = getattr(parallel, "NUM_THREADS", None)
    if isinstance(pool, int) and pool > 0:
        n = min(n, pool)
    return max(1, n)

