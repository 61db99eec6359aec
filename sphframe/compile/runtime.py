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
#: whether the symmetric variants also run on several threads (the coloured loop ``_loop_k_symp``,
#: :mod:`sphframe.compile.colouring`); ``SPHFRAME_SYMMETRIC_THREADS=0``: threads run the gather form
SYMMETRIC_THREADS = os.environ.get("SPHFRAME_SYMMETRIC_THREADS", "1") != "0"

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
    :data:`SYMMETRIC_THREADS` (the coloured ``_loop_k_symp``).  Otherwise the gather form runs."""
    if not SYMMETRIC:
        return False
    return SYMMETRIC_THREADS or threads() == 1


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


#: EXPERIMENT: ``SPHFRAME_SYMMETRIC_THREADS=buffers``: the threaded symmetric loops use per-thread buffers
BUFFERS = os.environ.get("SPHFRAME_SYMMETRIC_THREADS", "1") == "buffers"


def buffers() -> bool:
    return BUFFERS


def chunks(nbr_start):
    """EXPERIMENT: row bounds of :func:`threads` chunks holding equal numbers of pairs."""
    import numpy as np

    t = threads()
    n = nbr_start.shape[0] - 1
    b = np.searchsorted(nbr_start, np.linspace(0, nbr_start[-1], t + 1)).astype(np.int64)
    b[0], b[-1] = 0, n
    return np.minimum(b, n)
