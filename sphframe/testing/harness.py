"""Evaluate one operation's compiled functions on given fields, outside a full scenario.

Used by the contract checks and by the tests that compare compiled code with NumPy references.
The operation is compiled through the same code generator as a real scene (one loop).
"""
from __future__ import annotations

import numba
import numpy as np

from ..compile import codegen, runtime
from ..compile.colouring import colour_blocks, row_chunks
from ..components.base import BuildContext
from ..fields import CORE_FIELDS
from ..neighbours.cell_list import INDEX_DTYPE, build_neighbour_list


def make_context(kernel, dim, bounds=None, periodic=None, dp=None) -> BuildContext:
    periodic = tuple(periodic) if periodic is not None else (False,) * dim
    return BuildContext(dim=dim, kernel=kernel, units={}, bounds=bounds, periodic=periodic, dp=dp)


def evaluate_op(op, fields: dict, context: BuildContext, zero_rates=True, form=None) -> dict:
    """Run ``op`` once over ``fields`` (modified in place and returned).

    ``form``: ``None`` (as a run would: the symmetric variant on one thread where the operation has
    one), ``"gather"``, ``"symmetric"`` (the serial symmetric variant, on the half list),
    ``"buffered"`` (the threaded symmetric variant with per-chunk buffers ``_loop_k_symb``, 3 chunks) or
    ``"coloured"`` (the coloured one ``_loop_k_symp``), both on the half list; an operation, or a part of
    a composite one, without ``Compiled.pair_symmetric`` runs its gather form.

    ``fields`` must hold ``x`` and every field the operation reads and writes.  Written fields are
    zeroed first if they are rates (as in a real evaluation).  A composite operation (whose
    :meth:`~sphframe.components.base.Operation.parts` are other operations) runs its parts in order.
    Host-side operations (no compiled functions; they act in ``after_step``) do nothing here.
    """
    dim = context.dim
    specs = dict(CORE_FIELDS)
    for fs in op.new_fields:
        specs[fs.name] = fs
    parts = op.parts()
    if not (len(parts) == 1 and parts[0] is op):
        # a composite component: its parts run in order (as the builder schedules them), the rates
        # zeroed once before all of them, as at the start of a real evaluation
        if zero_rates:
            for f in dict.fromkeys(op.writes):
                if specs[f].role == "rate":
                    fields[f][...] = 0.0
        for part in parts:
            evaluate_op(part, fields, context, zero_rates=False, form=form)
        return fields
    comp = op.compiled()
    kernel = context.kernel
    names = sorted(set(op.arrays) | {"x"})
    missing = [f for f in op.arrays if f not in fields]
    if missing:
        raise KeyError(f"fields missing for {op.kind} '{op.name}': {missing}")
    zero = [(f, specs[f].shape) for f in dict.fromkeys(op.writes) if specs[f].role == "rate"] if zero_rates else []
    h = comp.h if comp.h is not None else kernel.h
    if comp.pair is not None:
        plan = codegen.LoopPlan(0, [("o0", comp, op.arrays, 0)], [], zero, [0])
    else:
        plan = codegen.LoopPlan(0, [], [("o0", comp, op.arrays)], zero, [])
    src, fp, entries = codegen.generate(dim, tuple(context.periodic), type(kernel), [plan], names, ops={"o0": op})
    mod = codegen.load(src, fp)
    name, fnames, _, lhs = entries[0]
    x = np.ascontiguousarray(fields["x"], dtype=float)
    n = len(x)
    if context.bounds is not None:
        lo = np.array([b[0] for b in context.bounds], float)
        hi = np.array([b[1] for b in context.bounds], float)
    else:
        lo, hi = np.zeros(dim), np.ones(dim)
    pm = np.array(context.periodic, dtype=np.bool_)
    box = np.where(pm, hi - lo, 1.0)
    fn, half = _variant(mod, name, form if comp.pair is not None else "gather")
    if comp.pair is not None:
        start, idx = build_neighbour_list(x, kernel.q_max * h, lo, hi, pm, half=half)
    else:
        start, idx = np.zeros(n + 1, np.int64), np.zeros(0, INDEX_DTYPE)
    consts = tuple(float(v) for v in comp.constants) if comp.constants else (0.0,)
    kargs = [kernel.constants(dim, h)] if comp.pair is not None else []
    try:
        fn(x, box, start, idx, *[fields[f] for f in fnames], consts, *kargs)
    except numba.core.errors.TypingError as exc:
        if "readonly" not in str(exc):
            raise
        raise AssertionError(f"{codegen.label(op)} writes a field it declares only as a read "
                             f"(reads {tuple(op.reads)}, writes {tuple(op.writes)}): {str(exc).splitlines()[:6]}"
                             ) from None
    return fields


def _variant(mod, name, form):
    """The function that runs loop ``name`` of ``mod`` in ``form`` (see :func:`evaluate_op`), and whether
    it reads the half list (j > i): the symmetric variants visit each pair once."""
    has_sym = hasattr(mod, f"_{name}_sym")
    if form is None:  # the entry point, as a run calls it
        return getattr(mod, name), has_sym and runtime.symmetric_enabled()
    args = getattr(mod, f"{name}_args")
    if form == "coloured" and has_sym:  # the coloured variant (any thread count), on its schedule
        jit = getattr(mod, f"_{name}_symp")
        return (lambda *a: jit(*args(*a), *colour_blocks(a[2], a[3]))), True
    if form == "buffered" and has_sym:  # per-chunk buffers: 3 chunks, whatever the thread count
        run = getattr(mod, f"_{name}_symb_run")  # the compiled variant, its buffers and their sums
        return (lambda *a: run(*args(*a), row_chunks(a[2], 3))), True
    sym = form == "symmetric" and has_sym
    jit = getattr(mod, f"_{name}_sym" if sym else f"_{name}")
    return (lambda *a: jit(*args(*a))), sym


def random_fields(op, n, dim, rng, specs=None, box=1.0, positive=("m", "rho", "c", "T", "U")) -> dict:
    """Random positions in [0, box)^dim and random values for the fields ``op`` touches."""
    specs = dict(CORE_FIELDS) if specs is None else specs
    for fs in op.new_fields:
        specs[fs.name] = fs
    out = {"x": rng.uniform(0, box, (n, dim))}
    for f in dict.fromkeys(op.arrays):
        if f == "x":
            continue
        shape = specs[f].array_shape(n, dim)
        if f in positive:
            out[f] = rng.uniform(0.5, 1.5, shape)
        else:
            out[f] = rng.normal(0.0, 1.0, shape)
    return out


def lucy_pairs(x) -> list:
    """Every ordered pair (i, j), i != j, of the points ``x`` (n x d) closer than 1, found by brute force
    (no neighbour list, no periodic images): the naive reference that pair-function tests loop over.
    Each entry is ``(i, j, dx, r, w, dw/dr / r)`` with dx = x_i - x_j as a tuple of floats and the Lucy
    (1977) kernel of support 1 without its normalisation, w = (1 + 3r)(1 - r)^3, dw/dr = -12 r (1 - r)^2."""
    x = np.asarray(x, dtype=float)
    out = []
    for i in range(len(x)):
        for j in range(len(x)):
            if i == j:
                continue
            dx = x[i] - x[j]
            r = float(np.linalg.norm(dx))
            if r >= 1.0:
                continue
            w = (1 + 3 * r) * (1 - r) ** 3
            dw = -12 * r * (1 - r) ** 2
            out.append((i, j, tuple(float(e) for e in dx), r, w, dw / r))
    return out

