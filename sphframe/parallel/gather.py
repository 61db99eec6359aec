"""Rows of per-particle arrays from every rank to one (or all), as numpy buffers (mpi4py's upper-case
``Gatherv`` / ``Allgatherv``: no pickling of the arrays).

Every rank gives the global ids of its rows and the rows of some fields; the receiver gets, for each
field, one array of every rank's rows, ordered by global id (the ranks' row sets must be disjoint:
owned rows).  The counts travel first (``gather`` / ``allgather`` of one integer per rank), then one
``Gatherv`` for the ids and one per field, each into a preallocated receive buffer.
"""
from __future__ import annotations

import numpy as np


def _counts(comm, n, root):
    if root is None:
        return np.asarray(comm.allgather(int(n)), np.int64)
    c = comm.gather(int(n), root=root)
    return None if c is None else np.asarray(c, np.int64)


def _vgather(comm, send, counts, width, root):
    """``send`` (rows x width, contiguous) of every rank, concatenated in rank order; ``None`` off ``root``."""
    send = np.ascontiguousarray(send).reshape(-1)
    recv = spec = None
    if root is None or comm.rank == root:
        c = counts * width
        d = np.zeros_like(c)
        np.cumsum(c[:-1], out=d[1:])
        recv = np.empty(int(c.sum()), send.dtype)
        spec = [recv, (c, d)]
    if root is None:
        comm.Allgatherv(send, spec)
    else:
        comm.Gatherv(send, spec, root=root)
    return recv


def _gather(comm, gid, rows, root):
    """``(ids, {name: rows})`` of every rank in rank order on the receivers, ``None`` elsewhere."""
    gid = np.ascontiguousarray(gid, np.int64)
    counts = _counts(comm, len(gid), root)
    ids = _vgather(comm, gid, counts, 1, root)
    out = {}
    for k, a in rows.items():
        a = np.ascontiguousarray(a)
        w = int(np.prod(a.shape[1:]))
        r = _vgather(comm, a, counts, w, root)
        out[k] = None if r is None else r.reshape((-1,) + a.shape[1:])
    return None if ids is None else (ids, out)


def gather_rows(comm, gid, rows: dict, root=0):
    """``(ids, {name: array})`` of every rank's rows in global-id order on ``root`` (every rank with
    ``root=None``); ``None`` on the other ranks.  ``gid``: this rank's global ids (int64); ``rows``: this
    rank's rows of each field (the same names and trailing shapes on every rank)."""
    got = _gather(comm, gid, rows, root)
    if got is None:
        return None
    ids, out = got
    order = np.argsort(ids, kind="stable")
    if np.any(order != np.arange(len(order))):
        ids = ids[order]
        out = {k: a[order] for k, a in out.items()}
    return ids, out


def gather_full(comm, gid, rows: dict, n: int, root=0):
    """The full arrays (``n`` rows, row ``i`` = global id ``i``) of ``rows`` on ``root`` (``None`` elsewhere):
    :func:`gather_rows` scattered into place."""
    got = _gather(comm, gid, rows, root)
    if got is None:
        return None
    from .kernels import scatter_rows

    ids, parts = got
    full = {}
    for k, a in parts.items():
        f = np.empty((n,) + a.shape[1:], a.dtype)
        w = int(np.prod(a.shape[1:]))
        scatter_rows(f.reshape(n, w), a.reshape(len(ids), w), ids)
        full[k] = f
    return full
