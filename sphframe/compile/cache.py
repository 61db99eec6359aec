"""``sphframe cache info|clear``: the folder of generated modules and numba's compiled files of them.

The folder is ``<cache_dir()>/loops`` (:func:`sphframe.compile.flags.cache_dir`:
``SPHFRAME_CACHE_DIR``, else ``$XDG_CACHE_HOME/sphframe`` or ``~/.cache/sphframe``).  It holds
``sphframe_loops_<hash>.py`` (fused loops), ``sphframe_elem_<hash>.py`` (elementwise maps) and
``sphframe_wall_<hash>.py`` (solid-wall sums), and numba's ``__pycache__/*.nbi|*.nbc`` of them.
Clearing removes only those files; everything is generated and compiled again on next use.
"""
from __future__ import annotations

import glob
import os

from .flags import cache_dir

PREFIXES = ("sphframe_loops_", "sphframe_elem_", "sphframe_wall_")


def _files(d: str):
    gen = [f for p in PREFIXES for f in glob.glob(os.path.join(d, p + "*.py"))]
    compiled = [f for p in PREFIXES for f in glob.glob(os.path.join(d, "__pycache__", p + "*"))]
    return gen, compiled


def _size(files) -> int:
    total = 0
    for f in files:
        try:
            total += os.path.getsize(f)
        except OSError:
            pass
    return total


def info() -> str:
    d = os.path.join(cache_dir(), "loops")
    gen, compiled = _files(d)
    writable = os.access(d, os.W_OK) if os.path.isdir(d) else os.access(os.path.dirname(d) or ".", os.W_OK)
    mb = (_size(gen) + _size(compiled)) / 1e6
    return (f"cache folder: {d}{'' if os.path.isdir(d) else ' (not created yet)'}"
            f"{'' if writable or not os.path.exists(d) else ' (not writable: a temporary cache is used)'}\n"
            f"generated modules: {len(gen)} (loops {sum('_loops_' in f for f in gen)}, elementwise "
            f"{sum('_elem_' in f for f in gen)}, wall sums {sum('_wall_' in f for f in gen)})\n"
            f"numba compiled files: {len(compiled)}\n"
            f"size: {mb:.2f} MB\n"
            f"(set SPHFRAME_CACHE_DIR to move it; `sphframe cache clear` empties it)")


def clear() -> str:
    d = os.path.join(cache_dir(), "loops")
    gen, compiled = _files(d)
    removed, failed = 0, []
    for f in gen + compiled + glob.glob(os.path.join(d, "*.tmp")):
        try:
            os.remove(f)
            removed += 1
        except OSError as exc:
            failed.append(f"{f} ({exc.strerror or exc})")
    msg = f"removed {removed} files from {d}"
    if failed:
        msg += f"; could not remove {len(failed)}: " + ", ".join(failed[:3])
    return msg
