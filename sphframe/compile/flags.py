"""All JIT options in one place.

``error_model="numpy"`` makes a division by zero give inf/nan instead of raising inside the loop,
so that the blow-up guard sees and reports it with the particle and the quantity.
``fastmath`` stays off: results must be reproducible and restarts bitwise identical.
"""
import os

JIT = dict(cache=True, fastmath=False, error_model="numpy", boundscheck=False, nogil=True)
PARALLEL = dict(JIT, parallel=True)


def cache_dir() -> str:
    """Where generated loop modules (and numba's cache of them) live.

    ``SPHFRAME_CACHE_DIR`` overrides; default ``$XDG_CACHE_HOME/sphframe`` or ``~/.cache/sphframe``.
    """
    d = os.environ.get("SPHFRAME_CACHE_DIR")
    if not d:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        d = os.path.join(base, "sphframe")
    return d


class CacheWarning(UserWarning):
    """A problem with the on-disk cache of generated modules that sphframe repaired or worked around."""
