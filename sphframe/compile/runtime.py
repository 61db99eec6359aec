"""What generated modules call at run time, outside the compiled code."""
from __future__ import annotations


def readonly(a):
    """A read-only view of ``a``: a compiled function that writes to it fails to compile
    (numba types it as a readonly array), so a declared read cannot be written by mistake."""
    v = a.view()
    v.flags.writeable = False
    return v
